"""The data of the convex relaxation (:mod:`geoflap.relax.program`): a displacement density ``F``
and a
length metric ``M`` on the shape plane, and the ``D`` and ``L`` they give a closed loop.

* ``F(theta)``: the displacement density of the forward direction
  (:func:`geoflap.geometry.local_connection.forward_curvature`), so a loop of winding function ``w``
  moves by
  ``D = integral F w`` (exact for the flapper's abelian frame, docs/physics.md). By Green's theorem
  ``D = closed integral G dtheta2`` with ``G(theta) = integral_{ref}^{theta1} F(s, theta2) ds``,
  which counts each region with its winding number.
* ``M(theta)``: the reduced metric (``'metric'``) or the identity (``'euclidean'``). The length
  of a loop ``gamma`` is ``L = closed integral sqrt(gamma'^T M gamma') dt``
  (:meth:`geoflap.stroke.stroke.Stroke.length`). For a curve with unit Euclidean normal ``n`` the
  length element is ``phi(n) ds`` with the anisotropic norm ``phi(p) = sqrt(p^T adj(M) p)``
  (``adj(M) = det(M) M^-1``: the normal is the tangent turned by 90 degrees); its dual norm is
  ``phi°(sigma) = sqrt(sigma^T M sigma / det M)``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from geoflap.dynamics.displacement import net_displacement
from geoflap.geometry import fourier
from geoflap.geometry.local_connection import forward_curvature
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model
from geoflap.relax.enclosure import model_enclosure
from geoflap.stroke.stroke import Stroke

__all__ = [
    "METRICS",
    "Field",
    "as_field",
    "model_field",
    "polyline_displacement",
    "polyline_length",
    "spd_sqrt",
    "stroke_displacement",
    "stroke_length",
]

#: Ways of measuring the length of a region's boundary.
METRICS = ("euclidean", "metric")

_GAUSS_ORDER = 24


def _model_curvature(model: Model, params: LinkParams, theta: np.ndarray) -> np.ndarray:
    return forward_curvature(model, theta, params)


def _model_metric(model: Model, params: LinkParams, theta: np.ndarray) -> np.ndarray:
    return reduce(model, theta, params).M


@dataclass(frozen=True)
class Field:
    """The data of the relaxation: the density ``F`` and the length metric ``M``.

    ``curvature(theta (..., 2)) -> (...)``; ``metric(theta (..., 2)) -> (..., 2, 2)``
    (symmetric positive definite) or ``None`` for the Euclidean length. ``model`` and
    ``params`` (set by :func:`model_field`) let seeds be timed at constant metric speed and
    their ``D`` be computed by :func:`geoflap.dynamics.displacement.net_displacement`. ``enclosure``
    (``lo, hi (n, 2) ->`` :class:`geoflap.relax.enclosure.BoxEnclosure`: interval enclosures of
    ``F`` and ``Q = M/det M`` over the boxes) makes per-triangle bounds rigorous;
    :func:`model_field` sets it where the model has the generated terms.
    """

    curvature: Callable[[np.ndarray], np.ndarray]
    metric: Callable[[np.ndarray], np.ndarray] | None = None
    label: str = "custom field"
    model: Model | None = None
    params: LinkParams = PAPER
    enclosure: Callable | None = None

    def __post_init__(self) -> None:
        if not callable(self.curvature):
            raise ValueError(f"curvature must be a callable theta (..., 2) -> F (...), got "
                             f"{self.curvature!r}")
        if self.metric is not None and not callable(self.metric):
            raise ValueError(f"metric must be None (Euclidean) or a callable theta (..., 2) -> "
                             f"M (..., 2, 2), got {self.metric!r}")

    @property
    def metric_kind(self) -> str:
        """``'euclidean'`` or ``'metric'``."""
        return "euclidean" if self.metric is None else "metric"

    def F(self, theta: np.ndarray) -> np.ndarray:
        """``F`` at shapes ``(..., 2)``, checked: shape ``(...)``, finite."""
        th = np.asarray(theta, dtype=float)
        out = np.asarray(self.curvature(th), dtype=float)
        if out.shape != th.shape[:-1]:
            raise ValueError(f"the curvature of {self.label!r} returned shape {out.shape} for "
                             f"shapes {th.shape}; it must return one value per shape, "
                             f"{th.shape[:-1]}")
        if not np.all(np.isfinite(out)):
            raise ValueError(f"the curvature of {self.label!r} is not finite on the polygon")
        return out

    def M(self, theta: np.ndarray) -> np.ndarray:
        """``M`` at shapes ``(..., 2)``, checked: shape ``(..., 2, 2)``, positive definite."""
        th = np.asarray(theta, dtype=float)
        if self.metric is None:
            return np.broadcast_to(np.eye(2), th.shape[:-1] + (2, 2)).copy()
        out = np.asarray(self.metric(th), dtype=float)
        if out.shape != th.shape[:-1] + (2, 2):
            raise ValueError(f"the metric of {self.label!r} returned shape {out.shape} for "
                             f"shapes {th.shape}; it must return (..., 2, 2)")
        det = out[..., 0, 0] * out[..., 1, 1] - out[..., 0, 1] * out[..., 1, 0]
        if not (np.all(np.isfinite(out)) and np.all(out[..., 0, 0] > 0) and np.all(det > 0)):
            raise ValueError(f"the metric of {self.label!r} is not positive definite on the "
                             f"polygon")
        return 0.5 * (out + np.swapaxes(out, -1, -2))


def model_field(model: str | Model = "flapper4", params: LinkParams = PAPER,
                metric: str = "metric") -> Field:
    """The field of a model: ``F`` =
    :func:`~geoflap.geometry.local_connection.forward_curvature`, ``M`` the reduced metric
    (``metric='metric'``) or the identity (``'euclidean'``)."""
    m = get_model(model)
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {', '.join(map(repr, METRICS))}, got "
                         f"{metric!r}")
    if not isinstance(params, LinkParams):
        raise ValueError(f"params must be a geoflap.model.params.LinkParams, got {params!r}")
    metric_fn = functools.partial(_model_metric, m, params) if metric == "metric" else None
    return Field(functools.partial(_model_curvature, m, params), metric_fn,
                 f"{m.name} ({metric})", m, params, model_enclosure(m, params))


def as_field(source: str | Model | Field, params: LinkParams = PAPER,
             metric: str | None = None) -> Field:
    """A :class:`Field` from a model (name) or a field. ``metric`` (default ``'metric'``)
    applies to models only; a :class:`Field` carries its own metric."""
    if isinstance(source, Field):
        if metric is not None and metric != source.metric_kind:
            raise ValueError(f"metric={metric!r} conflicts with the field {source.label!r}, "
                             f"whose metric is {source.metric_kind!r}; drop the argument or "
                             f"build the field with the metric you want")
        return source
    return model_field(source, params, "metric" if metric is None else metric)


def spd_sqrt(S: np.ndarray) -> np.ndarray:
    """The symmetric square root ``S^(1/2) = V diag(sqrt(w)) V^T`` of symmetric positive
    definite ``S (..., 2, 2)`` (``S = V diag(w) V^T``): the factor ``B`` with ``sqrt(p^T S p) =
    |B p|``, so ``phi(p) = |adj(M)^(1/2) p|`` and ``phi°(sigma) = |(M/det M)^(1/2) sigma|``."""
    w, V = np.linalg.eigh(S)
    return np.einsum("...ij,...j,...kj->...ik", V, np.sqrt(w), V)


# ------------------------------------------------------------------------- D and L of a loop
def polyline_length(field: Field, loop: np.ndarray) -> float:
    """Metric length ``sum_k sqrt(d_k^T M(m_k) d_k)`` of the closed polyline ``loop (k, 2)``
    (``d_k`` its segments, ``m_k`` their midpoints: the midpoint rule on each segment)."""
    d = np.roll(loop, -1, axis=0) - loop
    M = field.M(loop + 0.5 * d)
    return float(np.sum(np.sqrt(np.einsum("ki,kij,kj->k", d, M, d))))


def _green(field: Field, pts: np.ndarray, weights: np.ndarray) -> float:
    """``sum_k G(pts_k) weights_k`` with ``G(theta) = integral_{ref}^{theta1} F(s, theta2) ds``
    (Gauss-Legendre), ``ref`` the mean ``theta1``: the closed integral ``G dtheta2`` = the area
    integral of ``F`` weighted by the winding number."""
    x, w = np.polynomial.legendre.leggauss(_GAUSS_ORDER)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    ref = float(np.mean(pts[:, 0]))
    span = pts[:, 0] - ref
    s = ref + span[:, None] * x
    F = field.F(np.stack([s, np.broadcast_to(pts[:, 1:2], s.shape)], axis=-1))
    return float(np.sum((F @ w) * span * weights))


def polyline_displacement(field: Field, loop: np.ndarray) -> float:
    """``D = integral F w`` for the closed polyline ``loop (k, 2)``: ``closed integral G
    dtheta2`` with 8 Gauss points along each segment."""
    x, w = np.polynomial.legendre.leggauss(8)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    d = np.roll(loop, -1, axis=0) - loop
    pts = (loop[:, None, :] + x[:, None] * d[:, None, :]).reshape(-1, 2)
    weights = (w[None, :] * d[:, 1:2]).reshape(-1)
    return _green(field, pts, weights)


def stroke_displacement(field: Field, samples: np.ndarray) -> float:
    """``D`` of a stroke's trigonometric interpolant (samples ``(N, 2)``): from
    :func:`geoflap.dynamics.displacement.net_displacement` when the field has a model, else ``closed
    integral G dtheta2`` on a fine resampling."""
    if field.model is not None:
        return float(net_displacement(field.model, samples, field.params))
    fine = fourier.resample(samples, max(8 * samples.shape[0], 2048))
    return _green(field, fine, fourier.spectral_derivative(fine)[:, 1] / fine.shape[0])


def stroke_length(field: Field, stroke: Stroke) -> float:
    """``L = closed integral sqrt(gamma'^T M gamma') dt`` of a stroke in the field's metric
    (:meth:`geoflap.stroke.stroke.Stroke.length` when the metric is Euclidean or the model's)."""
    if field.metric is None:
        return stroke.length("euclidean")
    if field.model is not None:
        return stroke.length("metric", field.model, field.params)
    p = max(8 * stroke.n, 2048)
    pts, vel = fourier.interpolate(stroke.samples, np.arange(p) / p, derivative=True)
    M = field.M(pts)
    return float(np.mean(np.sqrt(np.einsum("ki,kij,kj->k", vel, M, vel))))

"""Body frames, the change of body frame ``h(q)``, and optimal (minimum-perturbation) coordinates.

A body frame is anything with a connection ``A(q) (..., 3, n)``, rows ``(x, y, beta)``,
``xi = g^-1 dg/dt = -A(q) qdot`` (:class:`BodyFrame`). A new frame ``g' = g h(q)``, ``h = (x_h,
y_h, beta_h) in SE(2)`` (the new frame's pose in the old one), has

    xi' = Ad_{h^-1} xi + h^-1 dh/dt,   so   A' = Ad_{h^-1} A - h^-1 dh .                (1)

We write ``h = (R(beta) p, beta)``: ``beta(q)`` the rotation, ``p(q)`` the offset in the *new*
frame's axes (the parametrisation of "rotation first, then translation"). With ``J (v_x, v_y)
= (-v_y, v_x)``, (1) is, column by column (``i`` the shape variable),

    A'_beta,i = A_beta,i - d_i beta
    A'_v,i    = R(-beta) A_v,i + A'_beta,i J p - d_i p                                  (2)

and differentiating (exact, from the Hessians of ``h``),

    d_j A'_beta,i = d_j A_beta,i - d_ij beta
    d_j A'_v,i    = -d_j beta J R(-beta) A_v,i + R(-beta) d_j A_v,i
                    + d_j A'_beta,i J p + A'_beta,i J d_j p - d_ij p .

The curvature is covariant, ``DA' = Ad_{h^-1} DA`` (a test checks (2) this way), and net
motions conjugate: ``g'(0)^-1 g'(T) = h(q0)^-1 [g(0)^-1 g(T)] h(q0)``.

Optimal coordinates (Hatton & Choset 2011, 2015): over a region of shape space, ``beta`` is
the potential of the exact part of ``A_beta`` (so ``A'_beta`` is divergence-free with no
boundary flux, :mod:`geoflap.coordinates.hodge`); then, in the rotated frame, ``p`` is the
potential of the exact part of ``R(-beta) A_v`` row by row (``translation="poisson"``, the
method as published: it drops the term ``A'_beta J p`` of (2)), or minimises the whole of
``integral |A'_v|^2`` including that term (``translation="coupled"``, still linear). ``beta``
and (for ``"poisson"``) ``p`` vanish at an anchor shape (default: the region's centroid), so
there the new frame is the old one.
"""

from __future__ import annotations

import functools
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from geoflap.coordinates import adapter
from geoflap.coordinates.basis import LegendreBasis
from geoflap.coordinates.domain import Box, ConvexPolygon, Region
from geoflap.coordinates.hodge import ExactPart, coupled_translation
from geoflap.io import atomic_write
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Frame, Model

#: Translation steps of :func:`optimal_coordinates`.
TRANSLATIONS = ("poisson", "coupled")
#: Inner products on one-forms for the decomposition.
METRICS = ("euclidean", "reduced")
#: Default polynomial degree (chain3 on [-2.5, 2.5]^2: h to ~1e-4; docs/coordinates.md).
DEFAULT_DEGREE = 24


@runtime_checkable
class BodyFrame(Protocol):
    """A body frame over a shape space of dimension ``dim``: ``connection(q)`` gives ``A
    (..., 3, dim)``; with ``derivative=True`` also ``dA (..., dim, 3, dim)``, ``dA[..., j, r,
    i] = d A_ri / d q_j``."""

    name: str
    dim: int

    def connection(self, q: np.ndarray, derivative: bool = False): ...


def _J(v: np.ndarray) -> np.ndarray:
    """``J v = (-v_y, v_x)`` for ``v (..., 2)``."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _J_rows(v: np.ndarray) -> np.ndarray:
    """``J`` on the rows ``(x, y)`` of ``v (..., 2, n)``."""
    return np.stack([-v[..., 1, :], v[..., 0, :]], axis=-2)


def _rotate(beta: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R(beta) v`` for ``v (..., 2, n)`` (rows x, y), ``beta (...)``."""
    c, s = np.cos(beta)[..., None], np.sin(beta)[..., None]
    return np.stack([c * v[..., 0, :] - s * v[..., 1, :], s * v[..., 0, :] + c * v[..., 1, :]],
                    axis=-2)


def exterior_derivative(frame: BodyFrame, q: np.ndarray) -> np.ndarray:
    """``dA = d_1 A_.,2 - d_2 A_.,1 (..., 3)`` (two shape variables)."""
    _, dA = frame.connection(q, derivative=True)
    return dA[..., 0, :, 1] - dA[..., 1, :, 0]


def curvature(frame: BodyFrame, q: np.ndarray) -> np.ndarray:
    """``F = -DA = -(dA - [A_1, A_2]) (..., 3)``: the displacement density whose area integral
    is the corrected body-velocity integral (two shape variables)."""
    A, dA = frame.connection(q, derivative=True)
    d = dA[..., 0, :, 1] - dA[..., 1, :, 0]
    return -(d - adapter.se2.bracket(A[..., :, 0], A[..., :, 1]))


@dataclass(frozen=True)
class ModelFrame:
    """A registered model's SE(2) frame as a :class:`BodyFrame` (2-D shape space)."""

    model: Model
    frame: Frame
    params: LinkParams = PAPER
    dim: int = 2

    @classmethod
    def of(cls, model: str | Model, frame: str | None = None,
           params: LinkParams = PAPER) -> ModelFrame:
        m, fr = adapter.se2_frame(model, frame)
        return cls(m, fr, params)

    @property
    def name(self) -> str:
        return self.frame.name

    def connection(self, q: np.ndarray, derivative: bool = False):
        return adapter.model_connection(self.model, self.frame, q, self.params, derivative)

    def metric(self, q: np.ndarray) -> np.ndarray:
        return adapter.model_metric(self.model, q, self.params)


@dataclass(frozen=True)
class FrameChange:
    """``h(q) = (R(beta) p, beta)`` with ``beta`` and ``p = (p_x, p_y)`` polynomials in ``basis``
    (coefficient arrays ``(B,)``), defined on ``region`` (evaluation is allowed on its
    bounding box)."""

    basis: LegendreBasis
    beta: np.ndarray
    px: np.ndarray
    py: np.ndarray
    region: Region

    def __post_init__(self) -> None:
        for name in ("beta", "px", "py"):
            c = np.asarray(getattr(self, name), dtype=float)
            if c.shape != (self.basis.size,) or not np.all(np.isfinite(c)):
                raise ValueError(f"{name} must be {self.basis.size} finite coefficients, got "
                                 f"shape {c.shape}")
            object.__setattr__(self, name, c)

    def _check(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        lo, hi = np.array(self.basis.lo), np.array(self.basis.hi)
        pad = 1e-9 * (hi - lo)
        bad = ~np.all((q >= lo - pad) & (q <= hi + pad), axis=-1)
        if np.any(bad):
            at = q[np.argwhere(bad)[0][0]] if q.ndim > 1 else q
            raise ValueError(
                f"shape {np.round(at, 6).tolist()} lies outside the region of the optimal "
                f"frame ({self.region.describe()}, bounding box {lo.tolist()} to "
                f"{hi.tolist()}); compute the frame over a larger region")
        return q

    def evaluate(self, q: np.ndarray, order: int = 1) -> dict[str, np.ndarray]:
        """``beta (...)``, ``p (..., 2)``; ``order >= 1``: ``dbeta (..., n)``, ``dp (..., 2,
        n)``; ``order 2``: ``ddbeta (..., n, n)``, ``ddp (..., 2, n, n)``."""
        q = self._check(q)
        C = np.stack([self.beta, self.px, self.py], axis=-1)  # (B, 3)
        out = self.basis.combine(q, C, order)
        res = {"beta": out[0][..., 0], "p": out[0][..., 1:]}
        if order >= 1:
            g = np.swapaxes(out[1], -1, -2)  # (..., 3, n)
            res["dbeta"], res["dp"] = g[..., 0, :], g[..., 1:, :]
        if order >= 2:
            hh = np.moveaxis(out[2], -1, -3)  # (..., 3, n, n)
            res["ddbeta"], res["ddp"] = hh[..., 0, :, :], hh[..., 1:, :, :]
        return res

    def group(self, q: np.ndarray) -> np.ndarray:
        """``h(q) = (x_h, y_h, beta_h) (..., 3)``: the new frame in the old one."""
        e = self.evaluate(q, order=0)
        c, s = np.cos(e["beta"]), np.sin(e["beta"])
        p = e["p"]
        return np.stack([c * p[..., 0] - s * p[..., 1], s * p[..., 0] + c * p[..., 1],
                         e["beta"]], axis=-1)

    def transform(self, q: np.ndarray, A: np.ndarray, dA: np.ndarray | None = None):
        """``A'`` of (2) from ``A (..., 3, n)`` at ``q``; with ``dA (..., n, 3, n)`` also
        ``dA'``."""
        e = self.evaluate(q, order=1 if dA is None else 2)
        beta, p, db, dp = e["beta"], e["p"], e["dbeta"], e["dp"]
        Aw = A[..., 2, :] - db  # A'_beta (..., n)
        RAv = _rotate(-beta, A[..., :2, :])  # (..., 2, n)
        Jp = _J(p)  # (..., 2)
        Av = RAv + Jp[..., :, None] * Aw[..., None, :] - dp
        Ap = np.concatenate([Av, Aw[..., None, :]], axis=-2)
        if dA is None:
            return Ap
        # d_j A'_beta,i and d_j A'_v,i ; axis j before the block axes
        dAw = dA[..., :, 2, :] - e["ddbeta"]  # (..., j, i)
        dRAv = (-db[..., :, None, None] * _J_rows(RAv)[..., None, :, :]
                + _rotate(-beta[..., None], dA[..., :, :2, :]))  # (..., j, 2, i)
        Jdp = _J_rows(dp)  # (..., 2, j): J d_j p
        dAv = (dRAv + Jp[..., None, :, None] * dAw[..., :, None, :]
               + Jdp.swapaxes(-1, -2)[..., :, :, None] * Aw[..., None, None, :]
               - np.moveaxis(e["ddp"], -1, -3))  # d_ij p_r -> (..., j, r, i)
        dAp = np.concatenate([dAv, dAw[..., :, None, :]], axis=-2)
        return Ap, dAp

    def adjoint_inverse(self, q: np.ndarray, X: np.ndarray) -> np.ndarray:
        """``Ad_{h(q)^-1} X`` for se(2) vectors ``X (..., 3)``: ``(R(-beta) X_v + X_beta J p,
        X_beta)``."""
        e = self.evaluate(q, order=0)
        c, s = np.cos(e["beta"]), np.sin(e["beta"])
        p, w = e["p"], X[..., 2]
        return np.stack([c * X[..., 0] + s * X[..., 1] - w * p[..., 1],
                         -s * X[..., 0] + c * X[..., 1] + w * p[..., 0], w], axis=-1)

    # ---- files -------------------------------------------------------------------------
    def to_json(self) -> dict:
        reg = self.region
        region = ({"box": {"lo": list(reg.lo), "hi": list(reg.hi)}} if isinstance(reg, Box)
                  else {"polygon": [list(v) for v in reg.vertices]})
        return {"region": region, "degree": int(self.basis.degree), "lo": list(self.basis.lo),
                "hi": list(self.basis.hi), "beta": self.beta.tolist(), "px": self.px.tolist(),
                "py": self.py.tolist()}

    @classmethod
    def from_json(cls, obj: dict) -> FrameChange:
        r = obj["region"]
        region = (Box(tuple(r["box"]["lo"]), tuple(r["box"]["hi"])) if "box" in r
                  else ConvexPolygon(tuple(tuple(v) for v in r["polygon"])))
        basis = LegendreBasis(tuple(obj["lo"]), tuple(obj["hi"]), int(obj["degree"]))
        return cls(basis, np.array(obj["beta"]), np.array(obj["px"]), np.array(obj["py"]),
                   region)


@dataclass(frozen=True)
class ChangedFrame:
    """The body frame ``g h(q)`` of a base frame and a :class:`FrameChange`."""

    base: BodyFrame
    change: FrameChange
    name: str = "optimal"
    #: how well the change did: ``norms`` of the connection's rows before and after, timing
    info: dict = field(default_factory=dict, compare=False, hash=False)

    @property
    def dim(self) -> int:
        return self.base.dim

    def connection(self, q: np.ndarray, derivative: bool = False):
        if derivative:
            A, dA = self.base.connection(q, derivative=True)
            return self.change.transform(q, A, dA)
        return self.change.transform(q, self.base.connection(q))

    def metric(self, q: np.ndarray) -> np.ndarray:
        return self.base.metric(q)

    def save(self, path: str | Path) -> Path:
        """The frame change and its provenance as JSON (``atomic_write``)."""
        base = self.base
        obj = {"frame_change": self.change.to_json(), "info": self.info, "base_frame":
               base.name}
        if isinstance(base, ModelFrame):
            p = base.params
            obj["model"] = base.model.name
            obj["params"] = {"a": p.a, "b_over_a": p.b_over_a, "c": p.c, "rho_s": p.rho_s,
                             "rho_f": p.rho_f}
        atomic_write(path, json.dumps(obj, indent=1))
        return Path(path)

    @classmethod
    def load(cls, path: str | Path, base: BodyFrame | None = None) -> ChangedFrame:
        obj = json.loads(Path(path).read_text())
        if base is None:
            if "model" not in obj:
                raise ValueError(f"{path}: no model recorded; pass the base frame")
            base = ModelFrame.of(obj["model"], obj["base_frame"], LinkParams(**obj["params"]))
        return cls(base, FrameChange.from_json(obj["frame_change"]), info=obj.get("info", {}))


def _rows_norm(A: np.ndarray, wts: np.ndarray) -> list[float]:
    """``sqrt(integral |A_r|^2)`` of each row (Euclidean), ``A (P, 3, n)``."""
    return [float(np.sqrt(np.sum(wts * np.sum(A[:, r, :] ** 2, axis=-1)))) for r in range(3)]


def optimal_coordinates(
    base: BodyFrame,
    region: Region,
    degree: int = DEFAULT_DEGREE,
    metric: str = "euclidean",
    translation: str = "poisson",
    anchor: np.ndarray | None = None,
    points: int | None = None,
) -> ChangedFrame:
    """The minimum-perturbation frame of ``base`` over ``region`` (see the module docstring).

    ``degree``: total degree of the polynomials ``beta, p``; ``points``: Gauss points per axis
    (default ``degree + 10``); ``metric``: ``"euclidean"`` (Hatton & Choset) or ``"reduced"``
    (one-forms measured by ``M^-1``, area by ``sqrt(det M)``; needs ``base.metric``).
    """
    if translation not in TRANSLATIONS:
        raise ValueError(f"translation must be one of {TRANSLATIONS}, got {translation!r}")
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {METRICS}, got {metric!r}")
    if region.dim != base.dim:
        raise ValueError(f"the region has {region.dim} variables but the frame's shape space "
                         f"has {base.dim}")
    t0 = time.perf_counter()
    lo, hi = region.bounds
    m = degree + 10 if points is None else int(points)
    pts, wts = region.quadrature(m)
    A = base.connection(pts)
    W = dens = None
    if metric == "reduced":
        if not callable(getattr(base, "metric", None)):
            raise ValueError(f"metric='reduced' needs a frame with a metric(q) method; "
                             f"{base.name!r} has none (use metric='euclidean')")
        M = base.metric(pts)
        W, dens = np.linalg.inv(M), np.sqrt(np.linalg.det(M))
    free = LegendreBasis(tuple(lo), tuple(hi), degree, constant=False)
    full = LegendreBasis(tuple(lo), tuple(hi), degree, constant=True)
    anchor = region.centroid if anchor is None else np.asarray(anchor, dtype=float)
    if not region.contains(anchor):
        raise ValueError(f"anchor {anchor.tolist()} is outside the region {region.describe()}")
    solver = ExactPart(free, pts, wts, W, dens)
    # rotation: beta from the exact part of A_beta, zero at the anchor
    beta = np.concatenate([[0.0], solver.solve(A[:, 2, :])])
    beta[0] = -(full.evaluate(anchor)[0] @ beta)
    vals = full.evaluate(pts)[0]
    b_q = vals @ beta
    Aw = A[:, 2, :] - full.evaluate(pts, 1)[1] @ beta
    Av = _rotate(-b_q, A[:, :2, :])
    if translation == "poisson":
        cxy = solver.solve(np.moveaxis(Av, 1, 2))  # (B - 1, 2)
        px, py = np.concatenate([[0.0], cxy[:, 0]]), np.concatenate([[0.0], cxy[:, 1]])
        v0 = full.evaluate(anchor)[0]
        px[0], py[0] = -(v0 @ px), -(v0 @ py)
    else:
        px, py = coupled_translation(full, pts, wts, Av, Aw, W, dens)
    change = FrameChange(full, beta, px, py, region)
    seconds = time.perf_counter() - t0
    Ap = change.transform(pts, A)
    info = {"region": region.describe(), "degree": degree, "points": m, "metric": metric,
            "translation": translation, "anchor": anchor.tolist(),
            "norm_before": dict(zip(adapter.SE2_ROWS, _rows_norm(A, wts), strict=True)),
            "norm_after": dict(zip(adapter.SE2_ROWS, _rows_norm(Ap, wts), strict=True)),
            "seconds": seconds}
    return ChangedFrame(base, change, info=info)


@functools.lru_cache(maxsize=32)
def _cached(model: str, frame: str, params: LinkParams, region: Region, degree: int,
            metric: str, translation: str) -> ChangedFrame:
    return optimal_coordinates(ModelFrame.of(model, frame, params), region, degree, metric,
                               translation)


def optimal_frame(
    model: str | Model,
    region: Region,
    params: LinkParams = PAPER,
    frame: str | None = None,
    degree: int = DEFAULT_DEGREE,
    metric: str = "euclidean",
    translation: str = "poisson",
) -> ChangedFrame:
    """Optimal coordinates of a registered model's SE(2) frame over ``region``, cached per
    (model, frame, parameters, region, options) for the life of the process."""
    m, fr = adapter.se2_frame(model, frame)
    return _cached(m.name, fr.name, params, region, int(degree), metric, translation)

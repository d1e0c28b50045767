"""The one place where :mod:`geoflap.coordinates` meets the rest of geoflap.

Everything the coordinate tools need from a model goes through these few functions, so a
changed signature elsewhere is one fix here. Conventions (docs/physics.md): shapes ``q (..., 2)``
in radians; the connection ``A (..., 3, 2)`` with rows ``(x, y, beta)`` and ``xi = g^-1 dg/dt
= -A(q) qdot``; its first derivatives ``dA (..., 2, 3, 2)`` with ``dA[..., j, r, i] =
d A_ri / d q_j``; the displacement density ``F = -DA = -(dA - [A_1, A_2]) (..., 3)``; the
reduced metric ``M (..., 2, 2)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geoflap.dynamics.displacement import holonomy, periodic_samples
from geoflap.geometry import fourier, se2
from geoflap.geometry.local_connection import curvature
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Frame, Model, get_model, resolve_frame

#: Rows of every SE(2) frame, in this order.
SE2_ROWS = ("x", "y", "beta")

__all__ = [
    "SE2_ROWS", "GSPLinkParams", "exact_net_motion", "fourier", "model_connection",
    "model_curvature", "model_metric", "periodic_samples", "se2", "se2_frame",
]


def se2_frame(model: str | Model, frame: str | Frame | None = None) -> tuple[Model, Frame]:
    """The model and an SE(2) frame of it: ``frame`` by name, or (``None``) the default frame
    if it is SE(2), else the model's first SE(2) frame. An abelian frame is refused: the
    frame change ``h(q)`` of optimal coordinates lives in SE(2)."""
    m = get_model(model)
    if frame is None:
        fr = m.frame(None)
        if tuple(fr.rows) != SE2_ROWS:
            fr = next((f for f in m.frames.values() if tuple(f.rows) == SE2_ROWS), None)
            if fr is None:
                raise ValueError(f"model {m.name!r} has no SE(2) frame")
        return m, fr
    m, fr = resolve_frame(m, frame)
    if tuple(fr.rows) != SE2_ROWS:
        se2_names = [n for n, f in m.frames.items() if tuple(f.rows) == SE2_ROWS]
        raise ValueError(
            f"frame {fr.name!r} of {m.name!r} has rows {fr.rows}, not (x, y, beta); optimal "
            f"coordinates and the SE(2) estimates need an SE(2) frame: "
            f"{', '.join(map(repr, se2_names))}"
        )
    return m, fr


def model_connection(
    model: Model, frame: Frame, q: np.ndarray, params: LinkParams = PAPER,
    derivative: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """``A (..., 3, 2)``, and with ``derivative`` also ``dA (..., 2, 3, 2)`` (exact, from the
    symbolic blocks)."""
    r = reduce(model, q, params, frame, order=1 if derivative else 0)
    return (r.A, r.dA) if derivative else r.A


def model_curvature(
    model: Model, frame: Frame, q: np.ndarray, params: LinkParams = PAPER
) -> np.ndarray:
    """``F = -DA (..., 3)``."""
    return curvature(model, q, params, frame)


def model_metric(model: Model, q: np.ndarray, params: LinkParams = PAPER) -> np.ndarray:
    """The reduced (locked-out) metric ``M (..., 2, 2)`` (the same in every frame)."""
    return reduce(model, q, params, None).M


def exact_net_motion(
    model: Model, frame: Frame, samples: np.ndarray, params: LinkParams = PAPER,
    steps: int | None = None,
) -> np.ndarray:
    """Net motion ``g(0)^-1 g(T) = (x, y, beta) (..., 3)`` of the stroke (SE(2) holonomy)."""
    return holonomy(model, samples, params, frame, steps).g


@dataclass(frozen=True)
class GSPLinkParams(LinkParams):
    """:class:`LinkParams` in GeometricSystemPlotter's convention for the ellipse's rotational
    added inertia: ``rho_f (a^2 - b^2)^2`` (its n-link chain model, ``Inertia_link.m``), without
    the ``pi/8`` of Newman's ``rho_f pi (a^2 - b^2)^2 / 8`` that geoflap uses. Only for
    comparing with that tool."""

    @property
    def added_inertia(self) -> tuple[float, float, float]:
        a, b, rf = self.a, self.b, self.rho_f
        return (rf * (a**2 - b**2) ** 2, rf * math.pi * b**2, rf * math.pi * a**2)

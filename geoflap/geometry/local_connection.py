"""The mechanical connection ``A(theta)`` and its curvature.

Convention (docs/physics.md): the body velocity of the chosen frame is ``xi = g^-1 dg/dt =
-A(theta) thetadot``; ``A`` has one row per group component (``x, y, beta`` for SE(2), ``y``
for the flapper's abelian middle-joint frame) and one column per shape variable.

* exterior derivative ``dA_r = dA_{r,2}/dtheta1 - dA_{r,1}/dtheta2``  (..., k)
* SE(2) curvature (total Lie bracket) ``DA = dA - [A_1, A_2]``  (..., k), with ``A_i`` the
  column ``i`` as an element of se(2) (bracket in :mod:`geoflap.geometry.se2`). In an abelian frame
  ``DA = dA``.
* displacement density ``F = -DA``: for small loops the net motion is
  ``g(T) ~ exp(closed area integral of F)`` (counter-clockwise loops count positive), exactly
  so in an abelian frame, where ``D = integral of F`` (the physics conventions' ``F``).
"""

from __future__ import annotations

import numpy as np

from geoflap.geometry.reduction import as_shapes, reduce
from geoflap.geometry.se2 import bracket
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Frame, Model, get_model, resolve_frame


def connection(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | Frame | None = None,
) -> np.ndarray:
    """Mechanical connection ``A(theta)``, shape ``(..., k, 2)``; ``xi = -A thetadot``.

    Abelian frames use the generated closed form ``A = I_cpl / I_loc``; SE(2) frames solve
    ``I_loc A = I_cpl``.
    """
    _, fr = resolve_frame(model, frame)
    if fr.abelian:
        th = as_shapes(theta)
        return fr.module.connection(th[..., 0], th[..., 1], *params.symbols())
    return reduce(model, theta, params, fr).A


def exterior_derivative(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | Frame | None = None,
) -> np.ndarray:
    """``dA = dA_{.,2}/dtheta1 - dA_{.,1}/dtheta2``, shape ``(..., k)``."""
    r = reduce(model, theta, params, frame, order=1)
    return r.dA[..., 0, :, 1] - r.dA[..., 1, :, 0]


def total_curvature(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | Frame | None = None,
) -> np.ndarray:
    """``DA = dA - [A_1, A_2]``, shape ``(..., k)`` (equal to ``dA`` in abelian frames)."""
    _, fr = resolve_frame(model, frame)
    r = reduce(model, theta, params, fr, order=1)
    dA = r.dA[..., 0, :, 1] - r.dA[..., 1, :, 0]
    if fr.abelian:
        return dA
    return dA - bracket(r.A[..., :, 0], r.A[..., :, 1])


def curvature(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | Frame | None = None,
) -> np.ndarray:
    """Displacement density ``F = -DA``, shape ``(..., k)``.

    For the flapper's default (middle-joint) frame ``F[..., 0]`` is the physics conventions'
    ``F = -(dA_2/dtheta1 - dA_1/dtheta2)`` and ``D = integral of F over the enclosed region``.
    """
    return -total_curvature(model, theta, params, frame)


def forward_curvature(
    model: str | Model, theta: np.ndarray, params: LinkParams = PAPER
) -> np.ndarray:
    """``F`` of the model's forward direction (flapper: ``y`` of the middle frame; chain3:
    ``x`` of the middle link, to first order), shape ``(...)``."""
    m = get_model(model)
    fr, row = m.forward_frame()
    return curvature(m, theta, params, fr)[..., row]

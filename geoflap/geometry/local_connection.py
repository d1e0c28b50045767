"""The mechanical connection ``A(theta)`` and its curvature.

Convention (docs/physics.md): the body velocity of the chosen frame is ``xi = g^-1 dg/dt =
-A(theta) thetadot``; ``A`` has one row per group component (``x, y, beta`` for SE(2), ``y``
for the flapper's abelian middle-joint frame) and one column per shape variable.

* exterior derivative ``dA_r = dA_{r,2}/dtheta1 - dA_{r,1}/dtheta2``  (..., k)
* SE(2) curvature (total Lie bracket) ``DA = dA - [A_1, A_2]``  (..., k), with ``A_i`` the
  column ``i`` as an element of the group's algebra (bracket :meth:`Group.bracket`; zero in a
  commutative group, where ``DA = dA``).
* with ``n`` shape variables, the 2-form's components ``DA_ij = dA_ij - [A_i, A_j]``, ``i < j``:
  :func:`curvature_components` ``(..., n, n, k)``.
* displacement density ``F = -DA``: for small loops the net motion is
  ``g(T) ~ exp(closed area integral of F)`` (counter-clockwise loops count positive), exactly
  so in an abelian frame, where ``D = integral of F`` (the physics conventions' ``F``).
"""

from __future__ import annotations

import numpy as np

from geoflap.geometry.reduction import as_shapes, reduce
from geoflap.model.contract import ModelFrame
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model, resolve_frame


def connection(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
) -> np.ndarray:
    """Mechanical connection ``A(theta)``, shape ``(..., k, n)``; ``xi = -A thetadot``.

    Frames with a generated closed form (the flapper's middle frame: ``A = I_cpl / I_loc``)
    use it; the others solve ``I_loc A = I_cpl``.
    """
    m, fr = resolve_frame(model, frame)
    closed = fr.closed_form("connection")
    if closed is not None:
        return closed(as_shapes(theta, n=m.n_shape), m.resolve_params(params))
    return reduce(m, theta, params, fr).A


def _components(r, group, bracket: bool) -> np.ndarray:
    # dA[..., j, r, i] = dA_ri / dtheta_j  ->  out[..., i, j, r] = d_i A_rj - d_j A_ri
    d = np.einsum("...irj->...ijr", r.dA)
    out = d - np.swapaxes(d, -3, -2)
    if bracket:
        Ai = np.swapaxes(r.A, -1, -2)  # (..., n, k): column i of A as a group vector
        out = out - group.bracket(Ai[..., :, None, :], Ai[..., None, :, :])
    return out


def curvature_components(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
    bracket: bool = True,
) -> np.ndarray:
    """Every component of the curvature 2-form, ``(..., n, n, k)`` (antisymmetric in the two
    shape axes): ``DA_ij = dA_ij - [A_i, A_j]`` with ``dA_ij = d A_j/dtheta_i - d A_i/dtheta_j``
    (``bracket=False``: ``dA_ij`` alone). The ``n(n-1)/2`` independent ones are ``i < j``."""
    m, fr = resolve_frame(model, frame)
    return _components(reduce(m, theta, params, fr, order=1), fr.group, bracket)


def _plane(m: Model, comps: np.ndarray) -> np.ndarray:
    if m.n_shape != 2:
        raise ValueError(f"model {m.name!r} has {m.n_shape} shape variables: its curvature has "
                         f"{m.n_shape * (m.n_shape - 1) // 2} components; use "
                         f"curvature_components(...)[..., i, j, :]")
    return comps[..., 0, 1, :]


def exterior_derivative(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
) -> np.ndarray:
    """``dA = dA_{.,2}/dtheta1 - dA_{.,1}/dtheta2``, shape ``(..., k)`` (two shape variables;
    any number: :func:`curvature_components` with ``bracket=False``)."""
    m, fr = resolve_frame(model, frame)
    return _plane(m, curvature_components(m, theta, params, fr, bracket=False))


def total_curvature(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
) -> np.ndarray:
    """``DA = dA - [A_1, A_2]``, shape ``(..., k)`` (the bracket vanishes in a commutative
    group); for more than two shape variables see :func:`curvature_components`."""
    m, fr = resolve_frame(model, frame)
    return _plane(m, curvature_components(m, theta, params, fr))


def curvature(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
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

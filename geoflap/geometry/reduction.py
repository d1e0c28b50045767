"""Zero-momentum reduction: the mechanical connection and the reduced metric from the blocks.

With ``L = 1/2 [xi; thetadot]^T [[I_loc, I_cpl], [I_cpl^T, I_shp]] [xi; thetadot]`` (generated
code), zero momentum ``I_loc xi + I_cpl thetadot = 0`` gives ``xi = -A thetadot`` with

    A = I_loc^-1 I_cpl                       shape (..., k, n)
    M = I_shp - I_cpl^T A                    shape (..., n, n)   (reduced / locked-out metric)

(``k`` group rows, ``n`` shape variables; the blocks come from the frame,
:class:`geoflap.model.contract.ModelFrame`).

Derivatives come from the symbolic derivatives of the blocks by the exact quotient rule
(no finite differences):

    d_j A    = I_loc^-1 (d_j I_cpl - d_j I_loc A)
    d_ij A   = I_loc^-1 (d_ij I_cpl - d_ij I_loc A - d_i I_loc d_j A - d_j I_loc d_i A)
    d_j M    = d_j I_shp - d_j I_cpl^T A - I_cpl^T d_j A
    d_ij M   = d_ij I_shp - d_ij I_cpl^T A - d_i I_cpl^T d_j A - d_j I_cpl^T d_i A
               - I_cpl^T d_ij A

and at third order, with ``I = {i, j, k}`` and ``S`` running over its subsets (Leibniz),

    d_I A    = I_loc^-1 (d_I I_cpl - sum_{S != {}} d_S I_loc d_{I-S} A)
    d_I M    = d_I I_shp - sum_S d_S I_cpl^T d_{I-S} A

Array layout: a derivative axis ``j`` sits just before the block axes, e.g. ``dA[..., j, r, i]
= dA_ri / dtheta_j`` and ``ddM[..., i, j, p, q] = d2 M_pq / dtheta_i dtheta_j``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from geoflap.model.contract import ModelFrame
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, resolve_frame


def as_shapes(theta: np.ndarray, name: str = "theta", n: int | None = 2) -> np.ndarray:
    """Validate an array of shapes ``(..., n)`` (radians): finite, last axis of length ``n``
    (``n=None``: any length >= 1)."""
    arr = np.asarray(theta, dtype=float)
    if arr.ndim == 0 or (n is not None and arr.shape[-1] != n) or arr.shape[-1] < 1:
        want = "n >= 1" if n is None else str(n)
        names = " (theta1, theta2)" if n == 2 else ""
        raise ValueError(
            f"{name} must have a last axis of length {want}{names}, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"{name} must be finite; entry {tuple(int(i) for i in bad)} is "
                         f"{arr[tuple(bad)]}")
    return arr


@dataclass(frozen=True)
class Reduced:
    """Connection and reduced metric at an array of shapes, with derivatives up to ``order``.

    ``A (..., k, n)``, ``M (..., n, n)``; with order >= 1 ``dA (..., n, k, n)``,
    ``dM (..., n, n, n)``; with order >= 2 ``ddA (..., n, n, k, n)``, ``ddM (..., n, n, n, n)``;
    with order 3 ``dddA (..., n, n, n, k, n)``, ``dddM (..., n, n, n, n, n)``.
    """

    A: np.ndarray
    M: np.ndarray
    dA: np.ndarray | None = None
    dM: np.ndarray | None = None
    ddA: np.ndarray | None = None
    ddM: np.ndarray | None = None
    dddA: np.ndarray | None = None
    dddM: np.ndarray | None = None
    #: (I_loc, I_cpl, d I_loc, d I_cpl) of an order-1 evaluation, for extending it
    blocks: tuple | None = field(default=None, repr=False, compare=False)


def _t(x: np.ndarray) -> np.ndarray:
    return np.swapaxes(x, -1, -2)


def _mm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b``; an outer product by broadcasting when the inner dimension is 1 (abelian
    frames), which is much faster than stacked 1x1 matmuls."""
    if a.shape[-1] == 1:
        return a * b
    return a @ b


def _solve(loc: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    if loc.shape[-1] == 1:
        return rhs / loc
    return np.linalg.solve(loc, rhs)


def reduce(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
    order: int = 0,
    lower: Reduced | None = None,
) -> Reduced:
    """Evaluate ``A``, ``M`` and their derivatives up to ``order`` (0 to 3) at ``theta``
    ``(..., n)``, ``n`` the model's number of shape variables.

    ``lower``: an order-1 result of this function at the same ``theta`` (and frame and
    parameters), which keeps its blocks; its orders are reused and only orders 2-3 computed.
    """
    m, fr = resolve_frame(model, frame)
    th = as_shapes(theta, n=m.n_shape)
    p = m.resolve_params(params)
    if order not in (0, 1, 2, 3):
        raise ValueError(f"order must be 0, 1, 2 or 3, got {order!r}")
    if lower is not None and order >= 2:
        if lower.blocks is None:
            raise ValueError("lower must be an order-1 result of reduce (which keeps its "
                             "blocks)")
        return _higher(fr, th, p, lower, order)
    if order >= 1:
        (loc, cpl, shp), (d_loc, d_cpl, d_shp) = fr.inertia_blocks(th, p, (0, 1))
    else:
        ((loc, cpl, shp),) = fr.inertia_blocks(th, p, (0,))
    A = _solve(loc, cpl)
    M = shp - _mm(_t(cpl), A)
    if order == 0:
        return Reduced(A, M)
    loc_j, A_j, cpl_j = loc[..., None, :, :], A[..., None, :, :], cpl[..., None, :, :]
    dA = _solve(loc_j, d_cpl - _mm(d_loc, A_j))
    dM = d_shp - _mm(_t(d_cpl), A_j) - _mm(_t(cpl_j), dA)
    dM = 0.5 * (dM + _t(dM))
    if order == 1:
        return Reduced(A, M, dA, dM, blocks=(loc, cpl, d_loc, d_cpl))
    return _higher(fr, th, p, Reduced(A, M, dA, dM, blocks=(loc, cpl, d_loc, d_cpl)), order)


def _higher(fr: ModelFrame, th: np.ndarray, params, red: Reduced, order: int) -> Reduced:
    """Orders 2 (and 3) on top of an order-1 :class:`Reduced` that kept its blocks."""
    loc = red.blocks[0]
    ddd = None  # the blocks' third derivatives (order 3)
    if order == 3:
        (dd_loc, dd_cpl, dd_shp), ddd = fr.inertia_blocks(th, params, (2, 3))
    else:
        ((dd_loc, dd_cpl, dd_shp),) = fr.inertia_blocks(th, params, (2,))
    if loc.shape[-1] == 1:
        return _higher_scalar(red, dd_loc, dd_cpl, dd_shp, ddd)
    return _higher_general(red, dd_loc, dd_cpl, dd_shp, ddd)


def _higher_general(red: Reduced, dd_loc, dd_cpl, dd_shp, ddd) -> Reduced:
    """Orders 2 and (with the third derivatives of the blocks ``ddd``) 3, any fibre."""
    A, M, dA, dM = red.A, red.M, red.dA, red.dM
    loc, cpl, d_loc, d_cpl = red.blocks
    dA_i = dA[..., :, None, :, :]
    dA_j = dA[..., None, :, :, :]
    dloc_i = d_loc[..., :, None, :, :]
    dloc_j = d_loc[..., None, :, :, :]
    A_ij = A[..., None, None, :, :]
    ddA = _solve(
        loc[..., None, None, :, :],
        dd_cpl - _mm(dd_loc, A_ij) - _mm(dloc_i, dA_j) - _mm(dloc_j, dA_i),
    )
    dcpl_i = d_cpl[..., :, None, :, :]
    dcpl_j = d_cpl[..., None, :, :, :]
    ddM = (
        dd_shp
        - _mm(_t(dd_cpl), A_ij)
        - _mm(_t(dcpl_i), dA_j)
        - _mm(_t(dcpl_j), dA_i)
        - _mm(_t(cpl[..., None, None, :, :]), ddA)
    )
    ddM = 0.5 * (ddM + _t(ddM))
    if ddd is None:
        return Reduced(A, M, dA, dM, ddA, ddM)
    dddA, dddM = _third(loc, cpl, A, d_loc, d_cpl, dA, dd_loc, dd_cpl, ddA, *ddd)
    return Reduced(A, M, dA, dM, ddA, ddM, dddA, dddM)


def _higher_scalar(red: Reduced, dd_loc, dd_cpl, dd_shp, ddd) -> Reduced:
    """:func:`_higher` for a one-dimensional fibre (``I_loc`` scalar, abelian frames): the
    same Leibniz rule on arrays with the fibre axis dropped, with the sums over the
    positions of ``{i, j, k}`` as transposes of one product (far fewer array operations)."""
    A, M, dA, dM = red.A, red.M, red.dA, red.dM
    loc, cpl, d_loc, d_cpl = red.blocks
    L = loc[..., 0, 0][..., None, None, None]
    a, c = A[..., 0, :], cpl[..., 0, :]  # (..., 2)
    da, dc, dL = dA[..., 0, :], d_cpl[..., 0, :], d_loc[..., 0, 0]  # (..., j, 2), (..., j)
    ddc, ddL = dd_cpl[..., 0, :], dd_loc[..., 0, 0]  # (..., i, j, 2), (..., i, j)
    T = dL[..., :, None, None] * da[..., None, :, :]  # dL_i dA_j
    dda = (ddc - ddL[..., None] * a[..., None, None, :] - T - np.swapaxes(T, -3, -2)) / L
    X = dc[..., :, None, :, None] * da[..., None, :, None, :]  # dc_i (p) dA_j (q)
    ddM = (dd_shp - ddc[..., None] * a[..., None, None, None, :] - X - np.swapaxes(X, -4, -3)
           - c[..., None, None, :, None] * dda[..., :, :, None, :])
    ddM = 0.5 * (ddM + _t(ddM))
    ddA = dda[..., None, :]
    if ddd is None:
        return Reduced(A, M, dA, dM, ddA, ddM)
    ddd_loc, ddd_cpl, ddd_shp = ddd
    dddc, dddL = ddd_cpl[..., 0, :], ddd_loc[..., 0, 0]  # (..., i, j, k, 2), (..., i, j, k)
    U = dL[..., :, None, None, None] * dda[..., None, :, :, :]  # dL_i ddA_jk
    W = ddL[..., :, :, None, None] * da[..., None, None, :, :]  # ddL_ij dA_k
    rhs = (dddc - dddL[..., None] * a[..., None, None, None, :]
           - U - np.swapaxes(U, -4, -3) - np.moveaxis(U, -4, -2)  # + dL_j ddA_ik + dL_k ddA_ij
           - W - np.swapaxes(W, -3, -2) - np.moveaxis(W, -2, -4))  # + ddL_ik dA_j + ddL_jk dA_i
    ddda = rhs / L[..., None]
    X3 = dc[..., :, None, None, :, None] * dda[..., None, :, :, None, :]  # dc_i ddA_jk
    Y3 = ddc[..., :, :, None, :, None] * da[..., None, None, :, None, :]  # ddc_ij dA_k
    dddM = (ddd_shp - dddc[..., None] * a[..., None, None, None, None, :]
            - c[..., None, None, None, :, None] * ddda[..., None, :]
            - X3 - np.swapaxes(X3, -5, -4) - np.moveaxis(X3, -5, -3)
            - Y3 - np.swapaxes(Y3, -4, -3) - np.moveaxis(Y3, -3, -5))
    dddM = 0.5 * (dddM + _t(dddM))
    return Reduced(A, M, dA, dM, ddA, ddM, ddda[..., None, :], dddM)


def _d1_at(x: np.ndarray, p: int) -> np.ndarray:
    """A first derivative (axis before the block axes) placed at position ``p`` of (i, j, k)."""
    index = [None, None, None]
    index[p] = slice(None)
    return x[(..., *index, slice(None), slice(None))]


def _d2_at(x: np.ndarray, free: int) -> np.ndarray:
    """A (symmetric) second derivative placed at the two positions of (i, j, k) other than
    ``free``."""
    index = [slice(None), slice(None), slice(None)]
    index[free] = None
    return x[(..., *index, slice(None), slice(None))]


def _third(loc, cpl, A, d_loc, d_cpl, dA, dd_loc, dd_cpl, ddA, ddd_loc, ddd_cpl, ddd_shp):
    """``(d_ijk A, d_ijk M)`` by the Leibniz rule over the subsets of ``{i, j, k}``."""
    lead = (..., None, None, None, slice(None), slice(None))
    rhs = ddd_cpl - _mm(ddd_loc, A[lead])
    for p in range(3):
        # S = {p} with d_{I-S} A the second derivative, and S = I - {p} with d_p A
        rhs = rhs - _mm(_d1_at(d_loc, p), _d2_at(ddA, p)) - _mm(_d2_at(dd_loc, p), _d1_at(dA, p))
    dddA = _solve(loc[lead], rhs)
    dddM = ddd_shp - _mm(_t(ddd_cpl), A[lead]) - _mm(_t(cpl[lead]), dddA)
    for p in range(3):
        dddM = (dddM - _mm(_t(_d1_at(d_cpl, p)), _d2_at(ddA, p))
                - _mm(_t(_d2_at(dd_cpl, p)), _d1_at(dA, p)))
    return dddA, 0.5 * (dddM + _t(dddM))

"""The Hodge-Helmholtz projections behind optimal coordinates, by a spectral Ritz method.

For a one-form (vector field) ``a(q)`` on a region ``Omega`` of shape space, its exact part
is ``grad phi`` with

    phi = argmin  integral_Omega (a - grad phi)^T W (a - grad phi) w dq            (1)

``W(q)`` an inner product on one-forms (identity: Euclidean; ``M^-1``: the reduced metric)
and ``w(q)`` the area density (1, or ``sqrt(det M)``). Its Euler-Lagrange equation is the
Poisson problem ``div(w W grad phi) = div(w W a)`` in ``Omega`` with the natural (Neumann)
boundary condition ``n . w W (grad phi - a) = 0`` on the boundary: the remainder ``a - grad
phi`` is divergence-free and has no flux through the boundary (Hatton & Choset 2011,
"Geometric motion planning: the local connection, Stokes' theorem, and the importance of
coordinate choice"). ``phi`` is fixed up to a constant.

Discretisation: Ritz (Galerkin) on the polynomials of total degree ``<= p`` of
:class:`~geoflap.coordinates.basis.LegendreBasis` over the region's bounding box, the
integral (1) by the region's Gauss rule with ``m`` points per axis. The natural boundary
condition needs no constraint: it comes out of the minimisation. (1) is solved as the
weighted linear least-squares problem it is (by QR, not the normal equations, so the
conditioning is that of the basis, not its square; one factorisation serves every row that
shares the weighting; BLAS on one thread, which on a shared machine is also the fastest).
For analytic ``a`` the
error falls exponentially with ``p`` (measured in docs/coordinates.md).

:func:`coupled_translation` is the SE(2) translation step without Hatton and Choset's
linearisation: it minimises ``integral |A'_v|^2`` over the translation offset exactly (still a
linear least-squares problem; see :mod:`geoflap.coordinates.frame_change`).
"""

from __future__ import annotations

import numpy as np
from threadpoolctl import threadpool_limits

from geoflap.coordinates.basis import LegendreBasis


def _weighting(metric: np.ndarray | None, density: np.ndarray | None, wts: np.ndarray,
               n: int) -> np.ndarray:
    """``L (P, n, n)`` with ``L L^T = w_quad * w(q) * W(q)`` (Cholesky)."""
    if metric is None:
        L = np.broadcast_to(np.eye(n), (len(wts), n, n))
    else:
        L = np.linalg.cholesky(metric)
    scale = wts if density is None else wts * density
    return L * np.sqrt(scale)[:, None, None]


class ExactPart:
    """The least-squares problem (1) for one basis, quadrature and weighting, factorised once
    (economic QR); :meth:`solve` projects any number of fields.

    ``pts (P, n)``, ``wts (P,)``: the region's quadrature; ``metric (P, n, n)``: ``W``
    (``None``: identity); ``density (P,)``: ``w``. The basis should exclude the constant
    (else the problem is singular).
    """

    def __init__(self, basis: LegendreBasis, pts: np.ndarray, wts: np.ndarray,
                 metric: np.ndarray | None = None, density: np.ndarray | None = None) -> None:
        from scipy.linalg import qr

        n = basis.dim
        _, grad = basis.evaluate(pts, order=1)  # (P, n, B)
        self._Lt = np.swapaxes(_weighting(metric, density, wts, n), -1, -2)
        lhs = np.einsum("pij,pjb->pib", self._Lt, grad).reshape(-1, basis.size)
        with threadpool_limits(limits=1, user_api="blas"):
            self._Q, self._R = qr(lhs, mode="economic", check_finite=False)

    def solve(self, field: np.ndarray) -> np.ndarray:
        """Coefficients ``(B,)`` (or ``(B, F)``) of ``phi`` for ``field (P, n)`` (or ``(P, n,
        F)``)."""
        from scipy.linalg import solve_triangular

        rhs = np.einsum("pij,pj...->pi...", self._Lt, field)
        rhs = rhs.reshape((-1,) + field.shape[2:])
        with threadpool_limits(limits=1, user_api="blas"):
            return solve_triangular(self._R, self._Q.T @ rhs, check_finite=False)


def potential(
    basis: LegendreBasis,
    pts: np.ndarray,
    wts: np.ndarray,
    field: np.ndarray,
    metric: np.ndarray | None = None,
    density: np.ndarray | None = None,
) -> np.ndarray:
    """Coefficients ``c (B,)`` of the exact part ``grad phi`` of ``field (P, n)`` by (1) (see
    :class:`ExactPart`)."""
    return ExactPart(basis, pts, wts, metric, density).solve(field)


def coupled_translation(
    basis: LegendreBasis,
    pts: np.ndarray,
    wts: np.ndarray,
    a_v: np.ndarray,
    a_w: np.ndarray,
    metric: np.ndarray | None = None,
    density: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients of ``p = (p_x, p_y)`` minimising ``integral |a_v + a_w J p - grad p|^2``
    (weighted as in (1)), ``J p = (-p_y, p_x)``.

    ``a_v (P, 2, n)``: the translational rows; ``a_w (P, n)``: the rotational row. The
    constant is part of the basis here: unless ``a_w`` is exact, ``grad - a_w J`` has no
    kernel and the offset's constant part is fixed by the minimisation too.
    """
    from scipy.linalg import lstsq

    n = basis.dim
    val, grad = basis.evaluate(pts, order=1)  # (P, B), (P, n, B)
    L = _weighting(metric, density, wts, n)
    Lt = np.swapaxes(L, -1, -2)
    B = basis.size
    # residual rows: x: a_vx - a_w p_y - grad p_x ; y: a_vy + a_w p_x - grad p_y
    K = np.zeros((len(pts), 2, n, 2 * B))
    K[:, 0, :, :B] = grad
    K[:, 0, :, B:] = a_w[:, :, None] * val[:, None, :]
    K[:, 1, :, :B] = -a_w[:, :, None] * val[:, None, :]
    K[:, 1, :, B:] = grad
    lhs = np.einsum("pij,prjb->prib", Lt, K).reshape(-1, 2 * B)
    rhs = np.einsum("pij,prj->pri", Lt, a_v).reshape(-1)
    with threadpool_limits(limits=1, user_api="blas"):
        coef, *_ = lstsq(lhs, rhs, lapack_driver="gelsy", check_finite=False)
    return coef[:B], coef[B:]

"""Metric stretch: shape space drawn so that the reduced metric looks as Euclidean as a plane
drawing allows.

Method (an isometric-as-possible mesh relaxation): a grid of ``n x n`` nodes over a box of
shape space, joined by its horizontal, vertical and both diagonal edges (so every cell is
braced). Each edge ``e = (i, j)`` gets its metric length ``L_e = integral_0^1 sqrt(dq^T M(q_i
+ s dq) dq) ds``, ``dq = q_j - q_i`` (3-point Gauss-Legendre), the length of the straight
segment in the metric ``M``. The embedding ``x_i in R^2`` minimises the relative length error

    sum_e ((|x_i - x_j| - L_e) / L_e)^2

(``scipy.optimize.least_squares``, trust-region reflective with the exact sparse Jacobian),
starting from the linear map ``x = L_c^T (q - q_c)`` of the metric at the centre, ``M(q_c) =
L_c L_c^T``; the result is centred and rotated to best match that start (the energy does not
see rigid motions). Distortion: the relative edge-length errors ``|x_i - x_j| / L_e - 1``
(their RMS and maximum). A flat metric has a zero-energy embedding: for a constant metric it
is exact (distortion at rounding); for a non-constant flat metric the straight segments are
not geodesics and the distortion falls as ``h^2`` with the mesh size (tests). A curved metric
(Gaussian curvature ``K != 0``) cannot be drawn isometrically; the distortion left says by
how much.

Units: ``M`` is an inertia per rad^2, so stretched lengths are ``sqrt(M) rad``; with the paper's
units (``a = rho_f = 1``) that is ``sqrt(rho_f a^4)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from geoflap.coordinates.domain import Box


@dataclass(frozen=True)
class Stretch:
    """A metric-stretch embedding of a grid over a box.

    ``axes``: the grid's coordinates per shape variable (two arrays of length ``n``);
    ``x (n, n, 2)``: the embedded node ``(i, j)`` of shape ``(axes[0][i], axes[1][j])``;
    ``edges (E, 2)``: flat node indices; ``lengths (E,)``: metric lengths; ``embedded (E,)``.
    """

    axes: tuple[np.ndarray, np.ndarray]
    x: np.ndarray
    edges: np.ndarray
    lengths: np.ndarray
    embedded: np.ndarray
    iterations: int

    @property
    def relative_errors(self) -> np.ndarray:
        return self.embedded / self.lengths - 1.0

    def distortion(self) -> dict[str, float]:
        """RMS and maximum relative edge-length error of the embedding."""
        r = self.relative_errors
        return {"rms": float(np.sqrt(np.mean(r * r))), "max": float(np.max(np.abs(r)))}

    def map(self, q: np.ndarray) -> np.ndarray:
        """Stretched coordinates ``(..., 2)`` of shapes ``q (..., 2)`` inside the box (the
        interpolating bicubic spline of the node positions)."""
        from scipy.interpolate import RectBivariateSpline

        q = np.asarray(q, dtype=float)
        lo = np.array([self.axes[0][0], self.axes[1][0]])
        hi = np.array([self.axes[0][-1], self.axes[1][-1]])
        if np.any(q < lo - 1e-9) or np.any(q > hi + 1e-9):
            raise ValueError(f"shapes must lie in the stretched box {lo.tolist()} to "
                             f"{hi.tolist()}")
        k = min(3, len(self.axes[0]) - 1)
        out = [RectBivariateSpline(*self.axes, self.x[..., c], kx=k, ky=k, s=0)(
            q[..., 0], q[..., 1], grid=False) for c in range(2)]
        return np.stack(out, axis=-1)


def grid_edges(n1: int, n2: int) -> np.ndarray:
    """Edges ``(E, 2)`` of the braced grid: node ``(i, j)`` is ``i * n2 + j``."""
    idx = np.arange(n1 * n2).reshape(n1, n2)
    pairs = [
        (idx[:-1, :], idx[1:, :]),
        (idx[:, :-1], idx[:, 1:]),
        (idx[:-1, :-1], idx[1:, 1:]),
        (idx[1:, :-1], idx[:-1, 1:]),
    ]
    return np.concatenate([np.stack([a.ravel(), b.ravel()], axis=-1) for a, b in pairs])


def edge_lengths(metric: Callable[[np.ndarray], np.ndarray], qa: np.ndarray, qb: np.ndarray,
                 points: int = 3) -> np.ndarray:
    """Metric length of the straight segments ``qa -> qb`` ``(E,)`` (Gauss-Legendre)."""
    x, w = np.polynomial.legendre.leggauss(points)
    s, w = 0.5 * (x + 1.0), 0.5 * w
    d = qb - qa
    pts = qa[:, None, :] + s[:, None] * d[:, None, :]
    M = metric(pts)  # (E, points, 2, 2)
    speed = np.sqrt(np.einsum("ei,epij,ej->ep", d, M, d))
    return speed @ w


def metric_stretch(
    metric: Callable[[np.ndarray], np.ndarray],
    box: Box,
    n: int = 41,
    start: str = "centre",
) -> Stretch:
    """The isometric-as-possible embedding of the ``n x n`` braced grid over ``box`` for the
    metric ``metric(q) -> (..., 2, 2)`` (see the module docstring).

    ``start``: ``"centre"`` (the linear map of the metric at the box's centre) or
    ``"identity"`` (``x = q``; used by the tests to show the relaxation finds the isometry).
    """
    from scipy.optimize import least_squares
    from scipy.sparse import csr_matrix

    if box.dim != 2:
        raise ValueError(f"metric stretch draws a 2-D shape space, got a {box.dim}-D box")
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 3:
        raise ValueError(f"n (grid nodes per axis) must be an integer >= 3, got {n!r}")
    if start not in ("centre", "identity"):
        raise ValueError(f"start must be 'centre' or 'identity', got {start!r}")
    axes = (np.linspace(box.lo[0], box.hi[0], n), np.linspace(box.lo[1], box.hi[1], n))
    q = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    edges = grid_edges(n, n)
    L = edge_lengths(metric, q[edges[:, 0]], q[edges[:, 1]])
    if not np.all(np.isfinite(L)) or np.any(L <= 0):
        raise ValueError("the metric gave a non-positive or non-finite edge length; it must "
                         "be positive definite on the box")
    qc = box.centroid
    if start == "centre":
        Lc = np.linalg.cholesky(metric(qc[None])[0])
        x0 = (q - qc) @ Lc
    else:
        x0 = q - qc
    E = len(edges)
    rows = np.repeat(np.arange(E), 4)

    def residual(z: np.ndarray) -> np.ndarray:
        x = z.reshape(-1, 2)
        d = x[edges[:, 0]] - x[edges[:, 1]]
        return np.linalg.norm(d, axis=-1) / L - 1.0

    def jacobian(z: np.ndarray) -> csr_matrix:
        x = z.reshape(-1, 2)
        d = x[edges[:, 0]] - x[edges[:, 1]]
        u = d / (np.linalg.norm(d, axis=-1) * L)[:, None]
        cols = np.stack([2 * edges[:, 0], 2 * edges[:, 0] + 1, 2 * edges[:, 1],
                         2 * edges[:, 1] + 1], axis=-1).ravel()
        vals = np.concatenate([u, -u], axis=-1).ravel()
        return csr_matrix((vals, (rows, cols)), shape=(E, z.size))

    sol = least_squares(residual, x0.ravel(), jac=jacobian, method="trf", tr_solver="lsmr",
                        ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=200)
    x = sol.x.reshape(-1, 2)
    # centre and rotate (orthogonal Procrustes, no reflection) onto the start
    x = x - x.mean(axis=0)
    ref = x0 - x0.mean(axis=0)
    U, _, Vt = np.linalg.svd(x.T @ ref)
    R = U @ Vt
    if np.linalg.det(R) < 0:
        U[:, -1] *= -1
        R = U @ Vt
    x = x @ R
    d = x[edges[:, 0]] - x[edges[:, 1]]
    return Stretch(axes, x.reshape(n, n, 2), edges, L, np.linalg.norm(d, axis=-1), sol.nfev)

"""Metric stretch: shape space drawn so that the reduced metric looks as Euclidean as a plane
drawing allows.

Method (as-rigid-as-possible flattening, Sorkine & Alexa 2007, in the metric): a grid of
``n x n`` nodes over a box of shape space, two triangles per cell. Each triangle ``t`` has
its planar flattening ``u`` with the metric lengths of its three edges (law of cosines; the
lengths as below). The drawing ``x_i in R^2`` minimises

    sum_t sum_(edges ab of t) |x_a - x_b - R_t (u_a - u_b)|^2

over the nodes and one rotation ``R_t`` per triangle, by alternating the best rotations
(polar decomposition, reflections excluded, so triangles are not turned over) with the
linear least-squares solve for ``x`` (one sparse LU, the centre node held). The start is the
linear map of the metric at the centre (or classical MDS of graph distances). A pure
edge-length fit was tried first: it folds chain3's drawing over itself in the strongly
curved middle band (17% of the cells of a 41 x 41 grid turned over, against 0.1% here).

Distortion: for the braced grid's edges (horizontal, vertical, both diagonals) with metric
lengths ``L_e = integral_0^1 sqrt(dq^T M(q_i + s dq) dq) ds`` (3-point Gauss-Legendre), the
relative errors ``|x_i - x_j| / L_e - 1`` (RMS and maximum), and the fraction of grid cells
the drawing turns over (``folded``). A flat metric has an exact drawing: for a constant
metric the method finds it (distortion at rounding); for a non-constant flat metric the
straight edges are not geodesics and the distortion falls as ``h^2`` (tests). A curved
metric (Gaussian curvature ``K != 0``) cannot be drawn isometrically; the
distortion left says by how much.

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
        """RMS and maximum relative edge-length error of the embedding, and the fraction of
        grid cells whose orientation it reverses (``folded``)."""
        r = self.relative_errors
        x = self.x
        e1 = x[1:, :-1] - x[:-1, :-1]
        e2 = x[:-1, 1:] - x[:-1, :-1]
        det = e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0]
        folded = float(np.mean(det * np.sign(np.sum(det)) <= 0))
        return {"rms": float(np.sqrt(np.mean(r * r))), "max": float(np.max(np.abs(r))),
                "folded": folded}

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


def _classical_mds(edges: np.ndarray, lengths: np.ndarray, count: int) -> np.ndarray:
    """Planar classical MDS ``(count, 2)`` of the shortest-path distances of the mesh."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import shortest_path

    graph = csr_matrix((lengths, (edges[:, 0], edges[:, 1])), shape=(count, count))
    D = shortest_path(graph, method="D", directed=False)
    D2 = D * D
    B = -0.5 * (D2 - D2.mean(axis=0) - D2.mean(axis=1)[:, None] + D2.mean())
    w, V = np.linalg.eigh(B)
    return V[:, -2:] * np.sqrt(np.maximum(w[-2:], 0.0))


def _flattened_edges(lengths: np.ndarray) -> np.ndarray:
    """Edge vectors ``(T, 3, 2)`` (a->b, b->c, c->a, as ``u_a - u_b``) of the planar triangles
    with side lengths ``lengths (T, 3)`` = ``(|ab|, |bc|, |ca|)``, counter-clockwise (law of
    cosines: ``a = 0``, ``b = (|ab|, 0)``)."""
    lab, lbc, lca = lengths.T
    cx = (lab**2 + lca**2 - lbc**2) / (2 * lab)
    cy = np.sqrt(np.maximum(lca**2 - cx**2, 0.0))
    a = np.zeros((len(lab), 2))
    b = np.stack([lab, np.zeros_like(lab)], -1)
    c = np.stack([cx, cy], -1)
    return np.stack([a - b, b - c, c - a], axis=1)


def grid_triangles(n1: int, n2: int) -> np.ndarray:
    """Two triangles ``(2 (n1-1)(n2-1), 3)`` per grid cell, counter-clockwise in ``q``."""
    idx = np.arange(n1 * n2).reshape(n1, n2)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[:-1, 1:], idx[1:, 1:]
    return np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3),
                           np.stack([a, d, c], -1).reshape(-1, 3)])


def metric_stretch(
    metric: Callable[[np.ndarray], np.ndarray],
    box: Box,
    n: int = 41,
    start: str = "centre",
    iterations: int = 500,
    tol: float = 1e-11,
) -> Stretch:
    """The as-rigid-as-possible embedding of the ``n x n`` grid over ``box`` for the metric
    ``metric(q) -> (..., 2, 2)`` (see the module docstring).

    ``start``: ``"centre"`` (the linear map ``x = (q - q_c) L_c`` of the metric at the box's
    centre, ``M(q_c) = L_c L_c^T``), ``"mds"`` (classical MDS of the mesh's graph distances)
    or ``"identity"`` (``x = q``; the tests use it to show that the iteration finds the
    isometry). ``iterations``: most local/global steps; they stop when no node moves by more
    than ``tol`` times the drawing's size.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.linalg import splu

    if box.dim != 2:
        raise ValueError(f"metric stretch draws a 2-D shape space, got a {box.dim}-D box")
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 3:
        raise ValueError(f"n (grid nodes per axis) must be an integer >= 3, got {n!r}")
    if start not in ("mds", "centre", "identity"):
        raise ValueError(f"start must be 'mds', 'centre' or 'identity', got {start!r}")
    axes = (np.linspace(box.lo[0], box.hi[0], n), np.linspace(box.lo[1], box.hi[1], n))
    q = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    N = len(q)
    edges = grid_edges(n, n)
    L = edge_lengths(metric, q[edges[:, 0]], q[edges[:, 1]])
    if not np.all(np.isfinite(L)) or np.any(L <= 0):
        raise ValueError("the metric gave a non-positive or non-finite edge length; it must "
                         "be positive definite on the box")
    tri = grid_triangles(n, n)
    pairs = np.array([[0, 1], [1, 2], [2, 0]])
    ia, ib = tri[:, pairs[:, 0]], tri[:, pairs[:, 1]]  # (T, 3)
    du = _flattened_edges(edge_lengths(metric, q[ia.ravel()], q[ib.ravel()]).reshape(-1, 3))
    # global step: minimise sum ||x_a - x_b - R_t du||^2 with the centre node held fixed
    pin = (n // 2) * n + n // 2
    m = ia.size
    D = coo_matrix((np.concatenate([np.ones(m), -np.ones(m)]),
                    (np.tile(np.arange(m), 2), np.concatenate([ia.ravel(), ib.ravel()]))),
                   shape=(m, N)).tocsr()  # edge occurrence -> x_a - x_b
    K = (D.T @ D).tocsr()
    keep = np.setdiff1d(np.arange(N), [pin])
    lu = splu(K[keep][:, keep].tocsc())
    qc = q[pin]
    if start == "mds":
        x = _classical_mds(edges, L, N)
    elif start == "centre":
        x = (q - qc) @ np.linalg.cholesky(metric(qc[None])[0])
    else:
        x = q - qc
    x0 = x - x[pin]
    x = x0.copy()
    scale = float(np.ptp(x0, axis=0).max()) or 1.0
    done = 0
    for step_count in range(1, iterations + 1):
        done = step_count
        # local step: the best rotation of each triangle's flattening onto its drawing
        dx = x[ia] - x[ib]
        S = np.einsum("tei,tej->tij", dx, du)
        U, _, Vt = np.linalg.svd(S)
        flip = np.sign(np.linalg.det(U @ Vt))
        U[:, :, 1] *= flip[:, None]
        R = U @ Vt
        target = np.einsum("tij,tej->tei", R, du)  # (T, 3, 2)
        rhs = D.T @ target.reshape(-1, 2)
        new = np.zeros((N, 2))
        new[keep] = lu.solve(rhs[keep])
        step = float(np.abs(new - x).max())
        x = new
        if step <= tol * scale:
            break
    # rotate (orthogonal Procrustes, no reflection) onto the start for a stable picture
    U, _, Vt = np.linalg.svd(x.T @ x0)
    if np.linalg.det(U @ Vt) < 0:
        U[:, -1] *= -1
    x = x @ (U @ Vt)
    d = x[edges[:, 0]] - x[edges[:, 1]]
    return Stretch(axes, x.reshape(n, n, 2), edges, L, np.linalg.norm(d, axis=-1), done)

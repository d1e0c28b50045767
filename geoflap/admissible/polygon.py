"""Admissible shapes: convex polygons of shapes, and the admissibility of a whole curve.

Notation (docs/physics.md, "Admissible shapes"): a shape is ``theta = (theta1, theta2)``, arrays of
shapes have a last axis of length 2, ``(..., 2)``.

Polygons
--------
A :class:`Polygon` is a bounded convex polygon ``{theta : G theta <= h}`` with ``G (m, 2)``
(rows of unit length, so ``h_i - G_i theta`` is the Euclidean distance to edge line ``i``),
``h (m,)`` and its ``m`` vertices ``(m, 2)`` counter-clockwise; edge ``i`` runs from vertex
``i`` to vertex ``i + 1`` and is row ``i``. The paper's default is :func:`diamond`
``|theta1| + |theta2| <= pi``; :func:`thin_link_set` is the exact collision-free set of the
flapper with thin links, the hexagon ``|theta1|, |theta2|, |theta1 + theta2| <= pi``.

Curves
------
A stroke's samples mean their trigonometric interpolant; :meth:`Polygon.curve_violation`
is the largest violation over that whole curve (see its docstring for the bound that decides
which strokes need a closer look). Every region (:class:`Region`) names the unit of its
violation.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from geoflap.geometry import continuous
from geoflap.geometry.reduction import as_shapes

__all__ = [
    "Polygon",
    "Region",
    "box",
    "diamond",
    "parse_polygon",
    "thin_link_set",
]

#: Curves are sampled at this multiple of their sample count before local refinement.
CURVE_OVERSAMPLING = 8


class Region(Protocol):
    """An admissible set of shapes, as the evaluator and the optimiser use it.

    ``violation(theta) (...)``: how far shapes ``(..., 2)`` are outside (0 inside), in
    ``violation_unit``; ``curve_violation(samples) (B,)``: the largest violation over the
    trigonometric interpolant of each stroke ``(B, N, 2)``.
    """

    violation_unit: str

    def violation(self, theta) -> np.ndarray: ...

    def curve_violation(self, samples: np.ndarray, rfft: np.ndarray | None = None
                        ) -> np.ndarray: ...


# Relative tolerance of the polygon geometry (collinearity, feasibility), times the size.
_RTOL = 1e-9


def _readonly(arr: np.ndarray) -> np.ndarray:
    out = np.array(arr, dtype=float, copy=True)
    out.setflags(write=False)
    return out


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _lhs(G: np.ndarray, theta: np.ndarray) -> np.ndarray:
    # Elementwise (no BLAS/FMA), so a vertex v with h_i = G_i v evaluates exactly to h_i.
    return theta[..., None, 0] * G[:, 0] + theta[..., None, 1] * G[:, 1]


def _finite_array(value, name: str, shape_text: str, ndim: int) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be an array of numbers {shape_text}, got {value!r}") from exc
    if arr.ndim != ndim:
        raise ValueError(f"{name} must have shape {shape_text}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise ValueError(f"{name} must be finite; entry {bad} is {arr[bad]}")
    return arr


def _clean_ring(v: np.ndarray, tol: float) -> np.ndarray:
    """Drop repeated consecutive vertices (and a repeated closing vertex)."""
    keep = []
    for p in v:
        if not keep or np.max(np.abs(p - keep[-1])) > tol:
            keep.append(p)
    while len(keep) > 1 and np.max(np.abs(keep[0] - keep[-1])) <= tol:
        keep.pop()
    return np.array(keep).reshape(-1, 2)


def _canonical_start(v: np.ndarray, tol: float) -> np.ndarray:
    """Rotate a CCW ring to start at its lowest (then leftmost) vertex."""
    low = np.flatnonzero(v[:, 1] <= v[:, 1].min() + tol)
    start = low[np.argmin(v[low, 0])]
    return np.roll(v, -start, axis=0)


def _edges(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit outward normals and offsets of the edges of a CCW ring."""
    e = np.roll(v, -1, axis=0) - v
    n = np.stack([e[:, 1], -e[:, 0]], axis=-1) / np.hypot(e[:, 0], e[:, 1])[:, None]
    return n, _edge_offsets(n, v)


def _edge_offsets(G: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``h_i`` such that both end points of edge ``i`` satisfy ``G_i v <= h_i`` exactly in
    floating point (same arithmetic as :func:`_lhs`)."""
    w = np.roll(v, -1, axis=0)
    return np.maximum(v[:, 0] * G[:, 0] + v[:, 1] * G[:, 1], w[:, 0] * G[:, 0] + w[:, 1] * G[:, 1])


@dataclass(frozen=True, eq=False)
class Polygon:
    """Bounded convex polygon ``{theta : G theta <= h}`` of admissible shapes.

    ``G (m, 2)`` has unit rows (normalised here if needed), ``h (m,)``, ``vertices (m, 2)``
    counter-clockwise; row ``i`` is the edge from vertex ``i`` to ``i + 1``. All three are
    read-only copies. Build one with :meth:`from_vertices`, :meth:`from_inequalities`,
    :func:`diamond`, :func:`thin_link_set`, :func:`box` or :func:`parse_polygon`; the direct
    constructor checks that the three arrays describe the same polygon.
    """

    G: np.ndarray
    h: np.ndarray
    vertices: np.ndarray

    def __post_init__(self) -> None:
        G = _finite_array(self.G, "G", "(m, 2)", 2)
        h = _finite_array(self.h, "h", "(m,)", 1)
        v = _finite_array(self.vertices, "vertices", "(m, 2)", 2)
        m = len(v)
        if G.shape[1:] != (2,) or v.shape[1:] != (2,):
            raise ValueError(f"G and vertices must have shape (m, 2), got {G.shape} and "
                             f"{v.shape}")
        if not len(G) == len(h) == m or m < 3:
            raise ValueError(
                f"G, h and vertices must have the same number m >= 3 of rows, got "
                f"{len(G)}, {len(h)}, {m}; build polygons with Polygon.from_vertices or "
                f"Polygon.from_inequalities"
            )
        norm = np.hypot(G[:, 0], G[:, 1])
        if np.any(norm == 0):
            raise ValueError(f"G has a zero row {int(np.argmin(norm))}")
        G, h = G / norm[:, None], h / norm
        scale = 1.0 + float(np.max(np.abs(v)))
        tol = _RTOL * scale
        turns = _cross(np.roll(v, -1, axis=0) - v, np.roll(v, -2, axis=0) - np.roll(v, -1, axis=0))
        if np.any(turns <= 0):
            raise ValueError("vertices must be strictly convex and counter-clockwise; use "
                             "Polygon.from_vertices(vertices) to order and check them")
        slack = _lhs(G, v) - h  # (m vertices, m rows)
        if np.any(slack > tol):
            raise ValueError("some vertex violates G theta <= h; use Polygon.from_vertices or "
                             "Polygon.from_inequalities to build consistent arrays")
        idx = np.arange(m)
        if np.any(np.abs(slack[idx, idx]) > tol) or np.any(np.abs(slack[(idx + 1) % m, idx]) > tol):
            raise ValueError("row i of (G, h) must be the edge from vertex i to vertex i + 1; "
                             "use Polygon.from_vertices or Polygon.from_inequalities")
        object.__setattr__(self, "G", _readonly(G))
        object.__setattr__(self, "h", _readonly(h))
        object.__setattr__(self, "vertices", _readonly(v))

    # -- constructors -------------------------------------------------------------------------
    @classmethod
    def from_vertices(cls, vertices) -> Polygon:
        """Polygon from its vertices listed in order around the boundary (either direction).

        A repeated closing vertex and repeated consecutive vertices are dropped, as are
        vertices lying on an edge (the set is unchanged). Raises ``ValueError`` for fewer than
        3 distinct vertices, zero area, NaN/inf, a non-convex or self-intersecting ring.
        """
        v = _finite_array(vertices, "vertices", "(m, 2) with m >= 3", 2)
        if v.shape[1] != 2:
            raise ValueError(f"vertices must have shape (m, 2), got shape {v.shape}")
        scale = 1.0 + float(np.max(np.abs(v))) if v.size else 1.0
        tol = _RTOL * scale
        v = _clean_ring(v, tol)
        if len(v) < 3:
            raise ValueError(f"a polygon needs at least 3 distinct vertices, got {len(v)}: "
                             f"{v.tolist()}")
        centred = v - v.mean(axis=0)
        if np.linalg.svd(centred, compute_uv=False)[-1] <= tol:
            raise ValueError(f"vertices {v.tolist()} are collinear: the polygon has zero area")
        area2 = float(np.sum(_cross(v, np.roll(v, -1, axis=0))))
        if abs(area2) <= tol * scale:
            raise ValueError(f"vertices {v.tolist()} enclose zero signed area: list the "
                             f"vertices of a convex polygon in order around its boundary")
        if area2 < 0:
            v = v[::-1]
        # Drop vertices on an edge (collinear with their neighbours), repeatedly.
        while True:
            e_in = v - np.roll(v, 1, axis=0)
            e_out = np.roll(v, -1, axis=0) - v
            turn = _cross(e_in, e_out)
            # distance from the vertex to the chord joining its neighbours <= tol
            flat = np.abs(turn) <= tol * np.hypot(*(e_in + e_out).T)
            # a vertex where the ring doubles back on itself is not "flat": it is non-convex
            flat &= np.sum(e_in * e_out, axis=-1) > 0
            if not np.any(flat) or len(v) - np.count_nonzero(flat) < 3:
                break
            v = v[~flat]
        e_in = v - np.roll(v, 1, axis=0)
        e_out = np.roll(v, -1, axis=0) - v
        turn = _cross(e_in, e_out)
        bad = np.flatnonzero(turn <= 0)
        if bad.size:
            raise ValueError(
                f"vertices must form a convex polygon listed in order around its boundary; "
                f"the turn at vertex {v[bad[0]].tolist()} is reflex (or the ring doubles back) "
                f"(vertices {v.tolist()})"
            )
        winding = float(np.sum(np.arctan2(turn, np.sum(e_in * e_out, axis=-1)))) / (2 * math.pi)
        if abs(winding - 1.0) > 1e-6:
            raise ValueError(
                f"vertices wind {winding:.3g} times around the polygon (self-intersecting "
                f"ring): list the vertices of a convex polygon in order, got {v.tolist()}"
            )
        v = _canonical_start(v, tol) + 0.0  # (+ 0.0 turns -0.0 into 0.0)
        G, h = _edges(v)
        return cls(G, h, v)

    @classmethod
    def from_inequalities(cls, G, h) -> Polygon:
        """Polygon ``{theta : G theta <= h}``; rows are normalised and redundant rows dropped
        (including zero rows ``0 <= h_i`` with ``h_i >= 0``).

        Raises ``ValueError`` when the set is unbounded, empty or of zero area, or for
        NaN/inf or mismatched shapes (``G (m, 2)``, ``h (m,)``).
        """
        G = _finite_array(G, "G", "(m, 2)", 2)
        h = _finite_array(h, "h", "(m,)", 1)
        if G.shape[1] != 2 or len(G) != len(h):
            raise ValueError(f"G must have shape (m, 2) and h shape (m,), got {G.shape} and "
                             f"{h.shape}")
        norm = np.hypot(G[:, 0], G[:, 1])
        zero = norm == 0
        if np.any(zero & (h < 0)):
            i = int(np.flatnonzero(zero & (h < 0))[0])
            raise ValueError(f"the inequalities are empty: row {i} reads 0 <= {h[i]}")
        G, h = G[~zero] / norm[~zero, None], h[~zero] / norm[~zero]
        angles = np.sort(np.arctan2(G[:, 1], G[:, 0]))
        if len(angles) < 3:
            raise ValueError(f"G theta <= h with {len(angles)} non-zero row(s) is unbounded; a "
                             f"polygon needs at least 3 rows")
        gaps = np.diff(np.concatenate([angles, angles[:1] + 2 * math.pi]))
        k = int(np.argmax(gaps))
        if gaps[k] >= math.pi - 1e-12:
            mid = angles[k] + gaps[k] / 2
            dx, dy = (round(f(mid), 12) + 0.0 for f in (math.cos, math.sin))
            raise ValueError(
                f"G theta <= h is unbounded: no row limits the direction ({dx:.3g}, {dy:.3g}); "
                f"add a row g with g . direction > 0"
            )
        scale = 1.0 + float(np.max(np.abs(h)))
        tol = _RTOL * scale
        i, j = np.triu_indices(len(G), k=1)
        det = _cross(G[i], G[j])
        ok = np.abs(det) > 1e-12
        i, j, det = i[ok], j[ok], det[ok]
        pts = np.stack([(h[i] * G[j, 1] - h[j] * G[i, 1]) / det,
                        (G[i, 0] * h[j] - G[j, 0] * h[i]) / det], axis=-1)
        pts = pts[np.all(_lhs(G, pts) - h <= tol, axis=-1)]
        if len(pts) == 0:
            raise ValueError("the inequalities G theta <= h have no common solution (empty "
                             "polygon)")
        centre = pts.mean(axis=0)
        order = np.argsort(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))
        v = _clean_ring(pts[order], tol)
        if len(v) < 3 or abs(float(np.sum(_cross(v, np.roll(v, -1, axis=0))))) <= tol * scale:
            raise ValueError(f"the inequalities G theta <= h only allow a point or a segment "
                             f"(zero area): {v.tolist()}")
        poly = cls.from_vertices(v)
        # Keep the caller's rows for the edges (exact offsets), when they match.
        Gs, hs = np.array(poly.G), np.array(poly.h)
        vs = poly.vertices
        slack = np.abs(_lhs(G, vs) - h)  # (m vertices, rows)
        for e in range(len(vs)):
            active = (slack[e] <= tol) & (slack[(e + 1) % len(vs)] <= tol)
            cand = np.flatnonzero(active & (G @ Gs[e] > 1 - 1e-9))
            if cand.size:
                Gs[e], hs[e] = G[cand[0]], h[cand[0]]
        return cls(Gs, np.maximum(hs, _edge_offsets(Gs, vs)), vs)

    # -- queries ------------------------------------------------------------------------------
    def inequalities(self) -> tuple[np.ndarray, np.ndarray]:
        """``(G, h)`` with unit rows, one per edge (writable copies)."""
        return np.array(self.G), np.array(self.h)

    @property
    def area(self) -> float:
        """Area (shoelace formula)."""
        v = self.vertices
        return 0.5 * float(np.sum(_cross(v, np.roll(v, -1, axis=0))))

    def contains(self, theta, tol: float = 0.0) -> np.ndarray:
        """``(...,)`` bool: ``G theta <= h + tol`` (``tol`` a distance) for shapes ``(..., 2)``."""
        t = as_shapes(theta)
        return np.all(_lhs(self.G, t) - self.h <= tol, axis=-1)

    def violation(self, theta) -> np.ndarray:
        """``(...,)``: ``max_i (G theta - h)_i`` clipped at 0, i.e. the distance to the most
        violated edge line (0 inside). It is the Euclidean distance to the polygon where one
        inequality is violated, and a lower bound on it near a vertex."""
        t = as_shapes(theta)
        # one edge at a time: no (..., m) temporary (this runs on every sample of a batch)
        out = np.zeros(t.shape[:-1])
        for (g1, g2), hi in zip(self.G, self.h, strict=True):
            np.maximum(out, t[..., 0] * g1 + t[..., 1] * g2 - hi, out=out)
        return out

    @property
    def violation_unit(self) -> str:
        """The unit of :meth:`violation`."""
        return ("rad (Euclidean distance to the most violated edge line; for the diamond "
                "the L1 excess |theta1| + |theta2| - pi divided by sqrt 2)")

    def curve_violation(self, samples: np.ndarray, rfft: np.ndarray | None = None
                        ) -> np.ndarray:
        """Largest :meth:`violation` over the trigonometric interpolant of each stroke
        ``samples (..., N, 2)`` -> ``(...)``, rad: never above the true maximum, and equal to
        it to rounding once Newton has converged (tested to ``1e-9`` against dense sampling
        and Brent's method). ``rfft``: the samples' ``np.fft.rfft`` along the sample axis, if
        already computed.

        Each edge function ``f_i(t) = G_i theta(t) - h_i`` is a trigonometric polynomial with
        ``|f_i''| <= B = sum_m (2 pi m)^2 |C_m|`` (``C_m`` the interpolant's coefficients, period
        1), so on a grid of spacing ``1/P`` its maximum exceeds the grid maximum by at most
        ``B / (8 P^2)`` (Taylor about the maximiser, where ``f_i' = 0``). Strokes proven
        inside by this bound on their own samples (``P = N``) cost nothing more; the others
        are sampled at ``P = CURVE_OVERSAMPLING N`` and every grid point within the bound of
        the best is refined by Newton's method on ``f_i' = 0`` inside its grid cell.
        """
        th = np.asarray(samples, dtype=float)
        shape, n = th.shape[:-2], th.shape[-2]
        flat = th.reshape(-1, n, 2)
        raw = np.fft.rfft(flat, axis=-2) if rfft is None else rfft.reshape(-1, *rfft.shape[-2:])
        C = np.abs(raw) / n
        C[:, 1:(n + 1) // 2] *= 2.0  # the modes 0 < m < N/2 carry +m and -m
        m = np.arange(C.shape[1])
        B = np.einsum("m,bm->b", (2 * np.pi * m) ** 2, np.hypot(C[..., 0], C[..., 1]))
        node = np.full(flat.shape[:-1], -np.inf)
        for (g1, g2), hi in zip(self.G, self.h, strict=True):  # no (b, N, m) temporary
            np.maximum(node, flat[..., 0] * g1 + flat[..., 1] * g2 - hi, out=node)
        node = node.max(axis=-1)
        out = np.zeros(flat.shape[0])
        near = np.nonzero(node + B / (8.0 * n * n) > 0)[0]
        if near.size:
            out[near] = np.maximum(self._refined_max(flat[near], B[near]), 0.0)
        return out.reshape(shape)

    def curve_rows(self, n: int, oversampling: int = 4) -> tuple[np.ndarray, np.ndarray]:
        """The polygon at ``P = oversampling * n`` points of the interpolant, linear in the
        nodes: ``A (P m, n, 2)`` and ``b (P m,)`` with ``sum_k A[r, k] . theta_k <= b[r]``.

        Between those points the curve can exceed them by at most :meth:`curve_margin`, so
        ``b - curve_margin`` makes the linear rows a proof of admissibility.
        """
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ValueError(f"n must be a positive integer (nodes), got {n!r}")
        if isinstance(oversampling, bool) or not isinstance(oversampling, int) \
                or oversampling < 1:
            raise ValueError(f"oversampling must be an integer >= 1, got {oversampling!r}")
        L = continuous.interpolation_matrix(n, oversampling * n)  # (P, n)
        A = L[:, None, :, None] * self.G[None, :, None, :]  # (P, m, n, 2)
        b = np.broadcast_to(self.h, (L.shape[0], self.h.size))
        return A.reshape(-1, n, 2), b.reshape(-1).copy()

    @staticmethod
    def curve_margin(samples: np.ndarray, points: int) -> np.ndarray:
        """``B / (8 P^2)`` (rad), ``(...)``: how far any edge function of the interpolant of
        ``samples (..., N, 2)`` can exceed its largest value on ``points`` uniform times
        (:meth:`curve_violation` explains the bound)."""
        th = np.asarray(samples, dtype=float)
        n = th.shape[-2]
        C = np.abs(np.fft.rfft(th, axis=-2)) / n
        C[..., 1:(n + 1) // 2, :] *= 2.0
        m = np.arange(C.shape[-2])
        B = np.einsum("m,...m->...", (2 * np.pi * m) ** 2, np.hypot(C[..., 0], C[..., 1]))
        return B / (8.0 * points * points)

    def _edge_values(self, th: np.ndarray) -> np.ndarray:
        """``G theta - h`` (..., P, m) elementwise."""
        return _lhs(self.G, th) - self.h

    def _refined_max(self, th: np.ndarray, B: np.ndarray) -> np.ndarray:
        n = th.shape[-2]
        p = CURVE_OVERSAMPLING * n
        f = self._edge_values(continuous.upsample(th, p))  # (b, P, m)
        gap = B / (8.0 * p * p)
        best = f.max(axis=(-1, -2))
        ib, ij, ie = np.nonzero(f >= (best - gap)[:, None, None])
        # Newton on f_i'(t) = 0 from each candidate, t kept within its grid cell
        coef = np.fft.rfft(th, axis=-2)[ib] / n  # (c, K, 2)
        if n % 2 == 0:
            coef[:, -1] *= 0.5
        coef[:, 1:] *= 2.0
        gc = np.einsum("ckd,cd->ck", coef, self.G[ie])  # edge function's coefficients
        k = np.arange(gc.shape[1])
        w = 2 * np.pi * k
        t0 = ij / p
        t = t0.copy()
        for _ in range(30):
            e = np.exp(1j * np.outer(t, w))
            d1 = np.real(np.sum(gc * e * (1j * w), axis=-1))
            d2 = np.real(np.sum(gc * e * (-w * w), axis=-1))
            step = np.where(d2 < 0, -d1 / np.where(d2 < 0, d2, -1.0), 0.0)
            t = np.clip(t + step, t0 - 1.0 / p, t0 + 1.0 / p)
            if np.max(np.abs(step), initial=0.0) < 1e-15:
                break
        val = np.real(np.sum(gc * np.exp(1j * np.outer(t, w)), axis=-1)) - self.h[ie]
        out = best.copy()
        np.maximum.at(out, ib, val)
        return out

    def project(self, theta) -> np.ndarray:
        """The nearest admissible shapes ``(..., 2)``: points inside are returned unchanged,
        points outside go to the closest point of the closest edge segment (exact Euclidean
        projection onto the convex polygon)."""
        t = np.array(as_shapes(theta), dtype=float)
        out = self.violation(t) > 0
        if not np.any(out):
            return t
        p = t[out]  # (P, 2)
        a, b = self.vertices, np.roll(self.vertices, -1, axis=0)  # edges a -> b, (E, 2)
        e = b - a
        s = np.clip(np.einsum("pei,ei->pe", p[:, None, :] - a, e) / np.sum(e * e, axis=1),
                    0.0, 1.0)
        near = a + s[..., None] * e  # (P, E, 2)
        best = np.argmin(np.sum((near - p[:, None, :]) ** 2, axis=-1), axis=1)
        t[out] = near[np.arange(p.shape[0]), best]
        return t

    def margin(self, theta) -> np.ndarray:
        """``(...,)``: ``min_i (h - G theta)_i``; inside, the Euclidean distance to the
        boundary; outside, minus the largest violation (negative)."""
        t = as_shapes(theta)
        return np.min(self.h - _lhs(self.G, t), axis=-1)

    def __repr__(self) -> str:
        pts = ", ".join(f"({x:.6g}, {y:.6g})" for x, y in self.vertices)
        return f"Polygon(vertices=[{pts}])"


def diamond(radius: float = math.pi) -> Polygon:
    """The paper's admissible region ``|theta1| + |theta2| <= radius`` (default ``pi``)."""
    r = _positive(radius, "radius")
    return Polygon.from_vertices([(r, 0.0), (0.0, r), (-r, 0.0), (0.0, -r)])


def thin_link_set() -> Polygon:
    """Exact thin-link collision-free set of the flapper: the hexagon ``|theta1| <= pi``,
    ``|theta2| <= pi``, ``|theta1 + theta2| <= pi`` (area ``3 pi^2``)."""
    p = math.pi
    return Polygon.from_vertices([(p, -p), (p, 0.0), (0.0, p), (-p, p), (-p, 0.0), (0.0, -p)])


def box(lo, hi) -> Polygon:
    """The rectangle ``lo <= theta <= hi`` (each a pair, or a scalar for both components)."""
    lo_a, hi_a = (_pair(x, name) for x, name in ((lo, "lo"), (hi, "hi")))
    if np.any(lo_a >= hi_a):
        raise ValueError(f"box needs lo < hi componentwise, got lo={lo_a.tolist()}, "
                         f"hi={hi_a.tolist()}")
    (x0, y0), (x1, y1) = lo_a, hi_a
    return Polygon.from_vertices([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])


def _pair(value, name: str) -> np.ndarray:
    arr = _finite_array(value, name, "() or (2,)", min(np.ndim(value), 1))
    if arr.shape not in ((), (2,)):
        raise ValueError(f"{name} must be a number or a pair (theta1, theta2), got {value!r}")
    return np.broadcast_to(arr, (2,))


def _positive(value, name: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a positive number, got {value!r}") from exc
    if not math.isfinite(x) or x <= 0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return x


# -- command-line specs -------------------------------------------------------------------------
_FORMS = ("'diamond' (|theta1| + |theta2| <= pi), 'diamond:R', 'thin' (the thin-link hexagon), "
          "'box:lo1,lo2,hi1,hi2', 'vertices:x1,y1;x2,y2;...' (numbers may use pi, e.g. "
          "'pi/2', '-0.5pi', '2*pi/3')")
_NUMBER = re.compile(
    r"^([+-]?)(\d+\.?\d*(?:e[+-]?\d+)?|\.\d+(?:e[+-]?\d+)?)?(\*?pi)?(?:/(\d+\.?\d*))?$"
)


def _parse_number(token: str, text: str) -> float:
    s = token.strip().lower().replace(" ", "")
    m = _NUMBER.match(s)
    if m and (m.group(2) or m.group(3)):
        sign = -1.0 if m.group(1) == "-" else 1.0
        coef = float(m.group(2)) if m.group(2) else 1.0
        value = sign * coef * (math.pi if m.group(3) else 1.0)
        if m.group(4):
            den = float(m.group(4))
            if den == 0:
                raise ValueError(f"division by zero in {token!r} of polygon spec {text!r}")
            value /= den
        return value
    raise ValueError(f"cannot read the number {token!r} in polygon spec {text!r}; allowed "
                     f"forms: {_FORMS}")


def parse_polygon(text: str) -> Polygon:
    """Polygon from a command-line spec: ``diamond``, ``diamond:R``, ``thin``,
    ``box:lo1,lo2,hi1,hi2`` or ``vertices:x1,y1;x2,y2;...``."""
    if not isinstance(text, str):
        raise ValueError(f"polygon spec must be a string, got {text!r}; allowed forms: {_FORMS}")
    name, sep, rest = text.strip().partition(":")
    name = name.strip().lower()
    if name == "diamond" and not sep:
        return diamond()
    if name == "diamond" and rest.strip():
        return diamond(_parse_number(rest, text))
    if name == "thin" and not sep:
        return thin_link_set()
    if name == "box" and sep:
        nums = [_parse_number(t, text) for t in rest.split(",")]
        if len(nums) != 4:
            raise ValueError(f"'box:' needs 4 numbers lo1,lo2,hi1,hi2, got {len(nums)} in "
                             f"{text!r}")
        return box(nums[:2], nums[2:])
    if name == "vertices" and sep:
        pts = []
        for pair in rest.strip().strip(";").split(";"):
            xy = [_parse_number(t, text) for t in pair.split(",")]
            if len(xy) != 2:
                raise ValueError(f"vertex {pair.strip()!r} in {text!r} must be 'x,y'")
            pts.append(xy)
        return Polygon.from_vertices(pts)
    raise ValueError(f"unknown polygon spec {text!r}; allowed forms: {_FORMS}")

"""Admissible shapes: convex polygons of shapes, and the exact link-collision test.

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

Ellipse overlap (exact)
-----------------------
An ellipse is ``E = {x : (x - c)^T S^-1 (x - c) <= 1}`` with the shape matrix
``S = R(phi) diag(a^2, b^2) R(phi)^T``. For two ellipses let ``d = c2 - c1``,
``S(mu) = mu S1 + (1 - mu) S2`` and the cubic

    p(mu) = mu (1 - mu) d^T adj(S(mu)) d - det S(mu),        mu in [0, 1].

**Statement.** Let ``Delta = max over mu in [0, 1] of p(mu)``. Then ``Delta > 0`` iff the
closed ellipses are disjoint, ``Delta = 0`` iff they touch (common boundary points, disjoint
interiors), ``Delta < 0`` iff their interiors intersect (this includes nesting). As
``p(0) = -det S2 < 0`` and ``p(1) = -det S1 < 0``, ``Delta > 0`` iff ``p`` has two distinct
roots in ``(0, 1)``; equivalently the characteristic polynomial ``det(lambda C1 - C2)`` of the
two conics (``C_i`` the 3x3 matrices with ``E_i = {X^T C_i X <= 0}``, ``X = (x, y, 1)``) has two
distinct *negative* roots (``det(lambda C1 + C2)``: two distinct positive roots), the planar
case of the Wang-Wang-Kim ellipsoid criterion.

**Proof sketch.** With ``f_i(x) = (x - c_i)^T S_i^-1 (x - c_i) - 1`` (strictly convex), the
interiors meet iff ``min_x max(f1, f2) < 0``. ``max(f1, f2) = max over mu of
(1 - mu) f1 + mu f2``, linear in ``mu`` on the compact ``[0, 1]``, so Sion's minimax theorem
swaps min and max: the sign is that of ``max_mu g(mu)`` with ``g(mu) = min_x ((1 - mu) f1 +
mu f2)``. Minimising the quadratic in closed form, with ``M_i = S_i^-1``,
``g(mu) = mu (1 - mu) d^T M1 M(mu)^-1 M2 d - 1`` where ``M(mu) = (1 - mu) M1 + mu M2``, and
``M1 M(mu)^-1 M2 = S(mu)^-1`` (so ``g`` is the Perram-Wertheim contact function minus 1).
Multiplying by ``det S(mu) > 0`` gives ``p``, which therefore has the sign of ``g`` at every
``mu``; the minimum ``min_x max(f1, f2) = 0`` is touching. (``det C(mu)`` of the conic pencil
``(1 - mu) C1 + mu C2`` is ``det M(mu) g(mu) = det M1 det M2 p(mu)``, hence the link to the
characteristic polynomial via ``lambda = -(1 - mu) / mu``.) ``p`` is a cubic, so its maximum
on ``[0, 1]`` is at an end point or a root of the quadratic ``p'``: a closed form, no sampling.
This form uses the shape matrices (entries ``a^2``, ``b^2``), which stays well conditioned for
slender links where the conic matrices (entries ``1/b^2``) are not.

**Margin.** Shrinking both ellipses about their centres by ``s = 1 - margin`` replaces ``S_i``
by ``s^2 S_i``: the test becomes ``mu (1 - mu) d^T adj(S(mu)) d - s^2 det S(mu)``. A tiny
``margin`` makes exact tangency (e.g. the straight chain with ``c = 0`` tested with
``joint_clearance=0``: neighbours touch at the joint) count as touching under rounding.

Adjacent links
--------------
Neighbouring links meet at their joint, at distance ``l = a + c`` from both centres. With
``c = 0`` both ellipses have a vertex at the joint, with tangent lines perpendicular to their
own axes; when the joint is bent by any angle ``psi != 0`` those tangents cross, so the
interiors *do* overlap in a small lens at the joint (its chord along the bisector is
``2 a sin(psi/2) / (sin^2(psi/2) + (a/b)^2 cos^2(psi/2))``, ~``psi b^2 / a`` for small bends).
Touching without overlap happens only for the straight joint, and no tiny relative shrinking
removes the lens. A hinge's material near the pin is not the link's body, so adjacent pairs are
tested with the joint neighbourhood removed: each of the two ellipses is replaced by its image
under the homothety about its *far* vertex that brings the joint-side vertex back to distance
``joint_clearance`` (default ``b``) from the joint, i.e. semi-axes scaled by
``1 - (joint_clearance - c) / (2 a)`` (0.95 for the default and ``b/a = 0.1``). The shrunk
ellipse lies inside the link, so the rule forgives overlap near the joint (and a 5 % sliver of
width). When ``c >= joint_clearance`` the full ellipses are tested; non-adjacent pairs always
are. With ``b -> 0`` the rule tends to the thin-link rule (neighbours collide only when folded,
``|psi| >= pi``); the fold limit is then ``pi - sqrt(2 b / a)`` to leading order.

The fold limit depends on this modelling choice. Measured for ``b/a = 0.1``, ``c = 0``: a bend
of 145.7, 156.0, 163.8 deg with ``joint_clearance = b/2, b, 2b``. For comparison, the full
ellipses with a real gap (``joint_clearance`` irrelevant) fold to 109.6, 145.3, 155.4 deg for
``c = 0.01, 0.05, 0.1``: with ``c > 0`` neighbours are disjoint when straight but still collide
before the thin-link fold at ``pi``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from geoflap.geometry.reduction import as_shapes
from geoflap.model.params import LinkParams
from geoflap.model.registry import Model, get_model

__all__ = [
    "Polygon",
    "box",
    "collision_free",
    "collision_free_grid",
    "diamond",
    "ellipse_separation",
    "ellipses_overlap",
    "link_pairs",
    "link_separations",
    "parse_polygon",
    "thin_link_set",
]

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


# -- exact ellipse overlap ------------------------------------------------------------------------
def _shape_matrix(phi: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    a2, b2 = a * a, b * b
    S = np.empty(np.broadcast_shapes(c.shape, a2.shape, b2.shape) + (2, 2))
    S[..., 0, 0] = a2 * c * c + b2 * s * s
    S[..., 1, 1] = a2 * s * s + b2 * c * c
    S[..., 0, 1] = S[..., 1, 0] = (a2 - b2) * c * s
    return S


def _adj_quad(S: np.ndarray, d: np.ndarray) -> np.ndarray:
    """``d^T adj(S) d`` for symmetric 2x2 ``S``."""
    return S[..., 1, 1] * d[..., 0] ** 2 - 2 * S[..., 0, 1] * d[..., 0] * d[..., 1] \
        + S[..., 0, 0] * d[..., 1] ** 2


def _contact_cubic(pose1, axes1, pose2, axes2, shrink: float):
    """Coefficients ``(c0, c1, c2, c3)`` of ``p`` (module docstring) divided by
    ``a1 b1 a2 b2``, with both ellipses scaled by ``shrink`` about their centres."""
    pose1, pose2 = np.asarray(pose1, dtype=float), np.asarray(pose2, dtype=float)
    axes1, axes2 = np.asarray(axes1, dtype=float), np.asarray(axes2, dtype=float)
    for arr, name, k in ((pose1, "pose1", 3), (pose2, "pose2", 3), (axes1, "axes1", 2),
                         (axes2, "axes2", 2)):
        if arr.ndim == 0 or arr.shape[-1] != k:
            raise ValueError(f"{name} must have a last axis of length {k}, got shape {arr.shape}")
    if not (np.all(np.isfinite(pose1)) and np.all(np.isfinite(pose2))):
        raise ValueError("ellipse poses (phi, x, y) must be finite")
    a1, b1, a2, b2 = axes1[..., 0], axes1[..., 1], axes2[..., 0], axes2[..., 1]
    if np.any(~(np.minimum(np.minimum(a1, b1), np.minimum(a2, b2)) > 0)):
        raise ValueError("ellipse semi-axes (a, b) must be positive and finite")
    S1 = _shape_matrix(pose1[..., 0], a1, b1)
    S2 = _shape_matrix(pose2[..., 0], a2, b2)
    d = pose2[..., 1:3] - pose1[..., 1:3]
    D = S1 - S2
    # det(S2 + mu D) = q0 + q1 mu + q2 mu^2,  d^T adj(S2 + mu D) d = L0 + L1 mu
    q0 = (a2 * b2) ** 2
    q1 = S2[..., 0, 0] * D[..., 1, 1] + S2[..., 1, 1] * D[..., 0, 0] \
        - 2 * S2[..., 0, 1] * D[..., 0, 1]
    q2 = D[..., 0, 0] * D[..., 1, 1] - D[..., 0, 1] ** 2
    L0, L1 = _adj_quad(S2, d), _adj_quad(D, d)
    s2 = shrink * shrink
    norm = a1 * b1 * a2 * b2
    return (-s2 * q0 / norm, (L0 - s2 * q1) / norm, (L1 - L0 - s2 * q2) / norm, -L1 / norm)


def _cubic_max_01(c0, c1, c2, c3) -> np.ndarray:
    """Exact maximum of ``c0 + c1 mu + c2 mu^2 + c3 mu^3`` over ``mu in [0, 1]``."""
    c0, c1, c2, c3 = np.broadcast_arrays(*(np.asarray(c, dtype=float) for c in (c0, c1, c2, c3)))

    def p(mu):
        return c0 + mu * (c1 + mu * (c2 + mu * c3))

    best = np.maximum(p(np.zeros_like(c0)), p(np.ones_like(c0)))
    # critical points: 3 c3 mu^2 + 2 c2 mu + c1 = 0, solved stably
    disc = c2 * c2 - 3 * c3 * c1
    sq = np.sqrt(np.maximum(disc, 0.0))
    q = -(c2 + np.copysign(sq, c2))
    with np.errstate(divide="ignore", invalid="ignore"):
        roots = (q / (3 * c3), c1 / q, -c1 / (2 * c2))
    # Evaluating p at extra points of [0, 1] (a spurious or clipped root) cannot exceed the max.
    for r in roots:
        best = np.maximum(best, p(np.clip(np.where(np.isfinite(r), r, 0.0), 0.0, 1.0)))
    return best


def ellipse_separation(pose1, axes1, pose2, axes2, margin: float = 0.0) -> np.ndarray:
    """Exact separation indicator ``Delta`` of two ellipses (module docstring), ``(...,)``.

    ``pose = (phi, x, y)`` (major-axis orientation and centre, ``(..., 3)``), ``axes = (a, b)``
    (semi-axes, ``(..., 2)``); all broadcast together. ``Delta > 0``: disjoint, ``= 0``:
    touching, ``< 0``: interiors overlap. ``Delta`` is dimensionless (``max p / (a1 b1 a2
    b2)``); for two circles of radius ``r`` at gap ``g`` it is ``g/r + g^2/(4 r^2)``. With
    ``margin`` both ellipses are first shrunk about their centres by ``1 - margin``.
    """
    if not 0 <= margin < 1:
        raise ValueError(f"margin must satisfy 0 <= margin < 1, got {margin}")
    return _cubic_max_01(*_contact_cubic(pose1, axes1, pose2, axes2, 1.0 - margin))


def ellipses_overlap(pose1, axes1, pose2, axes2, margin: float = 0.0) -> np.ndarray:
    """``(...,)`` bool: the interiors of the two ellipses (shrunk by ``1 - margin`` about their
    centres) intersect. Exact (no sampling); see :func:`ellipse_separation`."""
    return ellipse_separation(pose1, axes1, pose2, axes2, margin) < 0


# -- links of a model -----------------------------------------------------------------------------
def _joint_direction(p1: np.ndarray, p2: np.ndarray, l: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors from each centre towards the joint the two links share, ``(..., 2)``."""
    u1 = np.stack([np.cos(p1[..., 0]), np.sin(p1[..., 0])], axis=-1)
    u2 = np.stack([np.cos(p2[..., 0]), np.sin(p2[..., 0])], axis=-1)
    c1, c2 = p1[..., 1:3], p2[..., 1:3]
    best = None
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):
            gap = np.hypot(*np.moveaxis(c1 + s1 * l * u1 - c2 - s2 * l * u2, -1, 0))
            if best is None:
                best, e1, e2 = gap, s1 * u1, s2 * u2
            else:
                take = (gap < best)[..., None]
                best = np.minimum(gap, best)
                e1, e2 = np.where(take, s1 * u1, e1), np.where(take, s2 * u2, e2)
    if np.any(best > 1e-8 * l):
        raise ValueError("consecutive links of the model do not share a joint at distance "
                         f"l = {l} from both centres (largest mismatch {np.max(best):.3g})")
    return e1, e2


def _clearance(params: LinkParams, joint_clearance: float | None) -> float:
    delta = params.b if joint_clearance is None else float(joint_clearance)
    if not math.isfinite(delta) or delta < 0 or delta >= 2 * params.a + params.c:
        raise ValueError(f"joint_clearance must satisfy 0 <= joint_clearance < 2a + c = "
                         f"{2 * params.a + params.c}, got {joint_clearance}")
    return delta


def _trimmed(pose: np.ndarray, e: np.ndarray, params: LinkParams, delta: float):
    """Pose and axes of a link shrunk about its far vertex so the joint-side vertex lies at
    distance ``delta`` from the joint (unchanged when ``c >= delta``)."""
    a, b = params.a, params.b
    cut = max(delta - params.c, 0.0)
    a_new = a - cut / 2
    out = np.array(pose, dtype=float, copy=True)
    out[..., 1:3] -= (a - a_new) * e
    return out, np.array([a_new, b * a_new / a])


def link_pairs(model: str | Model) -> list[tuple[int, int]]:
    """All pairs ``(i, j)``, ``i < j``, of link indices (``link_poses`` order); consecutive
    links are jointed."""
    n = get_model(model).n_links
    return [(i, j) for i in range(n) for j in range(i + 1, n)]


def link_separations(
    model: str | Model,
    params: LinkParams,
    theta,
    *,
    joint_clearance: float | None = None,
    margin: float = 0.0,
) -> np.ndarray:
    """``Delta`` (:func:`ellipse_separation`) of every link pair, ``(..., P)`` in the order
    of :func:`link_pairs`; adjacent pairs use the joint-clearance rule (module docstring)."""
    m = get_model(model)
    t = as_shapes(theta)
    delta = _clearance(params, joint_clearance)
    poses = m.frame().link_poses(t, m.resolve_params(params))  # (..., N, 3)
    full = np.array([params.a, params.b])
    out = []
    for i, j in link_pairs(m):
        p1, p2 = poses[..., i, :], poses[..., j, :]
        ax1 = ax2 = full
        if j == i + 1:
            e1, e2 = _joint_direction(p1, p2, params.l)
            p1, ax1 = _trimmed(p1, e1, params, delta)
            p2, ax2 = _trimmed(p2, e2, params, delta)
        out.append(ellipse_separation(p1, ax1, p2, ax2, margin))
    return np.stack(out, axis=-1)


def collision_free(
    model: str | Model,
    params: LinkParams,
    theta,
    *,
    joint_clearance: float | None = None,
    margin: float = 1e-9,
) -> np.ndarray:
    """``(...,)`` bool: no two links of ``model`` overlap at the shapes ``theta (..., 2)``.

    Each link is the ellipse of semi-axes ``params.a``, ``params.b`` at its centre, major axis
    along its orientation. Exact test (:func:`ellipse_separation`) with every ellipse shrunk
    by the relative ``margin`` (so that touching counts as free under rounding). Adjacent
    links are tested with the joint neighbourhood of radius ``joint_clearance`` (default
    ``params.b``) removed, see the module docstring.
    """
    sep = link_separations(model, params, theta, joint_clearance=joint_clearance, margin=margin)
    return np.all(sep >= 0, axis=-1)


def collision_free_grid(
    model: str | Model,
    params: LinkParams,
    n: int = 201,
    box: tuple[float, float] = (-math.pi, math.pi),
    **kwargs,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(T1, T2, mask)`` on an ``n x n`` grid of ``box = (lo, hi)`` in both angles.

    ``T1[i, j] = t[j]``, ``T2[i, j] = t[i]`` (``np.meshgrid`` "xy" order, ready for
    ``plt.contourf(T1, T2, mask)``); ``kwargs`` go to :func:`collision_free`.
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
        raise ValueError(f"n must be an integer >= 2, got {n!r}")
    lo, hi = (float(x) for x in box)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"box must be (lo, hi) with finite lo < hi, got {box!r}")
    t = np.linspace(lo, hi, int(n))
    T1, T2 = np.meshgrid(t, t)
    return T1, T2, collision_free(model, params, np.stack([T1, T2], axis=-1), **kwargs)

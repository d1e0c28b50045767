"""Triangulated mesh of a convex polygon ``P``, and per-triangle bounds of a field on it.

:func:`build_mesh`: a triangular lattice of spacing ``h`` clipped to ``P`` plus points along
``dP``, Delaunay-triangulated, so the triangles cover ``P`` exactly; :func:`refine_mesh` grades
it (edge midpoints, Delaunay again) where the field varies fast. Functions on the mesh are P1
(continuous, linear on each triangle); integrals over triangles use a degree-4 six-point rule.

:func:`triangle_bounds` estimates, on every triangle ``T``, upper bounds ``Fbar_T >= F`` and
``eta_T`` with ``M/det M <= (1 + eta_T) M_T/det M_T`` (``M_T`` at the centroid) by sampling
on a barycentric lattice plus a margin for what lies between the samples: twice the
linear-interpolation error bound ``max |d^T H d| / 6``, the Hessian term estimated by second
differences of the samples. These are estimates; for a constant ``F`` and the Euclidean
metric the margins vanish. :func:`triangle_enclosures` computes the same bounds rigorously,
by interval arithmetic over sub-boxes of each triangle (:mod:`geoflap.relax.enclosure`), for
fields that carry an enclosure (the flapper's).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial import Delaunay

from geoflap.admissible.region import Polygon, diamond
from geoflap.relax.enclosure import BoxEnclosure, psd_margin
from geoflap.relax.field import Field, spd_sqrt
from geoflap.validate import check_int

__all__ = [
    "QUAD_BARY",
    "QUAD_WEIGHTS",
    "Mesh",
    "TriangleBounds",
    "build_mesh",
    "polygon_area",
    "polygon_centroid",
    "refine_mesh",
    "triangle_areas",
    "triangle_bounds",
    "triangle_enclosures",
]

# Degree-4 six-point rule on the triangle (Strang & Fix / Dunavant): barycentric points, weights
# summing to 1 (multiply by the area).
_QA, _QWA = 0.445948490915965, 0.223381589678011
_QB, _QWB = 0.091576213509771, 0.109951743655322
#: Barycentric points ``(6, 3)`` of the degree-4 rule on a triangle.
QUAD_BARY = np.array([
    [_QA, _QA, 1 - 2 * _QA], [_QA, 1 - 2 * _QA, _QA], [1 - 2 * _QA, _QA, _QA],
    [_QB, _QB, 1 - 2 * _QB], [_QB, 1 - 2 * _QB, _QB], [1 - 2 * _QB, _QB, _QB],
])
#: Weights ``(6,)`` of the degree-4 rule, summing to 1 (multiply by the area).
QUAD_WEIGHTS = np.array([_QWA] * 3 + [_QWB] * 3)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


# ------------------------------------------------------------------------ polygons, triangles
def triangle_areas(corners: np.ndarray) -> np.ndarray:
    """Signed areas ``(p1 - p0) x (p2 - p0) / 2`` of triangles ``corners (k, 3, 2)``:
    positive for counter-clockwise vertices."""
    return 0.5 * _cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])


def polygon_area(loop: np.ndarray) -> float:
    """Signed (shoelace) area ``sum_k v_k x v_{k+1} / 2`` of the closed polyline ``loop (k,
    2)``: positive when counter-clockwise."""
    return 0.5 * float(np.sum(_cross(loop, np.roll(loop, -1, axis=0))))


def polygon_centroid(loop: np.ndarray) -> np.ndarray:
    """Area centroid ``sum_k (v_k + v_{k+1}) (v_k x v_{k+1}) / (6 A)`` of the closed polyline
    ``loop (k, 2)`` (``A`` its signed area)."""
    v, w = loop, np.roll(loop, -1, axis=0)
    c = _cross(v, w)
    a = 0.5 * np.sum(c)
    return np.sum((v + w) * c[:, None], axis=0) / (6.0 * a)


# ----------------------------------------------------------------------------------- the mesh
@dataclass(frozen=True)
class Mesh:
    """A triangulation of the polygon.

    ``nodes (n, 2)``; ``triangles (t, 3)`` node indices, counter-clockwise; ``edges (e, 2)``
    sorted node pairs; ``tri_edges (t, 3)``: the edge opposite each local vertex;
    ``boundary (b, 2)``: node pairs along ``dP``, counter-clockwise; ``h`` the lattice spacing;
    ``grid`` the lattice points across the polygon's larger extent.
    """

    polygon: Polygon
    nodes: np.ndarray
    triangles: np.ndarray
    edges: np.ndarray
    tri_edges: np.ndarray
    boundary: np.ndarray
    h: float
    grid: int

    @cached_property
    def corners(self) -> np.ndarray:
        """``(t, 3, 2)`` vertex coordinates of every triangle."""
        return self.nodes[self.triangles]

    @cached_property
    def areas(self) -> np.ndarray:
        """``(t,)`` triangle areas."""
        return triangle_areas(self.corners)

    @cached_property
    def centroids(self) -> np.ndarray:
        """``(t, 2)``."""
        return self.corners.mean(axis=1)

    @cached_property
    def gradients(self) -> np.ndarray:
        """``(t, 3, 2)``: the constant gradient of each P1 hat function on each triangle."""
        p = self.corners
        nxt, prv = np.roll(p, -1, axis=1), np.roll(p, 1, axis=1)
        d = prv - nxt  # the edge opposite vertex i, from vertex i+1 to vertex i+2
        return np.stack([-d[..., 1], d[..., 0]], axis=-1) / (2 * self.areas[:, None, None])

    def integrate(self, func: Callable[[np.ndarray], np.ndarray],
                  corners: np.ndarray | None = None) -> np.ndarray:
        """``integral of func`` over each triangle ``(k,)`` (degree-4 rule); ``corners``
        ``(k, 3, 2)`` defaults to the mesh's triangles."""
        c = self.corners if corners is None else corners
        pts = np.einsum("qi,kid->kqd", QUAD_BARY, c)
        area = np.abs(triangle_areas(c))
        return area * (func(pts) @ QUAD_WEIGHTS)


def build_mesh(polygon: Polygon | None = None, grid: int = 49) -> Mesh:
    """Triangulate ``polygon`` (default the diamond): lattice spacing ``h = extent / (grid -
    1)``, ``extent`` the larger side of the polygon's bounding box.

    Nodes: an equilateral lattice centred at the polygon's centroid (so a centrally symmetric
    polygon gets a centrally symmetric lattice), kept at distance ``> 0.4 h`` from ``dP``, and
    points at spacing ``<= h`` along every edge (vertices included); Delaunay triangles.
    """
    poly = diamond() if polygon is None else polygon
    if not isinstance(poly, Polygon):
        raise ValueError(f"polygon must be a geoflap.admissible.region.Polygon, got {polygon!r}")
    grid = check_int(grid, "grid", 5)
    v = poly.vertices
    lo, hi = v.min(axis=0), v.max(axis=0)
    h = float(np.max(hi - lo)) / (grid - 1)
    boundary_pts = []
    for i in range(v.shape[0]):
        a, b = v[i], v[(i + 1) % v.shape[0]]
        k = max(1, math.ceil(np.linalg.norm(b - a) / h - 1e-9))
        boundary_pts.append(a + np.outer(np.arange(k) / k, b - a))
    c = polygon_centroid(v)
    dy = h * math.sqrt(3) / 2
    jmax = math.ceil(float(np.max(np.abs(np.array([lo[1], hi[1]]) - c[1]))) / dy) + 1
    imax = math.ceil(float(np.max(np.abs(np.array([lo[0], hi[0]]) - c[0]))) / h) + 2
    j = np.arange(-jmax, jmax + 1)
    i = np.arange(-imax, imax + 1)
    J, I = np.meshgrid(j, i, indexing="ij")
    lattice = np.stack([c[0] + (I + 0.5 * (J % 2)) * h, c[1] + J * dy], axis=-1).reshape(-1, 2)
    lattice = lattice[poly.margin(lattice) > 0.4 * h]
    return _triangulate(poly, np.vstack(boundary_pts + [lattice]), h, grid)


def _triangulate(poly: Polygon, nodes: np.ndarray, h: float, grid: int) -> Mesh:
    """Delaunay triangles of ``nodes`` (which include ``poly``'s vertices and boundary points,
    so the triangles cover ``poly`` exactly), counter-clockwise, with edges and boundary."""
    tri = Delaunay(nodes).simplices.astype(np.int64)
    area = triangle_areas(nodes[tri])
    flip = area < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    tri = tri[np.abs(area) > 1e-10 * h * h]
    total = float(np.sum(triangle_areas(nodes[tri])))
    if abs(total - poly.area) > 1e-9 * poly.area:
        raise RuntimeError(f"the triangulation covers {total} of the polygon's area "
                           f"{poly.area}; try another grid")
    local = np.array([[1, 2], [2, 0], [0, 1]])  # edge opposite local vertex i
    pairs = tri[:, local]  # (t, 3, 2), in counter-clockwise traversal order
    keys = np.sort(pairs, axis=-1).reshape(-1, 2)
    edges, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = np.asarray(inverse).reshape(-1)
    tri_edges = inverse.reshape(-1, 3)
    on_boundary = counts[inverse] == 1
    boundary = pairs.reshape(-1, 2)[on_boundary]
    return Mesh(poly, nodes, tri, edges, tri_edges, boundary, h, grid)


def refine_mesh(mesh: Mesh, field: Field, rounds: int = 4, tol: float = 0.05,
                metric_tol: float | None = None, sub: int = 4) -> Mesh:
    """Grade ``mesh`` where the data vary fast: up to ``rounds`` times, split (edge midpoints,
    then Delaunay again) every triangle on which ``F`` oscillates by more than ``tol`` times
    ``max |F|`` (or, with ``metric_tol``, ``M/det M`` varies by more than that relative
    amount). The dual bound of :func:`geoflap.relax.bound.certified_bound` loses in proportion to
    these oscillations; the flapper's ``F`` is steep near the corners ``(0, +-pi)``."""
    rounds = check_int(rounds, "rounds", 0)
    for value, name in ((tol, "tol"), (metric_tol, "metric_tol")):
        if value is not None and not (isinstance(value, numbers.Real) and value > 0):
            raise ValueError(f"{name} must be a number > 0, got {value!r}")
    metric_tol = math.inf if metric_tol is None else metric_tol
    scale = None
    for _ in range(rounds):
        b = triangle_bounds(mesh, field, sub)
        if scale is None:
            scale = max(float(np.max(np.maximum(b.f_pos, b.f_neg))), 1e-300)
        flag = (b.osc > tol * scale) | (b.eta > metric_tol)
        if not np.any(flag):
            break
        e = np.unique(mesh.tri_edges[flag])
        mid = 0.5 * (mesh.nodes[mesh.edges[e, 0]] + mesh.nodes[mesh.edges[e, 1]])
        mesh = _triangulate(mesh.polygon, np.vstack([mesh.nodes, mid]), mesh.h, mesh.grid)
    return mesh


# --------------------------------------------------------------------- per-triangle bounds
def sub_lattice(sub: int) -> tuple[np.ndarray, np.ndarray]:
    """Barycentric lattice points ``(p, 3)`` of order ``sub`` and its collinear neighbour
    triples ``(k, 3)`` (middle point second), grouped by direction ``(k,)``."""
    pts = [(i, j, sub - i - j) for i in range(sub + 1) for j in range(sub + 1 - i)]
    index = {p: k for k, p in enumerate(pts)}
    triples, direction = [], []
    for (i, j, k), mid in index.items():
        for d, (di, dj, dk) in enumerate(((1, -1, 0), (1, 0, -1), (0, 1, -1))):
            a = index.get((i - di, j - dj, k - dk))
            b = index.get((i + di, j + dj, k + dk))
            if a is not None and b is not None:
                triples.append((a, mid, b))
                direction.append(d)
    return np.array(pts, dtype=float) / sub, np.array(triples)


def _max_bound(values: np.ndarray, triples: np.ndarray) -> np.ndarray:
    """Estimated ``max`` over each triangle of a smooth function sampled on the sub-lattice
    (``values (t, p)``): the sample maximum plus the bound ``(1/6) max |d^T H d|`` on the
    error of linear interpolation on the sub-triangles (``d`` their edges), with the second
    differences along the lattice directions standing in for ``d^T H d``, doubled for safety."""
    second = values[:, triples[:, 0]] - 2 * values[:, triples[:, 1]] + values[:, triples[:, 2]]
    return values.max(axis=1) + np.abs(second).max(axis=1) / 3.0


@dataclass(frozen=True)
class TriangleBounds:
    """Per triangle: upper bounds of ``F`` and ``-F``, the metric factor ``C`` with ``C^T C >=
    M/det M`` on the triangle, the oscillation of ``F`` and the metric's relative variation
    ``eta`` with ``M/det M <= (1 + eta) Q_T`` (``Q_T = M_T/det M_T`` at the centroid);
    ``rigorous``: all of it by interval arithmetic."""

    f_pos: np.ndarray
    f_neg: np.ndarray
    C: np.ndarray
    osc: np.ndarray
    eta: np.ndarray
    Q_T: np.ndarray
    rigorous: bool = False


_CHUNK = 1 << 17  # boxes per enclosure call


def _centroid_metric(mesh: Mesh, field: Field) -> np.ndarray:
    """``Q_T = M_T / det M_T`` at every centroid, (t, 2, 2)."""
    Mc = field.M(mesh.centroids)
    return Mc / np.linalg.det(Mc)[:, None, None]


def _sub_boxes(corners: np.ndarray, split: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``split x split`` sub-boxes ``(t, s, 2)`` (lower, upper corners) of each triangle's
    bounding box, and which of them meet the triangle ``(t, s)`` (a sub-box is left out when
    all of it lies strictly outside one edge line)."""
    lo, hi = corners.min(axis=1), corners.max(axis=1)
    grid = np.arange(split)
    i, j = (a.ravel() for a in np.meshgrid(grid, grid, indexing="ij"))
    step = (hi - lo) / split
    box_lo = lo[:, None, :] + np.stack([i, j], axis=-1)[None] * step[:, None, :]
    box_hi = box_lo + step[:, None, :]
    edge = np.roll(corners, -1, axis=1) - corners  # (t, 3, 2)
    # (e_y, -e_x) points to the right of each edge: outwards on a counter-clockwise triangle
    orientation = np.sign(_cross(edge[:, 0], edge[:, 1]))[:, None, None]
    normal = orientation * np.stack([edge[..., 1], -edge[..., 0]], axis=-1)
    reach = np.einsum("tke,tke->tk", normal, corners)  # (t, 3): the triangle's extent
    box_min = (np.einsum("tke,tse->tsk", normal, box_lo)
               + np.einsum("tke,tse->tsk", np.minimum(normal, 0.0), box_hi - box_lo))
    keep = np.all(box_min <= reach[:, None, :] + 1e-12, axis=-1)
    return box_lo, box_hi, keep


def _enclose(field: Field, corners: np.ndarray, Qc: np.ndarray | None,
             split: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``Fbar_+, Fbar_-, eta`` on the triangles ``corners`` (non-finite where the enclosure is
    too wide at this ``split``)."""
    box_lo, box_hi, keep = _sub_boxes(corners, split)
    t, s = keep.shape
    flat_lo, flat_hi = box_lo.reshape(-1, 2), box_hi.reshape(-1, 2)
    enc = BoxEnclosure.concatenate(
        [field.enclosure(flat_lo[k:k + _CHUNK], flat_hi[k:k + _CHUNK])
         for k in range(0, t * s, _CHUNK)])  # bounded memory: ~150 temporaries per box

    def top(x: np.ndarray) -> np.ndarray:
        return np.where(keep, x.reshape(t, s), -np.inf).max(axis=1)

    F = enc.F
    eta = np.zeros(t)
    if Qc is not None:
        eta = top(psd_margin(np.repeat(Qc, s, axis=0), enc))
    return top(F.hi), top(-F.lo), eta


def triangle_enclosures(mesh: Mesh, field: Field, split: int = 8,
                        max_split: int = 64) -> TriangleBounds:
    """Rigorous bounds of ``F`` and ``M`` on every triangle by interval arithmetic
    (:mod:`geoflap.relax.enclosure`; needs ``field.enclosure``): each triangle's bounding box split
    into ``split x split`` sub-boxes, those a triangle edge separates from the triangle left
    out; triangles where an enclosure is not finite (a denominator's enclosure reaches 0)
    are split twice as finely, up to ``max_split``. ``C = sqrt(1 + eta_T) (M_T/det
    M_T)^(1/2)`` as in :func:`triangle_bounds`."""
    if field.enclosure is None:
        raise ValueError(f"the field {field.label!r} has no interval enclosure; use "
                         f"triangle_bounds (sampled estimates) instead")
    split = check_int(split, "split", 1)
    max_split = check_int(max_split, "max_split", split)
    Qc = _centroid_metric(mesh, field)
    metric = field.metric is not None
    t = mesh.triangles.shape[0]
    f_pos, f_neg, eta = np.full(t, np.inf), np.full(t, np.inf), np.full(t, np.inf)
    todo = np.arange(t)
    while todo.size:
        f_pos[todo], f_neg[todo], eta[todo] = _enclose(
            field, mesh.corners[todo], Qc[todo] if metric else None, split)
        todo = todo[~(np.isfinite(f_pos[todo]) & np.isfinite(f_neg[todo])
                      & np.isfinite(eta[todo]))]
        if todo.size and 2 * split > max_split:
            raise ValueError(f"the enclosure of {field.label!r} is not finite on "
                             f"{todo.size} triangles even at split = {split}; refine the mesh")
        split *= 2
    osc = f_pos + f_neg
    if not metric:
        eye = np.broadcast_to(np.eye(2), Qc.shape).copy()
        return TriangleBounds(f_pos, f_neg, eye, osc, eta, eye, True)
    C = np.sqrt(1.0 + eta)[:, None, None] * spd_sqrt(Qc)
    return TriangleBounds(f_pos, f_neg, C, osc, eta, Qc, True)


def triangle_bounds(mesh: Mesh, field: Field, sub: int = 4) -> TriangleBounds:
    """Sampled bounds of ``F`` and ``M`` on every triangle (module docstring): ``F`` and ``M``
    at the barycentric lattice of order ``sub``; ``C = sqrt(1 + eta_T) (M_T/det M_T)^(1/2)``."""
    bary, triples = sub_lattice(sub)
    pts = np.einsum("pi,tid->tpd", bary, mesh.corners)  # (t, p, 2)
    F = field.F(pts)
    f_pos, f_neg = _max_bound(F, triples), _max_bound(-F, triples)
    osc = f_pos + f_neg
    Qc = _centroid_metric(mesh, field)
    if field.metric is None:
        eye = np.broadcast_to(np.eye(2), Qc.shape).copy()
        return TriangleBounds(f_pos, f_neg, eye, osc, np.zeros(osc.shape), eye)
    Ms = field.M(pts)
    Qs = Ms / np.linalg.det(Ms)[..., None, None]
    w, V = np.linalg.eigh(Qc)
    inv_half = np.einsum("tij,tj,tkj->tik", V, 1 / np.sqrt(w), V)
    rel = np.einsum("tab,tpbc,tcd->tpad", inv_half, Qs, inv_half)  # (t, p, 2, 2)
    # lambda_max(rel(x)) <= max over samples of lambda_max + |interpolation error|_F
    second = rel[:, triples[:, 0]] - 2 * rel[:, triples[:, 1]] + rel[:, triples[:, 2]]
    err = np.sqrt(np.sum(second**2, axis=(-1, -2))).max(axis=1) / 3.0
    top = np.linalg.eigvalsh(rel)[..., -1].max(axis=1)
    eta = np.maximum(top + err - 1.0, 0.0)
    C = np.sqrt(1.0 + eta)[:, None, None] * spd_sqrt(Qc)
    return TriangleBounds(f_pos, f_neg, C, osc, eta, Qc)

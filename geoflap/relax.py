"""Convex relaxation of stroke design: the displacement-length frontier, global seeds for the
stroke optimiser, and a certified bound on distance per length.

Notation
--------
* ``P``: a convex admissible polygon (:class:`geoflap.admissible.Polygon`); ``theta`` in
  ``P``; ``F(theta)`` the displacement density of the forward direction
  (:func:`geoflap.connection.forward_curvature`), so a loop of winding function ``w`` moves by
  ``D = integral F w`` (exact for the flapper's abelian frame, PHYSICS.md); ``M(theta)`` the
  reduced metric (``'metric'``) or the identity (``'euclidean'``).
* The length of a loop ``gamma`` is ``L = closed integral sqrt(gamma'^T M gamma') dt``
  (:meth:`geoflap.stroke.Stroke.length`). For a curve with unit Euclidean normal ``n`` the
  length element is ``phi(n) ds`` with the anisotropic norm ``phi(p) = sqrt(p^T adj(M) p)``
  (``adj(M) = det(M) M^-1``: the normal is the tangent turned by 90 degrees); its dual norm is
  ``phi°(sigma) = sqrt(sigma^T M sigma / det M)``.
* ``TV_M(u) = integral phi(grad u)`` (the total variation of ``u``, extended by 0 outside
  ``P``, so a region touching ``dP`` pays for the touching part of its boundary too);
  ``Per_M(E) = TV_M(1_E)`` is the metric length of the boundary of a region ``E``.
* ``direction = +1`` maximises ``D``, ``direction = -1`` maximises ``-D`` (the density
  ``-F``). A region's boundary is always returned counter-clockwise, so its ``D`` has the sign
  of its direction; ``stroke.reversed()`` of a ``-1`` seed swims forwards.
* ``Lambda_+- = sup over regions E in P of +-integral_E F / Per_M(E)``, ``Lambda =
  max(Lambda_+, Lambda_-)``.

The relaxation
--------------
Represent a region by ``u: P -> [0, 1]`` (1 inside). ``D(u) = integral F u`` is linear and
``TV_M(u)`` convex (a sum of second-order cones once discretised). For ``mu >= 0``

    V(mu) = max over 0 <= u <= 1 of  direction * D(u) - mu TV_M(u)

is a convex program. By the coarea formula ``TV_M(u) = integral_0^1 Per_M({u > s}) ds`` and the
layer cake ``D(u) = integral_0^1 D({u > s}) ds``, the objective is the average over ``s`` of the
objective of the regions ``{u > s}``; so every superlevel set of an optimal ``u`` is an optimal
region, and ``V(mu)`` equals the best region's value. The optimal regions trace the frontier of
the largest ``D`` reachable with a boundary of length ``L`` (its concave hull: slope ``mu``);
``mu`` is a CVXPY ``Parameter``, so the problem is compiled once for the sweep. The empty region
is optimal exactly when ``mu >= Lambda_+-``, and by homogeneity

    Lambda_+- = max { direction * D(u) : TV_M(u) <= 1, u >= 0 },

a single cone program (the "ratio program"); its solution, scaled to ``max u = 1``, is the
region with the largest ``D/L`` (a Cheeger set of the density).

The frontier is a statement about regions (loops of winding 0 or 1). A loop winding ``k``
times round nested regions adds their displacements and lengths, so it can exceed the
frontier at large ``L`` (twice round the ``mu = 0`` region: ``2 D`` at ``2 L``); the ratio bound
below holds for every winding.

Theorem (effort per distance). Let a closed stroke in ``P`` of period ``T`` have net motion
``D > 0``, metric length ``L`` and mechanical-energy cost ``E = integral_0^T thetadot^T M
thetadot dt`` (:func:`geoflap.torque.energy_cost`), and let it swim at mean speed ``U = D/T``.
Then ``D/L <= Lambda`` and ``E/D >= U L^2/D^2 >= U / Lambda^2``; the bound is approached by the
boundaries of optimal regions of the ratio program run at constant metric speed.

Proof. (1) Cauchy-Schwarz: ``L = integral |thetadot|_M dt <= sqrt(T E)``, so ``E >= L^2/T``,
with equality exactly at constant metric speed; with ``T = D/U``, ``E/D >= L^2 U / D^2``.
(2) Let ``w`` be the winding function of the loop ``gamma`` (integer-valued, bounded, zero off
``gamma``'s hull, so supported in ``P``, which is convex). Stokes (PHYSICS.md) gives
``D = integral F w``. For a ``C^1`` field ``psi`` with ``phi°(psi) <= 1``, Green's theorem gives
``integral w div psi = closed integral psi . nu |gamma'| dt`` with ``nu`` the unit right
normal of ``gamma``, and ``psi . nu <= phi°(psi) phi(nu)``, ``phi(nu) |gamma'| = |gamma'|_M``;
taking the supremum over ``psi``, ``TV_M(w) <= L``. (3) Layer cake: ``w = sum_{k >= 1} 1_{E_k} -
sum_{k >= 1} 1_{E_-k}`` with ``E_k = {w >= k}``, ``E_-k = {w <= -k}`` (finitely many are
nonempty). The coarea formula for the integer-valued ``w`` gives ``TV_M(w) = sum_k Per_M(E_k)
+ sum_k Per_M(E_-k)`` (for ``s`` in ``(k - 1, k)`` the set ``{w > s}`` is ``E_k``, or the
complement of ``E_-(1-k)``, which has the same perimeter). Hence
``D = sum_k integral_{E_k} F + sum_k integral_{E_-k} (-F) <= Lambda_+ sum Per_M(E_k) +
Lambda_- sum Per_M(E_-k) <= Lambda TV_M(w) <= Lambda L``. (4) Combining, ``E/D >= U L^2/D^2 >=
U/Lambda^2``. For any ``eps > 0`` a region ``E`` with ``+-integral_E F >= (Lambda - eps)
Per_M(E)``, smoothed (its boundary approximated by smooth loops, which changes ``D`` and ``L``
by as little as we like) and run at constant metric speed, is ``eps``-optimal. QED. (The same
holds for any convex ``P``; for the flapper ``F`` is odd and the diamond symmetric, so
``Lambda_+ = Lambda_-``.)

Discretisation, and what it does to validity
--------------------------------------------
Two discretisations on one triangulation of ``P`` (:func:`build_mesh`: a triangular lattice of
spacing ``h`` clipped to ``P`` plus points along ``dP``, Delaunay-triangulated, covering ``P``
exactly):

* Primal, P1 (continuous piecewise-linear ``u``): ``TV_M`` of a P1 function is its exact
  continuum total variation (``M`` frozen at the triangle centroid, ``O(h^2)``), and ``D(u)``
  is a degree-4 quadrature of ``integral F u``. The discrete problem is the continuum problem
  restricted to P1 functions, so (up to the ``O(h^2)`` quadrature of ``F`` and ``M``) its
  ``Lambda_h`` is *achievable* and *below* ``Lambda``: a mesh cannot draw an arbitrary boundary
  sharply, and the P1 TV of the best region's mesh approximation over-estimates its length.
  Every frontier point is achieved on average over thresholds, so the primal frontier lies on
  or below the true one. It is not an upper bound.
* Dual, Raviart-Thomas (RT0) calibration: if a vector field ``sigma`` on ``P`` has
  ``phi°(sigma) <= 1`` and ``div sigma >= lambda F`` (``lambda > 0``), then for every region
  ``E``: ``integral_E F <= (1/lambda) integral_E div sigma = (1/lambda) closed integral_{dE}
  sigma . n <= Per_M(E) / lambda``, so ``Lambda_+ <= 1/lambda``. RT0 fields have continuous
  normal flux across edges (so ``div sigma`` is a function, constant per triangle, and the
  divergence theorem holds) and are affine on each triangle, so ``phi°(sigma) <= 1`` on a
  triangle follows from the three vertex values once ``M/det M`` is bounded above on the
  triangle by one matrix ``(1 + eta_T) M_T/det M_T``. With ``F`` replaced by an upper bound
  ``Fbar_T`` of ``F`` on each triangle, maximising ``lambda`` is a cone program whose answer
  ``1/lambda`` is a true *upper* bound on ``Lambda_+`` (its implied discrete TV
  *under*-estimates length). The solver's field is checked a posteriori in NumPy (rescaled to
  satisfy ``phi° <= 1`` exactly at the vertices, then the largest valid ``lambda`` is computed in
  closed form), so solver tolerances cannot spoil it. The one non-rigorous step:
  ``Fbar_T`` and ``eta_T`` come from sampling ``F`` and ``M`` on a barycentric lattice in each
  triangle plus a margin for what lies between the samples (twice the linear-interpolation
  error bound ``max |d^T H d| / 6``, the Hessian term estimated by second differences of the
  samples), not from interval arithmetic. For a constant ``F`` and the Euclidean metric the
  margins vanish and the bound is rigorous.

Measured (flapper4, paper parameters, diamond, ``'metric'``; ``grid`` lattice points across
the diamond, graded ``refine`` rounds where ``F`` oscillates by more than ``tol max |F|``;
CLARABEL, 2 cores; the best stroke is the smoothed boundary of the best region at constant
metric speed, its ``D/L`` exact, so a true lower bound on ``Lambda``)::

    grid refine tol  triangles  P1 Lambda_h  best stroke D/L  dual bound  certified E/D >=  time
      25    4   0.05     8564     0.21218        0.21711        0.25457       15.43          8 s
      49    4   0.05    12182     0.21260        0.21702        0.24606       16.52         10 s
      73    4   0.05    15212     0.21290        0.21705        0.24308       16.92         16 s
      49    6   0.02    61935     0.21545        0.21725        0.22839       19.17         89 s

So ``0.2173 <= Lambda <= 0.2284`` and the least effort per distance at ``U = 1`` lies in
``[19.17, 21.19]`` (the best stroke's ``E/D``). The P1 value is *beaten* by its own smoothed
stroke (by 2 % on the coarser meshes): the primal discretisation over-estimates length, as
stated above, so ``Lambda_h`` is an approximation from below, not a bound. The dual bound
converges slowly (first order in the triangle size, dominated by the per-triangle maxima of
``F`` near the corner ``(0, +-pi)`` and of the metric); refinement, not the base grid, moves it.
Random admissible ellipses reach at most ``D/L = 0.177``.
"""

from __future__ import annotations

import enum
import functools
import math
import numbers
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from scipy.spatial import Delaunay

from geoflap import fourier
from geoflap.admissible import Polygon, diamond
from geoflap.connection import forward_curvature
from geoflap.displacement import net_displacement
from geoflap.models import Model, get_model
from geoflap.params import PAPER, LinkParams
from geoflap.reduction import reduce
from geoflap.stroke import Stroke

__all__ = [
    "DIRECTIONS",
    "METRICS",
    "SOLVERS",
    "Bound",
    "Field",
    "Frontier",
    "FrontierPoint",
    "Mesh",
    "Region",
    "Relaxation",
    "Seed",
    "Status",
    "as_field",
    "build_mesh",
    "certified_bound",
    "extract_seed",
    "model_field",
    "refine_mesh",
    "relax",
    "seeds",
]

#: Ways of measuring the length of a region's boundary.
METRICS = ("euclidean", "metric")
#: ``+1``: maximise ``D``; ``-1``: maximise ``-D``.
DIRECTIONS = (1, -1)
#: Conic solvers that ship with cvxpy and handle second-order cones.
SOLVERS = ("CLARABEL", "SCS")

# Degree-4 six-point rule on the triangle (Strang & Fix / Dunavant): barycentric points, weights
# summing to 1 (multiply by the area).
_QA, _QWA = 0.445948490915965, 0.223381589678011
_QB, _QWB = 0.091576213509771, 0.109951743655322
_QUAD_BARY = np.array([
    [_QA, _QA, 1 - 2 * _QA], [_QA, 1 - 2 * _QA, _QA], [1 - 2 * _QA, _QA, _QA],
    [_QB, _QB, 1 - 2 * _QB], [_QB, 1 - 2 * _QB, _QB], [1 - 2 * _QB, _QB, _QB],
])
_QUAD_W = np.array([_QWA] * 3 + [_QWB] * 3)
_GAUSS_ORDER = 24
# Relaxation of the dual's F < 0 rows, so the solver's slack cannot break the a-posteriori check.
_DUAL_SLACK = 1e-6


class Status(enum.Enum):
    """Outcome of one cone-program solve; the value is a readable message."""

    OPTIMAL = "solved to the solver's accuracy"
    INACCURATE = "solved, but the solver reports reduced accuracy"
    FAILED = "the solver failed; no usable solution"

    @classmethod
    def from_cvxpy(cls, status: str | None) -> Status:
        if status == cp.OPTIMAL:
            return cls.OPTIMAL
        if status == cp.OPTIMAL_INACCURATE:
            return cls.INACCURATE
        return cls.FAILED


# ---------------------------------------------------------------------------------- the field
def _model_curvature(model: Model, params: LinkParams, theta: np.ndarray) -> np.ndarray:
    return forward_curvature(model, theta, params)


def _model_metric(model: Model, params: LinkParams, theta: np.ndarray) -> np.ndarray:
    return reduce(model, theta, params).M


@dataclass(frozen=True)
class Field:
    """The data of the relaxation: the density ``F`` and the length metric ``M``.

    ``curvature(theta (..., 2)) -> (...)``; ``metric(theta (..., 2)) -> (..., 2, 2)``
    (symmetric positive definite) or ``None`` for the Euclidean length. ``model`` and
    ``params`` (set by :func:`model_field`) let seeds be timed at constant metric speed and
    their ``D`` be computed by :func:`geoflap.displacement.net_displacement`.
    """

    curvature: Callable[[np.ndarray], np.ndarray]
    metric: Callable[[np.ndarray], np.ndarray] | None = None
    label: str = "custom field"
    model: Model | None = None
    params: LinkParams = PAPER

    def __post_init__(self) -> None:
        if not callable(self.curvature):
            raise ValueError(f"curvature must be a callable theta (..., 2) -> F (...), got "
                             f"{self.curvature!r}")
        if self.metric is not None and not callable(self.metric):
            raise ValueError(f"metric must be None (Euclidean) or a callable theta (..., 2) -> "
                             f"M (..., 2, 2), got {self.metric!r}")

    @property
    def metric_kind(self) -> str:
        """``'euclidean'`` or ``'metric'``."""
        return "euclidean" if self.metric is None else "metric"

    def F(self, theta: np.ndarray) -> np.ndarray:
        """``F`` at shapes ``(..., 2)``, checked: shape ``(...)``, finite."""
        th = np.asarray(theta, dtype=float)
        out = np.asarray(self.curvature(th), dtype=float)
        if out.shape != th.shape[:-1]:
            raise ValueError(f"the curvature of {self.label!r} returned shape {out.shape} for "
                             f"shapes {th.shape}; it must return one value per shape, "
                             f"{th.shape[:-1]}")
        if not np.all(np.isfinite(out)):
            raise ValueError(f"the curvature of {self.label!r} is not finite on the polygon")
        return out

    def M(self, theta: np.ndarray) -> np.ndarray:
        """``M`` at shapes ``(..., 2)``, checked: shape ``(..., 2, 2)``, positive definite."""
        th = np.asarray(theta, dtype=float)
        if self.metric is None:
            return np.broadcast_to(np.eye(2), th.shape[:-1] + (2, 2)).copy()
        out = np.asarray(self.metric(th), dtype=float)
        if out.shape != th.shape[:-1] + (2, 2):
            raise ValueError(f"the metric of {self.label!r} returned shape {out.shape} for "
                             f"shapes {th.shape}; it must return (..., 2, 2)")
        det = out[..., 0, 0] * out[..., 1, 1] - out[..., 0, 1] * out[..., 1, 0]
        if not (np.all(np.isfinite(out)) and np.all(out[..., 0, 0] > 0) and np.all(det > 0)):
            raise ValueError(f"the metric of {self.label!r} is not positive definite on the "
                             f"polygon")
        return 0.5 * (out + np.swapaxes(out, -1, -2))


def model_field(model: str | Model = "flapper4", params: LinkParams = PAPER,
                metric: str = "metric") -> Field:
    """The field of a model: ``F`` = :func:`~geoflap.connection.forward_curvature`, ``M`` the
    reduced metric (``metric='metric'``) or the identity (``'euclidean'``)."""
    m = get_model(model)
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {', '.join(map(repr, METRICS))}, got "
                         f"{metric!r}")
    if not isinstance(params, LinkParams):
        raise ValueError(f"params must be a geoflap.params.LinkParams, got {params!r}")
    metric_fn = functools.partial(_model_metric, m, params) if metric == "metric" else None
    return Field(functools.partial(_model_curvature, m, params), metric_fn,
                 f"{m.name} ({metric})", m, params)


def as_field(source: str | Model | Field, params: LinkParams = PAPER,
             metric: str | None = None) -> Field:
    """A :class:`Field` from a model (name) or a field. ``metric`` (default ``'metric'``)
    applies to models only; a :class:`Field` carries its own metric."""
    if isinstance(source, Field):
        if metric is not None and metric != source.metric_kind:
            raise ValueError(f"metric={metric!r} conflicts with the field {source.label!r}, "
                             f"whose metric is {source.metric_kind!r}; drop the argument or "
                             f"build the field with the metric you want")
        return source
    return model_field(source, params, "metric" if metric is None else metric)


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
        p = self.corners
        return 0.5 * _cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])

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
        pts = np.einsum("qi,kid->kqd", _QUAD_BARY, c)
        area = 0.5 * np.abs(_cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]))
        return area * (func(pts) @ _QUAD_W)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _check_int(value, name: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def _centroid(vertices: np.ndarray) -> np.ndarray:
    v, w = vertices, np.roll(vertices, -1, axis=0)
    c = _cross(v, w)
    a = 0.5 * np.sum(c)
    return np.sum((v + w) * c[:, None], axis=0) / (6.0 * a)


def build_mesh(polygon: Polygon | None = None, grid: int = 49) -> Mesh:
    """Triangulate ``polygon`` (default the diamond): lattice spacing ``h = extent / (grid -
    1)``, ``extent`` the larger side of the polygon's bounding box.

    Nodes: an equilateral lattice centred at the polygon's centroid (so a centrally symmetric
    polygon gets a centrally symmetric lattice), kept at distance ``> 0.4 h`` from ``dP``, and
    points at spacing ``<= h`` along every edge (vertices included); Delaunay triangles.
    """
    poly = diamond() if polygon is None else polygon
    if not isinstance(poly, Polygon):
        raise ValueError(f"polygon must be a geoflap.admissible.Polygon, got {polygon!r}")
    grid = _check_int(grid, "grid", 5)
    v = poly.vertices
    lo, hi = v.min(axis=0), v.max(axis=0)
    h = float(np.max(hi - lo)) / (grid - 1)
    boundary_pts = []
    for i in range(v.shape[0]):
        a, b = v[i], v[(i + 1) % v.shape[0]]
        k = max(1, math.ceil(np.linalg.norm(b - a) / h - 1e-9))
        boundary_pts.append(a + np.outer(np.arange(k) / k, b - a))
    c = _centroid(v)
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
    p = nodes[tri]
    area = 0.5 * _cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    flip = area < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    tri = tri[np.abs(area) > 1e-10 * h * h]
    p = nodes[tri]
    total = float(np.sum(0.5 * _cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])))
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
    amount). The dual bound of :func:`certified_bound` loses in proportion to these
    oscillations; the flapper's ``F`` is steep near the corners ``(0, +-pi)``."""
    rounds = _check_int(rounds, "rounds", 0)
    for value, name in ((tol, "tol"), (metric_tol, "metric_tol")):
        if value is not None and not (isinstance(value, numbers.Real) and value > 0):
            raise ValueError(f"{name} must be a number > 0, got {value!r}")
    metric_tol = math.inf if metric_tol is None else metric_tol
    scale = None
    for _ in range(rounds):
        b = _triangle_bounds(mesh, field, sub)
        if scale is None:
            scale = max(float(np.max(np.maximum(b.f_pos, b.f_neg))), 1e-300)
        flag = (b.osc > tol * scale) | (b.eta > metric_tol)
        if not np.any(flag):
            break
        e = np.unique(mesh.tri_edges[flag])
        mid = 0.5 * (mesh.nodes[mesh.edges[e, 0]] + mesh.nodes[mesh.edges[e, 1]])
        mesh = _triangulate(mesh.polygon, np.vstack([mesh.nodes, mid]), mesh.h, mesh.grid)
    return mesh


# ------------------------------------------------------------------------------- P1 operators
def _sqrtm(S: np.ndarray) -> np.ndarray:
    """Symmetric square roots of SPD ``(..., 2, 2)``."""
    w, V = np.linalg.eigh(S)
    return np.einsum("...ij,...j,...kj->...ik", V, np.sqrt(w), V)


def _adj(M: np.ndarray) -> np.ndarray:
    out = np.empty_like(M)
    out[..., 0, 0], out[..., 1, 1] = M[..., 1, 1], M[..., 0, 0]
    out[..., 0, 1], out[..., 1, 0] = -M[..., 0, 1], -M[..., 1, 0]
    return out


@dataclass(frozen=True)
class _Operators:
    """``D(u) = load @ u``; ``TV(u) = sum_T |(K0 u, K1 u)_T| + bnd @ u``."""

    load: np.ndarray
    K0: sp.csr_matrix
    K1: sp.csr_matrix
    bnd: np.ndarray

    def tv(self, u: np.ndarray) -> float:
        return float(np.sum(np.hypot(self.K0 @ u, self.K1 @ u)) + self.bnd @ u)


def _operators(mesh: Mesh, field: Field) -> _Operators:
    t = mesh.triangles
    n = mesh.nodes.shape[0]
    pts = np.einsum("qi,kid->kqd", _QUAD_BARY, mesh.corners)
    Fq = field.F(pts)  # (t, q)
    load_t = mesh.areas[:, None] * np.einsum("kq,q,qi->ki", Fq, _QUAD_W, _QUAD_BARY)
    load = np.bincount(t.ravel(), load_t.ravel(), minlength=n)
    B = _sqrtm(_adj(field.M(mesh.centroids)))  # phi(p) = |B p|
    g = mesh.gradients  # (t, 3, 2)
    scaled = mesh.areas[:, None, None] * np.einsum("kab,kib->kia", B, g)  # (t, 3, 2)
    rows = np.repeat(np.arange(t.shape[0]), 3)
    K0 = sp.csr_matrix((scaled[..., 0].ravel(), (rows, t.ravel())), shape=(t.shape[0], n))
    K1 = sp.csr_matrix((scaled[..., 1].ravel(), (rows, t.ravel())), shape=(t.shape[0], n))
    a, b = mesh.nodes[mesh.boundary[:, 0]], mesh.nodes[mesh.boundary[:, 1]]
    d = b - a
    normal = np.stack([d[:, 1], -d[:, 0]], axis=-1)  # |normal| = |edge|: phi(n)|e| at once
    adjM = _adj(field.M(0.5 * (a + b)))
    w = np.sqrt(np.einsum("ki,kij,kj->k", normal, adjM, normal))
    bnd = np.bincount(mesh.boundary.ravel(), np.repeat(0.5 * w, 2), minlength=n)
    return _Operators(load, K0, K1, bnd)


# -------------------------------------------------------------------------- level-set geometry
def _clip_corners(mesh: Mesh, u: np.ndarray, level: float) -> tuple[np.ndarray, np.ndarray]:
    """Triangles ``(k, 3, 2)`` with signs ``(k,)`` whose signed sum is ``{u > level}``."""
    above = u[mesh.triangles] > level
    count = above.sum(axis=1)
    whole = mesh.corners[(count == 3) | (count == 2)]
    parts = [whole]
    signs = [np.ones(whole.shape[0])]
    for k, sign in ((1, 1.0), (2, -1.0)):
        sel = np.nonzero(count == k)[0]
        if sel.size == 0:
            continue
        odd = above[sel] if k == 1 else ~above[sel]
        first = np.argmax(odd, axis=1)  # the vertex alone on its side
        idx = (first[:, None] + np.arange(3)) % 3
        tri = np.take_along_axis(mesh.triangles[sel], idx, axis=1)
        p = mesh.nodes[tri]
        uu = u[tri]
        t1 = (uu[:, 0] - level) / (uu[:, 0] - uu[:, 1])
        t2 = (uu[:, 0] - level) / (uu[:, 0] - uu[:, 2])
        x1 = p[:, 0] + t1[:, None] * (p[:, 1] - p[:, 0])
        x2 = p[:, 0] + t2[:, None] * (p[:, 2] - p[:, 0])
        parts.append(np.stack([p[:, 0], x1, x2], axis=1))
        signs.append(np.full(sel.size, sign))
    return np.concatenate(parts), np.concatenate(signs)


def _crossing(mesh: Mesh, u: np.ndarray, e: np.ndarray, level: float) -> np.ndarray:
    """Points ``(k, 2)`` where ``u = level`` on edges ``e`` (from the sorted pair: the same
    floats whichever triangle asks)."""
    a, b = mesh.edges[e, 0], mesh.edges[e, 1]
    t = (u[a] - level) / (u[a] - u[b])
    return mesh.nodes[a] + t[:, None] * (mesh.nodes[b] - mesh.nodes[a])


def _level_loops(mesh: Mesh, u: np.ndarray, level: float) -> list[np.ndarray]:
    """Closed polylines ``(k, 2)`` bounding ``{u > level}`` (u = 0 outside ``P``), with the set
    on their left: outer boundaries counter-clockwise, holes clockwise (marching triangles)."""
    n = mesh.nodes.shape[0]
    above = u > level
    ab = above[mesh.triangles]
    mixed = np.nonzero(ab.any(axis=1) & ~ab.all(axis=1))[0]
    succ: dict[int, tuple[int, np.ndarray]] = {}
    if mixed.size:
        te = mesh.tri_edges[mixed]  # (k, 3) edge opposite vertex i
        ea = mesh.edges[te]  # (k, 3, 2)
        crossed = above[ea[..., 0]] != above[ea[..., 1]]
        e_cross = te[crossed].reshape(-1, 2)  # exactly two per mixed triangle
        p0 = _crossing(mesh, u, e_cross[:, 0], level)
        p1 = _crossing(mesh, u, e_cross[:, 1], level)
        grad = np.einsum("ki,kid->kd", u[mesh.triangles[mixed]], mesh.gradients[mixed])
        d = p1 - p0
        swap = (-d[:, 1] * grad[:, 0] + d[:, 0] * grad[:, 1]) < 0
        k0 = np.where(swap, e_cross[:, 1], e_cross[:, 0]) + n
        k1 = np.where(swap, e_cross[:, 0], e_cross[:, 1]) + n
        q0 = np.where(swap[:, None], p1, p0)
        for a, b, q in zip(k0.tolist(), k1.tolist(), q0, strict=True):
            succ[a] = (b, q)
    edge_index = {(int(a), int(b)): k for k, (a, b) in enumerate(mesh.edges)}
    for a, b in mesh.boundary.tolist():
        if not (above[a] or above[b]):
            continue
        key = n + edge_index[(min(a, b), max(a, b))]
        if above[a] and above[b]:
            succ[a] = (b, mesh.nodes[a])
        elif above[a]:
            succ[a] = (key, mesh.nodes[a])
        else:
            point = _crossing(mesh, u, np.array([key - n]), level)[0]
            succ[key] = (b, point)
    loops = []
    while succ:
        start, (nxt, q) = succ.popitem()
        pts = [q]
        while nxt != start:
            nxt, q = succ.pop(nxt)
            pts.append(q)
        loop = np.array(pts)
        step = np.linalg.norm(loop - np.roll(loop, 1, axis=0), axis=1)
        loop = loop[step > 1e-14 * mesh.h]
        if loop.shape[0] >= 3:
            loops.append(loop)
    return loops


def _signed_area(loop: np.ndarray) -> float:
    return 0.5 * float(np.sum(_cross(loop, np.roll(loop, -1, axis=0))))


def _polyline_length(field: Field, loop: np.ndarray) -> float:
    d = np.roll(loop, -1, axis=0) - loop
    M = field.M(loop + 0.5 * d)
    return float(np.sum(np.sqrt(np.einsum("ki,kij,kj->k", d, M, d))))


def _green(field: Field, pts: np.ndarray, weights: np.ndarray) -> float:
    """``sum_k G(pts_k) weights_k`` with ``G(theta) = integral_{ref}^{theta1} F(s, theta2) ds``
    (Gauss-Legendre), ``ref`` the mean ``theta1``: the closed integral ``G dtheta2`` = the area
    integral of ``F`` weighted by the winding number."""
    x, w = np.polynomial.legendre.leggauss(_GAUSS_ORDER)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    ref = float(np.mean(pts[:, 0]))
    span = pts[:, 0] - ref
    s = ref + span[:, None] * x
    F = field.F(np.stack([s, np.broadcast_to(pts[:, 1:2], s.shape)], axis=-1))
    return float(np.sum((F @ w) * span * weights))


def _polyline_displacement(field: Field, loop: np.ndarray) -> float:
    """``integral F w`` for a closed polyline (Gauss points along each segment)."""
    x, w = np.polynomial.legendre.leggauss(8)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    d = np.roll(loop, -1, axis=0) - loop
    pts = (loop[:, None, :] + x[:, None] * d[:, None, :]).reshape(-1, 2)
    weights = (w[None, :] * d[:, 1:2]).reshape(-1)
    return _green(field, pts, weights)


def _stroke_displacement(field: Field, samples: np.ndarray) -> float:
    """``D`` of a stroke's trigonometric interpolant from the field (any model or none)."""
    if field.model is not None:
        return float(net_displacement(field.model, samples, field.params))
    fine = fourier.resample(samples, max(8 * samples.shape[0], 2048))
    return _green(field, fine, fourier.spectral_derivative(fine)[:, 1] / fine.shape[0])


def _stroke_length(field: Field, stroke: Stroke) -> float:
    if field.metric is None:
        return stroke.length("euclidean")
    if field.model is not None:
        return stroke.length("metric", field.model, field.params)
    p = max(8 * stroke.n, 2048)
    pts, vel = fourier.interpolate(stroke.samples, np.arange(p) / p, derivative=True)
    M = field.M(pts)
    return float(np.mean(np.sqrt(np.einsum("ki,kij,kj->k", vel, M, vel))))


# ------------------------------------------------------------------------------------ results
@dataclass(frozen=True)
class Region:
    """An optimal ``u`` of the relaxation and the regions ``{u > level}`` it describes.

    ``D = integral F u`` (signed: ``direction * D >= 0``) and ``length = TV_M(u)`` are the
    relaxation's values; :meth:`displacement` and :meth:`perimeter` measure the thresholded
    region itself. ``u (n,)`` holds the nodal values on ``mesh``.
    """

    mu: float
    direction: int
    u: np.ndarray
    D: float
    length: float
    status: Status
    mesh: Mesh
    field: Field

    def __post_init__(self) -> None:
        arr = np.array(self.u, dtype=float, copy=True)
        arr.setflags(write=False)
        object.__setattr__(self, "u", arr)

    @property
    def empty(self) -> bool:
        """True when no node reaches 1/2 (the empty region is optimal)."""
        return bool(np.max(self.u, initial=0.0) <= 0.5)

    def _level(self, level: float) -> float:
        if not (isinstance(level, numbers.Real) and 0 < level < 1):
            raise ValueError(f"level must be a number in (0, 1), got {level!r}")
        return float(level)

    def loops(self, level: float = 0.5) -> list[np.ndarray]:
        """Boundary of ``{u > level}``: closed polylines ``(k, 2)``, the region on their left
        (outer boundaries counter-clockwise)."""
        return _level_loops(self.mesh, self.u, self._level(level))

    def displacement(self, level: float = 0.5) -> float:
        """``integral of F over {u > level}`` (exact clipping of the P1 level set, degree-4
        quadrature): the ``D`` of its counter-clockwise boundary."""
        corners, signs = _clip_corners(self.mesh, self.u, self._level(level))
        if corners.shape[0] == 0:
            return 0.0
        return float(signs @ self.mesh.integrate(self.field.F, corners))

    def area(self, level: float = 0.5) -> float:
        """Euclidean area of ``{u > level}`` (rad^2)."""
        corners, signs = _clip_corners(self.mesh, self.u, self._level(level))
        if corners.shape[0] == 0:
            return 0.0
        a = 0.5 * np.abs(_cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]))
        return float(signs @ a)

    def perimeter(self, level: float = 0.5) -> float:
        """Length of the boundary of ``{u > level}`` in the field's metric (midpoint rule on
        each segment)."""
        return sum(_polyline_length(self.field, lp) for lp in self.loops(level))


@dataclass(frozen=True)
class FrontierPoint:
    """One point of the frontier: the relaxation's ``D`` (signed) and boundary ``length`` at
    weight ``mu``; ``threshold`` marks the point at ``mu = Lambda_h`` (the best ``D/L``)."""

    mu: float
    D: float
    length: float
    direction: int
    status: Status
    threshold: bool = False

    def as_dict(self) -> dict[str, object]:
        return {"mu": self.mu, "D": self.D, "length": self.length,
                "direction": self.direction, "threshold": self.threshold,
                "status": self.status.name}


@dataclass(frozen=True)
class Frontier:
    """The frontier for each direction, its optimal regions (``regions[i]`` belongs to
    ``points[i]``) and ``ratio``: ``direction -> Lambda_h`` (primal, achievable) values."""

    points: tuple[FrontierPoint, ...]
    regions: tuple[Region, ...]
    ratio: dict[int, float]
    mesh: Mesh
    field: Field
    seconds: float

    def direction(self, direction: int) -> list[FrontierPoint]:
        """The points of one direction, by decreasing length."""
        pts = [p for p in self.points if p.direction == direction]
        return sorted(pts, key=lambda p: -p.length)


@dataclass(frozen=True)
class Seed:
    """A region's boundary as a smooth, admissible, constant-speed stroke.

    ``D_region``: ``integral F`` over the region's chosen component; ``D`` and ``length``: the
    stroke's own (``length`` in the field's metric); ``shrink``: the homothety factor towards
    the region's centroid that made it admissible (1 = none); ``harmonics``: Fourier modes kept;
    ``timing``: ``'metric'`` or ``'euclidean'`` constant speed, held to the relative
    ``speed_spread`` (max - min over mean) at the samples.
    """

    stroke: Stroke
    mu: float
    direction: int
    D_region: float
    D: float
    length: float
    shrink: float
    harmonics: int
    timing: str
    speed_spread: float


@dataclass(frozen=True)
class Bound:
    """Item 3 of the relaxation: ``Lambda = sup |D|/L`` over all strokes in the polygon.

    ``ratio``: the certified upper bound on ``Lambda`` (dual RT0 calibration, checked a
    posteriori; ``verified`` says so); ``ratio_lower``: the primal (P1) value, achievable up
    to quadrature; ``upper``/``lower``: per direction ``{+1: ..., -1: ...}``.
    ``speed_objective = U / ratio^2`` is a lower bound on the effort per distance ``E/D`` of
    every stroke swimming at mean speed ``U`` (the certified minimum);
    ``speed_objective_achievable = U / ratio_lower^2``. ``optimum``: the best region's boundary
    as a smooth stroke at constant metric speed, with ``optimum_ratio`` its actual ``|D|/L``
    (a true lower bound on ``Lambda``) and ``optimum_speed_objective`` its actual ``E/D`` at
    period ``|D|/U`` (NaN without a model metric), an upper bound on the minimum.
    """

    ratio: float
    ratio_lower: float
    upper: dict[int, float]
    lower: dict[int, float]
    speed_objective: float
    speed_objective_achievable: float
    U: float
    verified: bool
    grid: int
    triangles: int
    metric: str
    optimum: Seed | None
    optimum_ratio: float
    optimum_speed_objective: float
    seconds: float

    def as_dict(self) -> dict[str, object]:
        return {
            "sup_D_over_L": self.ratio, "sup_D_over_L_achievable": self.ratio_lower,
            "upper": {str(k): v for k, v in self.upper.items()},
            "lower": {str(k): v for k, v in self.lower.items()},
            "speed_objective": self.speed_objective,
            "speed_objective_achievable": self.speed_objective_achievable,
            "U": self.U, "verified": self.verified, "grid": self.grid,
            "triangles": self.triangles, "metric": self.metric,
            "optimum_D_over_L": self.optimum_ratio,
            "optimum_speed_objective": self.optimum_speed_objective,
            "seconds": self.seconds,
        }


# ------------------------------------------------------------------------------ the programs
def _check_solver(solver: str) -> str:
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {', '.join(map(repr, SOLVERS))}, got "
                         f"{solver!r}")
    if solver not in cp.installed_solvers():
        raise ValueError(f"solver {solver!r} is not installed; installed: "
                         f"{', '.join(cp.installed_solvers())}")
    return solver


def _check_direction(direction) -> int:
    if direction not in DIRECTIONS or isinstance(direction, bool):
        raise ValueError(f"direction must be +1 (maximise D) or -1 (maximise -D), got "
                         f"{direction!r}")
    return int(direction)


class Relaxation:
    """The P1 relaxation of one field on one mesh, compiled once.

    Two cvxpy problems share the data: the weighted problem ``max s D(u) - mu TV(u), 0 <= u
    <= 1`` with Parameters ``s`` (the direction) and ``mu``, and the ratio program ``max s
    D(u), TV(u) <= 1, u >= 0``. Each :meth:`solve` only changes Parameters (DPP), so cvxpy
    reuses its compiled form.
    """

    def __init__(self, source: str | Model | Field = "flapper4", polygon: Polygon | None = None,
                 grid: int = 49, metric: str | None = None, params: LinkParams = PAPER,
                 solver: str = "CLARABEL", solver_options: dict | None = None,
                 refine: int = 4, tol: float = 0.05, mesh: Mesh | None = None) -> None:
        self.field = as_field(source, params, metric)
        if mesh is None:
            mesh = refine_mesh(build_mesh(polygon, grid), self.field, refine, tol)
        elif not isinstance(mesh, Mesh):
            raise ValueError(f"mesh must be a geoflap.relax.Mesh or None, got {mesh!r}")
        self.mesh = mesh
        self.solver = _check_solver(solver)
        self.solver_options = dict(solver_options or {})
        self.ops = _operators(self.mesh, self.field)
        n, t = self.mesh.nodes.shape[0], self.mesh.triangles.shape[0]
        self._u = cp.Variable(n, name="u")
        self._t = cp.Variable(t, name="t")
        self._s = cp.Parameter(name="direction", value=1.0)
        self._mu = cp.Parameter(nonneg=True, name="mu", value=0.0)
        cone = cp.SOC(self._t, cp.vstack([self.ops.K0 @ self._u, self.ops.K1 @ self._u]),
                      axis=0)
        tv = cp.sum(self._t) + self.ops.bnd @ self._u
        disp = self.ops.load @ self._u
        self._weighted = cp.Problem(cp.Maximize(self._s * disp - self._mu * tv),
                                    [cone, self._u >= 0, self._u <= 1])
        self._ratio = cp.Problem(cp.Maximize(self._s * disp), [cone, self._u >= 0, tv <= 1])

    def _run(self, problem: cp.Problem) -> tuple[Status, np.ndarray | None]:
        status = _solve_quietly(problem, self.solver, self.solver_options)
        if status is Status.FAILED or self._u.value is None:
            return Status.FAILED, None
        return status, np.asarray(self._u.value, dtype=float)

    def _region(self, mu: float, direction: int, u: np.ndarray | None,
                status: Status) -> Region:
        if u is None:
            u = np.zeros(self.mesh.nodes.shape[0])
        u = np.clip(u, 0.0, 1.0)
        return Region(mu, direction, u, float(self.ops.load @ u), self.ops.tv(u), status,
                      self.mesh, self.field)

    def solve(self, mu: float, direction: int = 1) -> Region:
        """The optimal ``u`` of ``max direction * D(u) - mu TV_M(u)``, ``0 <= u <= 1``."""
        direction = _check_direction(direction)
        if not (isinstance(mu, numbers.Real) and math.isfinite(mu) and mu >= 0):
            raise ValueError(f"mu must be a finite number >= 0, got {mu!r}")
        self._s.value = float(direction)
        self._mu.value = float(mu)
        status, u = self._run(self._weighted)
        return self._region(float(mu), direction, u, status)

    def threshold(self, direction: int = 1) -> tuple[float, Region]:
        """``Lambda_h = max direction * D(u) / TV_M(u)`` (the smallest ``mu`` at which the empty
        region is optimal) and its optimal region (``u`` scaled to ``max u = 1``)."""
        direction = _check_direction(direction)
        self._s.value = float(direction)
        status, u = self._run(self._ratio)
        if u is None:
            return math.nan, self._region(math.nan, direction, None, status)
        u = np.maximum(u, 0.0)
        top = float(np.max(u))
        value = max(direction * float(self.ops.load @ u) / max(self.ops.tv(u), 1e-300), 0.0)
        u = u / top if top > 0 else u
        return value, self._region(value, direction, u, status)

    def frontier(self, mus: int | Sequence[float] = 8,
                 directions: Sequence[int] = DIRECTIONS) -> Frontier:
        """Sweep ``mu``: ``mus`` values per direction (for a count: ``Lambda_h k / mus``,
        ``k = 1..mus-1``, and ``Lambda_h / (4 mus)`` in place of ``k = 0``, where the length of
        the largest-``D`` region would be undetermined; or the given values), plus the
        threshold point ``mu = Lambda_h``."""
        start = time.perf_counter()
        directions = tuple(_check_direction(d) for d in directions)
        if isinstance(mus, numbers.Integral) and not isinstance(mus, bool):
            count = _check_int(mus, "mus", 1)
            values = None
        else:
            values = [float(m) for m in mus]
            if not values or not all(math.isfinite(m) and m >= 0 for m in values):
                raise ValueError(f"mus must be a count >= 1 or a list of numbers >= 0, got "
                                 f"{mus!r}")
        points, regions, ratio = [], [], {}
        for d in directions:
            lam, best = self.threshold(d)
            ratio[d] = lam
            if values is not None:
                grid_mu = values
            elif math.isfinite(lam):
                grid_mu = [lam * max(k, 0.25) / count for k in range(count)]
            else:
                grid_mu = []  # the ratio program failed; its point below says so
            for mu in grid_mu:
                r = self.solve(mu, d)
                points.append(FrontierPoint(mu, r.D, r.length, d, r.status))
                regions.append(r)
            points.append(FrontierPoint(lam, best.D, best.length, d, best.status, True))
            regions.append(best)
        return Frontier(tuple(points), tuple(regions), ratio, self.mesh, self.field,
                        time.perf_counter() - start)


def relax(source: str | Model | Field = "flapper4", polygon: Polygon | None = None,
          grid: int = 49, metric: str | None = None, mus: int | Sequence[float] = 8,
          params: LinkParams = PAPER, directions: Sequence[int] = DIRECTIONS,
          solver: str = "CLARABEL", solver_options: dict | None = None,
          refine: int = 4) -> Frontier:
    """The displacement-length frontier and its optimal regions (see the module docstring).

    ``source``: a model (name) or a :class:`Field`; ``polygon`` default the diamond; ``grid``
    lattice points across the polygon, graded ``refine`` times where ``F`` is steep
    (:func:`refine_mesh`); ``metric`` ``'metric'`` (default for models) or ``'euclidean'``;
    ``mus``: a count or explicit weights.
    """
    return Relaxation(source, polygon, grid, metric, params, solver, solver_options,
                      refine).frontier(mus, directions)


# -------------------------------------------------------------------------------------- seeds
def _smooth(loop: np.ndarray, harmonics: int, n: int) -> np.ndarray:
    """The loop resampled at constant Euclidean speed, low-passed to ``harmonics`` Fourier
    modes (Lanczos sigma factors against ringing), at ``n`` points."""
    closed = np.vstack([loop, loop[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(closed, axis=0), axis=1))])
    p = max(2048, 8 * loop.shape[0])
    targets = np.arange(p) * (s[-1] / p)
    fine = np.stack([np.interp(targets, s, closed[:, k]) for k in range(2)], axis=-1)
    spec = np.fft.rfft(fine, axis=0)
    m = np.arange(spec.shape[0])
    sigma = np.where(m <= harmonics, np.sinc(m / (harmonics + 1)), 0.0)
    spec = spec * sigma[:, None]
    out = np.zeros((n // 2 + 1, 2), dtype=complex)
    keep = min(out.shape[0], spec.shape[0])
    out[:keep] = spec[:keep]
    return np.fft.irfft(out, n=n, axis=0) * (n / p)


def _shrink_into(samples: np.ndarray, polygon: Polygon, centre: np.ndarray,
                 margin: float) -> tuple[np.ndarray, float]:
    """The largest homothety ``centre + s (samples - centre)``, ``s <= 1``, keeping every
    sample at least ``margin`` inside ``polygon``."""
    G, h = polygon.G, polygon.h
    slack = h - margin - G @ centre
    if np.any(slack <= 0):
        raise ValueError("the region's centroid is not inside the polygon; cannot shrink the "
                         "seed into it")
    proj = (samples - centre) @ G.T  # (N, m)
    with np.errstate(divide="ignore"):
        limits = np.where(proj > 0, slack / np.where(proj > 0, proj, 1.0), np.inf)
    s = min(1.0, float(np.min(limits)))
    if s >= 1.0:
        return samples, 1.0
    return centre + s * (samples - centre), s


_HARMONICS = (4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256)


def _timing(field: Field, timing: str | None) -> str:
    if timing is None:
        return "metric" if (field.model is not None and field.metric is not None) \
            else "euclidean"
    if timing not in METRICS:
        raise ValueError(f"timing must be 'metric' or 'euclidean', got {timing!r}")
    if timing == "metric" and field.model is None:
        raise ValueError("timing='metric' needs a field built from a model (model_field); "
                         "use timing='euclidean' for a custom field")
    return timing


def extract_seed(region: Region, level: float = 0.5, n: int = 256, timing: str | None = None,
                 period: float = 1.0, harmonics: int | None = None,
                 rtol: float = 0.01) -> Seed | None:
    """The boundary of ``{u > level}`` as a closed admissible stroke (``None`` if empty).

    The component with the largest ``direction * D`` is taken (counter-clockwise, so ``D``
    has the sign of the direction), resampled at constant Euclidean speed and low-passed
    (Lanczos-smoothed Fourier truncation) to ``harmonics`` modes. By default it is smoothed
    only as much as needed: the fewest modes (4, 6, 8, 12, ...) whose loop keeps ``D`` within
    ``rtol`` of the polyline's and its length below ``1 + rtol`` times the polyline's. If a
    sample leaves the polygon the loop is shrunk towards the region's centroid (just enough),
    then re-timed at constant speed: ``timing='metric'`` (default when the field has a model
    and its metric) via :meth:`Stroke.retimed`, else constant Euclidean speed.
    """
    field, mesh = region.field, region.mesh
    n = _check_int(n, "n", 16)
    timing = _timing(field, timing)
    if not (isinstance(rtol, numbers.Real) and rtol > 0):
        raise ValueError(f"rtol must be a number > 0, got {rtol!r}")
    loops = [lp for lp in region.loops(level) if _signed_area(lp) > 0]
    if not loops:
        return None
    disp = [_polyline_displacement(field, lp) for lp in loops]
    best = int(np.argmax([region.direction * d for d in disp]))
    loop, d_region = loops[best], disp[best]
    l_region = _polyline_length(field, loop)
    a = _signed_area(loop)
    centre = np.sum((loop + np.roll(loop, -1, axis=0))
                    * _cross(loop, np.roll(loop, -1, axis=0))[:, None], axis=0) / (6 * a)
    if not mesh.polygon.contains(centre):
        centre = mesh.polygon.vertices.mean(axis=0)
    margin = 1e-9 * mesh.h

    def candidate(k: int) -> tuple[np.ndarray, float]:
        m = n
        while m < 4 * k:
            m *= 2
        return _shrink_into(_smooth(loop, k, m), mesh.polygon, centre, margin)

    if harmonics is None:
        for k in _HARMONICS:
            samples, shrink = candidate(k)
            trial = Stroke(samples, period)
            ok_d = abs(_stroke_displacement(field, trial.samples) - d_region) <= rtol * abs(
                d_region)
            if ok_d and _stroke_length(field, trial) <= (1 + rtol) * l_region:
                break
        harmonics = k
    else:
        samples, shrink = candidate(_check_int(harmonics, "harmonics", 1))
    stroke = Stroke(samples, period)
    count = 1 << min(13, max(10, math.ceil(math.log2(64 * harmonics))))  # 64 per mode
    with warnings.catch_warnings():
        # the retimed loop has more harmonics than K; 64 samples per mode resolve its speed to
        # ~1e-4 or better (reported as Seed.speed_spread) without retimed()'s long search
        warnings.simplefilter("ignore", RuntimeWarning)
        if timing == "metric":
            stroke = stroke.retimed("metric", field.model, field.params, n=count)
        else:
            stroke = stroke.retimed("euclidean", n=count)
    moved, s2 = _shrink_into(stroke.samples, mesh.polygon, centre, margin)
    if s2 < 1.0:
        stroke, shrink = Stroke(moved, period), shrink * s2
    if timing == "metric":
        speed = stroke.speed("metric", field.model, field.params)
    else:
        speed = stroke.speed("euclidean")
    spread = float((speed.max() - speed.min()) / speed.mean())
    return Seed(stroke, region.mu, region.direction, d_region,
                _stroke_displacement(field, stroke.samples), _stroke_length(field, stroke),
                shrink, harmonics, timing, spread)


def seeds(source: str | Model | Field | Frontier = "flapper4", polygon: Polygon | None = None,
          grid: int = 49, metric: str | None = None, mus: int | Sequence[float] = 8,
          params: LinkParams = PAPER, directions: Sequence[int] = DIRECTIONS,
          n: int = 256, timing: str | None = None, period: float = 1.0,
          refine: int = 4) -> list[Stroke]:
    """Global seeds for the stroke optimiser: the boundaries of the frontier's optimal regions
    (all directions, every ``mu``, the best-``D/L`` region included) as admissible
    constant-speed strokes; a ``-1`` seed has ``D < 0`` (reverse it to swim forwards). Pass a
    :class:`Frontier` to reuse one already computed."""
    front = source if isinstance(source, Frontier) else relax(
        source, polygon, grid, metric, mus, params, directions, refine=refine)
    out = []
    for region in front.regions:
        seed = extract_seed(region, n=n, timing=timing, period=period)
        if seed is not None:
            out.append(seed.stroke)
    return out


# ------------------------------------------------------------------------------- dual bound
def _sub_lattice(sub: int) -> tuple[np.ndarray, np.ndarray]:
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
class _Bounds:
    """Per triangle: upper bounds of ``F`` and ``-F``, the metric factor ``C`` with ``C^T C >=
    M/det M`` on the triangle, the oscillation of ``F`` and the metric's relative variation."""

    f_pos: np.ndarray
    f_neg: np.ndarray
    C: np.ndarray
    osc: np.ndarray
    eta: np.ndarray


def _triangle_bounds(mesh: Mesh, field: Field, sub: int = 4) -> _Bounds:
    """Sampled bounds of ``F`` and ``M`` on every triangle (see :func:`_max_bound`)."""
    bary, triples = _sub_lattice(sub)
    pts = np.einsum("pi,tid->tpd", bary, mesh.corners)  # (t, p, 2)
    F = field.F(pts)
    f_pos, f_neg = _max_bound(F, triples), _max_bound(-F, triples)
    osc = f_pos + f_neg
    Mc = field.M(mesh.centroids)
    Qc = Mc / np.linalg.det(Mc)[:, None, None]
    if field.metric is None:
        eye = np.broadcast_to(np.eye(2), Qc.shape).copy()
        return _Bounds(f_pos, f_neg, eye, osc, np.zeros(osc.shape))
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
    C = np.sqrt(1.0 + eta)[:, None, None] * _sqrtm(Qc)
    return _Bounds(f_pos, f_neg, C, osc, eta)


class _Dual:
    """The RT0 calibration program ``max lambda : phi°(sigma) <= 1, div sigma >= lambda Fbar``
    on a mesh (module docstring). The operators are built once; each :meth:`bound` builds and
    solves one cone program (``Fbar`` enters as data: a vector Parameter would make cvxpy's
    parametrised problem tensor grow like edges x triangles)."""

    def __init__(self, mesh: Mesh, C: np.ndarray, solver: str, options: dict) -> None:
        t = mesh.triangles.shape[0]
        e = mesh.edges.shape[0]
        p = mesh.corners
        tri, te = mesh.triangles, mesh.tri_edges
        nxt, prv = np.roll(tri, -1, axis=1), np.roll(tri, 1, axis=1)
        # edge i of T runs from vertex i+1 to i+2; the global normal is the right normal of
        # the sorted pair, so the local outward normal agrees with it when nxt < prv
        sign = np.where(nxt < prv, 1.0, -1.0)
        area = mesh.areas
        rows = np.repeat(np.arange(t), 3)
        self.div = sp.csr_matrix(((sign / area[:, None]).ravel(), (rows, te.ravel())),
                                 shape=(t, e))
        # sigma at vertex j of T: sum_{i != j} sign_i Q_{e_i} (p_j - p_i) / (2 |T|)
        r_idx, c_idx, vx, vy = [], [], [], []
        for j in range(3):
            for i in range(3):
                if i == j:
                    continue
                coef = sign[:, i] / (2 * area)
                d = p[:, j] - p[:, i]
                r_idx.append(3 * np.arange(t) + j)
                c_idx.append(te[:, i])
                vx.append(coef * d[:, 0])
                vy.append(coef * d[:, 1])
        r_idx, c_idx = np.concatenate(r_idx), np.concatenate(c_idx)
        self.Vx = sp.csr_matrix((np.concatenate(vx), (r_idx, c_idx)), shape=(3 * t, e))
        self.Vy = sp.csr_matrix((np.concatenate(vy), (r_idx, c_idx)), shape=(3 * t, e))
        self.C3 = np.repeat(C, 3, axis=0)  # (3t, 2, 2)
        C3 = self.C3
        self.X0 = (sp.diags(C3[:, 0, 0]) @ self.Vx + sp.diags(C3[:, 0, 1]) @ self.Vy).tocsr()
        self.X1 = (sp.diags(C3[:, 1, 0]) @ self.Vx + sp.diags(C3[:, 1, 1]) @ self.Vy).tocsr()
        self.solver, self.options = solver, options

    def bound(self, fbar: np.ndarray) -> tuple[float, bool, Status]:
        """Verified upper bound ``1/lambda`` on ``sup integral_E F / Per_M(E)`` for any ``F <=
        fbar`` (per triangle); ``(bound, verified, solver status)``."""
        if np.max(fbar) <= 0:
            return 0.0, True, Status.OPTIMAL
        q = cp.Variable(self.div.shape[1], name="flux")
        lam = cp.Variable(name="lambda")
        target = np.where(fbar < 0, (1 - _DUAL_SLACK) * fbar, fbar)
        cons = [cp.SOC(np.ones(self.X0.shape[0]), cp.vstack([self.X0 @ q, self.X1 @ q]),
                       axis=0),
                self.div @ q >= lam * target]
        problem = cp.Problem(cp.Maximize(lam), cons)
        status = _solve_quietly(problem, self.solver, self.options)
        if status is Status.FAILED or q.value is None:
            return math.inf, False, status
        qv = np.asarray(q.value, dtype=float)
        sx, sy = self.Vx @ qv, self.Vy @ qv
        cx = self.C3[:, 0, 0] * sx + self.C3[:, 0, 1] * sy
        cy = self.C3[:, 1, 0] * sx + self.C3[:, 1, 1] * sy
        rho = max(float(np.max(np.hypot(cx, cy))), 1e-300)
        div = (self.div @ qv) / rho  # now phi°(sigma) <= 1 holds exactly at the vertices
        pos, neg, zero = fbar > 0, fbar < 0, fbar == 0
        lam_hi = float(np.min(div[pos] / fbar[pos]))
        lam_lo = float(np.max(div[neg] / fbar[neg])) if np.any(neg) else -math.inf
        ok = lam_hi > 0 and lam_lo <= lam_hi and bool(np.all(div[zero] >= 0))
        return (1.0 / lam_hi if ok else math.inf), ok, status


def _solve_quietly(problem: cp.Problem, solver: str, options: dict) -> Status:
    """Solve, mapping the outcome to :class:`Status` (cvxpy's accuracy warning included)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            problem.solve(solver=solver, **options)
        except cp.error.SolverError:
            return Status.FAILED
    return Status.from_cvxpy(problem.status)


def certified_bound(source: str | Model | Field = "flapper4", polygon: Polygon | None = None,
                    grid: int = 49, metric: str | None = None, params: LinkParams = PAPER,
                    U: float = 1.0, sub: int = 4, solver: str = "CLARABEL",
                    solver_options: dict | None = None, refine: int = 4,
                    relaxation: Relaxation | None = None) -> Bound:
    """``Lambda = sup |D|/L`` over all strokes in the polygon, bracketed: the certified upper
    bound (dual RT0 calibration, ``sub``-point sampling of ``F`` and ``M`` per triangle edge)
    and the achievable primal value; the minimal effort per distance ``E/D`` at mean speed
    ``U`` is at least ``U / upper^2`` (the theorem in the module docstring), and the best
    region's boundary at constant metric speed (``Bound.optimum``) nearly attains
    ``U / lower^2``. Pass ``relaxation`` to reuse a compiled :class:`Relaxation`.
    """
    start = time.perf_counter()
    if not (isinstance(U, numbers.Real) and math.isfinite(U) and U > 0):
        raise ValueError(f"U (the mean swimming speed) must be a finite number > 0, got {U!r}")
    sub = _check_int(sub, "sub", 1)
    rel = relaxation if relaxation is not None else Relaxation(
        source, polygon, grid, metric, params, solver, solver_options, refine)
    field, mesh = rel.field, rel.mesh
    tb = _triangle_bounds(mesh, field, sub)
    dual = _Dual(mesh, tb.C, rel.solver, rel.solver_options)
    upper, lower, verified, best = {}, {}, True, None
    for d, fbar in ((1, tb.f_pos), (-1, tb.f_neg)):
        up, ok, _ = dual.bound(fbar)
        upper[d] = up
        verified = verified and ok
        lam, region = rel.threshold(d)
        lower[d] = lam
        if best is None or lam > best[0]:
            best = (lam, region)
    ratio, ratio_lower = max(upper.values()), max(lower.values())
    seed = extract_seed(best[1]) if best is not None and not best[1].empty else None
    opt_ratio = opt_obj = math.nan
    if seed is not None:
        opt_ratio = abs(seed.D) / seed.length
        if field.model is not None and field.metric is not None:
            from geoflap.torque import energy_cost

            period = abs(seed.D) / U
            E = float(energy_cost(field.model, seed.stroke.samples, period, field.params))
            opt_obj = E / abs(seed.D)
    return Bound(ratio, ratio_lower, upper, lower,
                 U / ratio**2 if ratio > 0 else math.inf,
                 U / ratio_lower**2 if ratio_lower > 0 else math.inf,
                 float(U), verified, mesh.grid, int(mesh.triangles.shape[0]),
                 field.metric_kind, seed, opt_ratio, opt_obj, time.perf_counter() - start)

"""Convex relaxation of stroke design: the displacement-length frontier of regions of the
admissible polygon, as a cone program over P1 functions (CVXPY).

Notation
--------
* ``P``: a convex admissible polygon (:class:`geoflap.admissible.region.Polygon`); ``theta`` in
  ``P``; ``F`` the displacement density and ``M`` the length metric of a
  :class:`~geoflap.relax.field.Field` (:mod:`geoflap.relax.field`: a loop of winding function ``w``
  moves
  by ``D = integral F w``; its length is ``L = closed integral sqrt(gamma'^T M gamma') dt``,
  whose element along a curve of unit normal ``n`` is ``phi(n) ds``, ``phi(p) = sqrt(p^T
  adj(M) p)``).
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
of :mod:`geoflap.relax.bound` (``D/L <= Lambda``, hence ``E/D >= U/Lambda^2``) holds for every
winding.

Discretisation (primal, P1)
---------------------------
On a triangulation of ``P`` (:func:`geoflap.relax.mesh.build_mesh`, graded by
:func:`geoflap.relax.mesh.refine_mesh`), ``u`` is continuous piecewise-linear. ``TV_M`` of a P1
function is its exact continuum total variation (``M`` frozen at the triangle centroid,
``O(h^2)``), and ``D(u)`` is a degree-4 quadrature of ``integral F u``. The discrete problem is
the continuum problem restricted to P1 functions, so (up to the ``O(h^2)`` quadrature of ``F``
and ``M``) its ``Lambda_h`` is *achievable* and *below* ``Lambda``: a mesh cannot draw an
arbitrary boundary sharply, and the P1 TV of the best region's mesh approximation
over-estimates its length. Every frontier point is achieved on average over thresholds, so the
primal frontier lies on or below the true one. It is not an upper bound: the dual calibration
of :func:`geoflap.relax.bound.certified_bound` is. The regions' boundaries become strokes in
:mod:`geoflap.relax.seeding`.

This module also re-exports, for existing callers, the field (:mod:`geoflap.relax.field`), the mesh
(:mod:`geoflap.relax.mesh`), the seeds (:mod:`geoflap.relax.seeding`) and the certified bound
(:mod:`geoflap.relax.bound`); the last two are loaded on first use, since they build on this module.
"""

from __future__ import annotations

import enum
import math
import numbers
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from geoflap.admissible.region import Polygon
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model
from geoflap.relax.field import METRICS, Field, as_field, model_field, polyline_length, spd_sqrt
from geoflap.relax.levelset import level_loops, superlevel_triangles
from geoflap.relax.mesh import (
    QUAD_BARY,
    QUAD_WEIGHTS,
    Mesh,
    build_mesh,
    refine_mesh,
    triangle_areas,
)
from geoflap.validate import check_int

__all__ = [
    "DIRECTIONS",
    "METRICS",
    "SOLVERS",
    "Field",
    "Frontier",
    "FrontierPoint",
    "Mesh",
    "Region",
    "Relaxation",
    "Status",
    "as_field",
    "build_mesh",
    "model_field",
    "refine_mesh",
    "relax",
    "solve_cone",
]

#: ``+1``: maximise ``D``; ``-1``: maximise ``-D``.
DIRECTIONS = (1, -1)
#: Conic solvers that ship with cvxpy and handle second-order cones.
SOLVERS = ("CLARABEL", "SCS")


# ------------------------------------------------------------------------------ cone programs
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


def solve_cone(problem: cp.Problem, solver: str, options: dict) -> Status:
    """``problem.solve(solver=solver, **options)`` with cvxpy's warnings silenced, the outcome
    mapped to :class:`Status` (a solver error or cvxpy's accuracy warning included)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            problem.solve(solver=solver, **options)
        except cp.error.SolverError:
            return Status.FAILED
    return Status.from_cvxpy(problem.status)


# ------------------------------------------------------------------------------- P1 operators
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
    """The discrete ``D`` and ``TV_M`` of P1 functions: ``D(u) = sum_T integral_T F u``
    (degree-4 rule), ``TV_M(u) = sum_T |T| |B_T grad u|_T`` with ``B_T = adj(M_T)^(1/2)`` at
    the centroid (``phi(p) = |B p|``), plus the jump to 0 across ``dP``: ``sum_e phi(n_e) |e|
    (u_a + u_b) / 2`` over the boundary edges ``e = (a, b)`` (``M`` at their midpoints)."""
    t = mesh.triangles
    n = mesh.nodes.shape[0]
    pts = np.einsum("qi,kid->kqd", QUAD_BARY, mesh.corners)
    Fq = field.F(pts)  # (t, q)
    load_t = mesh.areas[:, None] * np.einsum("kq,q,qi->ki", Fq, QUAD_WEIGHTS, QUAD_BARY)
    load = np.bincount(t.ravel(), load_t.ravel(), minlength=n)
    B = spd_sqrt(_adj(field.M(mesh.centroids)))  # phi(p) = |B p|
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
        return level_loops(self.mesh, self.u, self._level(level))

    def displacement(self, level: float = 0.5) -> float:
        """``integral of F over {u > level}`` (exact clipping of the P1 level set, degree-4
        quadrature): the ``D`` of its counter-clockwise boundary."""
        corners, signs = superlevel_triangles(self.mesh, self.u, self._level(level))
        if corners.shape[0] == 0:
            return 0.0
        return float(signs @ self.mesh.integrate(self.field.F, corners))

    def area(self, level: float = 0.5) -> float:
        """Euclidean area of ``{u > level}`` (rad^2)."""
        corners, signs = superlevel_triangles(self.mesh, self.u, self._level(level))
        if corners.shape[0] == 0:
            return 0.0
        return float(signs @ np.abs(triangle_areas(corners)))

    def perimeter(self, level: float = 0.5) -> float:
        """Length of the boundary of ``{u > level}`` in the field's metric (midpoint rule on
        each segment)."""
        return sum(polyline_length(self.field, lp) for lp in self.loops(level))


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
        return {"mu": self.mu if math.isfinite(self.mu) else None, "D": self.D,
                "length": self.length,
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
            raise ValueError(f"mesh must be a geoflap.relax.mesh.Mesh or None, got {mesh!r}")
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
        status = solve_cone(problem, self.solver, self.solver_options)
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
                 directions: Sequence[int] = DIRECTIONS,
                 progress: Callable[[str], None] | None = None) -> Frontier:
        """Sweep ``mu``: ``mus`` values per direction (for a count: ``Lambda_h k / mus``,
        ``k = 1..mus-1``, and ``Lambda_h / (4 mus)`` in place of ``k = 0``, where the length of
        the largest-``D`` region would be undetermined; or the given values), plus the
        threshold point ``mu = Lambda_h``. ``progress(message)`` is called before each
        cone program."""
        start = time.perf_counter()
        say = progress if progress is not None else (lambda message: None)
        directions = tuple(_check_direction(d) for d in directions)
        if isinstance(mus, numbers.Integral) and not isinstance(mus, bool):
            count = check_int(mus, "mus", 1)
            values = None
        else:
            values = [float(m) for m in mus]
            if not values or not all(math.isfinite(m) and m >= 0 for m in values):
                raise ValueError(f"mus must be a count >= 1 or a list of numbers >= 0, got "
                                 f"{mus!r}")
        points, regions, ratio = [], [], {}
        for d in directions:
            say(f"direction {d:+d}: ratio program (the best D/L)")
            lam, best = self.threshold(d)
            ratio[d] = lam
            if values is not None:
                grid_mu = values
            elif math.isfinite(lam):
                grid_mu = [lam * max(k, 0.25) / count for k in range(count)]
            else:
                grid_mu = []  # the ratio program failed; its point below says so
            for k, mu in enumerate(grid_mu):
                say(f"direction {d:+d}: weight {k + 1}/{len(grid_mu)} (mu = {mu:.4g})")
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


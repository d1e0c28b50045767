"""A certified bound on distance per length, hence on effort per distance, for every stroke in
a convex polygon: the dual (Raviart-Thomas) calibration of the relaxation
(:mod:`geoflap.relax.program`, whose notation this module uses: ``F``, ``M``, ``phi``,
``phi°``, ``TV_M``, ``Per_M``, ``Lambda_+-``).

Every closed stroke in ``P`` with net motion ``D > 0`` and metric length ``L`` has ``D/L <=
Lambda``, so at mean speed ``U`` its energy cost per distance is ``E/D >= U / Lambda^2``.
:func:`certified_bound` returns an upper bound ``1/lambda`` on ``Lambda`` from an RT0 field
``sigma`` with ``phi°(sigma) <= 1`` and ``div sigma >= lambda Fbar_T`` on the relaxation's
mesh, checked a posteriori; with the interval enclosures of :mod:`geoflap.relax.enclosure`
(the default for the flapper) that check runs in interval arithmetic and the bound is a
proof (``Bound.rigorous``), otherwise an estimate from sampled per-triangle maxima
(:func:`geoflap.relax.mesh.triangle_bounds`).

The theorem, its proof, why the dual discretisation keeps it valid, and the measured table
(``experiments/bound_table.py``) are in ``docs/methods/relaxation.md``.
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from geoflap.admissible.region import Polygon
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model
from geoflap.relax.field import Field
from geoflap.relax.interval import Interval
from geoflap.relax.mesh import Mesh, TriangleBounds, triangle_bounds, triangle_enclosures
from geoflap.relax.program import Relaxation, Status, solve_cone
from geoflap.relax.seeding import Seed, extract_seed
from geoflap.validate import check_int

__all__ = ["Bound", "certified_bound"]

# Relaxation of the dual's F < 0 rows, so the solver's slack cannot break the a-posteriori check.
_DUAL_SLACK = 1e-6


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
    rigorous: bool
    seconds: float

    def as_dict(self) -> dict[str, object]:
        """JSON-ready; numbers that do not apply (``optimum_speed_objective`` without a model
        metric, the optimum's ratio without a seed) are ``None``, never NaN."""
        return {k: _finite(v) for k, v in {
            "sup_D_over_L": self.ratio, "sup_D_over_L_achievable": self.ratio_lower,
            "upper": {str(k): _finite(v) for k, v in self.upper.items()},
            "lower": {str(k): _finite(v) for k, v in self.lower.items()},
            "speed_objective": self.speed_objective,
            "speed_objective_achievable": self.speed_objective_achievable,
            "U": self.U, "verified": self.verified, "certified": self.certified,
            "grid": self.grid, "triangles": self.triangles, "metric": self.metric,
            "optimum_D_over_L": self.optimum_ratio,
            "optimum_speed_objective": self.optimum_speed_objective,
            "rigorous": self.rigorous, "seconds": self.seconds,
        }.items()}

    @property
    def certified(self) -> bool:
        """A proof: rigorous per-triangle bounds and a verified dual (only then may ``ratio``
        be called certified; otherwise it is an estimate)."""
        return bool(self.rigorous and self.verified)


def _finite(x: object) -> object:
    return None if isinstance(x, float) and not math.isfinite(x) else x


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
        self.mesh, self.sign = mesh, sign

    def bound(self, fbar: np.ndarray, exact: TriangleBounds | None = None,
              ) -> tuple[float, bool, Status]:
        """Verified upper bound ``1/lambda`` on ``sup integral_E F / Per_M(E)`` for any ``F <=
        fbar`` (per triangle); ``(bound, verified, solver status)``. With ``exact`` (rigorous
        per-triangle bounds) the a posteriori check runs in interval arithmetic too
        (:meth:`_interval_check`)."""
        if np.max(fbar) <= 0:
            return 0.0, True, Status.OPTIMAL
        q = cp.Variable(self.div.shape[1], name="flux")
        lam = cp.Variable(name="lambda")
        target = np.where(fbar < 0, (1 - _DUAL_SLACK) * fbar, fbar)
        cons = [cp.SOC(np.ones(self.X0.shape[0]), cp.vstack([self.X0 @ q, self.X1 @ q]),
                       axis=0),
                self.div @ q >= lam * target]
        problem = cp.Problem(cp.Maximize(lam), cons)
        status = solve_cone(problem, self.solver, self.options)
        if status is Status.FAILED or q.value is None:
            return math.inf, False, status
        qv = np.asarray(q.value, dtype=float)
        if exact is not None and exact.rigorous:
            up, ok = self._interval_check(qv, fbar, exact)
            return up, ok, status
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

    def _interval_check(self, qv: np.ndarray, fbar: np.ndarray,
                        tb: TriangleBounds) -> tuple[float, bool]:
        """The a posteriori check with every rounding enclosed: the solver's fluxes ``qv``
        (exact data) define the RT0 field; its vertex values and divergence, the metric
        factor (``C`` scaled by ``1 + 1e-10``, proved to satisfy ``C^T C >= (1 + eta) Q_T``),
        ``phi°`` at the vertices, the scale ``rho`` and ``lambda`` are all intervals, and the
        bound ``1/lambda`` is rounded up."""
        corners, te = self.mesh.corners, self.mesh.tri_edges
        P = [[Interval(corners[:, j, k]) for k in (0, 1)] for j in range(3)]
        e1 = [P[1][k] - P[0][k] for k in (0, 1)]
        e2 = [P[2][k] - P[0][k] for k in (0, 1)]
        signed = e1[0] * e2[1] - e1[1] * e2[0]  # twice the signed area
        if not np.all((signed.lo > 0) | (signed.hi < 0)):
            return math.inf, False
        flip = signed.hi < 0
        twice = Interval(np.where(flip, -signed.hi, signed.lo),
                         np.where(flip, -signed.lo, signed.hi))  # twice the area
        flux = self.sign * qv[te]  # (t, 3), exact: signs are +-1
        div = 2.0 * (Interval(flux[:, 0]) + Interval(flux[:, 1]) + Interval(flux[:, 2])) / twice
        C = tb.C * (1.0 + 1e-10)
        c = [[Interval(C[:, a, b]) for b in (0, 1)] for a in (0, 1)]
        s = Interval(np.ones_like(tb.eta)) + Interval(tb.eta)
        Q = [[Interval(tb.Q_T[:, a, b]) for b in (0, 1)] for a in (0, 1)]
        K11 = c[0][0] * c[0][0] + c[1][0] * c[1][0] - s * Q[0][0]
        K12 = c[0][0] * c[0][1] + c[1][0] * c[1][1] - s * Q[0][1]
        K22 = c[0][1] * c[0][1] + c[1][1] * c[1][1] - s * Q[1][1]
        if not (np.all(K11.lo >= 0) and np.all(K22.lo >= 0)
                and np.all((K11 * K22 - K12 * K12).lo >= 0)):
            return math.inf, False
        phi = 0.0
        for j in range(3):
            sigma = [Interval(np.zeros(te.shape[0]))] * 2
            for i in range(3):
                if i != j:
                    w = Interval(flux[:, i]) / twice
                    sigma = [sigma[k] + w * (P[j][k] - P[i][k]) for k in (0, 1)]
            v = [c[a][0] * sigma[0] + c[a][1] * sigma[1] for a in (0, 1)]
            norm2 = v[0] ** 2 + v[1] ** 2
            phi = max(phi, float(np.max(np.sqrt(norm2.hi))) * (1.0 + 2.0**-51))
        phi = max(phi, 1e-300)
        div = div / phi  # now phi°(sigma) <= 1 on every triangle, proved
        pos, neg, zero = fbar > 0, fbar < 0, fbar == 0
        lam_hi = float(np.min((Interval(div.lo[pos]) / fbar[pos]).lo))
        lam_lo = float(np.max((Interval(div.lo[neg]) / fbar[neg]).hi)) if np.any(neg) \
            else -math.inf
        ok = lam_hi > 0 and lam_lo <= lam_hi and bool(np.all(div.lo[zero] >= 0))
        if not ok:
            return math.inf, False
        return float((Interval(np.array(1.0)) / lam_hi).hi), True


def certified_bound(source: str | Model | Field = "flapper4", polygon: Polygon | None = None,
                    grid: int = 49, metric: str | None = None, params: LinkParams = PAPER,
                    U: float = 1.0, sub: int = 4, solver: str = "CLARABEL",
                    solver_options: dict | None = None, refine: int = 4,
                    relaxation: Relaxation | None = None, rigorous: bool | None = None,
                    split: int = 8, progress: Callable[[str], None] | None = None) -> Bound:
    """``Lambda = sup |D|/L`` over all strokes in the polygon, bracketed: the certified upper
    bound (dual RT0 calibration, ``sub``-point sampling of ``F`` and ``M`` per triangle edge)
    and the achievable primal value; the minimal effort per distance ``E/D`` at mean speed
    ``U`` is at least ``U / upper^2`` (the theorem: docs/methods/relaxation.md), and the best
    region's boundary at constant metric speed (``Bound.optimum``) nearly attains
    ``U / lower^2``. Pass ``relaxation`` to reuse a compiled :class:`Relaxation`.

    ``rigorous``: per-triangle bounds of ``F`` and ``M`` by interval arithmetic
    (:func:`geoflap.relax.mesh.triangle_enclosures`, ``split x split`` sub-boxes per triangle), the
    default where the field has an enclosure (flapper4); ``False``: the sampled estimates
    (:func:`geoflap.relax.mesh.triangle_bounds`, ``sub``). ``Bound.rigorous`` says which was used.
    ``progress(message)`` is called before each phase.
    """
    start = time.perf_counter()
    say = progress if progress is not None else (lambda message: None)
    if not (isinstance(U, numbers.Real) and math.isfinite(U) and U > 0):
        raise ValueError(f"U (the mean swimming speed) must be a finite number > 0, got {U!r}")
    sub = check_int(sub, "sub", 1)
    rel = relaxation if relaxation is not None else Relaxation(
        source, polygon, grid, metric, params, solver, solver_options, refine)
    field, mesh = rel.field, rel.mesh
    if rigorous is None:
        rigorous = field.enclosure is not None
    if rigorous and field.enclosure is None:
        raise ValueError(f"rigorous=True needs an interval enclosure of the field "
                         f"{field.label!r} (geoflap.relax.enclosure); it has none: pass "
                         f"rigorous=False for the sampled estimates")
    say("per-triangle bounds of F and M " + ("by interval arithmetic" if rigorous
                                             else "by sampling (an estimate)"))
    tb = triangle_enclosures(mesh, field, split) if rigorous else triangle_bounds(mesh, field,
                                                                               sub)
    dual = _Dual(mesh, tb.C, rel.solver, rel.solver_options)
    upper, lower, verified, best = {}, {}, True, None
    for d, fbar in ((1, tb.f_pos), (-1, tb.f_neg)):
        say(f"direction {d:+d}: dual program and its check")
        up, ok, _ = dual.bound(fbar, tb)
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
            from geoflap.dynamics.torque import energy_cost

            period = abs(seed.D) / U
            E = float(energy_cost(field.model, seed.stroke.samples, period, field.params))
            opt_obj = E / abs(seed.D)
    return Bound(ratio, ratio_lower, upper, lower,
                 U / ratio**2 if ratio > 0 else math.inf,
                 U / ratio_lower**2 if ratio_lower > 0 else math.inf,
                 float(U), verified, mesh.grid, int(mesh.triangles.shape[0]),
                 field.metric_kind, seed, opt_ratio, opt_obj, bool(rigorous),
                 time.perf_counter() - start)

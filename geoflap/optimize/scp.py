"""Optimal strokes by sequential convex programming (SCP) with OSQP.

Decision vector ``x = (q_0, ..., q_{N-1})`` (2N,), the shapes at ``N`` uniform time nodes of one
period (periodic). Nodes rather than Fourier coefficients because the admissible polygon
``G q <= h`` is then an exact linear constraint *at every node*, and the variational torques
couple only neighbouring nodes, so every QP is sparse (banded) and its sparsity never changes.

Objectives (``C`` is the cost: torque effort ``W`` or energy ``E``; ``D`` the displacement):

* ``paper``     ``C / |D|`` at period ``T`` (Ross's ``delta``; ill-posed here, see
  :mod:`geoflap.analysis.smallstroke`),
* ``speed``     effort per distance at mean speed ``U`` with ``T = D/U``: ``W = W_1 / T^3`` so
  ``W/D = U^3 W_1 / D^4`` (``E/D = U E_1 / D^2``), ``W_1, E_1`` at period 1; the optimal loop
  is independent of ``U``,
* ``distance``  least ``C`` at period ``T`` with ``D = D0``.

All ratios are ``f = C / (s D)^p`` (``s`` the stroke direction, ``p = 1, 4`` or ``2``). Each
SCP iteration solves a QP of :mod:`geoflap.optimize.qp`,

    min_d  1/2 d^T H d + c^T d
    s.t.   G (q_k + d_k) <= h  (every node),  |d|_inf <= rho,  one row in grad D,

with exact second derivatives (:func:`geoflap.optimize.transcription.second_order`; for SE(2) frames
``Hess D`` is a difference of its exact gradient).

* Ratios (:func:`_optimize_ratio`): a damped Newton SCP on ``log f``, ``c = grad log f``
  (the Dinkelbach linearisation ``(grad C - f p (sD)^{p-1} s grad D) / (sD)^p``, over ``f``)
  and ``H = Hess log f + lambda S`` with Marquardt's diagonal ``S``; the model of ``log f``
  rather than ``f`` because ``f`` falls through orders of magnitude while the stroke grows
  (it scales like a power of the stroke's size). ``lambda`` is the trust-region parameter
  (Levenberg-Marquardt), ``rho`` only caps a node's move (``max_step``), and the row is
  ``s(D + grad D . d) >= sD/2``. The Hessian is not convexified: ``lambda`` rises until
  ``H`` is positive definite on the active face, so as ``lambda -> 0`` the steps are
  Newton's. Each QP is solved exactly by the node-face active-set iteration
  (:func:`geoflap.optimize.qp.face_step`) warm-started from the last step's active set,
  with one OSQP problem per run (fixed sparsity, updated in place, warm-started) finding
  the active set when that does not settle (:meth:`NodeQP.solve_on_faces`).
* ``distance`` (:func:`_optimize_distance`): a box trust region ``rho`` on the Lagrangian
  ``C + y D``, made convex (:func:`geoflap.optimize.qp.convexify`); the row is the equality
  ``D + grad D . d = D0``, moved towards ``D0`` by at most half of what the QP's feasible
  set reaches (:func:`_reach`, exact: the row is always attainable); each trial point is put
  back on ``D = D0`` (:func:`_restore_distance`), a start that swims the other way is run
  backwards in time, and one short of ``D0`` is first grown by the speed objective. Each
  QP: OSQP finds the active set and :func:`geoflap.optimize.qp.refine` solves that face's
  KKT system exactly (:meth:`NodeQP.solve`).

Steps are accepted on the true objective (``log f``, or ``C + sigma |D - D0|``) with a
trust-region ratio test. Convergence: a predicted decrease below ``tol`` and a first-order
residual (NNLS over the active normals) below ``kkt_tol``.
"""

from __future__ import annotations

import contextlib
import enum
import io
import sys
import threading
import time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import nnls
from threadpoolctl import threadpool_limits

from geoflap.admissible.region import Polygon, diamond
from geoflap.dynamics.efficiency import evaluate
from geoflap.geometry.reduction import Reduced
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import get_model
from geoflap.optimize import transcription as discrete
from geoflap.optimize.qp import (
    Indefinite,
    NodeQP,
    convexify,
    decrease,
)
from geoflap.stroke.stroke import Stroke

OBJECTIVES = ("paper", "speed", "distance")
COSTS = ("torque", "energy")


class Status(enum.Enum):
    """Outcome of an optimisation; the value is a readable message."""

    CONVERGED = "converged"
    DEGENERATE = "degenerate: the stroke shrinks to a point"
    TRUST_REGION_COLLAPSED = "trust region collapsed"
    ITERATION_LIMIT = "iteration limit reached"
    SOLVER_FAILURE = "QP solver failure"
    UNREACHED = "the prescribed displacement D0 is not reached"


@dataclass(frozen=True)
class Problem:
    """An optimal-stroke problem: model, parameters, objective, cost and constraints."""

    model: str = "flapper4"
    params: LinkParams = PAPER
    objective: str = "speed"
    cost: str = "torque"
    period: float = 1.0
    speed: float = 1.0
    distance: float | None = None
    polygon: Polygon = field(default_factory=diamond)

    def __post_init__(self) -> None:
        get_model(self.model)
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        if self.cost not in COSTS:
            raise ValueError(f"cost must be one of {COSTS}, got {self.cost!r}")
        for name in ("period", "speed"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0:
                raise ValueError(f"{name} must be finite and > 0, got {v!r}")
        if self.objective == "distance":
            if self.distance is None or not np.isfinite(self.distance) or self.distance == 0:
                raise ValueError(
                    f"the distance objective needs a finite non-zero distance D0 "
                    f"(--distance), got {self.distance!r}"
                )

    @property
    def power(self) -> int:
        """``p`` of the ratio ``C / D^p`` (0 for the distance objective)."""
        if self.objective == "paper":
            return 1
        if self.objective == "speed":
            return 4 if self.cost == "torque" else 2
        return 0

    @property
    def cost_period(self) -> float:
        """The period at which ``C`` is computed (1 for ``speed``: ``C_1``)."""
        return 1.0 if self.objective == "speed" else self.period

    def prefactor(self) -> float:
        """``U^3`` (torque) or ``U`` (energy) for ``speed``; 1 otherwise."""
        if self.objective != "speed":
            return 1.0
        return self.speed**3 if self.cost == "torque" else self.speed

    def value(self, C: float, D: float) -> float:
        """The objective from the cost (at :attr:`cost_period`) and the displacement."""
        if self.objective == "distance":
            return C
        return self.prefactor() * C / abs(D) ** self.power


@dataclass(frozen=True)
class OptimizeResult:
    """Outcome of :func:`optimize_stroke`.

    ``value``: the objective re-evaluated spectrally on the final stroke (the continuous
    problem); ``discrete_value``: the discretised objective the SCP minimised; ``W, D,
    delta``: spectral re-evaluation at the problem's period (for ``speed``: at ``T = D/U``);
    ``history``: accepted discrete objective values; ``residual``: first-order (KKT)
    residual of the discrete problem at the end, relative to the gradient scale;
    ``theta_star``: where a degenerate stroke shrinks to.
    """

    stroke: Stroke
    status: Status
    value: float
    discrete_value: float
    W: float
    D: float
    delta: float
    E: float
    history: tuple[float, ...]
    residual: float
    iterations: int
    qp_status: str
    theta_star: tuple[float, float] | None
    seconds: float
    message: str = ""


@dataclass
class _Eval:
    """Discrete cost, displacement and their derivatives at one iterate."""

    C: float
    grad_C: np.ndarray
    H: np.ndarray
    D: float
    grad_D: np.ndarray
    hess_D: np.ndarray | None


def _evaluate(problem: Problem, q: np.ndarray, lower: Reduced | None = None) -> _Eval:
    return _Eval(*discrete.second_order(problem.model, q, problem.cost_period,
                                        problem.params, problem.cost, lower=lower))


def _first_order_residual(g: np.ndarray, normals: np.ndarray, free: np.ndarray | None,
                          norm: float) -> float:
    """``min |g + N^T lam + mu f|_inf / norm`` over ``lam >= 0`` (``N`` the normals of the
    constraints active at the iterate, ``f`` an equality's gradient with free ``mu``): the
    first-order (KKT) residual of the discrete problem, relative to ``norm`` (the size of the
    cost's gradient term)."""
    cols = [normals.T]
    if free is not None:
        cols += [free[:, None], -free[:, None]]
    B = np.hstack(cols)
    r = g
    if B.shape[1]:
        lam, _ = nnls(B, -g)
        r = g + B @ lam
    return float(np.max(np.abs(r)) / max(norm, 1e-300))


def _reach(g: np.ndarray, G: np.ndarray, slack: np.ndarray, rho: float) -> tuple[float, float]:
    """The largest decrease and increase of the linearised ``D + g.d`` over the QP's feasible
    set: ``-min`` and ``max`` of ``g.d`` over ``|d|_inf <= rho`` and ``G d_k <= slack_k`` at
    every node. The set is a product of small convex polygons, so each node's extremes lie on
    one of its vertices: the feasible intersections of two of its constraint lines.

    ``g``: (N, 2); ``G``: (m, 2); ``slack``: (N, m), ``h - G q_k``.
    """
    n, m = slack.shape
    rows = np.vstack([np.eye(2), -np.eye(2), G])  # (4 + m, 2)
    rhs = np.hstack([np.full((n, 4), rho), np.maximum(slack, 0.0)])  # (N, 4 + m)
    i, j = np.triu_indices(rows.shape[0], 1)
    a, b = rows[i], rows[j]  # the line pairs, (P, 2)
    det = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    keep = np.abs(det) > 1e-12
    a, b, det, i, j = a[keep], b[keep], det[keep], i[keep], j[keep]
    ri, rj = rhs[:, i], rhs[:, j]  # (N, P)
    x = (ri * b[:, 1] - rj * a[:, 1]) / det  # Cramer's rule for each node and pair
    y = (a[:, 0] * rj - b[:, 0] * ri) / det
    ok = np.all(x[..., None] * rows[:, 0] + y[..., None] * rows[:, 1]
                <= rhs[:, None, :] + 1e-12 * max(rho, 1.0), axis=-1)
    val = x * g[:, :1] + y * g[:, 1:]
    up = np.where(ok, val, 0.0).max(axis=1)  # d = 0 is feasible: extremes bracket 0
    down = np.where(ok, val, 0.0).min(axis=1)
    return float(-down.sum()), float(up.sum())


def _restore_distance(problem: Problem, q: np.ndarray, reach: float,
                      rounds: int = 4) -> np.ndarray | None:
    """``q`` moved onto ``D(q) = D0`` by Gauss-Newton moves ``g (D0 - D)/|g|^2`` along
    ``g = grad D``, each projected onto the polygon; ``None`` if that does not get within
    ``1e-12 |D0|`` or moves a node farther than ``reach``."""
    n = q.shape[0]
    target = float(problem.distance)
    start, p = q, q
    for _ in range(rounds):
        D, g = discrete.displacement(problem.model, p, problem.params)
        if abs(D - target) <= 1e-12 * abs(target):
            return p
        p = problem.polygon.project(p + (g * (target - D) / max(float(g @ g), 1e-300))
                                    .reshape(n, 2))
        if float(np.max(np.abs(p - start))) > reach:
            return None
    D, _ = discrete.displacement(problem.model, p, problem.params)
    return p if abs(D - target) <= 1e-12 * abs(target) else None


def _gain(problem: Problem, merit: float, new: float) -> float:
    """The decrease of the merit that the model's prediction is compared with: ``merit -
    new`` for the distance objective, ``merit log(merit/new)`` (the decrease of ``log f`` in
    the units of ``f``) for the ratios."""
    if problem.objective == "distance":
        return merit - new
    if not (np.isfinite(new) and new > 0):
        return -np.inf
    return merit * float(np.log(merit / new))


def _merit(problem: Problem, ev: _Eval, sign: float, sigma: float) -> float:
    if problem.objective == "distance":
        return ev.C + sigma * abs(ev.D - problem.distance)
    return _ratio(problem, ev.C, ev.D, sign)


def _ratio(problem: Problem, C: float, D: float, sign: float) -> float:
    """``pref C / (sD)^p``, infinite when the stroke swims the wrong way (``sD <= 0``)."""
    if sign * D <= 0:
        return np.inf
    return problem.prefactor() * C / (sign * D) ** problem.power


def optimize_stroke(*args, **kwargs) -> OptimizeResult:
    """Optimise a stroke by SCP (see :func:`_optimize_stroke` for the arguments).

    BLAS runs single-threaded inside: the matrices are small (2N x 2N), where thread start-up
    costs ten times the work. OSQP prints some notices and failures (of its polishing, which
    the SCP recovers from) to ``sys.stdout`` whatever its ``verbose`` setting; that would
    corrupt ``--json`` output, so ``sys.stdout`` is muted meanwhile.
    """
    with threadpool_limits(limits=1, user_api="blas"), _muted_stdout():
        return _optimize_stroke(*args, **kwargs)


_MUTE_LOCK = threading.Lock()
_MUTE: dict = {"depth": 0, "saved": None}


class _Sink(io.TextIOBase):
    """A text stream that drops everything written to it."""

    def write(self, text: str) -> int:
        return len(text)


@contextlib.contextmanager
def _muted_stdout():
    """Point ``sys.stdout`` at a sink (reentrant and thread-safe: the first caller in swaps
    it, the last one out restores it)."""
    with _MUTE_LOCK:
        if _MUTE["depth"] == 0:
            _MUTE["saved"] = sys.stdout
            sys.stdout = _Sink()
        _MUTE["depth"] += 1
    try:
        yield
    finally:
        with _MUTE_LOCK:
            _MUTE["depth"] -= 1
            if _MUTE["depth"] == 0:
                sys.stdout = _MUTE["saved"]


def _optimize_stroke(
    problem: Problem,
    initial: Stroke | np.ndarray,
    nodes: int | None = None,
    max_iter: int = 200,
    tol: float = 1e-9,
    kkt_tol: float = 1e-6,
    trust_radius: float = 0.2,
    min_size: float = 1e-3,
    grow_to: float | None = None,
    max_step: float = 1.0,
) -> OptimizeResult:
    """Optimise a stroke from ``initial`` (a :class:`Stroke` or samples (N, 2)) by SCP.

    ``nodes``: number of time nodes (default: the initial stroke's samples, resampled).
    Stops with :class:`Status` ``CONVERGED`` when the predicted decrease falls below ``tol``
    (relative) and the first-order residual below ``kkt_tol``, ``DEGENERATE`` when the
    loop's size falls below ``min_size`` rad (it is shrinking to a point),
    ``TRUST_REGION_COLLAPSED``, ``ITERATION_LIMIT``, ``SOLVER_FAILURE`` (with OSQP's status
    text), or for the distance objective ``UNREACHED`` when it stops off ``D = D0`` (the
    polygon caps ``|D|`` below ``|D0|`` near the stroke).

    The distance objective runs a stroke that swims against ``D0`` backwards in time; from
    one whose ``|D|`` falls short of ``|D0|`` it first grows it by the speed objective's SCP
    (``C / D^p``: the most economical growth) until ``|D| >= |D0|``, then solves for
    ``D = D0``; ``history`` and ``residual`` are those of the second stage, ``iterations``
    counts both. (Growing it by the composite steps alone buys displacement at any cost in
    ``C``: from small strokes it ended on ragged loops with ``C`` 20-100x the optimum, which
    the trust region then crawled off.)
    ``trust_radius``: the distance objective's initial box radius (rad); ``max_step``: the
    ratio objectives' cap on any node's move per iteration (rad), their trust region being
    the damping (:func:`_optimize_ratio`).
    ``grow_to`` (internal): stop a ratio objective as soon as ``s D >= grow_to``.
    """
    t_start = time.perf_counter()
    stroke = initial if isinstance(initial, Stroke) else Stroke.from_samples(initial)
    if nodes is not None:
        if int(nodes) < 8:
            raise ValueError(f"nodes must be an integer >= 8, got {nodes!r}")
        stroke = stroke.resampled(int(nodes))
    q = np.array(stroke.samples, dtype=float)
    poly = problem.polygon
    bad = poly.violation(q)
    if np.any(bad > 1e-12):
        k = int(np.argmax(bad))
        raise ValueError(
            f"the initial stroke leaves the admissible polygon: sample {k} at "
            f"{tuple(np.round(q[k], 6))} is {bad[k]:.3g} rad outside; start inside it"
        )
    ev = _evaluate(problem, q)
    if abs(ev.D) <= 1e-14:
        raise ValueError("the initial stroke has zero displacement (D = 0): a reciprocal or "
                         "zero-area loop cannot be optimised; give it some enclosed area")
    sign = 1.0 if (problem.objective != "distance" and ev.D > 0) or (
        problem.objective == "distance" and problem.distance > 0) else -1.0
    grown = 0
    if problem.objective == "distance" and sign * ev.D < 0:
        # it swims the other way: its time reversal has -D and the same C
        q = np.array(Stroke(q).reversed().samples)
        ev = _evaluate(problem, q)
    if problem.objective == "distance" and 0 < sign * ev.D < abs(problem.distance):
        growth = replace(problem, objective="speed", distance=None)
        pre = _optimize_stroke(growth, q, None, max_iter, tol, kkt_tol, trust_radius,
                               min_size, grow_to=abs(problem.distance), max_step=max_step)
        if pre.status is not Status.SOLVER_FAILURE:
            q, grown = np.array(pre.stroke.samples), pre.iterations
            ev = _evaluate(problem, q)
    if problem.objective != "distance":
        return _optimize_ratio(problem, q, ev, sign, max_iter, tol, kkt_tol, max_step,
                               min_size, grow_to, t_start)
    return _optimize_distance(problem, q, ev, sign, max(max_iter - grown, 1), grown, tol,
                              kkt_tol, trust_radius, min_size, t_start)


def _optimize_distance(problem, q, ev, sign, max_iter, grown, tol, kkt_tol, trust_radius,
                       min_size, t_start) -> OptimizeResult:
    """The distance objective (least ``C`` with ``D = D0``): a box trust-region SCP on the
    Lagrangian of ``C + y D`` with composite steps towards ``D = D0`` (see the module's
    docstring); ``max_iter`` QPs, ``grown`` the growth stage's iterations (reported)."""
    n = q.shape[0]
    poly = problem.polygon
    G, h = poly.inequalities()
    target = float(problem.distance)
    pull = 0.5  # fraction of the QP's reach in D (see _reach) the distance step aims for
    sigma = 0.0  # l1 penalty weight of the distance merit; kept above 1.5 |y_D|
    qp = NodeQP(n, G)
    rho = float(trust_radius)
    merit = _merit(problem, ev, sign, sigma)
    history = [merit]
    status, qp_status, residual = Status.ITERATION_LIMIT, "", np.nan
    it = failures = 0
    y_D = 0.0
    poly_rows = qp.dense[2 * n:-1]  # polygon constraints of every node, (m N, 2N)
    normals = poly_rows[:0]
    for it in range(1, max_iter + 1):  # noqa: B007 (reported)
        scale = max(ev.C, 1e-300)
        box = np.full(2 * n, rho)
        poly_up = (h[None, :] - q @ G.T).ravel()
        c = ev.grad_C
        # Lagrangian Hessian of C + y D (y: the displacement row's multiplier)
        H = ev.H if ev.hess_D is None else ev.H + y_D * ev.hess_D
        # no tangent shift: with the equality row it changes the predicted decrease of the
        # penalty merit, and the trust region then collapses (measured)
        H = convexify(H, normals, shift=False)
        row = ev.grad_D
        # move towards D0 only part of the way the feasible set reaches (composite step):
        # the row is then always attainable
        down, up = _reach(ev.grad_D.reshape(n, 2), G, poly_up.reshape(n, -1), rho)
        lo_row = up_row = float(np.clip(target - ev.D, -pull * down, pull * up))
        lower = np.concatenate([-box, np.full(poly_up.size, -np.inf), [lo_row]])
        upper = np.concatenate([box, poly_up, [up_row]])
        # the equality row's target is ~0 once D = D0: a step scaled into the trust region
        # then keeps it, and the scaling avoids the box rows' active-set churn
        truncate = abs(lo_row) <= 1e-9 * abs(target)
        res = qp.solve(H / scale, c / scale, lower, upper, row, truncate=truncate)
        qp_status = res.status
        if not res.ok:
            failures += 1
            if failures > 8:
                status = Status.SOLVER_FAILURE
                break
            if "infeasible" in res.status:
                # the row is attainable by construction; OSQP can still call it infeasible
                # at the edge of its tolerance: aim for less of D0 - D
                pull *= 0.25
            else:
                rho *= 0.25  # a smaller trust region is an easier, better-scaled QP
            continue
        failures = 0
        pull = min(2.0 * pull, 0.5)
        d = res.x
        sigma = max(sigma, 1.5 * abs(float(res.y[-1])) * scale)
        merit = _merit(problem, ev, sign, sigma)
        # the penalty's predicted decrease; the achieved linear change of D may be less than
        # D0 - D (clipped target)
        predicted = decrease(H, c, d) + sigma * (
            abs(ev.D - target) - abs(ev.D + float(row @ d) - target))
        # ADMM meets the polygon rows only to its tolerance: put stray nodes back on it
        q_new = poly.project(q + d.reshape(n, 2))
        ev_new = _evaluate(problem, q_new)
        merit_new = _merit(problem, ev_new, sign, sigma)
        if lo_row == target - ev.D:
            # the step aims at D = D0: put the trial point back on D = D0 (the linearised
            # row misses it at second order, the Maratos effect that otherwise holds the
            # trust region down at tiny radii), by least-norm moves along grad D inside
            # the polygon
            q_soc = _restore_distance(problem, q_new, rho)
            if q_soc is not None:
                ev_soc = _evaluate(problem, q_soc)
                merit_soc = _merit(problem, ev_soc, sign, sigma)
                if merit_soc < merit_new:
                    q_new, ev_new, merit_new = q_soc, ev_soc, merit_soc
        actual = _gain(problem, merit, merit_new)
        ratio = actual / predicted if predicted > 0 else -np.inf
        step = float(np.max(np.abs(d)))
        y = res.y
        # constraints active at this QP's solution: their normals convexify the next model
        normals = poly_rows[y[2 * n:-1] > 1e-12]
        # first-order (KKT) residual of the discrete problem at q, from its own multipliers
        residual = _first_order_residual(c, poly_rows[poly_up <= 1e-9], ev.grad_D,
                                         float(np.max(np.abs(c))))
        if ratio > 0.1:
            q, ev, merit = q_new, ev_new, merit_new
            history.append(merit)
            if ratio > 0.75 and step > 0.99 * rho:
                rho = min(2.0 * rho, 1.0)
        else:
            rho *= 0.25
        # the multiplier estimate improves even on rejection
        y_D = float(y[-1]) * scale
        if float(np.max(np.ptp(q, axis=0))) < min_size:
            status = Status.DEGENERATE
            break
        # a small predicted decrease alone is not enough on a flat face: the first-order
        # residual must be small too (or the decrease at rounding level)
        if (residual <= kkt_tol and (predicted <= tol * abs(merit) or rho < 1e-12)) or (
                0 < predicted <= 1e-14 * abs(merit)):
            status = Status.CONVERGED
            break
        if rho < 1e-12:
            status = Status.TRUST_REGION_COLLAPSED
            break
    if status in (Status.CONVERGED, Status.TRUST_REGION_COLLAPSED) and abs(
            ev.D - target) > 1e-6 * abs(target):
        # stationary for the penalty merit, but off the constraint: no admissible stroke
        # near here reaches D0 (the polygon caps the displacement)
        status = Status.UNREACHED
    final = Stroke(q, problem.period)
    return _result(problem, final, status, history, residual, it + grown, qp_status, t_start)


def _ratio_model(problem: Problem, ev: _Eval, merit: float):
    """The model of a ratio ``f = pref C / (sD)^p`` at an iterate: ``(c, c_cost, g, H)`` with
    ``g = grad log f = grad C / C - p grad D / D``, ``c = f g = grad f`` (the Dinkelbach
    linearisation), ``c_cost = f grad C / C`` its cost term (the residual's scale) and

        H = Hess log f = Hess C / C - (grad C grad C^T) / C^2
                         - p (Hess D / D - (grad D grad D^T) / D^2)

    (exact; not made convex). ``merit``: ``f`` at the iterate."""
    p = problem.power
    a = ev.grad_C / ev.C
    b = ev.grad_D / ev.D
    g = a - p * b
    H = ev.H / ev.C - np.outer(a, a) + p * np.outer(b, b)
    if ev.hess_D is not None:
        H -= (p / ev.D) * ev.hess_D
    return merit * g, merit * a, g, H


#: Levenberg-Marquardt parameter of the ratio objectives (relative to Marquardt's diagonal):
#: its start, the bound beyond which the trust region counts as collapsed, the smallest
#: factor of Nielsen's update after a good step, and the factor when ``H`` is not positive
#: definite on a face (4 measured best of 2, 4, 8: 1303, 1136, 1189 iterations over 16
#: starts)
_DAMPING_START = 1e-2
_DAMPING_MAX = 1e12
_DAMPING_DECREASE = 1.0 / 3.0
_INDEFINITE_RAISE = 4.0


def _optimize_ratio(problem, q, ev, sign, max_iter, tol, kkt_tol, max_step, min_size,
                    grow_to, t_start) -> OptimizeResult:
    """The ratio objectives (``paper``, ``speed``): a damped Newton SCP on ``log f``.

    Each iteration solves the QP of :mod:`geoflap.optimize.qp` with ``c = grad log f`` and
    ``H = Hess log f + lambda S``, ``S = diag(Hess log f)`` floored at ``1e-12`` of its
    largest entry (Marquardt's scaling), the box ``|d|_inf <= max_step`` capping every
    node's move, the polygon at every node and ``s(D + grad D . d) >= sD/2``. ``lambda`` is
    the trust-region parameter (Levenberg-Marquardt: it sets the radius of the ellipsoid
    ``d^T S d`` the step keeps to): after a step it is scaled by ``max(1/3, 1 - (2 r - 1)^3)``
    (``r`` the ratio of actual to predicted decrease of ``log f``, Nielsen's rule), after a
    rejected one by 2, 4, 8, ... ; a face on which ``H`` is not positive definite raises it
    4-fold before anything is evaluated. As ``lambda -> 0`` the steps are Newton's on the
    active face (the exact Hessian, not convexified), and the last few converge
    quadratically. A rejected step keeps the model (no new derivatives), and trial points
    are evaluated without derivatives.
    """
    n = q.shape[0]
    poly = problem.polygon
    G, h = poly.inequalities()
    qp = NodeQP(n, G)
    poly_rows = qp.dense[2 * n:-1]  # polygon constraints of every node, (m N, 2N)
    normals = poly_rows[:0]
    merit = _merit(problem, ev, sign, 0.0)
    history = [merit]
    status, qp_status = Status.ITERATION_LIMIT, ""
    residual: float | None = None
    lam, nu = _DAMPING_START, 2.0
    guess: np.ndarray | None = None
    fresh, failures, it = True, 0, 0
    box = np.full(2 * n, float(max_step))
    while it < max_iter:
        if fresh:
            c, c_cost, g, H = _ratio_model(problem, ev, merit)
            diag = np.diag(H)
            S = np.maximum(diag, 1e-12 * max(float(np.abs(diag).max()), 1e-300))
            poly_up = (h[None, :] - q @ G.T).ravel()
            lower = np.concatenate([-box, np.full(poly_up.size, -np.inf), [-0.5 * sign * ev.D]])
            upper = np.concatenate([box, poly_up, [np.inf]])
            row = sign * ev.grad_D
            residual = None  # computed when the convergence test needs it (an NNLS)
            fresh = False
        if lam > _DAMPING_MAX:
            status = Status.TRUST_REGION_COLLAPSED
            break
        Hd = H.copy()
        Hd.flat[::2 * n + 1] += lam * S
        try:
            step = qp.solve_on_faces(Hd, g, G, lower, upper, row, guess,
                                     lambda Hd=Hd, normals=normals: convexify(Hd, normals))
        except Indefinite:
            lam, nu = _INDEFINITE_RAISE * lam, 2.0
            continue
        it += 1
        qp_status = step.status
        if not step.ok:
            failures += 1
            if failures > 8:
                status = Status.SOLVER_FAILURE
                break
            lam, nu, guess = 4.0 * lam, 2.0, None
            continue
        failures = 0
        d = step.x
        predicted = merit * decrease(H, g, d)  # of the undamped model, in units of f
        if predicted <= tol * merit and residual is None:
            residual = _first_order_residual(c, poly_rows[poly_up <= 1e-9], None,
                                             float(np.max(np.abs(c_cost))))
        if (predicted <= tol * merit and residual <= kkt_tol) or (
                0 < predicted <= 1e-14 * merit):
            status = Status.CONVERGED
            break
        guess = step.y
        if not predicted > 0:
            lam, nu = 4.0 * lam, 2.0
            continue
        q_new = q + d.reshape(n, 2)
        over = q_new @ G.T - h  # the step is exact: rounding may leave nodes 1e-16 outside
        worst = float(np.max(over))
        if worst > 1e-12:
            q_new = poly.project(q_new)
        elif worst > 0.0:  # back onto the edge (G has unit rows)
            q_new -= np.maximum(over, 0.0) @ G
        C_new, D_new, red = discrete.values_and_reduction(
            problem.model, q_new, problem.cost_period, problem.params, problem.cost)
        merit_new = _ratio(problem, C_new, D_new, sign)
        ratio = _gain(problem, merit, merit_new) / predicted
        if ratio > 0.1:
            q, merit = q_new, merit_new
            ev = _evaluate(problem, q, red)
            history.append(merit)
            lam *= max(_DAMPING_DECREASE, 1.0 - (2.0 * min(ratio, 1.0) - 1.0) ** 3)
            nu, fresh = 2.0, True
            # the constraints active at the step: their normals convexify OSQP's model
            normals = poly_rows[step.y[2 * n:-1] > 1e-12]
            if grow_to is not None and sign * ev.D >= grow_to:
                status = Status.CONVERGED
                break
            if float(np.max(np.ptp(q, axis=0))) < min_size:
                status = Status.DEGENERATE
                break
        else:
            lam, nu = lam * nu, 2.0 * nu
    if residual is None or fresh:  # the residual at the final iterate
        c, c_cost = _ratio_model(problem, ev, merit)[:2]
        poly_up = (h[None, :] - q @ G.T).ravel()
        residual = _first_order_residual(c, poly_rows[poly_up <= 1e-9], None,
                                         float(np.max(np.abs(c_cost))))
    final = Stroke(q, problem.period if problem.objective != "speed" else 1.0)
    return _result(problem, final, status, history, residual, it, qp_status, t_start)


def _result(problem, final, status, history, residual, it, qp_status, t_start):
    e = evaluate(problem.model, final.samples, final.period, problem.params, problem.polygon,
                 rotation=False)
    D = float(e.D)
    C = float(e.W if problem.cost == "torque" else e.E)
    value = problem.value(C, D)
    if problem.objective == "speed":
        T = abs(D) / problem.speed
        stroke = final.with_period(T)
        W, E = float(e.W) / T**3, float(e.E) / T
    else:
        stroke, W, E = final, float(e.W), float(e.E)
    theta_star = None
    message = status.value
    if status is Status.DEGENERATE:
        centre = final.samples.mean(axis=0)
        theta_star = (float(centre[0]), float(centre[1]))
        message = f"{status.value} at theta* = ({centre[0]:.4f}, {centre[1]:.4f})"
    if status is Status.SOLVER_FAILURE:
        message = f"{status.value}: OSQP status '{qp_status}'"
    if status is Status.UNREACHED:
        message = (f"{status.value}: the best stroke found has D = {D:.6g} against D0 = "
                   f"{problem.distance:.6g}; a smaller |D0| is attainable")
    discrete = float(history[-1])
    if status is not Status.UNREACHED and abs(discrete / value - 1) > 0.05:
        message += (f"; under-resolved: the discretised objective {discrete:.6g} and the "
                    f"continuous one {value:.6g} differ by more than 5 %, use more nodes")
    return OptimizeResult(
        stroke=stroke, status=status, value=value, discrete_value=float(history[-1]),
        W=W, D=D, delta=W / abs(D), E=E, history=tuple(history), residual=residual,
        iterations=it, qp_status=qp_status, theta_star=theta_star,
        seconds=time.perf_counter() - t_start, message=message,
    )

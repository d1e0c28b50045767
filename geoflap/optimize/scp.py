"""Optimal strokes by sequential convex programming (SCP).

Decision vector ``x = (q_0, ..., q_{N-1})`` (2N,), the shapes at ``N`` uniform time nodes of one
period (periodic). Nodes rather than Fourier coefficients because the admissible polygon
``G q <= h`` is then a linear constraint on each node alone, and the variational torques
couple only neighbouring nodes (:mod:`geoflap.optimize.transcription`).

One loop serves every objective (:mod:`geoflap.optimize.objective`: the ratios ``C/|D|^p``
and the distance objective ``min C s.t. D = D0``). Each iteration:

1. the objective's quadratic model ``g, H`` of its merit at the iterate (exact second
   derivatives, not convexified) and its displacement row;
2. the QP ``min 1/2 d^T (H + lambda S) d + g^T d`` over the box ``|d|_inf <= max_step``, the
   polygon at every node and the row, solved exactly on the node faces
   (:class:`geoflap.optimize.qp.NodeQP`, OSQP only to find a face when that does not
   settle);
3. the trial point ``q + d`` (evaluated without derivatives), the objective's second-order
   correction if it has one, and the Levenberg-Marquardt test of the actual against the
   predicted decrease (:mod:`geoflap.optimize.globalisation`): kept, ``lambda`` falls;
   rejected, it rises (the model is kept, no new derivatives).

Converged when the predicted decrease is below ``tol`` and the first-order (KKT) residual
below ``kkt_tol`` (:class:`geoflap.optimize.options.Options`). The distance objective first
runs a stroke that swims against ``D0`` backwards in time and grows one short of ``|D0|`` by
the speed objective (the most economical growth) in the same loop.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, replace

import numpy as np
from threadpoolctl import threadpool_limits

from geoflap.dynamics.efficiency import evaluate
from geoflap.geometry.reduction import Reduced
from geoflap.optimize import resolution
from geoflap.optimize import transcription as discrete
from geoflap.optimize.globalisation import Damping, marquardt_scaling
from geoflap.optimize.objective import (
    Derivatives,
    Distance,
    Objective,
    Ratio,
    first_order_residual,
)
from geoflap.optimize.options import Options
from geoflap.optimize.problem import COSTS, OBJECTIVES, Problem
from geoflap.optimize.qp import Indefinite, NodeQP, convexify
from geoflap.stroke.stroke import Stroke

__all__ = ["COSTS", "OBJECTIVES", "OptimizeResult", "Options", "Problem", "Status",
           "optimize_stroke"]


class Status(enum.Enum):
    """Outcome of an optimisation; the value is a readable message."""

    CONVERGED = "converged"
    DEGENERATE = "degenerate: the stroke shrinks to a point"
    TRUST_REGION_COLLAPSED = "trust region collapsed"
    ITERATION_LIMIT = "iteration limit reached"
    SOLVER_FAILURE = "QP solver failure"
    UNREACHED = "the prescribed displacement D0 is not reached"
    INADMISSIBLE = "the interpolant leaves the admissible polygon between the nodes"


@dataclass(frozen=True)
class OptimizeResult:
    """Outcome of :func:`optimize_stroke`.

    ``value``: the objective of the final stroke's trigonometric interpolant (the continuous
    problem, integrated at ``Options.upsample`` points per node); ``discrete_value``: the
    discretised objective the SCP minimised; ``W, D, delta, E``: the interpolant's, at the
    problem's period (for ``speed``: at ``T = D/U``);
    ``history``: accepted discrete objective values; ``residual``: first-order (KKT)
    residual of the discrete problem at the end, relative to the gradient scale;
    ``theta_star``: where a degenerate stroke shrinks to; ``resolution``: with
    ``nodes="auto"``, the table of resolutions tried (N, value, change, time).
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
    resolution: tuple[resolution.ResolutionStep, ...] = ()


def optimize_stroke(problem: Problem, initial: Stroke | np.ndarray, *,
                    nodes: int | str | None = None,
                    options: Options | None = None) -> OptimizeResult:
    """Optimise a stroke from ``initial`` (a :class:`Stroke` or samples (N, 2)) by SCP.

    ``nodes``: the number of time nodes: ``None`` (default) the initial stroke's samples, an
    integer ``>= 8`` (the initial stroke resampled; the fixed-``N`` mode of the benchmarks),
    or ``"auto"``: the resolution chosen by accuracy, ``N`` multiplied by
    ``options.refine_factor`` from the initial stroke's, each resolution warm-started from
    the last optimum's interpolant, until the continuous value changes by less than
    ``options.rtol`` (the table is :attr:`OptimizeResult.resolution`). ``options``: the
    algorithm's settings (:class:`Options`).

    With ``options.continuous`` (default) the returned stroke's interpolant, not only its
    nodes, lies in the polygon, the distance objective's ``D = D0`` holds for the
    interpolant's ``D``, and the values reported are the interpolant's
    (:mod:`geoflap.optimize.resolution`).

    Stops with :class:`Status` ``CONVERGED`` (predicted decrease below ``tol`` and
    first-order residual below ``kkt_tol``), ``DEGENERATE`` (the loop shrinks below
    ``min_size`` rad), ``TRUST_REGION_COLLAPSED``, ``ITERATION_LIMIT``, ``SOLVER_FAILURE``
    (with OSQP's status text), ``UNREACHED`` (distance: stationary off ``D = D0``; the
    polygon caps ``|D|`` below ``|D0|`` near the stroke) or ``INADMISSIBLE`` (the
    interpolant still leaves the polygon after ``continuous_rounds`` corrections).

    BLAS runs single-threaded inside: the matrices are small, where thread start-up costs
    more than the work.
    """
    opts = Options() if options is None else options
    if not isinstance(opts, Options):
        raise TypeError(f"options must be an Options, got {type(opts).__name__}")
    t_start = time.perf_counter()
    stroke = initial if isinstance(initial, Stroke) else Stroke.from_samples(initial)
    auto = isinstance(nodes, str)
    if auto and nodes != "auto":
        raise ValueError(f"nodes must be an integer >= 8, None or 'auto', got {nodes!r}")
    if nodes is not None and not auto:
        if isinstance(nodes, bool) or int(nodes) != nodes or int(nodes) < 8:
            raise ValueError(f"nodes must be an integer >= 8, None or 'auto', got {nodes!r}")
        stroke = stroke.resampled(int(nodes))
    q = np.array(stroke.samples, dtype=float)
    bad = problem.polygon.violation(q)
    if np.any(bad > 1e-12):
        k = int(np.argmax(bad))
        raise ValueError(
            f"the initial stroke leaves the admissible polygon: sample {k} at "
            f"{tuple(np.round(q[k], 6))} is {bad[k]:.3g} rad outside; start inside it"
        )
    with threadpool_limits(limits=1, user_api="blas"):
        D = discrete.displacement(problem.model, q, problem.params)[0]
        if abs(D) <= 1e-14:
            raise ValueError("the initial stroke has zero displacement (D = 0): a reciprocal "
                             "or zero-area loop cannot be optimised; give it some enclosed "
                             "area")
        if not auto:
            return _result(problem, _solve(problem, q, D, opts), opts, t_start)
        return _refined(problem, q, D, opts, t_start)


def _refined(problem: Problem, q: np.ndarray, D: float, opts: Options,
             t_start: float) -> OptimizeResult:
    """``nodes="auto"``: refine ``N`` until the continuous value settles (to ``rtol``)."""
    steps: list[resolution.ResolutionStep] = []
    previous = None
    G, h = problem.polygon.inequalities()
    while True:
        t0 = time.perf_counter()
        run = _solve(problem, q, D, opts)
        res = _result(problem, run, opts, t_start)
        change = np.nan if previous is None else abs(res.value / previous - 1.0)
        steps.append(resolution.ResolutionStep(q.shape[0], res.value, change, run.iterations,
                                               run.status.name, time.perf_counter() - t0))
        settled = previous is not None and change < opts.rtol
        n_next = resolution.next_nodes(q.shape[0], opts.refine_factor)
        if settled or run.status is not Status.CONVERGED or n_next > opts.max_nodes:
            break
        previous = res.value
        # warm start: the optimum's interpolant on the finer grid (inside the polygon: the
        # interpolant is, up to the fine sampling)
        q = resolution.into(Stroke(run.q).resampled(n_next).samples, G,
                            np.broadcast_to(h, (n_next, h.size)))
        D = discrete.displacement(problem.model, q, problem.params)[0]
    message = res.message
    if not settled and res.status is Status.CONVERGED:
        message += (f"; unresolved: the continuous value still changed by {change:.2g} "
                    f"(rtol {opts.rtol:g}) at N = {q.shape[0]}; raise max_nodes")
    return replace(res, resolution=tuple(steps), message=message,
                   seconds=time.perf_counter() - t_start)


@dataclass
class _Run:
    """The outcome of the SCP loop on one objective."""

    q: np.ndarray
    status: Status
    history: list[float]
    residual: float
    iterations: int
    qp_status: str


def _solve(problem: Problem, q: np.ndarray, D: float, opts: Options) -> _Run:
    """The discrete problem's stages, then (``opts.continuous``) the corrections that make
    the interpolant admissible and its ``D`` the target."""
    run = _stages(problem, q, D, opts)
    return _continuous(problem, run, opts) if opts.continuous else run


def _continuous(problem: Problem, run: _Run, opts: Options) -> _Run:
    """Correction rounds (:mod:`geoflap.optimize.resolution`): while the interpolant leaves
    the polygon or (distance) its ``D`` misses ``D0`` by more than ``distance_rtol``, tighten
    the nodes' margins, rescale the discrete target and re-run the SCP warm."""
    poly = problem.polygon
    q = run.q
    margin = np.zeros((q.shape[0], poly.G.shape[0]))
    target = problem.distance
    settled = (Status.CONVERGED, Status.ITERATION_LIMIT, Status.TRUST_REGION_COLLAPSED,
               Status.UNREACHED)
    for rounds in range(opts.continuous_rounds + 1):
        margin_new, worst = resolution.tightened_margins(poly, q, margin, opts.upsample)
        miss, D_fine = 0.0, None
        if problem.objective == "distance" and run.status is not Status.UNREACHED:
            D_fine = _fine_displacement(problem, q, opts.upsample)
            miss = abs(D_fine / problem.distance - 1.0)
        if worst <= 0.0 and miss <= opts.distance_rtol:
            return run
        if run.status not in settled or rounds == opts.continuous_rounds:
            break
        if problem.objective == "distance":
            if D_fine is not None:
                target = target * problem.distance / D_fine
            objective: Objective = Distance(problem, opts, target)
        else:
            D = discrete.displacement(problem.model, q, problem.params)[0]
            objective = Ratio(problem, 1.0 if D > 0 else -1.0)
        margin = margin_new
        more = _descend(objective, q, opts, margin)
        run = _Run(more.q, more.status, run.history + more.history[1:], more.residual,
                   run.iterations + more.iterations, more.qp_status)
        q = run.q
    if worst > 0.0 and run.status is not Status.DEGENERATE:
        # never reported as a solution (a degenerate stroke is none anyway: it reports where
        # it shrinks to)
        run.status = Status.INADMISSIBLE
    elif miss > opts.distance_rtol and run.status is Status.CONVERGED:
        run.status = Status.UNREACHED
    return run


def _fine_displacement(problem: Problem, q: np.ndarray, upsample: int) -> float:
    """The interpolant's ``D`` (integrated at ``upsample`` points per node)."""
    e = evaluate(problem.model, resolution.fine(q, upsample), 1.0, problem.params,
                 problem.polygon, rotation=False)
    return float(e.D)


def _stages(problem: Problem, q: np.ndarray, D: float, opts: Options) -> _Run:
    """The stages of the discrete problem: for ``distance`` the time reversal and the growth
    stage, then the objective itself."""
    if problem.objective != "distance":
        return _descend(Ratio(problem, 1.0 if D > 0 else -1.0), q, opts)
    sign = 1.0 if problem.distance > 0 else -1.0
    if sign * D < 0:
        # it swims the other way: its time reversal has -D and the same C
        q = np.array(Stroke(q).reversed().samples)
        D = -D
    grown = 0
    speed = replace(problem, objective="speed", distance=None)
    power = speed.power
    while (sign * D < abs(problem.distance) and grown < opts.max_iter
           and power <= opts.growth_power):
        # grow it by the speed objective (C / D^p: the most economical growth) until |D| >=
        # |D0|, doubling p when it settles short of D0; composite steps alone buy
        # displacement at any cost in C (from small strokes they ended on ragged loops with
        # C 20-100x the optimum, or 1e4 x from a ratio optimum short of D0)
        growth = Ratio(speed, sign, target=abs(problem.distance), power=power)
        pre = _descend(growth, q, replace(opts, max_iter=opts.max_iter - grown))
        grown += pre.iterations
        if pre.status is Status.SOLVER_FAILURE:
            break
        q = pre.q
        D = discrete.displacement(problem.model, q, problem.params)[0]
        power *= 2
    rest = replace(opts, max_iter=max(opts.max_iter - grown, 1))
    run = _descend(Distance(problem, opts), q, rest)
    run.iterations += grown
    return run


def _derivatives(problem: Problem, q: np.ndarray, lower: Reduced | None = None) -> Derivatives:
    return Derivatives(*discrete.second_order(problem.model, q, problem.cost_period,
                                              problem.params, problem.cost, lower=lower))


def _descend(objective: Objective, q: np.ndarray, opts: Options,
             margin: np.ndarray | None = None) -> _Run:
    """The SCP loop (the module's docstring) on one objective from ``q`` (N, 2); ``margin``
    (N, m): the nodes' constraints are ``G q_k <= h - margin_k`` (default 0)."""
    problem = objective.problem
    n = q.shape[0]
    poly = problem.polygon
    G, h = poly.inequalities()
    h = h[None, :] if margin is None else h[None, :] - margin  # (1 or N, m)
    q = resolution.into(q, G, np.broadcast_to(h, (n, G.shape[0])))
    qp = NodeQP(n, G, opts.face_rounds, opts.face_rounds_restart, opts.osqp_eps,
                opts.osqp_max_iter)
    poly_rows = qp.polygon_rows  # (m N, 2N)
    normals = poly_rows[:0]
    ev = _derivatives(problem, q)
    history = [objective.value(ev.C, ev.D)]
    status, qp_status = Status.ITERATION_LIMIT, ""
    residual: float | None = None
    damping = Damping(opts)
    guess: np.ndarray | None = None
    fresh, failures, it = True, 0, 0
    box = np.full(2 * n, float(opts.max_step))
    while it < opts.max_iter:
        if objective.finished(ev):
            status = Status.CONVERGED
            break
        if fresh:
            model = objective.model(ev)
            S = marquardt_scaling(model.H) if model.scaling is None else model.scaling
            slack = h - q @ G.T  # (N, m)
            residual = None  # computed when the convergence test needs it (an NNLS)
            fresh = False
        if damping.collapsed:
            status = Status.TRUST_REGION_COLLAPSED
            break
        row, lo, up = objective.row(ev, q, slack, opts.max_step)
        lower = np.concatenate([-box, np.full(slack.size, -np.inf), [lo]])
        upper = np.concatenate([box, slack.ravel(), [up]])
        Hd = model.H.copy()
        Hd.flat[::2 * n + 1] += damping.lam * S
        try:
            step = qp.solve(Hd, model.g, lower, upper, row, guess,
                            lambda Hd=Hd, normals=normals: convexify(Hd, normals))
        except Indefinite:
            damping.indefinite()
            continue
        it += 1
        qp_status = step.status
        if not step.ok:
            failures += 1
            if failures > opts.max_failures:
                status = Status.SOLVER_FAILURE
                break
            damping.failed()
            objective.rejected()
            guess = None
            continue
        failures = 0
        objective.observe(float(step.y[-1]))
        d = step.x
        predicted = objective.predicted(model, ev, d)
        if predicted <= opts.tol and residual is None:
            residual = _residual(model, poly_rows, slack)
        if (predicted <= opts.tol and residual <= opts.kkt_tol) or 0 < predicted <= 1e-14:
            status = Status.CONVERGED
            break
        guess = step.y
        if not predicted > 0:
            damping.failed()
            objective.rejected()
            continue
        q_new = _inside(q + d.reshape(n, 2), G, h)
        C_new, D_new, red = discrete.values_and_reduction(
            problem.model, q_new, problem.cost_period, problem.params, problem.cost)
        gain = objective.gain((ev.C, ev.D), (C_new, D_new))
        bounds = objective.correct(ev, d, D_new)
        if bounds is not None:
            # a second-order correction: the same model, the row shifted by the trial's
            # curvature of D (Maratos' effect would otherwise hold the steps down)
            lower[-1], upper[-1] = bounds
            try:
                soc = qp.solve(Hd, model.g, lower, upper, row, step.y,
                               lambda Hd=Hd, normals=normals: convexify(Hd, normals))
            except Indefinite:
                soc = None
            if soc is not None and soc.ok:
                q_cor = _inside(q + soc.x.reshape(n, 2), G, h)
                C_cor, D_cor, red_cor = discrete.values_and_reduction(
                    problem.model, q_cor, problem.cost_period, problem.params, problem.cost)
                gain_cor = objective.gain((ev.C, ev.D), (C_cor, D_cor))
                if gain_cor > gain:
                    q_new, C_new, D_new, red, gain = q_cor, C_cor, D_cor, red_cor, gain_cor
        ratio = gain / predicted
        if ratio > opts.accept:
            q = q_new
            ev = _derivatives(problem, q, red)
            history.append(objective.value(ev.C, ev.D))
            damping.accepted(ratio)
            objective.accepted()
            fresh = True
            # the constraints active at the step: their normals convexify OSQP's model
            normals = poly_rows[step.y[2 * n:-1] > 1e-12]
            if float(np.max(np.ptp(q, axis=0))) < opts.min_size:
                status = Status.DEGENERATE
                break
        else:
            damping.rejected()
            objective.rejected()
    if residual is None or fresh:  # the residual at the final iterate
        residual = _residual(objective.model(ev), poly_rows, h - q @ G.T)
    if status in (Status.CONVERGED, Status.TRUST_REGION_COLLAPSED) and objective.stopped(ev):
        # stationary, but off the constraint: no admissible stroke near here reaches D0
        status = Status.UNREACHED
    return _Run(q, status, history, residual, it, qp_status)


def _residual(model, poly_rows: np.ndarray, slack: np.ndarray) -> float:
    """The first-order residual at the iterate over the polygon rows with slack <= 1e-9."""
    return first_order_residual(model.g, poly_rows[slack.ravel() <= 1e-9], model.free,
                                float(np.max(np.abs(model.cost_gradient))))


def _inside(q: np.ndarray, G: np.ndarray, h: np.ndarray) -> np.ndarray:
    """``q`` with nodes left outside ``G q_k <= h_k`` by rounding (the face steps are exact)
    or by OSQP's tolerance put back."""
    over = q @ G.T - h
    worst = float(np.max(over))
    if worst > 1e-12:
        return resolution.into(q, G, np.broadcast_to(h, over.shape))
    if worst > 0.0:  # back onto the edge (G has unit rows)
        return q - np.maximum(over, 0.0) @ G
    return q


def _result(problem: Problem, run: _Run, opts: Options, t_start: float) -> OptimizeResult:
    final = Stroke(run.q, problem.cost_period)
    # the interpolant's numbers: the N-node average of |tau|^2 aliases
    e = evaluate(problem.model, resolution.fine(run.q, opts.upsample), final.period,
                 problem.params, problem.polygon, rotation=False)
    D = float(e.D)
    C = float(e.W if problem.cost == "torque" else e.E)
    value = problem.value(C, D)
    if problem.objective == "speed":
        T = abs(D) / problem.speed
        stroke = final.with_period(T)
        W, E = float(e.W) / T**3, float(e.E) / T
    else:
        stroke, W, E = final, float(e.W), float(e.E)
    status = run.status
    theta_star = None
    message = status.value
    if status is Status.DEGENERATE:
        centre = final.samples.mean(axis=0)
        theta_star = (float(centre[0]), float(centre[1]))
        message = f"{status.value} at theta* = ({centre[0]:.4f}, {centre[1]:.4f})"
    if status is Status.SOLVER_FAILURE:
        message = f"{status.value}: OSQP status '{run.qp_status}'"
    if status is Status.UNREACHED:
        message = (f"{status.value}: the best stroke found has D = {D:.6g} against D0 = "
                   f"{problem.distance:.6g}; a smaller |D0| is attainable")
    if status is Status.INADMISSIBLE:
        message = (f"{status.value} after {opts.continuous_rounds} corrections; use more "
                   f"nodes")
    discrete_value = float(run.history[-1])
    if status is not Status.UNREACHED and abs(discrete_value / value - 1) > 0.05:
        message += (f"; under-resolved: the discretised objective {discrete_value:.6g} and "
                    f"the continuous one {value:.6g} differ by more than 5 %, use more nodes")
    return OptimizeResult(
        stroke=stroke, status=status, value=value, discrete_value=discrete_value,
        W=W, D=D, delta=W / abs(D), E=E, history=tuple(run.history), residual=run.residual,
        iterations=run.iterations, qp_status=run.qp_status, theta_star=theta_star,
        seconds=time.perf_counter() - t_start, message=message,
    )

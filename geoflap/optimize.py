"""Optimal strokes by sequential convex programming (SCP) with OSQP.

Decision vector ``x = (q_0, ..., q_{N-1})`` (2N,), the shapes at ``N`` uniform time nodes of one
period (periodic). Nodes rather than Fourier coefficients because the admissible polygon
``G q <= h`` is then an exact linear constraint *at every node*, and the variational torques
couple only neighbouring nodes, so every QP is sparse (banded) and its sparsity never changes.

Objectives (``C`` is the cost: torque effort ``W`` or energy ``E``; ``D`` the displacement):

* ``paper``     ``C / |D|`` at period ``T`` (Ross's ``delta``; ill-posed here, see
  :mod:`geoflap.smallstroke`),
* ``speed``     effort per distance at mean speed ``U`` with ``T = D/U``: ``W = W_1 / T^3`` so
  ``W/D = U^3 W_1 / D^4`` (``E/D = U E_1 / D^2``), ``W_1, E_1`` at period 1; the optimal loop
  is independent of ``U``,
* ``distance``  least ``C`` at period ``T`` with ``D = D0``.

All ratios are ``f = C / (s D)^p`` (``s`` the stroke direction, ``p = 1, 4`` or ``2``). Each
SCP iteration solves

    min_d  1/2 d^T H d + (grad f)^T d
    s.t.   G (q_k + d_k) <= h  (every node),  |d|_inf <= rho,  s(D + grad D . d) >= sD/2

with ``grad f = (grad C - f p (sD)^{p-1} s grad D) / (sD)^p`` (the Dinkelbach linearisation)
and ``H = f Hess(log f)``: a model of ``log f`` kept in the units of ``f`` (the same Newton
steps near a minimum, a better model while ``f`` falls through orders of magnitude). For
``distance`` the last row is the equality ``D + grad D . d = D0``, moved towards ``D0`` by at
most half of what the QP's feasible set reaches (:func:`_reach`, exact: the row is always
attainable), and ``H`` the Hessian of the Lagrangian ``C + y D``; each trial point is put
back on ``D = D0`` (:func:`_restore_distance`), a start that swims the other way is run
backwards in time, and one short of ``D0`` is first grown by the speed objective.
Second derivatives are exact (:func:`geoflap.discrete.cost_hessian`, and ``D`` for abelian
frames; for SE(2) frames ``Hess D`` is a difference of its exact gradient), made positive
semidefinite on the active face by :func:`_convexify`.

Each QP: OSQP (loose tolerance, one problem per run updated in place: fixed sparsity, warm
start) finds the active set, and :func:`_refine` solves the KKT system of that face exactly
(a primal-dual active-set iteration), truncating the Newton step to the trust region; the
last active set is tried first, and a tightly configured OSQP problem takes the QPs the fast
one leaves unsolved (:class:`_QP`). Steps are accepted on the true objective (``log f``, or
``C + sigma |D - D0|``) with a trust-region ratio test; a rejected step is first backtracked
(``t = 1/2, 1/4``, which stays admissible since the polygon is convex) before a new QP is
paid for. Convergence: a predicted decrease below ``tol`` and a first-order residual (NNLS
over the active normals) below ``kkt_tol``.
"""

from __future__ import annotations

import contextlib
import enum
import functools
import io
import sys
import threading
import time
from dataclasses import dataclass, field, replace

import numpy as np
import osqp
import scipy.sparse as sparse
from scipy.optimize import nnls
from threadpoolctl import threadpool_limits

from geoflap import discrete
from geoflap.admissible import Polygon, diamond
from geoflap.efficiency import evaluate
from geoflap.models import get_model
from geoflap.params import PAPER, LinkParams
from geoflap.stroke import Stroke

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


@functools.lru_cache(maxsize=16)
def _pattern(n: int, offsets: int) -> sparse.csc_matrix:
    """Upper-triangular mask of 2x2 blocks within ``offsets`` (periodically) of the diagonal
    (cached: read-only)."""
    rows, cols = [], []
    for k in range(n):
        for off in range(-offsets, offsets + 1):
            c = (k + off) % n
            for a in range(2):
                for b in range(2):
                    i, j = 2 * k + a, 2 * c + b
                    if i <= j:
                        rows.append(i)
                        cols.append(j)
    m = sparse.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(2 * n, 2 * n)).tocsc()
    m.sum_duplicates()
    m.data[:] = 1.0
    m.sort_indices()
    return m


class _QP:
    """One OSQP problem reused across SCP iterations (fixed sparsity, warm-started).

    Rows of ``A``: the trust-region box (identity, 2N), the polygon at every node
    (block-diagonal ``G``), and one dense row (``grad D``).
    """

    def __init__(self, n: int, G: np.ndarray):
        # the model Hessian is dense (rank-one terms of the ratio, the convexification): the
        # pattern is the full upper triangle (fixed for the whole run)
        self.pattern = _pattern(n, n)
        self.p_rows = self.pattern.indices
        self.p_cols = np.repeat(np.arange(2 * n), np.diff(self.pattern.indptr))
        parts = [sparse.identity(2 * n), sparse.block_diag([sparse.csr_matrix(G)] * n),
                 sparse.csr_matrix(np.ones((1, 2 * n)))]
        self.A = sparse.vstack(parts).tocsc()
        self.A.sort_indices()
        last = self.A.shape[0] - 1
        self.row_slots = np.nonzero(self.A.indices == last)[0]  # one per column, in order
        self.dense = self.A.toarray()  # every row, for the exact refinement
        self.n_box = 2 * n
        self.polish = False
        self.last: np.ndarray | None = None  # multipliers of the last QP (its active set)
        self._solvers: dict[str, osqp.OSQP] = {}

    #: ADMM settings, tried in order. OSQP's job here is the active set: :func:`_refine`
    #: then computes the step exactly, so a loose tolerance does. ``fast``: no Ruiz
    #: equilibration (on these QPs, whose Hessian spans ~12 decades, it makes ADMM 2.5x
    #: slower), tolerance 1e-4 and a capped iteration count; ``robust``: OSQP's defaults at
    #: a tight tolerance, for the few QPs the first leaves unsolved. OSQP's own polishing
    #: stays on (its active set guess is better than the raw ADMM iterate's) whenever some
    #: constraint was active at the last QP; with none, it would only print a notice.
    SETTINGS = {
        "fast": dict(scaling=0, rho=1.0, eps_abs=1e-4, eps_rel=1e-4, max_iter=4000),
        "robust": dict(eps_abs=1e-8, eps_rel=1e-8, max_iter=40000),
    }

    def _run(self, name: str, px, c, lower, upper):
        solver = self._solvers.get(name)
        if solver is None:
            P = sparse.csc_matrix((px, self.pattern.indices, self.pattern.indptr),
                                  shape=self.pattern.shape)
            solver = self._solvers[name] = osqp.OSQP()
            solver.setup(P, c, self.A, lower, upper, verbose=False, polishing=self.polish,
                         warm_starting=True, adaptive_rho=True, **self.SETTINGS[name])
        else:
            solver.update(Px=px, q=c, l=lower, u=upper, Ax=self.A.data)
            solver.update_settings(polishing=self.polish)
        return solver.solve(raise_error=False)  # failures become a Status

    def solve(self, H: np.ndarray, c: np.ndarray, lower: np.ndarray, upper: np.ndarray,
              row: np.ndarray, truncate: bool = True) -> _Step:
        """Solve the QP: OSQP finds the active set, :func:`_refine` then solves for the
        step on it exactly. The robust settings are used when the fast ones fail, or return
        a step that cannot be refined and that the model rates worse than no step.
        ``truncate``: see :func:`_refine` (False for the distance objective's equality)."""
        self.dense[-1] = row
        if self.last is not None:
            # the active set rarely changes between iterations: try the last one first
            step = _refine(H, c, self.dense, lower, upper, self.last, self.n_box, rounds=2,
                           truncate=truncate)
            if step is not None:
                self.last = step.y
                return step
        px = H[self.p_rows, self.p_cols]
        self.A.data[self.row_slots] = row
        for name in ("fast", "robust"):
            res = self._run(name, px, c, lower, upper)
            if res.info.status_val not in (1, 2):  # solved, solved inaccurate
                step = _Step(res.x, res.y, str(res.info.status), False)
            else:
                step = _refine(H, c, self.dense, lower, upper, res.y, self.n_box,
                               truncate=truncate)
                if step is not None and "truncated" in step.status:
                    # far from the optimum the box-constrained QP step can beat the scaled
                    # Newton step by far: then keep it (a small gain can be OSQP's own
                    # constraint violation, which the projection would undo)
                    if _decrease(H, c, res.x) > 1.25 * _decrease(H, c, step.x):
                        step = _Step(res.x, res.y, str(res.info.status), True)
                if step is None:
                    step = _Step(res.x, res.y, str(res.info.status), True)
                    if not _decrease(H, c, res.x) > 0 and np.any(res.x):
                        step = _Step(res.x, res.y, "inaccurate: no model decrease", False)
            if step.ok:
                break
        self.polish = bool(np.any(np.abs(step.y) > 0))
        self.last = step.y if step.ok else None
        return step


def _decrease(H: np.ndarray, c: np.ndarray, d: np.ndarray) -> float:
    """The decrease ``-(1/2 d^T H d + c^T d)`` the quadratic model predicts for step ``d``."""
    return -float(0.5 * d @ (H @ d) + c @ d)


@dataclass(frozen=True)
class _Step:
    """A QP solution: step ``x``, multipliers ``y`` (OSQP's sign convention: ``H x + c + A^T
    y = 0``), the solver's status text and whether it is usable."""

    x: np.ndarray
    y: np.ndarray
    status: str
    ok: bool


def _refine(H: np.ndarray, c: np.ndarray, A: np.ndarray, lower: np.ndarray,
            upper: np.ndarray, y: np.ndarray, n_box: int, rounds: int = 8,
            truncate: bool = True) -> _Step | None:
    """Newton's step on the active face OSQP found, truncated to the trust region; ``None``
    if the face does not settle within ``rounds``.

    The rows after the first ``n_box`` (the box) in the active set ``E`` are held at their
    bounds ``b``: ``[[H, E^T], [E, 0]] [d; lam] = [-c; b]`` is solved densely; rows that
    ``d`` violates join the set at the violated bound, rows whose multiplier has the wrong
    sign (upper: ``< 0``, lower: ``> 0``; equalities keep any sign) leave it (a primal-dual
    active-set iteration). Without ``truncate`` (an equality row, which a scaled step would
    leave) the box rows take part in that iteration like the others; with it, the settled
    ``d`` is scaled by ``t = min(1, rho/|d|_inf)`` into the box instead: ``t d`` keeps every
    other row (``0`` and ``d`` satisfy them) and, the model being convex, decreases it
    monotonically in ``t``. So the step is exact along the face, where ADMM, at a tolerance
    it can reach quickly, does not resolve the small gradient the tail of the SCP consists
    of.
    """
    n = H.shape[0]
    equality = lower == upper
    ymax = max(float(np.abs(y).max()), 1e-300)
    side = np.where(y > 1e-7 * ymax, 1, np.where(y < -1e-7 * ymax, -1, 0))
    side[equality] = 1
    if truncate:
        side[:n_box] = 0
    rows = slice(n_box if truncate else 0, None)
    for _ in range(rounds):
        idx = np.nonzero(side)[0]
        b = np.where(side[idx] > 0, upper[idx], lower[idx])
        if not np.all(np.isfinite(b)):
            return None
        E = A[idx]
        k = idx.size
        K = np.zeros((n + k, n + k))
        K[:n, :n] = H
        K[:n, n:] = E.T
        K[n:, :n] = E
        try:
            sol = np.linalg.solve(K, np.concatenate([-c, b]))
        except np.linalg.LinAlgError:
            return None
        d, lam = sol[:n], sol[n:]
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(lam))):
            return None
        Ad = A[rows] @ d
        tol = 1e-9 * max(1.0, float(np.abs(d).max()))
        over = np.zeros(A.shape[0], bool)
        under = np.zeros(A.shape[0], bool)
        over[rows], under[rows] = Ad > upper[rows] + tol, Ad < lower[rows] - tol
        mtol = 1e-9 * max(1.0, float(np.abs(lam).max(initial=0.0)))
        wrong = ~equality[idx] & (((side[idx] > 0) & (lam < -mtol))
                                  | ((side[idx] < 0) & (lam > mtol)))
        if not (over.any() or under.any() or wrong.any()):
            radius = float(upper[:n_box].min())
            t = min(1.0, radius / max(float(np.abs(d).max()), 1e-300)) if truncate else 1.0
            y_new = np.zeros_like(y)
            y_new[idx] = lam
            text = "solved (Newton step on the active face" + (
                ", truncated to the trust region)" if t < 1.0 else ")")
            return _Step(t * d, y_new, text, True)
        side[idx[wrong]] = 0
        side[over] = 1
        side[under] = -1
    return None


@dataclass
class _Eval:
    """Discrete cost, displacement and their derivatives at one iterate."""

    C: float
    grad_C: np.ndarray
    H: np.ndarray
    D: float
    grad_D: np.ndarray
    hess_D: np.ndarray | None


def _evaluate(problem: Problem, q: np.ndarray) -> _Eval:
    return _Eval(*discrete.second_order(problem.model, q, problem.cost_period,
                                        problem.params, problem.cost))


def _is_psd(H: np.ndarray, tol: float) -> bool:
    """``H + tol I`` is positive definite (a Cholesky factorisation exists)."""
    try:
        np.linalg.cholesky(H + tol * np.eye(H.shape[0]))
    except np.linalg.LinAlgError:
        return False
    return True


def _convexify(H: np.ndarray, normals: np.ndarray | None = None,
               shift: bool = True) -> np.ndarray:
    """A positive semidefinite model Hessian that keeps the curvature that matters.

    With ``N`` the normals of the constraints active at the last QP and ``Z`` a basis of
    their null space (the tangent space the step moves in while they stay active):

    1. (``shift``) the reduced Hessian ``Z^T H Z`` is shifted by ``mu Z Z^T`` just enough to
       make it positive definite (``mu = 0`` at a regular minimum), so the model is exact
       along the active face up to that shift: Newton steps along the face, not the crawl
       at trust-region ratio 2 that the PSD projection gave on a slightly indefinite face;
    2. then ``+ gamma N^T N``, which leaves the reduced Hessian unchanged and makes the whole
       matrix positive definite for ``gamma`` large enough (Finsler's lemma).

    Without active constraints, or if that fails, the projection onto the PSD cone
    (negative eigenvalues raised to a tiny positive floor).
    """
    H = 0.5 * (H + H.T)
    scale = max(float(np.abs(H).max()), 1e-300)
    tol = 1e-12 * scale
    if _is_psd(H, tol):
        return H
    if normals is not None and 0 < normals.shape[0] < H.shape[0]:
        _, sv, vt = np.linalg.svd(normals)
        rank = int(np.sum(sv > 1e-10 * sv[0]))
        if shift:
            Z = vt[rank:].T
            low = float(np.linalg.eigvalsh(Z.T @ H @ Z)[0])
            if low < 1e-9 * scale:
                H = H + (1e-9 * scale - low) * (Z @ Z.T)
        NtN = normals.T @ normals
        gamma = scale
        for _ in range(12):
            trial = H + gamma * NtN
            if _is_psd(trial, tol):
                return trial
            gamma *= 4.0
    lam, vec = np.linalg.eigh(H)
    return (vec * np.maximum(lam, tol)) @ vec.T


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
    if sign * ev.D <= 0:
        return np.inf
    return problem.prefactor() * ev.C / (sign * ev.D) ** problem.power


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
    ``grow_to`` (internal): stop a ratio objective as soon as ``s D >= grow_to``.
    """
    t_start = time.perf_counter()
    stroke = initial if isinstance(initial, Stroke) else Stroke.from_samples(initial)
    if nodes is not None:
        if int(nodes) < 8:
            raise ValueError(f"nodes must be an integer >= 8, got {nodes!r}")
        stroke = stroke.resampled(int(nodes))
    q = np.array(stroke.samples, dtype=float)
    n = q.shape[0]
    poly = problem.polygon
    G, h = poly.inequalities()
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
                               min_size, grow_to=abs(problem.distance))
        if pre.status is not Status.SOLVER_FAILURE:
            q, grown = np.array(pre.stroke.samples), pre.iterations
            ev = _evaluate(problem, q)
    pull = 0.5  # fraction of the QP's reach in D (see _reach) the distance step aims for
    sigma = 0.0  # l1 penalty weight of the distance merit; kept above 1.5 |y_D|
    qp = _QP(n, G)
    rho = float(trust_radius)
    merit = _merit(problem, ev, sign, sigma)
    history = [merit]
    status, qp_status, residual = Status.ITERATION_LIMIT, "", np.nan
    it = failures = 0
    y_D = 0.0
    poly_rows = qp.dense[2 * n:-1]  # polygon constraints of every node, (m N, 2N)
    normals = poly_rows[:0]
    for it in range(1, max(max_iter - grown, 1) + 1):  # noqa: B007 (reported)
        scale = max(abs(merit), 1e-300) if problem.objective != "distance" else max(ev.C, 1e-300)
        box = np.full(2 * n, rho)
        poly_up = (h[None, :] - q @ G.T).ravel()
        if problem.objective == "distance":
            c = c_cost = ev.grad_C
            # Lagrangian Hessian of C + y D (y: the displacement row's multiplier)
            H = ev.H if ev.hess_D is None else ev.H + y_D * ev.hess_D
            # no tangent shift: with the equality row it changes the predicted decrease of
            # the penalty merit, and the trust region then collapses (measured)
            H = _convexify(H, normals, shift=False)
            row = ev.grad_D
            # move towards D0 only part of the way the feasible set reaches (composite
            # step): the row is then always attainable
            down, up = _reach(ev.grad_D.reshape(n, 2), G, poly_up.reshape(n, -1), rho)
            lo_row = up_row = float(np.clip(problem.distance - ev.D, -pull * down, pull * up))
        else:
            p, sd = problem.power, sign * ev.D
            pref = problem.prefactor()
            # Dinkelbach linearisation of C/(sD)^p, expressed in units of the ratio
            c = pref * (ev.grad_C - ev.C * p / sd * sign * ev.grad_D) / sd**p
            c_cost = pref * ev.grad_C / sd**p  # the cost's term of c, the residual's scale
            # exact Hessian of f = pref u / v, v = (sD)^p:
            # grad^2 f = pref [H_u/v - (g_u g_v^T + g_v g_u^T)/v^2 + 2u g_v g_v^T/v^3
            #                  - u H_v / v^2]
            v = sd**p
            g_v = p * sd ** (p - 1) * sign * ev.grad_D
            H_v = p * (p - 1) * sd ** (p - 2) * np.outer(ev.grad_D, ev.grad_D)
            if ev.hess_D is not None:
                H_v = H_v + p * sd ** (p - 1) * sign * ev.hess_D
            cross = np.outer(ev.grad_C, g_v)
            H = (ev.H / v - (cross + cross.T) / v**2 + 2 * ev.C * np.outer(g_v, g_v) / v**3
                 - ev.C * H_v / v**2)
            # the model of log f (same minimisers, same local Newton steps, but a far better
            # model over the orders of magnitude f falls through while the stroke grows: f
            # scales like a power of its size), kept in the units of f
            g = c / merit
            H = merit * _convexify(pref * H / merit - np.outer(g, g), normals)
            row = sign * ev.grad_D
            lo_row, up_row = -0.5 * sd, np.inf
        lower = np.concatenate([-box, np.full(poly_up.size, -np.inf), [lo_row]])
        upper = np.concatenate([box, poly_up, [up_row]])
        # the equality row's target is ~0 once D = D0: a step scaled into the trust region
        # then keeps it, and the scaling avoids the box rows' active-set churn
        truncate = problem.objective != "distance" or abs(lo_row) <= 1e-9 * abs(
            problem.distance)
        res = qp.solve(H / scale, c / scale, lower, upper, row, truncate=truncate)
        qp_status = res.status
        if not res.ok:
            failures += 1
            if failures > 8:
                status = Status.SOLVER_FAILURE
                break
            if problem.objective == "distance" and "infeasible" in res.status:
                # the row is attainable by construction; OSQP can still call it infeasible
                # at the edge of its tolerance: aim for less of D0 - D
                pull *= 0.25
            else:
                rho *= 0.25  # a smaller trust region is an easier, better-scaled QP
            continue
        failures = 0
        pull = min(2.0 * pull, 0.5)
        d = res.x
        if problem.objective == "distance":
            sigma = max(sigma, 1.5 * abs(float(res.y[-1])) * scale)
            merit = _merit(problem, ev, sign, sigma)
        predicted = _decrease(H, c, d)
        if problem.objective == "distance":
            # the penalty's predicted decrease; the achieved linear change of D may be less
            # than D0 - D (clipped target)
            predicted += sigma * (abs(ev.D - problem.distance)
                                  - abs(ev.D + float(row @ d) - problem.distance))
        # ADMM meets the polygon rows only to its tolerance: put stray nodes back on it
        q_new = poly.project(q + d.reshape(n, 2))
        ev_new = _evaluate(problem, q_new)
        merit_new = _merit(problem, ev_new, sign, sigma)
        if problem.objective == "distance" and lo_row == problem.distance - ev.D:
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
        if ratio <= 0.1 and problem.objective != "distance" and predicted > 0:
            # backtrack along the rejected step (it stays admissible: the polygon is convex)
            # before paying for another QP; the model's decrease scales as t |c.d| - t^2 ...
            quad, lin = 0.5 * float(d @ (H @ d)), float(c @ d)
            for t in (0.5, 0.25):
                pred_t = -(t * t * quad + t * lin)
                q_t = poly.project(q + t * d.reshape(n, 2))
                ev_t = _evaluate(problem, q_t)
                merit_t = _merit(problem, ev_t, sign, sigma)
                if pred_t > 0 and _gain(problem, merit, merit_t) / pred_t > 0.1:
                    q_new, ev_new, merit_new = q_t, ev_t, merit_t
                    predicted, ratio = pred_t, _gain(problem, merit, merit_t) / pred_t
                    step, rho = t * step, t * step
                    break
        y = res.y
        # constraints active at this QP's solution: their normals convexify the next model
        active = y[2 * n:-1] > 1e-12
        normals = poly_rows[active]
        # first-order (KKT) residual of the discrete problem at q, from its own multipliers
        residual = _first_order_residual(
            c, poly_rows[poly_up <= 1e-9], ev.grad_D if problem.objective == "distance" else None,
            float(np.max(np.abs(c_cost))))
        if ratio > 0.1:
            q, ev, merit = q_new, ev_new, merit_new
            history.append(merit)
            if grow_to is not None and sign * ev.D >= grow_to:
                status = Status.CONVERGED
                break
            if problem.objective == "distance":
                y_D = float(y[-1]) * scale
            if ratio > 0.75 and step > 0.99 * rho:
                rho = min(2.0 * rho, 1.0)
        else:
            rho *= 0.25
        size = float(np.max(np.ptp(q, axis=0)))
        if size < min_size:
            status = Status.DEGENERATE
            break
        if problem.objective == "distance" and ratio <= 0.1:
            y_D = float(y[-1]) * scale  # the multiplier estimate improves even on rejection
        # a small predicted decrease alone is not enough on a flat face: the first-order
        # residual must be small too (or the decrease at rounding level)
        if (residual <= kkt_tol and (predicted <= tol * abs(merit) or rho < 1e-12)) or (
                0 < predicted <= 1e-14 * abs(merit)):
            status = Status.CONVERGED
            break
        if rho < 1e-12:
            status = Status.TRUST_REGION_COLLAPSED
            break
    if problem.objective == "distance" and status in (
            Status.CONVERGED, Status.TRUST_REGION_COLLAPSED) and abs(
            ev.D - problem.distance) > 1e-6 * abs(problem.distance):
        # stationary for the penalty merit, but off the constraint: no admissible stroke
        # near here reaches D0 (the polygon caps the displacement)
        status = Status.UNREACHED
    final = Stroke(q, problem.period if problem.objective != "speed" else 1.0)
    return _result(problem, final, status, history, residual, it + grown, qp_status, t_start)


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

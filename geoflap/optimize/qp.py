"""The SCP's quadratic subproblem: one QP over the node shapes and its solver.

Every SCP iteration of :mod:`geoflap.optimize.scp` solves

    min_d  1/2 d^T H d + c^T d
    s.t.   -rho <= d <= rho  (box, rows 0 .. 2N-1),  G (q_k + d_k) <= h  (rows (k, e)),
           lo <= a . d <= up  (one dense row, the linearised displacement; last)

over ``d = (d_0, ..., d_{N-1})``, ``d_k`` the move of node ``k``. Every constraint but the
last involves a single node: the feasible set is a product of small convex polygons (one per
node) cut by one hyperplane. One QP path (:meth:`NodeQP.solve`):

* :func:`face_step`: a primal-dual active-set iteration that exploits that structure. On a
  working set each node keeps 0, 1 or 2 active rows, so the face is ``d = d0 + Z u`` with
  ``Z`` a column selection (free nodes) or a unit tangent (nodes on one row) and nodes on two
  rows fixed; the reduced Newton system ``Z^T H Z`` is solved by Cholesky (which also tests
  that ``H`` is positive definite on the face), the dense row by a Schur complement, the
  multipliers per node. Warm-started from the last QP's active set it settles in a few
  rounds;
* only when it does not settle, one OSQP problem per run (fixed sparsity, updated in place,
  warm-started) on a convex version of ``H`` (:func:`convexify`) finds an active set, from
  whose multipliers :func:`face_step` restarts. OSQP prints some notices to ``sys.stdout``
  whatever its ``verbose`` setting; they are silenced around its calls only.

Multipliers follow OSQP's convention ``H d + c + A^T y = 0`` (``y > 0`` at an upper bound).
"""

from __future__ import annotations

import contextlib
import functools
import io
import sys
import threading
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sparse
from scipy.linalg.lapack import dpotrf as _potrf
from scipy.linalg.lapack import dpotrs as _potrs


@functools.lru_cache(maxsize=16)
def pattern(n: int, offsets: int) -> sparse.csc_matrix:
    """Upper-triangular mask of 2x2 blocks within ``offsets`` (periodically) of the diagonal
    (cached: read-only)."""
    k = np.arange(n)
    off = np.arange(-offsets, offsets + 1)
    blocks = np.unique(np.stack(np.broadcast_arrays(k[:, None], (k[:, None] + off) % n), -1)
                       .reshape(-1, 2), axis=0)  # (node, node) pairs
    a = np.array([0, 0, 1, 1])
    b = np.array([0, 1, 0, 1])
    rows = (2 * blocks[:, :1] + a).ravel()
    cols = (2 * blocks[:, 1:] + b).ravel()
    keep = rows <= cols
    m = sparse.csc_matrix((np.ones(int(keep.sum())), (rows[keep], cols[keep])),
                          shape=(2 * n, 2 * n))
    m.sort_indices()
    return m


@functools.lru_cache(maxsize=16)
def _structure(n: int, m: int, G_bytes: bytes):
    """The fixed sparsity of :class:`NodeQP` (cached; read-only): the Hessian's pattern (the
    full upper triangle: the model Hessian is dense, from the rank-one terms of the ratio
    and the convexification) with its row and column indices, ``A`` (the box, the polygon
    at every node, one dense row) and the slots of its last row in ``A.data``."""
    G = np.frombuffer(G_bytes).reshape(m, 2)
    pat = pattern(n, n)
    p_cols = np.repeat(np.arange(2 * n), np.diff(pat.indptr))
    parts = [sparse.identity(2 * n), sparse.block_diag([sparse.csr_matrix(G)] * n),
             sparse.csr_matrix(np.ones((1, 2 * n)))]
    A = sparse.vstack(parts).tocsc()
    A.sort_indices()
    row_slots = np.nonzero(A.indices == A.shape[0] - 1)[0]  # one per column, in order
    return pat, pat.indices, p_cols, A, row_slots


class NodeQP:
    """The QP of one SCP run: :func:`face_step` first, one reused OSQP problem (fixed
    sparsity, updated in place, warm-started) to find a face when that does not settle.

    Rows of ``A``: the box (identity, 2N), the polygon at every node (block-diagonal
    ``G``), and one dense row (``grad D``). ``face_rounds``: rounds of :func:`face_step` from
    the caller's guess; ``restart_rounds``: from OSQP's multipliers; ``eps``, ``max_iter``:
    OSQP's tolerance and iteration cap (it only has to find the face).
    """

    def __init__(self, n: int, G: np.ndarray, face_rounds: int = 15, restart_rounds: int = 20,
                 eps: float = 1e-4, max_iter: int = 1000):
        G = np.ascontiguousarray(G, dtype=float)
        self.G = G
        self.pattern, self.p_rows, self.p_cols, A, self.row_slots = _structure(
            n, G.shape[0], G.tobytes())
        self.A = A.copy()  # its last row (grad D) is written in place
        self.face_rounds, self.restart_rounds = int(face_rounds), int(restart_rounds)
        self.eps, self.max_iter = float(eps), int(max_iter)
        self.polish = False
        self.osqp_calls = 0
        self._solver: osqp.OSQP | None = None

    @property
    def polygon_rows(self) -> np.ndarray:
        """The polygon's rows of every node as a dense (m N, 2N) array (residual tests)."""
        n = self.A.shape[1] // 2
        return np.kron(np.eye(n), self.G)

    def _run(self, px, c, lower, upper):
        if self._solver is None:
            P = sparse.csc_matrix((px, self.pattern.indices, self.pattern.indptr),
                                  shape=self.pattern.shape)
            self._solver = osqp.OSQP()
            with _quiet():
                self._solver.setup(P, c, self.A, lower, upper, verbose=False,
                                   polishing=self.polish, warm_starting=True,
                                   adaptive_rho=True, scaling=0, rho=1.0,
                                   eps_abs=self.eps, eps_rel=self.eps,
                                   max_iter=self.max_iter)
        else:
            self._solver.update(Px=px, q=c, l=lower, u=upper, Ax=self.A.data)
            self._solver.update_settings(polishing=self.polish)
        with _quiet():
            return self._solver.solve(raise_error=False)  # failures become a Status

    def solve(self, H: np.ndarray, c: np.ndarray, lower: np.ndarray, upper: np.ndarray,
              row: np.ndarray, guess: np.ndarray | None,
              convex: Callable[[], np.ndarray]) -> Step:
        """Solve the QP exactly: :func:`face_step` from the active set of ``guess`` (the
        last step's multipliers; ``None``: the empty set); if that does not settle, OSQP on
        the positive semidefinite ``convex()`` (``H`` made convex, needed by OSQP only),
        whose multipliers restart :func:`face_step` on ``H``, solved or not (ADMM's active
        set is right long before its iterate has converged). Raises :class:`Indefinite` if
        ``H`` is not positive definite on a face visited."""
        G = self.G
        step = face_step(H, c, G, lower, upper, row,
                         np.zeros(self.A.shape[0]) if guess is None else guess,
                         rounds=self.face_rounds)
        if step is not None:
            return step
        self.osqp_calls += 1
        P = convex()
        px = P[self.p_rows, self.p_cols]
        self.A.data[self.row_slots] = row
        res = self._run(px, c, lower, upper)
        solved = res.info.status_val in (1, 2)  # solved, solved inaccurate
        exact = None
        if np.all(np.isfinite(res.y)):
            exact = face_step(H, c, G, lower, upper, row, res.y, rounds=self.restart_rounds)
        if exact is not None:
            step = Step(exact.x, exact.y, f"{res.info.status}, refined on the node faces", True)
        elif solved and decrease(P, c, res.x) > 0:
            step = Step(res.x, res.y, str(res.info.status), True)
        elif solved:
            # solved to ADMM's tolerance, but the step is no better than none: a tighter
            # solve costs 10-100x more than the caller's retry with more damping
            step = Step(res.x, res.y, "inaccurate: no model decrease", False)
        else:
            step = Step(res.x, res.y, str(res.info.status), False)
        # OSQP's polishing guesses the active set better than the raw ADMM iterate when some
        # constraint is active; with none it would only print a notice
        self.polish = bool(np.any(np.abs(step.y) > 0))
        return step


class _Sink(io.TextIOBase):
    """A text stream that drops everything written to it."""

    def write(self, text: str) -> int:
        return len(text)


_QUIET_LOCK = threading.Lock()
_QUIET = {"depth": 0, "saved": None}


@contextlib.contextmanager
def _quiet():
    """``sys.stdout`` pointed at a sink during one OSQP call (OSQP writes notices and
    polishing failures there whatever ``verbose`` says; they would corrupt ``--json``
    output). Reentrant and thread-safe: the first caller in swaps it, the last out restores
    it."""
    with _QUIET_LOCK:
        if _QUIET["depth"] == 0:
            _QUIET["saved"] = sys.stdout
            sys.stdout = _Sink()
        _QUIET["depth"] += 1
    try:
        yield
    finally:
        with _QUIET_LOCK:
            _QUIET["depth"] -= 1
            if _QUIET["depth"] == 0:
                sys.stdout = _QUIET["saved"]


def decrease(H: np.ndarray, c: np.ndarray, d: np.ndarray) -> float:
    """The decrease ``-(1/2 d^T H d + c^T d)`` the quadratic model predicts for step ``d``."""
    return -float(0.5 * d @ (H @ d) + c @ d)


@dataclass(frozen=True)
class Step:
    """A QP solution: step ``x``, multipliers ``y`` (OSQP's sign convention: ``H x + c + A^T
    y = 0``), the solver's status text and whether it is usable."""

    x: np.ndarray
    y: np.ndarray
    status: str
    ok: bool


def is_psd(H: np.ndarray, tol: float) -> bool:
    """``H + tol I`` is positive definite (a Cholesky factorisation exists)."""
    try:
        np.linalg.cholesky(H + tol * np.eye(H.shape[0]))
    except np.linalg.LinAlgError:
        return False
    return True


def convexify(H: np.ndarray, normals: np.ndarray | None = None) -> np.ndarray:
    """A positive semidefinite model Hessian that keeps the curvature that matters.

    With ``N`` the normals of the constraints active at the last QP and ``Z`` a basis of
    their null space (the tangent space the step moves in while they stay active):

    1. the reduced Hessian ``Z^T H Z`` is shifted by ``mu Z Z^T`` just enough to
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
    if is_psd(H, tol):
        return H
    if normals is not None and 0 < normals.shape[0] < H.shape[0]:
        _, sv, vt = np.linalg.svd(normals)
        rank = int(np.sum(sv > 1e-10 * sv[0]))
        Z = vt[rank:].T
        low = float(np.linalg.eigvalsh(Z.T @ H @ Z)[0])
        if low < 1e-9 * scale:
            H = H + (1e-9 * scale - low) * (Z @ Z.T)
        NtN = normals.T @ normals
        gamma = scale
        for _ in range(12):
            trial = H + gamma * NtN
            if is_psd(trial, tol):
                return trial
            gamma *= 4.0
    lam, vec = np.linalg.eigh(H)
    return (vec * np.maximum(lam, tol)) @ vec.T




def node_rows(G: np.ndarray) -> np.ndarray:
    """The constraint rows of one node, ``(4 + m, 2)``: the box ``+e1, +e2, -e1, -e2`` and
    the polygon's ``G``; all as ``row . d_k <= bound``."""
    return np.vstack([np.eye(2), -np.eye(2), np.asarray(G, float)])


def _node_bounds(lower: np.ndarray, upper: np.ndarray, n: int, m: int) -> np.ndarray:
    """The bounds ``(N, 4 + m)`` of :func:`node_rows` from the QP's ``lower, upper``."""
    nb = 2 * n
    b = np.empty((n, 4 + m))
    b[:, :2] = upper[:nb].reshape(n, 2)
    b[:, 2:4] = -lower[:nb].reshape(n, 2)
    b[:, 4:] = upper[nb:nb + n * m].reshape(n, m)
    return b


def _working_set(y: np.ndarray, n: int, m: int) -> np.ndarray:
    """The rows ``(N, 4 + m)`` with a multiplier in ``y`` (OSQP layout), at most the two
    largest per node."""
    nb = 2 * n
    w = np.zeros((n, 4 + m))
    yb = y[:nb].reshape(n, 2)
    w[:, :2] = np.maximum(yb, 0.0)
    w[:, 2:4] = np.maximum(-yb, 0.0)
    w[:, 4:] = np.maximum(y[nb:nb + n * m].reshape(n, m), 0.0)
    act = w > 1e-7 * max(float(np.abs(y).max(initial=0.0)), 1e-300)
    crowded = np.nonzero(act.sum(axis=1) > 2)[0]
    if crowded.size:
        keep = np.argsort(-w[crowded], axis=1)[:, :2]
        sub = np.zeros((crowded.size, 4 + m), bool)
        np.put_along_axis(sub, keep, True, axis=1)
        act[crowded] = sub
    return act


def _nearest_face(p: np.ndarray, E: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rows (P, r) active at the Euclidean projection of points ``p`` (P, 2) onto their
    node polygons ``{x: E x <= b_k}``: the nearest feasible point among the feet on the edge
    lines (one row) and the vertices (two rows)."""
    P, r = b.shape
    ee = np.sum(E * E, axis=1)
    with np.errstate(invalid="ignore"):
        feet = p[:, None, :] - ((p @ E.T - b) / ee)[..., None] * E[None]  # (P, r, 2)
    i, j = np.triu_indices(r, 1)
    det = E[i, 0] * E[j, 1] - E[i, 1] * E[j, 0]
    keep = np.abs(det) > 1e-12
    i, j, det = i[keep], j[keep], det[keep]
    bi, bj = b[:, i], b[:, j]
    with np.errstate(invalid="ignore"):
        corners = np.stack([(bi * E[j, 1] - bj * E[i, 1]) / det,
                            (E[i, 0] * bj - E[j, 0] * bi) / det], axis=-1)  # (P, pairs, 2)
    cand = np.concatenate([feet, corners], axis=1)
    tol = 1e-12 * max(1.0, float(np.abs(b[np.isfinite(b)]).max(initial=1.0)))
    with np.errstate(invalid="ignore"):
        feasible = np.all(cand @ E.T <= b[:, None, :] + tol, axis=-1)
    feasible &= np.all(np.isfinite(cand), axis=-1)
    dist = np.where(feasible, np.sum((cand - p[:, None, :]) ** 2, axis=-1), np.inf)
    best = np.argmin(dist, axis=1)
    act = np.zeros((P, r), bool)
    single = best < r
    act[np.nonzero(single)[0], best[single]] = True
    pair = np.nonzero(~single)[0]
    act[pair, i[best[pair] - r]] = True
    act[pair, j[best[pair] - r]] = True
    return act


class Indefinite(Exception):
    """``H`` is not positive definite on a face of the working set."""


def _face_solve(H, c, E, b, act, row, row_target):
    """Minimiser of the model on the face ``act`` (and ``row . d = row_target`` if ``row`` is
    given): ``(d, lam (N, r), mu)``; ``None`` if the face is degenerate (dependent rows)."""
    n = act.shape[0]
    count = act.sum(axis=1)
    d0 = np.zeros((n, 2))
    one = np.nonzero(count == 1)[0]
    two = np.nonzero(count == 2)[0]
    free = np.nonzero(count == 0)[0]
    i1 = np.argmax(act[one], axis=1)
    a1 = E[i1]
    aa = np.sum(a1 * a1, axis=1)
    d0[one] = a1 * (b[one, i1] / aa)[:, None]
    pair = np.nonzero(act[two])[1].reshape(-1, 2)  # the two rows of each such node
    e1, e2 = E[pair[:, 0]], E[pair[:, 1]]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    if two.size:
        if np.any(np.abs(det) <= 1e-12):
            return None
        b1, b2 = b[two, pair[:, 0]], b[two, pair[:, 1]]
        # [e1; e2] x = [b1; b2] by Cramer's rule
        d0[two, 0] = (b1 * e2[:, 1] - b2 * e1[:, 1]) / det
        d0[two, 1] = (e1[:, 0] * b2 - e2[:, 0] * b1) / det
    # the face d = d0 + Z u: both coordinates of a free node (a column selection), the unit
    # tangent of a node on one row; Z is applied by indexing, not by products with it
    fc = (2 * free[:, None] + np.arange(2)).ravel()
    norm = np.sqrt(aa)
    t0, t1 = -a1[:, 1] / norm, a1[:, 0] / norm
    nf, k = fc.size, fc.size + one.size
    d0f = d0.ravel()

    def zt(v):  # Z^T v for v (2N,) or (2N, j)
        return np.concatenate([v[fc], t0.reshape(-1, *([1] * (v.ndim - 1))) * v[2 * one]
                               + t1.reshape(-1, *([1] * (v.ndim - 1))) * v[2 * one + 1]])

    HZ = np.empty((2 * n, k))
    HZ[:, :nf] = H[:, fc]
    HZ[:, nf:] = H[:, 2 * one] * t0 + H[:, 2 * one + 1] * t1
    Hr = zt(HZ)
    rhs = -zt(c + H @ d0f)
    mu = 0.0
    u = np.zeros(0)
    if k:
        factor, info = _potrf(Hr, lower=0, clean=0, overwrite_a=1)
        if info != 0:
            raise Indefinite
        u = _potrs(factor, rhs)[0]
    if row is not None:
        ar = zt(row)
        target = row_target - float(row @ d0f)
        w = _potrs(factor, ar)[0] if k else ar
        aw = float(ar @ w)
        if not aw > 1e-300:
            if abs(target) > 1e-12 * max(1.0, abs(row_target)):
                return None
        else:
            mu = (float(ar @ u) - target) / aw
            u = u - mu * w
    d = d0f.copy()
    d[fc] += u[:nf]
    d[2 * one] += t0 * u[nf:]
    d[2 * one + 1] += t1 * u[nf:]
    g = (H @ d + c + (mu * row if row is not None else 0.0)).reshape(n, 2)
    lam = np.zeros(act.shape)
    lam[one, i1] = -np.sum(a1 * g[one], axis=1) / aa
    if two.size:
        # l1 e1 + l2 e2 = -g: the transposed system
        gx, gy = -g[two, 0], -g[two, 1]
        lam[two, pair[:, 0]] = (gx * e2[:, 1] - gy * e2[:, 0]) / det
        lam[two, pair[:, 1]] = (e1[:, 0] * gy - e1[:, 1] * gx) / det
    return d, lam, mu


def face_step(H: np.ndarray, c: np.ndarray, G: np.ndarray, lower: np.ndarray,
              upper: np.ndarray, row: np.ndarray, y: np.ndarray,
              rounds: int = 6) -> Step | None:
    """The QP's exact solution by a primal-dual active-set iteration on the node faces,
    started from the active set of the multipliers ``y`` (OSQP layout); ``None`` if it does
    not settle within ``rounds``. Raises :class:`Indefinite` if ``H`` is not positive
    definite on a face it visits.

    Each round: the minimiser on the working set's face; rows it violates join the set,
    rows whose multiplier has the wrong sign leave it; the dense row likewise, but only in a
    round that changes no node row (an equality ``lower == upper`` stays). A node that would
    then hold more than two rows gets the rows active at the nearest point of its polygon
    instead (a vertex or an edge): a node's feasible set is two-dimensional, so two rows fix
    it. A working set met before (the iteration can cycle: ``H`` is no M-matrix) is left by
    one change instead: the most violated row joins, or else the most negative multiplier's
    row leaves.
    """
    n, m = c.size // 2, G.shape[0]
    E = node_rows(G)
    b = _node_bounds(lower, upper, n, m)
    act = _working_set(y, n, m)
    lo, up = float(lower[-1]), float(upper[-1])
    equality = lo == up
    ymax = max(float(np.abs(y).max(initial=0.0)), 1e-300)
    side = 0 if not equality else 1  # the dense row: 0 off, -1 at lo, +1 at up
    if not equality and abs(y[-1]) > 1e-7 * ymax:
        side = 1 if y[-1] > 0 else -1
    seen: set[tuple[bytes, int]] = set()
    for it in range(rounds):
        on = side != 0
        out = _face_solve(H, c, E, b, act, row if on else None, up if side > 0 else lo)
        if out is None:
            return None
        d, lam, mu = out
        dk = d.reshape(n, 2)
        tol = 1e-9 * max(1.0, float(np.abs(d).max()))
        with np.errstate(invalid="ignore"):
            viol = ~act & (dk @ E.T > b + tol)
        mtol = 1e-9 * max(1.0, float(np.abs(lam).max()), abs(mu))
        wrong = act & (lam < -mtol)
        ad = float(row @ d)
        new_side = side
        if side == 0:
            new_side = -1 if ad < lo - tol else (1 if ad > up + tol else 0)
        elif not equality and side * mu < -mtol:
            new_side = 0
        nodes_settled = not (viol.any() or wrong.any())
        if not nodes_settled:
            # the dense row couples every node: it changes state only once the node rows
            # have settled (toggling it together with them cycles)
            new_side = side
        if nodes_settled and new_side == side:
            out_y = np.zeros(2 * n + n * m + 1)
            out_y[:2 * n] = (lam[:, :2] - lam[:, 2:4]).ravel()
            out_y[2 * n:-1] = lam[:, 4:].ravel()
            out_y[-1] = mu
            return Step(d, out_y, f"solved (active-set iteration on the node faces, "
                                  f"{it + 1} rounds)", True)
        seen.add((act.tobytes(), side))
        trial = _update(act, viol, wrong, dk, E, b)
        if (trial.tobytes(), new_side) in seen:
            # the iteration cycles (it can, H being no M-matrix): change one row instead,
            # the most violated one joining, else the most negative multiplier's leaving
            worst_viol = np.where(viol, dk @ E.T - b, -np.inf)
            if viol.any():
                k = np.unravel_index(np.argmax(worst_viol), viol.shape)
                trial = _update(act, worst_viol >= worst_viol[k], np.zeros_like(act), dk, E, b)
            else:
                k = np.unravel_index(np.argmin(np.where(wrong, lam, np.inf)), act.shape)
                trial = act.copy()
                trial[k] = False
        act, side = trial, new_side
    return None


def _update(act, join, leave, dk, E, b):
    """The working set with ``join`` added and ``leave`` dropped; a node that would hold more
    than two rows gets the rows active at the nearest point of its polygon instead."""
    new = (act & ~leave) | join
    crowded = np.nonzero(new.sum(axis=1) > 2)[0]
    if crowded.size:
        new[crowded] = _nearest_face(dk[crowded], E, b[crowded])
    return new

"""The SCP's quadratic subproblem: one QP over the node shapes, its solvers and its model.

Every SCP iteration of :mod:`geoflap.optimize.scp` solves

    min_d  1/2 d^T H d + c^T d
    s.t.   -rho <= d <= rho  (box, rows 0 .. 2N-1),  G (q_k + d_k) <= h  (rows (k, e)),
           lo <= a . d <= up  (one dense row, the linearised displacement; last)

over ``d = (d_0, ..., d_{N-1})``, ``d_k`` the move of node ``k``. Every constraint but the
last involves a single node: the feasible set is a product of small convex polygons (one per
node) cut by one hyperplane. Two solvers, used together:

* :func:`face_step`: a primal-dual active-set iteration that exploits that structure. On a
  working set each node keeps 0, 1 or 2 active rows, so the face is ``d = d0 + Z u`` with
  ``Z`` a column selection (free nodes) or a unit tangent (nodes on one row) and nodes on two
  rows fixed; the reduced Newton system ``Z^T H Z`` is solved by Cholesky (which also tests
  that ``H`` is positive definite on the face), the dense row by a Schur complement, the
  multipliers per node. Warm-started from the last QP's active set it settles in a few
  rounds, at a fraction of an ADMM solve's cost;
* :class:`NodeQP`: one OSQP problem per run (fixed sparsity, updated in place, warm-started)
  for the QPs whose active set the first cannot settle; its (loose) solution's active set is
  then refined exactly (:func:`refine`, or :func:`face_step`).

Multipliers follow OSQP's convention ``H d + c + A^T y = 0`` (``y > 0`` at an upper bound).
"""

from __future__ import annotations

import functools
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
    """One OSQP problem reused across SCP iterations (fixed sparsity, warm-started).

    Rows of ``A``: the trust-region box (identity, 2N), the polygon at every node
    (block-diagonal ``G``), and one dense row (``grad D``).
    """

    def __init__(self, n: int, G: np.ndarray):
        G = np.ascontiguousarray(G, dtype=float)
        self.pattern, self.p_rows, self.p_cols, A, self.row_slots = _structure(
            n, G.shape[0], G.tobytes())
        self.A = A.copy()  # its last row (grad D) is written in place
        self.dense = self.A.toarray()  # every row, for the exact refinement
        self.n_box = 2 * n
        self.polish = False
        self.last: np.ndarray | None = None  # multipliers of the last QP (its active set)
        self._solvers: dict[str, osqp.OSQP] = {}

    #: ADMM settings, tried in order. OSQP's job here is the active set: :func:`refine`
    #: then computes the step exactly, so a loose tolerance does. ``fast``: no Ruiz
    #: equilibration (on these QPs, whose Hessian spans ~12 decades, it makes ADMM 2.5x
    #: slower), tolerance 1e-4 and a capped iteration count; ``robust``: OSQP's defaults at
    #: a tight tolerance, for the few QPs the first leaves unsolved; ``faces``: ``fast``
    #: with fewer iterations, for :meth:`solve_on_faces`, which restarts :func:`face_step`
    #: from ADMM's multipliers whether or not it has converged. OSQP's own polishing
    #: stays on (its active set guess is better than the raw ADMM iterate's) whenever some
    #: constraint was active at the last QP; with none, it would only print a notice.
    SETTINGS = {
        "fast": dict(scaling=0, rho=1.0, eps_abs=1e-4, eps_rel=1e-4, max_iter=4000),
        "faces": dict(scaling=0, rho=1.0, eps_abs=1e-4, eps_rel=1e-4, max_iter=1000),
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
              row: np.ndarray, truncate: bool = True) -> Step:
        """Solve the QP: OSQP finds the active set, :func:`refine` then solves for the
        step on it exactly. The robust settings are used when the fast ones fail, or return
        a step that cannot be refined and that the model rates worse than no step.
        ``truncate``: see :func:`refine` (False for the distance objective's equality)."""
        self.dense[-1] = row
        if self.last is not None:
            # the active set rarely changes between iterations: try the last one first
            step = refine(H, c, self.dense, lower, upper, self.last, self.n_box, rounds=2,
                           truncate=truncate)
            if step is not None:
                self.last = step.y
                return step
        px = H[self.p_rows, self.p_cols]
        self.A.data[self.row_slots] = row
        for name in ("fast", "robust"):
            res = self._run(name, px, c, lower, upper)
            if res.info.status_val not in (1, 2):  # solved, solved inaccurate
                step = Step(res.x, res.y, str(res.info.status), False)
            else:
                step = refine(H, c, self.dense, lower, upper, res.y, self.n_box,
                               truncate=truncate)
                if step is not None and "truncated" in step.status:
                    # far from the optimum the box-constrained QP step can beat the scaled
                    # Newton step by far: then keep it (a small gain can be OSQP's own
                    # constraint violation, which the projection would undo)
                    if decrease(H, c, res.x) > 1.25 * decrease(H, c, step.x):
                        step = Step(res.x, res.y, str(res.info.status), True)
                if step is None:
                    step = Step(res.x, res.y, str(res.info.status), True)
                    if not decrease(H, c, res.x) > 0 and np.any(res.x):
                        step = Step(res.x, res.y, "inaccurate: no model decrease", False)
            if step.ok:
                break
        self.polish = bool(np.any(np.abs(step.y) > 0))
        self.last = step.y if step.ok else None
        return step


    def solve_on_faces(self, H: np.ndarray, c: np.ndarray, G: np.ndarray, lower: np.ndarray,
                       upper: np.ndarray, row: np.ndarray, guess: np.ndarray | None,
                       convex: Callable[[], np.ndarray]) -> Step:
        """Solve the QP exactly: :func:`face_step` from the active set of ``guess`` (the
        last step's multipliers; none: the empty set); if that does not settle, OSQP on the
        positive semidefinite ``convex()`` (``H`` made convex, needed by OSQP only), whose
        multipliers restart :func:`face_step` on ``H``, solved or not (ADMM's active set is
        right long before its iterate has converged); the robust settings only when that
        fails and the fast ones did not solve. Raises :class:`Indefinite` if ``H`` is not
        positive definite on a face visited (nor, then, is OSQP's model ``H``'s)."""
        step = face_step(H, c, G, lower, upper, row,
                         np.zeros(self.A.shape[0]) if guess is None else guess, rounds=15)
        if step is not None:
            return step
        P = convex()
        px = P[self.p_rows, self.p_cols]
        self.A.data[self.row_slots] = row
        step = Step(np.zeros_like(c), np.zeros(self.A.shape[0]), "not solved", False)
        for name in ("faces", "robust"):
            res = self._run(name, px, c, lower, upper)
            solved = res.info.status_val in (1, 2)  # solved, solved inaccurate
            exact = None
            if np.all(np.isfinite(res.y)):
                exact = face_step(H, c, G, lower, upper, row, res.y, rounds=20)
            if exact is not None:
                step = Step(exact.x, exact.y, f"{res.info.status}, refined on the node faces",
                            True)
            elif solved and decrease(P, c, res.x) > 0:
                step = Step(res.x, res.y, str(res.info.status), True)
            elif solved:
                # solved to ADMM's tolerance, but the step is no better than none: a tighter
                # solve costs 10-100x more than the caller's retry with more damping
                step = Step(res.x, res.y, "inaccurate: no model decrease", False)
            else:
                step = Step(res.x, res.y, str(res.info.status), False)
                continue
            break
        self.polish = bool(np.any(np.abs(step.y) > 0))
        return step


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


def refine(H: np.ndarray, c: np.ndarray, A: np.ndarray, lower: np.ndarray,
            upper: np.ndarray, y: np.ndarray, n_box: int, rounds: int = 8,
            truncate: bool = True) -> Step | None:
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
            return Step(t * d, y_new, text, True)
        side[idx[wrong]] = 0
        side[over] = 1
        side[under] = -1
    return None



def is_psd(H: np.ndarray, tol: float) -> bool:
    """``H + tol I`` is positive definite (a Cholesky factorisation exists)."""
    try:
        np.linalg.cholesky(H + tol * np.eye(H.shape[0]))
    except np.linalg.LinAlgError:
        return False
    return True


def convexify(H: np.ndarray, normals: np.ndarray | None = None,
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
    if is_psd(H, tol):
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

"""The discretised stroke problem: costs and displacement of node shapes, with derivatives.

Decision vector: the shapes ``q_k`` at ``t_k = k h``, ``h = T/N``, ``k = 0..N-1`` (periodic),
flattened as ``x = (q_0,1, q_0,2, q_1,1, ...)`` of length ``2N``. Steps ``Delta_k = q_{k+1} -
q_k`` and midpoints ``qbar_k = (q_k + q_{k+1})/2`` wrap around (``q_N = q_0``).

* torques: the forced discrete Euler-Lagrange torques of the midpoint discrete Lagrangian
  (:func:`geoflap.dynamics.torque.discrete_torques`); ``tau_k`` depends on ``q_{k-1}, q_k,
  q_{k+1}``,
  so its Jacobian is block-tridiagonal (periodic);
* torque effort ``W = h sum_k |tau_k|^2`` with residuals ``r = sqrt(h) tau`` (Gauss-Newton);
* energy cost ``E = sum_k Delta_k^T M(qbar_k) Delta_k / h`` with its exact gradient and a
  Gauss-Newton Hessian ``2 R^T R``, ``R_k = L_k^T dDelta_k`` (``M = L L^T`` frozen);
* exact Hessians of both costs (:func:`cost_hessian`): ``W`` needs the third derivatives of
  ``M`` (its torques contain ``dM``), ``E`` the second; :func:`second_order` gives them with
  ``D`` and its Hessian, for the optimiser;
* displacement ``D`` by the midpoint rule: abelian frames ``D = -sum_k A(qbar_k) . Delta_k``;
  SE(2) frames the forward row of ``g_N = prod_k exp(-A(qbar_k) Delta_k)``. Gradients are
  exact for the discrete formula (in the limit, ``dD = F`` times the normal motion).

All are second-order accurate in ``h``; results are re-evaluated spectrally afterwards.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geoflap.dynamics.displacement import body_velocity
from geoflap.dynamics.torque import discrete_lagrangian_derivatives
from geoflap.geometry import se2
from geoflap.geometry.reduction import Reduced, reduce
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model, resolve_frame


@dataclass(frozen=True)
class Residuals:
    """``r`` (2N,) with cost ``sum r^2`` and the Jacobian blocks ``dr_k/dq_{k+j}`` for
    ``j = -1, 0, 1`` as an array (N, 3, 2, 2) (row block k, column offset j)."""

    r: np.ndarray
    blocks: np.ndarray

    def dense_jacobian(self) -> np.ndarray:
        n = self.blocks.shape[0]
        jac = np.zeros((n, 2, n, 2))
        k = np.arange(n)
        for j, off in enumerate((-1, 0, 1)):
            if n >= 3:  # the three column blocks of a row block are distinct
                jac[k, :, (k + off) % n] = self.blocks[:, j]
            else:
                np.add.at(jac, (k, slice(None), (k + off) % n), self.blocks[:, j])
        return jac.reshape(2 * n, 2 * n)


def _next(x: np.ndarray) -> np.ndarray:
    """``x`` shifted one node back along axis 0 (periodic): row ``k`` holds ``x[k + 1]``
    (``np.roll(x, -1, axis=0)``, without its overhead on these small arrays)."""
    return np.concatenate((x[1:], x[:1]))


def _prev(x: np.ndarray) -> np.ndarray:
    """Row ``k`` holds ``x[k - 1]`` (periodic; ``np.roll(x, 1, axis=0)``)."""
    return np.concatenate((x[-1:], x[:-1]))


def _steps(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    nxt = _next(q)
    return nxt - q, 0.5 * (q + nxt)


def torque_residuals(
    model: str | Model, q: np.ndarray, period: float, params: LinkParams = PAPER
) -> Residuals:
    """Residuals ``sqrt(h) tau_k`` of the discrete torques and their exact Jacobian."""
    delta, mid = _steps(q)
    return _torque_residuals(reduce(model, mid, params, order=2), delta, period / q.shape[0])


def _torque_residuals(red, delta: np.ndarray, h: float) -> Residuals:
    n = delta.shape[0]
    M, dM, ddM = red.M, red.dM, red.ddM
    d1, d2 = discrete_lagrangian_derivatives(M, dM, delta, h)
    tau = -(_prev(d2) + d1) / h
    # derivatives of P and Q of each step with respect to its start a and end b
    half_dM_delta = 0.5 * np.einsum("kjip,kp->kij", dM, delta)  # (1/2) d_j M_ip Delta_p
    dP_db = (M + half_dM_delta) / h
    dP_da = (-M + half_dM_delta) / h
    dMi_delta = np.einsum("kipq,kq->kip", dM, delta)  # (d_i M Delta)_p
    ddM_term = 0.5 * np.einsum("kp,kjipq,kq->kij", delta, ddM, delta)
    dQ_db = (2.0 * dMi_delta + ddM_term) / (4 * h)
    dQ_da = (-2.0 * dMi_delta + ddM_term) / (4 * h)
    dD1_da, dD1_db = -dP_da + dQ_da, -dP_db + dQ_db
    dD2_da, dD2_db = dP_da + dQ_da, dP_db + dQ_db
    blocks = np.empty((n, 3, 2, 2))
    blocks[:, 0] = -_prev(dD2_da) / h  # d tau_k / d q_{k-1}
    blocks[:, 1] = -(_prev(dD2_db) + dD1_da) / h
    blocks[:, 2] = -dD1_db / h
    s = np.sqrt(h)
    return Residuals((s * tau).ravel(), s * blocks)


def energy_cost(
    model: str | Model, q: np.ndarray, period: float, params: LinkParams = PAPER
) -> tuple[float, np.ndarray, Residuals]:
    """``E``, its exact gradient (2N,), and Gauss-Newton residual blocks ``L_k^T Delta_k /
    sqrt(h)`` (cost ``sum r^2``) with the Cholesky factors frozen."""
    n = q.shape[0]
    h = period / n
    delta, mid = _steps(q)
    red = reduce(model, mid, params, order=1)
    return _energy(red.M, red.dM, delta, h)


def _energy(M, dM, delta, h):
    n = delta.shape[0]
    Md = np.einsum("kip,kp->ki", M, delta)
    E = float(np.einsum("ki,ki->", delta, Md)) / h
    quad = 0.5 * np.einsum("kp,kjpq,kq->kj", delta, dM, delta) / h
    # step k contributes -2 M Delta / h + quad to q_k and +2 M Delta / h + quad to q_{k+1}
    grad = (-2.0 * Md / h + quad) + _prev(2.0 * Md / h + quad)
    L = np.linalg.cholesky(M)
    Lt = np.swapaxes(L, -1, -2) / np.sqrt(h)
    r = np.einsum("kij,kj->ki", Lt, delta).ravel()
    blocks = np.zeros((n, 3, 2, 2))
    blocks[:, 1] = -Lt  # residual of step k: depends on q_k (-) and q_{k+1} (+)
    blocks[:, 2] = Lt
    return E, grad.ravel(), Residuals(r, blocks)


def cost_hessian(
    model: str | Model, q: np.ndarray, period: float, params: LinkParams = PAPER,
    cost: str = "torque", reduced: Reduced | None = None,
) -> tuple[float, np.ndarray, np.ndarray]:
    """A discrete cost (``"torque"``: ``W = sum r^2``; ``"energy"``: ``E``), its gradient and
    its exact Hessian (2N, 2N), from one evaluation of ``M`` and its derivatives.

    Both costs are sums over steps ``k`` of ``phi_k(m_k, Delta_k)`` (``m`` the midpoint); the
    second derivatives are taken in ``(m, Delta)`` and mapped to the step's ends ``(a, b) =
    (q_k, q_{k+1})`` by ``d_a = d_m / 2 - d_Delta``, ``d_b = d_m / 2 + d_Delta``.

    * torque: ``Hess W = 2 J^T J + 2 sum_k r_k . Hess r_k``. With ``r_k = -(d2_{k-1} +
      d1_k)/sqrt(h)``, ``d1, d2 = -P + Q, P + Q``, ``P = M Delta/h``, ``Q_i = Delta^T d_i M
      Delta/(4h)``, the second term is ``-2/sqrt(h) sum_k Hess(alpha.P + beta.Q)`` with the
      weights frozen at ``alpha = r_{k+1} - r_k``, ``beta = r_{k+1} + r_k``; its ``m m``
      block holds ``d_ijl M``;
    * energy: ``phi = Delta^T M Delta / h``.

    ``reduced``: ``M`` and its derivatives at the midpoints, if already evaluated (order 3
    for the torque cost, 2 for the energy).
    """
    if cost not in ("torque", "energy"):
        raise ValueError(f"cost must be 'torque' or 'energy', got {cost!r}")
    n = q.shape[0]
    h = period / n
    delta, mid = _steps(q)
    red = reduced if reduced is not None else reduce(
        model, mid, params, order=3 if cost == "torque" else 2)
    M, dM, ddM = red.M, red.dM, red.ddM
    if cost == "torque":
        res = _torque_residuals(red, delta, h)
        J = res.dense_jacobian()
        r = res.r.reshape(n, 2)
        alpha = _next(r) - r
        beta = _next(r) + r
        h_md = (np.einsum("kjpq,kq->kjp", dM, alpha)
                + 0.5 * np.einsum("ki,kjipq,kq->kjp", beta, ddM, delta)) / h
        h_mm = (np.einsum("kp,kjlpq,kq->kjl", alpha, ddM, delta)
                + 0.25 * np.einsum("ki,kijlpq,kp,kq->kjl", beta, red.dddM, delta, delta)) / h
        h_dd = 0.5 * np.einsum("ki,kipq->kpq", beta, dM) / h
        value, grad = float(res.r @ res.r), 2.0 * J.T @ res.r
        hess = 2.0 * J.T @ J - 2.0 / np.sqrt(h) * _assemble(h_mm, h_md, h_dd)
        return value, grad, 0.5 * (hess + hess.T)
    E, grad, _ = _energy(M, dM, delta, h)
    h_dd = 2.0 * M / h
    h_md = 2.0 * np.einsum("kjpq,kq->kjp", dM, delta) / h
    h_mm = np.einsum("kp,kjlpq,kq->kjl", delta, ddM, delta) / h
    hess = _assemble(h_mm, h_md, h_dd)
    return E, grad, 0.5 * (hess + hess.T)


def _assemble(h_mm: np.ndarray, h_md: np.ndarray, h_dd: np.ndarray) -> np.ndarray:
    """Sum of per-step Hessians given in ``(m, Delta)`` blocks (N, 2, 2) as a dense (2N, 2N)
    matrix over the nodes (``h_md[k, j, p] = d2 phi_k / dm_j dDelta_p``)."""
    n = h_mm.shape[0]
    h_dm = np.swapaxes(h_md, 1, 2)
    # (a, b) blocks from d_a = d_m/2 - d_Delta, d_b = d_m/2 + d_Delta
    blk = np.empty((n, 2, 2, 2, 2))  # (step, end row, end col, 2, 2)
    for e, se in enumerate((-1.0, 1.0)):
        for f, sf in enumerate((-1.0, 1.0)):
            blk[:, e, f] = 0.25 * h_mm + 0.5 * sf * h_md + 0.5 * se * h_dm + se * sf * h_dd
    return _scatter(blk)


def _scatter(blk: np.ndarray) -> np.ndarray:
    """Per-step 4x4 Hessian blocks ``(N, end row, end col, 2, 2)`` over the step's two ends
    ``(q_k, q_{k+1})``, summed into the dense (2N, 2N) matrix over the nodes."""
    n = blk.shape[0]
    if n < 3:  # the blocks of different steps coincide: accumulate
        node = np.stack([np.arange(n), (np.arange(n) + 1) % n], axis=1)  # (step, end)
        rows = (2 * node[:, :, None] + np.arange(2)).reshape(n, 4)  # (step, 4)
        hess = np.zeros((2 * n, 2 * n))
        np.add.at(hess, (rows[:, :, None], rows[:, None, :]),
                  blk.transpose(0, 1, 3, 2, 4).reshape(n, 4, 4))
        return hess
    # node k is the start of step k and the end of step k - 1: the diagonal block sums two
    # steps, the off-diagonal ones belong to one step each
    k = np.arange(n)
    k1 = (k + 1) % n
    hess = np.zeros((n, 2, n, 2))
    hess[k, :, k] = blk[:, 0, 0] + _prev(blk[:, 1, 1])
    hess[k, :, k1] = blk[:, 0, 1]
    hess[k1, :, k] = blk[:, 1, 0]
    return hess.reshape(2 * n, 2 * n)


def displacement(
    model: str | Model, q: np.ndarray, params: LinkParams = PAPER, hessian: bool = False,
    reduced: Reduced | None = None,
) -> tuple[float, np.ndarray] | tuple[float, np.ndarray, np.ndarray | None]:
    """Discrete ``D`` along the model's forward direction and its exact gradient (2N,).

    With ``hessian=True`` also the Hessian (2N, 2N): exact for abelian frames; for SE(2)
    frames, where ``g_N`` couples every node with every other, by central differences of
    the exact gradient (``4N`` gradient evaluations, relative error about ``1e-9``).
    ``reduced``: ``A`` and its derivatives in the forward frame at the midpoints, if already
    evaluated.
    """
    m = get_model(model)
    fr, row = m.forward_frame()
    delta, mid = _steps(q)
    red = reduced if reduced is not None else reduce(m, mid, params, fr,
                                                     order=2 if hessian else 1)
    if not fr.group.commutative:
        D, grad = _holonomy_displacement(red.A, red.dA, delta, fr.rows, row)
        if not hessian:
            return D, grad
        return D, grad, _holonomy_hessian(m, fr, q, params, row)
    A, dA = red.A[:, row, :], red.dA[:, :, row, :]  # (N, 2), (N, 2(j), 2(i))
    D = -float(np.einsum("ki,ki->", A, delta))
    half = 0.5 * np.einsum("kji,ki->kj", dA, delta)
    # d/dq_k of -A(qbar_k).Delta_k - A(qbar_{k-1}).Delta_{k-1}
    grad = -(half - A) - _prev(half + A)
    if not hessian:
        return D, grad.ravel()
    n = q.shape[0]
    dd = -0.25 * np.einsum("kjli,ki->kjl", red.ddA[:, :, :, row, :], delta)
    sym = 0.5 * (dA + np.swapaxes(dA, 1, 2))  # (1/2)(d_j A_l + d_l A_j)
    skew = 0.5 * (dA - np.swapaxes(dA, 1, 2))  # (1/2)(d_j A_l - d_l A_j)
    blk = np.empty((n, 2, 2, 2, 2))  # (step, end row, end col, 2, 2)
    blk[:, 0, 0], blk[:, 0, 1], blk[:, 1, 0], blk[:, 1, 1] = (dd + sym, dd - skew, dd + skew,
                                                              dd - sym)
    return D, grad.ravel(), _scatter(blk)


def cost_and_displacement(
    model: str | Model, q: np.ndarray, period: float, params: LinkParams = PAPER,
    cost: str = "torque",
) -> tuple[float, float]:
    """``(C, D)`` without derivatives: the cost (``"torque"``: ``W = h sum |tau_k|^2``;
    ``"energy"``: ``E``) at period ``period`` and the displacement, the same numbers as
    :func:`cost_hessian` and :func:`displacement` at a fraction of their cost (the
    optimiser's trial points need no more)."""
    C, D, _ = values_and_reduction(model, q, period, params, cost)
    return C, D


def values_and_reduction(
    model: str | Model, q: np.ndarray, period: float, params: LinkParams = PAPER,
    cost: str = "torque",
) -> tuple[float, float, Reduced | None]:
    """:func:`cost_and_displacement` and the order-1 :class:`Reduced` it evaluated at the
    midpoints, which :func:`second_order` extends if the point is kept (``None`` when the
    forward frame is not the default abelian one)."""
    if cost not in ("torque", "energy"):
        raise ValueError(f"cost must be 'torque' or 'energy', got {cost!r}")
    m, default = resolve_frame(model)
    forward, row = m.forward_frame()
    n = q.shape[0]
    h = period / n
    delta, mid = _steps(q)
    shared = forward is default and forward.group.commutative
    red = reduce(m, mid, params, forward if shared else None, order=1)
    if cost == "torque":
        d1, d2 = discrete_lagrangian_derivatives(red.M, red.dM, delta, h)
        tau = (_prev(d2) + d1) / h
        C = h * float(np.einsum("ki,ki->", tau, tau))
    else:
        C = float(np.einsum("ki,kip,kp->", delta, red.M, delta)) / h
    if shared:
        D = -float(np.einsum("ki,ki->", red.A[:, row, :], delta))
    else:
        D = displacement(m, q, params)[0]
    return C, D, red if shared else None


def second_order(
    model: str | Model, q: np.ndarray, period: float, params: LinkParams = PAPER,
    cost: str = "torque", lower: Reduced | None = None,
) -> tuple[float, np.ndarray, np.ndarray, float, np.ndarray, np.ndarray]:
    """``(C, grad C, Hess C, D, grad D, Hess D)``: :func:`cost_hessian` and
    :func:`displacement` with ``hessian=True``, from one evaluation of the blocks when the
    forward frame is the model's default, abelian one (the flapper's). ``lower``: the
    order-1 reduction of :func:`values_and_reduction` at the same ``q``, extended rather
    than recomputed."""
    m, default = resolve_frame(model)
    forward, _ = m.forward_frame()
    red = None
    if forward is default and forward.group.commutative:
        red = reduce(m, _steps(q)[1], params, forward, order=3, lower=lower)
    C, grad_C, hess_C = cost_hessian(m, q, period, params, cost, reduced=red)
    D, grad_D, hess_D = displacement(m, q, params, hessian=True, reduced=red)
    return C, grad_C, hess_C, D, grad_D, hess_D


def _holonomy_hessian(m: Model, fr, q: np.ndarray, params: LinkParams, row: int) -> np.ndarray:
    """Central differences of the exact holonomy gradient, one column per coordinate."""
    x = q.ravel()
    eps = 1e-6 * max(1.0, float(np.abs(x).max()))
    hess = np.empty((x.size, x.size))
    for j in range(x.size):
        cols = []
        for sgn in (1.0, -1.0):
            xp = x.copy()
            xp[j] += sgn * eps
            delta, mid = _steps(xp.reshape(q.shape))
            red = reduce(m, mid, params, fr, order=1)
            cols.append(_holonomy_displacement(red.A, red.dA, delta, fr.rows, row)[1])
        hess[:, j] = (cols[0] - cols[1]) / (2 * eps)
    return 0.5 * (hess + hess.T)


def _holonomy_displacement(A, dA, delta, rows, row):
    """Forward row of ``prod_k exp(xi_k)``, ``xi_k = -A(qbar_k) Delta_k``, and its gradient
    by prefix/suffix products and complex-step derivatives of ``exp``."""
    n = delta.shape[0]
    xi = body_velocity(A, delta, rows)  # (N, 3)
    # d xi_k / d a and d b (a = q_k, b = q_{k+1}): -1/2 dA_j Delta + (-/+) A column j
    dxi_dq = np.zeros((n, 2, 3, 2))  # (step, which end, xi component, shape coordinate)
    for end, sign in ((0, 1.0), (1, -1.0)):
        for j in range(2):
            dA_delta = np.einsum("kri,ki->kr", dA[:, j], delta)
            d = -0.5 * dA_delta + sign * A[:, :, j]
            dxi_dq[:, end, :, j] = body_velocity(-d[:, :, None], np.ones((n, 1)), rows)
    mats = _matrix(se2.exp(xi))
    # d exp(xi)/d xi_c by complex step, as matrices (N, 3, 3, 3)
    dmat = np.empty((n, 3, 3, 3))
    for c in range(3):
        e = np.zeros(3, dtype=complex)
        e[c] = 1e-30j
        dmat[:, c] = _matrix(_exp_complex(xi + e)).imag / 1e-30
    prefix = np.empty((n + 1, 3, 3))
    prefix[0] = np.eye(3)
    for k in range(n):
        prefix[k + 1] = prefix[k] @ mats[k]
    suffix = np.empty((n + 1, 3, 3))
    suffix[n] = np.eye(3)
    for k in range(n - 1, -1, -1):
        suffix[k] = mats[k] @ suffix[k + 1]
    g = prefix[n]
    comp = ("x", "y", "beta").index(rows[row])
    if comp == 2:
        raise ValueError("the forward direction must be a translation row (x or y)")
    D = float(g[comp, 2])
    # dg/dxi_k,c = prefix[k] dmat[k, c] suffix[k+1]; we need entry (comp, 2)
    dg = np.einsum("ka,kcab,kb->kc", prefix[:-1, comp, :], dmat, suffix[1:, :, 2])
    grad = np.einsum("kc,kcj->kj", dg, dxi_dq[:, 0]) + _prev(
        np.einsum("kc,kcj->kj", dg, dxi_dq[:, 1]))
    return D, grad.ravel()


def _exp_complex(X: np.ndarray) -> np.ndarray:
    """SE(2) exponential accepting complex input (for complex-step derivatives)."""
    w = X[..., 2]
    small = np.abs(w) < 1e-6
    ws = np.where(small, 1.0, w)
    s = np.where(small, 1 - w * w / 6, np.sin(ws) / ws)
    c = np.where(small, w / 2 - w**3 / 24, (1 - np.cos(ws)) / ws)
    out = np.empty(X.shape, dtype=complex)
    out[..., 0] = s * X[..., 0] - c * X[..., 1]
    out[..., 1] = c * X[..., 0] + s * X[..., 1]
    out[..., 2] = w
    return out


def _matrix(g: np.ndarray) -> np.ndarray:
    """Homogeneous 3x3 matrices of poses (x, y, beta) (real or complex)."""
    out = np.zeros(g.shape[:-1] + (3, 3), dtype=g.dtype)
    cb, sb = np.cos(g[..., 2]), np.sin(g[..., 2])
    out[..., 0, 0], out[..., 0, 1], out[..., 0, 2] = cb, -sb, g[..., 0]
    out[..., 1, 0], out[..., 1, 1], out[..., 1, 2] = sb, cb, g[..., 1]
    out[..., 2, 2] = 1.0
    return out

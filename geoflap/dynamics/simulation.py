"""Forward simulation: shape dynamics by a variational integrator, body motion on SE(2).

Shape: the midpoint discrete Lagrangian ``L_d(q0, q1) = (q1-q0)^T M(qbar) (q1-q0) / (2h)``,
``qbar = (q0+q1)/2`` (symmetric, second order), with the forced discrete Euler-Lagrange
equations ``D2 L_d(q_{k-1}, q_k) + D1 L_d(q_k, q_{k+1}) + h tau_k = 0`` solved for
``q_{k+1}`` by Newton's method with the exact Jacobian (second derivatives of ``M``). The
first step uses the discrete Legendre transform ``p_0 = -D1 L_d(q_0, q_1) - h tau_0 / 2``
with ``p_0 = M(q_0) qdot_0``.

Body: ``g_{k+1} = g_k exp(-h A(qbar_k) (q_{k+1}-q_k)/h)`` on SE(2) (exact on the group, second
order), in the chosen frame, starting at ``g_0 = e``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from geoflap.dynamics.torque import discrete_lagrangian_derivatives
from geoflap.geometry import se2
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model


@dataclass(frozen=True)
class Trajectory:
    """Result of :func:`simulate`: times (K+1,), shapes (K+1, n), poses g (K+1, 3) of the
    frame, discrete energies (K,) ``1/2 v^T M(qbar) v`` on each step, Newton iterations."""

    times: np.ndarray
    shapes: np.ndarray
    poses: np.ndarray
    energy: np.ndarray
    newton_iterations: int


def _jac_d1_wrt_q1(M, dM, ddM, delta, h):
    """d/d q1 of ``D1 L_d(q0, q1)`` (n x n)."""
    # D1_i = -(M delta)_i / h + 1/(4h) delta^T d_i M delta, with M = M(qbar), qbar' = 1/2
    term1 = -(M + 0.5 * np.einsum("jip,p->ij", dM, delta)) / h
    term2 = (0.5 * np.einsum("ipj,p->ij", dM, delta)
             + 0.125 * np.einsum("p,jipq,q->ij", delta, ddM, delta)) / h
    return term1 + term2


def simulate(
    model: str | Model,
    theta0: np.ndarray,
    thetadot0: np.ndarray,
    duration: float,
    steps: int,
    torque: Callable[[float], np.ndarray] | np.ndarray | None = None,
    params: LinkParams = PAPER,
    frame: str | None = None,
    tol: float = 1e-13,
    max_newton: int = 30,
    theta1: np.ndarray | None = None,
) -> Trajectory:
    """Integrate the forced shape dynamics and reconstruct the body motion.

    ``theta1``: the shape at ``t = h``; when given it replaces the discrete Legendre
    transform of ``thetadot0`` (the discrete trajectory is then fixed by ``(theta0, theta1)``).

    ``torque``: ``None`` (free motion), a function ``tau(t) -> (n,)`` sampled at ``t_k = k h``,
    or an array ``(steps, n)`` of torques at ``t_0 .. t_{steps-1}``.
    """
    m = get_model(model)
    fr = m.frame(frame)
    n = m.n_shape
    if steps < 2 or duration <= 0 or not np.isfinite(duration):
        raise ValueError(f"need steps >= 2 and a finite duration > 0, got {steps}, {duration}")
    h = duration / steps
    times = np.arange(steps + 1) * h
    if torque is None:
        taus = np.zeros((steps, n))
    elif callable(torque):
        taus = np.array([np.asarray(torque(t), dtype=float) for t in times[:-1]])
    else:
        taus = np.asarray(torque, dtype=float)
        if taus.shape != (steps, n):
            raise ValueError(f"torque array must have shape ({steps}, {n}), got {taus.shape}")
    q = np.zeros((steps + 1, n))
    q[0] = np.asarray(theta0, dtype=float)
    p0 = reduce(m, q[0], params).M @ np.asarray(thetadot0, dtype=float)
    total_newton = 0

    def solve(q0: np.ndarray, momentum: np.ndarray, forcing: np.ndarray) -> np.ndarray:
        """Solve ``D1 L_d(q0, q1) + momentum + forcing = 0`` for ``q1``."""
        nonlocal total_newton
        const = momentum + forcing
        q1 = q0 + h * np.linalg.solve(reduce(m, q0, params).M, const)
        scale = max(1.0, float(np.max(np.abs(const))))
        for _ in range(max_newton):
            r = reduce(m, 0.5 * (q0 + q1), params, order=2)
            d1, _ = discrete_lagrangian_derivatives(r.M, r.dM, q1 - q0, h)
            res = d1 + const
            total_newton += 1
            if np.max(np.abs(res)) <= tol * scale:
                return q1
            step = np.linalg.solve(_jac_d1_wrt_q1(r.M, r.dM, r.ddM, q1 - q0, h), res)
            q1 = q1 - step
            # rounding in (q1 - q0)/h limits the residual; a step at rounding level is done
            if np.max(np.abs(step)) <= tol * (1.0 + float(np.max(np.abs(q1)))):
                return q1
        raise RuntimeError(
            f"Newton did not converge at t = {k * h:.6g}: residual "
            f"{np.max(np.abs(res)):.3g}; reduce the step (more steps)"
        )

    # first step: -D1 L_d(q0, q1) - h tau_0 / 2 = p0 (discrete Legendre transform)
    k = 0
    q[1] = solve(q[0], p0, 0.5 * h * taus[0]) if theta1 is None else np.asarray(theta1, float)
    for k in range(1, steps):
        r = reduce(m, 0.5 * (q[k - 1] + q[k]), params, order=1)
        _, d2 = discrete_lagrangian_derivatives(r.M, r.dM, q[k] - q[k - 1], h)
        q[k + 1] = solve(q[k], d2, h * taus[k])
    mid = 0.5 * (q[1:] + q[:-1])
    vel = np.diff(q, axis=0) / h
    red = reduce(m, mid, params, fr)  # A in the chosen frame (M is the same in every frame)
    energy = 0.5 * np.einsum("ki,kij,kj->k", vel, red.M, vel)
    xi = fr.group.body_velocity(red.A, vel)
    steps_g = se2.exp(h * xi)
    poses = np.zeros((steps + 1, 3))
    for j in range(steps):
        poses[j + 1] = se2.compose(poses[j], steps_g[j])
    return Trajectory(times, q, poses, energy, total_newton)

"""Joint torques of a stroke, two ways, and the costs built on them.

Starting from rest the shape obeys the reduced Lagrangian ``1/2 thetadot^T M(theta) thetadot``
(docs/physics.md), so the torques are

    tau = d/dt(M thetadot) - 1/2 thetadot^T (dM/dtheta) thetadot
        = M thetaddot + Gamma(theta)[thetadot, thetadot],
    Gamma_i,jk = 1/2 (d_j M_ik + d_k M_ij - d_i M_jk)         (Christoffel, first kind)

``tau1`` is conjugate to ``theta1`` (for the flapper: both outer joints together), ``tau2``
to ``theta2``. Units: inertia x rad / time^2 with time in the units of the period.

(a) :func:`torques` evaluates this at the samples with spectral derivatives;
(b) :func:`discrete_torques` uses the midpoint discrete Lagrangian
    ``L_d(q0, q1) = (q1 - q0)^T M((q0 + q1)/2) (q1 - q0) / (2h)`` and the forced discrete
    Euler-Lagrange equations ``D2 L_d(q_{k-1}, q_k) + D1 L_d(q_k, q_{k+1}) + h tau_k = 0``.
    They agree with (a) at second order in ``h = T/N``.

Costs over one period: torque effort ``W = integral |tau|^2 dt`` and mechanical-energy cost
``E = integral thetadot^T M thetadot dt`` (twice the time-integrated kinetic energy).
"""

from __future__ import annotations

import numpy as np

from geoflap.geometry import continuous
from geoflap.geometry.reduction import Reduced, reduce
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model
from geoflap.validate import check_period


def christoffel(
    model: str | Model, theta: np.ndarray, params: LinkParams = PAPER
) -> np.ndarray:
    """Christoffel symbols of the second kind ``Gamma^i_jk`` of ``M``, shape (..., n, n, n)."""
    r = reduce(model, theta, params, order=1)
    return _christoffel(r.M, r.dM)


def _first_kind(dM: np.ndarray) -> np.ndarray:
    # dM[..., j, p, q] = d M_pq / d theta_j ; Gamma_i,jk = 1/2 (d_j M_ik + d_k M_ij - d_i M_jk)
    d_j_ik = np.einsum("...jik->...ijk", dM)
    d_k_ij = np.einsum("...kij->...ijk", dM)
    d_i_jk = dM
    return 0.5 * (d_j_ik + d_k_ij - d_i_jk)


def _christoffel(M: np.ndarray, dM: np.ndarray) -> np.ndarray:
    first = _first_kind(dM)
    return np.einsum("...il,...ljk->...ijk", np.linalg.inv(M), first)


def torques(
    model: str | Model,
    samples: np.ndarray,
    period: float | np.ndarray = 1.0,
    params: LinkParams = PAPER,
) -> np.ndarray:
    """(a) Continuous inverse dynamics ``tau = M thetaddot + Gamma[thetadot, thetadot]`` at the
    samples (..., N, n); ``period`` broadcasts over the leading axes. ``tau_i`` is conjugate to
    shape variable ``i`` (``P^T`` times the joint torques of a chain with ``q = P s + q0``)."""
    th = np.asarray(samples, dtype=float)
    return torques_from(reduce(model, th, params, order=1), th, period)


def torques_from(r: Reduced, samples: np.ndarray, period: float | np.ndarray) -> np.ndarray:
    """:func:`torques` from an already evaluated :class:`~geoflap.geometry.reduction.Reduced`
    (``order >= 1``) at the samples."""
    vel, acc = continuous.derivatives(samples, check_period(period))  # exact, Nyquist included
    return inverse_dynamics(r, vel, acc)


def inverse_dynamics(r: Reduced, vel: np.ndarray, acc: np.ndarray) -> np.ndarray:
    """``tau = M acc + (dM/dt) vel - 1/2 vel^T dM vel`` (..., P, 2) from an evaluated
    :class:`~geoflap.geometry.reduction.Reduced` (``order >= 1``) and the velocity and
    acceleration at the same points."""
    M, dM = r.M, r.dM
    if M.shape[-1] != 2:
        # any number of shape variables: the same three terms by einsum
        qform = np.einsum("...ipq,...p,...q->...i", dM, vel, vel)
        mdot_v = np.einsum("...jpq,...j,...q->...p", dM, vel, vel)
        return np.einsum("...pq,...q->...p", M, acc) + mdot_v - 0.5 * qform
    v0, v1 = vel[..., 0], vel[..., 1]
    # tau = M acc + (dM/dt) v - 1/2 (v^T d_i M v), dM/dt = v_j d_j M
    qform = (dM[..., :, 0, 0] * (v0 * v0)[..., None] + 2 * dM[..., :, 0, 1] * (v0 * v1)[..., None]
             + dM[..., :, 1, 1] * (v1 * v1)[..., None])  # (..., i): v^T d_i M v
    dMv = dM[..., 0, :, :] * v0[..., None, None] + dM[..., 1, :, :] * v1[..., None, None]
    mdot_v = dMv[..., :, 0] * v0[..., None] + dMv[..., :, 1] * v1[..., None]  # (d/dt M) v
    m_acc = M[..., :, 0] * acc[..., 0, None] + M[..., :, 1] * acc[..., 1, None]
    return m_acc + mdot_v - 0.5 * qform


def discrete_lagrangian_derivatives(
    M: np.ndarray, dM: np.ndarray, delta: np.ndarray, h: float | np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(D1 L_d, D2 L_d)``, the slot derivatives of the midpoint discrete Lagrangian
    ``L_d(q0, q1) = delta^T M(qbar) delta / (2h)``, ``delta = q1 - q0``, ``qbar = (q0 + q1)/2``:

        D1 L_d = -M delta / h + delta^T (d_i M) delta / (4h),
        D2 L_d =  M delta / h + delta^T (d_i M) delta / (4h),

    from ``M (..., n, n)`` and ``dM (..., n, n, n)`` (``dM[..., i, :, :] = d_i M``) at the
    midpoint, steps ``delta (..., 2)`` and time step ``h``. ``-D1 L_d`` and ``D2 L_d`` are the
    discrete Legendre transforms (momenta) at the start and end of the step.
    """
    quad = 0.25 * np.einsum("...p,...jpq,...q->...j", delta, dM, delta) / h
    mom = np.einsum("...ij,...j->...i", M, delta) / h
    return -mom + quad, mom + quad


def discrete_torques(
    model: str | Model,
    samples: np.ndarray,
    period: float | np.ndarray = 1.0,
    params: LinkParams = PAPER,
) -> np.ndarray:
    """(b) Torques of the forced discrete Euler-Lagrange equations at the samples (..., N, 2)."""
    th = np.asarray(samples, dtype=float)
    n = th.shape[-2]
    h = check_period(period)[..., None, None] / n
    nxt = np.roll(th, -1, axis=-2)
    r = reduce(model, 0.5 * (th + nxt), params, order=1)
    d1, d2 = discrete_lagrangian_derivatives(r.M, r.dM, nxt - th, h)  # for the step k -> k+1
    return -(np.roll(d2, 1, axis=-2) + d1) / h


def torque_effort(
    model: str | Model,
    samples: np.ndarray,
    period: float | np.ndarray = 1.0,
    params: LinkParams = PAPER,
    method: str = "continuous",
    rtol: float = continuous.RTOL,
) -> np.ndarray:
    """``W = integral_0^T |tau|^2 dt``, shape (...).

    ``method='continuous'``: of the interpolant, quadrature refined until its estimated error
    is below ``rtol`` relative (:func:`geoflap.geometry.continuous.adaptive_integrals`);
    ``'discrete'``: the discrete torques' trapezoidal sum at the samples.
    """
    th = np.asarray(samples, dtype=float)
    T = np.broadcast_to(check_period(period), th.shape[:-2])
    if method == "discrete":
        tau = discrete_torques(model, th, T, params)
        return T * np.mean(np.sum(tau**2, axis=-1), axis=-1)
    if method != "continuous":
        raise ValueError(f"method must be 'continuous' or 'discrete', got {method!r}")
    Tf = np.ascontiguousarray(T).reshape(-1)

    def integrand(fine, vel, acc, index: np.ndarray) -> np.ndarray:
        T = Tf[index, None, None]
        tau = inverse_dynamics(reduce(model, fine, params, order=1), vel / T, acc / T**2)
        return (np.sum(tau**2, axis=-1) * Tf[index, None])[..., None, :]

    res = continuous.adaptive_integrals(integrand, th.reshape(-1, *th.shape[-2:]), rtol)
    return res.values[:, 0].reshape(th.shape[:-2])


def energy_cost(
    model: str | Model,
    samples: np.ndarray,
    period: float | np.ndarray = 1.0,
    params: LinkParams = PAPER,
    rtol: float = continuous.RTOL,
) -> np.ndarray:
    """Mechanical-energy cost ``E = integral_0^T thetadot^T M thetadot dt`` of the
    interpolant, shape (...), to ``rtol`` relative (as :func:`torque_effort`)."""
    th = np.asarray(samples, dtype=float)
    T = np.broadcast_to(check_period(period), th.shape[:-2])
    Tf = np.ascontiguousarray(T).reshape(-1)

    def integrand(fine, vel, acc, index: np.ndarray) -> np.ndarray:
        return _energy_integrand(reduce(model, fine, params), vel, Tf[index])[..., None, :]

    res = continuous.adaptive_integrals(integrand, th.reshape(-1, *th.shape[-2:]), rtol)
    return res.values[:, 0].reshape(th.shape[:-2])


def _energy_integrand(r: Reduced, vel: np.ndarray, T: np.ndarray) -> np.ndarray:
    """``T thetadot^T M thetadot`` (..., P) from ``d theta/du`` (``u = t/T``)."""
    v = vel / T[..., None, None]
    M = r.M
    if M.shape[-1] != 2:
        return T[..., None] * np.einsum("...p,...pq,...q->...", v, M, v)
    vmv = M[..., 0, 0] * v[..., 0] ** 2 + 2 * M[..., 0, 1] * v[..., 0] * v[..., 1] \
        + M[..., 1, 1] * v[..., 1] ** 2
    return T[..., None] * vmv


def energy_cost_from(r: Reduced, samples: np.ndarray, period: float | np.ndarray) -> np.ndarray:
    """``E`` by the trapezoidal rule at the samples themselves, from an evaluated
    :class:`~geoflap.geometry.reduction.Reduced` (the interpolant's ``E`` only when the
    samples resolve the integrand; :func:`energy_cost` refines)."""
    T = check_period(period)
    return np.mean(_energy_integrand(r, continuous.derivatives(samples)[0], T), axis=-1)

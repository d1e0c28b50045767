"""Derivatives of the discretised stroke problem against central finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ellipse_samples

from geoflap.dynamics.displacement import net_displacement
from geoflap.dynamics.torque import discrete_torques
from geoflap.optimize import transcription as discrete

Q = ellipse_samples(0.4, 0.3, 0.6, 0.4, n=16, tilt=0.3)
EPS = 1e-6


def _fd(f, q):
    x = q.ravel()
    cols = [(np.asarray(f((x + EPS * e).reshape(-1, 2))) - np.asarray(
        f((x - EPS * e).reshape(-1, 2)))) / (2 * EPS) for e in np.eye(x.size)]
    return np.array(cols).T


def test_torque_residuals_and_jacobian():
    T = 1.3
    r = discrete.torque_residuals("flapper4", Q, T)
    tau = r.r.reshape(-1, 2) / np.sqrt(T / len(Q))
    np.testing.assert_allclose(tau, discrete_torques("flapper4", Q, T), rtol=1e-12, atol=1e-9)
    J = r.dense_jacobian()
    fd = _fd(lambda q: discrete.torque_residuals("flapper4", q, T).r, Q)
    assert np.abs(J - fd).max() < 1e-7 * np.abs(J).max()


def test_energy_gradient():
    E, grad, _ = discrete.energy_cost("flapper4", Q, 1.3)
    fd = _fd(lambda q: discrete.energy_cost("flapper4", q, 1.3)[0], Q)
    assert np.abs(grad - fd).max() < 1e-7 * np.abs(grad).max()


@pytest.mark.parametrize("model", ["flapper4", "chain3"])
def test_displacement_gradient_and_second_order_accuracy(model):
    D, grad = discrete.displacement(model, Q)
    fd = _fd(lambda q: discrete.displacement(model, q)[0], Q)
    assert np.abs(grad - fd).max() < 1e-6 * np.abs(grad).max()
    # the midpoint rule converges to the continuous D at second order
    fine = ellipse_samples(0.4, 0.3, 0.6, 0.4, n=256, tilt=0.3)
    exact = float(net_displacement(model, fine))
    errs = [abs(discrete.displacement(model, ellipse_samples(0.4, 0.3, 0.6, 0.4, n=n,
                                                             tilt=0.3))[0] - exact)
            for n in (32, 64, 128)]
    slopes = np.diff(np.log(errs)) / np.log(2)
    assert np.all(slopes < -1.8)


def test_displacement_hessian():
    _, _, H = discrete.displacement("flapper4", Q, hessian=True)
    fd = _fd(lambda q: discrete.displacement("flapper4", q)[1], Q)
    assert np.abs(H - fd).max() < 1e-7 * np.abs(H).max()
    np.testing.assert_allclose(H, H.T, atol=1e-14)


@pytest.mark.parametrize("model", ["flapper4", "chain3"])
@pytest.mark.parametrize("cost", ["torque", "energy"])
def test_exact_cost_hessian_matches_differences_of_the_gradient(model, cost):
    """The analytic Hessian (third derivatives of M for the torque effort) against central
    differences of the exact gradient; the value and gradient match the cost functions."""
    T = 1.3
    C, grad, hess = discrete.cost_hessian(model, Q, T, cost=cost)
    if cost == "torque":
        r = discrete.torque_residuals(model, Q, T)
        assert C == pytest.approx(float(r.r @ r.r), rel=1e-13)
        np.testing.assert_allclose(grad, 2 * r.dense_jacobian().T @ r.r, rtol=1e-12,
                                   atol=1e-12 * np.abs(grad).max())
    else:
        E, g, _ = discrete.energy_cost(model, Q, T)
        assert C == pytest.approx(E, rel=1e-13)
        np.testing.assert_allclose(grad, g, rtol=1e-12, atol=1e-12 * np.abs(g).max())
    fd = _fd(lambda q: discrete.cost_hessian(model, q, T, cost=cost)[1], Q)
    assert np.abs(hess - fd).max() < 1e-7 * np.abs(hess).max()
    np.testing.assert_array_equal(hess, hess.T)
    # the Gauss-Newton part alone is not the Hessian: the second-order term matters here
    if cost == "torque":
        J = discrete.torque_residuals(model, Q, T).dense_jacobian()
        assert np.abs(hess - 2 * J.T @ J).max() > 1e-3 * np.abs(hess).max()


def test_cost_hessian_rejects_an_unknown_cost():
    with pytest.raises(ValueError, match="cost must be 'torque' or 'energy', got 'work'"):
        discrete.cost_hessian("flapper4", Q, 1.0, cost="work")


def test_holonomy_hessian_matches_second_differences_of_D():
    """SE(2) frames: the Hessian of the holonomy D (central differences of its exact gradient)
    against second differences of D itself along random directions."""
    D, _, hess = discrete.displacement("chain3", Q, hessian=True)
    np.testing.assert_allclose(hess, hess.T, atol=0)
    rng = np.random.default_rng(5)
    eps = 1e-4
    for _ in range(4):
        u = rng.normal(size=Q.shape)
        u /= np.linalg.norm(u)
        second = (discrete.displacement("chain3", Q + eps * u)[0] - 2 * D
                  + discrete.displacement("chain3", Q - eps * u)[0]) / eps**2
        assert u.ravel() @ hess @ u.ravel() == pytest.approx(second, rel=1e-4, abs=1e-7)


@pytest.mark.parametrize("model", ["flapper4", "chain3"])
@pytest.mark.parametrize("cost", ["torque", "energy"])
def test_cost_and_displacement_are_the_derivative_evaluations_values(model, cost):
    """The optimiser's cheap trial evaluation gives the numbers of the full ones (the
    torque effort through the torques of :mod:`geoflap.dynamics.torque`, independently)."""
    T = 0.7
    C, D = discrete.cost_and_displacement(model, Q, T, cost=cost)
    C_full = discrete.cost_hessian(model, Q, T, cost=cost)[0]
    assert C == pytest.approx(C_full, rel=1e-12)
    assert D == pytest.approx(discrete.displacement(model, Q)[0], rel=1e-12, abs=1e-15)
    if cost == "torque":
        tau = discrete_torques(model, Q, T)
        assert C == pytest.approx(T / len(Q) * float(np.sum(tau**2)), rel=1e-10)

"""Every integral of a stroke is its trigonometric interpolant's (geoflap.geometry.continuous)."""

from __future__ import annotations

import numpy as np
import pytest

from geoflap.dynamics.efficiency import evaluate, net_rotation
from geoflap.dynamics.torque import energy_cost, torque_effort, torques
from geoflap.geometry import continuous, fourier

KEYS = ("D", "W", "E", "delta", "energy_per_distance")


def fourier_stroke(n: int, seed: int, size: float = 0.9, decay: float = 0.55) -> np.ndarray:
    """N samples of a random loop with every harmonic up to (and including) the Nyquist one,
    amplitudes decaying like ``decay^m``: the interpolant carries them all."""
    rng = np.random.default_rng(seed)
    k = n // 2
    m = np.arange(1, k + 1)
    amp = size * decay ** (m - 1)
    a = rng.normal(size=(k, 2)) * amp[:, None]
    b = rng.normal(size=(k, 2)) * amp[:, None]
    a[0] = [size, 0.0]
    b[0] = [0.0, 0.8 * size]
    t = np.arange(n) / n
    ph = 2 * np.pi * np.outer(t, m)
    return rng.uniform(-0.3, 0.3, 2) + np.cos(ph) @ a + np.sin(ph) @ b


@pytest.mark.parametrize("n", [16, 32, 48, 17, 33])
def test_evaluate_of_nodes_equals_the_16x_upsampled_stroke(n):
    """The check of issue 12: same interpolant, same numbers (to 1e-9), any N, Nyquist included."""
    for seed in range(3):
        nodes = fourier_stroke(n, seed)
        fine = continuous.upsample(nodes, 16 * n)
        np.testing.assert_allclose(fine[::16], nodes, atol=1e-13)  # same curve
        a, b = evaluate("flapper4", nodes, 1.3), evaluate("flapper4", fine, 1.3)
        assert bool(a.resolved) and bool(b.resolved)
        for key in KEYS:
            assert float(getattr(a, key)) == pytest.approx(float(getattr(b, key)), rel=1e-9), key


@pytest.mark.parametrize("n", [16, 33])
def test_chain3_evaluate_of_nodes_equals_the_upsampled_stroke(n):
    """The SE(2) path (holonomy for D, the general torque formula) follows the same curve."""
    nodes = fourier_stroke(n, 5, size=0.7)
    fine = continuous.upsample(nodes, 16 * n)
    a, b = evaluate("chain3", nodes), evaluate("chain3", fine)
    for key in (*KEYS, "net_rotation"):
        assert float(getattr(a, key)) == pytest.approx(float(getattr(b, key)), rel=1e-9), key


def test_node_averages_alias_and_the_refinement_removes_it():
    """A 16-node stroke with a strong Nyquist mode: the trapezoidal sum at the nodes is wrong
    by far more than 1e-9 (the issue's aliasing); evaluate refines and says how far."""
    nodes = fourier_stroke(16, 1, decay=0.8)
    e = evaluate("flapper4", nodes)
    assert int(e.points) >= 64
    naive = torque_effort("flapper4", nodes, method="discrete")
    assert abs(naive / float(e.W) - 1) > 1e-3
    # a brute-force trapezoidal sum on 256x the nodes, without any error estimate
    fine = continuous.upsample(nodes, 4096)
    tau = torques("flapper4", fine)
    assert float(e.W) == pytest.approx(np.mean(np.sum(tau**2, axis=-1)), rel=1e-10)
    assert float(torque_effort("flapper4", nodes)) == pytest.approx(float(e.W), rel=1e-10)
    assert float(energy_cost("flapper4", nodes)) == pytest.approx(float(e.E), rel=1e-10)


def test_quadrature_error_is_exponential_and_the_estimate_bounds_it():
    """Trapezoidal error against P for an analytic integrand, and the tail estimate above it."""
    nodes = fourier_stroke(32, 2, decay=0.5)
    exact = float(torque_effort("flapper4", continuous.upsample(nodes, 2048), rtol=1e-13))
    for p in (32, 64, 128):
        fine = continuous.upsample(nodes, p)
        g = np.sum(torques("flapper4", fine) ** 2, axis=-1)
        err = abs(g.mean() - exact)
        assert err <= continuous.quadrature_error(g) + 1e-12 * exact


def test_derivatives_are_the_interpolants_including_the_nyquist_cosine():
    """For even N the Nyquist mode is c cos(pi N t): zero slope, curvature -(pi N)^2 c (-1)^k
    at the samples; upsampled samples and their derivatives are the same function's."""
    n = 12
    k = np.arange(n)
    c = 0.3
    samples = np.stack([np.cos(2 * np.pi * k / n) + c * (-1.0) ** k, np.sin(2 * np.pi * k / n)], -1)
    vel, acc = continuous.derivatives(samples, period=2.0)
    np.testing.assert_allclose(vel[:, 0], -np.pi * np.sin(2 * np.pi * k / n), atol=1e-12)
    expect = -(np.pi**2) * np.cos(2 * np.pi * k / n) - (np.pi * n / 2) ** 2 * c * (-1.0) ** k
    np.testing.assert_allclose(acc[:, 0], expect, atol=1e-10)
    t = np.arange(5 * n) / (5 * n)
    values, deriv = fourier.interpolate(samples, t, derivative=True)
    th, d1, d2 = continuous.upsample_with_derivatives(samples, 5 * n)
    np.testing.assert_allclose(th, values, atol=1e-13)
    np.testing.assert_allclose(d1, deriv, atol=1e-11)
    # the second derivative by central differences of the first
    h = 1e-5
    _, dp = fourier.interpolate(samples, t + h, derivative=True)
    _, dm = fourier.interpolate(samples, t - h, derivative=True)
    np.testing.assert_allclose(d2, (dp - dm) / (2 * h), atol=1e-5)
    # and at the samples themselves (points = N) the same derivatives as derivatives()
    _, v0, a0 = continuous.upsample_with_derivatives(samples, n)
    np.testing.assert_allclose(v0 / 2.0, vel)
    np.testing.assert_allclose(a0 / 4.0, acc)


def test_interpolation_matrix_is_the_upsampling():
    nodes = fourier_stroke(9, 3)
    L = continuous.interpolation_matrix(9, 36)
    np.testing.assert_allclose(L @ nodes, continuous.upsample(nodes, 36), atol=1e-13)
    np.testing.assert_allclose(L.sum(axis=1), 1.0, atol=1e-13)  # constants are kept


def test_resolved_strokes_are_not_refined():
    """The benchmark's smooth 256-sample ellipses are resolved on their own samples."""
    t = 2 * np.pi * np.arange(256) / 256
    s = np.stack([0.3 + 0.6 * np.cos(t), -0.2 + 0.5 * np.sin(t)], -1)
    e = evaluate("flapper4", s)
    assert int(e.points) == 256 and bool(e.resolved)


def test_net_rotation_is_the_interpolants():
    nodes = fourier_stroke(16, 4, size=0.7)
    fine = continuous.upsample(nodes, 256)
    assert float(net_rotation("chain3", nodes)) == pytest.approx(
        float(net_rotation("chain3", fine)), rel=1e-9)


def test_rtol_is_checked():
    with pytest.raises(ValueError, match="rtol must be a number in"):
        evaluate("flapper4", fourier_stroke(16, 0), rtol=0.0)

"""Torques, effort, efficiency and forward simulation of strokes."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ellipse_samples

from geoflap.dynamics.displacement import net_displacement
from geoflap.dynamics.efficiency import evaluate
from geoflap.dynamics.simulation import simulate
from geoflap.dynamics.torque import (
    christoffel,
    discrete_torques,
    energy_cost,
    torque_effort,
    torques,
)
from geoflap.geometry import fourier
from geoflap.model.params import LinkParams

STROKE = ellipse_samples(0.4, 0.3, 0.9, 0.6, n=256, tilt=0.3)


@pytest.mark.parametrize("model", ["flapper4", "chain3"])
def test_discrete_torques_converge_at_second_order(model):
    errors = []
    sizes = (32, 64, 128, 256)
    for n in sizes:
        s = ellipse_samples(0.4, 0.3, 0.9, 0.6, n=n, tilt=0.3)
        errors.append(np.abs(discrete_torques(model, s, 1.3) - torques(model, s, 1.3)).max())
    slope = np.polyfit(np.log(sizes), np.log(errors), 1)[0]
    assert -2.1 < slope < -1.9


def test_christoffel_reproduces_the_geodesic_form():
    """``tau = M (thetaddot + Gamma^i_jk thetadot^j thetadot^k)`` with the second kind."""
    from geoflap.geometry.reduction import reduce

    vel = fourier.spectral_derivative(STROKE) / 2.0
    acc = fourier.spectral_derivative(fourier.spectral_derivative(STROKE)) / 4.0
    gamma = christoffel("flapper4", STROKE)
    M = reduce("flapper4", STROKE).M
    tau = np.einsum("nij,nj->ni", M, acc + np.einsum("nijk,nj,nk->ni", gamma, vel, vel))
    np.testing.assert_allclose(tau, torques("flapper4", STROKE, 2.0), rtol=1e-11, atol=1e-9)


def test_effort_scales_with_period_and_distance_does_not():
    W1 = torque_effort("flapper4", STROKE, 1.0)
    for T in (0.5, 2.0, 3.7):
        assert torque_effort("flapper4", STROKE, T) == pytest.approx(W1 / T**3, rel=1e-12)
        assert energy_cost("flapper4", STROKE, T) == pytest.approx(
            energy_cost("flapper4", STROKE, 1.0) / T, rel=1e-12)
        e = evaluate("flapper4", STROKE, T)
        assert e.D == pytest.approx(net_displacement("flapper4", STROKE), rel=1e-14)


@pytest.mark.parametrize("model", ["flapper4", "chain3"])
def test_evaluate_agrees_with_the_separate_cost_functions(model):
    """evaluate() has a scalar fast path for abelian frames; it must equal the general
    route (torques from the reduced metric, energy, line integral)."""
    T = 1.7
    e = evaluate(model, STROKE, T)
    assert float(e.W) == pytest.approx(float(torque_effort(model, STROKE, T)), rel=1e-12)
    assert float(e.E) == pytest.approx(float(energy_cost(model, STROKE, T)), rel=1e-12)
    # chain3's D is a holonomy: evaluate doubles the Magnus steps until it settles (1e-10)
    assert float(e.D) == pytest.approx(float(net_displacement(model, STROKE)),
                                       rel=1e-12 if model == "flapper4" else 1e-10)


def test_reversal_keeps_effort_and_flips_distance():
    rev = np.roll(STROKE[::-1], 1, axis=0)
    a, b = evaluate("flapper4", STROKE), evaluate("flapper4", rev)
    assert b.W == pytest.approx(a.W, rel=1e-12)
    assert b.D == pytest.approx(-a.D, rel=1e-12)
    assert b.delta == pytest.approx(a.delta, rel=1e-12)


def test_effort_grows_with_density_and_mass_scaling():
    """All inertia doubles when both densities double, so torques and W scale by 2 and 4."""
    p1, p2 = LinkParams(), LinkParams(rho_s=2.0, rho_f=2.0)
    assert torque_effort("flapper4", STROKE, 1.0, p2) == pytest.approx(
        4 * torque_effort("flapper4", STROKE, 1.0, p1), rel=1e-12)
    assert evaluate("flapper4", STROKE, params=p2).D == pytest.approx(
        evaluate("flapper4", STROKE, params=p1).D, rel=1e-12)


def test_batch_equals_one_at_a_time():
    rng = np.random.default_rng(4)
    batch = np.stack([ellipse_samples(*rng.uniform(-0.6, 0.6, 2), *rng.uniform(0.2, 0.8, 2),
                                      n=64, tilt=rng.uniform(0, 3)) for _ in range(6)])
    periods = rng.uniform(0.5, 2.0, 6)
    together = evaluate("flapper4", batch, periods)
    for i in range(6):
        one = evaluate("flapper4", batch[i], periods[i])
        for key in ("D", "W", "E", "delta", "net_rotation"):
            assert getattr(together, key)[i] == pytest.approx(getattr(one, key), rel=1e-12,
                                                              abs=1e-15)


def test_degenerate_and_inadmissible_strokes_are_flagged():
    t = np.arange(64) / 64
    reciprocal = np.stack([0.5 * np.sin(2 * np.pi * t), 0.2 * np.sin(2 * np.pi * t)], -1)
    e = evaluate("flapper4", reciprocal)
    assert bool(e.degenerate) and np.isinf(e.delta)
    big = ellipse_samples(1.0, 1.0, 1.5, 1.5, n=64)
    e = evaluate("flapper4", big)
    assert not bool(e.admissible)
    # the farthest point is (1 + 1.5/sqrt2)*2 - pi past the edge, over sqrt 2
    assert float(e.max_violation) == pytest.approx((2 + 1.5 * np.sqrt(2) - np.pi) / np.sqrt(2),
                                                   rel=1e-2)


def test_flapper_net_rotation_is_zero_and_chain3_rotates():
    assert abs(float(evaluate("flapper4", STROKE).net_rotation)) < 1e-14
    assert abs(float(evaluate("chain3", STROKE).net_rotation)) > 1e-3


def test_forward_simulation_reproduces_the_prescribed_stroke():
    n = 200
    s = ellipse_samples(0.4, 0.3, 0.9, 0.6, n=n)
    # discrete torques drive the discrete trajectory exactly
    tr = simulate("flapper4", s[0], [0, 0], 1.0, n, torque=discrete_torques("flapper4", s),
                  theta1=s[1])
    assert np.abs(tr.shapes[:-1] - s).max() < 1e-9
    assert np.abs(tr.shapes[-1] - s[0]).max() < 1e-9
    # its reconstructed motion approaches D at second order
    d = net_displacement("flapper4", s)
    assert tr.poses[-1, 1] == pytest.approx(d, rel=2e-2)
    # continuous torques from the true initial velocity: second-order convergence
    errs = []
    for n in (100, 200, 400):
        s = ellipse_samples(0.4, 0.3, 0.9, 0.6, n=n)
        tr = simulate("flapper4", s[0], fourier.spectral_derivative(s)[0], 1.0, n,
                      torque=torques("flapper4", s))
        errs.append(np.abs(tr.shapes[:-1] - s).max())
    slopes = np.diff(np.log(errs)) / np.log(2)
    assert np.all((slopes < -1.8) & (slopes > -2.3))


@pytest.mark.slow
def test_free_motion_energy_does_not_drift():
    tr = simulate("flapper4", [0.3, 0.2], [3.0, -2.0], 100.0, 10_000)
    e = tr.energy
    assert np.ptp(e) / e.mean() < 1e-3
    first, last = e[:1000].mean(), e[-1000:].mean()
    assert abs(last - first) / e.mean() < 1e-4


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: torque_effort("flapper4", STROKE, -1.0), "period must be finite and > 0"),
        (lambda: torque_effort("flapper4", STROKE, 1.0, method="euler"), "'euler'"),
        (lambda: simulate("flapper4", [0, 0], [0, 0], 1.0, 10, torque=np.zeros((3, 2))),
         r"shape \(10, 2\)"),
    ],
)
def test_bad_input_is_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_blocked_and_threaded_batches_equal_one_block():
    """Large batches are split into cache-sized blocks, optionally on threads."""
    import geoflap.dynamics.efficiency as ef

    rng = np.random.default_rng(2)
    n = 40
    batch = np.stack([ellipse_samples(*rng.uniform(-0.5, 0.5, 2), *rng.uniform(0.2, 0.6, 2),
                                      n=n) for _ in range(7)])
    whole = evaluate("flapper4", batch, 1.3)
    old = ef.BLOCK_SAMPLES
    try:
        ef.BLOCK_SAMPLES = 2 * n  # blocks of two strokes
        for workers in (1, 3):
            parts = evaluate("flapper4", batch, 1.3, workers=workers)
            for key in ("D", "W", "E", "delta", "admissible"):
                np.testing.assert_array_equal(getattr(parts, key), getattr(whole, key))
    finally:
        ef.BLOCK_SAMPLES = old
    with pytest.raises(ValueError, match="workers must be an integer >= 1, got 0"):
        evaluate("flapper4", batch, workers=0)

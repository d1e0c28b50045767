"""Fastest timing of a loop under torque and power limits (geoflap.analysis.time_optimal)."""

import dataclasses
import math

import numpy as np
import pytest

from geoflap.analysis.time_optimal import (
    check_limits,
    fastest_timing,
    loop_coefficients,
    max_speed,
)
from geoflap.dynamics.torque import torques
from geoflap.geometry import continuous
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER
from geoflap.stroke import Stroke

MODEL = "flapper4"


@pytest.fixture(scope="module")
def loop() -> Stroke:
    """An off-centre tilted ellipse inside the diamond (two harmonics, so not symmetric)."""
    return Stroke.from_fourier([0.2, -0.1], [[1.0, 0.3], [0.1, 0.0]], [[-0.2, 0.8], [0.0, 0.1]],
                               n=32)


@pytest.fixture(scope="module")
def unit(loop):
    return fastest_timing(MODEL, loop, 1.0)


def test_faster_than_the_loops_own_timing(loop, unit):
    # the loop's own timing (sdot constant) is one feasible timing; its shortest period
    # from the T^-2 scaling of its peak torque, computed independently here
    fine = continuous.upsample(loop.samples, 1024)
    peak = np.abs(torques(MODEL, fine, 1.0)).max()
    assert unit.T_uniform == pytest.approx(math.sqrt(peak), rel=1e-3)
    assert unit.T < unit.T_uniform
    assert unit.T < 0.95 * unit.T_uniform  # a real gain, not the constant timing again


def test_torque_limit_holds_on_the_returned_stroke(unit):
    # geoflap's own torques on the interpolant of the stroke resampled uniformly in time
    check = check_limits(MODEL, unit.stroke, 1.0, points=8 * unit.stroke.n)
    assert check.excess <= 1e-3  # stated tolerance: between the collocation points
    assert check.excess >= -2e-3  # and the limit is reached: the timing is tight
    assert unit.active_torque.any()


def test_tau_max_scaling_law_exact(loop, unit):
    lam2 = 4.0
    fast = fastest_timing(MODEL, loop, lam2)
    assert fast.T == pytest.approx(unit.T / 2, rel=1e-9)
    assert fast.U == pytest.approx(2 * unit.U, rel=1e-9)
    assert fast.D == unit.D
    # the same loop timing (two solves agree to the solver's accuracy) ...
    np.testing.assert_allclose(fast.stroke.samples, unit.stroke.samples, atol=1e-7)
    # ... and the physics behind the law, with geoflap's own torques: the same samples at
    # half the period have exactly four times the torques
    a = check_limits(MODEL, fast.stroke.with_period(2 * fast.T), 1.0)
    b = check_limits(MODEL, fast.stroke, lam2)
    np.testing.assert_allclose(b.max_tau, lam2 * a.max_tau, rtol=1e-9)
    assert a.excess == pytest.approx(b.excess, abs=1e-9)


def test_density_scaling_is_the_torque_law(loop, unit):
    # M scales with the common density: the same as dividing tau_max by it. The program is
    # solved afresh here (no shared normalisation), so this checks the solver to its accuracy.
    heavy = dataclasses.replace(PAPER, rho_s=3.0, rho_f=3.0)
    res = fastest_timing(MODEL, loop, 1.0, heavy)
    assert res.T == pytest.approx(math.sqrt(3.0) * unit.T, rel=1e-6)
    assert res.D == pytest.approx(unit.D, rel=1e-9)  # D does not depend on the density


def test_reversed_loop_same_period_opposite_D(loop, unit):
    rev = fastest_timing(MODEL, loop.reversed(), 1.0)
    assert rev.T == pytest.approx(unit.T, rel=1e-6)
    assert rev.D == pytest.approx(-unit.D, rel=1e-9)


def test_converges_from_above_with_harmonics(loop):
    Ts = [fastest_timing(MODEL, loop, 1.0, harmonics=k, points=256).T for k in (4, 8, 16, 32)]
    assert all(b <= a * (1 + 1e-7) for a, b in zip(Ts, Ts[1:], strict=False))


@pytest.mark.slow
def test_power_form_agrees_with_torque_form(loop, unit):
    # a power limit far above what the torque-limited optimum uses: the sdot^3 program
    # must find the same period as the linear one (two discretisations of one problem)
    loose = fastest_timing(MODEL, loop, 1.0, power_max=1e3)
    assert loose.T == pytest.approx(unit.T, rel=5e-3)


@pytest.mark.slow
def test_power_limit_scaling_and_check(loop):
    base = fastest_timing(MODEL, loop, 1.0, power_max=0.05)
    assert base.active_power.any()
    lam = 1.7
    scaled = fastest_timing(MODEL, loop, lam**2, power_max=0.05 * lam**3)
    assert scaled.U == pytest.approx(lam * base.U, rel=1e-9)
    check = check_limits(MODEL, base.stroke, 1.0, 0.05)
    assert check.excess <= 5e-3
    assert check.max_power == pytest.approx(0.05, rel=5e-3)
    # a tighter power limit can only slow the stroke down ...
    assert base.T > fastest_timing(MODEL, loop, 1.0).T
    # ... but never below the constant-kinetic-energy timing b = c/m, which needs zero power:
    # its fastest run under the torque limit alone, computed here independently
    c = loop_coefficients(MODEL, loop.samples, 4096)
    g = c.cb / c.m[:, None] - c.ca * (c.dm / (2 * c.m**2))[:, None]  # tau / c along b = c/m
    T_ke = np.mean(np.sqrt(c.m * np.abs(g).max()))
    assert base.T < T_ke
    fine = continuous.upsample(loop.samples, 4096)
    vel = continuous.derivatives(fine)[0]
    np.testing.assert_allclose(c.m, np.einsum("pi,pij,pj->p", vel, reduce(MODEL, fine).M, vel),
                               rtol=1e-10)


def test_power_alone_is_rejected(loop):
    with pytest.raises(ValueError, match="power limit alone"):
        fastest_timing(MODEL, loop, None, power_max=1.0)
    with pytest.raises(ValueError, match="tau_max must be"):
        fastest_timing(MODEL, loop, -1.0)


@pytest.mark.slow
def test_max_speed_beats_its_start_and_scales():
    res = max_speed(MODEL, 1.0, starts=1, maxiter=15)
    assert res.U > 0
    assert res.U >= res.starts_U.max() * (1 - 5e-3)  # re-timed on the fine grid
    check = check_limits(MODEL, res.timing.stroke, 1.0)
    assert check.excess <= 2e-3
    assert res.timing.stroke.is_admissible(tol=1e-6)

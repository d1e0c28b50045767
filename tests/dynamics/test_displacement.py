"""Net motion: line integral, Stokes area integral and SE(2) holonomy must agree."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ellipse_samples, figure_eight
from scipy import integrate

from geoflap.dynamics.displacement import (
    displacement_area,
    displacement_line,
    displacement_polygon,
    holonomy,
    net_displacement,
)
from geoflap.geometry import se2
from geoflap.geometry.local_connection import (
    connection,
    curvature,
    exterior_derivative,
    total_curvature,
)
from geoflap.model.params import LinkParams

STROKES = [
    ellipse_samples(0.4, 0.3, 0.6, 0.4),
    ellipse_samples(-0.9, 1.2, 0.5, 0.3, tilt=0.7),
    ellipse_samples(1.5, -0.5, 0.8, -0.4, tilt=-0.3),  # clockwise
    figure_eight(),  # self-crossing: lobes of winding +1 and -1
]
PARAMS = [LinkParams(), LinkParams(b_over_a=0.3, c=0.2, rho_s=2.0, rho_f=0.5)]


@pytest.mark.parametrize("params", PARAMS)
@pytest.mark.parametrize("k", range(len(STROKES)))
def test_three_routes_agree_flapper(k, params):
    s = STROKES[k]
    line = displacement_line("flapper4", s, params)[0]
    area = displacement_area("flapper4", s, params)[0]
    hol = holonomy("flapper4", s, params)
    assert abs(line) > 1e-3
    assert area == pytest.approx(line, rel=1e-9)
    assert hol.g[1] == pytest.approx(line, rel=1e-9)
    assert hol.points["middle_joint"][1] == pytest.approx(line, rel=1e-9)


@pytest.mark.parametrize("k", range(len(STROKES)))
def test_paper_frame_matches_abelian_reduction(k):
    """In the paper's frame (inner link B3) the net rotation is zero and the middle joint
    moves by D along the symmetry axis, which is (sin a0, cos a0) in the initial B3 frame."""
    s = STROKES[k]
    d = net_displacement("flapper4", s)
    hol = holonomy("flapper4", s, frame="link3")
    assert abs(hol.g[2]) < 1e-12
    a0 = s[0, 1] / 2
    expected = d * np.array([np.sin(a0), np.cos(a0)])
    np.testing.assert_allclose(hol.points["middle_joint"], expected, rtol=1e-9, atol=1e-12)
    se2_mid = holonomy("flapper4", s, frame="middle-se2")
    np.testing.assert_allclose(se2_mid.g, [0.0, d, 0.0], atol=1e-12 * max(1, abs(d)))


def test_area_integral_matches_direct_quadrature():
    """A square's displacement by Green's theorem equals a 2-D quadrature of F over it."""
    lo, hi = np.array([0.2, -0.4]), np.array([1.1, 0.6])
    square = np.array([lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]])

    def f(t2, t1):
        return curvature("flapper4", np.array([t1, t2]))[0]

    direct, _ = integrate.dblquad(f, lo[0], hi[0], lo[1], hi[1], epsabs=1e-12, epsrel=1e-12)
    got = displacement_polygon("flapper4", square)[0]
    assert got == pytest.approx(direct, rel=1e-10)
    assert displacement_polygon("flapper4", square[::-1])[0] == pytest.approx(-direct, rel=1e-12)
    twice = np.vstack([square, square])  # the same loop traversed twice: winding number 2
    assert displacement_polygon("flapper4", twice)[0] == pytest.approx(2 * direct, rel=1e-12)


def test_polygon_of_samples_converges_to_smooth_loop():
    """The inscribed polygon's D approaches the smooth loop's D at second order."""
    errors = []
    exact = displacement_line("flapper4", ellipse_samples(0.4, 0.3, 0.6, 0.4, n=256))[0]
    for n in (16, 32, 64):
        poly = ellipse_samples(0.4, 0.3, 0.6, 0.4, n=n)
        errors.append(abs(displacement_polygon("flapper4", poly)[0] - exact))
    slopes = np.diff(np.log(errors)) / np.log(2)
    assert np.all(slopes < -1.9)


def test_reversal_and_retiming():
    s = STROKES[1]
    d = displacement_line("flapper4", s)[0]
    assert displacement_line("flapper4", s[::-1])[0] == pytest.approx(-d, rel=1e-12)
    # re-time the loop: t -> t + 0.15 sin(2 pi t) / (2 pi), a smooth monotone map
    t = np.arange(256) / 256
    tau = t + 0.15 * np.sin(2 * np.pi * t) / (2 * np.pi)
    c, r, tilt = np.array([-0.9, 1.2]), np.array([0.5, 0.3]), 0.7
    rot = np.array([[np.cos(tilt), -np.sin(tilt)], [np.sin(tilt), np.cos(tilt)]])
    local = np.stack([r[0] * np.cos(2 * np.pi * tau), r[1] * np.sin(2 * np.pi * tau)], -1)
    retimed = c + local @ rot.T
    assert displacement_line("flapper4", retimed)[0] == pytest.approx(d, rel=1e-9)
    assert holonomy("chain3", retimed).g == pytest.approx(holonomy("chain3", s).g, rel=1e-8)


@pytest.mark.parametrize("model", ["flapper4", "chain3"])
def test_reciprocal_strokes_do_not_move(model):
    """A path retraced backwards (here a curved arc) gives no net motion at all."""
    t = np.arange(256) / 256
    s = np.sin(2 * np.pi * t)
    arc = np.stack([0.3 + 0.7 * s, -0.2 + 0.4 * s**2 + 0.3 * s], axis=-1)
    assert np.all(np.abs(displacement_line(model, arc)) < 1e-13)
    assert np.all(np.abs(displacement_area(model, arc)) < 1e-13)
    g = holonomy(model, arc).g
    assert np.all(np.abs(g) < 1e-12)


def test_flapper_connection_is_even_and_centred_loops_do_not_move():
    rng = np.random.default_rng(1)
    th = rng.uniform(-1.5, 1.5, size=(50, 2))
    np.testing.assert_allclose(connection("flapper4", -th), connection("flapper4", th),
                               rtol=1e-13, atol=1e-15)
    # a loop symmetric about the origin: theta(t + T/2) = -theta(t)
    centred = ellipse_samples(0.0, 0.0, 1.1, 0.6, tilt=0.4)
    d_ref = abs(displacement_line("flapper4", ellipse_samples(0.5, 0.5, 1.1, 0.6))[0])
    assert abs(displacement_line("flapper4", centred)[0]) < 1e-13 * d_ref + 1e-15


def test_batched_equals_one_at_a_time():
    batch = np.stack([STROKES[0], STROKES[1], STROKES[2]])
    together = displacement_line("flapper4", batch)
    one = np.array([displacement_line("flapper4", s) for s in batch])
    np.testing.assert_allclose(together, one, rtol=1e-14)
    together = holonomy("chain3", batch).g
    one = np.array([holonomy("chain3", s).g for s in batch])
    np.testing.assert_allclose(together, one, rtol=1e-12, atol=1e-15)


def test_chain3_area_rule_error_orders():
    """chain3 is non-abelian: the area rule with dA alone errs at O(eps^2) (as large as the
    motion), with the Lie bracket (DA) at O(eps^3). Measured against the holonomy's log."""
    sizes = np.array([0.2, 0.1, 0.05, 0.025])
    err_da, err_bracket = [], []
    for eps in sizes:
        s = ellipse_samples(0.5, -0.3, eps, 0.7 * eps, n=64)
        z = se2.log(holonomy("chain3", s, steps=1024).g)
        err_bracket.append(np.linalg.norm(displacement_area("chain3", s) - z))
        err_da.append(np.linalg.norm(displacement_area("chain3", s, bracket=False) - z))
    slope_da = np.polyfit(np.log(sizes), np.log(err_da), 1)[0]
    slope_bracket = np.polyfit(np.log(sizes), np.log(err_bracket), 1)[0]
    assert 1.8 < slope_da < 2.2
    assert 2.8 < slope_bracket < 3.4


def test_magnus_integrator_is_fourth_order():
    s = ellipse_samples(0.5, -0.3, 0.8, 0.6, n=128)
    ref = holonomy("chain3", s, steps=4096).g
    errs = [np.linalg.norm(holonomy("chain3", s, steps=k).g - ref) for k in (16, 32, 64)]
    slopes = np.diff(np.log(errs)) / np.log(2)
    assert np.all(slopes < -3.8)


def test_holonomy_against_solve_ivp_on_reconstruction():
    """The Magnus integrator against an adaptive RK on g' = g xi in matrix form."""
    s = ellipse_samples(0.5, -0.3, 0.8, 0.6, n=128)
    from geoflap.geometry import fourier

    def rhs(t, y):
        g = y.reshape(3, 3)
        pos, vel = fourier.interpolate(s, np.array([t]), derivative=True)
        xi = -(connection("chain3", pos)[0] @ vel[0])
        X = np.array([[0, -xi[2], xi[0]], [xi[2], 0, xi[1]], [0, 0, 0]])
        return (g @ X).ravel()

    sol = integrate.solve_ivp(rhs, (0, 1), np.eye(3).ravel(), rtol=1e-12, atol=1e-13)
    g = sol.y[:, -1].reshape(3, 3)
    expected = np.array([g[0, 2], g[1, 2], np.arctan2(g[1, 0], g[0, 0])])
    np.testing.assert_allclose(holonomy("chain3", s).g, expected, rtol=1e-9, atol=1e-11)


def test_total_curvature_abelian_equals_exterior_derivative():
    th = np.array([[0.3, 0.4], [-1.0, 0.8]])
    np.testing.assert_array_equal(total_curvature("flapper4", th),
                                  exterior_derivative("flapper4", th))


@pytest.mark.parametrize(
    "samples, match",
    [
        (np.full((4, 2), 0.1), "at least 8"),
        (np.linspace([0, 0], [1, 1], 20), "not a closed loop"),
        (np.where(np.arange(20)[:, None] == 3, np.nan, ellipse_samples(0, 0, 1, 1, n=20)),
         "must be finite"),
        (np.zeros((20, 3)), "last axis of length 2"),
    ],
)
def test_bad_samples_are_named(samples, match):
    with pytest.raises(ValueError, match=match):
        displacement_line("flapper4", samples)


def test_bad_model_and_frame_are_named():
    s = STROKES[0]
    with pytest.raises(ValueError, match="unknown model 'fish'"):
        displacement_line("fish", s)
    with pytest.raises(ValueError, match="unknown frame 'tail'.*'middle'"):
        holonomy("flapper4", s, frame="tail")

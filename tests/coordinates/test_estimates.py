"""Net-motion estimates: against geoflap's own integrators, conjugation under the optimal frame,
orders in the stroke's size, and the optimal frame never worse for the BVI."""

from __future__ import annotations

import numpy as np
import pytest

from geoflap.coordinates.domain import Box
from geoflap.coordinates.estimates import estimates
from geoflap.coordinates.frame_change import ModelFrame, optimal_frame
from geoflap.dynamics.displacement import displacement_area, displacement_line, holonomy
from geoflap.geometry import se2
from geoflap.stroke.stroke import Stroke

BOX = Box.square(2.0)


def ellipse_samples(c1, c2, r1, r2, n=64, tilt=0.0):
    return Stroke.ellipse(np.array([c1, c2]), np.array([r1, r2]), tilt, n=n).samples


def _inverse(g):
    return se2.compose(np.array([0.0, 0.0, -g[..., 2]]).T,
                       np.stack([-g[..., 0], -g[..., 1], np.zeros_like(g[..., 0])], -1))


@pytest.fixture(scope="module")
def frames():
    base = ModelFrame.of("chain3")
    return base, optimal_frame("chain3", BOX)


def test_model_frame_estimates_match_geoflap_integrators(frames):
    base, _ = frames
    s = ellipse_samples(0.3, -0.2, 0.6, 0.4, n=64, tilt=0.3)
    e = estimates(base, s)
    np.testing.assert_allclose(e.exact, holonomy("chain3", s).g, atol=1e-11)
    np.testing.assert_allclose(e.bvi, displacement_line("chain3", s), atol=1e-11)
    np.testing.assert_allclose(e.cbvi, displacement_area("chain3", s), atol=1e-10)


def test_optimal_frame_conjugates_the_exact_net_motion(frames):
    base, opt = frames
    for c1, c2, r1, r2, tilt in [(0.0, 0.0, 0.8, 0.8, 0.0), (0.7, -0.4, 0.5, 0.9, 1.0),
                                 (-1.0, 1.0, 0.6, -0.3, 0.2)]:
        s = ellipse_samples(c1, c2, r1, r2, n=64, tilt=tilt)
        g = estimates(base, s).exact
        gp = estimates(opt, s).exact
        h0 = opt.change.group(s[0])
        np.testing.assert_allclose(gp, se2.compose(se2.compose(_inverse(h0), g), h0),
                                   atol=1e-10)


def test_reversal_flips_and_reciprocal_strokes_vanish(frames):
    _, opt = frames
    s = ellipse_samples(0.2, 0.3, 0.7, 0.5, n=64)
    fwd, back = estimates(opt, s), estimates(opt, np.roll(s[::-1], 1, axis=0))
    for name in ("bvi", "cbvi"):
        np.testing.assert_allclose(getattr(back, name), -getattr(fwd, name), atol=1e-12)
    np.testing.assert_allclose(se2.compose(fwd.exact, back.exact), 0.0, atol=1e-10)
    line = ellipse_samples(0.2, 0.3, 0.7, 0.0, n=64, tilt=0.4)  # out and back along a segment
    rec = estimates(opt, line)
    for name in ("exact", "bvi", "cbvi", "second_order"):
        assert np.abs(getattr(rec, name)).max() < 1e-10, name


def _fitted_orders(frame, centre, radii):
    errs = []
    for r in radii:
        e = estimates(frame, ellipse_samples(*centre, r, 0.7 * r, n=64, tilt=0.5))
        errs.append({k: np.hypot(*v) for k, v in e.errors().items()})
    return {k: np.polyfit(np.log(radii), np.log([e[k] for e in errs]), 1)[0]
            for k in errs[0]}


@pytest.mark.slow
def test_orders_in_the_stroke_size(frames):
    base, opt = frames
    radii = np.geomspace(0.02, 0.08, 4)
    orders = _fitted_orders(base, (0.6, -0.3), radii)
    # the BVI misses the bracket [A_1, A_2] (area order, r^2); the corrected and second-order
    # estimates are exact to second order
    assert 1.8 < orders["bvi"] < 2.3, orders
    assert orders["cbvi"] > 2.8 and orders["second_order"] > 2.8, orders


@pytest.mark.slow
def test_optimal_frame_never_increases_the_bvi_error(frames):
    base, opt = frames
    rng = np.random.default_rng(3)
    ratios = []
    for _ in range(12):
        c = rng.uniform(-1.2, 1.2, 2)
        r = rng.uniform(0.1, 0.7, 2)
        s = ellipse_samples(*c, *r, n=64, tilt=rng.uniform(0, np.pi))
        eb, eo = estimates(base, s).errors()["bvi"], estimates(opt, s).errors()["bvi"]
        ratios.append(np.hypot(*eo) / np.hypot(*eb))
    assert max(ratios) < 1.0, ratios


def test_abelian_flapper_frame_stays_exact():
    # flapper4's middle-se2 frame moves along y only: every frame change that keeps it so
    # leaves the BVI exact, and the optimal frame's y row is a gauge of the original
    from geoflap.coordinates.domain import ConvexPolygon

    diamond = ConvexPolygon(((2.0, 0.0), (0.0, 2.0), (-2.0, 0.0), (0.0, -2.0)))
    opt = optimal_frame("flapper4", diamond, degree=12)
    assert opt.info["norm_after"]["y"] < 0.3 * opt.info["norm_before"]["y"]
    s = ellipse_samples(0.4, 0.3, 0.5, 0.4)
    e = estimates(opt, s)
    np.testing.assert_allclose(e.bvi, e.exact, atol=1e-12)
    np.testing.assert_allclose(e.exact, estimates(opt.base, s).exact, atol=1e-12)

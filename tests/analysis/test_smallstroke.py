"""The small-stroke limit over the collision-free set of shapes."""

from __future__ import annotations

import numpy as np
import pytest

from geoflap.admissible import CollisionFree, diamond
from geoflap.analysis.smallstroke import clearance_sensitivity, infimum, small_stroke_limit
from geoflap.model.params import PAPER


@pytest.mark.slow
@pytest.mark.parametrize("within", [None, diamond()])
def test_collision_free_infimum_is_a_constrained_minimum(within):
    """The refined infimum is free of collisions, below every free grid value, and satisfies
    the first-order (KKT) conditions on the active clearance."""
    region = CollisionFree("flapper4", PAPER)
    r = infimum("flapper4", PAPER, region, n=81, within=within)
    assert r.infimum <= np.min(r.values) + 1e-9
    for x in r.at:
        x = np.array(x)
        sig, grad = region.clearance(x, gradient=True)
        assert sig.min() >= -1e-9
        h = 1e-6
        g = np.array([(np.log(small_stroke_limit("flapper4", x + e, PAPER))
                       - np.log(small_stroke_limit("flapper4", x - e, PAPER))) / (2 * h)
                      for e in np.eye(2) * h])
        active = np.abs(sig) < 1e-7
        if within is not None:
            active_poly = diamond().violation(x) > -1e-9 and abs(
                diamond().margin(x)) < 1e-7
            assert not active_poly  # the diamond's edges are not where it sits
        if not np.any(active):  # an interior minimum: stationary
            assert np.linalg.norm(g) < 1e-5
            continue
        # grad log delta_0 = sum lambda_p grad sigma_p, lambda >= 0 (delta_0 grows inwards)
        lam, *_ = np.linalg.lstsq(grad[active].T, g, rcond=None)
        assert np.all(lam >= -1e-6)
        np.testing.assert_allclose(grad[active].T @ lam, g, atol=1e-5 * np.linalg.norm(g))
    # the symmetry theta -> -theta of the flapper shows as a second minimiser
    assert len(r.at) == 2
    np.testing.assert_allclose(r.at[0], -np.array(r.at[1]), atol=1e-5)


@pytest.mark.slow
def test_a_larger_joint_clearance_never_raises_the_infimum():
    """Trimming more of each neighbour at its joint only removes collisions, so the free set
    grows and the infimum cannot increase."""
    s = clearance_sensitivity("flapper4", PAPER, factors=(0.5, 1.0, 2.0), n=61, within=diamond())
    assert np.all(np.diff(s.infimum) <= 1e-9 * s.infimum[0])
    assert s.log_slope <= 0
    assert s.joint_clearance == pytest.approx(np.array([0.5, 1.0, 2.0]) * PAPER.b)


def test_sensitivity_factors_are_checked():
    with pytest.raises(ValueError, match="odd number"):
        clearance_sensitivity("flapper4", PAPER, factors=(1.0, 2.0))

"""Link parameters: validation messages name the bad value."""

from __future__ import annotations

import math

import pytest

from geoflap.model.params import LinkParams


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"b_over_a": 1.0}, r"0 < b/a < 1.*got 1\.0"),
        ({"b_over_a": 1.5}, r"got 1\.5"),
        ({"b_over_a": 0.0}, r"got 0\.0"),
        ({"rho_s": -1.0}, r"rho_s .*>= 0, got -1\.0"),
        ({"rho_f": -0.5}, r"rho_f .*>= 0, got -0\.5"),
        ({"a": 0.0}, r"a \(semi-major axis\) must be > 0, got 0\.0"),
        ({"c": -0.1}, r"c \(joint gap.*got -0\.1"),
        ({"a": math.nan}, r"a must be a finite number, got nan"),
        ({"rho_s": 0.0, "rho_f": 0.0}, "cannot both be 0"),
    ],
)
def test_bad_parameters_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LinkParams(**kwargs)


def test_inertia_of_paper_defaults():
    p = LinkParams()
    # J = I + I_f with I = m (a^2 + b^2)/4, m = pi a b; I_f = pi (a^2 - b^2)^2 / 8
    m = math.pi * 0.1
    assert p.inertia == pytest.approx(
        (m * 1.01 / 4 + math.pi * 0.99**2 / 8, m + math.pi * 0.01, m + math.pi), rel=1e-15)
    assert p.l == 1.0

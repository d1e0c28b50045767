"""Every number geoflap prints is finite, or the command fails naming the input.

Before: ``evaluate --period 1e200`` printed ``W = 0`` (underflow), ``--period 1e-200``
printed ``inf``, ``--rho-f 1e308`` printed ``NaN`` everywhere, and a point stroke printed
``D = 7.6e-32, delta = 3e7`` with exit 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from geoflap.cli.common import EXIT_FAILED, EXIT_USAGE
from geoflap.cli.main import main
from geoflap.dynamics.efficiency import evaluate
from geoflap.stroke.stroke import Stroke

ELLIPSE = ["evaluate", "--ellipse", "0.4,0.3,0.6,0.4"]


def _run(*args):
    return CliRunner().invoke(main, [*ELLIPSE, *args])


@pytest.mark.parametrize("period", ["1e200", "1e-200", "1e120", "1e-120"])
def test_a_period_outside_the_representable_range_fails_naming_it(period):
    r = _run("--period", period)
    assert r.exit_code == EXIT_FAILED, r.output
    assert r.output.startswith(f"Error: --period {float(period):g}")
    assert "trustworthy for" in r.output
    assert "inf" not in r.output.split("trustworthy")[0].replace("W_1", "")


def test_the_stated_period_range_is_the_true_one():
    """W = W_1/T^3 exactly: at the ends of the stated range W is still a normal number, and
    the command accepts a period just inside it."""
    r = _run("--period", "1e200")
    lo, hi = (float(x) for x in r.output.split("trustworthy for ")[1].split(" <= T <= "))
    W1 = float(evaluate("flapper4", Stroke.ellipse([0.4, 0.3], [0.6, 0.4], n=256).samples).W)
    for T in (lo * 1.01, hi * 0.99):
        assert 1e-300 < W1 / T**3 < 1e300
        assert _run("--period", repr(T), "--json").exit_code == 0


def test_extreme_densities_fail_naming_the_parameter():
    r = _run("--rho-f", "1e308")
    assert r.exit_code == EXIT_FAILED, r.output
    assert "--rho-f 1e+308" in r.output and "nan" not in r.output.split(":")[0]


def test_printed_numbers_are_finite_on_ordinary_input():
    r = _run()
    assert r.exit_code == 0
    for token in r.output.split():
        try:
            x = float(token)
        except ValueError:
            continue
        assert math.isfinite(x), r.output


def test_degenerate_strokes_are_recognised_relative_to_their_size():
    rng = np.random.default_rng(0)
    point = np.array([0.4, 0.3]) + 1e-17 * rng.standard_normal((64, 2))
    e = evaluate("flapper4", point)
    assert bool(e.degenerate) and math.isinf(float(e.delta))
    # a small but real loop is not degenerate, however small (D scales with its area)
    for r in (1e-2, 1e-4, 1e-6):
        tiny = Stroke.ellipse([0.4, 0.3], [r, r], n=64)
        assert not bool(evaluate("flapper4", tiny.samples).degenerate), r
    # a reciprocal stroke (there and back along a segment) is degenerate at any size
    t = np.arange(64) / 64
    line = np.stack([0.4 + 0.5 * np.sin(2 * np.pi * t), 0.3 + 0.2 * np.sin(2 * np.pi * t)], -1)
    assert bool(evaluate("flapper4", line).degenerate)


def test_a_point_stroke_file_is_refused(tmp_path):
    path = tmp_path / "point.json"
    Stroke(np.array([0.4, 0.3]) + 1e-17 * np.random.default_rng(1).standard_normal((32, 2))
           ).save(path)
    r = CliRunner().invoke(main, ["evaluate", "--stroke", str(path)])
    assert r.exit_code == EXIT_USAGE and "degenerate stroke" in r.output, r.output

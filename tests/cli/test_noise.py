"""Rounding noise in a stroke file: refused with its measured tail level, or filtered with a
stated ``--smooth TOL``, never silently turned into a wrong ``W``.

Before: the same loop saved with 6 decimals at 4096 samples gave ``W`` 3.3 times too large
(1,300 times at 20,000 samples) with exit 0.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from geoflap.cli.common import EXIT_USAGE
from geoflap.cli.main import main
from geoflap.dynamics.efficiency import evaluate
from geoflap.stroke.spectrum import TAIL_TOL, flatness, smooth, tail_level
from geoflap.stroke.stroke import Stroke


def _loop(n: int) -> np.ndarray:
    return Stroke.ellipse([0.4, 0.3], [0.6, 0.4], 0.3, n=n).samples


def _write_rounded(path, samples, decimals: int) -> None:
    rows = "".join(f"{a:.{decimals}f},{b:.{decimals}f}\n" for a, b in samples)
    path.write_text("theta1,theta2\n" + rows)


def test_noise_is_what_inflates_w():
    """The premise: 6-decimal rounding at 4096 samples multiplies W, leaves D."""
    exact = _loop(4096)
    noisy = np.round(exact, 6)
    e0, e1 = evaluate("flapper4", exact), evaluate("flapper4", noisy)
    assert float(e1.W) > 2.0 * float(e0.W)
    assert float(e1.D) == pytest.approx(float(e0.D), rel=1e-5)
    assert tail_level(exact) < 1e-8 < TAIL_TOL < tail_level(noisy)  # double rounding: 6e-10
    assert flatness(noisy) > 0.5  # a noise floor


@pytest.mark.parametrize("n", [4096, 20000])
def test_a_noisy_file_is_refused_with_its_tail_level(n, tmp_path):
    path = tmp_path / "noisy.csv"
    samples = _loop(n)
    _write_rounded(path, samples, 6)
    r = CliRunner().invoke(main, ["evaluate", "--stroke", str(path)])
    assert r.exit_code == EXIT_USAGE, r.output
    level = tail_level(np.round(samples, 6))
    assert f"{level:.3g}" in r.output and "--smooth" in r.output and str(path) in r.output


def test_smooth_recovers_w_and_says_what_it_removed(tmp_path):
    path = tmp_path / "noisy.csv"
    samples = _loop(4096)
    _write_rounded(path, samples, 6)
    r = CliRunner().invoke(main, ["evaluate", "--stroke", str(path), "--smooth", "1e-6",
                                  "--json"])
    assert r.exit_code == 0, r.output
    assert "note: --smooth 1e-06: removed" in r.stderr
    W = json.loads(r.stdout)["W"]
    assert W == pytest.approx(float(evaluate("flapper4", samples).W), rel=1e-5)


def test_smooth_keeps_a_resolved_stroke():
    samples = _loop(256)
    kept, removed = smooth(samples, 1e-12)
    assert np.allclose(kept, samples, atol=1e-12) and removed > 100  # only zero harmonics go


def test_an_under_resolved_smooth_stroke_is_evaluated_with_a_note(tmp_path):
    """A coarse stroke with real high harmonics (the optimiser's 48-node optima) is its
    interpolant, not noise: evaluated, with a note on stderr."""
    t = np.arange(48) / 48
    x = np.stack([0.4 + 0.6 * np.cos(2 * np.pi * t) + 0.004 * np.cos(18 * np.pi * t)
                  + 0.001 * np.cos(36 * np.pi * t),
                  0.3 + 0.4 * np.sin(2 * np.pi * t) + 0.002 * np.sin(30 * np.pi * t)], -1)
    path = tmp_path / "coarse.json"
    Stroke(x).save(path)
    assert tail_level(x) > TAIL_TOL and flatness(x) < 0.5
    r = CliRunner().invoke(main, ["evaluate", "--stroke", str(path), "--json"])
    assert r.exit_code == 0, r.output
    assert "under-resolved" in r.stderr
    assert json.loads(r.stdout)["W"] == pytest.approx(float(evaluate("flapper4", x).W))


def test_plot_commands_check_the_file_too(tmp_path):
    path = tmp_path / "noisy.csv"
    _write_rounded(path, _loop(4096), 6)
    r = CliRunner().invoke(main, ["plot", "tips", "--stroke", str(path),
                                  "--out", str(tmp_path / "t.png")])
    assert r.exit_code == EXIT_USAGE and "noise floor" in r.output
    assert not (tmp_path / "t.png").exists()

"""``geoflap optimize --seeds relax``: the relaxation's regions as initial strokes."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from geoflap.cli.main import main
from geoflap.relax import seeds


@pytest.mark.slow
def test_optimize_from_relaxation_seeds(tmp_path):
    initial = seeds("flapper4", grid=13, metric="metric", mus=1, n=64, refine=0)
    assert initial, "the relaxation gave no seed"
    r = CliRunner().invoke(main, [
        "optimize", "--seeds", "relax", "--relax-grid", "13", "--relax-mus", "1",
        "--cost", "energy", "--nodes", "16", "--max-iter", "20", "--workers", "1",
        "--no-progress", "--out", str(tmp_path), "--json"], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    out = json.loads(r.output.strip().splitlines()[-1])
    assert out["objective"] == "speed" and out["value"] > 0
    starts = sorted((tmp_path / "starts").glob("*.json"))
    assert len(starts) >= 1


def test_scan_from_given_initial_strokes_runs_exactly_those():
    from geoflap.optimize.multistart import scan
    from geoflap.optimize.scp import Problem
    from geoflap.stroke.stroke import Stroke

    given = [Stroke.ellipse([0.4, 0.3], [0.5, 0.3], n=16),
             Stroke.ellipse([-0.4, 1.0], [0.3, -0.2], n=16),
             Stroke.ellipse([0.2, -1.2], [0.4, 0.4], n=16)]
    res = scan(Problem(cost="energy"), nodes=16, workers=1, progress=False, max_iter=10,
               initial=given)
    assert len(res.results) == 3
    for r, s in zip(res.results, given, strict=True):
        assert abs(r.initial.samples - s.samples).max() < 1e-12

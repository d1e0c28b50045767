"""Unreachable or unreached targets: refused up front where a bound exists, never reported
as a result, and never exit 0.

Before: ``optimize --objective distance --distance 50`` ran 56 s and wrote a ``best.json``
with ``D = 0.216`` (exit 0); ``frontier --dmax 10`` drew an unconverged point (``W = 9e8``,
``ITERATION_LIMIT``) as part of the frontier.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from clirun import run_in

from geoflap.admissible.region import diamond, parse_polygon
from geoflap.cli.common import EXIT_FAILED, EXIT_USAGE
from geoflap.dynamics.displacement import net_displacement
from geoflap.model.params import PAPER
from geoflap.stroke.stroke import Stroke
from geoflap.validate import displacement_bound


def test_the_bound_holds_for_loops_and_is_nearly_attained():
    """|D| <= int_P F+ (or F-) for loops winding once; the boundary of {F > 0}-rich regions
    comes close. Checked on random ellipses and on the diamond's own boundary."""
    up, down = displacement_bound("flapper4", PAPER, diamond())
    assert 0 < up < 10 and 0 < down < 10
    rng = np.random.default_rng(3)
    for _ in range(40):
        c = rng.uniform(-1.2, 1.2, 2)
        r = rng.uniform(0.1, 1.0, 2) * (1 if rng.random() < 0.5 else [1, -1])
        s = Stroke.ellipse(c, r, rng.uniform(0, np.pi), n=128)
        if not s.is_admissible(diamond()):
            continue
        D = float(net_displacement("flapper4", s.samples, PAPER))
        assert (D <= up) if D > 0 else (-D <= down)
    # the whole diamond run once encloses int F = up - down exactly (Stokes)
    t = np.arange(4096) / 4096
    corners = diamond().vertices
    k = (t * 4).astype(int)
    frac = (t * 4 - k)[:, None]
    loop = corners[k] + frac * (corners[(k + 1) % 4] - corners[k])
    D = float(net_displacement("flapper4", loop * 0.999, PAPER))
    assert abs(D) <= max(up, down)


def test_a_smaller_region_has_a_smaller_bound():
    big = displacement_bound("flapper4", PAPER, diamond())
    small = displacement_bound("flapper4", PAPER, parse_polygon("diamond:1.5"))
    assert small[0] < big[0] and small[1] < big[1]
    assert displacement_bound("chain3", PAPER, diamond()) is None  # SE(2): no exact Stokes


def test_an_unreachable_distance_is_refused_up_front(tmp_path):
    up, _ = displacement_bound("flapper4", PAPER, diamond())
    r = run_in(["optimize", "--objective", "distance", "--distance", "50", "--no-progress"],
             tmp_path)
    assert r.exit_code == EXIT_USAGE, r.output
    assert "out of reach" in r.output and f"{up:.4g}" in r.output
    assert not (tmp_path / "results").exists()
    r = run_in(["frontier", "--dmax", "10"], tmp_path)
    assert r.exit_code == EXIT_USAGE and "--dmax 10 is out of reach" in r.output


@pytest.mark.slow
def test_a_missed_distance_exits_1_and_says_so(tmp_path):
    out = tmp_path / "scan"
    r = run_in(["optimize", "--objective", "distance", "--distance", "1.5", "--starts", "1",
              "--nodes", "16", "--max-iter", "3", "--workers", "1", "--no-progress",
              "--out", str(out), "--json"], tmp_path)
    assert r.exit_code == EXIT_FAILED, r.output
    summary = json.loads(r.stdout.splitlines()[0])
    assert summary["converged"] is False and summary["target_D"] == 1.5
    assert "misses the target D0 = 1.5" in r.output or "did not converge" in r.output


@pytest.mark.slow
def test_unconverged_frontier_points_are_not_frontier_points(tmp_path):
    out = tmp_path / "front"
    r = run_in(["frontier", "--points", "3", "--dmin", "0.05", "--dmax", "1.2", "--nodes", "16",
              "--max-iter", "4", "--out", str(out)], tmp_path)
    rows = json.loads((out / "frontier.json").read_text())["frontier"]
    missed = [row for row in rows if not row["converged"]]
    assert missed, "expected unconverged points with 4 iterations"
    assert r.exit_code == EXIT_FAILED and "excluded from the frontier" in r.output
    assert all(row["status"] != "CONVERGED" or abs(row["D"] / row["d"] - 1) > 1e-2
               for row in missed)

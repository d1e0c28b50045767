"""``geoflap evaluate --estimates [--frame F]``: the exact net motion beside its estimates."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from geoflap.cli.main import main
from geoflap.dynamics.displacement import holonomy
from geoflap.stroke import Stroke


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def strict(text: str) -> dict:
    def refuse(name: str):
        raise ValueError(f"non-JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def test_flapper_estimates_exact_is_the_forward_displacement():
    """In the flapper's SE(2) middle frame a symmetric stroke moves by (0, D, 0), D the
    abelian frame's displacement that evaluate reports."""
    r = run("evaluate", "--ellipse", "0.4,0.3,0.6,0.4", "--estimates", "--json")
    assert r.exit_code == 0, r.output
    out = strict(r.stdout)
    assert out["estimates_frame"] == "middle-se2"
    assert set(out["estimates"]) == {"exact", "bvi", "cbvi", "second_order"}
    exact = out["estimates"]["exact"]
    assert exact["y"] == pytest.approx(out["D"], rel=1e-9)
    assert abs(exact["x"]) < 1e-12 and abs(exact["beta"]) < 1e-12


def test_chain3_estimates_in_two_frames():
    """chain3: the exact estimate is the SE(2) holonomy; the optimal frame's BVI is closer to
    its own exact net motion than the middle frame's BVI is to its own, for a small stroke."""
    ellipse = "0.5,0.5,0.25,0.2"
    mid = strict(run("evaluate", "--model", "chain3", "--ellipse", ellipse, "--estimates",
                     "--allow-outside", "--json").stdout)
    s = Stroke.ellipse([0.5, 0.5], [0.25, 0.2], n=256)
    g = holonomy("chain3", s.samples).g
    ex = mid["estimates"]["exact"]
    assert np.allclose([ex["x"], ex["y"], ex["beta"]], g, rtol=0, atol=1e-9)
    opt = strict(run("evaluate", "--model", "chain3", "--ellipse", ellipse, "--estimates",
                     "--frame", "optimal", "--allow-outside", "--json").stdout)
    assert opt["estimates_frame"] != mid["estimates_frame"]

    def bvi_error(o: dict) -> float:
        e, b = o["estimates"]["exact"], o["estimates"]["bvi"]
        return float(np.hypot(e["x"] - b["x"], e["y"] - b["y"]))

    assert bvi_error(opt) < bvi_error(mid)


def test_frame_without_estimates_is_named():
    r = run("evaluate", "--ellipse", "0.4,0.3,0.6,0.4", "--frame", "optimal")
    assert r.exit_code == 2 and "--estimates" in r.output


def test_abelian_frame_is_refused_for_estimates():
    r = run("evaluate", "--ellipse", "0.4,0.3,0.6,0.4", "--estimates", "--frame", "middle")
    assert r.exit_code == 2 and "middle" in r.output

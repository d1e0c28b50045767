"""``geoflap reproduce --quick``: every file, numbers that match the saved strokes, real figures."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from matplotlib.image import imread
from PIL import Image

from geoflap.cli.main import main
from geoflap.dynamics.efficiency import evaluate
from geoflap.stroke.stroke import Stroke

FILES = ["report.md", "report.json", "smallstroke.png", "frontier.png", "fig4_speed.png",
         "fig5_snapshots.png", "fig6a_tips.png", "fig6b_displacement.png", "swim.gif",
         "speed/best.json", "paper/best.json", "distance/best.json"]


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    out = tmp_path_factory.mktemp("ross2006")
    r = CliRunner().invoke(main, ["reproduce", "--quick", "--workers", "1", "--quiet",
                                  "--out", str(out)], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    return out, json.loads((out / "report.json").read_text())


@pytest.mark.slow
def test_every_file_is_written(job):
    out, rep = job
    for name in FILES:
        assert (out / name).exists(), name
        assert (out / name).stat().st_size > 0
    assert not list(out.rglob("*.tmp"))
    text = (out / "report.md").read_text()
    for section in ("What the paper's objective does", "Ranked local minima",
                    "Convergence in the number of time nodes", "Comparison with the paper"):
        assert section in text


@pytest.mark.slow
def test_report_numbers_are_the_saved_strokes(job):
    out, rep = job
    for o in rep["objectives"].values():
        s = Stroke.load(out / o["stroke_file"])
        e = evaluate("flapper4", s.samples, s.period)
        assert float(e.D) == pytest.approx(o["D"], rel=1e-12)
        assert float(e.W) == pytest.approx(o["W"], rel=1e-12)
        assert o["delta"] == pytest.approx(float(e.W) / abs(float(e.D)), rel=1e-12)
    ss = rep["small_stroke"]
    for a in ss["at"]:
        assert abs(abs(a[1]) - np.pi) < 1e-4  # the corners of the diamond
    assert ss["infimum"] <= ss["collision_free_infimum"]


@pytest.mark.slow
def test_figures_are_real_pictures(job):
    out, rep = job
    for name in rep["figures"]:
        if not name.endswith(".png"):
            continue
        img = imread(out / name)[..., :3]
        assert img.shape[0] > 200 and img.shape[1] > 200, name
        assert img.std() > 0.05, name  # not blank
        assert len(np.unique((img * 255).astype(int).reshape(-1, 3), axis=0)) > 50, name
    with Image.open(out / "swim.gif") as gif:
        assert gif.n_frames > 10

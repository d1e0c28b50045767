"""``geoflap coordinates``: the JSON contract, the frame file round trip, clear errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from geoflap.cli.main import main
from geoflap.geometry import se2


@pytest.fixture(scope="module")
def frame_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("coords")
    res = CliRunner().invoke(main, ["coordinates", "optimal", "--model", "chain3", "--region",
                                    "box:-1.5,-1.5,1.5,1.5", "--degree", "12", "--out",
                                    str(out), "--no-figures", "--json"])
    assert res.exit_code == 0, res.output
    info = json.loads(res.output)
    assert all(info["norm_after"][r] < info["norm_before"][r] for r in ("x", "y", "beta"))
    return out / "optimal_frame.json"


def test_estimates_json_keys_and_conjugation(frame_file):
    args = ["coordinates", "estimates", "--model", "chain3", "--ellipse", "0.2,0.1,0.5,0.3",
            "--samples", "64", "--json"]
    opt = json.loads(CliRunner().invoke(main, args + ["--frame-file", str(frame_file)]).output)
    mid = json.loads(CliRunner().invoke(main, args + ["--frame", "middle"]).output)
    for obj in (opt, mid):
        assert set(obj["estimates"]) == {"exact", "bvi", "cbvi", "second_order"}
        for v in obj["estimates"].values():
            assert set(v) == {"x", "y", "beta"} and all(np.isfinite(list(v.values())))
    # the optimal frame's net motion is the middle frame's conjugated by h(q0)
    h = np.array([opt["frame_change_at_start"][k] for k in ("x", "y", "beta")])
    g = np.array([mid["estimates"]["exact"][k] for k in ("x", "y", "beta")])
    h_inv = se2.compose(np.array([0.0, 0.0, -h[2]]), np.array([-h[0], -h[1], 0.0]))
    conj = se2.compose(se2.compose(h_inv, g), h)
    np.testing.assert_allclose([opt["estimates"]["exact"][k] for k in ("x", "y", "beta")], conj,
                               atol=1e-10)
    assert opt["errors"]["bvi"]["translation"] < mid["errors"]["bvi"]["translation"]


def test_errors_name_the_bad_value(frame_file):
    r = CliRunner()
    res = r.invoke(main, ["coordinates", "estimates", "--model", "chain3", "--ellipse",
                          "0,0,2.5,0.5", "--frame-file", str(frame_file)])
    assert res.exit_code == 2 and "outside the region" in res.output
    res = r.invoke(main, ["coordinates", "estimates", "--model", "flapper4", "--ellipse",
                          "0,0,0.5,0.5", "--frame", "middle"])
    assert res.exit_code == 2 and "'middle-se2'" in res.output
    res = r.invoke(main, ["coordinates", "optimal", "--model", "chain3", "--region",
                          "box:1,2,3", "--no-figures"])
    assert res.exit_code == 2 and "4 numbers" in res.output


@pytest.mark.slow
def test_stretch_command(tmp_path):
    out = tmp_path / "s.png"
    res = CliRunner().invoke(main, ["coordinates", "stretch", "--model", "chain3", "--region",
                                    "box:-1,-1,1,1", "--grid", "9", "--ellipse",
                                    "0,0,0.5,0.4", "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    obj = json.loads(res.output)
    assert 0 < obj["rms"] < 0.2 and out.exists() and out.with_suffix(".pdf").exists()

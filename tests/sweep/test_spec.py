"""Sweep specs and the design space: grids, Halton samples, and bad specs rejected before any
work, naming the entry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from geoflap.cli.main import main
from geoflap.sweep.space import GridAxis, SampledRange, designs
from geoflap.sweep.spec import load_spec, parse_spec


def spec(**parameters):
    return parse_spec({"objectives": ["smallstroke"], "parameters": parameters})


def test_grid_axes_form_the_cartesian_product_in_spec_order():
    s = spec(b_over_a=[0.05, 0.1, 0.2], c=[0.0, 0.5])
    assert s.parameters == ("b_over_a", "c")
    assert s.designs == tuple({"b_over_a": b, "c": c} for b in (0.05, 0.1, 0.2)
                              for c in (0.0, 0.5))


def test_sampled_ranges_are_a_deterministic_low_discrepancy_sample():
    axes = (SampledRange("b_over_a", 0.02, 0.3, 64), SampledRange("c", 0.0, 0.5, 64))
    a, b, other = designs(axes, 3), designs(axes, 3), designs(axes, 4)
    assert a == b and a != other
    x = np.array([[d["b_over_a"], d["c"]] for d in a])
    assert np.all((x[:, 0] >= 0.02) & (x[:, 0] <= 0.3) & (x[:, 1] >= 0) & (x[:, 1] <= 0.5))
    # low discrepancy: 64 points fill most of the 8 x 8 cells of the box (64 independent
    # uniform points fill 64 (1 - e^-1) = 40.5 of them on average, standard deviation 2.6)
    cells = set(zip(np.floor((x[:, 0] - 0.02) / 0.28 * 8).astype(int),
                    np.floor(x[:, 1] / 0.5 * 8).astype(int), strict=True))
    assert len(cells) >= 50


def test_log_ranges_and_grid_times_sample():
    axes = (GridAxis("c", (0.0, 0.2)), SampledRange("rho_s", 0.1, 10.0, 5, "log"))
    d = designs(axes, 0)
    assert len(d) == 10 and [p["c"] for p in d] == [0.0] * 5 + [0.2] * 5
    logs = np.log10([p["rho_s"] for p in d[:5]])
    assert np.all((logs >= -1) & (logs <= 1))
    assert [p["rho_s"] for p in d[:5]] == [p["rho_s"] for p in d[5:]]


def test_the_seed_redraws_the_sample():
    s = parse_spec({"parameters": {"c": {"min": 0.0, "max": 0.5, "count": 4}}, "seed": 1})
    assert s.with_seed(2).designs != s.designs
    assert s.with_seed(1).designs == s.designs


@pytest.mark.parametrize("data, words", [
    ({"parameters": {"length": [1.0]}}, ["parameters.length", "unknown parameter"]),
    ({"parameters": {"c": {"min": 0.3, "max": 0.3, "count": 4}}}, ["parameters.c", "empty"]),
    ({"parameters": {"c": []}}, ["parameters.c", "empty list"]),
    ({"parameters": {"b_over_a": [0.1, 1.2]}},
     ["parameters.b_over_a", "design 1", "b_over_a = 1.2", "b/a < 1"]),
    ({"parameters": {"b_over_a": {"min": 0.5, "max": 1.5, "count": 8}}},
     ["parameters.b_over_a", "b/a < 1"]),
    ({"parameters": {"rho_s": [0.0]}, "fixed": {"rho_f": 0.0}}, ["rho_s and rho_f"]),
    ({"parameters": {"link2.b_over_a": [0.1]}}, ["parameters.link2.b_over_a", "issue 14"]),
    ({"parameters": {"n_links": [3, 4]}}, ["parameters.n_links", "issue 14"]),
    ({"model": "my_swimmer.toml", "parameters": {"c": [0.0]}}, ["model files", "issue 14"]),
    ({"model": "flapper5", "parameters": {"c": [0.0]}}, ["flapper5", "flapper4"]),
    ({"parameters": {"c": [0.0]}, "objectives": ["speedy"]}, ["objectives", "speedy"]),
    ({"parameters": {"c": [0.0]}, "admissible": "free"}, ["admissible", "collision-free"]),
    ({"parameters": {"c": [0.0]}, "polygon": "circle"}, ["polygon", "circle"]),
    ({"parameters": {"c": [0.0]}, "polygon": "box:0.5,0.5,2,2", "admissible": "collision-free"},
     ["polygon", "theta = (0, 0)"]),
    ({"parameters": {"c": [0.0]}, "optimize": {"starts": 0}}, ["optimize.starts", ">= 1"]),
    ({"parameters": {"c": [0.0]}, "optimise": {}}, ["unknown key", "optimise"]),
    ({"parameters": {"c": [0.0]}, "strokes": "symmetric"}, ["symmetric"]),
    ({"parameters": {"c": 0.1}}, ["parameters.c", "[fixed]"]),
    ({"parameters": {}}, ["[parameters] is empty"]),
    ({"parameters": {"c": {"min": 0, "max": 1, "count": 4},
                     "a": {"min": 1, "max": 2, "count": 5}}}, ["same count", "c: 4", "a: 5"]),
])
def test_bad_specs_are_rejected_naming_the_entry(data, words):
    with pytest.raises(ValueError) as info:
        parse_spec(data)
    for w in words:
        assert w in str(info.value)


def test_cli_rejects_a_bad_spec_before_any_work(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('objectives = ["smallstroke"]\n[parameters]\nb_over_a = [0.1, 0.2, 1.0]\n')
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["sweep", "run", str(path), "--out", str(out)])
    assert res.exit_code == 2
    assert "parameters.b_over_a" in res.output and "design 2" in res.output
    assert "Traceback" not in res.output
    assert not out.exists()  # nothing started


def test_toml_file_round_trip(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('model = "flapper4"\nobjectives = ["smallstroke", "speed"]\n'
                    'admissible = "collision-free"\n[parameters]\nb_over_a = [0.05, 0.1]\n'
                    'c = {min = 0.0, max = 0.4, count = 3}\n[optimize]\nstarts = 2\n')
    s = load_spec(path)
    assert len(s.designs) == 6 and s.optimize["starts"] == 2
    assert s.rows == ("smallstroke", "smallstroke_free", "speed")
    assert all(math.isfinite(d["c"]) and 0 <= d["c"] <= 0.4 for d in s.designs)
    bad = tmp_path / "broken.toml"
    bad.write_text("objectives = [\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_spec(bad)

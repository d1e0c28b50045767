"""Every ``--json`` output is strict JSON (RFC 8259): parsed with a parser that rejects
``NaN``, ``Infinity`` and ``-Infinity``.

Before: ``evaluate --period 1e-200 --json`` printed ``Infinity`` and ``relax --metric
euclidean --json`` printed ``NaN`` (the metric-only speed objective of its optimum).
"""

from __future__ import annotations

import json

import pytest
from clirun import run_in

from geoflap.cli.common import CommandError, strict_json


def _reject(token: str):
    raise ValueError(f"not strict JSON: {token}")


def strict_loads(text: str):
    return json.loads(text, parse_constant=_reject)


def _json_line(r) -> dict:
    """The command's one JSON line (stdout; notes go to stderr)."""
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("{")]
    assert len(lines) == 1, r.output
    return strict_loads(lines[0])




CASES = {
    "evaluate": ["evaluate", "--ellipse", "0.4,0.3,0.6,0.4", "--json"],
    "connection": ["connection", "--at", "0.3,0.2", "--json"],
    "connection se2": ["connection", "--frame", "link3", "--at", "0.3,0.2", "--json"],
    "smallstroke": ["smallstroke", "--grid", "21", "--collision-free", "--json"],
    "relax euclidean": ["relax", "--metric", "euclidean", "--grid", "9", "--refine", "0",
                        "--mus", "2", "--json", "--quiet"],
    "relax metric": ["relax", "--grid", "9", "--refine", "0", "--mus", "1", "--sampled",
                     "--json", "--quiet"],
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_json_output_is_strict(name, tmp_path):
    r = run_in(CASES[name], tmp_path)
    assert r.exit_code == 0, r.output
    data = _json_line(r)
    assert isinstance(data, dict) and data
    assert not (tmp_path / "results").exists(), "a --json run wrote files it was not asked for"


def test_relax_euclidean_reports_null_not_nan(tmp_path):
    r = run_in(CASES["relax euclidean"], tmp_path)
    bound = _json_line(r)["bound"]
    assert bound["optimum_speed_objective"] is None  # no model metric: not a number
    assert bound["certified"] is False or bound["rigorous"] is True
    assert bound["sup_D_over_L"] > 0


@pytest.mark.slow
def test_optimize_and_frontier_json_are_strict_even_when_they_fail(tmp_path):
    """An unconverged run exits 1 but its JSON line is still strict."""
    r = run_in(["optimize", "--starts", "1", "--nodes", "16", "--max-iter", "2", "--workers", "1",
              "--no-progress", "--json"], tmp_path)
    assert r.exit_code == 1, r.output
    data = _json_line(r)
    assert data["converged"] is False and data["stroke_file"] is None
    r = run_in(["frontier", "--points", "2", "--nodes", "16", "--max-iter", "2", "--dmax", "0.05",
              "--json"], tmp_path)
    data = _json_line(r)
    assert [row["converged"] for row in data["frontier"]].count(False) >= (r.exit_code == 1)


def test_strict_json_refuses_non_finite_numbers():
    with pytest.raises(CommandError) as err:
        strict_json({"a": [1.0, {"b": float("inf")}]})
    assert "a[1].b = inf" in err.value.message and err.value.exit_code == 1
    assert strict_loads(strict_json({"a": None, "b": 1.5})) == {"a": None, "b": 1.5}

"""``geoflap sweep report``: the Pareto front, the figures and the written report."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from geoflap.cli.main import main
from geoflap.sweep.report import pareto_front


def test_pareto_front_keeps_exactly_the_non_dominated_points():
    x = np.array([1.0, 2.0, 3.0, 2.5, 4.0, 1.0])
    y = np.array([5.0, 3.0, 1.0, 3.5, 0.5, 6.0])
    front = pareto_front(x, y)
    assert front.tolist() == [0, 1, 2, 4]
    for i in range(x.size):
        dominated = np.any((x <= x[i]) & (y <= y[i]) & ((x < x[i]) | (y < y[i])))
        assert (i in front) == (not dominated)


@pytest.mark.slow
def test_report_names_the_best_flapper_and_compares_it_with_ross(tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text('objectives = ["smallstroke", "speed", "distance"]\ncosts = ["energy"]\n'
                    '[parameters]\nb_over_a = [0.05, 0.2]\nc = [0.0]\n'
                    '[optimize]\nstarts = 2\nnodes = 16\nmax_iter = 40\n'
                    'distance_max_iter = 60\ndistance = 0.5\n[smallstroke]\ngrid = 41\n')
    out = tmp_path / "o"
    run = CliRunner().invoke(main, ["sweep", "run", str(toml), "--out", str(out),
                                    "--workers", "1", "--no-progress"])
    assert run.exit_code == 0, run.output
    res = CliRunner().invoke(main, ["sweep", "report", str(out)])
    assert res.exit_code == 0, res.output
    text = (out / "report.md").read_text()
    assert "## Best flapper" in text and "Ross's flapper (b_over_a = 0.1, c = 0)" in text
    assert "How the strokes differ" in text and "RMS distance" in text
    for name in ("values.png", "pareto.png", "strokes.png"):
        assert (out / name).stat().st_size > 10_000
    rows = [line for line in text.splitlines() if line.startswith("| speed |")]
    assert len(rows) == 1


def test_report_of_a_folder_without_a_sweep_is_a_usage_error(tmp_path):
    res = CliRunner().invoke(main, ["sweep", "report", str(tmp_path)])
    assert res.exit_code == 2 and "holds no sweep" in res.output

"""Default outputs: ``results/<command>/<settings key>``, never the current folder, never
shared by two settings; ``--json`` runs write files only when asked.

Before: ``optimize --objective paper`` then ``--objective speed`` failed with "computed for
other settings" (one shared ``results/optimize``), and ``smallstroke`` (even with
``--json``), ``curvature``, ``plot``, ``animate`` and ``relax`` wrote into the current folder.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from clirun import run_in

ELLIPSE = ["--ellipse", "0.4,0.3,0.6,0.4", "--samples", "64"]




def _files(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()}


@pytest.mark.slow
def test_two_objectives_get_two_folders(tmp_path):
    common = ["--starts", "1", "--nodes", "16", "--max-iter", "2", "--workers", "1",
              "--no-progress"]
    for objective in ("paper", "speed"):
        r = run_in(["optimize", "--objective", objective, *common], tmp_path)
        assert r.exit_code in (0, 1), r.output  # 2 iterations need not converge
        assert "computed for other settings" not in r.output
    folders = sorted(p.name for p in (tmp_path / "results" / "optimize").iterdir())
    assert len(folders) == 2 and folders[0].startswith("paper-torque-flapper4-")
    assert folders[1].startswith("speed-torque-flapper4-")
    # the same settings again resume from their own folder
    r = run_in(["optimize", "--objective", "speed", *common], tmp_path)
    assert "1 loaded" in r.output, r.output


@pytest.mark.parametrize("args, folder", [
    (["curvature", "--grid", "21"], "curvature"),
    (["plot", "tips", *ELLIPSE], "plot"),
    (["plot", "displacement", *ELLIPSE], "plot"),
    (["smallstroke", "--grid", "21"], "smallstroke"),
])
def test_figures_go_under_results(args, folder, tmp_path):
    r = run_in(args, tmp_path)
    assert r.exit_code == 0, r.output
    made = _files(tmp_path)
    assert made and all(f.startswith(f"results/{folder}/") for f in made), made
    assert any(f.endswith(".png") for f in made) and any(f.endswith(".pdf") for f in made)
    assert "wrote results/" in r.output  # printed at the end
    # other settings, another file
    r = run_in([*args, "--b-over-a", "0.12"], tmp_path)
    assert r.exit_code == 0 and len(_files(tmp_path)) == 2 * len(made)


def test_json_runs_write_only_when_asked(tmp_path):
    r = run_in(["smallstroke", "--grid", "21", "--json"], tmp_path)
    assert r.exit_code == 0 and not _files(tmp_path)
    r = run_in(["smallstroke", "--grid", "21", "--json", "--out", "m.png"], tmp_path)
    assert r.exit_code == 0 and _files(tmp_path) == {"m.png", "m.pdf"}

"""Running sweeps: Ross's design reproduces a direct run, interrupted sweeps resume to the same
table, a failing design leaves a failed row and the others finish, Dask gives the same table,
and the collision-free polygon is collision-free."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from geoflap.admissible.region import collision_free, diamond
from geoflap.analysis.smallstroke import infimum
from geoflap.cli.main import main
from geoflap.model.params import PAPER, LinkParams
from geoflap.stroke.stroke import Stroke
from geoflap.sweep import evaluate_design
from geoflap.sweep.execute import run_sweep
from geoflap.sweep.spec import parse_spec
from geoflap.sweep.table import read_table

SMALL_OPT = {"starts": 2, "nodes": 16, "max_iter": 30}


def small_spec(**extra):
    data = {"objectives": ["smallstroke", "speed"], "costs": ["energy"],
            "parameters": {"b_over_a": [0.1, 0.2]}, "optimize": SMALL_OPT,
            "smallstroke": {"grid": 41}} | extra
    return parse_spec(data)


def _sign_D(samples) -> float:
    from geoflap.dynamics.efficiency import evaluate

    return float(np.sign(evaluate("flapper4", samples, 1.0).D))


def without_seconds(rows):
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


# ------------------------------------------------------------------------- Ross reproduced
@pytest.mark.slow
def test_ross_design_reproduces_geoflap_optimize_and_smallstroke(tmp_path):
    spec = parse_spec({"objectives": ["smallstroke", "speed"],
                       "parameters": {"b_over_a": [0.1, 0.15], "c": [0.0]},
                       "optimize": {"starts": 2, "nodes": 24, "max_iter": 60},
                       "smallstroke": {"grid": 61}, "seed": 3})
    run = run_sweep(spec, tmp_path / "sweep", workers=1, progress=False)
    rows = {(r["design"], r["objective"]): r for r in run.rows}
    assert ("ross", "speed") not in rows  # Ross's design is in the grid: not added again
    speed = rows["00000", "speed"]
    res = CliRunner().invoke(main, ["optimize", "--starts", "2", "--nodes", "24", "--max-iter",
                                    "60", "--seed", "3", "--workers", "1", "--no-progress",
                                    "--out", str(tmp_path / "single"), "--json"])
    assert res.exit_code == 0, res.output
    single = json.loads(res.output)
    assert math.isclose(speed["value"], single["value"], rel_tol=1e-9, abs_tol=0)
    a = Stroke.load(tmp_path / "sweep" / speed["stroke_file"]).samples
    b = Stroke.load(tmp_path / "single" / "best.json").samples
    # the same loop; `geoflap optimize` writes it in the forward-swimming direction (D > 0)
    forward = a if single["D"] * _sign_D(a) > 0 else np.roll(a[::-1], 1, axis=0)
    assert np.allclose(forward, b, rtol=0, atol=1e-9)
    direct = infimum("flapper4", PAPER, diamond(), 1.0, "torque", 61)
    assert math.isclose(rows["00000", "smallstroke"]["value"], direct.infimum, rel_tol=1e-9)
    # and a different design is a different flapper: thicker links cost more per distance in
    # the small-stroke limit (the short speed runs here are too coarse to rank the designs)
    assert rows["00001", "smallstroke"]["value"] > 1.01 * rows["00000", "smallstroke"]["value"]


def test_ross_is_added_as_the_reference_when_not_in_the_design_space(tmp_path):
    spec = parse_spec({"objectives": ["smallstroke"], "parameters": {"b_over_a": [0.2]},
                       "smallstroke": {"grid": 31}})
    run = run_sweep(spec, tmp_path, workers=1, progress=False)
    assert [r["design"] for r in run.rows] == ["00000", "ross"]
    ross = run.rows[1]
    direct = infimum("flapper4", PAPER, diamond(), 1.0, "torque", 31)
    assert ross["b_over_a"] == 0.1 and math.isclose(ross["value"], direct.infimum,
                                                    rel_tol=1e-12)
    # a thicker outer link costs more per distance in the small-stroke limit
    assert run.rows[0]["value"] > ross["value"]


# ------------------------------------------------------------------------- resume
def test_rerun_loads_every_unit_and_refuses_another_spec(tmp_path):
    spec = small_spec()
    first = run_sweep(spec, tmp_path, workers=1, progress=False)
    assert first.computed == first.units == 4 and first.failed == 0
    again = run_sweep(spec, tmp_path, workers=1, progress=False)
    assert again.computed == 0 and again.loaded == 4
    assert again.rows == first.rows
    with pytest.raises(ValueError, match="another spec"):
        run_sweep(small_spec(seed=5), tmp_path, workers=1, progress=False)


@pytest.mark.slow
def test_killed_sweep_resumes_to_the_same_table(tmp_path):
    toml = tmp_path / "spec.toml"
    toml.write_text('objectives = ["smallstroke", "speed"]\ncosts = ["energy"]\n'
                    'admissible = "collision-free"\n[parameters]\n'
                    'b_over_a = {min = 0.05, max = 0.25, count = 5}\n'
                    '[optimize]\nstarts = 2\nnodes = 16\nmax_iter = 30\n'
                    '[smallstroke]\ngrid = 41\n')
    cmd = [sys.executable, "-c", "from geoflap.cli.main import main; main()", "sweep", "run",
           str(toml), "--workers", "1", "--no-progress", "--out"]
    killed = tmp_path / "killed"
    proc = subprocess.Popen([*cmd, str(killed)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    units = killed / "units"
    deadline = time.monotonic() + 300
    try:
        while time.monotonic() < deadline:
            done = [p for p in units.glob("*.json")] if units.is_dir() else []
            if len(done) >= 3 or proc.poll() is not None:
                break
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)  # mid-way: the process has no chance to tidy up
    finally:
        proc.wait()
    saved = len(list(units.glob("*.json")))
    assert 3 <= saved < 12, "the sweep should have been killed mid-way"
    assert not (killed / "results.csv").exists()
    res = subprocess.run([*cmd, str(killed)], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert f"{12 - saved} computed, {saved} loaded" in res.stdout
    whole = tmp_path / "whole"
    res = subprocess.run([*cmd, str(whole)], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    a, b = read_table(killed / "results.csv"), read_table(whole / "results.csv")
    assert len(a) == 18  # 6 designs (5 + Ross) x 3 rows
    assert without_seconds(a) == without_seconds(b)
    assert (killed / "results.parquet").exists()


# ------------------------------------------------------------------------- failures
def _failing_on(bad: float):
    real = evaluate_design.link_params

    def link_params(values):
        if abs(values.get("b_over_a", 0.1) - bad) < 1e-12:
            raise RuntimeError(f"forced failure for b_over_a = {bad}")
        return real(values)

    return link_params


def test_a_failing_design_leaves_a_failed_row_and_the_others_complete(tmp_path, monkeypatch):
    spec = parse_spec({"objectives": ["smallstroke", "speed"], "costs": ["energy"],
                       "admissible": "collision-free",
                       "parameters": {"b_over_a": [0.05, 0.1, 0.2]}, "optimize": SMALL_OPT,
                       "smallstroke": {"grid": 41}})
    monkeypatch.setattr(evaluate_design, "link_params", _failing_on(0.1))
    run = run_sweep(spec, tmp_path, workers=1, progress=False)
    failed = [r for r in run.rows if r["status"] == "failed"]
    assert {(r["b_over_a"], r["objective"]) for r in failed} == {
        (0.1, "smallstroke"), (0.1, "smallstroke_free"), (0.1, "speed")}
    assert all("forced failure for b_over_a = 0.1" in r["error"] and r["value"] is None
               for r in failed)
    ok = [r for r in run.rows if r["status"] != "failed"]
    assert len(ok) == 6 and all(math.isfinite(r["value"]) and r["error"] == "" for r in ok)
    table = read_table(tmp_path / "results.csv")
    assert sum(r["status"] == "failed" for r in table) == 3
    assert run.failed == 2  # units (smallstroke, speed) of the failing design


def test_cli_exits_nonzero_when_a_design_failed(tmp_path, monkeypatch):
    toml = tmp_path / "s.toml"
    toml.write_text('objectives = ["smallstroke"]\n[parameters]\nb_over_a = [0.1, 0.2]\n'
                    '[smallstroke]\ngrid = 31\n')
    monkeypatch.setattr(evaluate_design, "link_params", _failing_on(0.2))
    res = CliRunner().invoke(main, ["sweep", "run", str(toml), "--out", str(tmp_path / "o"),
                                    "--workers", "1", "--no-progress"])
    assert res.exit_code == 1 and "1 units failed" in res.output
    assert (tmp_path / "o" / "results.csv").exists()


# ------------------------------------------------------------------------- executors
@pytest.mark.slow
def test_local_processes_and_dask_give_the_same_table(tmp_path, monkeypatch):
    distributed = pytest.importorskip("dask.distributed")
    spec = small_spec()
    serial = run_sweep(spec, tmp_path / "serial", workers=1, progress=False)
    pool = run_sweep(spec, tmp_path / "pool", workers=2, progress=False)
    assert without_seconds(pool.rows) == without_seconds(serial.rows)
    monkeypatch.setattr(evaluate_design, "link_params", _failing_on(0.2))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None, host="127.0.0.1",
                                  protocol="tcp") as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        dask = run_sweep(spec, tmp_path / "dask", scheduler=cluster.scheduler_address,
                         progress=False)
    good = [r for r in serial.rows if r["b_over_a"] != 0.2]
    assert without_seconds([r for r in dask.rows if r["b_over_a"] != 0.2]) \
        == without_seconds(good)
    assert all(r["status"] == "failed" for r in dask.rows if r["b_over_a"] == 0.2)
    assert len(list((tmp_path / "dask" / "units").glob("*.json"))) == 4


@pytest.mark.slow
def test_bad_scheduler_address_is_a_clear_error(tmp_path):
    pytest.importorskip("dask.distributed")
    spec = small_spec(objectives=["smallstroke"])
    with pytest.raises(ConnectionError, match="127.0.0.1:9"):
        run_sweep(spec, tmp_path, scheduler="tcp://127.0.0.1:9", progress=False)


# ------------------------------------------------------------------------- admissible sets
@pytest.mark.parametrize("b_over_a", [0.05, 0.3])
def test_collision_free_polygon_is_inside_the_free_set_and_fills_most_of_it(b_over_a):
    params = LinkParams(b_over_a=b_over_a)
    poly = evaluate_design.collision_free_polygon("flapper4", params, diamond())
    # an independent, finer check than the construction's: no shape inside collides
    t = np.linspace(-np.pi, np.pi, 301)
    pts = np.stack(np.meshgrid(t, t), axis=-1).reshape(-1, 2)
    inside = poly.contains(pts)
    free = collision_free("flapper4", params, pts)
    assert not np.any(inside & ~free)
    assert np.all(diamond().contains(poly.vertices, tol=1e-9))
    # and it is most of the collision-free part of the diamond
    usable = diamond().contains(pts) & free
    assert inside.sum() >= 0.9 * usable.sum()


def test_smallstroke_free_row_matches_the_masked_map(tmp_path):
    spec = parse_spec({"objectives": ["smallstroke"], "admissible": "collision-free",
                       "parameters": {"b_over_a": [0.1]}, "smallstroke": {"grid": 41}})
    rows = {r["objective"]: r for r in run_sweep(spec, tmp_path, workers=1,
                                                 progress=False).rows}
    m = infimum("flapper4", PAPER, diamond(), 1.0, "torque", 41)
    pts = np.stack(np.meshgrid(m.t1, m.t2, indexing="xy"), axis=-1)
    expected = np.min(np.where(collision_free("flapper4", PAPER, pts), m.values, np.inf))
    assert rows["smallstroke_free"]["value"] == pytest.approx(expected, rel=1e-12)
    # the diamond's infimum sits at colliding corners (Ross's b/a = 0.1): excluding
    # collisions costs more
    assert rows["smallstroke"]["collision_free"] is False
    assert rows["smallstroke_free"]["value"] > rows["smallstroke"]["value"]


def test_parquet_and_csv_hold_the_same_table(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    spec = small_spec(objectives=["smallstroke"])
    run_sweep(spec, tmp_path, workers=1, progress=False)
    csv_rows = read_table(tmp_path / "results.csv")
    table = pq.read_table(tmp_path / "results.parquet").to_pylist()
    assert table == [dict(r, error=r["error"]) for r in csv_rows]
    assert list(table[0]) == ["design", "b_over_a", "objective", "cost", "value", "status",
                              "error", "collision_free", "stroke_file", "seconds"]


def test_units_are_written_atomically_one_file_each(tmp_path):
    spec = small_spec()
    run_sweep(spec, tmp_path, workers=1, progress=False)
    names = sorted(p.name for p in (tmp_path / "units").iterdir())
    assert names == sorted(f"d{d}-{o}-energy.json" for d in ("00000", "00001")
                           for o in ("smallstroke", "speed"))
    assert not list(Path(tmp_path).rglob("*.tmp"))
    data = json.loads((tmp_path / "units" / "d00000-speed-energy.json").read_text())
    assert data["design"] == {"b_over_a": 0.1} and data["rows"][0]["stroke_file"]


@pytest.mark.slow
def test_certified_bound_lies_below_the_energy_speed_optimum(tmp_path):
    # every stroke's E/D at speed U is at least U / Lambda^2: the sweep's bound row must lie
    # below the optimised (continuous, re-evaluated) energy per distance of the same design
    spec = parse_spec({"objectives": ["speed", "bound"], "costs": ["energy"],
                       "parameters": {"b_over_a": [0.1]}, "optimize": SMALL_OPT,
                       "bound": {"grid": 9}})
    rows = {r["objective"]: r for r in run_sweep(spec, tmp_path, workers=1,
                                                 progress=False).rows}
    assert rows["bound"]["status"] == "verified"
    assert 0 < rows["bound"]["value"] < rows["speed"]["value"]

"""Multistart scan: determinism, resume, local processes, Dask, clustering and the CLI.

Small problems throughout (16 nodes, 4 starts, 30 SCP iterations, the energy cost): each scan
takes about a second.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys

import numpy as np
import pytest
from click.testing import CliRunner

from geoflap.admissible.region import box
from geoflap.cli.main import main
from geoflap.optimize import multistart
from geoflap.optimize.multistart import (
    StartResult,
    cluster,
    initial_strokes,
    loop_distance,
    run_start,
    scan,
)
from geoflap.optimize.scp import Problem, Status
from geoflap.stroke.stroke import Stroke

SMALL = {"starts": 4, "nodes": 16, "max_iter": 30, "seed": 0, "progress": False}
CLI_SMALL = ["--cost", "energy", "--starts", "4", "--nodes", "16", "--max-iter", "30",
             "--no-progress"]


@pytest.fixture(scope="module")
def problem():
    return Problem(objective="speed", cost="energy")


@pytest.fixture(scope="module")
def reference(problem):
    """The uninterrupted scan, in this process."""
    return scan(problem, workers=1, **SMALL)


def assert_same_scan(a, b, exact=False):
    """Same starts, same results, same ranked minima."""
    assert len(a.results) == len(b.results)
    for ra, rb in zip(a.results, b.results, strict=True):
        assert ra.index == rb.index and ra.initial == rb.initial
        assert (ra.result is None) == (rb.result is None)
        if ra.result is None:
            assert ra.error == rb.error
            continue
        assert ra.result.status == rb.result.status
        assert ra.result.iterations == rb.result.iterations
        if exact:
            assert ra.result.value == rb.result.value
            assert ra.result.stroke == rb.result.stroke
        else:
            np.testing.assert_allclose(ra.result.value, rb.result.value, rtol=1e-12)
            np.testing.assert_allclose(ra.result.stroke.samples, rb.result.stroke.samples,
                                       rtol=1e-12, atol=1e-12)
    assert [(m.rank, m.start, m.members) for m in a.minima] == \
        [(m.rank, m.start, m.members) for m in b.minima]


# ------------------------------------------------------------------------- initial strokes
def test_initial_strokes_are_deterministic_admissible_and_balanced(problem):
    first = initial_strokes(problem, 8, seed=3, nodes=16)
    assert first == initial_strokes(problem, 8, seed=3, nodes=16)
    assert first != initial_strokes(problem, 8, seed=4, nodes=16)
    # start k does not depend on the count, so more starts extend a scan
    assert first[:3] == initial_strokes(problem, 3, seed=3, nodes=16)
    margin = 0.02 * math.sqrt(problem.polygon.area)
    for s in first:
        assert s.n == 16
        assert problem.polygon.margin(s.samples).min() >= margin
    areas = np.array([s.area() for s in first])
    assert np.all(areas[0::2] > 0) and np.all(areas[1::2] < 0)  # 4 each way
    square = dataclasses.replace(problem, polygon=box(0.2, 1.0))
    for s in initial_strokes(square, 6, seed=0, nodes=24):
        assert square.polygon.margin(s.samples).min() >= 0.02 * 0.8


def test_initial_strokes_reject_bad_arguments(problem):
    with pytest.raises(ValueError, match="count"):
        initial_strokes(problem, 0, 0, 16)
    with pytest.raises(ValueError, match="seed"):
        initial_strokes(problem, 2, -1, 16)
    with pytest.raises(ValueError, match="nodes"):
        initial_strokes(problem, 2, 0, 3)


# ------------------------------------------------------------------------- scans
def test_scan_is_deterministic(problem, reference):
    again = scan(problem, workers=1, **SMALL)
    assert_same_scan(reference, again, exact=True)
    assert reference.best is reference.minima[0].result
    assert reference.best.value == min(r.value for r in reference.results)
    assert all(r.result is not None and not r.loaded for r in reference.results)
    assert sum(m.count for m in reference.minima) == 4
    values = [m.value for m in reference.minima]
    assert values == sorted(values)


def test_resume_recomputes_only_missing_starts(problem, reference, tmp_path):
    first = scan(problem, workers=1, out=tmp_path, **SMALL)
    files = sorted(p.name for p in (tmp_path / "starts").iterdir())
    assert files == ["0000.json", "0001.json", "0002.json", "0003.json"]
    assert_same_scan(reference, first, exact=True)
    # interrupted after two starts: delete the other two
    for name in ("0001.json", "0003.json"):
        (tmp_path / "starts" / name).unlink()
    resumed = scan(problem, workers=1, out=tmp_path, **SMALL)
    assert [r.loaded for r in resumed.results] == [True, False, True, False]
    assert (resumed.loaded, resumed.computed) == (2, 2)
    assert_same_scan(reference, resumed, exact=True)
    for r in resumed.results:  # loaded results are bit-for-bit what was computed
        assert r.result.D == reference.results[r.index].result.D
        assert r.result.history == reference.results[r.index].result.history
    complete = scan(problem, workers=1, out=tmp_path, **SMALL)
    assert complete.computed == 0
    assert_same_scan(reference, complete, exact=True)


def test_resume_refuses_files_of_other_settings(problem, tmp_path):
    scan(problem, workers=1, out=tmp_path, **{**SMALL, "starts": 1, "max_iter": 2})
    with pytest.raises(ValueError, match="max_iter: saved 2, now 3"):
        scan(problem, workers=1, out=tmp_path, **{**SMALL, "starts": 1, "max_iter": 3})
    with pytest.raises(ValueError, match="another initial stroke"):
        scan(problem, workers=1, out=tmp_path, **{**SMALL, "starts": 1, "max_iter": 2,
                                                   "seed": 1})
    other = dataclasses.replace(problem, cost="torque")
    with pytest.raises(ValueError, match="cost: saved 'energy', now 'torque'"):
        scan(other, workers=1, out=tmp_path, **{**SMALL, "starts": 1, "max_iter": 2})


def test_two_workers_give_the_same_scan(problem, reference):
    assert_same_scan(reference, scan(problem, workers=2, **SMALL))


def test_failed_starts_are_recorded_saved_and_not_fatal(problem, reference, tmp_path,
                                                        monkeypatch):
    real = multistart.optimize_stroke

    def flaky(p, initial, **kwargs):
        if initial.area() < 0:  # every clockwise start (odd index)
            raise RuntimeError("simulated failure")
        return real(p, initial, **kwargs)

    monkeypatch.setattr(multistart, "optimize_stroke", flaky)
    result = scan(problem, workers=1, out=tmp_path, **SMALL)
    assert [r.index for r in result.failed] == [1, 3]
    assert result.failed[0].error == "RuntimeError: simulated failure"
    assert math.isnan(result.failed[0].value)
    assert sorted(i for m in result.minima for i in m.members) == [0, 2]
    assert result.results[2].result.value == reference.results[2].result.value
    again = scan(problem, workers=1, out=tmp_path, **SMALL)  # failures are loaded too
    assert again.computed == 0 and [r.index for r in again.failed] == [1, 3]


def test_worker_returns_a_plain_dict(problem):
    inside = Stroke.ellipse([0.4, 0.3], [0.5, 0.3], 0.2, n=16)
    record = run_start(problem, inside.samples, 16, 2)
    assert json.loads(json.dumps(record)) == record
    assert record["status"] in ("ITERATION_LIMIT", "CONVERGED") and len(record["theta1"]) == 16
    outside = Stroke.ellipse([2.5, 0.3], [0.9, 0.3], n=16)
    assert "admissible polygon" in run_start(problem, outside.samples, 16, 2)["error"]


def test_missing_dask_names_the_extra(problem, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(ImportError, match=r"pip install 'geoflap\[dask\]'"):
        scan(problem, scheduler="tcp://127.0.0.1:8786", **SMALL)


def test_scheduler_and_workers_exclude_each_other(problem):
    with pytest.raises(ValueError, match="drop one of them"):
        scan(problem, scheduler="tcp://127.0.0.1:8786", workers=2, **SMALL)


def test_dask_local_cluster_gives_the_same_scan(problem, reference, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None, host="127.0.0.1",
                                  protocol="tcp") as cluster_:
        assert cluster_.scheduler_address.startswith("tcp://127.0.0.1:")
        result = scan(problem, scheduler=cluster_.scheduler_address, out=tmp_path, **SMALL)
    assert_same_scan(reference, result)
    assert len(list((tmp_path / "starts").iterdir())) == 4


# ------------------------------------------------------------------------- clustering
def test_loop_distance_ignores_time_shifts_but_not_direction():
    t = np.arange(24) / 24
    loop = np.stack([0.5 * np.cos(2 * np.pi * t) + 0.1 * np.cos(6 * np.pi * t),
                     0.3 * np.sin(2 * np.pi * t)], axis=-1)
    s = 0.3183  # not a multiple of 1/24
    shifted = np.stack([0.5 * np.cos(2 * np.pi * (t + s)) + 0.1 * np.cos(6 * np.pi * (t + s)),
                        0.3 * np.sin(2 * np.pi * (t + s))], axis=-1)
    assert loop_distance(loop, shifted) < 1e-8
    assert loop_distance(loop, Stroke(shifted).resampled(40).samples) < 1e-8
    assert loop_distance(loop, loop + [0.03, 0.04]) == pytest.approx(0.05, rel=1e-9)
    assert loop_distance(loop, loop[::-1]) > 0.2  # the reversed loop swims the other way


def test_cluster_merges_shifted_copies_and_ranks(reference):
    copies = []
    for r in reference.results:
        moved = dataclasses.replace(r.result, stroke=r.result.stroke.shifted(5))
        copies.append(StartResult(r.index + 10, r.initial, moved))
    minima = cluster(list(reference.results) + copies)
    # every minimum gains the shifted copies of its own members, and only those
    assert [m.count for m in minima] == [2 * m.count for m in reference.minima]
    assert [m.start for m in minima] == [m.start for m in reference.minima]
    assert [sorted(m.members) for m in minima] == [
        sorted(list(m.members) + [k + 10 for k in m.members]) for m in reference.minima]
    assert [m.rank for m in minima] == list(range(1, len(minima) + 1))
    # a different value is a different minimum even for the same loop
    r0 = reference.results[0]
    worse = StartResult(99, r0.initial, dataclasses.replace(r0.result, value=2 * r0.value))
    assert len(cluster([r0, worse])) == 2


def test_unfinished_runs_rank_after_finished_ones(reference):
    """With ``finished_first`` (distance objective) a run stopped by the iteration limit
    ranks after the finished ones even with the lowest value (a distance run that has not
    reached D0 yet can have less effort than any solution)."""
    finished = [r for r in reference.results if r.result.status is Status.CONVERGED]
    assert finished
    r0 = finished[0]
    low = min(r.value for r in reference.results)
    cut = StartResult(77, r0.initial, dataclasses.replace(
        r0.result, value=0.5 * low, status=Status.ITERATION_LIMIT,
        stroke=r0.result.stroke.shifted(3).with_period(r0.result.stroke.period)))
    assert cluster([*reference.results, cut])[0].start == 77  # ratio objectives: by value
    minima = cluster([*reference.results, cut], finished_first=True)
    finished = [m.result.status in (Status.CONVERGED, Status.DEGENERATE) for m in minima]
    where = [m.start for m in minima].index(77)
    assert minima[where].count == 1 and not finished[where]
    assert all(finished[:finished.count(True)])  # finished minima first
    assert minima[0].value > cut.value


# ------------------------------------------------------------------------- command line
def run(*args: str):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


def test_cli_json_and_best_stroke_evaluates_to_the_same_D(reference, tmp_path):
    out = tmp_path / "opt"
    r = run("optimize", *CLI_SMALL, "--workers", "1", "--out", str(out), "--json")
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    assert set(summary) == {"objective", "value", "delta", "D", "W", "status", "stroke_file",
                            "converged", "target_D"}
    assert summary["objective"] == "speed"
    assert summary["value"] == reference.best.value
    assert summary["status"] == reference.best.status.value
    assert sorted(p.name for p in out.iterdir()) == ["best.json", "minima.json", "starts"]
    minima = json.loads((out / "minima.json").read_text())
    assert [m["value"] for m in minima["minima"]] == [m.value for m in reference.minima]
    assert len(minima["minima"][0]["theta1"]) == 16
    # the optimiser's numbers are the interpolant's, and so are evaluate's
    e = run("evaluate", "--stroke", summary["stroke_file"], "--json")
    assert e.exit_code == 0, e.output
    evaluated = json.loads(e.stdout)
    assert abs(evaluated["D"] - summary["D"]) <= 1e-9
    assert evaluated["period"] == pytest.approx(abs(summary["D"]), rel=1e-12)  # T = D/U
    assert evaluated["W"] == pytest.approx(summary["W"], rel=1e-9)
    # U E_1/D^2 = E(T)/D with T = D/U
    assert evaluated["energy_per_distance"] == pytest.approx(summary["value"], rel=1e-9)
    again = run("optimize", *CLI_SMALL, "--workers", "1", "--out", str(out))  # all loaded
    assert again.exit_code == 0, again.output
    assert "0 computed, 4 loaded, 0 failed" in again.stdout
    assert "best value" in again.stdout


def test_cli_distance_objective(tmp_path):
    r = run("optimize", "--objective", "distance", "--distance", "0.3", "--period", "2",
            *CLI_SMALL, "--starts", "2", "--nodes", "24", "--max-iter", "300", "--workers", "1",
            "--out", str(tmp_path), "--json")
    summary = json.loads(r.stdout)
    # the optimiser holds D = D0 for the stroke's interpolant, which evaluate integrates
    assert r.exit_code == 0, r.output
    assert summary["converged"] and summary["target_D"] == 0.3
    e = json.loads(run("evaluate", "--stroke", summary["stroke_file"], "--json").stdout)
    assert e["period"] == 2.0
    assert e["E"] == pytest.approx(summary["value"], rel=1e-9)  # distance: C at period T
    assert e["D"] == pytest.approx(0.3, rel=1e-9)  # D = D0 for the interpolant


@pytest.mark.parametrize(("args", "named"), [
    (["--objective", "distance"], "--distance"),
    (["--distance", "0.5"], "--distance"),
    (["--objective", "distance", "--distance", "0"], "--distance"),
    (["--starts", "0"], "--starts"),
    (["--nodes", "3"], "--nodes"),
    (["--workers", "0"], "--workers"),
    (["--seed", "-1"], "--seed"),
    (["--max-iter", "0"], "--max-iter"),
    (["--speed", "-1"], "--speed"),
    (["--objective", "paper", "--speed", "2"], "--speed"),
    (["--period", "2"], "--period"),
    (["--objective", "paper", "--period", "-1"], "--period"),
    (["--scheduler", "tcp://127.0.0.1:8786", "--workers", "2"], "--workers"),
    (["--polygon", "hexagon"], "--polygon"),
    (["--objective", "fastest"], "--objective"),
])
def test_cli_bad_options_are_named(args, named, tmp_path):
    r = run("optimize", "--out", str(tmp_path / "never"), "--no-progress", *args)
    assert r.exit_code == 2, r.output
    assert named in r.output
    assert not (tmp_path / "never").exists()


def test_cli_out_must_be_a_folder(tmp_path):
    target = tmp_path / "file.json"
    target.write_text("{}")
    r = run("optimize", "--out", str(target), "--no-progress")
    assert r.exit_code == 2 and "--out" in r.output

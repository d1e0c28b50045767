"""The optimiser in a child process: its result is the optimiser's, and cancelling ends it."""

from __future__ import annotations

import time

import numpy as np
import pytest

from geoflap.explore.snap import SnapJob, SnapRequest
from geoflap.model.params import PAPER
from geoflap.optimize import Options, Problem, optimize_stroke
from geoflap.stroke import Stroke

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]


def _request(max_iter: int) -> SnapRequest:
    st = Stroke.ellipse(np.array([0.8, 0.8]), np.array([0.7, 0.7]), n=48)
    return SnapRequest("flapper4", PAPER, "diamond", "speed", "torque",
                       np.array(st.samples), max_iter)


def _wait(job: SnapJob, seconds: float = 300.0) -> list[dict]:
    got, end = [], time.monotonic() + seconds
    while job.final is None and time.monotonic() < end:
        got += job.poll()
        time.sleep(0.1)
    return got


def test_snap_runs_the_optimiser_in_chunks():
    req = _request(max_iter=60)
    job = SnapJob(req)
    records = _wait(job)
    assert job.final is not None and job.final["kind"] == "final", job.final
    iters = [r["iterations"] for r in records]
    # max_iter caps each SCP run; the continuous-constraint corrections re-run it warm
    # (Options.max_iter), so the total may pass 60, but it never runs backwards
    assert iters and iters == sorted(iters)
    # the values reported after each chunk never rise (each chunk starts from the last
    # iterate, and the SCP accepts only decreasing steps)
    values = [r["value"] for r in records]
    assert all(b <= a * (1 + 1e-9) for a, b in zip(values, values[1:], strict=False))
    # the same objective on the final stroke, evaluated here
    problem = Problem(objective="speed")
    direct = optimize_stroke(problem, Stroke(job.final["samples"]),
                            options=Options(max_iter=1))
    assert direct.value <= job.final["value"] * (1 + 1e-6)
    start = optimize_stroke(problem, Stroke(req.samples),
                           options=Options(max_iter=1)).value
    assert job.final["value"] < start


def test_cancel_ends_the_process():
    job = SnapJob(_request(max_iter=400))
    job.cancel()
    assert not job.running and job.cancelled
    assert not job.alive
    assert job.poll() == [] or all(r["kind"] != "error" for r in job.poll())


def test_a_failing_request_reports_an_error():
    req = SnapRequest("flapper4", PAPER, "diamond", "speed", "torque",
                      np.array(Stroke.ellipse(np.array([2.5, 2.5]), np.array([0.5, 0.5]),
                                              n=48).samples), 20)  # outside the diamond
    job = SnapJob(req)
    _wait(job)
    assert job.final["kind"] == "error" and "admissible polygon" in job.final["message"]

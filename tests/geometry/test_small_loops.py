"""The best infinitesimal stroke in n dimensions (a generalised eigenvalue problem)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from geoflap.dynamics.displacement import net_motion
from geoflap.dynamics.torque import energy_cost, torque_effort
from geoflap.geometry.local_connection import curvature
from geoflap.geometry.reduction import reduce
from geoflap.geometry.small_loops import best_small_loop
from geoflap.model import ChainSpec, Link, model_from_spec


@pytest.fixture(scope="module")
def free4(tmp_path_factory):
    os.environ.setdefault("GEOFLAP_CACHE", str(tmp_path_factory.mktemp("cache")))
    links = (Link(1.0, 0.1), Link(0.8, 0.12, 0.05), Link(1.1, 0.1), Link(0.7, 0.06, 0.0, 1.5))
    return model_from_spec(ChainSpec(name="free4-uneven", links=links, frame="joint:2"))


def test_two_dimensional_case_is_the_curvature_over_the_metric():
    s0 = np.array([0.4, 1.1])
    best = best_small_loop("flapper4", s0)
    M = reduce("flapper4", s0).M
    assert best.sigma == pytest.approx(abs(float(curvature("flapper4", s0)[0]))
                                       / np.sqrt(np.linalg.det(M)), rel=1e-12)


@pytest.mark.parametrize("cost", ["energy", "torque"])
def test_no_random_plane_beats_the_best_one(free4, cost):
    s0 = np.array([0.3, -0.5, 0.6])
    best = best_small_loop(free4, s0, cost=cost, row="x", frame="joint:2")
    from geoflap.geometry.local_connection import curvature_components

    F = curvature_components(free4, s0, frame="joint:2")[..., 0]
    M = reduce(free4, s0).M
    G = M if cost == "energy" else M @ M

    def ratio(u, v):
        return abs(u @ F @ v) / (0.5 * (u @ G @ u + v @ G @ v))

    assert ratio(best.u, best.v) == pytest.approx(best.sigma, rel=1e-12)
    rng = np.random.default_rng(0)
    trials = [ratio(*rng.standard_normal((2, 3))) for _ in range(4000)]
    assert max(trials) <= best.sigma * (1 + 1e-12)
    assert max(trials) > 0.9 * best.sigma


def test_small_stroke_in_the_best_plane_moves_and_costs_as_predicted(free4):
    """D / E and D / W of an eps-stroke in the best plane approach their leading orders."""
    s0 = np.array([0.3, -0.5, 0.6])
    t = np.arange(64) / 64
    T = 1.0
    for cost, measure, power in (("energy", energy_cost, 2), ("torque", torque_effort, 4)):
        best = best_small_loop(free4, s0, cost=cost, row="x", frame="joint:2")
        errs = []
        for eps in (0.02, 0.01):
            loop = s0 + eps * (np.outer(np.cos(2 * np.pi * t), best.u)
                               + np.outer(np.sin(2 * np.pi * t), best.v))
            D = net_motion(free4, loop, frame="joint:2")[0]
            C = float(measure(free4, loop, T))
            w = 2 * np.pi / T
            # D = -pi eps^2 sign sigma, C = eps^2 w^power T (normalisation 1/2(uGu + vGv) = 1)
            predicted = -np.pi * best.sign * best.sigma / (w**power * T)
            errs.append(abs(D / C - predicted) / abs(predicted))
        assert errs[1] < errs[0] / 1.5 and errs[1] < 0.05, (cost, errs)

"""The frame change and optimal coordinates: exact connections removed, curvature covariance,
the transformation's derivatives, chain3's reduction, files."""

from __future__ import annotations

import coordinate_fields
import numpy as np
import pytest

from geoflap.coordinates import adapter
from geoflap.coordinates.domain import Box, ConvexPolygon
from geoflap.coordinates.frame_change import (
    ChangedFrame,
    ModelFrame,
    curvature,
    optimal_coordinates,
    optimal_frame,
)

RNG = np.random.default_rng(16)


@pytest.fixture
def gradient_frame():
    return coordinate_fields.gradient_frame()


@pytest.fixture
def gauge_frame():
    return coordinate_fields.gauge_frame()


@pytest.fixture
def gauge_frame_3d():
    return coordinate_fields.gauge_frame_3d()


@pytest.fixture
def curved_frame():
    return coordinate_fields.curved_frame()


def _norm_after(fr):
    return np.array(list(fr.info["norm_after"].values()))


def test_exact_gradient_connection_is_removed_entirely(gradient_frame):
    # A = (grad f_x, grad f_y, 0): both translation steps are plain Poisson problems; the
    # remainder falls geometrically with the degree (f is not a polynomial)
    box = Box.square(1.0)
    before = optimal_coordinates(gradient_frame, box, 4).info["norm_before"]
    errs = [np.abs(_norm_after(optimal_coordinates(gradient_frame, box, d))).max()
            for d in (6, 10, 14, 18)]
    assert before["x"] > 0.5 and before["y"] > 0.5 and before["beta"] == 0.0
    assert errs[-1] < 1e-9 and errs == sorted(errs, reverse=True)


@pytest.mark.parametrize("translation", ["poisson", "coupled"])
def test_pure_gauge_connection_is_removed_entirely(gauge_frame, translation):
    # A = -h0^-1 dh0 with rotation: SE(2)'s exact connection; the optimal frame removes it
    region = ConvexPolygon(((-1.0, -1.0), (1.2, -0.8), (1.0, 1.0), (-0.9, 1.1)))
    fr = optimal_coordinates(gauge_frame, region, 18, translation=translation)
    assert min(fr.info["norm_before"].values()) > 0.1
    assert _norm_after(fr).max() < 1e-8
    q = RNG.uniform(-0.8, 0.8, (20, 2))
    assert np.abs(fr.connection(q)).max() < 1e-7


@pytest.mark.slow
def test_three_dimensional_gauge_is_removed(gauge_frame_3d):
    fr = optimal_coordinates(gauge_frame_3d, Box.square(0.7, n=3), 10)
    assert min(fr.info["norm_before"].values()) > 0.05
    assert _norm_after(fr).max() < 1e-6


def test_curvature_is_covariant(curved_frame):
    # DA' = Ad_{h^-1} DA: checks the transformation (2) and its derivatives together
    fr = optimal_coordinates(curved_frame, Box.square(1.0), 10)
    q = RNG.uniform(-0.9, 0.9, (30, 2))
    F, Fp = curvature(curved_frame, q), curvature(fr, q)
    np.testing.assert_allclose(Fp, fr.change.adjoint_inverse(q, F), atol=1e-12)
    assert np.abs(Fp - F).max() > 1e-2


def test_transformed_derivative_against_differences(curved_frame):
    fr = optimal_coordinates(curved_frame, Box.square(1.0), 8)
    q = np.array([0.31, -0.42])
    _, dAp = fr.connection(q, derivative=True)
    h = 1e-6
    for j in range(2):
        e = np.eye(2)[j] * h
        fd = (fr.connection(q + e) - fr.connection(q - e)) / (2 * h)
        np.testing.assert_allclose(dAp[j], fd, atol=1e-8)


def test_chain3_covariance_and_reduction():
    fr = optimal_frame("chain3", Box.square(2.0))
    q = RNG.uniform(-1.9, 1.9, (40, 2))
    base = fr.base
    np.testing.assert_allclose(curvature(fr, q), fr.change.adjoint_inverse(q, curvature(base, q)),
                               atol=1e-12)
    before, after = fr.info["norm_before"], fr.info["norm_after"]
    for row in adapter.SE2_ROWS:
        assert after[row] < 0.4 * before[row]
    assert optimal_frame("chain3", Box.square(2.0)) is fr  # cached


def test_coupled_translation_never_worse_than_poisson(curved_frame):
    box = Box.square(1.0)
    poisson = optimal_coordinates(curved_frame, box, 10, translation="poisson")
    coupled = optimal_coordinates(curved_frame, box, 10, translation="coupled")
    for row in ("x", "y"):
        assert coupled.info["norm_after"][row] <= poisson.info["norm_after"][row] * (1 + 1e-12)
    assert coupled.info["norm_after"]["beta"] == pytest.approx(poisson.info["norm_after"]
                                                               ["beta"], rel=1e-12)


def test_frame_is_the_old_one_at_the_anchor(curved_frame):
    anchor = np.array([0.2, -0.3])
    fr = optimal_coordinates(curved_frame, Box.square(1.0), 8, anchor=anchor)
    np.testing.assert_allclose(fr.change.group(anchor), 0.0, atol=1e-14)


def test_save_load_round_trip(tmp_path):
    fr = optimal_coordinates(ModelFrame.of("chain3"), Box((-1.5, -1.0), (1.5, 2.0)), 6)
    path = fr.save(tmp_path / "frame.json")
    back = ChangedFrame.load(path)
    q = RNG.uniform(-1.0, 1.0, (5, 2))
    np.testing.assert_array_equal(back.connection(q), fr.connection(q))
    assert back.info["degree"] == 6


def test_outside_the_region_is_an_error():
    fr = optimal_frame("chain3", Box.square(1.0), degree=6)
    with pytest.raises(ValueError, match="outside the region"):
        fr.connection(np.array([1.5, 0.0]))


def test_abelian_frame_is_refused_with_the_choices():
    with pytest.raises(ValueError, match="'middle-se2'"):
        ModelFrame.of("flapper4", "middle")
    assert ModelFrame.of("flapper4").frame.name == "middle-se2"


def test_reduced_metric_option_runs_and_differs(curved_frame):
    box = Box.square(1.0)
    e = optimal_coordinates(curved_frame, box, 8)
    r = optimal_coordinates(curved_frame, box, 8, metric="reduced")
    assert np.abs(e.change.beta - r.change.beta).max() > 1e-3
    with pytest.raises(ValueError, match="metric must be one of"):
        optimal_coordinates(curved_frame, box, 8, metric="riemann")

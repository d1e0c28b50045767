"""Metric stretch: a flat metric is drawn isometrically; chain3's distortion is finite."""

from __future__ import annotations

import numpy as np
import pytest

from geoflap.coordinates.domain import Box
from geoflap.coordinates.frame_change import ModelFrame
from geoflap.coordinates.stretch import metric_stretch

CONST = np.array([[2.0, 0.7], [0.7, 1.0]])


def _const(q):
    return np.broadcast_to(CONST, q.shape[:-1] + (2, 2))


def _pullback(q):
    # M = Df^T Df for f(q) = (q0 + 0.3 q1^2, q1 + 0.2 sin q0): flat, not constant
    J = np.zeros(q.shape[:-1] + (2, 2))
    J[..., 0, 0] = 1.0
    J[..., 0, 1] = 0.6 * q[..., 1]
    J[..., 1, 0] = 0.2 * np.cos(q[..., 0])
    J[..., 1, 1] = 1.0
    return np.swapaxes(J, -1, -2) @ J


def test_constant_metric_is_an_isometry_from_a_wrong_start():
    s = metric_stretch(_const, Box((-1.0, -0.5), (1.0, 1.5)), n=15, start="identity")
    assert s.distortion()["max"] < 1e-12
    # and it is the linear map q -> L^T q up to a rigid motion: distances between far nodes
    q = np.stack(np.meshgrid(*s.axes, indexing="ij"), axis=-1).reshape(-1, 2)
    x = s.x.reshape(-1, 2)
    i, j = 0, len(q) - 1
    d = q[j] - q[i]
    assert np.linalg.norm(x[j] - x[i]) == pytest.approx(np.sqrt(d @ CONST @ d), rel=1e-12)


def test_flat_metric_distortion_falls_as_h_squared():
    box = Box.square(1.0)
    dist = [metric_stretch(_pullback, box, n=n).distortion() for n in (9, 17, 33)]
    for key in ("rms", "max"):
        d = np.array([x[key] for x in dist])
        orders = np.log2(d[:-1] / d[1:])
        assert np.all(orders > 1.8), (key, d, orders)
    assert all(x["folded"] == 0.0 for x in dist)


def test_stretched_map_interpolates_the_nodes():
    s = metric_stretch(_pullback, Box.square(1.0), n=11)
    q = np.array([s.axes[0][3], s.axes[1][7]])
    np.testing.assert_allclose(s.map(q), s.x[3, 7], atol=1e-12)
    with pytest.raises(ValueError, match="stretched box"):
        s.map(np.array([1.5, 0.0]))


def test_chain3_metric_is_curved():
    s = metric_stretch(ModelFrame.of("chain3").metric, Box.square(1.0), n=13)
    dist = s.distortion()
    assert 1e-4 < dist["rms"] < 0.2 and dist["folded"] == 0.0  # curved, but drawable

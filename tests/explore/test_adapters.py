"""The explorer's adapters: live numbers against the evaluator, stroke files, the lab
motion against the displacement curve, uploads that must fail with a message."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("panel", reason="the explorer needs the 'explore' extra (panel, bokeh)")

from geoflap.dynamics import evaluate  # noqa: E402
from geoflap.explore import adapters  # noqa: E402
from geoflap.stroke import Stroke  # noqa: E402


def _controls(model: str) -> np.ndarray:
    if model == "flapper4":
        return adapters.ellipse_controls((0.8, 0.7), (0.7, 0.5), 0.3, 16)
    return adapters.ellipse_controls((0.2, -0.1), (1.1, 0.8), 0.4, 16)


def test_controls_are_samples_of_the_live_stroke():
    ctrl = _controls("flapper4")
    fine = adapters.stroke_from_controls(ctrl, period=2.0)
    assert fine.n == adapters.LIVE_SAMPLES and fine.period == 2.0
    # the control points at k T/K are samples of the fine stroke (every 16th)
    np.testing.assert_allclose(fine.samples[:: adapters.LIVE_SAMPLES // 16], ctrl, atol=1e-13)
    # and sampling the interpolant at K times gives them back
    np.testing.assert_allclose(adapters.controls_from_stroke(fine, 16), ctrl, atol=1e-13)


def test_flapper_numbers_are_the_evaluators():
    s = adapters.setting("flapper4")
    coarse = Stroke(_controls("flapper4"), 1.5)
    n = adapters.live_numbers(s, coarse)
    fine = coarse.resampled(256)
    e = evaluate("flapper4", fine.samples, 1.5)
    assert n.D == float(e.D) and n.W == float(e.W) and n.E == float(e.E)
    assert n.delta == pytest.approx(float(e.delta), rel=1e-14)
    assert n.net is None  # abelian frame: the motion is D along the axis
    # the speed objective U^3 W_1 / D^4 with W_1 = W(T = 1) = W(T) T^3
    w1 = float(evaluate("flapper4", fine.samples, 1.0).W)
    assert n.speed == pytest.approx(w1 / n.D**4, rel=1e-12)
    assert n.admissible and n.collision_free and n.margin > 0


def test_chain3_numbers_agree_with_the_evaluator():
    """SE(2) holonomy with fewer steps on the control points against evaluate's."""
    s = adapters.setting("chain3")
    coarse = Stroke(_controls("chain3"))
    n = adapters.live_numbers(s, coarse)
    e = evaluate("chain3", coarse.resampled(256).samples)
    assert n.D == pytest.approx(float(e.D), rel=1e-8)
    assert n.W == pytest.approx(float(e.W), rel=1e-12)
    assert n.E == pytest.approx(float(e.E), rel=1e-12)
    assert n.net is not None and n.net[0] == n.D  # chain3 swims along x of the middle link
    assert n.net[2] == pytest.approx(float(e.net_rotation), abs=1e-8)


def test_reversal_flips_D_and_keeps_costs():
    s = adapters.setting("flapper4")
    st = Stroke(_controls("flapper4"))
    a, b = adapters.live_numbers(s, st), adapters.live_numbers(s, st.reversed())
    assert b.D == pytest.approx(-a.D, rel=1e-12)
    assert b.W == pytest.approx(a.W, rel=1e-12)
    assert a.area > 0 > b.area


def test_degenerate_stroke_has_infinite_delta():
    s = adapters.setting("flapper4")
    t = np.arange(16) / 16
    segment = np.stack([0.5 + 0.4 * np.cos(2 * np.pi * t), 0.3 + 0.2 * np.cos(2 * np.pi * t)],
                       axis=-1)  # a segment traced out and back
    n = adapters.live_numbers(s, Stroke(segment))
    assert n.degenerate and math.isinf(n.delta) and math.isinf(n.speed)


def test_outside_polygon_is_reported_continuously():
    s = adapters.setting("flapper4")
    n = adapters.live_numbers(s, Stroke(adapters.ellipse_controls((1.5, 1.5), (0.6, 0.6), 0, 16)))
    assert not n.admissible
    # the farthest sample of the circle is 0.6 sqrt(2) beyond the edge line's corner value
    expect = (3.0 + 0.6 * math.sqrt(2) - math.pi) / math.sqrt(2)
    assert n.violation == pytest.approx(expect, rel=1e-3)
    assert n.margin == pytest.approx(-n.violation, rel=1e-12)


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_stroke_files_round_trip(suffix):
    st = Stroke(_controls("chain3"), 0.75)
    back = adapters.load_stroke_bytes(f"mine{suffix}", adapters.stroke_file_bytes(st, suffix))
    assert back == st


@pytest.mark.parametrize("name, data, words", [
    ("bad.csv", b"theta1,theta2\n0.1,0.2\n0.3,oops\n", "not a number"),
    ("bad.csv", b"alpha1,alpha2,alpha3\n1,2,3\n", "missing column"),
    ("bad.csv", b"theta1,theta2\n" + b"".join(b"%g,nan\n" % k for k in range(10)), "finite"),
    ("bad.json", b"{not json", "not valid JSON"),
    ("bad.json", b'{"theta1": [1, 2], "theta2": [1]}', "theta1 has 2"),
    ("bad.txt", b"theta1,theta2\n", "unknown stroke file type"),
    ("bad.csv", b"\xff\xfe\x00binary", "UTF-8"),
    ("few.csv", b"theta1,theta2\n0,1\n1,0\n", "at least"),
])
def test_bad_uploads_raise_a_message(name, data, words):
    with pytest.raises(ValueError, match=words) as err:
        adapters.load_stroke_bytes(name, data)
    assert "/tmp" not in str(err.value)  # the temporary path is not shown to the user


def test_swim_matches_the_displacement_curve_and_repeats():
    s = adapters.setting("flapper4")
    st = Stroke(_controls("flapper4"))
    sw = adapters.swim(s, st, strokes=3, steps=16)
    t, one = adapters.displacement_one_stroke(s, st)
    per = one.shape[0] - 1
    np.testing.assert_allclose(sw.forward[: per + 1], one, atol=1e-12)
    D = adapters.live_numbers(s, st).D
    # after each stroke the middle joint has moved D further along the axis
    np.testing.assert_allclose(sw.forward[per::per], D * np.arange(1, 4), rtol=1e-8)
    # the body repeats its shape every stroke: links displaced by (0, D)
    np.testing.assert_allclose(sw.links[16, :, :2] - sw.links[0, :, :2], [[0.0, D]] * 4,
                               atol=1e-8)
    np.testing.assert_allclose(sw.shapes[16], sw.shapes[0], atol=1e-12)


def test_chain3_swim_is_rigidly_repeated():
    s = adapters.setting("chain3")
    st = Stroke(_controls("chain3"))
    sw = adapters.swim(s, st, strokes=2, steps=12)
    # distances between link centres are the same one stroke later (a rigid motion)
    d0 = np.linalg.norm(sw.links[0, :, None, :2] - sw.links[0, None, :, :2], axis=-1)
    d1 = np.linalg.norm(sw.links[12, :, None, :2] - sw.links[12, None, :, :2], axis=-1)
    np.testing.assert_allclose(d1, d0, atol=1e-10)
    assert sw.tips.shape[1:] == (2, 2)

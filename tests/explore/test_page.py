"""The explorer page without a browser: its widgets driven from Python, its numbers checked
against the evaluator, bad input turned into a message."""

from __future__ import annotations

import io
import re
import zipfile

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("panel", reason="the explorer needs the 'explore' extra (panel, bokeh)")

from geoflap.dynamics import evaluate  # noqa: E402
from geoflap.explore import adapters  # noqa: E402
from geoflap.explore.page import Explorer  # noqa: E402
from geoflap.stroke import Stroke  # noqa: E402


def _shown(ex: Explorer, key: str) -> float:
    m = re.search(rf"id='num-{key}'>([^<]+)<", ex.numbers.object)
    assert m, f"no {key} in the numbers"
    return float(m.group(1))


def _page_D(ex: Explorer) -> float:
    return float(evaluate(ex.setting.model, ex.stroke().resampled(256).samples,
                          ex.stroke().period).D)


@pytest.fixture(scope="module")
def ex():
    return Explorer("flapper4")


def test_start_numbers_are_the_evaluators(ex):
    D = _page_D(ex)
    assert _shown(ex, "D") == float(f"{D:.6g}") and D > 0
    assert ex.history[0]["row"]["source"] == "start: ellipse"


def test_moving_a_control_point_like_the_draw_tool(ex):
    d = dict(ex.v.ctrl_src.data)
    x = list(d["x"])
    x[3] += 0.2
    ex.v.ctrl_src.data = dict(x=x, y=list(d["y"]))  # what PointDrawTool sends
    assert ex.controls[3, 0] == pytest.approx(x[3])
    assert _shown(ex, "D") == float(f"{_page_D(ex):.6g}")
    assert ex.history[-1]["row"]["source"] == "edit"


def test_reverse_flips_D(ex):
    before = _shown(ex, "D")
    ex.w_reverse.clicks += 1
    assert _shown(ex, "D") == pytest.approx(-before, rel=1e-5)
    ex.w_reverse.clicks += 1
    assert _shown(ex, "D") == pytest.approx(before, rel=1e-5)


def test_bad_upload_is_a_message_and_keeps_the_stroke(ex):
    before = ex.controls.copy()
    ex.w_upload.filename = "broken.csv"
    ex.w_upload.value = b"theta1,theta2\n0.1,0.2\n0.3,oops\n"
    assert ex.message.visible
    assert "Could not load broken.csv" in ex.message.object
    assert "oops" in ex.message.object and "Traceback" not in ex.message.object
    np.testing.assert_array_equal(ex.controls, before)


def test_long_upload_is_resampled_with_a_note(ex):
    st = Stroke.ellipse(np.array([0.6, 0.9]), np.array([0.5, 0.3]), 0.4, n=256)
    ex.w_upload.filename = "long.csv"
    ex.w_upload.value = adapters.stroke_file_bytes(st, ".csv")
    assert not ex.message.visible
    assert ex.controls.shape == (64, 2)
    assert "resampled from 256 samples to 64" in ex.snap_status.object
    # an ellipse has one harmonic: 64 points carry it exactly
    assert _shown(ex, "D") == float(f"{float(evaluate('flapper4', st.samples).D):.6g}")


def test_smoothing_to_one_harmonic_gives_an_ellipse(ex):
    ex.w_smooth.value = 1
    ex.w_smooth_apply.clicks += 1
    st = ex.stroke()
    mean, a, b = st.fourier_coefficients(st.n // 2)
    assert np.abs(a[1:]).max() < 1e-12 and np.abs(b[1:]).max() < 1e-12


def test_history_exports(ex):
    frame = pd.read_csv(io.BytesIO(ex._history_csv().getvalue()))
    assert len(frame) == len(ex.history) and {"D", "W", "delta", "speed"} <= set(frame)
    # full precision in the CSV: the edit row's D is the evaluator's
    last = ex.history[-1]
    st = Stroke(last["controls"], last["period"])
    assert frame["D"].iloc[-1] == pytest.approx(float(evaluate("flapper4",
                                                                st.resampled(256).samples).D),
                                                rel=1e-12)
    with zipfile.ZipFile(io.BytesIO(ex._history_zip().getvalue())) as zf:
        names = zf.namelist()
        assert len(names) == len(ex.history)
        back = adapters.load_stroke_bytes(names[-1], zf.read(names[-1]))
    assert back == st


def test_other_frame_shows_the_net_motion():
    ex = Explorer("flapper4", frame="link3")
    assert "num-x" in ex.numbers.object and "num-beta" in ex.numbers.object
    # the net motion in the inner-link frame has the length of D (a conjugate translation)
    x, y = _shown(ex, "x"), _shown(ex, "y")
    assert np.hypot(x, y) == pytest.approx(abs(_shown(ex, "D")), rel=1e-4)
    assert abs(_shown(ex, "beta")) < 1e-6  # symmetric strokes do not turn


def test_switching_model_and_layer():
    ex = Explorer("flapper4")
    ex.w_model.value = "chain3"
    assert ex.setting.model.name == "chain3" and ex.w_row.options == ["x", "y", "beta"]
    assert _shown(ex, "D") == pytest.approx(float(evaluate(
        "chain3", ex.stroke().resampled(256).samples).D), rel=1e-5)
    ex.w_layer.value = ex.w_layer.options[1]
    assert "small-stroke" in ex.v.map_fig.title.text
    ex.w_row.value = "beta"
    ex.w_layer.value = ex.w_layer.options[0]
    assert "(beta)" in ex.v.map_fig.title.text


def test_bad_setting_is_refused():
    with pytest.raises(ValueError, match="unknown frame"):
        Explorer("flapper4", frame="nope")
    with pytest.raises(ValueError, match="unknown model"):
        Explorer("nope")


def test_app_is_a_servable_panel_object():
    """What a notebook cell shows: the layout renders to a Bokeh document with the views."""
    from bokeh.document import Document

    from geoflap.explore import app

    layout = app(model="chain3")
    doc = Document()
    root = layout.get_root(doc)
    doc.add_root(root)
    for name in ("shape-space", "control-points", "swimmer", "displacement", "tips"):
        assert doc.get_model_by_name(name) is not None, name


def test_snap_refuses_a_start_outside_the_polygon():
    ex = Explorer("flapper4")
    ex.w_centre1.value, ex.w_centre2.value = 2.0, 2.0
    ex.w_ellipse.clicks += 1
    ex.w_snap.clicks += 1
    assert ex.job is None and ex.message.visible
    assert "leave the polygon" in ex.message.object

"""The explorer end to end in headless Chromium (Debian's package, driven by Playwright).

The server is ``geoflap explore`` in a child process on a free loopback port. The tests
drag a control point with the mouse and compare the displayed ``D`` with
:func:`geoflap.dynamics.evaluate` on the stroke the page now holds, upload bad files, and
save a screenshot and the measured edit-to-numbers latency under ``results/test-artefacts``.
"""

from __future__ import annotations

import json
import re
import time

import numpy as np
import pytest

pytest.importorskip("panel", reason="the explorer needs the 'explore' extra (panel, bokeh)")
pytest.importorskip("playwright", reason="the browser tests need the playwright package "
                    "(in the test extra)")
from browser import ARTEFACTS, browser, chromium_path, explorer_server  # noqa: E402

from geoflap.dynamics import evaluate  # noqa: E402
from geoflap.stroke import Stroke  # noqa: E402

pytestmark = [
    pytest.mark.skipif(chromium_path() is None,
                       reason="no Chromium installed (Debian: apt-get install chromium; "
                              ".ci/run installs it)"),
    pytest.mark.slow,
    pytest.mark.timeout(600),
]

LOAD_TIMEOUT = 120_000  # ms: the machine may be loaded

_POINT_JS = """(i) => {
  const doc = Bokeh.documents[0];
  const view = Bokeh.index.find_one(doc.get_model_by_name('shape-space'));
  const src = doc.get_model_by_name('control-points');
  const rect = view.canvas_view.el.getBoundingClientRect();
  return {x: src.data.x[i], y: src.data.y[i],
          px: rect.left + view.frame.x_scale.compute(src.data.x[i]),
          py: rect.top + view.frame.y_scale.compute(src.data.y[i])};
}"""
_CONTROLS_JS = """() => {
  const src = Bokeh.documents[0].get_model_by_name('control-points');
  return [Array.from(src.data.x), Array.from(src.data.y)];
}"""
# Times the next change of the numbers after a pointer release, in the page's own clock.
_WATCH_JS = """(el) => {
  const root = el.getRootNode();
  const before = el.textContent;
  window.__gf = {up: null, changed: null};
  window.addEventListener('pointerup', () => { window.__gf.up = performance.now(); },
                          {capture: true, once: true});
  const obs = new MutationObserver(() => {
    const now = root.querySelector('#num-D');
    if (now && now.textContent !== before && window.__gf.changed === null) {
      window.__gf.changed = performance.now(); obs.disconnect();
    }
  });
  obs.observe(root, {subtree: true, childList: true, characterData: true});
}"""


@pytest.fixture(scope="module")
def ctx():
    """One headless Chromium (fresh profile) for the module."""
    with browser() as context:
        yield context


@pytest.fixture(scope="module")
def flapper_page(ctx):
    with explorer_server() as (url, proc, log):
        page = ctx.new_page()
        page.goto(url)
        page.wait_for_selector("#num-D", timeout=LOAD_TIMEOUT)
        yield page, url, proc, ctx


def _shown(page, key: str) -> float:
    return float(page.locator(f"#num-{key}").inner_text())


def _drag(page, index: int, dx: float, dy: float) -> dict:
    """Drag control point ``index`` by (dx, dy) pixels; returns the latency record (ms).

    Bokeh reads a pointer held still for a moment as a "press", not a drag; on a loaded
    machine the browser may see the first move that late, and the point stays put. Such a
    try (the point did not move) is repeated, up to three times.
    """
    for _ in range(3):
        p = page.evaluate(_POINT_JS, index)
        page.locator("#num-D").evaluate(_WATCH_JS)
        page.mouse.move(p["px"], p["py"])
        page.mouse.down()
        page.mouse.move(p["px"] + dx / 2, p["py"] + dy / 2)
        page.mouse.move(p["px"] + dx, p["py"] + dy, steps=2)
        page.mouse.up()
        moved = page.evaluate(_POINT_JS, index)
        if (moved["x"], moved["y"]) == (p["x"], p["y"]):
            page.wait_for_timeout(300)
            continue
        page.wait_for_function("() => window.__gf.changed !== null", timeout=60_000)
        rec = page.evaluate("() => window.__gf")
        return {"latency_ms": rec["changed"] - rec["up"], "from": [p["x"], p["y"]]}
    raise AssertionError(f"control point {index} could not be dragged in three tries")


def _page_stroke(page) -> Stroke:
    x, y = page.evaluate(_CONTROLS_JS)
    return Stroke(np.column_stack([x, y]), 1.0)  # the page's period T is left at 1


def _same_to_display(shown: float, value: float) -> None:
    # six significant digits are shown
    assert shown == pytest.approx(value, rel=6e-6, abs=1e-12)


def test_page_loads_and_map_renders(flapper_page):
    page, *_ = flapper_page
    info = page.evaluate("""() => {
      const doc = Bokeh.documents[0];
      const p = doc.get_model_by_name('shape-space');
      const img = p.renderers.find(r => r.glyph.type === 'Image'
                                   || r.glyph.constructor.name === 'Image');
      const im = img.data_source.data.image[0];
      const flat = Array.from(im.length ? im : []);
      return {title: p.title.text, n: flat.length};
    }""")
    assert "curvature" in info["title"] and info["n"] > 100 * 100
    # the canvas really shows colours (not a blank plot): many distinct pixel values
    png = page.locator(".bk-Canvas, canvas").first.screenshot()
    from io import BytesIO

    from PIL import Image

    pixels = np.asarray(Image.open(BytesIO(png)).convert("RGB")).reshape(-1, 3)
    assert len(np.unique(pixels, axis=0)) > 500
    _same_to_display(_shown(page, "D"), float(evaluate(
        "flapper4", _page_stroke(page).resampled(256).samples).D))


def test_moving_a_control_point_updates_D_to_the_evaluators(flapper_page):
    page, *_ = flapper_page
    before = _shown(page, "D")
    latencies, compute = [], []
    for i, (dx, dy) in enumerate([(40, -25), (-30, 35), (25, 25), (-20, -30), (35, 10)] * 2):
        rec = _drag(page, (3 * i) % 16, dx, dy)
        latencies.append(rec["latency_ms"])
        compute.append([_shown(page, "wall"), _shown(page, "cpu")])
        stroke = _page_stroke(page)
        assert not np.allclose(stroke.samples[(3 * i) % 16], rec["from"])  # it moved
        e = evaluate("flapper4", stroke.resampled(256).samples, stroke.period)
        _same_to_display(_shown(page, "D"), float(e.D))
        _same_to_display(_shown(page, "W"), float(e.W))
    assert _shown(page, "D") != before
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    _save_latency("flapper4", latencies, compute)


def _save_latency(model: str, latencies: list[float], compute: list[list[float]]) -> None:
    """Browser latency (pointer release to new D in the page) and the server's compute time
    of the numbers (wall, CPU), with the machine's load, as a test artefact."""
    import os

    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    wall, cpu = np.array(compute).T
    out = {"model": model, "samples": 256, "load_average": os.getloadavg()[0],
           "cores": os.cpu_count(), "latency_ms": latencies,
           "median_latency_ms": float(np.median(latencies)),
           "median_numbers_wall_ms": float(np.median(wall)),
           "median_numbers_cpu_ms": float(np.median(cpu))}
    (ARTEFACTS / f"latency-{model}.json").write_text(json.dumps(out, indent=1) + "\n")
    print(f"{model}: edit-to-numbers latency (ms) {np.round(latencies, 1).tolist()}; numbers "
          f"computed in {np.median(wall):.1f} ms wall, {np.median(cpu):.1f} ms CPU; load "
          f"{out['load_average']:.1f}")


def test_switching_the_map_layer_keeps_the_page_live(flapper_page):
    page, *_ = flapper_page
    title = """() => Bokeh.documents[0].get_model_by_name('shape-space').title.text"""
    page.get_by_role("button", name="small-stroke δ₀").click()
    page.wait_for_function(f"() => ({title})().includes('small-stroke')", timeout=120_000)
    _drag(page, 5, 20, 20)  # the numbers still follow the edits
    stroke = _page_stroke(page)
    _same_to_display(_shown(page, "D"), float(evaluate(
        "flapper4", stroke.resampled(256).samples).D))
    page.get_by_role("button", name="curvature F").click()
    page.wait_for_function(f"() => ({title})().includes('curvature')", timeout=120_000)


def test_screenshot_of_the_main_view(flapper_page):
    page, *_ = flapper_page
    before = page.locator("#num-D").inner_text()
    page.get_by_role("button", name="New ellipse").click()
    for _ in range(300):  # the new ellipse's numbers
        if page.locator("#num-D").inner_text() != before:
            break
        time.sleep(0.1)
    time.sleep(2.0)  # let the swimmer views follow
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    path = ARTEFACTS / "explorer-main.png"
    page.screenshot(path=str(path), full_page=True)
    assert path.stat().st_size > 50_000


@pytest.mark.parametrize("name, data, words", [
    ("broken.csv", b"theta1,theta2\n0.1,0.2\n0.3,oops\n", "is not a number"),
    ("nan.csv", b"theta1,theta2\n" + b"".join(b"%g,nan\n" % k for k in range(10)), "finite"),
    ("other-model.csv", b"alpha1,alpha2,alpha3\n0,0,0\n", "missing column"),
    ("stroke.txt", b"hello", "unknown stroke file type"),
])
def test_bad_upload_shows_a_message_and_the_server_goes_on(flapper_page, name, data, words):
    page, url, proc, ctx = flapper_page
    d_before = page.locator("#num-D").inner_text()
    page.locator("input[type=file]").set_input_files(
        files=[{"name": name, "mimeType": "text/plain", "buffer": data}])
    alert = page.locator("#gf-message")
    alert.filter(has_text=words).wait_for(state="visible", timeout=60_000)
    text = alert.inner_text()
    assert "Could not load" in text and "Traceback" not in text
    assert page.locator("#num-D").inner_text() == d_before  # the stroke is unchanged
    assert proc.poll() is None
    # another page is served meanwhile, and this one still computes
    other = ctx.new_page()
    try:
        other.goto(url)
        other.wait_for_selector("#num-D", timeout=LOAD_TIMEOUT)
    finally:
        other.close()
    _drag(page, 1, 15, -15)
    stroke = _page_stroke(page)
    _same_to_display(_shown(page, "D"), float(evaluate(
        "flapper4", stroke.resampled(256).samples).D))
    assert not alert.is_visible()  # the next good edit clears the message


def test_good_upload_replaces_the_stroke(flapper_page, tmp_path):
    page, *_ = flapper_page
    st = Stroke.ellipse(np.array([0.5, 0.9]), np.array([0.6, 0.4]), 0.2, n=24)
    path = st.save(tmp_path / "mine.csv")
    page.locator("input[type=file]").set_input_files(str(path))
    page.wait_for_function("""() => Bokeh.documents[0].get_model_by_name('control-points')
                                   .data.x.length === 24""", timeout=60_000)
    e = evaluate("flapper4", st.resampled(256).samples)
    for _ in range(100):
        if abs(_shown(page, "D") - float(e.D)) <= 6e-6 * abs(float(e.D)):
            break
        time.sleep(0.1)
    _same_to_display(_shown(page, "D"), float(e.D))


def test_snap_to_optimum_and_cancel(flapper_page):
    page, *_ = flapper_page
    page.get_by_role("button", name="New ellipse").click()
    page.get_by_role("button", name="Snap to optimum").click()
    page.get_by_role("button", name="Cancel").click()
    page.locator("#gf-snap").filter(has_text="Cancelled").wait_for(timeout=60_000)
    page.get_by_role("button", name="Snap to optimum").click()
    status = page.locator("#gf-snap").filter(has_text="iterations (")
    status.wait_for(timeout=300_000)
    text = status.inner_text()
    assert "converged" in text or "iteration limit" in text or "degenerate" in text
    stroke = _page_stroke(page)
    assert stroke.n == 48  # the optimiser's nodes are the control points now
    e = evaluate("flapper4", stroke.resampled(256).samples)
    _same_to_display(_shown(page, "D"), float(e.D))
    # the page's speed objective is the interpolant's, U^3 W_1 / D^4 at U = 1, T = 1
    _same_to_display(_shown(page, "speed"), float(e.W) / float(e.D) ** 4)
    # the optimiser reports its value on its 48 nodes: close to the interpolant's, not equal
    # (the optimum turns sharply at the diamond's corner, between nodes)
    reported = float(re.search(r"objective ([0-9.e+-]+) on the optimiser", text).group(1))
    assert reported == pytest.approx(_shown(page, "speed"), rel=0.05)
    time.sleep(2.0)
    page.screenshot(path=str(ARTEFACTS / "explorer-optimum.png"), full_page=True)


def test_chain3_drag_matches_the_evaluator(ctx):
    with explorer_server("--model", "chain3") as (url, _proc, _log):
        page = ctx.new_page()
        page.goto(url)
        page.wait_for_selector("#num-D", timeout=LOAD_TIMEOUT)
        latencies, compute = [], []
        for i in range(4):
            latencies.append(_drag(page, 4 * i, 30, -20)["latency_ms"])
            compute.append([_shown(page, "wall"), _shown(page, "cpu")])
            stroke = _page_stroke(page)
            e = evaluate("chain3", stroke.resampled(256).samples)
            _same_to_display(_shown(page, "D"), float(e.D))
            _same_to_display(_shown(page, "beta"), float(e.net_rotation))
        _save_latency("chain3", latencies, compute)
        page.screenshot(path=str(ARTEFACTS / "explorer-chain3.png"), full_page=True)

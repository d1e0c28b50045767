"""The explorer page (Panel + Bokeh): shape space, an editable stroke, live numbers, the
swimmer.

One :class:`Explorer` per page (browser tab or notebook cell). Its state is the setting
(model, frame, parameters, polygon) and the control points of the stroke; every view is
derived from them through :mod:`geoflap.explore.adapters`.

Order of work after an edit: the live numbers and the loop are recomputed and sent at once,
as one message (:func:`geoflap.explore.adapters.live_numbers`); the history row follows on
the next tick of the event loop, and the lab-frame motion, tip paths and displacement are
computed in a worker thread and shown when ready (a result overtaken by a newer edit is
dropped), so they never delay the numbers. The optimiser runs in a child process
(:mod:`geoflap.explore.snap`).
Every callback is guarded: an error becomes a message in the page, never a traceback, and
the server goes on serving.
"""

from __future__ import annotations

import functools
import html
import io
import logging
import math
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pandas as pd
import panel as pn

from geoflap.explore import adapters, views
from geoflap.explore.snap import SnapJob, SnapRequest
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import MODELS

log = logging.getLogger("geoflap.explore")

#: Control-point counts offered (the stroke is their trigonometric interpolant).
CONTROL_COUNTS = (8, 12, 16, 24, 32, 48, 64)
#: Largest number of control points taken over from an uploaded stroke.
MAX_CONTROLS = 64
POLYGONS = ("diamond", "thin")
LAYERS = ("curvature F", "small-stroke δ₀")
#: Map grid points per axis.
MAP_N = 161
#: Time ticks drawn on the loop (equal steps in time: their spacing shows the speed).
TICKS = 24
#: Animation frames per stroke.
STEPS = 48
#: Optimiser nodes (its default discretisation).
SNAP_NODES = 48
#: History rows kept.
MAX_HISTORY = 500
#: The first ellipse shown ``(centre, radii)``: one that swims (a centred circle gives the
#: symmetric flapper D = 0), inside the diamond and free of collisions.
START_ELLIPSE = {"flapper4": ((0.8, 0.8), (0.7, 0.7))}
DEFAULT_ELLIPSE = ((0.0, 0.0), (1.0, 1.0))

class PageError(Exception):
    """A problem to show in the page (its text is the message)."""


class Explorer:
    """One explorer page. ``layout`` is the servable Panel object."""

    def __init__(self, model: str = "flapper4", frame: str | None = None,
                 params: LinkParams = PAPER, polygon: str = "diamond",
                 stroke: str | None = None, controls: int = 16) -> None:
        self.model_spec = model
        self.params = params
        self.setting = adapters.setting(model, frame, params, polygon)
        self.row = self._default_row()
        self.job: SnapJob | None = None
        self._poller = None
        self._generation = 0
        self._quiet = False
        self.history: list[dict[str, Any]] = []
        self._layers: dict[tuple, np.ndarray] = {}
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="geoflap-motion")
        self._build_widgets(controls)
        self._build_figures()
        if stroke is not None:
            loaded = adapters.load_stroke_bytes(str(stroke), _read(stroke))
            self._take_stroke(loaded, f"file {stroke}")
        else:
            self._new_ellipse(record="start: ellipse")
        self.layout = self._build_layout()

    # ------------------------------------------------------------------ setting
    def _default_row(self) -> str:
        m, fr = self.setting.model, self.setting.frame
        fwd_frame, fwd_row = m.forward_frame()
        return fwd_frame.rows[fwd_row] if fr.name == fwd_frame.name else fr.rows[0]

    def _layer(self, kind: str, s: adapters.Setting | None = None,
               row: str | None = None) -> np.ndarray:
        """A map layer (cached): ``curvature`` (of ``row``), ``small``, ``inside``, ``free``."""
        s = self.setting if s is None else s
        row = self.row if row is None else row
        key = self._layer_key(kind, s, row)
        if key not in self._layers:
            if kind == "curvature":
                value = adapters.curvature_layer(s, row, MAP_N)
            elif kind == "small":
                value = adapters.small_stroke_layer(s, MAP_N)
            elif kind == "inside":
                value = adapters.inside_layer(s, MAP_N)
            else:
                value = adapters.collision_layer(s, MAP_N)
            self._layers[key] = value
        return self._layers[key]

    @staticmethod
    def _layer_key(kind: str, s: adapters.Setting, row: str) -> tuple:
        # the polygon matters to the grid's extent; the row only to the curvature
        return (kind, s.model.name, s.frame.name if kind == "curvature" else "",
                row if kind == "curvature" else "", s.polygon_text)

    # ------------------------------------------------------------------ widgets
    def _build_widgets(self, controls: int) -> None:
        s = self.setting
        names = sorted(set(MODELS) | {self.model_spec})
        self.w_model = pn.widgets.Select(label="Model", options=names, value=self.model_spec)
        self.w_frame = pn.widgets.Select(label="Frame", options=list(s.model.frames),
                                         value=s.frame.name)
        self.w_row = pn.widgets.Select(label="Curvature row", options=list(s.frame.rows),
                                       value=self.row)
        self.w_layer = pn.widgets.RadioButtonGroup(label="Map layer", options=list(LAYERS),
                                                   value=LAYERS[0], color="light")
        polygons = list(POLYGONS) + ([s.polygon_text] if s.polygon_text not in POLYGONS else [])
        self.w_polygon = pn.widgets.Select(label="Admissible polygon", options=polygons,
                                           value=s.polygon_text)
        self.w_collisions = pn.widgets.Checkbox(label="shade link collisions", value=True)
        (c1, c2), (r1, r2) = START_ELLIPSE.get(s.model.name, DEFAULT_ELLIPSE)
        self.w_centre1 = pn.widgets.FloatInput(label="centre 1", value=c1, step=0.1, width=90)
        self.w_centre2 = pn.widgets.FloatInput(label="centre 2", value=c2, step=0.1, width=90)
        self.w_r1 = pn.widgets.FloatInput(label="radius 1", value=r1, step=0.1, width=90)
        self.w_r2 = pn.widgets.FloatInput(label="radius 2", value=r2, step=0.1, width=90)
        self.w_tilt = pn.widgets.FloatInput(label="tilt (rad)", value=0.0, step=0.1, width=90)
        self.w_controls = pn.widgets.Select(label="Control points", options=list(CONTROL_COUNTS),
                                            value=controls if controls in CONTROL_COUNTS
                                            else 16, width=90)
        self.w_period = pn.widgets.FloatInput(label="Period T", value=1.0, step=0.1, start=1e-3,
                                              width=90)
        self.w_ellipse = pn.widgets.Button(label="New ellipse", color="primary")
        self.w_reverse = pn.widgets.Button(label="Reverse", color="default")
        self.w_smooth = pn.widgets.IntSlider(label="Keep harmonics", start=1, end=8, value=8)
        self.w_smooth_apply = pn.widgets.Button(label="Smooth", color="default")
        self.w_upload = pn.widgets.FileInput(accept=".csv,.json", multiple=False,
                                             label="stroke file")
        self.w_objective = pn.widgets.Select(label="Objective", options=list(adapters.OBJECTIVES),
                                             value="speed", width=110)
        self.w_cost = pn.widgets.Select(label="Cost", options=list(adapters.COSTS),
                                        value="torque", width=110)
        self.w_snap = pn.widgets.Button(label="Snap to optimum", color="success")
        self.w_cancel = pn.widgets.Button(label="Cancel", color="warning", disabled=True)
        self.w_progress = pn.indicators.Progress(label="optimiser", value=0, max=200,
                                                 bar_color="success", visible=False,
                                                 sizing_mode="stretch_width")
        self.snap_status = pn.pane.HTML("", sizing_mode="stretch_width", stylesheets=[views.CSS])
        self.message = pn.pane.HTML("", visible=False, stylesheets=[views.CSS],
                                    sizing_mode="stretch_width")
        self.numbers = pn.pane.HTML("", css_classes=["gf-numbers"], stylesheets=[views.CSS],
                                    sizing_mode="stretch_width")
        self.w_strokes = pn.widgets.IntSlider(label="Strokes shown", start=1, end=6, value=2)
        self.player = pn.widgets.Player(label="time", start=0, end=2 * STEPS, value=0,
                                        interval=70, loop_policy="loop",
                                        show_loop_controls=False, width=380)
        self.history_table = pn.widgets.Tabulator(
            pd.DataFrame(), height=220, sizing_mode="stretch_width", show_index=False,
            disabled=True, selectable=1, layout="fit_data_fill",
            widths={"source": 190, "#": 50, "K": 50, "period": 90, "violation": 110,
                    "admissible": 125, "collision_free": 140,
                    **{c: 100 for c in ("D", "W", "E", "delta", "speed", "x", "y", "beta")}})
        self.w_restore = pn.widgets.Button(label="Restore selected", color="default")
        self.w_csv = pn.widgets.FileDownload(callback=self._history_csv, filename="history.csv",
                                             label="History as CSV")
        self.w_zip = pn.widgets.FileDownload(callback=self._history_zip,
                                             filename="strokes.zip",
                                             label="History strokes (.zip)")
        self.w_current = pn.widgets.FileDownload(callback=self._current_csv,
                                                 filename="stroke.csv",
                                                 label="Current stroke (.csv)")

        self.w_model.param.watch(self._guard(self._on_model), "value")
        self.w_frame.param.watch(self._guard(self._on_frame), "value")
        self.w_row.param.watch(self._guard(self._on_row), "value")
        self.w_layer.param.watch(self._guard(self._on_layer), "value")
        self.w_polygon.param.watch(self._guard(self._on_polygon), "value")
        self.w_collisions.param.watch(self._guard(self._on_layer), "value")
        self.w_ellipse.on_click(self._guard(lambda _: self._new_ellipse()))
        self.w_reverse.on_click(self._guard(self._on_reverse))
        self.w_smooth_apply.on_click(self._guard(self._on_smooth))
        self.w_controls.param.watch(self._guard(self._on_count), "value")
        self.w_period.param.watch(self._guard(self._on_period), "value")
        self.w_upload.param.watch(self._guard(self._on_upload), "value")
        self.w_snap.on_click(self._guard(self._on_snap))
        self.w_cancel.on_click(self._guard(self._on_cancel))
        self.w_strokes.param.watch(self._guard(lambda _: self._update_motion()), "value")
        self.player.param.watch(self._guard(self._on_time), "value")
        self.w_restore.on_click(self._guard(self._on_restore))

    def _guard(self, func: Callable[..., Any]) -> Callable[..., Any]:
        """Run a callback; any failure becomes the page's message (and a server log line)."""

        @functools.wraps(func)
        def run(*args: Any, **kwargs: Any) -> Any:
            try:
                out = func(*args, **kwargs)
            except PageError as exc:
                self._show_error(str(exc))
            except Exception as exc:  # noqa: BLE001 (the page must survive anything)
                log.exception("explorer callback failed")
                self._show_error(f"{type(exc).__name__}: {exc}")
            else:
                return out
            return None

        return run

    def _show_error(self, text: str) -> None:
        self.message.object = (f"<div id='gf-message' class='gf-alert' role='alert'>"
                               f"{html.escape(text)}</div>")
        self.message.visible = True

    def _status(self, text: str) -> None:
        self.snap_status.object = f"<div id='gf-snap' class='gf-status'>{html.escape(text)}</div>"

    def _clear_error(self) -> None:
        if self.message.visible:
            self.message.visible = False
            self.message.object = ""

    # ------------------------------------------------------------------ figures
    def _build_figures(self) -> None:
        self.v = views.build_figures(self.setting, self._map_title())
        self.v.ctrl_src.on_change("data", self._guard(self._on_drag))
        self._update_map()

    def _map_title(self) -> str:
        s = self.setting
        layer = "small-stroke limit log10 δ₀" if self._layer_kind() == "small" else \
            f"curvature F ({self.row})"
        return f"{s.model.name}, frame {s.frame.name}: {layer}"

    def _layer_kind(self) -> str:
        w = getattr(self, "w_layer", None)
        return "small" if w is not None and w.value == LAYERS[1] else "curvature"

    def _update_map(self) -> None:
        """Show the map of the current setting; layers not cached yet are computed in the
        worker thread first (the page stays live), then shown if still wanted."""
        s, row, kind = self.setting, self.row, self._layer_kind()
        kinds = ("small" if kind == "small" else "curvature", "inside", "free")
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None or all(
                self._layer_key(k, s, row) in self._layers for k in kinds):
            self._show_map()
            return
        self.v.map_fig.title.text = "computing the map…"

        def work() -> None:
            try:
                for k in kinds:
                    self._layer(k, s, row)
            except Exception as exc:  # noqa: BLE001 (shown in the page)
                log.exception("map layer failed")
                message = f"the map could not be computed: {type(exc).__name__}: {exc}"
                doc.add_next_tick_callback(lambda: self._show_error(message))
                return

            def show() -> None:
                if self.setting is s and (self.row, self._layer_kind()) == (row, kind):
                    self._show_map()

            doc.add_next_tick_callback(self._guard(show))

        self._pool.submit(work)

    def _show_map(self) -> None:
        s = self.setting
        lo, hi = adapters.map_box(s)
        box = dict(x=[lo[0]], y=[lo[1]], dw=[hi[0] - lo[0]], dh=[hi[1] - lo[1]])
        inside = self._layer("inside")
        kind = self._layer_kind()
        if kind == "small":
            vals = np.where(inside, self._layer("small"), np.nan)
            finite = vals[np.isfinite(vals)]
            low, high = (np.percentile(finite, [1, 90]) if finite.size else (0.0, 1.0))
            self.v.map_mapper.palette = views.palette("viridis_r")
            self.v.map_mapper.low, self.v.map_mapper.high = float(low), float(high)
            self.v.colorbar.title = "log10 δ₀"
        else:
            vals = self._layer("curvature")
            inner = np.abs(vals[inside & np.isfinite(vals)])
            vmax = float(np.percentile(inner, 99)) if inner.size else 1.0
            vmax = vmax if vmax > 0 else 1.0
            self.v.map_mapper.palette = views.palette("RdBu_r")
            self.v.map_mapper.low, self.v.map_mapper.high = -vmax, vmax
            self.v.colorbar.title = f"F ({self.row})"
        self.v.map_src.data = dict(image=[vals], **box)
        self.v.outside_src.data = dict(image=[np.where(inside, np.nan, 1.0)], **box)
        collide = ~self._layer("free")
        self.v.collide_src.data = dict(image=[np.where(collide, 1.0, np.nan)], **box)
        self.v.collide_img.visible = bool(self.w_collisions.value) if hasattr(
            self, "w_collisions") else True
        outline = adapters.polygon_outline(s)
        self.v.polygon_src.data = dict(x=outline[:, 0], y=outline[:, 1])
        self.v.map_fig.title.text = self._map_title()
        n1, n2 = adapters.shape_names(s)
        self.v.map_fig.xaxis.axis_label = f"{n1} (rad)"
        self.v.map_fig.yaxis.axis_label = f"{n2} (rad)"

    # ------------------------------------------------------------------ layout
    def _build_layout(self) -> pn.viewable.Viewable:
        s = self.setting
        header = pn.pane.HTML(
            f"<div style='display:flex;align-items:baseline;gap:14px'>"
            f"<span style='font-size:22px;font-weight:700;color:#1f4e79'>geoflap explorer</span>"
            f"<span style='color:#4b5563'>{s.model.description}</span></div>",
            sizing_mode="stretch_width", margin=(4, 10))
        sidebar = pn.Column(
            pn.pane.Markdown("### Shape space"), self.w_model, self.w_frame, self.w_row,
            self.w_layer, self.w_polygon, self.w_collisions,
            pn.layout.Divider(),
            pn.pane.Markdown("### Stroke"),
            pn.Row(self.w_centre1, self.w_centre2), pn.Row(self.w_r1, self.w_r2),
            pn.Row(self.w_tilt, self.w_period), pn.Row(self.w_controls),
            pn.Row(self.w_ellipse, self.w_reverse),
            pn.Row(self.w_smooth, self.w_smooth_apply),
            pn.pane.Markdown("Load a stroke file (.csv, .json):", margin=(0, 10)),
            self.w_upload,
            pn.layout.Divider(),
            pn.pane.Markdown("### Optimiser"),
            pn.Row(self.w_objective, self.w_cost), pn.Row(self.w_snap, self.w_cancel),
            self.w_progress, self.snap_status,
            width=300, styles={"background": "#f8fafc", "border-radius": "8px"},
            margin=(0, 10))
        numbers = pn.Column(pn.pane.Markdown("### Live numbers"), self.numbers,
                            width=360, styles={"background": "#ffffff", "border":
                                               "1px solid #e5e7eb", "border-radius": "8px"},
                            margin=(10, 10))
        legend = pn.pane.HTML(
            "<div class='gf-foot' style='max-width:560px'>Drag the orange control points; "
            "the loop is their periodic (trigonometric) interpolant, dots every T/24, the "
            "red arrow its direction from the square start. Grey: outside the admissible "
            "polygon; dark: links collide. The blue ring is the time cursor of the swimmer."
            "</div>", stylesheets=[views.CSS], margin=(0, 10))
        top = pn.Row(pn.Column(pn.pane.Bokeh(self.v.map_fig), legend), numbers)
        motion = pn.Column(
            pn.Row(pn.pane.Markdown("### The swimmer", margin=(0, 10)), self.player,
                   self.w_strokes),
            pn.Row(pn.pane.Bokeh(self.v.swim_fig), pn.pane.Bokeh(self.v.disp_fig),
                   pn.pane.Bokeh(self.v.tips_fig)))
        history = pn.Column(
            pn.pane.Markdown("### History"),
            pn.Row(self.w_restore, self.w_csv, self.w_zip, self.w_current),
            self.history_table, sizing_mode="stretch_width")
        main = pn.Column(self.message, top, motion, history, sizing_mode="stretch_width")
        return pn.Column(header, pn.Row(sidebar, main, sizing_mode="stretch_width"),
                         sizing_mode="stretch_width", css_classes=["gf-explorer"])

    # ------------------------------------------------------------------ the stroke
    @property
    def controls(self) -> np.ndarray:
        d = self.v.ctrl_src.data
        return np.column_stack([np.asarray(d["x"], float), np.asarray(d["y"], float)])

    def stroke(self) -> adapters.Stroke:
        """The live stroke: the control points (their interpolant) at the period ``T``."""
        return adapters.Stroke(self.controls, self._period())

    def _period(self) -> float:
        T = self.w_period.value
        if T is None or not math.isfinite(T) or T <= 0:
            raise PageError(f"the period T must be a finite number > 0, got {T}")
        return float(T)

    def _set_controls(self, pts: np.ndarray, record: str | None) -> None:
        pts = np.asarray(pts, dtype=float)
        self._quiet = True
        try:
            self.v.ctrl_src.data = dict(x=pts[:, 0].tolist(), y=pts[:, 1].tolist())
        finally:
            self._quiet = False
        self._refresh(record)

    def _new_ellipse(self, record: str | None = "ellipse") -> None:
        vals = [self.w_centre1.value, self.w_centre2.value, self.w_r1.value, self.w_r2.value,
                self.w_tilt.value]
        if any(v is None or not math.isfinite(v) for v in vals):
            raise PageError(f"the ellipse needs finite numbers, got {vals}")
        c1, c2, r1, r2, tilt = vals
        if r1 == 0 and r2 == 0:
            raise PageError("the ellipse's radii must not both be zero")
        pts = adapters.ellipse_controls((c1, c2), (r1, r2), tilt, int(self.w_controls.value),
                                        self._period())
        self._set_controls(pts, record)

    def _take_stroke(self, stroke: adapters.Stroke, record: str) -> None:
        """Make ``stroke`` the live stroke: its own samples when it has at most
        :data:`MAX_CONTROLS`, else :data:`MAX_CONTROLS` points on its interpolant."""
        note = ""
        if stroke.n <= MAX_CONTROLS:
            pts = np.array(stroke.samples)
        else:
            pts = adapters.controls_from_stroke(stroke, MAX_CONTROLS)
            before = adapters.live_numbers(self.setting, stroke).D
            after = adapters.live_numbers(
                self.setting, adapters.stroke_from_controls(pts, stroke.period)).D
            rel = abs(after - before) / max(abs(before), 1e-300)
            note = (f" (resampled from {stroke.n} samples to {MAX_CONTROLS} control points: "
                    f"D {before:.6g} becomes {after:.6g}, relative change {rel:.1e})")
        self._quiet = True
        try:
            self.w_period.value = stroke.period
            if pts.shape[0] in CONTROL_COUNTS:
                self.w_controls.value = pts.shape[0]
        finally:
            self._quiet = False
        self._set_controls(pts, record)
        if note:
            self._status(f"Loaded{note}.")

    def _refresh(self, record: str | None) -> None:
        """Recompute the loop and the live numbers now (sent as one message); the history
        row and the motion views follow on the next tick."""
        with pn.io.hold():
            self._refresh_now(record)

    def _refresh_now(self, record: str | None) -> None:
        stroke = self.stroke()
        wall, cpu = time.perf_counter(), time.thread_time()
        nums = adapters.live_numbers(self.setting, stroke)
        self.compute_ms = (1e3 * (time.perf_counter() - wall), 1e3 * (time.thread_time() - cpu))
        self.nums = nums
        fine = stroke.resampled(adapters.LIVE_SAMPLES)
        smp = np.vstack([fine.samples, fine.samples[:1]])
        self.v.loop_src.data = dict(x=smp[:, 0], y=smp[:, 1])
        tick = stroke.evaluate(np.arange(TICKS) * (stroke.period / TICKS))
        self.v.ticks_src.data = dict(x=tick[:, 0], y=tick[:, 1])
        self.v.start_src.data = dict(x=[smp[0, 0]], y=[smp[0, 1]])
        k = fine.n // 4  # the arrow a quarter of the way round: clear of the start
        self.v.arrow.x_start, self.v.arrow.y_start = float(smp[k, 0]), float(smp[k, 1])
        self.v.arrow.x_end, self.v.arrow.y_end = float(smp[k + 2, 0]), float(smp[k + 2, 1])
        self.numbers.object = views.numbers_html(self.setting, nums, self.compute_ms)
        self._clear_error()
        controls = self.controls.copy()
        self._later(lambda: self._after_edit(record, nums, controls))

    def _later(self, work: Callable[[], None]) -> None:
        """Run ``work`` on the next tick of the page's event loop (after the changes made
        so far have been sent), or now outside a server."""
        doc = pn.state.curdoc
        if doc is not None and doc.session_context is not None:
            doc.add_next_tick_callback(self._guard(work))
        else:
            work()

    def _after_edit(self, record: str | None, nums: adapters.Numbers,
                    controls: np.ndarray) -> None:
        """What follows the numbers: the history row and the lab-frame motion."""
        if record is not None:
            self._record(record, nums, controls)
        self._update_motion()

    def _record(self, source: str, nums: adapters.Numbers, controls: np.ndarray) -> None:
        number = self.history[-1]["row"]["#"] + 1 if self.history else 1
        row = {"#": number, "source": source, "K": controls.shape[0], **nums.as_row()}
        self.history.append({"row": row, "controls": controls, "period": nums.period})
        del self.history[:-MAX_HISTORY]
        frame = pd.DataFrame([h["row"] for h in reversed(self.history)])
        # shown to 6 significant digits (as text); the CSV export keeps every digit
        numeric = [c for c in frame.columns if frame[c].dtype.kind == "f"]
        for col in numeric:
            frame[col] = [views.fmt(float(v)) for v in frame[col]]
        self.history_table.text_align = {c: "right" for c in numeric}
        self.history_table.value = frame

    # ------------------------------------------------------------------ motion views
    def _update_motion(self) -> None:
        """Recompute the lab-frame motion off the event loop (a worker thread), then show it
        on the next tick; a result overtaken by a newer edit is dropped."""
        self._generation += 1
        gen, stroke, count = self._generation, self.stroke(), int(self.w_strokes.value)
        doc = pn.state.curdoc
        if doc is None or doc.session_context is None:  # no server loop: do it now
            self._show_motion(gen, adapters.swim(self.setting, stroke, count, STEPS))
            return
        setting = self.setting

        def work() -> None:
            try:
                sw = adapters.swim(setting, stroke, count, STEPS)
            except Exception as exc:  # noqa: BLE001 (shown in the page)
                log.exception("lab motion failed")
                message = f"the swimmer could not be computed: {type(exc).__name__}: {exc}"
                doc.add_next_tick_callback(lambda: self._show_error(message))
                return
            doc.add_next_tick_callback(lambda: self._guard(self._show_motion)(gen, sw))

        self._pool.submit(work)

    def _show_motion(self, gen: int, sw: adapters.Swim) -> None:
        if gen != self._generation:
            return  # a newer edit came in: its own update follows
        self.swim_data = sw
        self.v.trace_src.data = dict(x=sw.trace[:, 0], y=sw.trace[:, 1])
        lo = sw.links[..., :2].min(axis=(0, 1)) - 1.1 * sw.a
        hi = sw.links[..., :2].max(axis=(0, 1)) + 1.1 * sw.a
        self.v.bounds_src.data = dict(x=[lo[0], hi[0]], y=[lo[1], hi[1]])
        self.v.disp_src.data = dict(x=sw.trace_times / sw.times[STEPS], y=sw.forward)
        self.v.tip1_src.data = dict(x=sw.tips[:, 0, 0], y=sw.tips[:, 0, 1])
        self.v.tip2_src.data = dict(x=sw.tips[:, 1, 0], y=sw.tips[:, 1, 1])
        self.player.end = sw.times.shape[0] - 1
        if self.player.value > self.player.end:
            self.player.value = 0
        self._on_time()

    def _on_time(self, *_: Any) -> None:
        sw = getattr(self, "swim_data", None)
        if sw is None:
            return
        k = min(int(self.player.value), sw.times.shape[0] - 1)
        links = sw.links[k]
        nl = links.shape[0]
        self.v.body_src.data = dict(x=links[:, 0], y=links[:, 1], w=[2 * sw.a] * nl,
                                  h=[2 * sw.b] * nl, angle=links[:, 2])
        self.v.point_src.data = dict(x=[sw.point[k, 0]], y=[sw.point[k, 1]])
        self.v.cursor_src.data = dict(x=[sw.shapes[k, 0]], y=[sw.shapes[k, 1]])
        T = sw.times[STEPS]
        self.v.time_span.location = float(sw.times[k] / T)
        u = np.mod(sw.times[k], T) / T
        j = int(round(u * sw.tip_times.shape[0])) % sw.tip_times.shape[0]
        self.v.tipdot_src.data = dict(x=sw.tips[j, :, 0], y=sw.tips[j, :, 1])

    # ------------------------------------------------------------------ callbacks
    def _on_drag(self, attr: str, old: Any, new: Any) -> None:
        if self._quiet:
            return
        pts = self.controls
        if pts.shape[0] < 8:
            raise PageError(f"a stroke needs at least 8 control points; {pts.shape[0]} are "
                            f"left. Press 'New ellipse' to start again")
        if not np.all(np.isfinite(pts)):
            raise PageError("a control point is not a finite number")
        t0 = time.perf_counter()
        self._refresh("edit")
        log.debug("edit handled in %.1f ms", 1e3 * (time.perf_counter() - t0))

    def _on_model(self, event: Any) -> None:
        self.model_spec = event.new
        self.setting = adapters.setting(event.new, None, self.params, self.w_polygon.value)
        self._quiet = True
        try:
            self.w_frame.options = list(self.setting.model.frames)
            self.w_frame.value = self.setting.frame.name
            self.row = self._default_row()
            self.w_row.options = list(self.setting.frame.rows)
            self.w_row.value = self.row
        finally:
            self._quiet = False
        self._update_map()
        self._new_ellipse(record=f"model {self.setting.model.name}")

    def _on_frame(self, event: Any) -> None:
        if self._quiet:
            return
        self.setting = adapters.setting(self.setting.model, event.new, self.params,
                                        self.setting.polygon_text)
        self.row = self._default_row()
        self._quiet = True
        try:
            self.w_row.options = list(self.setting.frame.rows)
            self.w_row.value = self.row
        finally:
            self._quiet = False
        self._update_map()
        self._refresh(None)

    def _on_row(self, event: Any) -> None:
        if self._quiet:
            return
        self.row = event.new
        self._update_map()

    def _on_layer(self, *_: Any) -> None:
        self._update_map()

    def _on_polygon(self, event: Any) -> None:
        self.setting = adapters.setting(self.setting.model, self.setting.frame.name,
                                        self.params, event.new)
        self._update_map()
        self._refresh(None)

    def _on_reverse(self, _: Any) -> None:
        pts = self.controls
        self._set_controls(np.roll(pts[::-1], 1, axis=0), "reversed")

    def _on_smooth(self, _: Any) -> None:
        stroke = adapters.stroke_from_controls(self.controls, self._period(),
                                               n=self.controls.shape[0])
        m = int(self.w_smooth.value)
        mean, a, b = stroke.fourier_coefficients(m)
        smooth = adapters.Stroke.from_fourier(mean, a, b, n=self.controls.shape[0],
                                              period=stroke.period) \
            if self.controls.shape[0] > 2 * m else stroke
        self._set_controls(np.array(smooth.samples), f"smoothed to {m} harmonics")

    def _on_count(self, event: Any) -> None:
        if self._quiet:
            return
        stroke = self.stroke()
        self._set_controls(adapters.controls_from_stroke(stroke, int(event.new)),
                           f"{event.new} control points")

    def _on_period(self, event: Any) -> None:
        if self._quiet:
            return
        self._refresh(f"period {event.new}")

    def _on_upload(self, event: Any) -> None:
        data = event.new
        if data is None:
            return
        name = self.w_upload.filename or "upload"
        try:
            stroke = adapters.load_stroke_bytes(name, data)
        except ValueError as exc:
            raise PageError(f"Could not load {name}: {exc}") from None
        self._take_stroke(stroke, f"upload {name}")

    def _on_restore(self, _: Any) -> None:
        sel = self.history_table.selection
        if not sel:
            raise PageError("select a row of the history table first")
        row = self.history_table.value.iloc[sel[0]]
        entry = next(h for h in self.history if h["row"]["#"] == row["#"])
        self._quiet = True
        try:
            self.w_period.value = entry["period"]
        finally:
            self._quiet = False
        self._set_controls(entry["controls"], f"restored #{row['#']}")

    # ------------------------------------------------------------------ snap
    def _on_snap(self, _: Any) -> None:
        if self.job is not None and self.job.running:
            return
        stroke = adapters.stroke_from_controls(self.controls, self._period(), n=SNAP_NODES) \
            if self.controls.shape[0] <= SNAP_NODES else self.stroke().resampled(SNAP_NODES)
        outside = float(np.max(self.setting.polygon.violation(stroke.samples)))
        if outside > 1e-12:  # what the optimiser requires of its start: its nodes inside
            raise PageError(f"the optimiser starts from an admissible stroke, but its "
                            f"{SNAP_NODES} nodes leave the polygon by up to {outside:.3g} rad: "
                            f"move the loop inside first")
        req = SnapRequest(model=self.model_spec, params=self.params,
                          polygon=self.setting.polygon_text, objective=self.w_objective.value,
                          cost=self.w_cost.value, samples=np.array(stroke.samples))
        self.job = SnapJob(req)
        self.w_snap.disabled = True
        self.w_cancel.disabled = False
        self.w_progress.max = req.max_iter
        self.w_progress.value = -1  # indeterminate until the first report
        self.w_progress.visible = True
        self._status("Optimiser starting…")
        self._poller = pn.state.add_periodic_callback(self._guard(self._poll), period=250)

    def _stop_polling(self) -> None:
        if self._poller is not None:
            self._poller.stop()
            self._poller = None
        self.w_snap.disabled = False
        self.w_cancel.disabled = True
        self.w_progress.visible = False
        self.v.preview_src.data = dict(x=[], y=[])

    def _poll(self) -> None:
        job = self.job
        if job is None:
            self._stop_polling()
            return
        for rec in job.poll():
            if rec["kind"] == "error":
                self._stop_polling()
                raise PageError(f"The optimiser failed: {rec['message']}")
            smp = np.vstack([rec["samples"], rec["samples"][:1]])
            self.v.preview_src.data = dict(x=smp[:, 0], y=smp[:, 1])
            self.w_progress.value = min(rec["iterations"], self.w_progress.max)
            self._status(f"{rec['iterations']} iterations, objective {rec['value']:.6g}, "
                         f"{job.elapsed:.1f} s")
            if rec["kind"] == "final":
                self._stop_polling()
                # the optimiser's nodes become the control points: the page then shows
                # exactly its stroke (fewer points would alias the optimum's sharp turns)
                stroke = adapters.Stroke(rec["samples"], self._period())
                self._quiet = True
                try:
                    self.w_controls.value = stroke.n
                finally:
                    self._quiet = False
                self._set_controls(np.array(stroke.samples), f"snap: {rec['status'].lower()}")
                self._status(
                    f"{rec['message']} after {rec['iterations']} iterations "
                    f"({job.elapsed:.1f} s): {self.w_objective.value} objective "
                    f"{rec['value']:.6g} on the optimiser's {stroke.n} nodes, which are now "
                    f"the control points; on their interpolant (the numbers shown) speed "
                    f"{self.nums.speed:.6g}, D {self.nums.D:.6g}.")
        if job.running and job.latest is None:
            self._status(f"Optimiser starting… {job.elapsed:.1f} s")

    def _on_cancel(self, _: Any) -> None:
        if self.job is not None and self.job.running:
            self.job.cancel()
            self._status(f"Cancelled after {self.job.elapsed:.1f} s.")
        self._stop_polling()

    def prefetch(self) -> None:
        """Compute the other map layer in the worker thread, so switching to it is quick."""
        s, row = self.setting, self.row
        self._pool.submit(lambda: self._layer("small", s, row))

    def close(self) -> None:
        """Stop the optimiser, if one runs (the page was closed)."""
        if self.job is not None and self.job.running:
            self.job.cancel()
        if self._poller is not None:
            self._poller.stop()
        self._pool.shutdown(wait=False, cancel_futures=True)

    # ------------------------------------------------------------------ exports
    def _history_csv(self) -> io.BytesIO:
        frame = pd.DataFrame([h["row"] for h in self.history])
        return io.BytesIO(frame.to_csv(index=False).encode())

    def _history_zip(self) -> io.BytesIO:
        strokes = [(f"stroke-{h['row']['#']:03d}", adapters.Stroke(h["controls"], h["period"]))
                   for h in self.history]
        return io.BytesIO(adapters.strokes_zip(strokes))

    def _current_csv(self) -> io.BytesIO:
        stroke = adapters.Stroke(self.controls, self._period())
        return io.BytesIO(adapters.stroke_file_bytes(stroke, ".csv"))


def _read(path: Any) -> bytes:
    from pathlib import Path

    try:
        return Path(path).read_bytes()
    except OSError as exc:
        raise ValueError(f"cannot read the stroke file {str(path)!r}: {exc.strerror}") from None


def app(model: str = "flapper4", frame: str | None = None, params: LinkParams = PAPER,
        polygon: str = "diamond", stroke: str | None = None,
        controls: int = 16) -> pn.viewable.Viewable:
    """The explorer as a servable Panel object (``.servable()`` in a script, or shown in a
    notebook cell after ``pn.extension("tabulator")``).

    ``model``: a name (``flapper4``, ``chain3``) or whatever
    :func:`geoflap.model.registry.get_model` accepts; ``frame`` a frame of it; ``stroke`` a
    stroke file to start from (else an ellipse); ``controls`` the number of control points.
    """
    pn.extension("tabulator")
    ex = Explorer(model, frame, params, polygon, stroke, controls)
    doc = pn.state.curdoc
    if doc is not None and doc.session_context is not None:
        doc.on_session_destroyed(lambda _ctx: ex.close())
        ex.prefetch()
    return ex.layout

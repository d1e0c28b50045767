"""The explorer's views: the Bokeh figures with their data sources, the numbers table, the
page's style. Pure construction and formatting; the page (:mod:`geoflap.explore.page`)
fills the sources and reacts to edits."""

from __future__ import annotations

import math

import numpy as np
from bokeh.models import (
    Arrow,
    ColorBar,
    ColumnDataSource,
    GlyphRenderer,
    HoverTool,
    LinearColorMapper,
    PointDrawTool,
    Span,
    VeeHead,
)
from bokeh.plotting import figure

from geoflap.explore import adapters

CSS = """
:host { --gf-accent: #1f4e79; }
.gf-numbers table { border-collapse: collapse; width: 100%; font-size: 14px; }
.gf-numbers td { padding: 3px 6px; border-bottom: 1px solid #e5e7eb; }
.gf-numbers td.name { color: #374151; white-space: nowrap; }
.gf-numbers td.num { text-align: right; font-family: ui-monospace, monospace; }
.gf-numbers td.unit { color: #6b7280; font-size: 12px; }
.gf-numbers .ok { color: #166534; font-weight: 600; }
.gf-numbers .bad { color: #b91c1c; font-weight: 600; }
.gf-foot { color: #6b7280; font-size: 11px; margin-top: 6px; }
.gf-status { color: #374151; font-size: 13px; }
.gf-alert { background: #fef2f2; color: #991b1b; border: 1px solid #fecaca;
            border-radius: 6px; padding: 8px 12px; font-size: 14px; }
"""


def palette(name: str, n: int = 256) -> list[str]:
    from matplotlib import colormaps
    from matplotlib.colors import to_hex

    cmap = colormaps[name]
    return [to_hex(cmap(x)) for x in np.linspace(0.0, 1.0, n)]


def fmt(x: float, digits: int = 6) -> str:
    """A number as the page shows it (``digits`` significant digits)."""
    if x is None:
        return "–"
    if isinstance(x, float) and math.isinf(x):
        return "∞" if x > 0 else "−∞"
    if isinstance(x, float) and math.isnan(x):
        return "–"
    return f"{x:.{digits}g}"


class Views:
    """The page's figures and data sources (filled by the page).

    ``map_fig`` (named ``shape-space``): the map image ``map_src`` coloured by
    ``map_mapper``, the grey ``outside_src`` and dark ``collide_src`` (``collide_img``)
    masks, ``polygon_src``, the loop ``loop_src`` with its time ``ticks_src``, ``start_src``
    and direction ``arrow``, the optimiser's ``preview_src``, the draggable ``ctrl_src``
    (named ``control-points``) and the time ``cursor_src``. ``swim_fig``: ``trace_src``,
    ``body_src`` (ellipses ``x, y, w, h, angle``), ``point_src``, ``bounds_src``.
    ``disp_fig``: ``disp_src`` and the ``time_span``. ``tips_fig``: ``tip1_src``,
    ``tip2_src``, ``tipdot_src``.
    """

    map_fig: figure
    map_mapper: LinearColorMapper
    colorbar: ColorBar
    map_src: ColumnDataSource
    outside_src: ColumnDataSource
    collide_src: ColumnDataSource
    collide_img: GlyphRenderer
    polygon_src: ColumnDataSource
    loop_src: ColumnDataSource
    preview_src: ColumnDataSource
    ticks_src: ColumnDataSource
    ctrl_src: ColumnDataSource
    start_src: ColumnDataSource
    arrow: Arrow
    cursor_src: ColumnDataSource
    swim_fig: figure
    trace_src: ColumnDataSource
    body_src: ColumnDataSource
    point_src: ColumnDataSource
    bounds_src: ColumnDataSource
    disp_fig: figure
    disp_src: ColumnDataSource
    time_span: Span
    tips_fig: figure
    tip1_src: ColumnDataSource
    tip2_src: ColumnDataSource
    tipdot_src: ColumnDataSource


def build_figures(s: adapters.Setting, title: str) -> Views:
    """The Bokeh figures and their data sources, empty (the page fills them)."""
    v = Views()
    lo, hi = adapters.map_box(s)
    n1, n2 = adapters.shape_names(s)
    tools = "pan,wheel_zoom,box_zoom,reset,save"
    p = figure(width=560, height=520, x_range=(lo[0], hi[0]), y_range=(lo[1], hi[1]),
               tools=tools, match_aspect=True, title=title,
               x_axis_label=f"{n1} (rad)", y_axis_label=f"{n2} (rad)",
               toolbar_location="above", name="shape-space")
    v.map_mapper = LinearColorMapper(palette=palette("RdBu_r"), low=-1, high=1,
                                     nan_color=(0, 0, 0, 0))
    v.map_src = ColumnDataSource(dict(image=[np.zeros((2, 2))], x=[lo[0]], y=[lo[1]],
                                      dw=[hi[0] - lo[0]], dh=[hi[1] - lo[1]]))
    img = p.image(image="image", x="x", y="y", dw="dw", dh="dh", source=v.map_src,
                  color_mapper=v.map_mapper)
    p.add_tools(HoverTool(renderers=[img], tooltips=[("θ", "($x{0.000}, $y{0.000})"),
                                                     ("value", "@image{0.0000}")]))
    v.colorbar = ColorBar(color_mapper=v.map_mapper, width=12, title="F")
    p.add_layout(v.colorbar, "right")
    grey = LinearColorMapper(palette=["#4b5563"], low=0, high=1, nan_color=(0, 0, 0, 0))
    v.outside_src = ColumnDataSource(dict(image=[np.zeros((2, 2))], x=[lo[0]],
                                          y=[lo[1]], dw=[hi[0] - lo[0]],
                                          dh=[hi[1] - lo[1]]))
    p.image(image="image", x="x", y="y", dw="dw", dh="dh", source=v.outside_src,
            color_mapper=grey, global_alpha=0.45)
    hatch = LinearColorMapper(palette=["#111827"], low=0, high=1, nan_color=(0, 0, 0, 0))
    v.collide_src = ColumnDataSource(dict(image=[np.zeros((2, 2))], x=[lo[0]],
                                          y=[lo[1]], dw=[hi[0] - lo[0]],
                                          dh=[hi[1] - lo[1]]))
    v.collide_img = p.image(image="image", x="x", y="y", dw="dw", dh="dh",
                            source=v.collide_src, color_mapper=hatch,
                            global_alpha=0.35)
    v.polygon_src = ColumnDataSource(dict(x=[], y=[]))
    p.line("x", "y", source=v.polygon_src, color="black", line_width=1.5,
           legend_label="admissible polygon")
    v.loop_src = ColumnDataSource(dict(x=[], y=[]))
    p.line("x", "y", source=v.loop_src, color="#111827", line_width=2.5)
    v.preview_src = ColumnDataSource(dict(x=[], y=[]))
    p.line("x", "y", source=v.preview_src, color="#15803d", line_width=2.5,
           line_dash="dashed")
    v.ticks_src = ColumnDataSource(dict(x=[], y=[]))
    p.scatter("x", "y", source=v.ticks_src, size=4, color="#111827", marker="circle")
    v.ctrl_src = ColumnDataSource(dict(x=[], y=[]), name="control-points")
    ctrl = p.scatter("x", "y", source=v.ctrl_src, size=12, fill_color="#f59e0b",
                     line_color="#78350f", line_width=1.5, legend_label="control points")
    draw = PointDrawTool(renderers=[ctrl], add=False, drag=True)
    p.add_tools(draw)
    p.toolbar.active_tap = draw
    p.toolbar.active_drag = draw
    v.start_src = ColumnDataSource(dict(x=[], y=[]))
    p.scatter("x", "y", source=v.start_src, size=10, marker="square",
              fill_color="#dc2626", line_color="white")
    v.arrow = Arrow(end=VeeHead(size=14, fill_color="#dc2626", line_color="#dc2626"),
                    x_start=0, y_start=0, x_end=0, y_end=0, line_color="#dc2626",
                    line_width=3)
    p.add_layout(v.arrow)
    v.cursor_src = ColumnDataSource(dict(x=[0.0], y=[0.0]))
    p.scatter("x", "y", source=v.cursor_src, size=17, marker="circle",
              fill_color=None, line_color="#2563eb", line_width=3)
    p.legend.location = "top_right"
    p.legend.background_fill_alpha = 0.7
    p.legend.label_text_font_size = "10px"
    v.map_fig = p

    # the swimmer (lab frame)
    q = figure(width=420, height=320, match_aspect=True, title="Swimmer (lab frame)",
               tools="pan,wheel_zoom,reset,save", toolbar_location="above",
               x_axis_label="x / a", y_axis_label="y / a", name="swimmer")
    v.trace_src = ColumnDataSource(dict(x=[], y=[]))
    q.line("x", "y", source=v.trace_src, color="#9ca3af", line_width=1.5)
    v.body_src = ColumnDataSource(dict(x=[], y=[], w=[], h=[], angle=[]))
    q.ellipse("x", "y", width="w", height="h", angle="angle", source=v.body_src,
              fill_color="#9ecae1", line_color="#08306b", line_width=1)
    v.point_src = ColumnDataSource(dict(x=[], y=[]))
    q.scatter("x", "y", source=v.point_src, size=7, color="#cb181d")
    # the corners of everything the body sweeps, invisible: they set the axis ranges
    v.bounds_src = ColumnDataSource(dict(x=[], y=[]))
    q.scatter("x", "y", source=v.bounds_src, alpha=0.0, size=1)
    v.swim_fig = q

    r = figure(width=420, height=320, title="Forward displacement (Fig. 6b)",
               tools="pan,wheel_zoom,reset,save", toolbar_location="above",
               x_axis_label="t / T", y_axis_label="displacement / a", name="displacement")
    v.disp_src = ColumnDataSource(dict(x=[], y=[]))
    r.line("x", "y", source=v.disp_src, color="#1f4e79", line_width=2)
    v.time_span = Span(location=0, dimension="height", line_color="#2563eb",
                       line_width=2)
    r.add_layout(v.time_span)
    v.disp_fig = r

    u = figure(width=420, height=320, match_aspect=True, title="Tip paths (Fig. 6a)",
               tools="pan,wheel_zoom,reset,save", toolbar_location="above",
               x_axis_label="x / a (body frame)", y_axis_label="y / a", name="tips")
    v.tip1_src = ColumnDataSource(dict(x=[], y=[]))
    v.tip2_src = ColumnDataSource(dict(x=[], y=[]))
    u.line("x", "y", source=v.tip1_src, color="#7c3aed", line_width=2,
           legend_label="first link")
    u.line("x", "y", source=v.tip2_src, color="#059669", line_width=2,
           legend_label="last link")
    v.tipdot_src = ColumnDataSource(dict(x=[], y=[]))
    u.scatter("x", "y", source=v.tipdot_src, size=10, color="#2563eb")
    u.legend.label_text_font_size = "10px"
    u.legend.background_fill_alpha = 0.7
    v.tips_fig = u
    return v


def numbers_html(s: adapters.Setting, n: adapters.Numbers,
                 compute_ms: tuple[float, float]) -> str:
    """The live numbers as an HTML table; every value in a cell ``id="num-<name>"``."""
    rows = [("D", fmt(n.D), "net displacement per stroke", "num-D")]
    if n.net is not None:
        rows += [(f"x ({s.frame.name})", fmt(n.net[0]), "net motion", "num-x"),
                 (f"y ({s.frame.name})", fmt(n.net[1]), "net motion", "num-y"),
                 ("β", fmt(n.net[2]), "net rotation (rad)", "num-beta")]
    rows += [("W", fmt(n.W), "torque effort ∫|τ|² dt", "num-W"),
             ("E", fmt(n.E), "energy ∫θ̇ᵀMθ̇ dt", "num-E"),
             ("δ", fmt(n.delta), "inefficiency W/|D|", "num-delta"),
             ("speed", fmt(n.speed), "objective U³W₁/D⁴, U = 1", "num-speed"),
             ("area", fmt(n.area, 4), "signed (rad²)", "num-area")]
    orient = "counter-clockwise" if n.area > 0 else "clockwise"
    adm = ("<span class='ok'>admissible</span>" if n.admissible else
           f"<span class='bad'>outside by {fmt(n.violation, 3)} rad</span>")
    free = ("<span class='ok'>no link collision</span>" if n.collision_free else
            "<span class='bad'>links collide</span>")
    body = "".join(
        f"<tr><td class='name'>{a}</td><td class='num' id='{i}'>{b}</td>"
        f"<td class='unit'>{c}</td></tr>" for a, b, c, i in rows)
    return (f"<table>{body}"
            f"<tr><td class='name'>polygon</td><td class='num' id='num-admissible'>{adm}"
            f"</td><td class='unit'>margin {fmt(n.margin, 3)} rad</td></tr>"
            f"<tr><td class='name'>links</td><td class='num' id='num-collision'>{free}"
            f"</td><td class='unit'></td></tr>"
            f"<tr><td class='name'>loop</td><td class='num'>{orient}</td>"
            f"<td class='unit'>T = {fmt(n.period)}, {n.samples} samples</td></tr>"
            f"</table><div class='gf-foot'>computed in <span id='num-wall'>"
            f"{compute_ms[0]:.1f}</span> ms (CPU <span id='num-cpu'>"
            f"{compute_ms[1]:.1f}</span> ms)</div>")

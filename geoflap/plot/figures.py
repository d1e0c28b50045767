"""The paper's figures (Ross, Figs. 4, 5, 6) and a movie, for any model, stroke and links.

Each ``plot_*`` function draws on a Matplotlib axes (a new figure when ``ax`` is ``None``)
and returns it; write it with :func:`geoflap.plot.shape_space.save_figure` (PNG, and a PDF beside
it).

* :func:`plot_stroke` (Fig. 4): the loop in shape space over the curvature map, tick marks
  at equal time steps (their spacing shows the speed along the loop), an arrow for the
  direction of motion and a dot at the start ``theta(0)``.
* :func:`plot_snapshots` (Fig. 5): the body, every link an ellipse to scale, at
  ``t = k T/(count - 1)`` in the lab frame, one cell per snapshot.
* :func:`plot_tips` (Fig. 6a): the outer tips of the chain relative to the body frame.
* :func:`plot_displacement` (Fig. 6b): the forward displacement during one period.
* :func:`animate`: a GIF (or MP4) of several strokes in the lab frame.

Notation. A model's body frame is its *forward frame* (:meth:`geoflap.model.registry.Model.
forward_frame`): ``flapper4`` the middle joint with the symmetry axis along ``+y``,
``chain3`` the middle link (centre, axis along ``+x``). The lab frame is that body frame at
``t = 0``. Poses are SE(2) triples ``(x, y, beta)`` (:mod:`geoflap.geometry.se2`); the generated
``link_poses`` give ``(phi, x, y)`` per link, converted here. The lab pose of link ``i`` at time
``t`` is ``g(t) p_i(theta(t))``: ``g`` from :func:`geoflap.dynamics.displacement.body_path`, ``p_i``
its pose in the body frame. Each link is an ellipse with semi-axes ``a`` along its axis and
``b``; the chain runs along the link axes from link 1 to the last link, so the first link's
outer tip is ``centre - a (cos phi, sin phi)`` and the last link's is ``centre + a (cos phi,
sin phi)``. Lengths are in the units of ``a``, times in units of the period ``T``.
"""

from __future__ import annotations

import math
import numbers
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import animation
from matplotlib import pyplot as plt
from matplotlib.collections import LineCollection
from matplotlib.lines import Line2D
from matplotlib.patches import Ellipse, FancyArrowPatch, Patch

from geoflap.admissible.region import Polygon
from geoflap.dynamics.displacement import body_path, net_displacement
from geoflap.geometry import se2
from geoflap.io import atomic_path
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Frame, Model, get_model
from geoflap.plot.shape_space import curvature_map, shape_labels
from geoflap.stroke.stroke import Stroke
from geoflap.validate import check_int

__all__ = [
    "MIN_LAB_SAMPLES",
    "LabMotion",
    "animate",
    "body_link_poses",
    "canonical_phase",
    "forward_oriented",
    "displacement_curve",
    "lab_motion",
    "outer_tips",
    "plot_displacement",
    "plot_snapshots",
    "plot_stroke",
    "plot_tips",
    "snapshot_poses",
    "tip_paths",
]

#: Fewest samples per stroke used for the lab-frame integration (smaller strokes are
#: resampled on their trigonometric interpolant, which leaves the loop unchanged).
MIN_LAB_SAMPLES = 256
_AXES = ("x", "y")
_LINK_STYLE = {"facecolor": "#9ecae1", "edgecolor": "#08306b", "linewidth": 0.8}
_JOINT_COLOUR = "#cb181d"
_ARROW_COLOUR = "#e6550d"


# ---------------------------------------------------------------------------- checks
def _check_stroke(stroke: object) -> Stroke:
    if not isinstance(stroke, Stroke):
        raise TypeError(f"stroke must be a geoflap.Stroke, got {type(stroke).__name__}; build "
                        f"one with Stroke(samples, period) or Stroke.load(path)")
    return stroke


def _check_params(params: object) -> LinkParams:
    if not isinstance(params, LinkParams):
        raise TypeError(f"params must be a geoflap.LinkParams, got {type(params).__name__}")
    return params


def _new_axes(ax: plt.Axes | None, figsize: tuple[float, float]) -> plt.Axes:
    if ax is not None:
        return ax
    _, ax = plt.subplots(figsize=figsize, constrained_layout=True)
    return ax


# ---------------------------------------------------------------------------- kinematics
def _frame(m: Model) -> tuple[Frame, int, str]:
    """The forward frame, the lab axis (0 = x, 1 = y) of forward motion, the tracked point."""
    fr, row = m.forward_frame()
    return fr, _AXES.index(fr.rows[row]), fr.points[0]


def body_link_poses(model: str | Model, shapes: np.ndarray, params: LinkParams = PAPER
                    ) -> np.ndarray:
    """SE(2) poses ``(x, y, beta)`` of every link in the forward frame, (..., n_links, 3)."""
    m = get_model(model)
    fr, _, _ = _frame(m)
    th = np.asarray(shapes, dtype=float)
    raw = fr.link_poses(th, m.resolve_params(params))
    return np.stack([raw[..., 1], raw[..., 2], raw[..., 0]], axis=-1)


def outer_tips(poses: np.ndarray, params: LinkParams) -> np.ndarray:
    """Outer tips (..., 2, 2) of the first and last link of poses (..., n_links, 3)."""
    first, last = poses[..., 0, :], poses[..., -1, :]
    d_first = np.stack([np.cos(first[..., 2]), np.sin(first[..., 2])], axis=-1)
    d_last = np.stack([np.cos(last[..., 2]), np.sin(last[..., 2])], axis=-1)
    return np.stack([first[..., :2] - params.a * d_first, last[..., :2] + params.a * d_last],
                    axis=-2)


@dataclass(frozen=True)
class LabMotion:
    """One stroke seen in the lab frame at ``t_k = k T/steps``, ``k = 0..steps``.

    ``times`` (steps+1,); ``shapes`` (steps+1, 2); ``g`` (steps+1, 3) the body frame's pose;
    ``links`` (steps+1, n_links, 3) the lab pose of every link; ``point`` (steps+1, 2) the lab
    position of the tracked point (flapper: middle joint; chain3: middle-link centre);
    ``trace`` (M+1, 2) the same point at the integration's finer sample times.
    """

    times: np.ndarray
    shapes: np.ndarray
    g: np.ndarray
    links: np.ndarray
    point: np.ndarray
    trace: np.ndarray


def lab_motion(model: str | Model, stroke: Stroke, params: LinkParams = PAPER, steps: int = 8
               ) -> LabMotion:
    """The body in the lab frame at ``steps + 1`` equally spaced times over one stroke.

    The stroke is resampled (same interpolant) onto ``n`` samples, a multiple of ``steps`` and
    at least the stroke's own ``N`` and :data:`MIN_LAB_SAMPLES`, and integrated by
    :func:`geoflap.dynamics.displacement.body_path`.
    """
    m = get_model(model)
    stroke = _check_stroke(stroke)
    params = _check_params(params)
    steps = check_int(steps, "steps (time steps per stroke)", 1)
    fr, _, point = _frame(m)
    n = steps * math.ceil(max(stroke.n, MIN_LAB_SAMPLES) / steps)
    fine = stroke if n == stroke.n else stroke.resampled(n)
    path = body_path(m, fine.samples, params, fr)
    every = n // steps
    shapes = np.vstack([fine.samples, fine.samples[:1]])[::every]
    g = path.g[::every]
    links = se2.compose(g[:, None, :], body_link_poses(m, shapes, params))
    trace = path.points[point]
    body0 = fr.point(point, shapes[0], m.resolve_params(params))
    trace = trace + body0  # body_path reports displacements; positions start at body0
    times = np.arange(steps + 1) * (stroke.period / steps)
    return LabMotion(times, shapes, g, links, trace[::every], trace)


def snapshot_poses(model: str | Model, stroke: Stroke, params: LinkParams = PAPER,
                   count: int = 9) -> LabMotion:
    """The lab motion at the ``count`` snapshot times ``t = k T/(count - 1)`` (unshifted)."""
    count = check_int(count, "count (number of snapshots)", 2)
    return lab_motion(model, stroke, params, count - 1)


def tip_paths(model: str | Model, stroke: Stroke, params: LinkParams = PAPER,
              times: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Times (M,) and the outer tips (M, 2, 2) in the body frame: ``[:, 0]`` the first link's
    (flapper: left, link 1; chain3: tail, link 1), ``[:, 1]`` the last link's."""
    stroke = _check_stroke(stroke)
    if times is None:
        times = np.arange(max(4 * stroke.n, 600)) * (stroke.period / max(4 * stroke.n, 600))
    times = np.asarray(times, dtype=float)
    shapes = stroke.evaluate(times)
    return times, outer_tips(body_link_poses(model, shapes, params), params)


def _draw_body(ax: plt.Axes, poses: np.ndarray, params: LinkParams, offset=(0.0, 0.0),
               gid: str | None = None, **style) -> list[Ellipse]:
    """One ellipse per link (semi-axes ``a``, ``b`` to scale) at poses (n_links, 3)."""
    patches = []
    style = {**_LINK_STYLE, **style}
    for i, (x, y, beta) in enumerate(poses):
        e = Ellipse((x + offset[0], y + offset[1]), 2 * params.a, 2 * params.b,
                    angle=math.degrees(beta), **style)
        if gid is not None:
            e.set_gid(f"{gid}-link{i + 1}")
        ax.add_patch(e)
        patches.append(e)
    return patches


def _body_extent(links: np.ndarray, params: LinkParams) -> tuple[np.ndarray, np.ndarray]:
    """Lower-left and upper-right corners of the boxes around ellipses (..., n_links, 3)."""
    c, s = np.abs(np.cos(links[..., 2])), np.abs(np.sin(links[..., 2]))
    half = np.stack([params.a * c + params.b * s, params.a * s + params.b * c], axis=-1)
    lo = (links[..., :2] - half).reshape(-1, 2).min(axis=0)
    hi = (links[..., :2] + half).reshape(-1, 2).max(axis=0)
    return lo, hi


def _time_label(k: int, steps: int) -> str:
    if k == 0:
        return "$t = 0$"
    if k == steps:
        return "$t = T$"
    j = math.gcd(k, steps)
    num, den = k // j, steps // j
    return f"$t = T/{den}$" if num == 1 else f"$t = {num}T/{den}$"


# ---------------------------------------------------------------------------- Fig. 4
def plot_stroke(
    model: str | Model,
    stroke: Stroke,
    params: LinkParams = PAPER,
    polygon: Polygon | None = None,
    ax: plt.Axes | None = None,
    ticks: int = 24,
    zoom: bool = False,
) -> plt.Axes:
    """Fig. 4: the stroke over the curvature map of the model's forward frame.

    The loop is the stroke's trigonometric interpolant; ``ticks`` short segments across it
    at ``t = k T/ticks`` (closely spaced where the stroke is slow); arrowheads at ``t = T/8,
    3T/8, 5T/8, 7T/8`` show the direction; a black dot marks ``theta(0)``. Shapes outside
    ``polygon`` (default the paper's diamond) are shaded, shapes where two links overlap are
    hatched, and the thin black contour is ``F = 0``, where the curvature changes sign.
    ``zoom`` limits the axes to the loop and its surroundings instead of the whole shape
    space.
    """
    m = get_model(model)
    stroke = _check_stroke(stroke)
    params = _check_params(params)
    ticks = check_int(ticks, "ticks (tick marks along the loop)", 0)
    ax = _new_axes(ax, (6.0, 6.0))
    curvature_map(m, params, polygon=polygon, ax=ax)
    big = max(8 * stroke.n, 1024)
    t = np.arange(big + 1) * (stroke.period / big)
    loop = stroke.evaluate(t)
    ax.plot(loop[:, 0], loop[:, 1], "-", color="k", lw=1.8, label="stroke", zorder=4)
    if zoom:
        lo, hi = loop.min(axis=0), loop.max(axis=0)
        pad = 0.35 * float(np.max(hi - lo)) + 0.1
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
    span = max(np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()))
    if ticks:
        tt = np.arange(ticks) * (stroke.period / ticks)
        p, v = stroke.evaluate(tt, derivative=True)
        speed = np.linalg.norm(v, axis=1, keepdims=True)
        normal = np.stack([-v[:, 1], v[:, 0]], axis=1) / np.where(speed > 0, speed, 1.0)
        half = 0.018 * span
        segs = np.stack([p - half * normal, p + half * normal], axis=1)
        ax.add_collection(LineCollection(segs, colors="k", linewidths=1.3, zorder=5))
    # direction: arrowheads at four times along the loop (a single one is easily missed)
    for frac in (0.125, 0.375, 0.625, 0.875):
        ta = frac * stroke.period
        p0, p1 = stroke.evaluate(np.array([ta - 0.01 * stroke.period,
                                           ta + 0.01 * stroke.period]))
        ax.add_patch(FancyArrowPatch(tuple(p0), tuple(p1), arrowstyle="-|>", mutation_scale=22,
                                     color=_ARROW_COLOUR, lw=0, zorder=6))
    start = stroke.samples[0]
    ax.plot(start[0], start[1], "o", color="k", ms=7, mec="w", mew=1.0, zorder=7,
            label=r"start, $t = 0$")
    collide = _collision_set(m, params, ax, polygon)
    D = float(net_displacement(m, stroke.samples, params))
    ax.set_title(f"{m.name}: stroke in shape space, $D = {D:.4g}\\,a$", fontsize=11)
    xl, yl = shape_labels(m)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    handles = [
        Line2D([], [], color="k", lw=1.8,
               label=f"stroke, ticks every $T/{ticks}$" if ticks else "stroke"),
        Line2D([], [], ls="none", marker=r"$\rightarrow$", color=_ARROW_COLOUR, ms=14,
               label="direction of motion"),
        Line2D([], [], ls="none", marker="o", color="k", mec="w", ms=7,
               label=r"start, $t = 0$"),
        Line2D([], [], color="k", lw=0.6, label=r"$F = 0$: the curvature changes sign"),
    ]
    if collide:
        handles.append(Patch(facecolor="none", edgecolor="0.25", hatch="////", lw=0.0,
                             label="links overlap (collision)"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2,
              fontsize=8, frameon=False)
    return ax


def _collision_set(m: Model, params: LinkParams, ax: plt.Axes, polygon: Polygon | None,
                   n: int = 161) -> bool:
    """Hatch the admissible shapes at which two links overlap (exact ellipse test; outside
    the polygon everything is shaded already); ``True`` when there are any."""
    from geoflap.admissible.region import collision_free, diamond

    poly = polygon if polygon is not None else diamond()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    t1, t2 = np.linspace(x0, x1, n), np.linspace(y0, y1, n)
    grid = np.stack(np.meshgrid(t1, t2, indexing="xy"), axis=-1)
    inside = poly.contains(grid, tol=1e-12)
    hit = np.zeros(inside.shape, bool)
    hit[inside] = ~collision_free(m, params, grid[inside])
    if not hit.any():
        return False
    with plt.rc_context({"hatch.color": "0.25", "hatch.linewidth": 0.6}):
        ax.contourf(t1, t2, hit.astype(float), levels=[0.5, 1.5], colors="none",
                    hatches=["////"], zorder=2)
        ax.contour(t1, t2, hit.astype(float), levels=[0.5], colors="0.25", linewidths=0.6,
                   zorder=2)
    return True


# ---------------------------------------------------------------------------- Fig. 5
def plot_snapshots(
    model: str | Model,
    stroke: Stroke,
    params: LinkParams = PAPER,
    count: int = 9,
    ax: plt.Axes | None = None,
    columns: int | None = None,
) -> plt.Axes:
    """Fig. 5: the body at ``t = k T/(count - 1)``, ``k = 0..count-1``, in the lab frame.

    Snapshot ``k`` sits in cell ``(k // columns, k % columns)`` (read left to right, top to
    bottom; default ``columns = ceil(count/2)`` for more than five snapshots): the lab frame
    shifted by a whole cell, so positions within the cells compare directly. In each cell
    a thin line through the start position of the tracked point (flapper: middle joint,
    red dot; chain3: middle-link centre), across the forward direction, shows how far it has
    moved; the last cell repeats the first snapshot (dashed outline) and an arrow ``D``
    gives the net motion between them.
    """
    m = get_model(model)
    params = _check_params(params)
    motion = snapshot_poses(m, stroke, params, count)
    count = motion.links.shape[0]
    if columns is None:
        columns = count if count <= 5 else math.ceil(count / 2)
    columns = check_int(columns, "columns (snapshots per row)", 1)
    rows = math.ceil(count / columns)
    _, fwd, point = _frame(m)
    across = 1 - fwd
    lo, hi = _body_extent(motion.links, params)
    lo, hi = np.minimum(lo, motion.point.min(axis=0)), np.maximum(hi, motion.point.max(axis=0))
    size = hi - lo
    cell = np.array([size[0] + 0.3 * max(size[0], 1.0), size[1] + 0.75 * max(size[1], 1.0)])
    # data window: cells, room above each for its time label, room for D beside the last
    x0, x1 = lo[0] - 0.1 * cell[0], lo[0] + (columns - 0.15) * cell[0]
    y1 = hi[1] + 0.35 * size[1]
    y0 = lo[1] - (rows - 1) * cell[1] - (0.35 if fwd == 0 else 0.1) * size[1]
    if ax is None:
        width = min(13.0, max(6.0, 2.5 * columns))
        height = width * (y1 - y0) / (x1 - x0) + 0.9
        ax = _new_axes(None, (width, height))
    offsets = np.array([[(k % columns) * cell[0], -(k // columns) * cell[1]]
                        for k in range(count)])
    ref = motion.point[0]
    steps = count - 1
    # the same D as every other figure and the report (the line integral at the samples)
    D = float(net_displacement(m, stroke.samples, params))

    def guide(off: np.ndarray, level: float, **style) -> None:
        line = np.empty((2, 2))
        line[:, across] = (lo[across] + off[across], hi[across] + off[across])
        line[:, fwd] = level + off[fwd]
        ax.plot(line[:, 0], line[:, 1], **{"color": "0.6", "lw": 0.8, "zorder": 1, **style})

    for k in range(count):
        off = offsets[k]
        guide(off, ref[fwd])
        _draw_body(ax, motion.links[k], params, off, gid=f"snapshot{k}", zorder=3)
        ax.plot(*(motion.point[k] + off), "o", color=_JOINT_COLOUR, ms=4, zorder=4)
        ax.text(off[0] + 0.5 * (lo[0] + hi[0]), off[1] + hi[1] + 0.1 * size[1],
                _time_label(k, steps), ha="center", va="bottom", fontsize=10)
    last = offsets[-1]
    _draw_body(ax, motion.links[0], params, last, gid="ghost", facecolor="none",
               edgecolor="0.3", linestyle="--", linewidth=0.8, zorder=2)
    guide(last, ref[fwd] + D, color=_JOINT_COLOUR, ls="--", lw=0.8)
    # dimension line for D beside the last snapshot (right of it for vertical motion,
    # below it for horizontal motion)
    a0 = ref + last
    a0[across] = (hi[across] + 0.06 * size[across]) if fwd == 1 else (
        lo[across] - 0.1 * size[across])
    a0[across] += last[across]
    a1 = a0.copy()
    a1[fwd] += D
    big = abs(D) > 0.12 * size[fwd]
    style = "<|-|>" if big else "|-|, widthA=0.25, widthB=0.25"
    ax.add_patch(FancyArrowPatch(tuple(a0), tuple(a1), arrowstyle=style,
                                 mutation_scale=9, color="k", lw=1.0, shrinkA=0, shrinkB=0,
                                 zorder=5))
    if fwd == 1:
        ax.annotate(f"$D = {D:.3g}\\,a$", xy=tuple(0.5 * (a0 + a1)), xytext=(5, 0),
                    textcoords="offset points", ha="left", va="center", fontsize=10)
    else:
        ax.annotate(f"$D = {D:.3g}\\,a$", xy=tuple(0.5 * (a0 + a1)), xytext=(0, -4),
                    textcoords="offset points", ha="center", va="top", fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_xticks([])
    ax.set_yticks([])
    for side in ax.spines.values():
        side.set_visible(False)
    what = "middle joint" if point == "middle_joint" else "middle-link centre"
    proxies = [
        Line2D([], [], ls="none", marker="o", color=_JOINT_COLOUR, ms=5, label=what),
        Line2D([], [], color="0.6", lw=0.8, label=f"{what} at $t = 0$"),
        Line2D([], [], color=_JOINT_COLOUR, ls="--", lw=0.8, label="after one stroke"),
        Line2D([], [], color="0.3", ls="--", lw=0.8, label="body at $t = 0$"),
    ]
    ax.legend(handles=proxies, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=4,
              frameon=False, fontsize=9, handlelength=1.6)
    ax.set_title(f"{m.name}: snapshots every $T/{steps}$ in the lab frame "
                 f"(shifted for visibility)", fontsize=11)
    return ax


# ---------------------------------------------------------------------------- Fig. 6(a)
def plot_tips(
    model: str | Model,
    stroke: Stroke,
    params: LinkParams = PAPER,
    ax: plt.Axes | None = None,
    dots: int = 15,
) -> plt.Axes:
    """Fig. 6(a): the paths of the two outer tips in the body frame over one stroke.

    Flapper: relative to the middle joint (symmetry axis ``+y``); chain3: relative to the
    middle link. Arrowheads midway between dots give the direction, filled dots the tips at
    ``t = k T/dots``
    (the one at ``t = 0`` with a black edge); the body at ``t = 0`` is drawn faintly.
    """
    m = get_model(model)
    stroke = _check_stroke(stroke)
    params = _check_params(params)
    dots = check_int(dots, "dots (dots along each tip path)", 1)
    own = ax is None
    ax = _new_axes(ax, (6.4, 4.6))
    big = max(8 * stroke.n, 1200)
    times, tips = tip_paths(m, stroke, params, np.arange(big + 1) * (stroke.period / big))
    names = ("left tip (link 1)", f"right tip (link {m.n_links})") if m.symmetric else (
        "tail tip (link 1)", f"head tip (link {m.n_links})")
    colours = ("#2171b5", "#d94801")
    body0 = body_link_poses(m, stroke.samples[0], params)
    _draw_body(ax, body0, params, facecolor="0.88", edgecolor="0.6", zorder=1, gid="body0")
    ax.plot(0.0, 0.0, "+", color="k", ms=10, mew=1.5, zorder=6,
            label="middle joint" if m.symmetric else "middle-link centre")
    _, dot_tips = tip_paths(m, stroke, params, np.arange(dots) * (stroke.period / dots))
    for j in range(2):
        path = tips[:, j]
        ax.plot(path[:, 0], path[:, 1], "-", color=colours[j], lw=1.6, label=names[j],
                zorder=3, gid=f"tip{j}")
        ax.plot(dot_tips[:, j, 0], dot_tips[:, j, 1], "o", color=colours[j], ms=5, zorder=4)
        ax.plot(dot_tips[0, j, 0], dot_tips[0, j, 1], "o", color=colours[j], ms=7, mec="k",
                mew=1.2, zorder=5)
        # arrowheads midway between dots (clear of them), above every other artist, with a
        # black edge so they read against the path of their own colour
        for frac in (np.arange(0, dots, max(1, dots // 4)) + 0.5) / dots:
            i = int(round(frac * big)) % big
            ax.add_patch(FancyArrowPatch(tuple(path[i - 1]), tuple(path[i + 1]),
                                         arrowstyle="-|>", mutation_scale=15,
                                         facecolor=colours[j], edgecolor="k", lw=0.6,
                                         shrinkA=0, shrinkB=0, zorder=8))
    if m.symmetric:
        ax.axvline(0.0, color="0.5", lw=0.7, ls=":", zorder=0)
    lo, hi = _body_extent(body0, params)
    pts = tips.reshape(-1, 2)
    lo, hi = np.minimum(lo, pts.min(axis=0)), np.maximum(hi, pts.max(axis=0))
    pad = 0.08 * float(np.max(hi - lo))
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + 2.5 * pad)  # room for the legend
    ax.set_aspect("equal")
    if own:  # fit the figure to the data's aspect ratio
        ratio = np.ptp(ax.get_ylim()) / np.ptp(ax.get_xlim())
        ax.figure.set_size_inches(6.4, float(np.clip(5.4 * ratio + 1.1, 3.0, 7.0)))
    frame = "middle joint" if m.symmetric else "middle link"
    ax.set_xlabel(f"$x$ (frame of the {frame}, units of $a$)")
    ax.set_ylabel("$y$" + (" (symmetry axis)" if m.symmetric else ""))
    ax.set_title(f"{m.name}: outer tips relative to the {frame}; dots every $T/{dots}$",
                 fontsize=11)
    ax.legend(fontsize=9, loc="best", framealpha=0.85)
    return ax


# ---------------------------------------------------------------------------- Fig. 6(b)
def displacement_curve(model: str | Model, stroke: Stroke, params: LinkParams = PAPER
                       ) -> tuple[np.ndarray, np.ndarray]:
    """``t/T`` (M+1,) and the tracked point's forward displacement (M+1,) over one stroke:
    flapper the middle joint along the symmetry axis, chain3 the middle-link centre along
    ``x`` of the initial body frame."""
    m = get_model(model)
    motion = lab_motion(m, stroke, params, 1)
    _, fwd, _ = _frame(m)
    y = motion.trace[:, fwd] - motion.trace[0, fwd]
    return np.linspace(0.0, 1.0, y.shape[0]), y


def forward_oriented(model: str | Model, stroke: Stroke, params: LinkParams = PAPER
                     ) -> Stroke:
    """The stroke run in the direction that swims forward (``D >= 0``): itself, or reversed.

    The reversed loop has the same ``W``, ``E`` and ``|D|``; figures and reports of computed
    optima show this orientation (a stroke the user gives is drawn as given)."""
    D = float(net_displacement(get_model(model), stroke.samples, params))
    return stroke.reversed() if D < 0 else stroke


def _phase_scores(y: np.ndarray, starts: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For a displacement curve ``y`` (M+1,) over one period (``y[0] = 0``, ``y[M] = D``):
    the overshoot beyond ``D`` and the dip below the start of the curve started at each grid
    index in ``starts``, and the periodic part ``y - D t/T`` there (all along ``sign(D)``)."""
    m = y.shape[0] - 1
    D = float(y[-1])
    sign = -1.0 if D < 0 else 1.0
    p = sign * (y[:-1] - D * np.arange(m) / m)  # periodic part, forward-signed
    i = np.arange(m + 1)
    shifted = p[(starts[:, None] + i) % m] - p[starts][:, None] + abs(D) * i / m
    return shifted.max(axis=1) - abs(D), -shifted.min(axis=1), p[starts]


def canonical_phase(model: str | Model, stroke: Stroke, params: LinkParams = PAPER
                    ) -> Stroke:
    """The stroke started at its *balanced phase*, the start every figure is drawn from.

    The paper (Figs. 5, 6b) shows the middle joint overshooting ``D`` and dipping below its
    start within one stroke; both depend on where the stroke starts. The balanced phase is
    the sample ``k`` to start from that makes the smaller of the two, ``min(overshoot,
    dip)``, largest (both as visible as the loop allows); ties (e.g. a displacement that
    never overshoots) go to the start where the periodic part of the displacement is lowest.
    The samples are only rotated (:meth:`Stroke.shifted`), so the loop, its timing and every
    number are unchanged, and the choice depends on the loop, not on where its samples
    began: every route to the figures (``reproduce``, ``optimize`` then ``plot``, the Python
    API) gives the same start.
    """
    m = get_model(model)
    stroke = _check_stroke(stroke)
    params = _check_params(params)
    n = stroke.n
    motion = lab_motion(m, stroke, params, n)  # trace on a grid that contains the samples
    _, fwd, _ = _frame(m)
    y = motion.trace[:, fwd] - motion.trace[0, fwd]
    every = (y.shape[0] - 1) // n
    candidates = np.arange(n)
    if n > 1024:  # a long stroke: every few samples is fine enough
        candidates = candidates[:: -(-n // 1024)]
    over, dip, p = _phase_scores(y, candidates * every)
    score = np.minimum(over, dip)
    span = float(np.ptp(y)) or 1.0
    near = np.flatnonzero(score >= score.max() - 1e-9 * span)
    k = int(candidates[near[np.argmin(p[near])]])
    return stroke if k == 0 else stroke.shifted(k)


def plot_displacement(
    model: str | Model,
    stroke: Stroke,
    params: LinkParams = PAPER,
    ax: plt.Axes | None = None,
) -> plt.Axes:
    """Fig. 6(b): forward displacement of the tracked point against ``t/T`` over one period,
    with ``D`` as a horizontal line and the maximum and minimum marked."""
    m = get_model(model)
    params = _check_params(params)
    stroke = _check_stroke(stroke)
    ax = _new_axes(ax, (6.0, 4.0))
    u, y = displacement_curve(m, stroke, params)
    D = float(net_displacement(m, stroke.samples, params))
    ax.axhline(0.0, color="0.55", lw=0.8, zorder=1)
    ax.axhline(D, color="#cb181d", lw=1.2, ls="--", zorder=2, label=f"$D = {D:.4g}\\,a$")
    ax.plot(u, y, "-", color="k", lw=1.8, zorder=3, gid="displacement")
    i_max, i_min = int(np.argmax(y)), int(np.argmin(y))
    span = float(max(y.max(), D, 0.0) - min(y.min(), D, 0.0)) or 1.0
    for i, name, dy, va in ((i_max, "max", 0.08, "bottom"), (i_min, "min", -0.08, "top")):
        ax.plot(u[i], y[i], "o", color="#2171b5", ms=6, zorder=4)
        ha = "left" if u[i] < 0.6 else "right"
        ax.annotate(f"{name} ${y[i]:.3g}$ at $t = {u[i]:.2f}\\,T$", xy=(u[i], y[i]),
                    xytext=(u[i] + (0.03 if ha == "left" else -0.03), y[i] + dy * span),
                    ha=ha, va=va, fontsize=9, color="#08519c",
                    arrowprops={"arrowstyle": "-", "color": "#08519c", "lw": 0.7})
    ax.set_xlim(0.0, 1.0)
    lo = min(y.min(), D, 0.0) - 0.22 * span
    hi = max(y.max(), D, 0.0) + 0.22 * span
    ax.set_ylim(lo, hi)
    ax.set_xlabel("$t/T$")
    if m.symmetric:
        ax.set_ylabel("middle joint along the axis (units of $a$)")
    else:
        ax.set_ylabel("middle link centre, $x$ (units of $a$)")
    # along the direction of D: beyond D is an overshoot, below 0 is backward motion
    sign = -1.0 if D < 0 else 1.0
    tol = 1e-6 * span
    over = "overshoots $D$" if (sign * y).max() > abs(D) + tol else "does not overshoot $D$"
    if D >= 0:
        dips = "dips below 0" if (sign * y).min() < -tol else "does not dip below 0"
    else:
        dips = "rises above 0" if (sign * y).min() < -tol else "does not rise above 0"
    ax.set_title(f"{m.name}: displacement over one stroke\n({over}, {dips})", fontsize=11)
    ax.legend(loc="best", fontsize=9, framealpha=0.85)
    ax.grid(alpha=0.25)
    return ax


# ---------------------------------------------------------------------------- movie
_MOVIE_SUFFIXES = (".gif", ".mp4")


def animate(
    model: str | Model,
    stroke: Stroke,
    params: LinkParams = PAPER,
    path: str | os.PathLike[str] = "swim.gif",
    strokes: int = 3,
    fps: float = 20,
    frames_per_stroke: int = 24,
    dpi: int = 80,
) -> Path:
    """A movie of ``strokes`` strokes in the lab frame with the trace of the tracked point.

    Stroke ``j`` starts at ``g(T)^j`` (the net motion composed once per period). The movie
    has ``strokes * frames_per_stroke + 1`` frames (the last at ``t = strokes T``). The
    suffix of ``path`` chooses the format: ``.gif`` (Pillow) or ``.mp4`` (needs ``ffmpeg``
    on ``PATH``). Written to a temporary file beside ``path`` (its folder created), then
    renamed. Returns ``path``.
    """
    m = get_model(model)
    stroke = _check_stroke(stroke)
    params = _check_params(params)
    strokes = check_int(strokes, "strokes (number of strokes to show)", 1)
    per = check_int(frames_per_stroke, "frames_per_stroke (frames per stroke)", 2)
    dpi = check_int(dpi, "dpi (dots per inch)", 10)
    if isinstance(fps, bool) or not isinstance(fps, numbers.Real) or not 0 < fps <= 120:
        raise ValueError(f"fps (frames per second) must be a number in (0, 120], got {fps!r}")
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix not in _MOVIE_SUFFIXES:
        raise ValueError(f"path {str(out)!r}: unknown movie type {out.suffix!r}; use .gif "
                         f"(Pillow) or .mp4 (ffmpeg)")
    if suffix == ".mp4" and shutil.which(plt.rcParams["animation.ffmpeg_path"]) is None:
        raise RuntimeError(f"writing {str(out)!r} needs ffmpeg on PATH (not found); install "
                           f"it (e.g. 'apt-get install ffmpeg') or write a .gif instead")
    out.parent.mkdir(parents=True, exist_ok=True)  # as save_figure: the folder on writing
    motion = lab_motion(m, stroke, params, per)
    net = motion.g[-1]
    starts = [np.zeros(3)]
    for _ in range(strokes):
        starts.append(se2.compose(starts[-1], net))
    frames_links, frames_point = [], []
    traces = []
    sub = (motion.trace.shape[0] - 1) // per
    for j in range(strokes):
        frames_links.append(se2.compose(starts[j], motion.links[:-1]))
        frames_point.append(se2.act(starts[j], motion.point[:-1]))
        traces.append(se2.act(starts[j], motion.trace[:-1]))
    frames_links.append(se2.compose(starts[-1], motion.links[:1]))
    frames_point.append(se2.act(starts[-1], motion.point[:1]))
    traces.append(se2.act(starts[-1], motion.trace[:1]))
    links = np.concatenate(frames_links)
    points = np.concatenate(frames_point)
    trace = np.concatenate(traces)
    n_frames = links.shape[0]
    lo, hi = _body_extent(links, params)
    pad = 0.08 * float(np.max(hi - lo)) + params.b
    box = hi - lo + 2 * pad
    height = float(np.clip(4.2 * box[1] / box[0] + 1.0, 2.4, 4.0))
    fig, ax = plt.subplots(figsize=(5.0, height), dpi=dpi, constrained_layout=True)
    ax.set_aspect("equal")
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_xlabel("$x$ (lab, units of $a$)")
    ax.set_ylabel("$y$ (lab)")
    D = float(net_displacement(m, stroke.samples, params))
    ax.set_title(f"{m.name}: {strokes} strokes, $D = {D:.3g}\\,a$ per stroke", fontsize=10)
    body = _draw_body(ax, links[0], params, zorder=3)
    (trail,) = ax.plot([], [], "-", color=_JOINT_COLOUR, lw=1.0, zorder=4)
    (dot,) = ax.plot([], [], "o", color=_JOINT_COLOUR, ms=4, zorder=5)
    clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, ha="left", va="top", fontsize=9)

    def draw(f: int):
        for e, (x, y, beta) in zip(body, links[f], strict=True):
            e.set_center((x, y))
            e.set_angle(math.degrees(beta))
        upto = trace[: f * sub + 1]
        trail.set_data(upto[:, 0], upto[:, 1])
        dot.set_data([points[f, 0]], [points[f, 1]])
        clock.set_text(f"$t = {f / per:.2f}\\,T$")
        return [*body, trail, dot, clock]

    writer: animation.AbstractMovieWriter
    if suffix == ".gif":
        writer = animation.PillowWriter(fps=fps)
    else:
        writer = animation.FFMpegWriter(fps=fps)
    fig.canvas.draw()
    fig.set_layout_engine("none")  # lay out once: the axes do not change between frames
    try:
        with atomic_path(out) as tmp, writer.saving(fig, str(tmp), dpi):
            for f in range(n_frames):
                draw(f)
                writer.grab_frame()
    finally:
        plt.close(fig)
    return out


def plot_small_stroke_map(model: str | Model, result, polygon: Polygon | None = None,
                          collision_free_at=None, ax: plt.Axes | None = None) -> plt.Axes:
    """The small-stroke limit ``delta_0`` (log scale) over shape space with its infimum.

    ``result``: a :class:`geoflap.analysis.smallstroke.SmallStrokeMap`.
    """
    from geoflap.admissible.region import diamond
    from geoflap.plot.shape_space import shape_labels

    m = get_model(model)
    poly = polygon if polygon is not None else diamond()
    ax = _new_axes(ax, (5.8, 4.8))
    finite = np.isfinite(result.values)
    shown = np.where(finite, np.log10(np.where(finite, result.values, 1.0)), np.nan)
    mesh = ax.pcolormesh(result.t1, result.t2, shown, cmap="viridis_r",
                         vmax=np.nanpercentile(shown, 95), shading="auto", rasterized=True)
    cb = ax.figure.colorbar(mesh, ax=ax)
    sym = r"W/|D|" if result.cost == "torque" else r"E/|D|"
    cb.set_label(rf"$\log_{{10}}\,\inf\ {sym}$ of vanishing strokes")
    for k, a in enumerate(result.at):
        ax.plot(*a, "r*", ms=14, mec="k", label="infimum" if k == 0 else None)
    if collision_free_at is not None:
        ax.plot(*collision_free_at, "wo", mec="k", ms=8, label="infimum, collision-free")
    verts = np.vstack([poly.vertices, poly.vertices[:1]])
    ax.plot(verts[:, 0], verts[:, 1], "k-", lw=1.0)
    ax.legend(loc="upper left", fontsize=9)  # outside the diamond: clear of the corners
    xl, yl = shape_labels(m)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    ax.set_aspect("equal")
    ax.set_title(f"{m.name}: small-stroke limit ({result.cost}, T = {result.period:g})",
                 fontsize=11)
    return ax


def plot_frontier(frontier, slope: float, cost: str = "torque", period: float = 1.0,
                  title: str = "", ax: plt.Axes | None = None,
                  converged: np.ndarray | None = None) -> plt.Axes:
    """The effort-displacement frontier with the small-stroke slope and, among the sampled
    converged points, the minimisers of the paper's ratio ``C/d`` (``p = 1``) and of the
    speed objective ``C/d^p`` (``p = 4`` for the torque cost ``W``, whose ``U^3 W_1/D^4``
    is the effort per distance at mean speed ``U``; ``p = 2`` for the energy ``E``).

    ``frontier``: a :class:`geoflap.analysis.frontier.Frontier`; ``converged`` (K,) bool:
    the points that are on the frontier (default: status ``CONVERGED``); the others are
    marked by crosses on the ``d`` axis, with no effort value. A minimiser at an end of the
    sampled range is labelled so: the true minimum then lies at or beyond that end.
    """
    ax = _new_axes(ax, (5.6, 4.2))
    ad, C = np.abs(frontier.d), np.asarray(frontier.W, float)
    ok = (np.array([st == "CONVERGED" for st in frontier.status]) if converged is None
          else np.asarray(converged, bool))
    sym = "W" if cost == "torque" else "E"
    p = 4 if cost == "torque" else 2
    ax.plot([0, ad[ok].max() if ok.any() else 1.0],
            [0, slope * (ad[ok].max() if ok.any() else 1.0)], "k--", lw=1,
            label=rf"small-stroke slope $\delta_0 = {slope:.4g}$")
    if ok.any():
        ax.plot(ad[ok], C[ok], "o-", color="C0", label=rf"frontier ${sym}^*(d)$")
        idx = np.flatnonzero(ok)

        def mark(power: int, marker: str, colour: str, what: str) -> None:
            k = int(idx[np.argmin(C[ok] / ad[ok] ** power)])
            end = " (end of range)" if k in (idx[0], idx[-1]) else ""
            ax.plot(ad[k], C[k], marker, ms=11, mfc="none", mec=colour, mew=2,
                    label=rf"least ${sym}/d^{{{power}}}$ sampled, {what}{end}")

        mark(1, "s", "C3", "paper $p = 1$")
        mark(p, "D", "C2", f"speed $p = {p}$")
    if (~ok).any():  # their effort is not a frontier value: marked on the d axis only
        ax.plot(ad[~ok], np.zeros(int((~ok).sum())), "x", color="0.4", ms=8, clip_on=False,
                label="not converged at this $d$ (no frontier value)")
    ax.set_xlabel(r"displacement per stroke $d$ (units of $a$)")
    ax.set_ylabel(rf"least effort per stroke ${sym}^*$ (T = {period:g})")
    ax.set_title((title or "effort-displacement frontier")
                 + f"\n$p$ = power of $d$ in ${sym}/d^p$: 1 the paper's ratio, {p} the effort "
                 "per distance at a fixed speed", fontsize=8.5)
    ax.legend(fontsize=7.5, loc="upper left")
    return ax

"""Figure commands of the ``geoflap`` command line: ``geoflap plot stroke|snapshots|tips|
displacement`` (the paper's Figs. 4, 5, 6a, 6b) and ``geoflap animate`` (a GIF or MP4).

Every command takes the stroke as ``--stroke FILE`` or ``--ellipse c1,c2,r1,r2[,tilt]``, the
physical options of :func:`geoflap.cli.main.physical_options` and ``--out``. Plots write the PNG
and a PDF beside it (:func:`geoflap.plot.shape_space.save_figure`, atomic).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from geoflap.cli.common import (
    EXIT_FAILED,
    FIGURE_SUFFIXES,
    default_output,
    fail,
    load_stroke,
    output_path,
    physical_options,
    polygon_option,
    settings_key,
)


def stroke_options(func: Callable[..., Any]) -> Callable[..., Any]:
    """Add ``--ellipse``, ``--stroke``, ``--period``, ``--samples``, ``--smooth``,
    ``--keep-phase``; pass ``stroke`` (re-phased by
    :func:`geoflap.plot.figures.canonical_phase` unless ``--keep-phase``)."""

    @click.option("--ellipse", default=None,
                  help="theta(t) = (c1,c2) + R(tilt)(r1 cos 2pi t/T, r2 sin 2pi t/T)")
    @click.option("--stroke", "stroke_file", type=click.Path(path_type=Path), default=None,
                  help="stroke file (.csv or .json with theta1, theta2 and optional t)")
    @click.option("--period", type=float, default=None,
                  help="period T (default 1 or the file's)")
    @click.option("--samples", default=256, show_default=True, help="samples for --ellipse")
    @click.option("--smooth", type=float, default=None, metavar="TOL",
                  help="remove the stroke file's harmonics below TOL rad (for noisy files)")
    @click.option("--keep-phase", is_flag=True,
                  help="start at the stroke's own t = 0 instead of the balanced phase (the "
                       "middle joint overshoots D as far as it dips below its start)")
    @functools.wraps(func)
    def wrapper(ellipse: str | None, stroke_file: Path | None, period: float | None,
                samples: int, smooth: float | None, keep_phase: bool, **kwargs: Any) -> Any:
        stroke = load_stroke(ellipse, stroke_file, period, samples, smooth)
        if not keep_phase:
            from geoflap.plot.figures import canonical_phase

            stroke = canonical_phase(kwargs["model"], stroke, kwargs["params"])
        return func(stroke=stroke, **kwargs)

    return wrapper


def _png(out: Path | None, kind: str, model, params, stroke, **settings: Any) -> Path:
    """The checked figure path: ``--out``, or ``results/plot/<kind>-<settings>.png``."""
    key = settings_key(f"{kind}-{model.name}", params=params.__dict__, period=stroke.period,
                       samples=stroke.samples, **settings)
    return output_path(default_output(out, "plot", key, suffix=".png"),
                       suffixes=FIGURE_SUFFIXES)


def _save(ax, out: Path) -> None:
    import matplotlib.pyplot as plt

    from geoflap.plot.shape_space import save_figure

    try:
        paths = save_figure(ax.figure, out, pdf=True)
    except OSError as exc:
        fail(f"--out {str(out)!r}: cannot write the figure ({exc})", EXIT_FAILED)
    finally:
        plt.close(ax.figure)
    click.echo("wrote " + ", ".join(str(p) for p in paths))


def _option_message(exc: Exception, names: tuple[str, ...]) -> str:
    """The figure function's message with its argument names spelled as options."""
    text = str(exc)
    for name in names:
        text = text.replace(f"{name} (", f"--{name.replace('_', '-')} (", 1)
    return text


def _draw(function: Callable[..., Any], *args: Any, **kwargs: Any):
    try:
        return function(*args, **kwargs)
    except (ValueError, TypeError) as exc:
        fail(_option_message(exc, tuple(kwargs)))


def _out(kind: str) -> Callable[..., Any]:
    return click.option("--out", type=click.Path(path_type=Path), default=None,
                        help=f"PNG to write (a PDF is written beside it)  [default: "
                             f"results/plot/{kind}-<settings>.png]")


@click.group()
def plot() -> None:
    """Draw the paper's figures 4, 5 and 6 for any model, stroke and links."""


@plot.command("stroke")
@physical_options
@stroke_options
@click.option("--polygon", default="diamond", show_default=True,
              help="admissible polygon shaded outside: diamond, diamond:R, thin, box:..., "
                   "vertices:...")
@click.option("--ticks", default=24, show_default=True,
              help="tick marks at equal time steps along the loop")
@click.option("--zoom", is_flag=True, help="limit the axes to the loop's neighbourhood")
@_out("stroke")
def plot_stroke_command(model, params, stroke, polygon, ticks, zoom, out) -> None:
    """The stroke over the curvature map, time ticks, direction, start (figure 4)."""
    from geoflap.plot.figures import plot_stroke

    poly = polygon_option(polygon)
    out = _png(out, "stroke", model, params, stroke, polygon=poly.vertices, ticks=ticks,
               zoom=zoom)
    ax = _draw(plot_stroke, model, stroke, params, polygon=poly, ticks=ticks, zoom=zoom)
    outside = int((poly.violation(stroke.samples) > 1e-12).sum())
    if outside:
        click.echo(f"note: {outside} of {stroke.n} samples lie outside {poly!r} "
                   f"(drawn over the shaded region)", err=True)
    _save(ax, out)


@plot.command("snapshots")
@physical_options
@stroke_options
@click.option("--count", default=9, show_default=True,
              help="snapshots at t = k T/(count-1), k = 0..count-1")
@click.option("--columns", type=int, default=None, help="snapshots per row (default: auto)")
@_out("snapshots")
def plot_snapshots_command(model, params, stroke, count, columns, out) -> None:
    """Snapshots of the body in the lab frame, links to scale (figure 5)."""
    from geoflap.plot.figures import plot_snapshots

    out = _png(out, "snapshots", model, params, stroke, count=count, columns=columns)
    ax = _draw(plot_snapshots, model, stroke, params, count=count, columns=columns)
    _save(ax, out)


@plot.command("tips")
@physical_options
@stroke_options
@click.option("--dots", default=15, show_default=True, help="dots along each path, every T/dots")
@_out("tips")
def plot_tips_command(model, params, stroke, dots, out) -> None:
    """Paths of the outer tips relative to the middle joint or link (figure 6a)."""
    from geoflap.plot.figures import plot_tips

    out = _png(out, "tips", model, params, stroke, dots=dots)
    ax = _draw(plot_tips, model, stroke, params, dots=dots)
    _save(ax, out)


@plot.command("displacement")
@physical_options
@stroke_options
@_out("displacement")
def plot_displacement_command(model, params, stroke, out) -> None:
    """Forward displacement over one period with D, max and min (figure 6b)."""
    from geoflap.plot.figures import plot_displacement

    out = _png(out, "displacement", model, params, stroke)
    ax = _draw(plot_displacement, model, stroke, params)
    _save(ax, out)


@click.command("animate")
@physical_options
@stroke_options
@click.option("--strokes", "n_strokes", default=3, show_default=True,
              help="number of strokes to show")
@click.option("--fps", default=20.0, show_default=True, help="frames per second")
@click.option("--frames-per-stroke", default=24, show_default=True, help="frames per period")
@click.option("--dpi", default=80, show_default=True, help="resolution of the frames")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="movie to write: .gif (Pillow) or .mp4 (needs ffmpeg)  [default: "
                   "results/animate/<settings>.gif]")
def animate_command(model, params, stroke, n_strokes, fps, frames_per_stroke, dpi, out) -> None:
    """A movie of the body swimming several strokes in the lab frame."""
    from geoflap.plot.figures import animate

    key = settings_key(f"swim-{model.name}", params=params.__dict__, period=stroke.period,
                       samples=stroke.samples, strokes=n_strokes, fps=fps,
                       frames=frames_per_stroke, dpi=dpi)
    out = output_path(default_output(out, "animate", key, suffix=".gif"),
                      suffixes=(".gif", ".mp4"))
    try:
        path = animate(model, stroke, params, out, strokes=n_strokes, fps=fps,
                       frames_per_stroke=frames_per_stroke, dpi=dpi)
    except (ValueError, TypeError, FileNotFoundError) as exc:
        fail(_option_message(exc, ("strokes", "frames_per_stroke", "fps", "dpi")))
    except RuntimeError as exc:
        fail(str(exc), EXIT_FAILED)
    click.echo(f"wrote {path}")

"""The ``geoflap`` command line (click). Every command takes the physical parameters the same
way: ``--a --b-over-a --c --rho-s --rho-f`` (paper defaults 1, 0.1, 0, 1, 1)."""

from __future__ import annotations

import functools
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click
import numpy as np

from geoflap.models import MODELS, get_model
from geoflap.params import LinkParams


def _fail(message: str) -> None:
    raise click.UsageError(message)


def physical_options(func: Callable[..., Any]) -> Callable[..., Any]:
    """Add ``--model`` and the physical parameters; pass ``model`` and ``params``."""

    @click.option("--model", default="flapper4", show_default=True,
                  type=click.Choice(sorted(MODELS)), help="swimmer model")
    @click.option("--a", "a", default=1.0, show_default=True, help="semi-major axis a")
    @click.option("--b-over-a", default=0.1, show_default=True, help="aspect ratio b/a (< 1)")
    @click.option("--c", "c", default=0.0, show_default=True, help="joint gap beyond the tips")
    @click.option("--rho-s", default=1.0, show_default=True, help="solid density")
    @click.option("--rho-f", default=1.0, show_default=True, help="fluid density")
    @functools.wraps(func)
    def wrapper(model: str, a: float, b_over_a: float, c: float, rho_s: float, rho_f: float,
                **kwargs: Any) -> Any:
        try:
            params = LinkParams(a=a, b_over_a=b_over_a, c=c, rho_s=rho_s, rho_f=rho_f)
        except ValueError as exc:
            _fail(str(exc))
        return func(model=get_model(model), params=params, **kwargs)

    return wrapper


def parse_pair(text: str, option: str) -> np.ndarray:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        _fail(f"{option} takes two numbers 'T1,T2', got {text!r}")
    if len(values) != 2 or not all(np.isfinite(values)):
        _fail(f"{option} takes two finite numbers 'T1,T2', got {text!r}")
    return np.array(values)


@click.group()
@click.version_option(package_name="geoflap")
def main() -> None:
    """Geometric mechanics of swimming in a perfect fluid (Ross 2006 and beyond)."""


@main.command()
@click.option("--check", is_flag=True, help="exit 1 if the generated code is stale")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="generated-code folder (default geoflap/_generated)")
@click.option("--latex", type=click.Path(path_type=Path), default=None,
              help="write the derived expressions as a LaTeX document instead")
def derive(check: bool, out: Path | None, latex: Path | None) -> None:
    """Regenerate the NumPy model code from the SymPy derivations."""
    from geoflap.derive import run

    sys.exit(run(check=check, out=out, latex=latex))


def _polygon(text: str):
    from geoflap.admissible import parse_polygon

    try:
        return parse_polygon(text)
    except ValueError as exc:
        _fail(f"--polygon: {exc}")


@main.command()
@physical_options
@click.option("--frame", default=None, help="body frame (default: the model's forward frame)")
@click.option("--row", default=None, help="group row to map (x, y or beta; default forward)")
@click.option("--polygon", default="diamond", show_default=True,
              help="admissible polygon: diamond, diamond:R, thin, box:..., vertices:...")
@click.option("--grid", default=301, show_default=True, help="grid points per axis")
@click.option("--out", type=click.Path(path_type=Path), default=Path("curvature.png"),
              show_default=True, help="PNG to write (a PDF is written beside it)")
def curvature(model, params, frame, row, polygon, grid, out) -> None:
    """Write a PNG map of the curvature F over shape space."""
    import matplotlib.pyplot as plt

    from geoflap.plots import curvature_map, save_figure

    try:
        ax = curvature_map(model, params, frame=frame, row=row, polygon=_polygon(polygon),
                           n=grid)
    except ValueError as exc:
        _fail(str(exc))
    paths = save_figure(ax.figure, out, pdf=True)
    plt.close(ax.figure)
    click.echo("wrote " + ", ".join(str(p) for p in paths))


@main.command()
@physical_options
@click.option("--frame", default=None, help="body frame (flapper4: middle, middle-se2, link3)")
@click.option("--at", "at", required=True, help="shape 'T1,T2' in radians")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def connection(model, params, frame, at, as_json) -> None:
    """Print A, dA, DA and M at one shape."""
    from geoflap.connection import exterior_derivative, total_curvature
    from geoflap.reduction import reduce

    theta = parse_pair(at, "--at")
    try:
        fr = model.frame(frame)
    except ValueError as exc:
        _fail(str(exc))
    red = reduce(model, theta, params, fr)
    out: dict[str, Any] = {
        "model": model.name,
        "frame": fr.name,
        "rows": list(fr.rows),
        "theta": theta.tolist(),
        "A": red.A.tolist(),
        "dA": exterior_derivative(model, theta, params, fr).tolist(),
        "M": red.M.tolist(),
    }
    if not fr.abelian:
        out["DA"] = total_curvature(model, theta, params, fr).tolist()
    if as_json:
        click.echo(json.dumps(out))
        return
    click.echo(f"{model.name}, frame {fr.name}, theta = {theta.tolist()}")
    for key in ("A", "dA", "DA", "M"):
        if key in out:
            click.echo(f"{key:>3} = {np.array2string(np.asarray(out[key]), precision=10)}")



def _ellipse_spec(text: str) -> tuple[np.ndarray, np.ndarray, float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        _fail(f"--ellipse takes 'c1,c2,r1,r2[,tilt]' (numbers), got {text!r}")
    if len(values) not in (4, 5) or not all(np.isfinite(values)):
        _fail(f"--ellipse takes 4 or 5 finite numbers 'c1,c2,r1,r2[,tilt]', got {text!r}")
    tilt = values[4] if len(values) == 5 else 0.0
    return np.array(values[:2]), np.array(values[2:4]), tilt


def load_stroke(ellipse: str | None, stroke: Path | None, period: float | None, samples: int):
    """The stroke given on the command line (``--ellipse`` or ``--stroke FILE``)."""
    from geoflap.stroke import Stroke

    if (ellipse is None) == (stroke is None):
        _fail("give exactly one of --ellipse c1,c2,r1,r2[,tilt] or --stroke FILE")
    if period is not None and (not np.isfinite(period) or period <= 0):
        _fail(f"--period must be finite and > 0, got {period}")
    try:
        if ellipse is not None:
            centre, radii, tilt = _ellipse_spec(ellipse)
            return Stroke.ellipse(centre, radii, tilt, n=samples,
                                  period=1.0 if period is None else period)
        loaded = Stroke.load(stroke)
        return loaded if period is None else loaded.with_period(period)
    except (ValueError, OSError) as exc:
        _fail(str(exc))


@main.command()
@physical_options
@click.option("--ellipse", default=None,
              help="theta(t) = (c1,c2) + R(tilt)(r1 cos 2pi t/T, r2 sin 2pi t/T)")
@click.option("--stroke", type=click.Path(path_type=Path), default=None,
              help="stroke file (.csv or .json with theta1, theta2 and optional t)")
@click.option("--period", type=float, default=None, help="period T (default 1 or the file's)")
@click.option("--samples", default=256, show_default=True, help="samples for --ellipse")
@click.option("--polygon", default="diamond", show_default=True, help="admissible polygon")
@click.option("--allow-outside", is_flag=True, help="evaluate strokes outside the polygon")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def evaluate(model, params, ellipse, stroke, period, samples, polygon, allow_outside,
             as_json) -> None:
    """Print D, W, delta, the net rotation and admissibility of one stroke."""
    from geoflap.efficiency import evaluate as run

    s = load_stroke(ellipse, stroke, period, samples)
    poly = _polygon(polygon)
    e = run(model, s.samples, s.period, params, poly)
    out = {
        "model": model.name,
        "D": float(e.D),
        "W": float(e.W),
        "delta": float(e.delta),
        "E": float(e.E),
        "energy_per_distance": float(e.energy_per_distance),
        "net_rotation": float(e.net_rotation) + 0.0,
        "admissible": bool(e.admissible),
        "max_violation": float(e.max_violation),
        "period": s.period,
        "samples": s.n,
    }
    if not e.admissible and not allow_outside:
        try:
            s.check_admissible(poly)
        except ValueError as exc:
            raise click.ClickException(f"{exc} (on the command line: --allow-outside)") from None
    if e.degenerate:
        raise click.ClickException(
            f"degenerate stroke: D = {float(e.D):.3g} (zero net displacement: a reciprocal or "
            f"zero-area loop), so delta = W/|D| is undefined; W = {float(e.W):.6g}")
    if as_json:
        click.echo(json.dumps(out))
        return
    click.echo(f"{model.name} stroke: {s.n} samples, period T = {s.period:g}")
    rows = [("D", "net displacement per stroke"), ("W", "torque effort integral |tau|^2 dt"),
            ("delta", "inefficiency W/|D|"), ("E", "energy cost integral thetadot^T M thetadot"),
            ("net_rotation", "net rotation per stroke (rad)")]
    for key, label in rows:
        click.echo(f"  {key:<13} {out[key]:>16.10g}   {label}")
    click.echo(f"  {'admissible':<13} {str(out['admissible']):>16}   inside {poly!r}")


# Job commands live in their own modules and register themselves on ``main``.
# (one import per module, below this line)
from geoflap import cli_analysis, cli_figures, cli_optimize, cli_relax

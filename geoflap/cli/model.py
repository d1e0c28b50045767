"""Commands on one model: derive its code, map its curvature, print its connection, evaluate
a stroke."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import click
import numpy as np

from geoflap.cli.common import (
    fail,
    load_stroke,
    parse_numbers,
    physical_options,
    polygon_option,
)


@click.command()
@click.option("--check", is_flag=True, help="exit 1 if the generated code is stale")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="generated-code folder (default geoflap/model/_generated)")
@click.option("--latex", type=click.Path(path_type=Path), default=None,
              help="write the derived expressions as a LaTeX document instead")
@click.option("--model", "model_file", type=click.Path(path_type=Path), default=None,
              help="a model file (.toml): derive it into the cache (with --latex: typeset it)")
def derive(check: bool, out: Path | None, latex: Path | None, model_file: Path | None) -> None:
    """Regenerate the NumPy model code from the SymPy derivations."""
    if model_file is not None:
        from geoflap.io import atomic_write
        from geoflap.model.derive.fourier import latex_document
        from geoflap.model.registry import get_model

        try:
            m = get_model(str(model_file))
        except ValueError as exc:
            fail(f"--model: {exc}")
        if latex is not None:
            atomic_write(latex, latex_document(m.spec))
            click.echo(f"wrote {latex}")
        else:
            click.echo(f"{m.name}: {m.n_links} links, shape {', '.join(m.shape_names)}, "
                       f"frame {m.default_frame}; derived code in {m.frame().module.__file__}")
        return
    from geoflap.model.derive.generate import DEFAULT_OUT, run

    sys.exit(run(check=check, out=out or DEFAULT_OUT, latex=latex))


@click.command()
@physical_options
@click.option("--frame", default=None, help="body frame (default: the model's forward frame; "
              "model files: link:K or joint:K)")
@click.option("--row", default=None, help="group row to map (x, y or beta; default forward)")
@click.option("--polygon", default="diamond", show_default=True,
              help="admissible polygon: diamond, diamond:R, thin, box:..., vertices:...")
@click.option("--grid", default=301, show_default=True, help="grid points per axis")
@click.option("--out", type=click.Path(path_type=Path), default=Path("curvature.png"),
              show_default=True, help="PNG to write (a PDF is written beside it)")
def curvature(model, params, frame, row, polygon, grid, out) -> None:
    """Write a PNG map of the curvature F over shape space."""
    import matplotlib.pyplot as plt

    from geoflap.plot.shape_space import curvature_map, save_figure

    try:
        ax = curvature_map(model, params, frame=frame, row=row, polygon=polygon_option(polygon),
                           n=grid)
    except ValueError as exc:
        fail(str(exc))
    paths = save_figure(ax.figure, out, pdf=True)
    plt.close(ax.figure)
    click.echo("wrote " + ", ".join(str(p) for p in paths))


@click.command()
@physical_options
@click.option("--frame", default=None, help="body frame (flapper4: middle, middle-se2, link3; "
              "model files: link:K or joint:K)")
@click.option("--at", "at", required=True, help="shape 'T1,T2' (or 'q1,...,qn') in radians")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def connection(model, params, frame, at, as_json) -> None:
    """Print A, dA, DA and M at one shape."""
    from geoflap.geometry.local_connection import curvature_components
    from geoflap.geometry.reduction import reduce

    theta = parse_numbers(at, "--at", model.n_shape)
    try:
        fr = model.frame(frame)
    except ValueError as exc:
        fail(str(exc))
    red = reduce(model, theta, params, fr)
    out: dict[str, Any] = {
        "model": model.name,
        "frame": fr.name,
        "rows": list(fr.rows),
        "theta": theta.tolist(),
        "A": red.A.tolist(),
        "dA": _plane(curvature_components(model, theta, params, fr, bracket=False)),
        "M": red.M.tolist(),
    }
    if not fr.group.commutative:
        out["DA"] = _plane(curvature_components(model, theta, params, fr))
    if as_json:
        click.echo(json.dumps(out))
        return
    click.echo(f"{model.name}, frame {fr.name}, theta = {theta.tolist()}")
    for key in ("A", "dA", "DA", "M"):
        if key in out:
            click.echo(f"{key:>3} = {np.array2string(np.asarray(out[key]), precision=10)}")


def _plane(components: np.ndarray) -> list:
    """``(k,)`` for two shape variables; else the components ``[i][j]`` (i < j of (n, n, k))."""
    if components.shape[-2] == 2:
        return components[0, 1].tolist()
    return components.tolist()



@click.command()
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
    from geoflap.dynamics.efficiency import evaluate as run

    s = load_stroke(ellipse, stroke, period, samples)
    poly = polygon_option(polygon)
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



"""Commands on one model: derive its code, map its curvature, print its connection, evaluate
a stroke."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import click

from geoflap.cli.common import (
    EXIT_FAILED,
    FIGURE_SUFFIXES,
    check_finite,
    default_output,
    echo_json,
    extreme_inputs,
    fail,
    load_stroke,
    output_path,
    parse_numbers,
    physical_options,
    polygon_option,
    settings_key,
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

    if latex is not None:
        output_path(latex, "--latex", suffixes=(".tex",), create=True)
    if out is not None:
        output_path(out, "--out", folder=True, create=True)
    sys.exit(run(check=check, out=out or DEFAULT_OUT, latex=latex))


@click.command()
@physical_options
@click.option("--frame", default=None, help="body frame (default: the model's forward frame; "
              "model files: link:K or joint:K)")
@click.option("--row", default=None, help="group row to map (x, y or beta; default forward)")
@click.option("--polygon", default="diamond", show_default=True,
              help="admissible polygon: diamond, diamond:R, thin, box:..., vertices:...")
@click.option("--grid", default=301, show_default=True, help="grid points per axis")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="PNG to write (a PDF is written beside it)  [default: "
                   "results/curvature/<settings>.png]")
def curvature(model, params, frame, row, polygon, grid, out) -> None:
    """Write a PNG map of the curvature F over shape space."""
    poly = polygon_option(polygon)
    if grid < 11:
        fail(f"--grid must be an integer >= 11 (grid points per axis), got {grid}")
    out = output_path(default_output(out, "curvature", settings_key(
        f"{model.name}-{frame or 'forward'}-{row or 'forward'}", params=params.__dict__,
        polygon=poly.vertices, grid=grid), suffix=".png"), suffixes=FIGURE_SUFFIXES)
    import matplotlib.pyplot as plt

    from geoflap.plot.shape_space import curvature_map, save_figure

    try:
        ax = curvature_map(model, params, frame=frame, row=row, polygon=poly, n=grid)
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
    import numpy as np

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
    cause = "the shape --at or the physical parameters are outside the model's range"
    check_finite({f"{k}[{i}]": float(v) for k in ("A", "dA", "DA", "M") if k in out
                  for i, v in enumerate(np.ravel(out[k]))}, cause)
    if as_json:
        echo_json(out)
        return
    click.echo(f"{model.name}, frame {fr.name}, theta = {theta.tolist()}")
    for key in ("A", "dA", "DA", "M"):
        if key in out:
            click.echo(f"{key:>3} = {np.array2string(np.asarray(out[key]), precision=10)}")


def _plane(components: Any) -> list:
    """``(k,)`` for two shape variables; else the components ``[i][j]`` (i < j of (n, n, k))."""
    if components.shape[-2] == 2:
        return components[0, 1].tolist()
    return components.tolist()



#: Magnitudes a printed number may take: inside the normal range of doubles with room to
#: spare (below it a nonzero effort underflows to 0, above it to inf).
_TINY, _HUGE = 1e-290, 1e290


def _period_range(W1: float, E1: float) -> tuple[float, float]:
    """The periods ``T`` at which ``W = W_1/T^3`` and ``E = E_1/T`` stay representable."""
    lo, hi = 0.0, math.inf
    if W1 > 0:
        lo, hi = max(lo, (W1 / _HUGE) ** (1 / 3)), min(hi, (W1 / _TINY) ** (1 / 3))
    if E1 > 0:
        lo, hi = max(lo, E1 / _HUGE), min(hi, E1 / _TINY)
    return lo, hi


@click.command()
@physical_options
@click.option("--ellipse", default=None,
              help="theta(t) = (c1,c2) + R(tilt)(r1 cos 2pi t/T, r2 sin 2pi t/T)")
@click.option("--stroke", type=click.Path(path_type=Path), default=None,
              help="stroke file (.csv or .json with theta1, theta2 and optional t)")
@click.option("--period", type=float, default=None, help="period T (default 1 or the file's)")
@click.option("--samples", default=256, show_default=True, help="samples for --ellipse")
@click.option("--smooth", type=float, default=None, metavar="TOL",
              help="remove the stroke file's harmonics below TOL rad (for noisy files)")
@click.option("--polygon", default="diamond", show_default=True, help="admissible polygon")
@click.option("--allow-outside", is_flag=True, help="evaluate strokes outside the polygon")
@click.option("--estimates", "with_estimates", is_flag=True,
              help="also the net motion's estimates: exact, BVI, corrected BVI, second order")
@click.option("--frame", default=None,
              help="frame of --estimates: an SE(2) frame of the model (default its first) or "
                   "'optimal' (the minimum-perturbation frame)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def evaluate(model, params, ellipse, stroke, period, samples, smooth, polygon, allow_outside,
             with_estimates, frame, as_json) -> None:
    """Print D, W, delta, the net rotation and admissibility of one stroke."""
    from geoflap.dynamics.efficiency import evaluate as run

    s = load_stroke(ellipse, stroke, period, samples, smooth)
    poly = polygon_option(polygon)
    # evaluated at T = 1 and scaled exactly (W ~ T^-3, E ~ T^-1, D independent of T): no
    # intermediate under- or overflow for periods far from 1
    e = run(model, s.samples, 1.0, params, poly)
    if not e.admissible and not allow_outside:
        try:
            s.check_admissible(poly)
        except ValueError as exc:
            fail(f"{exc} (on the command line: --allow-outside)")
    far = extreme_inputs(params)
    cause = (f"the physical parameters {far} are outside the range where double precision "
             f"holds the results" if far else
             "the stroke or the parameters are outside the model's range")
    D, W1, E1 = float(e.D), float(e.W), float(e.E)
    check_finite({"D": D, "W at T = 1": W1, "E at T = 1": E1}, cause)
    if e.degenerate:
        fail(f"degenerate stroke: D = {D:.3g} is at rounding level for a loop of this size "
             f"(a point, a reciprocal or a zero-area loop), so delta = W/|D| is undefined")
    lo, hi = _period_range(W1, E1)
    if not lo <= s.period <= hi:
        fail(f"--period {s.period:g}: W = W_1/T^3 and E = E_1/T (W_1 = {W1:.6g}, E_1 = "
             f"{E1:.6g} at T = 1) leave the range of double precision for this T; results "
             f"are trustworthy for {lo:.3g} <= T <= {hi:.3g}", EXIT_FAILED)
    T = s.period
    W, E = W1 / T**3, E1 / T
    out = {
        "model": model.name,
        "D": D,
        "W": W,
        "delta": W / abs(D),
        "E": E,
        "energy_per_distance": E / abs(D),
        "net_rotation": float(e.net_rotation) + 0.0,
        "admissible": bool(e.admissible),
        "max_violation": float(e.max_violation),
        "period": T,
        "samples": s.n,
    }
    numbers = {k: v for k, v in out.items() if isinstance(v, float)}
    check_finite(numbers, cause)
    tiny = {k: v for k, v in numbers.items() if k in ("W", "E", "delta",
            "energy_per_distance") and abs(v) < _TINY}
    if tiny:
        fail(f"the result underflows ({', '.join(f'{k} = {v:g}' for k, v in tiny.items())}): "
             f"the inputs {far or '(stroke and parameters)'} are outside the range where "
             f"double precision holds the results", EXIT_FAILED)
    if frame is not None and not with_estimates:
        fail("--frame selects the frame of --estimates; add --estimates")
    if with_estimates:
        from geoflap.cli.coordinates import estimates_object

        est = estimates_object(model, params, s.samples, frame)
        out["estimates"], out["estimates_frame"] = est["estimates"], est["frame"]
    if as_json:
        echo_json(out)
        return
    click.echo(f"{model.name} stroke: {s.n} samples, period T = {s.period:g}")
    rows = [("D", "net displacement per stroke"), ("W", "torque effort integral |tau|^2 dt"),
            ("delta", "inefficiency W/|D|"), ("E", "energy cost integral thetadot^T M thetadot"),
            ("net_rotation", "net rotation per stroke (rad)")]
    for key, label in rows:
        click.echo(f"  {key:<13} {out[key]:>16.10g}   {label}")
    click.echo(f"  {'admissible':<13} {str(out['admissible']):>16}   inside {poly!r}")
    if with_estimates:
        click.echo(f"  net motion (x, y, beta) in frame {out['estimates_frame']}:")
        for name, v in out["estimates"].items():
            click.echo(f"  {name:>13} {v['x']:+.6e} {v['y']:+.6e} {v['beta']:+.6e}")

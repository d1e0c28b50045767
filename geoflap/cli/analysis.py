"""``geoflap smallstroke`` and ``geoflap frontier``: what the paper's objective does."""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

from geoflap.cli.common import fail, physical_options, polygon_option


@click.command()
@physical_options
@click.option("--cost", type=click.Choice(["torque", "energy"]), default="torque",
              show_default=True)
@click.option("--period", type=float, default=1.0, show_default=True)
@click.option("--polygon", default="diamond", show_default=True, help="admissible polygon")
@click.option("--grid", default=201, show_default=True, help="grid points per axis")
@click.option("--collision-free", is_flag=True,
              help="also the infimum over the exact collision-free shapes of the grid")
@click.option("--out", type=click.Path(path_type=Path), default=Path("smallstroke.png"),
              show_default=True, help="figure (PNG, PDF beside it)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def smallstroke(model, params, cost, period, polygon, grid, collision_free, out,
                as_json) -> None:
    """Map the small-stroke limit of cost per distance; print its infimum and where."""
    import matplotlib.pyplot as plt

    from geoflap.analysis.smallstroke import infimum
    from geoflap.plot.figures import plot_small_stroke_map
    from geoflap.plot.shape_space import save_figure

    if grid < 11:
        fail(f"--grid must be >= 11, got {grid}")
    res_poly = polygon_option(polygon)
    try:
        res = infimum(model, params, res_poly, period, cost, grid)
    except ValueError as exc:
        fail(str(exc))
    out_json = {"model": model.name, "cost": cost, "period": period,
                "infimum": res.infimum, "at": [list(a) for a in res.at]}
    if collision_free:
        from geoflap.admissible.region import collision_free as free

        pts = np.stack(np.meshgrid(res.t1, res.t2, indexing="xy"), axis=-1)
        ok = free(model, params, pts) & np.isfinite(res.values)
        k = np.unravel_index(np.argmin(np.where(ok, res.values, np.inf)), ok.shape)
        out_json["collision_free_infimum"] = float(res.values[k])
        out_json["collision_free_at"] = [float(res.t1[k[1]]), float(res.t2[k[0]])]
    fig, ax = plt.subplots(figsize=(5.8, 4.8), constrained_layout=True)
    plot_small_stroke_map(model, res, res_poly, out_json.get("collision_free_at"), ax=ax)
    sym = r"W/|D|" if cost == "torque" else r"E/|D|"
    paths = save_figure(fig, out, pdf=True)
    plt.close(fig)
    if as_json:
        click.echo(json.dumps(out_json))
        return
    click.echo(f"infimum of {sym} over vanishing strokes: {res.infimum:.8g}")
    for a in res.at:
        click.echo(f"  attained (in the limit) at theta = ({a[0]:.6f}, {a[1]:.6f})")
    if collision_free:
        click.echo(f"over collision-free grid shapes: {out_json['collision_free_infimum']:.8g} "
                   f"at {tuple(round(v, 4) for v in out_json['collision_free_at'])}")
    click.echo("wrote " + ", ".join(str(p) for p in paths))


@click.command()
@physical_options
@click.option("--cost", type=click.Choice(["torque", "energy"]), default="torque",
              show_default=True)
@click.option("--period", type=float, default=1.0, show_default=True)
@click.option("--polygon", default="diamond", show_default=True, help="admissible polygon")
@click.option("--dmin", type=float, default=0.01, show_default=True, help="smallest d")
@click.option("--dmax", type=float, default=1.5, show_default=True, help="largest d")
@click.option("--points", default=10, show_default=True, help="frontier points (log-spaced)")
@click.option("--nodes", default=32, show_default=True, help="time nodes per stroke")
@click.option("--max-iter", default=150, show_default=True)
@click.option("--out", type=click.Path(path_type=Path), default=Path("results/frontier"),
              show_default=True, help="folder for frontier.json, frontier.png/.pdf, strokes")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def frontier(model, params, cost, period, polygon, dmin, dmax, points, nodes, max_iter, out,
             as_json) -> None:
    """Trace the least-effort frontier W*(d) by warm-started continuation in d."""
    import matplotlib.pyplot as plt

    from geoflap.analysis.frontier import trace_frontier
    from geoflap.analysis.smallstroke import infimum, optimal_small_stroke
    from geoflap.optimize.scp import Problem
    from geoflap.plot.figures import plot_frontier
    from geoflap.plot.shape_space import save_figure

    if not (0 < dmin < dmax) or points < 2 or nodes < 8:
        fail(f"need 0 < --dmin < --dmax, --points >= 2 and --nodes >= 8; got dmin={dmin}, "
              f"dmax={dmax}, points={points}, nodes={nodes}")
    poly = polygon_option(polygon)
    try:
        problem = Problem(model=model.name, params=params, objective="distance", cost=cost,
                          period=period, distance=dmin, polygon=poly)
    except ValueError as exc:
        fail(str(exc))
    small = infimum(model, params, poly, period, cost, 101)
    # start from the best small stroke, pulled inside the polygon
    centre = np.asarray(small.at[0])
    inner = poly.vertices.mean(axis=0)
    start = optimal_small_stroke(model, centre + 0.08 * (inner - centre), 0.05, params,
                                 period, cost, n=nodes)
    res = trace_frontier(problem, start, np.geomspace(dmin, dmax, points), nodes, max_iter)
    out.mkdir(parents=True, exist_ok=True)
    files = [str(s.save(out / f"frontier_{k:02d}.json")) for k, s in enumerate(res.strokes)]
    table = [{"d": float(d), "W": float(w), "W_over_d": float(w / abs(d)), "status": st,
              "stroke_file": f} for d, w, st, f in zip(res.d, res.W, res.status, files,
                                                       strict=True)]
    report = {"model": model.name, "cost": cost, "period": period, "frontier": table,
              "small_stroke_slope": small.infimum,
              "paper_optimum": table[res.paper_index], "speed_optimum": table[res.speed_index]}
    _write_json(out / "frontier.json", report)
    fig, ax = plt.subplots(figsize=(5.6, 4.2), constrained_layout=True)
    plot_frontier(res, small.infimum, cost, period,
                  f"{model.name}: effort-displacement frontier", ax=ax)
    save_figure(fig, out / "frontier.png", pdf=True)
    plt.close(fig)
    if as_json:
        click.echo(json.dumps(report))
        return
    click.echo(f"{'d':>10} {'C*':>14} {'C*/d':>12}  status")
    for row in table:
        click.echo(f"{row['d']:>10.5f} {row['W']:>14.6g} {row['W_over_d']:>12.6g}  "
                   f"{row['status']}")
    click.echo(f"small-stroke slope (inf of C/d as d -> 0): {small.infimum:.6g}")
    click.echo(f"wrote {out / 'frontier.json'}, {out / 'frontier.png'}")


def _write_json(path: Path, obj: object) -> None:
    import os
    import tempfile

    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".json")
    with os.fdopen(fd, "w") as fh:
        json.dump(obj, fh, indent=1)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


@click.command()
@click.option("--out", type=click.Path(path_type=Path), default=Path("results/ross2006"),
              show_default=True, help="folder for the figures, strokes and report")
@click.option("--quick", is_flag=True, help="small sizes (for tests): seconds, not minutes")
@click.option("--workers", type=int, default=None, help="processes for the scans")
@click.option("--seed", default=0, show_default=True)
@click.option("--quiet", is_flag=True, help="no progress display")
def reproduce(out, quick, workers, seed, quiet) -> None:
    """Reproduce Ross (2006) on the paper's defaults: figures, movie and report."""
    from geoflap.jobs.reproduce import QUICK, Settings, run

    if workers is not None and workers < 1:
        fail(f"--workers must be >= 1, got {workers}")
    rep = run(out, QUICK if quick else Settings(), workers=workers, progress=not quiet,
              seed=seed)
    ob = rep["objectives"]
    click.echo(f"infimum of W/D over vanishing strokes: {rep['small_stroke']['infimum']:.6g}")
    for name, o in ob.items():
        click.echo(f"{name:>9}: value {o['value']:.6g}, delta {o['delta']:.6g}, "
                   f"D {o['D']:.5f}, W {o['W']:.6g} ({o['status']})")
    click.echo(f"report: {out / 'report.md'} ({rep['seconds']:.0f} s)")

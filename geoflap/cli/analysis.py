"""``geoflap smallstroke`` and ``geoflap frontier``: what the paper's objective does."""

from __future__ import annotations

from pathlib import Path

import click

from geoflap.cli.common import (
    EXIT_FAILED,
    FIGURE_SUFFIXES,
    RESULTS,
    check_finite,
    default_output,
    echo_json,
    fail,
    output_path,
    physical_options,
    polygon_option,
    settings_key,
    strict_json,
)


@click.command()
@physical_options
@click.option("--cost", type=click.Choice(["torque", "energy"]), default="torque",
              show_default=True)
@click.option("--period", type=float, default=1.0, show_default=True)
@click.option("--polygon", default="diamond", show_default=True, help="admissible polygon")
@click.option("--grid", default=201, show_default=True, help="grid points per axis")
@click.option("--collision-free", is_flag=True,
              help="also the infimum over the exact collision-free shapes of the grid")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="figure (PNG, PDF beside it)  [default: results/smallstroke/<settings>.png; "
                   "none with --json]")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def smallstroke(model, params, cost, period, polygon, grid, collision_free, out,
                as_json) -> None:
    """Map the small-stroke limit of cost per distance; print its infimum and where."""
    import numpy as np

    from geoflap.analysis.smallstroke import infimum

    if grid < 11:
        fail(f"--grid must be >= 11, got {grid}")
    if not (np.isfinite(period) and period > 0):
        fail(f"--period must be finite and > 0, got {period}")
    res_poly = polygon_option(polygon)
    out = default_output(out, "smallstroke", settings_key(
        f"{model.name}-{cost}", params=params.__dict__, period=period,
        polygon=res_poly.vertices, grid=grid), suffix=".png", as_json=as_json)
    if out is not None:
        out = output_path(out, suffixes=FIGURE_SUFFIXES)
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
    check_finite({"infimum": out_json["infimum"],
                  "collision_free_infimum": out_json.get("collision_free_infimum", 0.0)},
                 "no finite small-stroke limit on this grid (the parameters or --period are "
                 "outside the model's range, or every grid shape collides)")
    paths = []
    if out is not None:
        import matplotlib.pyplot as plt

        from geoflap.plot.figures import plot_small_stroke_map
        from geoflap.plot.shape_space import save_figure

        fig, ax = plt.subplots(figsize=(5.8, 4.8), constrained_layout=True)
        plot_small_stroke_map(model, res, res_poly, out_json.get("collision_free_at"), ax=ax)
        paths = save_figure(fig, out, pdf=True)
        plt.close(fig)
    sym = r"W/|D|" if cost == "torque" else r"E/|D|"
    if as_json:
        echo_json(out_json | {"figure": [str(p) for p in paths]})
        return
    click.echo(f"infimum of {sym} over vanishing strokes: {res.infimum:.8g}")
    for a in res.at:
        click.echo(f"  attained (in the limit) at theta = ({a[0]:.6f}, {a[1]:.6f})")
    if collision_free:
        click.echo(f"over collision-free grid shapes: {out_json['collision_free_infimum']:.8g} "
                   f"at {tuple(round(v, 4) for v in out_json['collision_free_at'])}")
    if paths:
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
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="folder for frontier.json, frontier.png/.pdf, strokes  [default: "
                   "results/frontier/<settings>; none with --json]")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def frontier(model, params, cost, period, polygon, dmin, dmax, points, nodes, max_iter, out,
             as_json) -> None:
    """Trace the least-effort frontier W*(d) by warm-started continuation in d.

    Only converged points that meet their d are the frontier; others are listed, marked,
    never drawn as frontier points, and make the command exit 1."""
    import numpy as np

    from geoflap.cli.optimize import DISTANCE_RTOL, check_reach

    if not (0 < dmin < dmax) or points < 2 or nodes < 8 or not np.isfinite(dmax):
        fail(f"need 0 < --dmin < --dmax (finite), --points >= 2 and --nodes >= 8; got "
             f"dmin={dmin}, dmax={dmax}, points={points}, nodes={nodes}")
    poly = polygon_option(polygon)
    check_reach(model, params, poly, dmax, "--dmax")
    out = default_output(out, "frontier", settings_key(
        f"{model.name}-{cost}", params=params.__dict__, period=period,
        polygon=poly.vertices, d=[dmin, dmax, points], nodes=nodes, max_iter=max_iter),
        as_json=as_json)
    if out is not None:
        out = output_path(out, folder=True)
    import matplotlib.pyplot as plt

    from geoflap.analysis.frontier import trace_frontier
    from geoflap.analysis.smallstroke import infimum, optimal_small_stroke
    from geoflap.optimize.options import Options
    from geoflap.optimize.scp import Problem, Status
    from geoflap.plot.figures import plot_frontier
    from geoflap.plot.shape_space import save_figure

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
    targets = np.geomspace(dmin, dmax, points)
    res = trace_frontier(problem, start, targets, nodes, Options(max_iter=max_iter),
                         progress=lambda k, r: click.echo(
                             f"frontier point {k + 1}/{points}: d = {targets[k]:.4g}, "
                             f"C = {r.W if cost == 'torque' else r.E:.6g} ({r.status.value})",
                             err=True))
    good = np.array([r.status == Status.CONVERGED
                     and abs(r.D - t) <= DISTANCE_RTOL * abs(t)
                     for r, t in zip(res.results, targets, strict=True)])
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    files = ([str(s.save(out / f"frontier_{k:02d}.json")) for k, s in enumerate(res.strokes)]
             if out is not None else [None] * len(res.strokes))
    table = [{"d": float(t), "D": float(d), "W": float(w), "W_over_d": float(w / abs(d)),
              "status": st, "converged": bool(ok), "stroke_file": f}
             for t, d, w, st, ok, f in zip(targets, res.d, res.W, res.status, good, files,
                                           strict=True)]
    check_finite({f"W[{k}]": row["W"] for k, row in enumerate(table) if row["converged"]},
                 "the frontier's efforts overflow: the parameters are outside the model's "
                 "range")
    kept = [row for row in table if row["converged"]]
    report = {"model": model.name, "cost": cost, "period": period, "frontier": table,
              "small_stroke_slope": small.infimum,
              "paper_optimum": _best(kept, 1), "speed_optimum": _best(
                  kept, 4 if cost == "torque" else 2)}
    figure = []
    if out is not None:
        from geoflap.io import atomic_write

        atomic_write(out / "frontier.json", strict_json(report, indent=1) + "\n")
        fig, ax = plt.subplots(figsize=(5.6, 4.2), constrained_layout=True)
        plot_frontier(res, small.infimum, cost, period,
                      f"{model.name}: effort-displacement frontier", ax=ax, converged=good)
        figure = save_figure(fig, out / "frontier.png", pdf=True)
        plt.close(fig)
    if as_json:
        echo_json(report)
    else:
        click.echo(f"{'d':>10} {'C*':>14} {'C*/d':>12}  status")
        for row in table:
            mark = "" if row["converged"] else "  (not on the frontier: excluded)"
            click.echo(f"{row['d']:>10.5f} {row['W']:>14.6g} {row['W_over_d']:>12.6g}  "
                       f"{row['status']}{mark}")
        click.echo(f"small-stroke slope (inf of C/d as d -> 0): {small.infimum:.6g}")
        if figure:
            click.echo(f"wrote {out / 'frontier.json'}, " + ", ".join(map(str, figure)))
    missed = [row["d"] for row in table if not row["converged"]]
    if missed:
        fail(f"{len(missed)} of {points} frontier points did not converge to their d "
             f"({', '.join(f'{d:.4g}' for d in missed)}); they are excluded from the frontier"
             + (f" and marked in {out / 'frontier.json'}" if out is not None else ""),
             EXIT_FAILED)


def _best(rows: list[dict], p: int) -> dict | None:
    """The converged frontier point minimising ``C/d^p`` (``None`` when there is none)."""
    if not rows:
        return None
    return min(rows, key=lambda r: r["W"] / abs(r["D"]) ** p)


@click.command()
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="folder for the figures, strokes and report  [default: "
                   "results/reproduce/ross2006, or ross2006-quick with --quick]")
@click.option("--quick", is_flag=True, help="small sizes (for tests): seconds, not minutes")
@click.option("--workers", type=int, default=None, help="processes for the scans")
@click.option("--seed", default=0, show_default=True)
@click.option("--quiet", is_flag=True, help="no progress display")
def reproduce(out, quick, workers, seed, quiet) -> None:
    """Reproduce Ross (2006) on the paper's defaults: figures, movie and report."""
    from geoflap.jobs.reproduce import QUICK, Settings, run

    if workers is not None and workers < 1:
        fail(f"--workers must be >= 1, got {workers}")
    if seed < 0:
        fail(f"--seed must be an integer >= 0, got {seed}")
    if out is None:
        out = RESULTS / "reproduce" / ("ross2006" + ("-quick" if quick else "")
                                       + (f"-seed{seed}" if seed else ""))
    out = output_path(out, folder=True)
    rep = run(out, QUICK if quick else Settings(), workers=workers, progress=not quiet,
              seed=seed)
    ob = rep["objectives"]
    click.echo(f"infimum of W/D over vanishing strokes: {rep['small_stroke']['infimum']:.6g}")
    for name, o in ob.items():
        click.echo(f"{name:>9}: value {o['value']:.6g}, delta {o['delta']:.6g}, "
                   f"D {o['D']:.5f}, W {o['W']:.6g} ({o['status']})")
    click.echo(f"report: {out / 'report.md'} ({rep['seconds']:.0f} s)")

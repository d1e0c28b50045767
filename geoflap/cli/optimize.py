"""``geoflap optimize``: a multistart scan for the optimal stroke
(:mod:`geoflap.optimize.multistart`).

Writes to ``--out DIR`` (atomically): ``best.json`` (the best stroke, a file ``geoflap
evaluate --stroke DIR/best.json`` reads), ``minima.json`` (the ranked local minima, numbers
and samples) and ``starts/NNNN.json`` (every finished start; a rerun into the same folder
resumes from them).
"""

from __future__ import annotations

import math
from pathlib import Path

import click

from geoflap.cli.common import (
    EXIT_FAILED,
    default_output,
    echo_json,
    fail,
    output_path,
    physical_options,
    polygon_option,
    settings_key,
    strict_json,
)

#: :data:`geoflap.optimize.scp.OBJECTIVES` and ``COSTS``, spelled here so that ``--help``
#: imports no optimiser (the tests check that they agree).
OBJECTIVES = ("paper", "speed", "distance")
COSTS = ("torque", "energy")
#: Relative miss of ``D0`` beyond which a distance run has not reached its target (the SCP
#: meets D = D0 at its nodes; the spectral re-evaluation differs by ~1e-3 at 48 nodes).
DISTANCE_RTOL = 1e-2

#: What ``value`` is, per objective and cost (``_1``: at period 1).
_VALUE = {
    ("paper", "torque"): "W/|D| at period T",
    ("paper", "energy"): "E/|D| at period T",
    ("speed", "torque"): "U^3 W_1/D^4, the effort per distance at T = D/U",
    ("speed", "energy"): "U E_1/D^2, the energy per distance at T = D/U",
    ("distance", "torque"): "W at period T with D = D0",
    ("distance", "energy"): "E at period T with D = D0",
}


def _at_least(value: int | None, option: str, low: int, what: str) -> None:
    if value is not None and value < low:
        fail(f"{option} must be an integer >= {low} ({what}), got {value}")


def _problem(model, params, objective, cost, distance, speed, period, polygon):
    if objective == "distance" and distance is None:
        fail("--objective distance needs --distance D0 (the distance per stroke to reach)")
    if objective != "distance" and distance is not None:
        fail(f"--distance applies to --objective distance only, not {objective!r}; drop it")
    if objective != "speed" and speed is not None:
        fail(f"--speed applies to --objective speed only, not {objective!r}; drop it")
    if objective == "speed" and period is not None:
        fail("--period does not apply to --objective speed: its period is T = D/U (set the "
              "mean speed with --speed U); drop --period")
    for option, value in (("--speed", speed), ("--period", period), ("--distance", distance)):
        if value is not None and not math.isfinite(value):
            fail(f"{option} must be a finite number, got {value}")
    if speed is not None and speed <= 0:
        fail(f"--speed must be > 0 (the mean swimming speed U), got {speed}")
    if period is not None and period <= 0:
        fail(f"--period must be > 0 (the duration of one stroke), got {period}")
    if distance is not None and distance == 0:
        fail("--distance must be non-zero (the signed distance per stroke D0), got 0")
    if distance is not None:
        check_reach(model, params, polygon, distance, "--distance")
    from geoflap.optimize.scp import Problem

    return Problem(model=model.name, params=params, objective=objective, cost=cost,
                   period=1.0 if period is None else period,
                   speed=1.0 if speed is None else speed, distance=distance, polygon=polygon)


def check_reach(model, params, polygon, distance: float, option: str) -> None:
    """Refuse a target ``|D0|`` beyond what any loop winding once can reach
    (:func:`geoflap.validate.displacement_bound`)."""
    from geoflap.validate import displacement_bound

    bound = displacement_bound(model, params, polygon)
    if bound is None:
        return
    reach = bound[0] if distance > 0 else bound[1]
    if abs(distance) > reach:
        sign = "+" if distance > 0 else "-"
        fail(f"{option} {distance:g} is out of reach: a loop winding once inside {polygon!r} "
             f"moves at most |D| <= {reach:.4g} in the {sign} direction (the integral of "
             f"the curvature F of that sign over the region); choose |D0| <= {reach:.4g}")


@click.command()
@physical_options
@click.option("--objective", type=click.Choice(OBJECTIVES), default="speed", show_default=True,
              help="paper: W/|D| at period T; speed: effort per distance at mean speed U; "
                   "distance: least effort with D = D0 at period T")
@click.option("--cost", type=click.Choice(COSTS), default="torque", show_default=True,
              help="torque effort W or energy cost E")
@click.option("--distance", type=float, default=None, metavar="D0",
              help="distance per stroke (needed by --objective distance)")
@click.option("--speed", type=float, default=None, metavar="U",
              help="mean speed for --objective speed  [default: 1]")
@click.option("--period", type=float, default=None, metavar="T",
              help="period for --objective paper or distance  [default: 1]")
@click.option("--starts", type=int, default=16, show_default=True,
              help="number of initial ellipses (both directions in equal numbers)")
@click.option("--seeds", "seeds_from", type=click.Choice(["scan", "relax"]), default="scan",
              show_default=True,
              help="initial strokes: random ellipses, or the convex relaxation's optimal "
                   "regions (geoflap relax), which replace --starts")
@click.option("--relax-grid", type=int, default=49, show_default=True,
              help="grid of the relaxation for --seeds relax")
@click.option("--relax-mus", type=int, default=4, show_default=True,
              help="frontier weights of the relaxation for --seeds relax (seeds per direction)")
@click.option("--nodes", type=int, default=48, show_default=True, help="time nodes per stroke")
@click.option("--workers", type=int, default=None,
              help="local processes  [default: the number of CPUs]")
@click.option("--seed", type=int, default=0, show_default=True, help="seed of the initial ellipses")
@click.option("--max-iter", type=int, default=None,
              help="SCP iterations per start  [default: 200; 300 for distance, whose small "
                   "starts first grow]")
@click.option("--polygon", default="diamond", show_default=True, help="admissible polygon")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="run on this Dask scheduler instead (pip install 'geoflap[dask]')")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="output folder; a rerun resumes from it  [default: "
                   "results/optimize/<objective>-<cost>-<settings>; none with --json]")
@click.option("--progress/--no-progress", default=True, show_default=True,
              help="progress bar on stderr")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def optimize(model, params, objective, cost, distance, speed, period, starts, seeds_from,
             relax_grid, relax_mus, nodes, workers, seed, max_iter, polygon, scheduler, out,
             progress, as_json) -> None:
    """Multistart scan for the optimal stroke: optimise from random initial ellipses,
    cluster the local minima, write the best stroke and the ranked minima."""
    from geoflap.optimize.multistart import scan

    _at_least(starts, "--starts", 1, "the number of initial ellipses")
    _at_least(nodes, "--nodes", 8, "time nodes per stroke")
    _at_least(workers, "--workers", 1, "local processes")
    _at_least(seed, "--seed", 0, "the seed of the initial ellipses")
    if max_iter is None:
        max_iter = 300 if objective == "distance" else 200
    _at_least(max_iter, "--max-iter", 1, "SCP iterations per start")
    if scheduler is not None and workers is not None:
        fail("--workers sets the local process pool; with --scheduler the Dask cluster's "
              "workers run the scan: drop one of them")
    poly = polygon_option(polygon)
    problem = _problem(model, params, objective, cost, distance, speed, period, poly)
    key = settings_key(f"{objective}-{cost}-{model.name}", params=params.__dict__,
                       period=problem.period, speed=problem.speed, distance=distance,
                       polygon=poly.vertices, nodes=nodes, max_iter=max_iter, seed=seed,
                       seeds=seeds_from, relax=[relax_grid, relax_mus])
    out = default_output(out, "optimize", key, as_json=as_json)
    if out is not None:
        out = output_path(out, folder=True)
    initial = None
    if seeds_from == "relax":
        from geoflap.relax.seeding import seeds as relax_seeds

        _at_least(relax_grid, "--relax-grid", 9, "grid points of the relaxation")
        _at_least(relax_mus, "--relax-mus", 1, "frontier weights of the relaxation")
        if progress:
            click.echo(f"seeds: convex relaxation on a {relax_grid}-point grid, {relax_mus} "
                       f"weights per direction ...", err=True)
        try:
            initial = relax_seeds(model, problem.polygon, relax_grid, "metric", relax_mus,
                                  params, n=max(nodes, 64))
        except ValueError as exc:
            fail(f"--seeds relax: {exc}", EXIT_FAILED)
        if not initial:
            fail("--seeds relax: the relaxation gave no seed", EXIT_FAILED)
        starts = len(initial)
    try:
        result = scan(problem, starts=starts, nodes=nodes, seed=seed, workers=workers,
                      out=out, scheduler=scheduler, progress=progress, max_iter=max_iter,
                      initial=initial)
    except (ValueError, ImportError, ConnectionError, OSError) as exc:
        fail(str(exc), EXIT_FAILED)
    best = result.best
    if best is None:
        errors = "; ".join(f"start {r.index}: {r.error}" for r in result.failed[:3])
        fail(f"every one of the {starts} starts failed ({errors})", EXIT_FAILED)
    # report and save the forward-swimming orientation (D > 0) unless D0 < 0 was asked for:
    # the reversed loop has the same W and |D|, hence the same ratio objective
    stroke = best.stroke
    if best.D < 0 and (distance is None or distance > 0):
        stroke = stroke.reversed()
    D = abs(best.D) if stroke is not best.stroke else best.D
    from geoflap.optimize.scp import Status

    finished = best.status in (Status.CONVERGED, Status.DEGENERATE)
    missed = (objective == "distance"
              and abs(best.D - distance) > DISTANCE_RTOL * abs(distance))
    files = []
    if out is not None:
        from geoflap.io import atomic_write
        from geoflap.optimize.multistart import minima_record

        stroke_file = out / "best.json"
        stroke.save(stroke_file)
        minima_file = out / "minima.json"
        atomic_write(minima_file, strict_json(_nulls(minima_record(result))) + "\n")
        files = [str(stroke_file), str(minima_file), str(out / "starts") + "/"]
    summary = {
        "objective": objective, "value": float(best.value), "delta": float(best.delta),
        "D": float(D), "W": float(best.W), "status": best.status.value,
        "converged": finished and not missed, "target_D": distance,
        "stroke_file": files[0] if files else None,
    }
    verdict = None
    if missed:
        why = (f"the SCP met D = D0 at its {nodes} nodes, but the stroke's interpolant "
               f"misses it by {abs(best.D / distance - 1):.1%}: raise --nodes"
               if finished else best.status.value)
        verdict = (f"the best result misses the target D0 = {distance:g}: D = {best.D:.6g} "
                   f"({why}); do not use it as an optimum of this problem")
    elif not finished:
        verdict = (f"the best result did not converge ({best.status.value}); raise --max-iter "
                   f"or --starts")
    if as_json:
        echo_json(_nulls(summary))
    else:
        click.echo(f"{model.name}, objective {objective} ({_VALUE[objective, cost]}): "
                   f"{starts} starts ({result.computed} "
                   f"computed, {result.loaded} loaded, {len(result.failed)} failed), "
                   f"{len(result.minima)} minima, {result.seconds:.1f} s")
        click.echo(f"best value {best.value:.10g}: delta = {best.delta:.10g}, D = {D:.10g}, "
                   f"W = {best.W:.10g}, T = {stroke.period:.6g}, status: {best.message}")
        click.echo(f"  {'rank':>4} {'value':>16} {'D':>12} {'W':>14} {'starts':>6}  status")
        for m in result.minima[:10]:
            r = m.result
            click.echo(f"  {m.rank:>4} {r.value:>16.10g} {r.D:>12.6g} {r.W:>14.6g} "
                       f"{m.count:>6}  {r.message}")
        if len(result.minima) > 10:
            click.echo(f"  ... {len(result.minima) - 10} more in {out / 'minima.json'}")
        for r in result.failed:
            click.echo(f"  start {r.index} failed: {r.error}")
        if files:
            click.echo(f"wrote {files[0]} (orientation D > 0), {files[1]} and {files[2]}")
    if verdict is not None:
        fail(verdict + (f" (written, marked, to {out})" if out is not None else ""),
             EXIT_FAILED)


def _nulls(obj):
    """Non-finite numbers as ``null`` (a failed start's value is NaN: no number)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _nulls(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_nulls(v) for v in obj]
    return obj

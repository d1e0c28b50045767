"""``geoflap relax``: the convex relaxation's frontier (:mod:`geoflap.relax.program`), seeds
(:mod:`geoflap.relax.seeding`) and the bound on ``sup |D|/L`` (:mod:`geoflap.relax.bound`):
*certified* only when its per-triangle bounds are rigorous (interval arithmetic) and the dual
is verified, an *estimate* otherwise."""

from __future__ import annotations

import math
import time
from pathlib import Path

import click

from geoflap.cli.common import (
    default_output,
    echo_json,
    fail,
    output_path,
    physical_options,
    polygon_option,
    settings_key,
)

#: :data:`geoflap.relax.field.METRICS` and :data:`geoflap.relax.program.SOLVERS`, spelled
#: here so that ``--help`` imports no cvxpy (the tests check that they agree).
METRICS = ("euclidean", "metric")
SOLVERS = ("CLARABEL", "SCS")


def _bound_word(bound) -> str:
    return "certified" if bound.certified else "estimated"


def _figure(front, bound, model, params, polygon, path: Path) -> list[Path]:
    """Left: the frontier ``|D|`` against length, with the lines of slope ``sup |D|/L``;
    right: the optimal regions (level 1/2) over the curvature map."""
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib import cm, colors

    from geoflap.plot.shape_space import curvature_map, save_figure

    fig, (ax_f, ax_m) = plt.subplots(1, 2, figsize=(12.0, 5.0), constrained_layout=True,
                                     gridspec_kw={"width_ratios": [1.0, 1.15]})
    style = {1: dict(marker="o", ls="-", color="C0", label=r"$D > 0$ (maximise $D$)"),
             -1: dict(marker="s", ls="--", color="C3", mfc="none",
                      label=r"$D < 0$ (maximise $-D$)")}
    longest = 0.0
    for d in (1, -1):
        pts = front.direction(d)
        if not pts:
            continue
        L = np.array([0.0] + [p.length for p in pts][::-1])
        D = np.array([0.0] + [abs(p.D) for p in pts][::-1])
        ax_f.plot(L, D, ms=5, **style[d])
        longest = max(longest, float(L.max()))
    ell = np.array([0.0, longest])
    if bound is not None:
        what = ("certified bound (interval arithmetic)" if bound.certified
                else "estimated bound (sampled, not a proof)")
        ax_f.plot(ell, bound.ratio * ell, "k:", lw=1.0,
                  label=rf"{what} $|D| \leq {bound.ratio:.4f}\,L$")
        ax_f.plot(ell, bound.ratio_lower * ell, color="0.5", lw=0.8,
                  label=rf"best region $|D| = {bound.ratio_lower:.4f}\,L$")
    ax_f.set_xlabel(f"boundary length $L$ ({front.field.metric_kind})")
    ax_f.set_ylabel(r"largest $|D|$ per stroke")
    ax_f.set_xlim(0, longest * 1.03)
    ax_f.set_ylim(0, None)
    ax_f.grid(alpha=0.3)
    ax_f.legend(fontsize=8, loc="upper left")  # the frontier runs low and to the right
    ax_f.set_title(f"displacement-length frontier ({front.mesh.triangles.shape[0]} triangles)",
                   fontsize=11)
    curvature_map(model, params, polygon=polygon, n=241, ax=ax_m)
    mus = [r.mu for r in front.regions if math.isfinite(r.mu)]
    norm = colors.Normalize(0.0, max(mus) if mus else 1.0)
    cmap = cm.viridis
    for region in front.regions:
        if region.empty or not math.isfinite(region.mu):
            continue
        for loop in region.loops(0.5):
            closed = np.vstack([loop, loop[:1]])
            ax_m.plot(closed[:, 0], closed[:, 1], color=cmap(norm(region.mu)),
                      ls="-" if region.direction == 1 else "--", lw=0.9)
    if bound is not None and bound.optimum is not None:
        s = bound.optimum.stroke.samples
        closed = np.vstack([s, s[:1]])
        ax_m.plot(closed[:, 0], closed[:, 1], color="yellow", lw=1.6,
                  label=f"best |D|/L stroke ({abs(bound.optimum.D) / bound.optimum.length:.4f})")
        ax_m.legend(fontsize=8, loc="lower left")
    sm = cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax_m, location="bottom", shrink=0.6, pad=0.01, aspect=40).set_label(
        r"optimal regions at weight $\mu$ (solid: $D>0$, dashed: $D<0$)")
    return save_figure(fig, path, pdf=True)


@click.command()
@physical_options
@click.option("--polygon", default="diamond", show_default=True,
              help="admissible polygon: diamond, diamond:R, thin, box:..., vertices:...")
@click.option("--grid", default=49, show_default=True,
              help="lattice points across the polygon (mesh spacing extent/(grid-1))")
@click.option("--refine", default=4, show_default=True,
              help="rounds of mesh grading where F varies fast (0: uniform)")
@click.option("--metric", default="metric", show_default=True, type=click.Choice(METRICS),
              help="length of a region's boundary: reduced metric M or Euclidean")
@click.option("--mus", default=8, show_default=True, help="weights mu per direction")
@click.option("--solver", default="CLARABEL", show_default=True, type=click.Choice(SOLVERS),
              help="conic solver (ships with cvxpy)")
@click.option("--no-bound", is_flag=True, help="skip the bound on sup |D|/L (the dual program)")
@click.option("--sampled", is_flag=True,
              help="per-triangle maxima of F and M by sampling (about 3x faster, an estimate) "
                   "instead of interval arithmetic (a proof, where the model has it)")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="folder for the figure and the seed strokes  [default: "
                   "results/relax/<settings>; none with --json]")
@click.option("--quiet", is_flag=True, help="no progress messages on stderr")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def relax(model, params, polygon, grid, refine, metric, mus, solver, no_bound, sampled, out,
          quiet, as_json) -> None:
    """Frontier of the largest D at a given boundary length (convex relaxation), global
    seeds for the stroke optimiser and a bound on sup |D|/L (certified when proved by
    interval arithmetic, estimated otherwise)."""
    poly = polygon_option(polygon)
    if grid < 5:
        fail(f"--grid must be >= 5, got {grid}")
    if refine < 0:
        fail(f"--refine must be >= 0, got {refine}")
    if mus < 1:
        fail(f"--mus must be >= 1, got {mus}")
    out = default_output(out, "relax", settings_key(
        f"{model.name}-{metric}-g{grid}-r{refine}", params=params.__dict__,
        polygon=poly.vertices, mus=mus, solver=solver, bound=not no_bound, sampled=sampled),
        as_json=as_json)
    if out is not None:
        out = output_path(out, folder=True)
    t0 = time.perf_counter()

    def say(message: str) -> None:
        if not quiet:
            click.echo(f"[{time.perf_counter() - t0:6.1f} s] relax: {message}", err=True)

    say(f"mesh (grid {grid}, {refine} grading rounds) and the cone programs")
    from geoflap.relax.bound import certified_bound
    from geoflap.relax.program import Relaxation
    from geoflap.relax.seeding import extract_seed

    try:
        rel = Relaxation(model, poly, grid, metric, params, solver, refine=refine)
    except ValueError as exc:
        fail(str(exc))
    say(f"{rel.mesh.triangles.shape[0]} triangles; frontier, {mus} weights per direction")
    front = rel.frontier(mus, progress=say)
    bound = None
    if not no_bound:
        bound = certified_bound(relaxation=rel, rigorous=False if sampled else None,
                                progress=say)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    seed_files = []
    seeds = []
    for k, region in enumerate(front.regions):
        say(f"seed stroke {k + 1}/{len(front.regions)} from the optimal regions")
        seeds.append((k, region, extract_seed(region)))
    for k, region, seed in seeds:
        if seed is None:
            continue
        entry = {"mu": region.mu, "direction": region.direction, "D": seed.D,
                 "length": seed.length, "D_region": seed.D_region, "file": None}
        if out is not None:
            tag = "p" if region.direction == 1 else "m"
            path = out / f"seed_{tag}{k:02d}.json"
            seed.stroke.save(path)
            entry["file"] = str(path)
        seed_files.append(entry)
    figure = []
    if out is not None:
        say("figure")
        figure = _figure(front, bound, model, params, poly, out / "relax.png")
        if bound is not None and bound.optimum is not None:
            bound.optimum.stroke.save(out / "optimum.json")
    if as_json:
        echo_json({
            "model": model.name, "metric": metric, "grid": grid, "refine": refine,
            "triangles": int(rel.mesh.triangles.shape[0]),
            "frontier": [p.as_dict() for p in front.points],
            "bound": None if bound is None else bound.as_dict(),
            "seeds": [{k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                       for k, v in e.items()} for e in seed_files],
            "figure": [str(p) for p in figure],
        })
        return
    click.echo(f"{model.name}, {metric} length, {poly!r}")
    click.echo(f"mesh: grid {grid}, {refine} grading rounds, {rel.mesh.triangles.shape[0]} "
               f"triangles; frontier in {front.seconds:.1f} s")
    click.echo(f"  {'dir':>3} {'mu':>9} {'D':>10} {'length':>10} {'D/L':>8}  status")
    for d in (1, -1):
        for p in front.direction(d):
            ratio = abs(p.D) / p.length if p.length > 0 else 0.0
            mark = "  (best D/L)" if p.threshold else ""
            click.echo(f"  {d:+3d} {p.mu:9.5f} {p.D:10.5f} {p.length:10.5f} {ratio:8.5f}  "
                       f"{p.status.name}{mark}")
    if bound is not None:
        how = ("per-triangle bounds by interval arithmetic" if bound.rigorous
               else "per-triangle maxima sampled: an estimate, not a proof")
        click.echo(f"sup |D|/L over all strokes: {_bound_word(bound)} <= {bound.ratio:.5f} "
                   f"(dual {'verified' if bound.verified else 'NOT verified'}; {how}), "
                   f"best region {bound.ratio_lower:.5f}"
                   + (f", its smoothed stroke {bound.optimum_ratio:.5f}"
                      if math.isfinite(bound.optimum_ratio) else ""))
        energy = ("E = integral thetadot^T M thetadot dt" if metric == "metric"
                  else "E = integral |thetadot|^2 dt")
        reach = (f"; the best stroke reaches {bound.optimum_speed_objective:.4f}"
                 if math.isfinite(bound.optimum_speed_objective) else "")
        click.echo(f"effort per distance at mean speed U = {bound.U:g} ({energy}): E/D >= "
                   f"{bound.speed_objective:.4f} for every stroke"
                   f"{'' if bound.certified else ' (estimated)'}{reach} "
                   f"(bound in {bound.seconds:.1f} s)")
    if out is not None:
        click.echo(f"wrote {len(seed_files)} seed strokes to {out}/seed_*.json and "
                   + ", ".join(str(p) for p in figure))

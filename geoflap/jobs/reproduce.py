"""``geoflap reproduce``: Ross (2006) as a job, with what its objective really does.

On the paper's defaults (flapper4, ``a = T = rho_s = rho_f = 1``, ``c = 0``, ``b/a = 0.1``,
the diamond ``|theta1| + |theta2| <= pi``) it writes into ``out``:

* ``smallstroke.png/.pdf``: the small-stroke limit of ``W/|D|`` with its infimum;
* ``frontier.png/.pdf``: the effort-displacement frontier with the optima of the paper's
  and the speed objective;
* per objective (``paper``, ``speed``, ``distance``): a multistart scan, its ranked local
  minima and the best stroke (``<objective>/best.json``);
* ``fig4_<objective>.png`` (stroke over the curvature map) for the speed optimum and any
  finite optimum of the paper's objective, ``fig5_snapshots.png``, ``fig6a_tips.png``,
  ``fig6b_displacement.png`` and ``swim.gif`` for the speed optimum;
* ``report.md`` and ``report.json``: every number, re-evaluated from the saved strokes.
"""

from __future__ import annotations

import json
import math
import platform
import time
from dataclasses import dataclass, replace
from importlib import metadata
from pathlib import Path

import numpy as np

from geoflap.admissible.region import collision_free, diamond
from geoflap.analysis.frontier import trace_frontier
from geoflap.analysis.smallstroke import infimum, optimal_small_stroke
from geoflap.dynamics.efficiency import evaluate
from geoflap.io import atomic_write
from geoflap.model.params import PAPER
from geoflap.optimize.options import Options
from geoflap.optimize.scp import Problem, optimize_stroke
from geoflap.stroke.stroke import Stroke

MODEL = "flapper4"


@dataclass(frozen=True)
class Settings:
    """Sizes of the job: :data:`QUICK` for tests and a first look, the default for the
    README's main command.

    ``warm``: start every scan from the optima shipped in ``geoflap/jobs/data/`` (computed by
    the full job) as well as from random ellipses; ``label``: what the report calls the run.
    """

    starts: int = 4
    nodes: int = 48  # the torque cost is under-resolved below ~48 nodes (see README)
    max_iter: int = 200  # the speed objective: 35-181 its from the default starts
    paper_max_iter: int = 100  # the paper's objective only shrinks the stroke (to DEGENERATE)
    distance_max_iter: int = 300  # small starts grow first, then meet D = D0: 80-260 its
    frontier_points: int = 5
    frontier_max_iter: int = 200
    convergence_nodes: tuple[int, ...] = (24, 32, 48, 64, 96, 128)
    grid: int = 161
    movie_strokes: int = 3
    warm: bool = False
    label: str = "full"


#: Quick mode: the same 48 nodes (credible numbers), one random start per objective besides
#: a warm start from the shipped optimum, a coarser small-stroke grid, three frontier points,
#: a shorter convergence table and a one-stroke movie.
QUICK = Settings(starts=1, nodes=48, max_iter=60, paper_max_iter=30, distance_max_iter=80,
                 frontier_points=3, frontier_max_iter=150, convergence_nodes=(32, 48, 64),
                 grid=81, movie_strokes=1, warm=True, label="quick")
#: Folder of the shipped optima (``<objective>.json``), read by warm starts.
DATA = Path(__file__).with_name("data")


def _atomic_text(path: Path, text: str) -> None:
    atomic_write(path, text)


def shipped_optimum(objective: str) -> Stroke | None:
    """The optimum of ``objective`` computed by the full job on the paper's defaults and
    shipped with geoflap (``geoflap/jobs/data/<objective>.json``), or ``None``."""
    path = DATA / f"{objective}.json"
    return Stroke.load(path) if path.exists() else None


def _numbers(problem: Problem, stroke: Stroke) -> dict[str, float]:
    """Re-evaluate a saved stroke: the numbers the report shows."""
    e = evaluate(MODEL, stroke.samples, stroke.period, problem.params, problem.polygon)
    W, D, E = float(e.W), float(e.D), float(e.E)
    if problem.objective == "speed":
        T1 = Stroke(stroke.samples, 1.0)
        e1 = evaluate(MODEL, T1.samples, 1.0, problem.params, problem.polygon)
        C1 = float(e1.W if problem.cost == "torque" else e1.E)
        value = problem.value(C1, D)
    else:
        value = problem.value(W if problem.cost == "torque" else E, D)
    return {"value": value, "delta": W / abs(D), "D": D, "W": W, "E": E,
            "period": stroke.period, "admissible": bool(e.admissible)}


def _warm(settings: Settings, objective: str, problem: Problem, seed: int) -> list | None:
    """The initial strokes of a warm-started scan: the shipped optimum (resampled to the
    job's nodes) and ``settings.starts`` random ellipses; ``None`` for a cold scan."""
    from geoflap.optimize.multistart import initial_strokes

    best = shipped_optimum(objective) if settings.warm else None
    if best is None:
        return None
    best = Stroke(best.resampled(settings.nodes).samples, problem.period)
    return [best, *initial_strokes(problem, settings.starts, seed, settings.nodes)]


def _frontier(problem: Problem, start: Stroke, targets: np.ndarray, settings: Settings,
              speed_optimum: Stroke, progress):
    """The frontier at ``targets``: continuation from ``start`` up to the last target but
    one, and the last (the speed optimum's ``d``) warm-started from the speed optimum, which
    lies on the frontier there (it minimises ``W_1/D^4``, so no loop with its ``D`` has a
    smaller ``W_1``)."""
    from geoflap.analysis.frontier import Frontier

    head = trace_frontier(problem, start, targets[:-1], settings.nodes,
                          Options(max_iter=settings.frontier_max_iter), progress=progress)
    last = optimize_stroke(replace(problem, distance=float(targets[-1])), speed_optimum,
                           nodes=settings.nodes,
                           options=Options(max_iter=settings.frontier_max_iter))
    progress(len(targets) - 1, last)
    results = (*head.results, last)
    C = np.array([r.W for r in results])
    d = np.array([r.D for r in results])
    return Frontier(d=d, W=C, strokes=tuple(r.stroke for r in results),
                    status=tuple(r.status.name for r in results),
                    paper_index=int(np.argmin(C / np.abs(d))),
                    speed_index=int(np.argmin(C / np.abs(d) ** 4)), results=results)


def _inside(stroke: Stroke, poly) -> Stroke:
    """The stroke, contracted towards the polygon's centre just enough that every sample is
    inside (resampling a loop that touches an edge can put a sample a little outside)."""
    centre = poly.vertices.mean(axis=0)
    for shrink in (0.0, 1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1):
        samples = centre + (1.0 - shrink) * (stroke.samples - centre)
        if float(poly.violation(samples).max()) <= 0.0:
            return Stroke(samples, stroke.period)
    raise ValueError("the stroke cannot be pulled inside the polygon")


def _merged_minima(minima) -> list[dict]:
    """The ranked minima with a loop and its reverse listed once (same value within 1e-3,
    the reversed loop within 0.05 rad RMS): both swim the same way, in opposite directions."""
    from geoflap.optimize.multistart import loop_distance

    rows: list[dict] = []
    for m in minima:
        r = m.result
        row = {"value": m.value, "D": float(r.D), "members": len(m.members),
               "status": r.status.name, "with_reverse": False, "_samples": r.stroke.samples}
        for earlier in rows:
            if (abs(earlier["value"] - row["value"]) <= 1e-3 * abs(earlier["value"])
                    and loop_distance(earlier["_samples"], row["_samples"][::-1]) <= 0.05):
                earlier["members"] += row["members"]
                earlier["with_reverse"] = True
                break
        else:
            rows.append(row)
    for row in rows:
        del row["_samples"]
        row["D"] = abs(row["D"]) if row["with_reverse"] else row["D"]
    return rows


def run(out: Path, settings: Settings = Settings(), workers: int | None = None,
        progress: bool = True, seed: int = 0) -> dict:
    """Run the whole job; returns the report (also written to ``out/report.json``).

    Every stroke shown is run in its forward orientation (``D > 0``,
    :func:`geoflap.plot.figures.forward_oriented`) from its balanced phase
    (:func:`geoflap.plot.figures.canonical_phase`), saved as ``<objective>/best.json``; the
    report's numbers and every figure are computed from those saved files.
    """
    import matplotlib.pyplot as plt

    from geoflap.optimize.multistart import scan
    from geoflap.optimize.scp import Status
    from geoflap.plot import figures
    from geoflap.plot.shape_space import save_figure

    t_start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    params, poly = PAPER, diamond()
    report: dict = {"model": MODEL, "mode": settings.label, "parameters": {
        "a": params.a, "b_over_a": params.b_over_a, "c": params.c, "rho_s": params.rho_s,
        "rho_f": params.rho_f, "period": 1.0, "polygon": "|theta1| + |theta2| <= pi"},
        "settings": settings.__dict__ | {"convergence_nodes": list(settings.convergence_nodes)}}

    def say(msg: str) -> None:
        if progress:
            print(f"[{time.perf_counter() - t_start:6.1f} s] {msg}", flush=True)

    # 1. the small-stroke limit of the paper's objective
    say(f"small-stroke limit of W/D ({settings.grid} x {settings.grid} grid)")
    small = infimum(MODEL, params, poly, 1.0, "torque", settings.grid)
    small_e = infimum(MODEL, params, poly, 1.0, "energy", settings.grid)
    pts = np.stack(np.meshgrid(small.t1, small.t2, indexing="xy"), axis=-1)
    free = collision_free(MODEL, params, pts) & np.isfinite(small.values)
    k = np.unravel_index(np.argmin(np.where(free, small.values, np.inf)), free.shape)
    cf_at = [float(small.t1[k[1]]), float(small.t2[k[0]])]
    report["small_stroke"] = {
        "infimum": small.infimum, "at": [list(a) for a in small.at],
        "energy_infimum": small_e.infimum, "energy_at": [list(a) for a in small_e.at],
        "collision_free_infimum": float(small.values[k]), "collision_free_at": cf_at,
        "corners_collide": bool(not collision_free(MODEL, params, np.array(small.at)).any()),
    }
    fig, ax = plt.subplots(figsize=(5.8, 4.8), constrained_layout=True)
    figures.plot_small_stroke_map(MODEL, small, poly, cf_at, ax=ax)
    save_figure(fig, out / "smallstroke.png", pdf=True)
    plt.close(fig)

    # 2. multistart scans for each objective (torque cost, T = 1, U = 1)
    problems = {
        "speed": Problem(objective="speed", params=params, polygon=poly),
        "paper": Problem(objective="paper", params=params, polygon=poly),
    }
    scans = {}
    for name, problem in problems.items():
        initial = _warm(settings, name, problem, seed)
        count = settings.starts if initial is None else len(initial)
        say(f"multistart scan, {name} objective ({count} starts"
            + (", one warm-started from the shipped optimum)" if initial else ")"))
        iters = settings.paper_max_iter if name == "paper" else settings.max_iter
        scans[name] = scan(problem, starts=settings.starts, nodes=settings.nodes, seed=seed,
                           workers=workers, out=out / name, progress=progress,
                           max_iter=iters, initial=initial)
    if scans["speed"].best is None:
        raise RuntimeError("every start of the speed scan failed")
    d_speed = abs(scans["speed"].best.D)
    # the distance objective at half the speed optimum's displacement
    problems["distance"] = Problem(objective="distance", distance=float(0.5 * d_speed),
                                   params=params, polygon=poly)
    initial = _warm(settings, "distance", problems["distance"], seed)
    say("multistart scan, distance objective"
        + (" (one start warm-started from the shipped optimum)" if initial else ""))
    scans["distance"] = scan(problems["distance"], starts=settings.starts,
                             nodes=settings.nodes, seed=seed, workers=workers,
                             out=out / "distance", progress=progress,
                             max_iter=settings.distance_max_iter, initial=initial)
    report["objectives"] = {}
    report["distance_target"] = problems["distance"].distance
    best_strokes = {}
    for name, sc in scans.items():
        if sc.best is None:
            raise RuntimeError(f"every start of the {name} scan failed: "
                               + "; ".join(r.error or "" for r in sc.results))
        shown = sc.best.stroke
        if name != "distance":  # (the distance optimum swims forward: D0 > 0)
            shown = figures.forward_oriented(MODEL, shown, params)
        shown = figures.canonical_phase(MODEL, shown, params)
        shown.save(out / name / "best.json")
        stroke = Stroke.load(out / name / "best.json")
        best_strokes[name] = stroke
        nums = _numbers(problems[name], stroke)
        report["objectives"][name] = nums | {
            "status": sc.best.status.name, "message": sc.best.message,
            "stroke_file": str(Path(name) / "best.json"),
            "starts": len(sc.results),
            "minima": _merged_minima(sc.minima),
        }

    # 3. the frontier, warm-started from the best small stroke
    say(f"effort-displacement frontier ({settings.frontier_points} points)")
    inner = np.mean(poly.vertices, axis=0)
    centre = np.asarray(cf_at) + 0.05 * (inner - np.asarray(cf_at))
    start = optimal_small_stroke(MODEL, centre, 0.05, params, 1.0, "torque", settings.nodes)
    dmin = 0.02 * d_speed
    targets = np.geomspace(dmin, d_speed, settings.frontier_points)
    def said(i: int, r) -> None:
        say(f"  frontier point {i + 1}/{len(targets)}: d = {targets[i]:.4g}, W = {r.W:.6g} "
            f"({r.status.name})")

    fr = _frontier(replace(problems["paper"], objective="distance", distance=dmin), start,
                   targets, settings, best_strokes["speed"], said)
    on = [bool(r.status == Status.CONVERGED and abs(r.D - t) <= 1e-2 * t)
          for r, t in zip(fr.results, targets, strict=True)]
    report["frontier"] = {
        "d": fr.d.tolist(), "W": fr.W.tolist(), "status": list(fr.status),
        "converged": on, "W_over_d": (fr.W / np.abs(fr.d)).tolist(),
        "paper_index": fr.paper_index, "speed_index": fr.speed_index,
        "small_stroke_slope": small.infimum,
    }
    say("  frontier figure")
    fig, ax = plt.subplots(figsize=(5.6, 4.4), constrained_layout=True)
    figures.plot_frontier(fr, small.infimum, "torque", 1.0,
                          "flapper4: effort-displacement frontier", ax=ax, converged=on)
    save_figure(fig, out / "frontier.png", pdf=True)
    plt.close(fig)

    # 4. convergence of the speed optimum in N (continuous value of each discrete optimum),
    # each warm-started from the speed optimum resampled to N nodes
    conv = []
    for n in settings.convergence_nodes:
        say(f"convergence in the number of nodes: N = {n}")
        r = optimize_stroke(problems["speed"], _inside(best_strokes["speed"].resampled(n), poly),
                            nodes=n, options=Options(max_iter=settings.max_iter))
        conv.append({"nodes": n, "discrete": r.discrete_value, "continuous": r.value,
                     "D": abs(r.D), "status": r.status.name})
    for prev, c in zip(conv, conv[1:], strict=False):
        c["change"] = abs(c["continuous"] - prev["continuous"]) / abs(c["continuous"])
    report["convergence"] = conv

    # 5. the paper's figures for the speed optimum (and a finite paper optimum, if any)
    fig4 = {"speed": best_strokes["speed"]}
    if abs(scans["paper"].best.D) >= 0.01 * d_speed:  # a finite optimum of W/D, if any
        fig4["paper"] = best_strokes["paper"]
    for name, stroke in fig4.items():
        say(f"figure 4 ({name} optimum)")
        fig, ax = plt.subplots(figsize=(5.6, 5.8), constrained_layout=True)
        figures.plot_stroke(MODEL, stroke, params, poly, ax=ax)
        save_figure(fig, out / f"fig4_{name}.png", pdf=True)
        plt.close(fig)
    s = best_strokes["speed"]
    for fname, fn in (("fig5_snapshots", figures.plot_snapshots),
                      ("fig6a_tips", figures.plot_tips),
                      ("fig6b_displacement", figures.plot_displacement)):
        say(f"figure {fname}")
        ax = fn(MODEL, s, params)
        save_figure(ax.figure, out / f"{fname}.png", pdf=True)
        plt.close(ax.figure)
    say(f"movie ({settings.movie_strokes} strokes)")
    figures.animate(MODEL, s, params, out / "swim.gif", strokes=settings.movie_strokes)
    report["figures"] = (["smallstroke.png", "frontier.png"]
                         + [f"fig4_{name}.png" for name in fig4]
                         + [f"{f}.png" for f in ("fig5_snapshots", "fig6a_tips",
                                                 "fig6b_displacement")] + ["swim.gif"])
    report["figure_D"] = float(abs(report["objectives"]["speed"]["D"]))

    report["seconds"] = time.perf_counter() - t_start
    report["versions"] = {"python": platform.python_version()} | {
        pkg: metadata.version(pkg) for pkg in ("geoflap", "numpy", "scipy", "sympy", "osqp",
                                                "cvxpy", "matplotlib")}
    _atomic_text(out / "report.json", json.dumps(_finite(report), indent=1, allow_nan=False))
    _atomic_text(out / "report.md", markdown(report))
    say(f"done: {out / 'report.md'}")
    return report


def _finite(obj):
    """Non-finite numbers as ``None`` (strict JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    return obj


def markdown(rep: dict) -> str:
    """The human-readable report."""
    ss, ob = rep["small_stroke"], rep["objectives"]
    at = ", ".join(f"({a[0]:.3f}, {a[1]:.3f})" for a in ss["at"])
    fr = rep["frontier"]
    conv_fr = [i for i, ok in enumerate(fr.get("converged", [True] * len(fr["d"]))) if ok]
    ratios = np.array([fr["W"][i] / abs(fr["d"][i]) for i in conv_fr])
    # evidence that W/D has no finite minimiser: the optimiser shrinks the stroke (its D is
    # tiny next to the speed optimum's) and W*(d)/d rises along the frontier
    shrinking = abs(ob["paper"]["D"]) < 0.01 * abs(ob["speed"]["D"])
    paper_degenerate = ob["paper"]["status"] == "DEGENERATE" or (
        shrinking and bool(np.all(np.diff(ratios) > 0)))
    quick = rep.get("mode") == "quick"
    st = rep["settings"]
    lines = [
        "# Ross (2006), reproduced by geoflap",
        "",
    ]
    if quick:
        lines += [
            f"**Quick mode** (`geoflap reproduce --quick`): {st['nodes']} nodes as in the full "
            f"job, but each scan is one random start plus a warm start from the optimum that "
            f"the full job computed and geoflap ships (`geoflap/jobs/data/`), with fewer "
            f"iterations ({st['max_iter']} speed, {st['paper_max_iter']} paper, "
            f"{st['distance_max_iter']} distance), {st['frontier_points']} frontier points and a "
            f"{st['grid']} x {st['grid']} small-stroke grid. The numbers are those of the "
            "strokes it found, each with its status; run `geoflap reproduce` for the full job.",
            "",
        ]
    lines += [
        f"Parameters: flapper4, a = {rep['parameters']['a']}, b/a = "
        f"{rep['parameters']['b_over_a']}, c = {rep['parameters']['c']}, rho_s = rho_f = 1, "
        f"T = 1, admissible region {rep['parameters']['polygon']}. Torque cost "
        "W = integral |tau|^2 dt. Run time "
        f"{rep['seconds']:.0f} s. Every stroke is shown swimming forward (D > 0; its reverse "
        "swims backward at the same cost) and starts at its balanced phase (the start that "
        "makes the middle joint's overshoot beyond D and its dip below the start both as "
        "large as possible, as the paper's Fig. 6(b) shows both).",
        "",
        "## What the paper's objective does",
        "",
        f"For vanishing strokes at a shape theta, W/|D| tends to 16 pi^3 det M / (T^3 |F|). "
        f"Its infimum over the diamond is **{ss['infimum']:.6g}**, approached at {at}: the "
        "corners where the two inner links fold onto each other. "
        + ("With b/a = 0.1 those corners are collisions (exact ellipse-overlap test); over "
           f"collision-free shapes the infimum is {ss['collision_free_infimum']:.6g} at "
           f"({ss['collision_free_at'][0]:.3f}, {ss['collision_free_at'][1]:.3f}). "
           if ss["corners_collide"] else "")
        + "The frontier below shows W*(d)/d increasing with d, so the ray from the origin "
        "touches it only at d -> 0: "
        + ("**the paper's objective has no finite minimiser in this model**; the optimiser "
           "shrinks every stroke towards the corner (best: W/D = "
           f"{ob['paper']['value']:.6g} at D = {ob['paper']['D']:.2g}, status "
           f"{ob['paper']['status']}, still above the infimum {ss['infimum']:.6g})."
           if paper_degenerate else
           f"the best finite stroke found has W/D = {ob['paper']['value']:.6g}."),
        "",
        "![small-stroke limit](smallstroke.png)",
        "",
        "### The effort-displacement frontier",
        "",
        "Least effort W*(d) for displacement d per stroke (distance objective, continuation "
        "in d from the best small stroke). Only converged points that meet their d are "
        "frontier points; others are marked and not drawn on the curve.",
        "",
        "| d | W* | W*/d | status |",
        "|---|---|---|---|",
    ]
    for i, (d, w, status) in enumerate(zip(fr["d"], fr["W"], fr["status"], strict=True)):
        mark = "" if i in conv_fr else " (not on the frontier)"
        lines.append(f"| {abs(d):.4g} | {w:.6g} | {w / abs(d):.6g} | {status}{mark} |")
    lines += [
        "",
        f"Small-stroke slope (the limit of W*/d as d -> 0): {fr['small_stroke_slope']:.6g}.",
        "",
        "![frontier](frontier.png)",
        "",
        "## Optima of each objective (multistart, re-evaluated from the saved strokes)",
        "",
        f"The distance objective's target is **D0 = {rep['distance_target']:.6g}** (half the "
        "speed optimum's D).",
        "",
        "| objective | value | delta = W/D | D | W | period | starts | status |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, o in ob.items():
        lines.append(f"| {name} | {o['value']:.6g} | {o['delta']:.6g} | {o['D']:.5g} | "
                     f"{o['W']:.6g} | {o['period']:.4g} | {o.get('starts', '')} | "
                     f"{o['status']} |")
    lines += ["", "Value: paper W/|D| at T = 1; speed U^3 W_1/D^4 at U = 1 (T = D/U); distance "
              "W at T = 1 for the prescribed D.", ""]
    for name, o in ob.items():
        lines += [f"### Ranked local minima, {name}", "",
                  "A loop and its reverse (same value, opposite D) are one minimum.", "",
                  "| rank | value | D | starts | status |", "|---|---|---|---|---|"]
        target = rep.get("distance_target") if name == "distance" else None
        for k, mn in enumerate(o["minima"], 1):
            note = " (with its reverse: +-D)" if mn.get("with_reverse") else ""
            if target and abs(mn["D"] / target - 1) > 0.01:
                note += f" (misses D0 = {target:.4g}: not a solution)"
            lines.append(f"| {k} | {mn['value']:.6g} | {mn['D']:.5g} | {mn['members']} | "
                         f"{mn['status']}{note} |")
        lines.append("")
    conv = rep["convergence"]
    lines += ["## Convergence in the number of time nodes (speed objective)", "",
              "Each N warm-started from the speed optimum resampled to N nodes. 'change': the "
              "relative change of the continuous value from the previous N.", "",
              "| N | discrete | continuous | change | D | status |",
              "|---|---|---|---|---|---|"]
    for c in conv:
        change = f"{c['change']:.2e}" if c.get("change") is not None else ""
        lines.append(f"| {c['nodes']} | {c['discrete']:.6g} | {c['continuous']:.6g} | "
                     f"{change} | {c['D']:.5f} | {c['status']} |")
    if len(conv) >= 2 and conv[-1].get("change") is not None:
        last = conv[-1]["change"]
        lines += ["", f"The last step (N = {conv[-2]['nodes']} -> {conv[-1]['nodes']}) changes "
                  f"the value by {last:.1e} relative"
                  + (": converged to that level." if last < 1e-3 else
                     ": not yet converged to 1e-3; more nodes would lower it further.")]
    lines += ["", "## The speed optimum as in the paper's figures", "",
              f"Every figure below shows the same stroke (`speed/best.json`, D = "
              f"{rep.get('figure_D', abs(ob['speed']['D'])):.4g} a). Hatched in Fig. 4: shapes "
              "where two links overlap (the diamond is the thin-link limit of the "
              "collision-free set).", ""]
    for f in rep["figures"]:
        if f.startswith(("fig", "swim")):
            lines.append(f"![{f}]({f})")
    lines += ["", "## Comparison with the paper", "",
              "The paper reports an irregular optimal loop found by scanning initial ellipses "
              "(its Fig. 4) and a middle joint that overshoots D and dips below its start "
              "(Fig. 6b). geoflap finds that W/D at fixed period is minimised only by "
              "vanishing strokes at the diamond's corners, so a finite 'optimum' of that "
              "objective is an artefact of stopping the optimiser early or of the "
              "discretisation. The well-posed speed objective (effort per distance at a "
              "prescribed mean speed) has a finite optimum, shown above; its Figs. 5-6 can "
              "be compared qualitatively with the paper's. No numerical value of the paper's "
              "optimum is given in its text, so no number is compared.", "",
              "Software: " + ", ".join(f"{k} {v}" for k, v in rep["versions"].items()), ""]
    return "\n".join(lines)

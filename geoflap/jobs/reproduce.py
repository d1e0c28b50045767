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
import os
import platform
import tempfile
import time
from dataclasses import dataclass, replace
from importlib import metadata
from pathlib import Path

import numpy as np

from geoflap.admissible.region import collision_free, diamond
from geoflap.analysis.frontier import trace_frontier
from geoflap.analysis.smallstroke import infimum, optimal_small_stroke
from geoflap.dynamics.efficiency import evaluate
from geoflap.model.params import PAPER
from geoflap.optimize.options import Options
from geoflap.optimize.scp import Problem, optimize_stroke
from geoflap.stroke.stroke import Stroke

MODEL = "flapper4"


@dataclass(frozen=True)
class Settings:
    """Sizes of the job: ``quick`` for tests, the default for the README's main command."""

    starts: int = 4
    nodes: int = 48  # the torque cost is under-resolved below ~48 nodes (see README)
    max_iter: int = 200  # the speed objective: 35-181 its from the default starts
    paper_max_iter: int = 100  # the paper's objective only shrinks the stroke (to DEGENERATE)
    distance_max_iter: int = 300  # small starts grow first, then meet D = D0: 80-260 its
    frontier_points: int = 5
    convergence_nodes: tuple[int, ...] = (24, 32, 48)
    grid: int = 161
    movie_strokes: int = 3


QUICK = Settings(starts=2, nodes=16, max_iter=40, paper_max_iter=20, distance_max_iter=60,
                 frontier_points=3,
                 convergence_nodes=(16, 24), grid=41, movie_strokes=1)


def _atomic_text(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=path.suffix)
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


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


def run(out: Path, settings: Settings = Settings(), workers: int | None = None,
        progress: bool = True, seed: int = 0) -> dict:
    """Run the whole job; returns the report (also written to ``out/report.json``)."""
    import matplotlib.pyplot as plt

    from geoflap.optimize.multistart import scan
    from geoflap.plot import figures
    from geoflap.plot.shape_space import save_figure

    t_start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    params, poly = PAPER, diamond()
    report: dict = {"model": MODEL, "parameters": {
        "a": params.a, "b_over_a": params.b_over_a, "c": params.c, "rho_s": params.rho_s,
        "rho_f": params.rho_f, "period": 1.0, "polygon": "|theta1| + |theta2| <= pi"},
        "settings": settings.__dict__ | {"convergence_nodes": list(settings.convergence_nodes)}}

    def say(msg: str) -> None:
        if progress:
            print(f"[{time.perf_counter() - t_start:6.1f} s] {msg}", flush=True)

    # 1. the small-stroke limit of the paper's objective
    say("small-stroke limit of W/D")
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
        say(f"multistart scan, {name} objective ({settings.starts} starts)")
        iters = settings.paper_max_iter if name == "paper" else settings.max_iter
        scans[name] = scan(problem, starts=settings.starts, nodes=settings.nodes, seed=seed,
                           workers=workers, out=out / name, progress=progress,
                           max_iter=iters)
    if scans["speed"].best is None:
        raise RuntimeError("every start of the speed scan failed")
    d_speed = abs(scans["speed"].best.D)
    # the distance objective at half the speed optimum's displacement
    problems["distance"] = Problem(objective="distance", distance=float(0.5 * d_speed),
                                   params=params, polygon=poly)
    say("multistart scan, distance objective")
    scans["distance"] = scan(problems["distance"], starts=settings.starts,
                             nodes=settings.nodes, seed=seed, workers=workers,
                             out=out / "distance", progress=progress,
                             max_iter=settings.distance_max_iter)
    report["objectives"] = {}
    report["distance_target"] = problems["distance"].distance
    best_strokes = {}
    for name, sc in scans.items():
        if sc.best is None:
            raise RuntimeError(f"every start of the {name} scan failed: "
                               + "; ".join(r.error or "" for r in sc.results))
        sc.best.stroke.save(out / name / "best.json")
        stroke = Stroke.load(out / name / "best.json")
        best_strokes[name] = stroke
        nums = _numbers(problems[name], stroke)
        report["objectives"][name] = nums | {
            "status": sc.best.status.name, "message": sc.best.message,
            "stroke_file": str(Path(name) / "best.json"),
            "minima": [{"value": m.value, "D": float(m.result.D),
                        "members": len(m.members), "status": m.result.status.name}
                       for m in sc.minima],
        }

    # 3. the frontier, warm-started from the best small stroke
    say("effort-displacement frontier")
    inner = np.mean(poly.vertices, axis=0)
    centre = np.asarray(cf_at) + 0.05 * (inner - np.asarray(cf_at))
    start = optimal_small_stroke(MODEL, centre, 0.05, params, 1.0, "torque", settings.nodes)
    dmin = 0.02 * d_speed
    fr = trace_frontier(replace(problems["paper"], objective="distance", distance=dmin), start,
                        np.geomspace(dmin, d_speed, settings.frontier_points),
                        settings.nodes, Options(max_iter=settings.max_iter))
    report["frontier"] = {
        "d": fr.d.tolist(), "W": fr.W.tolist(), "status": list(fr.status),
        "paper_index": fr.paper_index, "speed_index": fr.speed_index,
        "small_stroke_slope": small.infimum,
    }
    fig, ax = plt.subplots(figsize=(5.6, 4.2), constrained_layout=True)
    figures.plot_frontier(fr, small.infimum, "torque", 1.0,
                          "flapper4: effort-displacement frontier", ax=ax)
    save_figure(fig, out / "frontier.png", pdf=True)
    plt.close(fig)

    # 4. convergence of the speed optimum in N (continuous value of each discrete optimum)
    say("convergence in the number of nodes")
    conv = []
    # from one fixed ellipse at every N (an under-resolved optimum, resampled, can leave
    # the polygon between its nodes)
    ellipse = Stroke.ellipse([0.4, 0.3], [0.6, 0.4], n=max(settings.convergence_nodes))
    for n in settings.convergence_nodes:
        r = optimize_stroke(problems["speed"], ellipse, nodes=n,
                           options=Options(max_iter=settings.max_iter))
        conv.append({"nodes": n, "discrete": r.discrete_value, "continuous": r.value,
                     "D": r.D, "status": r.status.name})
    report["convergence"] = conv

    # 5. the paper's figures for the speed optimum (and a finite paper optimum, if any)
    say("figures and movie")
    fig4 = {"speed": best_strokes["speed"]}
    if abs(scans["paper"].best.D) >= 0.01 * d_speed:  # a finite optimum of W/D, if any
        fig4["paper"] = best_strokes["paper"]
    for name, stroke in fig4.items():
        fig, ax = plt.subplots(figsize=(5.6, 4.8), constrained_layout=True)
        figures.plot_stroke(MODEL, stroke, params, poly, ax=ax)
        save_figure(fig, out / f"fig4_{name}.png", pdf=True)
        plt.close(fig)
    s = best_strokes["speed"]
    for fname, fn in (("fig5_snapshots", figures.plot_snapshots),
                      ("fig6a_tips", figures.plot_tips),
                      ("fig6b_displacement", figures.plot_displacement)):
        ax = fn(MODEL, s, params)
        save_figure(ax.figure, out / f"{fname}.png", pdf=True)
        plt.close(ax.figure)
    figures.animate(MODEL, s, params, out / "swim.gif", strokes=settings.movie_strokes)
    report["figures"] = (["smallstroke.png", "frontier.png"]
                         + [f"fig4_{name}.png" for name in fig4]
                         + [f"{f}.png" for f in ("fig5_snapshots", "fig6a_tips",
                                                 "fig6b_displacement")] + ["swim.gif"])

    report["seconds"] = time.perf_counter() - t_start
    report["versions"] = {"python": platform.python_version()} | {
        pkg: metadata.version(pkg) for pkg in ("geoflap", "numpy", "scipy", "sympy", "osqp",
                                                "cvxpy", "matplotlib")}
    _atomic_text(out / "report.json", json.dumps(report, indent=1))
    _atomic_text(out / "report.md", markdown(report))
    say(f"done: {out / 'report.md'}")
    return report


def markdown(rep: dict) -> str:
    """The human-readable report."""
    ss, ob = rep["small_stroke"], rep["objectives"]
    at = ", ".join(f"({a[0]:.3f}, {a[1]:.3f})" for a in ss["at"])
    fr = rep["frontier"]
    ratios = np.array(fr["W"]) / np.abs(np.array(fr["d"]))
    # evidence that W/D has no finite minimiser: the optimiser shrinks the stroke (its D is
    # tiny next to the speed optimum's) and W*(d)/d rises along the frontier
    shrinking = abs(ob["paper"]["D"]) < 0.01 * abs(ob["speed"]["D"])
    paper_degenerate = ob["paper"]["status"] == "DEGENERATE" or (
        shrinking and fr["paper_index"] == 0 and bool(np.all(np.diff(ratios) > 0)))
    lines = [
        "# Ross (2006), reproduced by geoflap",
        "",
        f"Parameters: flapper4, a = {rep['parameters']['a']}, b/a = "
        f"{rep['parameters']['b_over_a']}, c = {rep['parameters']['c']}, rho_s = rho_f = 1, "
        f"T = 1, admissible region {rep['parameters']['polygon']}. Torque cost "
        "W = integral |tau|^2 dt. Run time "
        f"{rep['seconds']:.0f} s.",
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
        "![frontier](frontier.png)",
        "",
        "## Optima of each objective (multistart, re-evaluated from the saved strokes)",
        "",
        "| objective | value | delta = W/D | D | W | period | status |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, o in ob.items():
        lines.append(f"| {name} | {o['value']:.6g} | {o['delta']:.6g} | {o['D']:.5f} | "
                     f"{o['W']:.6g} | {o['period']:.4g} | {o['status']} |")
    lines += ["", "Value: paper W/|D| at T = 1; speed U^3 W_1/D^4 at U = 1 (T = D/U); distance "
              "W at T = 1 for the prescribed D.", ""]
    for name, o in ob.items():
        lines += [f"### Ranked local minima, {name}", "",
                  "| rank | value | D | members | status |", "|---|---|---|---|---|"]
        target = rep.get("distance_target") if name == "distance" else None
        for k, mn in enumerate(o["minima"], 1):
            note = ""
            if target and abs(mn["D"] / target - 1) > 0.01:
                note = f" (misses D0 = {target:.4g}: not a solution)"
            lines.append(f"| {k} | {mn['value']:.6g} | {mn['D']:.5f} | {mn['members']} | "
                         f"{mn['status']}{note} |")
        lines.append("")
    lines += ["## Convergence in the number of time nodes (speed objective)", "",
              "| N | discrete | continuous | D | status |", "|---|---|---|---|---|"]
    for c in rep["convergence"]:
        lines.append(f"| {c['nodes']} | {c['discrete']:.6g} | {c['continuous']:.6g} | "
                     f"{c['D']:.5f} | {c['status']} |")
    lines += ["", "## The speed optimum as in the paper's figures", ""]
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

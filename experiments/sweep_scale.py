"""Cost model and parallel efficiency of morphology sweeps (docs/sweeps.md, "Scale").

    python experiments/sweep_scale.py [--fresh] [--out results/sweep_scale]

1. **Cost model**: the wall time of one unit against the number of time nodes ``N`` and of
   multistart starts ``S`` (speed objective, torque cost, Ross's flapper, collision-free
   polygon), of the small-stroke unit against its grid, and of building the collision-free
   polygon. Each start's own time and SCP iterations are recorded, and the model is
   ``t_speed(N, S) = t_poly + S I(N) t_it(N)`` with ``t_it = k N^alpha`` fitted and ``I(N)``
   the mean iterations per start.
2. **Efficiency** of 1 and 2 local workers (and 2 Dask workers in processes on loopback) on
   the same 8-design sweep: ``E_w = T_1 / (w T_w)``.
3. **Many workers, simulated**: the measured unit times of the default sweep (if
   ``results/sweep_default/results.csv`` exists, else of part 2) drawn for a 10,000-design
   sweep and dispatched greedily (every free worker takes the next unit, as Dask and the
   process pool do) to ``W`` workers, with the per-unit dispatch overhead measured in part 2.

Each part's numbers are saved in ``OUT/*.json`` and reused on a rerun (``--fresh`` redoes
them). The machine the numbers come from is shared: the load average is saved with them.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import time
from pathlib import Path

import numpy as np

from geoflap.sweep import evaluate_design
from geoflap.sweep.execute import plan, run_sweep
from geoflap.sweep.spec import parse_spec
from geoflap.sweep.table import read_table


def load(path: Path, fresh: bool, compute):
    if path.exists() and not fresh:
        return json.loads(path.read_text())
    data = compute() | {"load_average": os.getloadavg()}
    path.write_text(json.dumps(data, indent=1) + "\n")
    return data


def unit_rows(spec_data: dict) -> tuple[float, list[dict]]:
    unit = plan(parse_spec(spec_data))[0]
    t0 = time.perf_counter()
    rows = evaluate_design.evaluate_unit(unit)["rows"]
    assert all(r["status"] != "failed" for r in rows), rows
    return time.perf_counter() - t0, rows


def cost_model() -> dict:
    base = {"parameters": {"b_over_a": [0.1]}, "admissible": "collision-free"}
    unit_rows(base | {"objectives": ["smallstroke"]})  # imports, caches
    out: dict = {"speed": [], "smallstroke": []}
    for grid in (101, 201):
        t = min(unit_rows(base | {"objectives": ["smallstroke"],
                                  "smallstroke": {"grid": grid}})[0] for _ in range(2))
        out["smallstroke"].append({"grid": grid, "seconds": t})
        print(f"smallstroke grid {grid}: {t:.2f} s")
    from geoflap.admissible.region import diamond
    from geoflap.model.params import PAPER

    t0 = time.perf_counter()
    for _ in range(3):
        evaluate_design.collision_free_polygon("flapper4", PAPER, diamond())
    out["polygon_seconds"] = (time.perf_counter() - t0) / 3
    print(f"collision-free polygon: {out['polygon_seconds']:.2f} s")
    # one unit of S = 6 starts per N: each start's own time and iterations (the scan's
    # per-start records), so per-iteration cost and iteration counts are separated
    for nodes in (24, 32, 48, 64):
        t, rows = unit_rows(base | {"objectives": ["speed"],
                                    "optimize": {"nodes": nodes, "starts": 6}})
        secs, its = rows[0]["start_seconds"], rows[0]["start_iterations"]
        out["speed"].append({"nodes": nodes, "starts": 6, "seconds": t,
                             "start_seconds": secs, "start_iterations": its})
        print(f"speed N = {nodes:2d}, S = 6: {t:6.2f} s; per start {np.mean(secs):.2f} s "
              f"(min {np.min(secs):.2f}), {np.mean(its):.0f} iterations "
              f"({1e3 * np.sum(secs) / np.sum(its):.1f} ms each)")
    n = np.array([r["nodes"] for r in out["speed"]], dtype=float)
    per_it = np.array([np.sum(r["start_seconds"]) / np.sum(r["start_iterations"])
                       for r in out["speed"]])
    iters = np.array([np.mean(r["start_iterations"]) for r in out["speed"]])
    alpha, logk = np.polyfit(np.log(n), np.log(per_it), 1)
    out["fit"] = {"k": float(math.exp(logk)), "alpha": float(alpha),
                  "iterations": {str(int(a)): float(b) for a, b in zip(n, iters, strict=True)}}
    print(f"per SCP iteration: {math.exp(logk):.3g} N^{alpha:.2f} s; mean iterations "
          f"per start {dict(zip(n.astype(int).tolist(), np.round(iters).tolist(), strict=True))}")
    return out


EFFICIENCY_SPEC = {"objectives": ["speed"], "admissible": "collision-free",
                   "parameters": {"b_over_a": [0.04, 0.06, 0.08, 0.1, 0.13, 0.16, 0.2, 0.25]},
                   "optimize": {"nodes": 32, "starts": 2}}


def efficiency(out: Path) -> dict:
    spec = parse_spec(EFFICIENCY_SPEC)
    times, runs = {}, {}
    for label, kwargs in (("1 process", {"workers": 1}), ("2 processes", {"workers": 2})):
        folder = out / f"eff_{label.replace(' ', '_')}"
        shutil.rmtree(folder, ignore_errors=True)
        run = run_sweep(spec, folder, progress=False, **kwargs)
        times[label], runs[label] = run.seconds, run
        print(f"{label}: {run.seconds:.1f} s for {run.units} units")
    try:
        from dask import distributed

        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                      dashboard_address=None, host="127.0.0.1") as cluster:
            folder = out / "eff_dask"
            shutil.rmtree(folder, ignore_errors=True)
            run = run_sweep(spec, folder, scheduler=cluster.scheduler_address, progress=False)
            times["2 Dask workers"] = run.seconds
            print(f"2 Dask workers: {run.seconds:.1f} s")
            # dispatch overhead: a unit that does nearly nothing
            with distributed.Client(cluster.scheduler_address) as client:
                t0 = time.perf_counter()
                client.gather(client.map(abs, range(200)))
                overhead = (time.perf_counter() - t0) / 200
    except ImportError:
        overhead = math.nan
    unit_seconds = [r["seconds"] for r in runs["1 process"].rows]
    t1 = times["1 process"]
    return {"seconds": times, "units": len(unit_seconds), "unit_seconds": unit_seconds,
            "efficiency": {k: t1 / (2 * v) for k, v in times.items() if k != "1 process"},
            "dispatch_overhead": overhead}


def simulate(unit_seconds: list[float], units_per_design: int, designs: int, workers: int,
             overhead: float, seed: int = 0) -> dict:
    """Greedy dispatch of ``designs * units_per_design`` units drawn from the measured times."""
    rng = np.random.default_rng(seed)
    t = rng.choice(np.asarray(unit_seconds), size=designs * units_per_design) + overhead
    free = np.zeros(workers)
    for x in t:  # the next unit goes to the first worker to be free
        i = int(np.argmin(free))
        free[i] += x
    makespan = float(free.max())
    return {"workers": workers, "hours": makespan / 3600,
            "efficiency": float(t.sum() / (workers * makespan))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fresh", action="store_true", help="recompute saved parts")
    ap.add_argument("--out", type=Path, default=Path("results/sweep_scale"))
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"load average {os.getloadavg()} on {os.cpu_count()} CPUs (a shared machine)")
    cm = load(args.out / "cost_model.json", args.fresh, cost_model)
    k, alpha = cm["fit"]["k"], cm["fit"]["alpha"]
    small = next(r["seconds"] for r in cm["smallstroke"] if r["grid"] == 201)
    iters48 = cm["fit"]["iterations"]["48"]
    per_design = small + cm["polygon_seconds"] + 4 * iters48 * k * 48**alpha
    print(f"cost model: t_design = t_small(201) + t_poly + S I(N) k N^alpha = {small:.2f} + "
          f"{cm['polygon_seconds']:.2f} + S I(N) {k:.3g} N^{alpha:.2f} s (I(48) = "
          f"{iters48:.0f}); default design (S = 4, N = 48): {per_design:.1f} s; 10,000 "
          f"designs on 100 workers: {10_000 * per_design / 100 / 3600:.2f} h at full "
          f"efficiency")
    eff = load(args.out / "efficiency.json", args.fresh, lambda: efficiency(args.out))
    print(f"efficiency: {eff['efficiency']} (T: {eff['seconds']})")
    default = Path("results/sweep_default/results.csv")
    if default.exists():
        rows = read_table(default)
        by_design: dict[str, float] = {}
        for r in rows:
            by_design[r["design"]] = by_design.get(r["design"], 0.0) + r["seconds"]
        unit_seconds, per_design = list(by_design.values()), 1
        source = f"{default} ({len(by_design)} designs, per design {np.mean(unit_seconds):.1f}"\
                 f" s mean, {np.max(unit_seconds):.1f} s max)"
    else:
        unit_seconds, per_design, source = eff["unit_seconds"], 1, "part 2"
    overhead = eff["dispatch_overhead"] if math.isfinite(eff["dispatch_overhead"]) else 0.0
    print(f"simulated 10,000-design sweeps from {source}, dispatch overhead "
          f"{1e3 * overhead:.1f} ms per unit:")
    sims = [simulate(unit_seconds, per_design, 10_000, w, overhead) for w in (1, 2, 8, 32, 100)]
    for s in sims:
        print(f"  {s['workers']:4d} workers: {s['hours']:8.2f} h, efficiency "
              f"{s['efficiency']:.3f}")
    (args.out / "simulated.json").write_text(json.dumps({"source": source, "runs": sims},
                                                        indent=1) + "\n")


if __name__ == "__main__":
    main()

"""Relaxation seeds against a brute-force multistart scan (torque cost, flapper4).

    python experiments/bench_seeds.py [--starts 64] [--nodes 48] [--workers 2]

For the speed objective and the distance objective (D0 = 1): the best value of a
``--starts``-start scan of random ellipses, and of a scan started from the convex
relaxation's seeds (:func:`geoflap.relax.seeding.seeds`), with the number of SCP runs and the wall
time of each (the relaxation's own time included). Goal (issue): the seeded scan reaches the
brute-force best within 0.1 % with at most a quarter of the SCP runs and less total time.
"""

from __future__ import annotations

import argparse
import time

from geoflap.optimize.multistart import scan
from geoflap.optimize.scp import Problem
from geoflap.relax.seeding import seeds


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--starts", type=int, default=64)
    p.add_argument("--nodes", type=int, default=48)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--max-iter", type=int, default=150)
    args = p.parse_args()
    problems = {"speed": Problem(objective="speed"),
                "distance D0=1": Problem(objective="distance", distance=1.0)}
    t0 = time.perf_counter()
    # a coarse relaxation (33 lattice points across, graded twice) is enough for seeds: the
    # default one (49, graded four times) costs 6-10 s, more than the whole brute-force speed
    # scan now takes; it is for the certified bound, not for seeding
    initial = seeds("flapper4", grid=33, metric="metric", mus=4, n=64, refine=2)
    t_relax = time.perf_counter() - t0
    print(f"relaxation: {len(initial)} seeds in {t_relax:.1f} s")
    print(f"{'objective':<15}{'method':<10}{'runs':>6}{'best':>14}{'time s':>9}"
          f"{'rel. to brute':>15}")
    for name, problem in problems.items():
        brute = scan(problem, starts=args.starts, nodes=args.nodes, workers=args.workers,
                     progress=False, max_iter=args.max_iter)
        seeded = scan(problem, nodes=args.nodes, workers=args.workers, progress=False,
                      max_iter=args.max_iter, initial=initial)
        b, s = brute.best.value, seeded.best.value
        print(f"{name:<15}{'brute':<10}{args.starts:>6}{b:>14.7g}{brute.seconds:>9.1f}")
        print(f"{name:<15}{'relax':<10}{len(initial):>6}{s:>14.7g}"
              f"{seeded.seconds + t_relax:>9.1f}{s / b - 1:>15.2e}")
        ok = s <= b * 1.001 and len(initial) <= args.starts / 4 and (
            seeded.seconds + t_relax < brute.seconds)
        print(f"  goal (within 0.1 %, <= 1/4 of the runs, less time): {'met' if ok else 'NOT met'}")


if __name__ == "__main__":
    main()

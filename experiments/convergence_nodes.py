"""Convergence of the optimal stroke's continuous value in the number of time nodes N.

    python experiments/convergence_nodes.py [--cost torque] [--nodes 32 48 72 108 162 244]
                                            [--discrete]

For each N: the SCP optimum of the speed objective (U = 1) at fixed N, warm-started from the
previous N's optimum (its interpolant resampled), with

* ``discrete``: the value of the variational transcription the SCP minimised;
* ``continuous``: the value of the nodes' trigonometric interpolant (16 points per node),
  the number that counts; with the default settings the interpolant, not only the nodes,
  stays in the diamond (``--discrete``: the bare discrete problem, constraints at the nodes
  only, as before the continuous corrections);
* ``change``: relative change of the continuous value from the previous N; ``order``: the
  observed order ``log(change_prev / change) / log(N / N_prev)`` of those changes;
* ``excess``: the interpolant's largest excursion outside the diamond (rad, 256 points per
  node).
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from geoflap.optimize.options import Options
from geoflap.optimize.scp import Problem, optimize_stroke
from geoflap.stroke.stroke import Stroke


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cost", default="torque", choices=["torque", "energy"])
    p.add_argument("--nodes", type=int, nargs="+", default=[32, 48, 72, 108, 162, 244])
    p.add_argument("--discrete", action="store_true",
                   help="the bare discrete problem (no continuous corrections)")
    args = p.parse_args()
    problem = Problem(objective="speed", cost=args.cost)
    options = Options(max_iter=300, continuous=not args.discrete)
    stroke = Stroke.ellipse([0.4, 0.3], [0.6, 0.4], n=args.nodes[0])
    print(f"speed objective, {args.cost} cost, U = 1 (flapper4, paper parameters); "
          f"{'bare discrete problem' if args.discrete else 'interpolant in the diamond'}")
    print(f"{'N':>4} {'discrete':>12} {'continuous':>14} {'change':>9} {'order':>6} "
          f"{'iters':>6} {'status':>10} {'time s':>7} {'excess':>9}")
    prev, prev_change, prev_n = None, None, None
    for n in args.nodes:
        start = problem.polygon.project(stroke.resampled(n).samples)
        r = optimize_stroke(problem, start, options=options)
        excess = float(problem.polygon.violation(
            Stroke(r.stroke.samples).resampled(256 * n).samples).max())
        change = math.nan if prev is None else abs(r.value / prev - 1)
        order = (math.log(prev_change / change) / math.log(n / prev_n)
                 if prev_change and change > 0 else math.nan)
        print(f"{n:>4} {r.discrete_value:>12.6f} {r.value:>14.8f} {change:>9.2e} "
              f"{order:>6.2f} {r.iterations:>6} {r.status.name:>10} {r.seconds:>7.2f} "
              f"{excess:>9.1e}", flush=True)
        if prev is not None:
            prev_change = change
        prev, prev_n = r.value, n
        stroke = Stroke(np.array(r.stroke.samples))


if __name__ == "__main__":
    main()

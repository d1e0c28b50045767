"""Convergence of the optimal stroke in the number of time nodes N.

    python experiments/convergence_nodes.py [--cost torque] [--nodes 16 24 32 48 64]

For each N: the SCP optimum of the speed objective (U = 1) from the same initial ellipse,
with the discretised value the SCP minimised and the value of the continuous problem
(spectral re-evaluation of the trigonometric interpolant of the same nodes). Where the two
disagree the discrete optimum is under-resolved (the SCP exploits long steps between nodes)
and its continuous value is the one that counts.
"""

from __future__ import annotations

import argparse

from geoflap.optimize.scp import Problem, optimize_stroke
from geoflap.stroke.stroke import Stroke


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cost", default="torque", choices=["torque", "energy"])
    p.add_argument("--nodes", type=int, nargs="+", default=[16, 24, 32, 48, 64])
    args = p.parse_args()
    problem = Problem(objective="speed", cost=args.cost)
    stroke = Stroke.ellipse([0.4, 0.3], [0.6, 0.4], n=args.nodes[0])
    print(f"speed objective, {args.cost} cost, U = 1 (flapper4, paper parameters)")
    print(f"{'N':>4} {'discrete':>12} {'continuous':>12} {'rel. gap':>9} {'D':>9} "
          f"{'iters':>6} {'status':>10} {'time s':>7} {'excess':>9}")
    for n in args.nodes:
        r = optimize_stroke(problem, stroke.resampled(n), max_iter=300)
        # the polygon holds at the nodes; between them the interpolant may poke out
        excess = float(problem.polygon.violation(r.stroke.resampled(1024).samples).max())
        gap = r.discrete_value / r.value - 1
        print(f"{n:>4} {r.discrete_value:>12.6g} {r.value:>12.6g} {gap:>9.1e} {r.D:>9.5f} "
              f"{r.iterations:>6} {r.status.name:>10} {r.seconds:>7.1f} {excess:>9.1e}")


if __name__ == "__main__":
    main()

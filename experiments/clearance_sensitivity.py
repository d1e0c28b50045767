"""The small-stroke infimum over the collision-free shapes, against the clearance rule's
parameter (docs/continuous-strokes.md).

    python experiments/clearance_sensitivity.py [--grid 401]

For ``joint_clearance = f b`` (``f`` in 0.5, 0.9, 1, 1.1, 2) it prints the infimum of
``delta_0`` over the exact collision-free set and over its intersection with the paper's
diamond, where it is attained, and the logarithmic slope at ``f = 1``; the diamond's own
infimum for comparison.
"""

from __future__ import annotations

import argparse
import time

from geoflap.admissible import diamond
from geoflap.analysis.smallstroke import clearance_sensitivity, infimum
from geoflap.model.params import PAPER


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grid", type=int, default=401)
    args = p.parse_args()
    t0 = time.perf_counter()
    d = infimum("flapper4", PAPER, diamond(), n=args.grid)
    print(f"diamond: inf delta_0 = {d.infimum:.4f} at {d.at[0][0]:.4f}, {d.at[0][1]:.4f}")
    for name, within in (("collision-free", None), ("collision-free & diamond", diamond())):
        s = clearance_sensitivity("flapper4", PAPER, n=args.grid, within=within)
        print(f"\n{name} ({args.grid} x {args.grid} grid, SLSQP-refined)")
        print(f"{'joint_clearance / b':>20}{'infimum':>12}{'theta1':>10}{'theta2':>10}")
        for jc, inf, at in zip(s.joint_clearance, s.infimum, s.at, strict=True):
            print(f"{jc / PAPER.b:>20.2f}{inf:>12.4f}{at[0]:>10.4f}{at[1]:>10.4f}")
        print(f"d log(inf) / d log(joint_clearance) at b: {s.log_slope:.4f}")
    print(f"\n{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()

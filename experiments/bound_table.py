"""The certified bound on sup D/L (hence on the least E/D at mean speed U = 1) on four meshes,
with rigorous per-triangle bounds (interval arithmetic) and with the sampled estimates.

    python experiments/bound_table.py [--split 8] [--quick]

flapper4, paper parameters, the diamond, metric length. Prints, per mesh: triangles, the P1
primal value, the best stroke's D/L (a true lower bound), the dual bound and the certified
E/D >= U / bound^2 for each kind of per-triangle bound, and the times. The table is quoted in
docs/methods/relaxation.md.
"""

from __future__ import annotations

import argparse
import time

from geoflap.relax.bound import certified_bound
from geoflap.relax.program import Relaxation

MESHES = ((25, 4, 0.05), (49, 4, 0.05), (73, 4, 0.05), (49, 6, 0.02))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--split", type=int, default=8, help="sub-boxes per triangle side")
    p.add_argument("--quick", action="store_true", help="the first mesh only")
    args = p.parse_args()
    print(f"{'grid':>4} {'refine':>6} {'tol':>5} {'triangles':>9} {'P1':>8} {'stroke D/L':>10} "
          f"{'sampled':>8} {'E/D >=':>7} {'rigorous':>8} {'E/D >=':>7} {'time s':>13}")
    for grid, refine, tol in MESHES[:1] if args.quick else MESHES:
        t0 = time.perf_counter()
        rel = Relaxation("flapper4", None, grid, "metric", refine=refine, tol=tol)
        t1 = time.perf_counter()
        sampled = certified_bound(relaxation=rel, rigorous=False)
        t2 = time.perf_counter()
        rig = certified_bound(relaxation=rel, rigorous=True, split=args.split)
        t3 = time.perf_counter()
        assert sampled.verified and rig.verified and rig.rigorous
        print(f"{grid:>4} {refine:>6} {tol:>5} {rig.triangles:>9} {rig.ratio_lower:>8.5f} "
              f"{rig.optimum_ratio:>10.5f} {sampled.ratio:>8.5f} {sampled.speed_objective:>7.2f} "
              f"{rig.ratio:>8.5f} {rig.speed_objective:>7.2f} "
              f"{t1 - t0 + t2 - t1:>6.0f} {t3 - t2:>6.0f}", flush=True)


if __name__ == "__main__":
    main()

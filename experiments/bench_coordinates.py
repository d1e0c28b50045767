"""Benchmark: optimal coordinates of chain3 on the default mesh (goal: under 10 s on 2 cores),
time and accuracy against the mesh, beside GeometricSystemPlotter's Q1 finite elements.

    python experiments/bench_coordinates.py [--repeats 3]

Accuracy: max over a 51 x 51 grid of |beta_h - beta_ref|, reference degree 44. Times are the
best of ``--repeats``; the machine is usually shared, so compare the ratios.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from coordinates_chain3 import BOX, q1_fem_rotation

from geoflap.coordinates import ModelFrame, optimal_coordinates
from geoflap.coordinates.frame_change import DEFAULT_DEGREE


def best(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    base = ModelFrame.of("chain3")
    ref = optimal_coordinates(base, BOX, 44).change
    print(f"chain3, {BOX.describe()}; default degree {DEFAULT_DEGREE}")
    print(f"{'method':<28}{'unknowns':>9}{'time (s)':>10}{'max err beta':>14}")
    rows = {}
    for d in (12, 16, DEFAULT_DEGREE, 32):
        t, fr = best(lambda d=d: optimal_coordinates(base, BOX, d), args.repeats)
        t_ = np.linspace(-2.5, 2.5, 51)
        q = np.stack(np.meshgrid(t_, t_, indexing="ij"), axis=-1)
        err = float(np.abs(fr.change.group(q)[..., 2] - ref.group(q)[..., 2]).max())
        rows[f"spectral {d}"] = (t, err)
        print(f"{'spectral degree ' + str(d):<28}{fr.change.basis.size - 1:>9}{t:>10.3f}"
              f"{err:>14.2e}")
    for nodes in (31, 61, 121):
        t, (axes, beta) = best(lambda n=nodes: q1_fem_rotation(base, BOX, n), args.repeats)
        qq = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
        err = float(np.abs(beta - ref.evaluate(qq, order=0)["beta"]).max())
        rows[f"q1 {nodes}"] = (t, err)
        print(f"{'Q1 FEM ' + str(nodes) + 'x' + str(nodes) + ' (beta only)':<28}"
              f"{nodes * nodes - 1:>9}{t:>10.3f}{err:>14.2e}")
    t_def, e_def = rows[f"spectral {DEFAULT_DEGREE}"]
    t_q1, e_q1 = rows["q1 31"]
    print(f"default: {t_def:.2f} s (goal < 10 s); {e_q1 / e_def:.0f}x more accurate than "
          f"GSP's 31x31 Q1 mesh for {t_def / t_q1:.1f}x its time (all three rows vs beta)")


if __name__ == "__main__":
    main()

"""Benchmark: D for 1,000 strokes of 256 samples, batched line integral vs solve_ivp.

    python experiments/bench_displacement.py [--strokes 1000] [--ivp-strokes 20]

Baseline: scipy.integrate.solve_ivp (RK45, rtol 1e-10, atol 1e-12) on the reconstruction
equation dY/dt = -A(theta(t)) . thetadot(t) of the flapper's middle-joint frame, with theta(t)
the same trigonometric interpolant. solve_ivp runs on a subset; its per-stroke time is
scaled to the full count. Accuracy of both is measured against the Stokes area integral.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _strokes import random_ellipses
from scipy.integrate import solve_ivp

from geoflap.dynamics.displacement import displacement_area, displacement_line
from geoflap.geometry import fourier
from geoflap.geometry.local_connection import connection


def ivp_displacement(samples: np.ndarray) -> float:
    def rhs(t, y):
        pos, vel = fourier.interpolate(samples, np.array([t]), derivative=True)
        return [-(connection("flapper4", pos)[0, 0] @ vel[0])]

    sol = solve_ivp(rhs, (0.0, 1.0), [0.0], rtol=1e-10, atol=1e-12)
    return float(sol.y[0, -1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--strokes", type=int, default=1000)
    p.add_argument("--ivp-strokes", type=int, default=20)
    args = p.parse_args()
    strokes = random_ellipses(args.strokes)
    displacement_line("flapper4", strokes[:2])  # warm-up
    t0 = time.perf_counter()
    d_line = displacement_line("flapper4", strokes)[:, 0]
    t_line = time.perf_counter() - t0
    d_ref = displacement_area("flapper4", strokes, order=32)[:, 0]
    sub = strokes[: args.ivp_strokes]
    t0 = time.perf_counter()
    d_ivp = np.array([ivp_displacement(s) for s in sub])
    t_ivp = (time.perf_counter() - t0) * args.strokes / len(sub)
    err_line = np.max(np.abs(d_line - d_ref) / np.abs(d_ref))
    err_ivp = np.max(np.abs(d_ivp - d_ref[: len(sub)]) / np.abs(d_ref[: len(sub)]))
    print(f"{args.strokes} strokes x {strokes.shape[1]} samples (flapper4, middle frame)")
    print(f"{'method':<34}{'time (s)':>10}{'strokes/s':>12}{'max rel err':>13}")
    print(f"{'(a) line integral, batched':<34}{t_line:>10.4f}{args.strokes / t_line:>12.0f}"
          f"{err_line:>13.1e}")
    print(f"{'solve_ivp rtol 1e-10 (scaled)':<34}{t_ivp:>10.2f}{args.strokes / t_ivp:>12.1f}"
          f"{err_ivp:>13.1e}")
    print(f"speed-up of (a) over solve_ivp: {t_ivp / t_line:,.0f}x "
          f"(goal >= 1,000x at accuracy 1e-9)")


if __name__ == "__main__":
    main()

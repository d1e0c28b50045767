"""Fastest periodic swimming of the flapper under torque and power limits.

Run as ``python experiments/fastest_strokes.py [--out results/fastest]``. Prints:
1. one loop (a tilted two-harmonic ellipse): the time-optimal period against the number of
   harmonics of the timing, the loop's own constant-``sdot`` period, and the limit excess on
   the returned stroke's interpolant;
2. the fastest loop (``max_speed``) in the paper's diamond, its ``T, D, U``, the wall time;
3. the scaling laws: ``U`` against ``tau_max`` (``~ tau_max^1/2``) and, at ``tau_max = 1``,
   against a power limit ``P_max`` (``U(lambda^2 tau, lambda^3 P) = lambda U``).
Writes the fastest stroke (uniform in time, period ``T*``) as ``fastest_stroke.csv``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from geoflap.analysis.time_optimal import (
    check_limits,
    fastest_timing,
    loop_coefficients,
    max_speed,
)
from geoflap.stroke import Stroke

MODEL = "flapper4"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/fastest")
    parser.add_argument("--loop-harmonics", type=int, default=1)
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    loop = Stroke.from_fourier([0.2, -0.1], [[1.0, 0.3], [0.1, 0.0]],
                               [[-0.2, 0.8], [0.0, 0.1]], n=32)
    print("1. one loop, tau_max = 1: T* against the timing's harmonics (points = 16 K)")
    print(f"{'K':>4} {'T*':>12} {'T_uniform':>10} {'excess':>9} {'active':>7} {'s':>6}")
    for k in (4, 8, 16, 32, 64):
        t0 = time.perf_counter()
        r = fastest_timing(MODEL, loop, 1.0, harmonics=k, points=16 * k)
        dt = time.perf_counter() - t0
        ex = check_limits(MODEL, r.stroke, 1.0).excess
        print(f"{k:4d} {r.T:12.6f} {r.T_uniform:10.4f} {ex:9.1e} "
              f"{r.active_fraction['any']:7.3f} {dt:6.2f}")

    print(f"\n2. fastest loop in the diamond ({args.loop_harmonics} harmonic(s)), tau_max = 1")
    t0 = time.perf_counter()
    best = max_speed(MODEL, 1.0, loop_harmonics=args.loop_harmonics)
    wall = time.perf_counter() - t0
    tm = best.timing
    print(f"U = {tm.U:.6f}  T = {tm.T:.6f}  D = {tm.D:.6f}  T_uniform = {tm.T_uniform:.4f}  "
          f"starts U = {np.round(best.starts_U, 6).tolist()}  evaluations = "
          f"{best.evaluations}  wall = {wall:.1f} s  ({best.status})")
    print(f"mean = {best.mean.round(4).tolist()}  cos = {best.cos.round(4).tolist()}  "
          f"sin = {best.sin.round(4).tolist()}")
    print(f"active fractions: {tm.active_fraction}")
    chk = check_limits(MODEL, tm.stroke, 1.0)
    print(f"check on the stroke file: max|tau| = {chk.max_tau.round(6).tolist()}, "
          f"diamond violation = {tm.stroke.max_violation():.1e}")
    tm.stroke.save(out / "fastest_stroke.csv")

    print("\n3a. scaling with tau_max (the best loop, re-timed)")
    for tau in (0.25, 1.0, 4.0, 16.0):
        r = fastest_timing(MODEL, tm.stroke.resampled(64), tau)
        print(f"tau_max = {tau:6.2f}  T* = {r.T:.6f}  U = {r.U:.6f}  U / sqrt(tau) = "
              f"{r.U / np.sqrt(tau):.10f}")
    print("3b. power limit at tau_max = 1 (the best loop, re-timed)")
    base = fastest_timing(MODEL, tm.stroke.resampled(64), 1.0)
    c = loop_coefficients(MODEL, tm.stroke.resampled(64).samples, 4096)
    g = c.cb / c.m[:, None] - c.ca * (c.dm / (2 * c.m**2))[:, None]
    u_ke = base.D / np.mean(np.sqrt(c.m * np.abs(g).max()))
    print(f"constant kinetic energy timing (zero power): U = {u_ke:.6f}; torque only: U = "
          f"{base.U:.6f}")
    for p in (0.001, 0.01, 0.03, 0.1, 0.3, 1.0):
        r = fastest_timing(MODEL, tm.stroke.resampled(64), 1.0, power_max=p)
        lam = 2.0
        s = fastest_timing(MODEL, tm.stroke.resampled(64), lam**2, power_max=p * lam**3)
        ex = check_limits(MODEL, r.stroke, 1.0, p).excess
        print(f"P_max = {p:5.3f}  U = {r.U:.6f}  U/U_torque = {r.U / base.U:.4f}  "
              f"power active {r.active_fraction['power']:.2f}  excess {ex:.1e}  "
              f"U(4 tau, 8 P) / 2U - 1 = {s.U / (2 * r.U) - 1:.1e}")


if __name__ == "__main__":
    main()

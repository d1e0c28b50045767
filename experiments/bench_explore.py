"""Benchmark: the explorer's edit-to-numbers time for 256-sample strokes.

    python experiments/bench_explore.py [--repeats 20] [--drags 10] [--no-browser]

Rows:
  * in-process, per model: one bare :func:`geoflap.dynamics.evaluate` of the 256 samples;
    the explorer's live numbers (:func:`geoflap.explore.adapters.live_numbers`: the
    evaluator, collision test, polygon margin, speed objective; SE(2) holonomy on the
    control points for ``chain3``); the whole page update after an edit without a server
    (numbers, loop, ticks, the numbers table); the lab-frame motion (done afterwards, in a
    worker thread). Median wall time and median CPU time of the calling thread: on a
    loaded machine the CPU time is what an idle one would take.
  * in the browser (headless Chromium, when installed): pointer release on a dragged
    control point to the new ``D`` in the page (the page's own clock), and the server's
    compute time of those numbers, for both models.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from geoflap.dynamics import evaluate
from geoflap.explore import adapters
from geoflap.stroke import Stroke

CONTROLS = {"flapper4": ((0.8, 0.8), (0.7, 0.7)), "chain3": ((0.0, 0.0), (1.0, 1.0))}


def timed(func, repeats: int) -> tuple[float, float]:
    """Median wall and thread-CPU milliseconds of ``func()`` over ``repeats`` calls."""
    func()
    wall, cpu = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.thread_time()
        func()
        wall.append(time.perf_counter() - w)
        cpu.append(time.thread_time() - c)
    return 1e3 * float(np.median(wall)), 1e3 * float(np.median(cpu))


def in_process(model: str, repeats: int) -> None:
    from geoflap.explore.page import Explorer

    s = adapters.setting(model)
    centre, radii = CONTROLS[model]
    coarse = Stroke(adapters.ellipse_controls(centre, radii, 0.3, 16))
    fine = coarse.resampled(256)
    ex = Explorer(model)
    ex._later = lambda work: None  # noqa: SLF001 (the page update alone, without its tail)
    rows = [
        ("evaluate (256 samples)", lambda: evaluate(s.model, fine.samples)),
        ("live numbers", lambda: adapters.live_numbers(s, coarse)),
        ("page update after an edit", lambda: ex._refresh(None)),  # noqa: SLF001
        ("lab motion, 2 strokes (after)", lambda: adapters.swim(s, coarse, 2, 48)),
    ]
    base = None
    for name, func in rows:
        wall, cpu = timed(func, repeats if "motion" not in name else max(3, repeats // 4))
        base = base or cpu
        print(f"  {model:<9} {name:<31} {wall:8.1f} ms wall {cpu:8.1f} ms CPU "
              f"({cpu / base:5.1f}x evaluate)")


def in_browser(drags: int) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "explore"))
    from browser import browser, chromium_path, explorer_server
    from test_browser import _drag, _shown

    if chromium_path() is None:
        print("  (no Chromium: browser rows skipped)")
        return
    with browser() as ctx:
        for model in ("flapper4", "chain3"):
            with explorer_server("--model", model) as (url, _proc, _log):
                page = ctx.new_page()
                page.goto(url)
                page.wait_for_selector("#num-D", timeout=120_000)
                lat, wall, cpu = [], [], []
                for i in range(drags + 1):  # the first drag warms the page up: dropped
                    dx, dy = (30, -20) if i % 2 else (-30, 20)
                    rec = _drag(page, (3 * i) % 16, dx, dy)
                    if i:
                        lat.append(rec["latency_ms"])
                        wall.append(_shown(page, "wall"))
                        cpu.append(_shown(page, "cpu"))
                    page.wait_for_timeout(300)
                page.close()
            print(f"  {model:<9} release -> new D in the page  median {np.median(lat):7.1f} ms "
                  f"(min {np.min(lat):.1f}, max {np.max(lat):.1f}); numbers on the server "
                  f"{np.median(wall):.1f} ms wall, {np.median(cpu):.1f} ms CPU")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--drags", type=int, default=10)
    ap.add_argument("--no-browser", action="store_true")
    args = ap.parse_args()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    print("in-process (median):")
    for model in ("flapper4", "chain3"):
        in_process(model, args.repeats)
    if not args.no_browser:
        print("in the browser (median over drags):")
        in_browser(args.drags)
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()

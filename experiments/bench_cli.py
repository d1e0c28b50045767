"""Start-up of the command line: ``geoflap --help`` and a one-stroke ``geoflap evaluate``.

Runs each command ``REPEATS`` times in a fresh process and prints the median wall and CPU
(user + system) time, with the 1-minute load average, and the same for a bare Python start
as the floor. On a loaded machine the CPU time is the number to compare; wall times are
stated with the load.

    python experiments/bench_cli.py
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPEATS = 5
GEOFLAP = str(Path(sys.executable).with_name("geoflap"))
COMMANDS = {
    "python -c pass": [sys.executable, "-c", "pass"],
    "geoflap --help": [GEOFLAP, "--help"],
    "geoflap optimize --help": [GEOFLAP, "optimize", "--help"],
    "geoflap evaluate (one ellipse)": [GEOFLAP, "evaluate", "--ellipse", "0.4,0.3,0.6,0.4"],
}


def measure(cmd: list[str]) -> tuple[float, float]:
    walls, cpus = [], []
    for _ in range(REPEATS):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        walls.append(time.perf_counter() - t0)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(walls), statistics.median(cpus)


def main() -> None:
    print(f"load average (1 min) at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    print(f"{'command':<34} {'wall (s)':>9} {'CPU (s)':>9}")
    for name, cmd in COMMANDS.items():
        wall, cpu = measure(cmd)
        print(f"{name:<34} {wall:>9.3f} {cpu:>9.3f}")
    print(f"load average (1 min) at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()

"""Stopping ``geoflap optimize`` by SIGTERM or SIGKILL leaves no process behind.

Before the workers' parent-death watchdog (``geoflap.optimize.multistart``: PR_SET_PDEATHSIG
and a thread watching the parent) the pool's workers survived their parent, sleeping.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")]

GEOFLAP = Path(sys.executable).with_name("geoflap")


def _children() -> dict[int, list[int]]:
    """Parent pid -> child pids, from /proc."""
    tree: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        if fields[0] == "Z":  # a zombie has ended; only its exit status is left
            continue
        tree.setdefault(int(fields[1]), []).append(int(entry.name))
    return tree


def _descendants(pid: int) -> set[int]:
    tree, found, todo = _children(), set(), [pid]
    while todo:
        for child in tree.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def _alive(pids: set[int]) -> set[int]:
    alive = set()
    for pid in pids:
        try:
            state = Path(f"/proc/{pid}/stat").read_text()
        except OSError:
            continue
        if state[state.rindex(")") + 2] != "Z":
            alive.add(pid)
    return alive


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_no_worker_survives_its_parent(sig, tmp_path):
    proc = subprocess.Popen(
        [str(GEOFLAP), "optimize", "--workers", "2", "--starts", "4", "--nodes", "24",
         "--max-iter", "400", "--no-progress", "--out", str(tmp_path / "scan")],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp_path)
    try:
        deadline = time.monotonic() + 120
        family: set[int] = set()
        while time.monotonic() < deadline:  # wait for the pool: forkserver + 2 workers
            family |= _descendants(proc.pid)
            if len(_alive(family)) >= 3 or proc.poll() is not None:
                break
            time.sleep(0.2)
        assert proc.poll() is None, "the scan ended before it could be stopped"
        assert len(_alive(family)) >= 2, f"no worker processes appeared: {family}"
        time.sleep(1.0)
        family |= _descendants(proc.pid)
        os.kill(proc.pid, sig)
        proc.wait(timeout=30)
        deadline = time.monotonic() + 20
        while _alive(family) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not _alive(family), f"processes left behind after {sig.name}: {_alive(family)}"
    finally:
        if proc.poll() is None:
            proc.kill()
        for pid in _alive(_descendants(proc.pid)):
            os.kill(pid, signal.SIGKILL)

"""Helpers of the explorer's browser tests: a free loopback port, the server as a child
process (``geoflap explore``), and headless Chromium driven by Playwright."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path

#: Chromium flags for a quiet, self-contained headless run.
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync"]
ARTEFACTS = Path(__file__).resolve().parents[2] / "results" / "test-artefacts"


def chromium_path() -> str | None:
    """The system Chromium (Debian's package), or ``None``."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextmanager
def explorer_server(*args: str, timeout: float = 120.0):
    """``geoflap explore --port P`` on a free loopback port; yields the base URL."""
    port = free_port()
    log = tempfile.NamedTemporaryFile("w+", prefix="geoflap-explore-", suffix=".log",
                                      delete=False)
    cmd = [sys.executable, "-c", "from geoflap.cli.main import main; main()", "explore",
           "--port", str(port),
           "--host", "127.0.0.1", *args]
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "BOKEH_LOG_LEVEL": "info"}
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
    url = f"http://127.0.0.1:{port}/"
    try:
        deadline = time.monotonic() + timeout
        while True:
            if proc.poll() is not None:
                log.seek(0)
                raise RuntimeError(f"explorer server exited ({proc.returncode}):\n{log.read()}")
            try:
                with urllib.request.urlopen(url + "static/extensions/panel/panel.min.js",
                                            timeout=2):
                    break
            except OSError:
                if time.monotonic() > deadline:
                    raise RuntimeError("explorer server did not start in time") from None
                time.sleep(0.3)
        yield url, proc, Path(log.name)
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()


@contextmanager
def browser():
    """Headless Chromium with a fresh profile."""
    from playwright.sync_api import sync_playwright

    profile = tempfile.mkdtemp(prefix="geoflap-chromium-")
    try:
        with sync_playwright() as pw:
            ctx = pw.chromium.launch_persistent_context(
                profile, executable_path=chromium_path(), headless=True,
                args=CHROMIUM_FLAGS, viewport={"width": 1600, "height": 1250})
            try:
                yield ctx
            finally:
                ctx.close()
    finally:
        shutil.rmtree(profile, ignore_errors=True)

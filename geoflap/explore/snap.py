""""Snap to optimum": the optimiser in a separate process, with progress and cancellation.

The SCP optimiser (:func:`geoflap.optimize.optimize_stroke`) runs in a child process
(``spawn``: no state of the web server is copied into it), so the page's event loop never
waits for it and the live numbers of other pages are not slowed by the interpreter lock.
It runs in chunks of :data:`CHUNK` iterations, each restarted from the last iterate, and
sends a progress record after each chunk; :meth:`SnapJob.cancel` ends the process.
"""

from __future__ import annotations

import multiprocessing as mp
import queue
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from geoflap.model.params import LinkParams

#: SCP iterations between two progress reports.
CHUNK = 20


@dataclass(frozen=True)
class SnapRequest:
    """What to optimise: the model as the user named it (name or file), parameters, the
    polygon text, objective, cost, the initial samples (N, 2) and the iteration budget."""

    model: str
    params: LinkParams
    polygon: str
    objective: str
    cost: str
    samples: np.ndarray
    max_iter: int = 200

    def __post_init__(self) -> None:
        if not isinstance(self.max_iter, int) or self.max_iter < 1:
            raise ValueError(f"max_iter must be an integer >= 1, got {self.max_iter!r}")


def _work(request: SnapRequest, out: Any) -> None:
    """Child process: chunks of the optimiser, one progress record after each."""
    from geoflap.explore.adapters import optimise_chunk

    samples = np.asarray(request.samples, dtype=float)
    done = 0
    try:
        while done < request.max_iter:
            step = min(CHUNK, request.max_iter - done)
            r = optimise_chunk(request.model, request.params, request.polygon,
                               request.objective, request.cost, samples, step)
            done += max(r["iterations"], 1)
            samples = r["samples"]
            finished = r["status"] != "ITERATION_LIMIT" or done >= request.max_iter
            out.put({"kind": "final" if finished else "progress", "iterations": done,
                     **r})
            if finished:
                return
    except Exception as exc:  # noqa: BLE001 (the child reports every failure as a message)
        out.put({"kind": "error", "message": f"{type(exc).__name__}: {exc}"})


@dataclass
class SnapJob:
    """One optimiser run in a child process. Poll it from the page's periodic callback."""

    request: SnapRequest
    started: float = field(default_factory=time.monotonic)
    latest: dict | None = None
    final: dict | None = None
    cancelled: bool = False

    def __post_init__(self) -> None:
        ctx = mp.get_context("spawn")
        self._queue = ctx.Queue()
        self._process = ctx.Process(target=_work, args=(self.request, self._queue),
                                    daemon=True)
        self._process.start()

    @property
    def running(self) -> bool:
        return self.final is None and not self.cancelled

    @property
    def alive(self) -> bool:
        """True while the child process runs."""
        return self._process.is_alive()

    @property
    def elapsed(self) -> float:
        return time.monotonic() - self.started

    def poll(self) -> list[dict]:
        """Records that arrived since the last poll (never blocks)."""
        got = []
        while True:
            try:
                rec = self._queue.get_nowait()
            except queue.Empty:
                break
            got.append(rec)
            self.latest = rec
            if rec["kind"] in ("final", "error"):
                self.final = rec
        if self.final is None and not self.cancelled and not self._process.is_alive() \
                and not got:
            self.final = {"kind": "error",
                          "message": f"the optimiser process stopped (exit code "
                                     f"{self._process.exitcode}) without a result"}
            got.append(self.final)
        if self.final is not None:
            self._process.join(timeout=0.1)
        return got

    def cancel(self) -> None:
        """End the child process now."""
        self.cancelled = True
        if self._process.is_alive():
            self._process.terminate()
        self._process.join(timeout=2.0)

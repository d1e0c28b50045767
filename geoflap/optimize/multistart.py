"""Multistart scan (the paper's method): optimise from many initial ellipses, cluster the
local minima and rank them.

Initial strokes are ellipses ``theta(t) = c + R(phi) (r1 cos 2 pi t/T, r2 sin 2 pi t/T)``
(:meth:`geoflap.stroke.stroke.Stroke.ellipse`) with a random centre ``c`` inside the admissible
polygon, random radii ``r1, r2 > 0`` (sizes from 5 % to 35 % of ``sqrt(area)`` of the
polygon, shrunk until every sample keeps a margin from its edges) and a random tilt
``phi in [0, pi)``. Start ``k`` runs counter-clockwise (``+r2``) for even ``k`` and
clockwise (``-r2``) for odd ``k``, so both orientations appear in equal numbers (for an odd
count the counter-clockwise ones have one more). Start ``k`` draws from its own generator
``numpy.random.default_rng([seed, k])``: it does not depend on how many starts there are, so a
scan with more starts extends one with fewer.

Each start is optimised by :func:`geoflap.optimize.scp.optimize_stroke` in a worker
(:func:`run_start`: a top-level function of plain arguments returning a plain dict, so it
runs unchanged in a local process pool or on a Dask cluster). With ``out``, every finished
start is written atomically to ``out/starts/NNNN.json`` (its numbers, its initial and final
samples, and the settings it was computed for); a later scan into the same folder loads those
files instead of recomputing them (a resume), and refuses files computed for other settings.

Local minima are clustered greedily in order of value: a result joins the first cluster whose
best member has the same value within ``value_rtol`` (relative) *and* the same loop within
``shape_tol`` (:func:`loop_distance`: RMS distance in radians, minimised over a cyclic time
shift). The reversed loop is a different stroke (it swims the other way) and a different
cluster, and so are images under a symmetry of the model: for the flapper, whose connection
is even (``A(-theta) = A(theta)``), the point reflection ``theta -> -theta`` of a minimum is a
minimum of the same value, so one optimal loop typically appears four times (itself, reversed,
reflected, reflected and reversed; ``D`` of either sign).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from geoflap.dynamics.displacement import MIN_SAMPLES, net_displacement
from geoflap.io import atomic_write
from geoflap.model.registry import get_model
from geoflap.optimize.options import Options
from geoflap.optimize.scp import OptimizeResult, Problem, Status, optimize_stroke
from geoflap.parallel import dask_client, dask_distributed
from geoflap.stroke.stroke import Stroke
from geoflap.validate import check_int

__all__ = [
    "Minimum",
    "ScanResult",
    "StartResult",
    "cluster",
    "initial_strokes",
    "loop_distance",
    "minima_record",
    "run_start",
    "scan",
]

#: Format tag of the per-start files (``out/starts/NNNN.json``).
START_FORMAT = "geoflap-start-1"
# radii of the initial ellipses, as fractions of sqrt(polygon area) (diamond: 0.22-1.55 rad)
_RADII = (0.05, 0.35)
# initial samples keep this fraction of sqrt(polygon area) from the edges (diamond: 0.089 rad)
_MARGIN = 0.02
_SHRINK = 0.85
_ATTEMPTS = 10_000


# ---------------------------------------------------------------------------- initial strokes
def _ellipse(problem: Problem, k: int, seed: int, nodes: int) -> Stroke:
    """Initial ellipse of start ``k`` (see the module docstring)."""
    poly = problem.polygon
    scale = math.sqrt(poly.area)
    margin = _MARGIN * scale
    lo, hi = poly.vertices.min(axis=0), poly.vertices.max(axis=0)
    direction = 1.0 if k % 2 == 0 else -1.0
    rng = np.random.default_rng([seed, k])
    for _ in range(_ATTEMPTS):
        centre = rng.uniform(lo, hi)
        radii = rng.uniform(*_RADII, size=2) * scale
        tilt = float(rng.uniform(0.0, math.pi))
        if float(poly.margin(centre)) <= 2.0 * margin:
            continue
        while radii.min() >= 0.5 * _RADII[0] * scale:
            stroke = Stroke.ellipse(centre, radii * [1.0, direction], tilt, n=nodes,
                                    period=problem.period)
            if float(poly.margin(stroke.samples).min()) >= margin:
                break
            radii = radii * _SHRINK
        else:
            continue
        D = float(net_displacement(problem.model, stroke.samples, problem.params))
        if abs(D) > 1e-9 * float(np.ptp(stroke.samples, axis=0).max()) ** 2:
            return stroke
    raise RuntimeError(f"no admissible initial ellipse with D != 0 found for start {k} in "
                       f"{_ATTEMPTS} attempts inside {poly!r}")


def initial_strokes(problem: Problem, count: int, seed: int = 0,
                    nodes: int = 48) -> list[Stroke]:
    """``count`` admissible initial ellipses of ``nodes`` samples, deterministic in ``seed``.

    Every sample lies inside ``problem.polygon`` at least ``0.02 sqrt(area)`` from its
    edges; start ``k`` is counter-clockwise for even ``k``, clockwise for odd ``k``, and does
    not depend on ``count`` (see the module docstring).
    """
    count = check_int(count, "count (the number of starts)", 1)
    seed = check_int(seed, "seed", 0)
    nodes = check_int(nodes, "nodes", MIN_SAMPLES)
    return [_ellipse(problem, k, seed, nodes) for k in range(count)]


# ---------------------------------------------------------------------------- worker
def _number(x: float) -> float | str:
    """A float for JSON: finite ones as they are, others as 'nan', 'inf', '-inf'."""
    x = float(x)
    return x if math.isfinite(x) else repr(x)


def _result_record(r: OptimizeResult) -> dict[str, Any]:
    return {
        "status": r.status.name, "message": r.message, "value": _number(r.value),
        "discrete_value": _number(r.discrete_value), "W": _number(r.W), "D": _number(r.D),
        "delta": _number(r.delta), "E": _number(r.E),
        "history": [_number(h) for h in r.history], "residual": _number(r.residual),
        "iterations": int(r.iterations), "qp_status": r.qp_status,
        "theta_star": None if r.theta_star is None else [float(t) for t in r.theta_star],
        "seconds": float(r.seconds), "period": float(r.stroke.period),
        "theta1": r.stroke.samples[:, 0].tolist(), "theta2": r.stroke.samples[:, 1].tolist(),
    }


def _result_from_record(d: dict[str, Any]) -> OptimizeResult:
    samples = np.stack([np.asarray(d["theta1"], float), np.asarray(d["theta2"], float)], -1)
    ts = d["theta_star"]
    return OptimizeResult(
        stroke=Stroke(samples, float(d["period"])), status=Status[d["status"]],
        value=float(d["value"]), discrete_value=float(d["discrete_value"]), W=float(d["W"]),
        D=float(d["D"]), delta=float(d["delta"]), E=float(d["E"]),
        history=tuple(float(h) for h in d["history"]), residual=float(d["residual"]),
        iterations=int(d["iterations"]), qp_status=str(d["qp_status"]),
        theta_star=None if ts is None else (float(ts[0]), float(ts[1])),
        seconds=float(d["seconds"]), message=str(d["message"]),
    )


def run_start(problem: Problem, samples: Any, nodes: int | None, max_iter: int) -> dict:
    """Optimise one start; the worker of :func:`scan` (local processes or Dask).

    ``samples`` (N, 2): the initial stroke (period ``problem.period``). Returns a plain,
    JSON-ready dict: the numbers and final samples of the :class:`OptimizeResult`, or
    ``{"error": "Type: message"}`` when the optimisation raised.
    """
    try:
        initial = Stroke(np.asarray(samples, dtype=float), problem.period)
        return _result_record(optimize_stroke(problem, initial, nodes=nodes,
                                              options=Options(max_iter=max_iter)))
    except Exception as exc:  # noqa: BLE001 (a failed start is recorded, not fatal)
        return {"error": f"{type(exc).__name__}: {exc}"}


def _die_with(parent: int) -> None:
    """Initializer of the local worker processes: end this worker when ``parent`` ends.

    However the parent ends (SIGTERM, SIGKILL, a crash), its workers must not linger (each
    holds about 120 MB). On Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` kills the worker when
    the process that forked it (the forkserver, itself ending with the parent) exits; on
    every platform a daemon thread checks twice a second that ``parent`` is still alive and
    ends the worker otherwise (or when the worker's own parent changed: it died).
    """
    import signal
    import sys
    import threading

    if sys.platform.startswith("linux"):
        import ctypes

        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):  # pragma: no cover (no prctl: the thread remains)
            pass

    forker = os.getppid()  # the forkserver (or the parent itself): a change means it died

    def watch() -> None:
        while True:
            try:
                os.kill(parent, 0)
            except (ProcessLookupError, PermissionError):  # gone (or its pid reused)
                os._exit(1)
            if os.getppid() != forker:
                os._exit(1)
            time.sleep(0.5)

    threading.Thread(target=watch, name="geoflap-parent-watch", daemon=True).start()


# ---------------------------------------------------------------------------- results
@dataclass(frozen=True)
class StartResult:
    """One start of a scan: its initial stroke and its outcome.

    ``result`` is ``None`` when the start failed, and ``error`` says why. ``loaded``: read
    from a saved per-start file (a resume) rather than computed by this scan.
    """

    index: int
    initial: Stroke
    result: OptimizeResult | None
    error: str | None = None
    loaded: bool = False

    @property
    def value(self) -> float:
        """The objective of the result (NaN for a failed start)."""
        return math.nan if self.result is None else float(self.result.value)


@dataclass(frozen=True)
class Minimum:
    """A cluster of results: its best member (``start``, ``result``) and all ``members``
    (start indices, ascending); ``rank`` 1 is the lowest value."""

    rank: int
    start: int
    result: OptimizeResult
    members: tuple[int, ...]

    @property
    def value(self) -> float:
        return float(self.result.value)

    @property
    def count(self) -> int:
        """Number of starts that ended in this minimum."""
        return len(self.members)


@dataclass(frozen=True)
class ScanResult:
    """Outcome of :func:`scan`: every start (by index), the ranked ``minima``, the ``best``
    result (``None`` when every start failed) and the wall time of the scan."""

    problem: Problem
    nodes: int
    seed: int
    max_iter: int
    results: tuple[StartResult, ...]
    minima: tuple[Minimum, ...]
    best: OptimizeResult | None
    seconds: float

    @property
    def computed(self) -> int:
        """Starts computed by this scan (not loaded from saved files)."""
        return sum(not r.loaded for r in self.results)

    @property
    def loaded(self) -> int:
        """Starts loaded from saved per-start files (a resume)."""
        return sum(r.loaded for r in self.results)

    @property
    def failed(self) -> tuple[StartResult, ...]:
        """Starts whose optimisation raised (``error`` says what)."""
        return tuple(r for r in self.results if r.result is None)


# ---------------------------------------------------------------------------- clustering
def _spectrum(samples: np.ndarray, n: int) -> np.ndarray:
    """Fourier coefficients (n//2 + 1, 2) of the interpolant resampled to ``n`` points."""
    from geoflap.geometry.fourier import resample

    x = samples if samples.shape[0] == n else resample(samples, n)
    return np.fft.rfft(x, axis=0) / n


def loop_distance(a: np.ndarray, b: np.ndarray) -> float:
    """RMS distance (rad) between two loops (N, 2), (M, 2), minimised over time shifts.

    ``min_s sqrt(mean_t |a(t) - b(t + s)|^2)`` over the cyclic shift ``s`` (a fraction of the
    period) of the trigonometric interpolants, by Parseval: a grid of ``max(16 n, 256)``
    shifts, then a bounded scalar minimisation around the best one.
    """
    from scipy.optimize import minimize_scalar

    a, b = np.asarray(a, float), np.asarray(b, float)
    n = max(a.shape[0], b.shape[0])
    A, B = _spectrum(a, n), _spectrum(b, n)
    w = np.full(A.shape[0], 2.0)
    w[0] = 1.0
    if n % 2 == 0:
        w[-1] = 0.5  # the Nyquist mode is a cosine: its mean square is half its amplitude^2
    c = w * np.sum(np.conj(A) * B, axis=1)  # cross(s) = Re sum_m c_m e^{2 pi i m s}
    norms = float(np.sum(w * np.sum(np.abs(A) ** 2, axis=1))
                  + np.sum(w * np.sum(np.abs(B) ** 2, axis=1)))
    m = np.arange(c.shape[0])
    p = max(16 * n, 256)
    grid = np.zeros(p, dtype=complex)
    grid[: c.shape[0]] = c
    cross = np.real(np.fft.ifft(grid)) * p  # cross(j / p)
    j = int(np.argmax(cross))

    def neg_cross(s: float) -> float:
        return -float(np.real(np.sum(c * np.exp(2j * np.pi * m * s))))

    fine = minimize_scalar(neg_cross, bounds=((j - 1) / p, (j + 1) / p), method="bounded",
                           options={"xatol": 1e-10})
    best = max(cross[j], -float(fine.fun))
    return math.sqrt(max(norms - 2.0 * best, 0.0))


_FINISHED = (Status.CONVERGED, Status.DEGENERATE)


def cluster(results: Sequence[StartResult], value_rtol: float = 1e-3,
            shape_tol: float = 0.05, finished_first: bool = False) -> tuple[Minimum, ...]:
    """Cluster finished results (finite value) into ranked local minima.

    In order of value (ties by start index) each result joins the first cluster whose best
    member has a value within ``value_rtol`` relative and a loop within ``shape_tol`` rad
    (:func:`loop_distance`), or starts a new one. With ``finished_first`` (the distance
    objective, where :func:`scan` sets it) finished runs (converged, or degenerate) rank
    before unfinished ones (iteration limit, collapsed trust region, solver failure),
    whatever their values: an unfinished distance run can have a lower effort only because
    it has not reached ``D0`` yet. For the ratio objectives every run's value is that of an
    admissible stroke, so the value alone ranks (the status is reported with it).
    """
    if not value_rtol >= 0 or not shape_tol >= 0:
        raise ValueError(f"value_rtol and shape_tol must be >= 0, got {value_rtol!r} and "
                         f"{shape_tol!r}")
    done = [r for r in results if r.result is not None and math.isfinite(r.value)]
    done.sort(key=lambda r: (finished_first and r.result.status not in _FINISHED, r.value,
                             r.index))
    groups: list[list[StartResult]] = []
    for r in done:
        for g in groups:
            head = g[0]
            if (abs(r.value - head.value) <= value_rtol * abs(head.value)
                    and loop_distance(head.result.stroke.samples,
                                      r.result.stroke.samples) <= shape_tol):
                g.append(r)
                break
        else:
            groups.append([r])
    return tuple(
        Minimum(rank=i + 1, start=g[0].index, result=g[0].result,
                members=tuple(sorted(x.index for x in g)))
        for i, g in enumerate(groups)
    )


# ---------------------------------------------------------------------------- saved starts
def _settings(problem: Problem, nodes: int, max_iter: int) -> dict[str, Any]:
    """What a per-start result depends on (besides its initial stroke), JSON-ready."""
    return {
        "model": get_model(problem.model).name, "params": dataclasses.asdict(problem.params),
        "objective": problem.objective, "cost": problem.cost, "period": problem.period,
        "speed": problem.speed, "distance": problem.distance,
        "polygon": problem.polygon.vertices.tolist(), "nodes": nodes, "max_iter": max_iter,
    }


def _start_path(out: Path, k: int) -> Path:
    return out / "starts" / f"{k:04d}.json"


def _save_start(path: Path, k: int, settings: dict, initial: Stroke, record: dict) -> None:
    data = {"format": START_FORMAT, "index": k, "settings": settings,
            "initial": {"period": initial.period, "theta1": initial.samples[:, 0].tolist(),
                        "theta2": initial.samples[:, 1].tolist()},
            **record}
    atomic_write(path, json.dumps(data) + "\n")


def _load_start(path: Path, k: int, settings: dict, initial: Stroke) -> StartResult:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"cannot read the saved start {str(path)!r} ({exc}); delete it to "
                         f"recompute that start") from None
    fix = (f"use another output folder or delete {str(path.parent)!r} to start the scan "
           f"afresh")
    if not isinstance(data, dict) or data.get("format") != START_FORMAT:
        raise ValueError(f"{str(path)!r} is not a geoflap start file (format "
                         f"{START_FORMAT!r}); {fix}")
    saved = json.loads(json.dumps(settings))  # the same JSON round trip as the saved copy
    for key, now in saved.items():
        if data["settings"].get(key) != now:
            raise ValueError(f"{str(path)!r} was computed for other settings ({key}: saved "
                             f"{data['settings'].get(key)!r}, now {now!r}); {fix}")
    init = np.stack([data["initial"]["theta1"], data["initial"]["theta2"]], axis=-1)
    if data["index"] != k or not np.array_equal(init, initial.samples):
        raise ValueError(f"{str(path)!r} started from another initial stroke (another seed?); "
                         f"{fix}")
    if "error" in data:
        return StartResult(k, initial, None, error=str(data["error"]), loaded=True)
    return StartResult(k, initial, _result_from_record(data), loaded=True)


# ---------------------------------------------------------------------------- execution
def _run_local(problem: Problem, todo: dict[int, Stroke], nodes: int, max_iter: int,
               workers: int) -> Iterator[tuple[int, dict, bool]]:
    """``(k, record, final)`` as starts finish; ``final`` False for failures of the pool
    itself (not saved: a rerun retries them)."""
    if workers == 1 or len(todo) == 1:
        for k, s in todo.items():
            yield k, run_start(problem, s.samples, nodes, max_iter), True
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
    pool = ProcessPoolExecutor(max_workers=min(workers, len(todo)),
                               mp_context=multiprocessing.get_context(method),
                               initializer=_die_with, initargs=(os.getpid(),))
    try:
        futures = {pool.submit(run_start, problem, s.samples, nodes, max_iter): k
                   for k, s in todo.items()}
        for f in as_completed(futures):
            try:
                yield futures[f], f.result(), True
            except Exception as exc:  # noqa: BLE001 (e.g. a worker process died)
                yield futures[f], {"error": f"{type(exc).__name__}: {exc}"}, False
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


_DASK_PURPOSE = "running a scan on a Dask cluster (scheduler=...)"


def _run_dask(problem: Problem, todo: dict[int, Stroke], nodes: int, max_iter: int,
              address: str) -> Iterator[tuple[int, dict, bool]]:
    distributed = dask_distributed(_DASK_PURPOSE)
    client = dask_client(address, _DASK_PURPOSE)
    try:
        futures = {client.submit(run_start, problem, s.samples, nodes, max_iter,
                                 pure=False): k for k, s in todo.items()}
        for f in distributed.as_completed(list(futures)):
            try:
                yield futures[f], f.result(), True
            except Exception as exc:  # noqa: BLE001 (e.g. geoflap missing on a worker)
                yield futures[f], {"error": f"{type(exc).__name__}: {exc}"}, False
    finally:
        client.close()


def _portable(problem: Problem) -> Problem:
    """The problem with its model as a name (shipped models) or as a model that pickles by its
    spec (:meth:`geoflap.model.registry.Model.portable`)."""
    if isinstance(problem.model, str):
        return problem
    return dataclasses.replace(problem, model=get_model(problem.model).portable())


def scan(
    problem: Problem,
    starts: int = 16,
    nodes: int = 48,
    seed: int = 0,
    workers: int | None = None,
    out: str | os.PathLike[str] | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    max_iter: int = 200,
    value_rtol: float = 1e-3,
    shape_tol: float = 0.05,
    initial: Sequence[Stroke] | None = None,
) -> ScanResult:
    """Optimise ``problem`` from ``starts`` initial ellipses and cluster the local minima.

    ``initial``: given strokes to start from instead of the random ellipses (e.g. the convex
    relaxation's seeds, :func:`geoflap.relax.seeding.seeds`); ``starts`` is then ignored.

    ``nodes``: time nodes of every stroke; ``seed``: the initial ellipses
    (:func:`initial_strokes`); ``workers``: local processes (default ``os.cpu_count()``; 1
    runs in this process); ``scheduler``: the address of a running Dask scheduler to run the
    starts on instead (``pip install 'geoflap[dask]'``; ``workers`` must then be ``None``);
    ``out``: a folder where every finished start is saved (``starts/NNNN.json``) and from which
    a rerun loads them (resume); ``progress``: a tqdm bar with the best value so far (on
    stderr); ``max_iter``: per optimisation; ``value_rtol``, ``shape_tol``: :func:`cluster`.
    A start whose optimisation raises is recorded with its error, not fatal.
    """
    t0 = time.perf_counter()
    problem = _portable(problem)
    starts = check_int(starts, "starts", 1)
    nodes = check_int(nodes, "nodes", MIN_SAMPLES)
    max_iter = check_int(max_iter, "max_iter", 1)
    if scheduler is not None:
        if workers is not None:
            raise ValueError(f"workers={workers!r} sets the local process pool; with "
                             f"scheduler={scheduler!r} the Dask cluster's workers run the "
                             f"scan: drop one of them")
        if not isinstance(scheduler, str) or not scheduler.strip():
            raise ValueError(f"scheduler must be a Dask scheduler address such as "
                             f"'tcp://127.0.0.1:8786', got {scheduler!r}")
        dask_distributed(_DASK_PURPOSE)  # fail before any work when Dask is missing
    else:
        workers = (os.cpu_count() or 1) if workers is None else check_int(workers, "workers", 1)
    settings = _settings(problem, nodes, max_iter)
    if initial is None:
        initial = initial_strokes(problem, starts, seed, nodes)
    else:
        if len(initial) == 0:
            raise ValueError("initial must hold at least one stroke, got none")
        initial = [s if s.n == nodes else s.resampled(nodes) for s in initial]
        starts = len(initial)
        # given starts: a saved folder is reused only for the very same initial strokes
        digest = hashlib.sha256(b"".join(np.ascontiguousarray(s.samples).tobytes()
                                         for s in initial)).hexdigest()
        settings["initial_sha256"] = digest
    folder = None if out is None else Path(out)
    done: dict[int, StartResult] = {}
    if folder is not None:
        (folder / "starts").mkdir(parents=True, exist_ok=True)
        for k, s in enumerate(initial):
            path = _start_path(folder, k)
            if path.exists():
                done[k] = _load_start(path, k, settings, s)
    todo = {k: s for k, s in enumerate(initial) if k not in done}

    from tqdm.auto import tqdm

    bar = tqdm(total=starts, initial=len(done), desc="multistart", unit="start",
               disable=not progress, dynamic_ncols=True)
    best = min((r.value for r in done.values() if math.isfinite(r.value)), default=math.inf)
    if math.isfinite(best):
        bar.set_postfix_str(f"best {best:.6g}")
    try:
        if todo:
            runs = (_run_dask(problem, todo, nodes, max_iter, scheduler) if scheduler
                    else _run_local(problem, todo, nodes, max_iter, workers))
            for k, record, final in runs:
                if folder is not None and final:
                    _save_start(_start_path(folder, k), k, settings, initial[k], record)
                if "error" in record:
                    done[k] = StartResult(k, initial[k], None, error=record["error"])
                else:
                    done[k] = StartResult(k, initial[k], _result_from_record(record))
                    if math.isfinite(done[k].value) and done[k].value < best:
                        best = done[k].value
                        bar.set_postfix_str(f"best {best:.6g}")
                bar.update(1)
    finally:
        bar.close()
    results = tuple(done[k] for k in range(starts))
    minima = cluster(results, value_rtol, shape_tol,
                     finished_first=problem.objective == "distance")
    return ScanResult(problem=problem, nodes=nodes, seed=seed, max_iter=max_iter,
                      results=results, minima=minima,
                      best=minima[0].result if minima else None,
                      seconds=time.perf_counter() - t0)


# ---------------------------------------------------------------------------- records
def minima_record(result: ScanResult) -> dict[str, Any]:
    """The ranked minima of a scan as a JSON-ready dict (numbers and samples of each)."""
    p = result.problem
    return {
        "settings": _settings(p, result.nodes, result.max_iter),
        "seed": result.seed,
        "starts": len(result.results),
        "failed": [{"start": r.index, "error": r.error} for r in result.failed],
        "minima": [
            {"rank": m.rank, "start": m.start, "count": m.count, "members": list(m.members),
             **{k: v for k, v in _result_record(m.result).items() if k != "history"}}
            for m in result.minima
        ],
    }

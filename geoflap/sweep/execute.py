"""Running a sweep: work units, local processes or a Dask cluster, a unit file per finished unit.

A **unit** is one design and one objective (and cost): the smallest piece of work that has a
meaning of its own, so units balance across workers and a lost worker loses one. Units are
numbered ``d{design:05d}-{objective}-{cost}``; Ross's flapper (``LinkParams()``) is added as
the reference design ``ross`` when the spec's designs do not contain it.

Output folder ``DIR``:

* ``spec.json``: the validated spec (a rerun into ``DIR`` must have the same one);
* ``units/KEY.json``: every finished unit, written atomically (:func:`geoflap.io.atomic_write`)
  the moment it finishes, with its rows; its stroke first, as ``strokes/KEY.json``
  (:meth:`geoflap.stroke.stroke.Stroke.save`). A rerun loads the unit files and computes only
  the rest (a resume): an interrupted sweep redoes nothing;
* ``results.csv``, ``results.parquet``: the tidy table (:mod:`geoflap.sweep.table`).

A unit whose computation raised is saved as failed rows with the error text (a rerun keeps
it: delete its unit file to retry). A unit lost by the executor itself (a worker process that
died, a Dask ``KilledWorker``) is not saved, so a rerun computes it again.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from geoflap.io import atomic_write
from geoflap.parallel import dask_client, dask_distributed
from geoflap.sweep import evaluate_design as adapter
from geoflap.sweep.spec import SweepSpec

__all__ = ["SweepRun", "best_row", "plan", "primary_objective", "run_sweep"]

UNIT_FORMAT = "geoflap-sweep-unit-1"
#: Ross's flapper (``geoflap.model.params.PAPER``) as a design over every parameter.
ROSS = {"a": 1.0, "b_over_a": 0.1, "c": 0.0, "rho_s": 1.0, "rho_f": 1.0}


@dataclass(frozen=True)
class SweepRun:
    """Outcome of :func:`run_sweep`: unit counts, the table's rows and the wall time."""

    out: Path
    units: int
    computed: int
    loaded: int
    failed: int
    lost: tuple[str, ...]
    rows: tuple[dict[str, Any], ...]
    seconds: float


def _design_id(i: int) -> str:
    return f"{i:05d}"


def reference_design(spec: SweepSpec) -> dict[str, float] | None:
    """Ross's design in the spec's swept parameters, or ``None`` if a design already is it
    (or the spec's fixed parameters differ from Ross's)."""
    if any(ROSS[k] != v for k, v in spec.fixed.items()):
        return None
    ref = {name: ROSS[name] for name in spec.parameters}
    if any(all(abs(d[k] - ref[k]) <= 1e-12 for k in ref) for d in spec.designs):
        return None
    return ref


def designs_with_ids(spec: SweepSpec) -> list[tuple[str, dict[str, float]]]:
    """``(id, design)`` of every design and, last, the reference design ``ross``."""
    out = [(_design_id(i), d) for i, d in enumerate(spec.designs)]
    ref = reference_design(spec)
    if ref is not None:
        out.append(("ross", ref))
    return out


def plan(spec: SweepSpec) -> list[dict[str, Any]]:
    """Every unit of the sweep, in table order (designs, then objectives, then costs)."""
    settings = spec.settings()
    units = []
    for did, d in designs_with_ids(spec):
        for objective in spec.objectives:
            costs = ("energy",) if objective == "bound" else spec.costs
            for cost in costs:
                units.append({"key": f"d{did}-{objective}-{cost}", "design_id": did,
                              "design": d, "objective": objective, "cost": cost,
                              "model": spec.model, "fixed": spec.fixed, "settings": settings})
    return units


def primary_objective(objectives: tuple[str, ...], admissible: str) -> str:
    """The row that ranks designs: the first optimised objective (``speed``, ``distance``),
    else the first objective (``smallstroke_free`` for a collision-free sweep)."""
    for o in objectives:
        if o in ("speed", "distance"):
            return o
    return adapter.rows_of_objective(objectives[0], admissible)[-1]


def best_row(rows, objective: str, cost: str, admissible: str) -> dict[str, Any] | None:
    """The finished row of least value of ``objective`` and ``cost``; for the optimised
    objectives of a collision-free sweep, among the strokes that do not collide."""
    strict = admissible == "collision-free" and objective in ("speed", "distance")
    ok = [r for r in rows if r["objective"] == objective and r["cost"] == cost
          and r["status"] != "failed" and r["value"] is not None and math.isfinite(r["value"])
          and not (strict and r.get("collision_free") is False)]
    return min(ok, key=lambda r: r["value"], default=None)


# ---------------------------------------------------------------------------- unit files
def _unit_path(out: Path, key: str) -> Path:
    return out / "units" / f"{key}.json"


def _check_folder(out: Path, spec: SweepSpec) -> None:
    record = spec.record()
    path = out / "spec.json"
    if path.exists():
        try:
            saved = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"cannot read {str(path)!r} ({exc}); use another --out "
                             f"folder") from None
        if saved != record:
            diff = sorted(k for k in record if saved.get(k) != record[k])
            raise ValueError(f"{str(out)!r} holds a sweep of another spec (differs in: "
                             f"{', '.join(diff)}); use another --out folder, or delete it to "
                             f"start afresh")
    else:
        atomic_write(path, json.dumps(record, indent=1) + "\n")


def _load_unit(out: Path, unit: dict[str, Any]) -> dict[str, Any] | None:
    path = _unit_path(out, unit["key"])
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"cannot read the unit file {str(path)!r} ({exc}); delete it to "
                         f"recompute that unit") from None
    if data.get("format") != UNIT_FORMAT or data.get("design") != unit["design"] \
            or data.get("settings") != json.loads(json.dumps(unit["settings"])):
        raise ValueError(f"{str(path)!r} was computed for another design or settings; use "
                         f"another --out folder")
    return data


def _save_unit(out: Path, unit: dict[str, Any], record: dict[str, Any]) -> dict[str, Any]:
    """Write the unit's strokes, then the unit file (so a unit file implies its strokes)."""
    rows = []
    for row in record["rows"]:
        row = dict(row)
        stroke = row.pop("stroke", None)
        row["stroke_file"] = ""
        if stroke is not None:
            rel = f"strokes/{unit['key']}.json"
            adapter.save_stroke(stroke, out / rel)
            row["stroke_file"] = rel
        rows.append(row)
    data = {"format": UNIT_FORMAT, "key": unit["key"], "design_id": unit["design_id"],
            "design": unit["design"], "objective": unit["objective"], "cost": unit["cost"],
            "settings": unit["settings"], "rows": rows}
    atomic_write(_unit_path(out, unit["key"]), json.dumps(data) + "\n")
    return data


# ---------------------------------------------------------------------------- executors
def _run_local(units: list[dict], workers: int) -> Iterator[tuple[dict, dict | None, str]]:
    """``(unit, record, error)`` as units finish; ``record`` ``None`` when the pool lost it."""
    if workers == 1 or len(units) == 1:
        for u in units:
            yield u, adapter.evaluate_unit(u), ""
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
    # a worker process that dies breaks the whole pool: the units still pending then run
    # again in a fresh pool (once), so that the crash costs the crashing unit, not the rest
    pending = list(units)
    for attempt in range(2):
        pool = ProcessPoolExecutor(max_workers=min(workers, len(pending)),
                                   mp_context=multiprocessing.get_context(method))
        broken: list[tuple[dict, str]] = []
        try:
            futures = {pool.submit(adapter.evaluate_unit, u): u for u in pending}
            for f in as_completed(futures):
                try:
                    yield futures[f], f.result(), ""
                except BrokenProcessPool as exc:
                    broken.append((futures[f], f"{type(exc).__name__}: {exc}"))
                except Exception as exc:  # noqa: BLE001 (e.g. a result that cannot unpickle)
                    yield futures[f], None, f"{type(exc).__name__}: {exc}"
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        if not broken:
            return
        if attempt == 1:
            for u, error in broken:
                yield u, None, error
            return
        pending = [u for u, _ in broken]


def _run_dask(units: list[dict], address: str) -> Iterator[tuple[dict, dict | None, str]]:
    distributed = dask_distributed("a sweep on a Dask cluster (--scheduler)")
    client = dask_client(address, "a sweep on a Dask cluster (--scheduler)")
    try:
        futures = {client.submit(adapter.evaluate_unit, u, key=f"geoflap-sweep-{u['key']}-"
                                 f"{os.getpid()}-{time.time_ns()}", pure=False): u
                   for u in units}
        for f in distributed.as_completed(list(futures)):
            try:
                yield futures[f], f.result(), ""
            except Exception as exc:  # noqa: BLE001 (KilledWorker, geoflap missing, ...)
                yield futures[f], None, f"{type(exc).__name__}: {exc}"
    finally:
        client.close()


def _label(row: dict, parameters: tuple[str, ...]) -> str:
    return ", ".join(f"{p}={row[p]:.4g}" for p in parameters)


def run_sweep(spec: SweepSpec, out: str | os.PathLike[str], workers: int | None = None,
              scheduler: str | None = None, progress: bool = True) -> SweepRun:
    """Run every unit of ``spec`` not yet saved in ``out`` and write the table.

    ``workers``: local processes (default ``os.cpu_count()``; 1 runs in this process);
    ``scheduler``: a running Dask scheduler's address instead (``workers`` must then be
    ``None``); ``progress``: a tqdm bar on stderr with the best design so far.
    """
    from geoflap.sweep.table import collect_rows, write_table

    t0 = time.perf_counter()
    if scheduler is not None and workers is not None:
        raise ValueError("workers sets the local process pool; with a scheduler the Dask "
                         "cluster's workers run the sweep: drop one of them")
    if workers is None:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    folder = Path(out)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"the output {str(folder)!r} is a file, not a folder")
    for sub in ("units", "strokes"):
        (folder / sub).mkdir(parents=True, exist_ok=True)
    _check_folder(folder, spec)
    units = plan(spec)
    done: dict[str, dict] = {}
    for u in units:
        saved = _load_unit(folder, u)
        if saved is not None:
            done[u["key"]] = saved
    todo = [u for u in units if u["key"] not in done]
    loaded = len(done)
    primary, cost = primary_objective(spec.objectives, spec.admissible), spec.costs[0]
    if primary == "bound":
        cost = "energy"

    from tqdm.auto import tqdm

    bar = tqdm(total=len(units), initial=loaded, desc="sweep", unit="unit",
               disable=not progress, dynamic_ncols=True)

    best: dict[str, Any] | None = None

    by_key = {u["key"]: u for u in units}

    def show_best(keys) -> None:
        nonlocal best
        rows = collect_rows(spec, [by_key[k] for k in keys], done)
        b = best_row(rows + ([best] if best else []), primary, cost, spec.admissible)
        if b is not None and b is not best:
            best = b
            bar.set_postfix_str(f"best {primary} {b['value']:.6g} at "
                                f"{_label(b, spec.parameters)}")

    show_best(set(done))
    lost: list[str] = []
    try:
        if todo:
            runs = _run_dask(todo, scheduler) if scheduler else _run_local(todo, workers)
            for unit, record, error in runs:
                if record is None:
                    lost.append(f"{unit['key']}: {error}")
                else:
                    done[unit["key"]] = _save_unit(folder, unit, record)
                    show_best({unit["key"]})
                bar.update(1)
    finally:
        bar.close()
    rows = collect_rows(spec, units, done)
    write_table(folder, spec, rows)
    failed = sum(1 for u in done.values() if any(r["status"] == "failed" for r in u["rows"]))
    return SweepRun(folder, len(units), len(done) - loaded, loaded, failed, tuple(lost),
                    tuple(rows), time.perf_counter() - t0)

"""The tidy results table: one row per design and objective (and cost).

Columns: ``design`` (``00000``, ``00001``, ..., ``ross`` for the added reference), one column
per swept parameter (named as in the spec), ``objective``, ``cost``, ``value`` (empty when
failed), ``status`` (``ok``, the optimiser's status such as ``converged``, or ``failed``),
``error`` (the error text of a failed row), ``collision_free`` (the row's stroke, or the
small-stroke infimum's location, is free of link collisions), ``stroke_file`` (relative to
the folder; empty for the small-stroke rows, whose strokes vanish), ``seconds`` (compute
time of the row).

Written as ``results.csv`` (floats with full precision) and ``results.parquet`` (pyarrow,
``pip install 'geoflap[sweep]'``), both atomically.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

from geoflap.io import atomic_write
from geoflap.sweep.spec import SweepSpec

__all__ = ["COLUMNS", "collect_rows", "read_table", "write_table"]

#: Columns after the parameter columns.
COLUMNS = ("objective", "cost", "value", "status", "error", "collision_free", "stroke_file",
           "seconds")


def collect_rows(spec: SweepSpec, units: list[dict[str, Any]],
                 done: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """The table's rows of the finished units among ``units``, in plan order."""
    rows = []
    for u in units:
        data = done.get(u["key"])
        if data is None:
            continue
        for r in data["rows"]:
            value = r.get("value")
            rows.append({
                "design": u["design_id"], **{p: float(u["design"][p]) for p in spec.parameters},
                "objective": r["objective"], "cost": u["cost"],
                "value": None if value is None else float(value), "status": r["status"],
                "error": r.get("error", ""), "collision_free": r.get("collision_free"),
                "stroke_file": r.get("stroke_file", ""), "seconds": float(r["seconds"]),
            })
    return rows


def _csv_cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_table(out: Path, spec: SweepSpec, rows: list[dict[str, Any]]) -> list[Path]:
    """Write ``results.csv`` and (with pyarrow) ``results.parquet``; the files written."""
    names = ["design", *spec.parameters, *COLUMNS]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    for r in rows:
        w.writerow([_csv_cell(r[n]) for n in names])
    atomic_write(out / "results.csv", buf.getvalue())
    written = [out / "results.csv"]
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return written
    types = {"design": pa.string(), "objective": pa.string(), "cost": pa.string(),
             "status": pa.string(), "error": pa.string(), "stroke_file": pa.string(),
             "collision_free": pa.bool_(), "value": pa.float64(), "seconds": pa.float64()}
    table = pa.table({n: pa.array([r[n] for r in rows], type=types.get(n, pa.float64()))
                      for n in names})
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    atomic_write(out / "results.parquet", sink.getvalue().to_pybytes())
    written.append(out / "results.parquet")
    return written


def read_table(path: str | Path) -> list[dict[str, Any]]:
    """The rows of a ``results.csv`` (numbers as floats, empty cells as ``None``)."""
    p = Path(path)
    text_columns = {"design", "objective", "cost", "status", "error", "stroke_file"}
    rows = []
    with p.open(encoding="utf-8", newline="") as f:
        for raw in csv.DictReader(f):
            row: dict[str, Any] = {}
            for k, v in raw.items():
                if k in text_columns:
                    row[k] = v
                elif k == "collision_free":
                    row[k] = None if v == "" else v == "true"
                else:
                    row[k] = None if v == "" else float(v)
            if row.get("value") is not None and not math.isfinite(row["value"]):
                row["value"] = None
            rows.append(row)
    return rows

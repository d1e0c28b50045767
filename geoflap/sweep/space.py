"""The design space of a sweep: grid axes and sampled ranges of model parameters.

A parameter is swept either along a **grid axis** (a TOML list: every value is used, and the
grid is the Cartesian product of all axes) or over a **sampled range** (a TOML table ``{min,
max, count}``, optionally ``scale = "log"``): all sampled ranges together form one scrambled
Halton sample (:class:`scipy.stats.qmc.Halton`, a low-discrepancy sequence) of ``count``
points in their joint box, deterministic in the seed. Every sampled range of one spec must
have the same ``count`` (it is the sample's size). The designs are the grid's points times the
sample's points, numbered in that order (grid axes vary slowest, in the spec's order).

A design is a mapping ``name -> value`` of the swept parameters; the fixed ones (the spec's
``[fixed]`` table and the model's defaults) are added by the adapter
(:mod:`geoflap.sweep.evaluate_design`).
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

__all__ = ["GridAxis", "SampledRange", "designs", "parse_axis"]


@dataclass(frozen=True)
class GridAxis:
    """A grid axis: the parameter ``name`` takes every one of ``values`` (in this order)."""

    name: str
    values: tuple[float, ...]

    def __post_init__(self) -> None:
        if not self.values:
            raise ValueError(f"parameters.{self.name}: an empty list sweeps nothing; give at "
                             f"least one value, e.g. {self.name} = [0.1]")
        for v in self.values:
            _finite(v, f"parameters.{self.name}")
        if len(set(self.values)) != len(self.values):
            raise ValueError(f"parameters.{self.name}: the list {list(self.values)} repeats a "
                             f"value (every design would be computed twice)")


@dataclass(frozen=True)
class SampledRange:
    """A sampled range ``min <= name <= max`` (``scale`` ``"linear"`` or ``"log"``)."""

    name: str
    min: float
    max: float
    count: int
    scale: str = "linear"

    def __post_init__(self) -> None:
        where = f"parameters.{self.name}"
        _finite(self.min, f"{where}.min")
        _finite(self.max, f"{where}.max")
        if not self.min < self.max:
            raise ValueError(f"{where}: the range min = {self.min} .. max = {self.max} is empty; "
                             f"give min < max (or a list for fixed values)")
        if isinstance(self.count, bool) or not isinstance(self.count, numbers.Integral) \
                or self.count < 1:
            raise ValueError(f"{where}.count must be an integer >= 1 (the number of sampled "
                             f"designs), got {self.count!r}")
        if self.scale not in ("linear", "log"):
            raise ValueError(f"{where}.scale must be 'linear' or 'log', got {self.scale!r}")
        if self.scale == "log" and self.min <= 0:
            raise ValueError(f"{where}: scale = 'log' needs min > 0, got min = {self.min}")

    def place(self, u: np.ndarray) -> np.ndarray:
        """Map unit-interval samples ``u`` onto the range."""
        if self.scale == "log":
            lo, hi = math.log(self.min), math.log(self.max)
            return np.exp(lo + u * (hi - lo))
        return self.min + u * (self.max - self.min)


def _finite(value: object, where: str) -> None:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not math.isfinite(value):
        raise ValueError(f"{where} must be a finite number, got {value!r}")


def parse_axis(name: str, entry: object) -> GridAxis | SampledRange:
    """One entry of the spec's ``[parameters]`` table: a list or ``{min, max, count}``."""
    if isinstance(entry, list | tuple):
        return GridAxis(name, tuple(float(v) if isinstance(v, numbers.Real)
                                    and not isinstance(v, bool) else v for v in entry))
    if isinstance(entry, Mapping):
        unknown = set(entry) - {"min", "max", "count", "scale"}
        if unknown:
            raise ValueError(f"parameters.{name}: unknown key(s) {sorted(unknown)}; a sampled "
                             f"range takes min, max, count and optionally scale")
        missing = {"min", "max", "count"} - set(entry)
        if missing:
            raise ValueError(f"parameters.{name}: a sampled range needs min, max and count; "
                             f"{', '.join(sorted(missing))} missing")
        return SampledRange(name, entry["min"], entry["max"], entry["count"],
                            entry.get("scale", "linear"))
    if isinstance(entry, numbers.Real) and not isinstance(entry, bool):
        raise ValueError(f"parameters.{name} = {entry!r} is a single number; a fixed value "
                         f"goes in the [fixed] table, a swept one is a list [{entry!r}, ...] "
                         f"or a range {{min, max, count}}")
    raise ValueError(f"parameters.{name} must be a list of values or a table {{min, max, "
                     f"count}}, got {entry!r}")


def designs(axes: tuple[GridAxis | SampledRange, ...], seed: int) -> list[dict[str, float]]:
    """Every design of the space, in order: the grid's points times the Halton sample's."""
    grid = [a for a in axes if isinstance(a, GridAxis)]
    ranges = [a for a in axes if isinstance(a, SampledRange)]
    counts = {a.count for a in ranges}
    if len(counts) > 1:
        detail = ", ".join(f"{a.name}: {a.count}" for a in ranges)
        raise ValueError(f"every sampled range forms one joint sample, so they need the same "
                         f"count; got {detail}")
    sample: list[dict[str, float]] = [{}]
    if ranges:
        from scipy.stats import qmc

        n = counts.pop()
        u = qmc.Halton(d=len(ranges), scramble=True, seed=seed).random(n)
        cols = [r.place(u[:, j]) for j, r in enumerate(ranges)]
        sample = [{r.name: float(cols[j][i]) for j, r in enumerate(ranges)} for i in range(n)]
    out = []
    for point in itertools.product(*(a.values for a in grid)):
        base = {a.name: float(v) for a, v in zip(grid, point, strict=True)}
        out.extend(base | s for s in sample)
    return out

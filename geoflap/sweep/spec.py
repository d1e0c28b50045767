"""The sweep specification (a TOML file), validated in full before any work starts.

.. code-block:: toml

    model = "flapper4"                      # a registry name (user model files: not yet)
    objectives = ["smallstroke", "speed"]   # smallstroke, speed, distance, bound
    costs = ["torque"]                      # torque (effort W) and/or energy (E)
    admissible = "collision-free"           # or "polygon": the polygon as it is
    polygon = "diamond"                     # geoflap's polygon syntax (diamond, thin, box:...)
    seed = 0                                # the Halton sample and the multistart starts

    [parameters]                            # lists: grid axes; {min, max, count}: sampled
    b_over_a = [0.05, 0.1, 0.2]
    c = {min = 0.0, max = 0.5, count = 8}

    [fixed]                                 # parameters held at other than Ross's values
    rho_s = 1.0

    [optimize]                              # speed and distance objectives
    starts = 4
    nodes = 48
    max_iter = 200
    distance_max_iter = 300
    speed = 1.0                             # U of the speed objective
    period = 1.0                            # T of the distance and small-stroke objectives
    distance = 0.1                          # D0 of the distance objective

    [smallstroke]
    grid = 201

    [bound]
    grid = 25

Every entry is checked, and every design built, when the spec is loaded: an unknown key or
parameter, an empty range, a design the model cannot take (``b >= a``, a negative density)
is an error naming the entry, before the first unit runs.
"""

from __future__ import annotations

import json
import math
import numbers
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from geoflap.sweep import evaluate_design as adapter
from geoflap.sweep.space import GridAxis, SampledRange, designs, parse_axis

__all__ = ["SweepSpec", "load_spec", "parse_spec"]

_TOP = {"model", "objectives", "costs", "admissible", "polygon", "seed", "strokes",
        "parameters", "fixed", "optimize", "smallstroke", "bound"}
_ADMISSIBLE = ("polygon", "collision-free")
_COSTS = ("torque", "energy")
_OPTIMIZE = {"starts": 4, "nodes": 48, "max_iter": 200, "distance_max_iter": 300,
             "speed": 1.0, "period": 1.0, "distance": 0.1}
_INTEGER = {"starts": 1, "nodes": 8, "max_iter": 1, "distance_max_iter": 1}


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: the design space, the objectives and their settings.

    ``axes``: the swept parameters in the spec's order; ``fixed``: parameters held fixed;
    ``designs``: every design (``name -> value`` of the swept parameters), in order.
    """

    model: str
    objectives: tuple[str, ...]
    costs: tuple[str, ...]
    admissible: str
    polygon: str
    seed: int
    axes: tuple[GridAxis | SampledRange, ...]
    fixed: dict[str, float] = field(default_factory=dict)
    optimize: dict[str, float] = field(default_factory=dict)
    grid: int = 201
    bound_grid: int = 25
    designs: tuple[dict[str, float], ...] = ()

    @property
    def parameters(self) -> tuple[str, ...]:
        """Names of the swept parameters (the table's parameter columns)."""
        return tuple(a.name for a in self.axes)

    @property
    def rows(self) -> tuple[str, ...]:
        """The table's ``objective`` values, in order."""
        out: list[str] = []
        for o in self.objectives:
            out += adapter.rows_of_objective(o, self.admissible)
        return tuple(out)

    def settings(self) -> dict[str, Any]:
        """What every unit's result depends on besides its design (JSON-ready)."""
        return {"polygon": self.polygon, "admissible": self.admissible, "seed": self.seed,
                "grid": self.grid, "bound_grid": self.bound_grid, **self.optimize}

    def record(self) -> dict[str, Any]:
        """The spec as a canonical JSON-ready dict (saved as ``DIR/spec.json``)."""
        axes = [{"name": a.name, "values": list(a.values)} if isinstance(a, GridAxis)
                else {"name": a.name, "min": a.min, "max": a.max, "count": a.count,
                      "scale": a.scale} for a in self.axes]
        return json.loads(json.dumps({
            "format": "geoflap-sweep-1", "model": self.model,
            "objectives": list(self.objectives), "costs": list(self.costs),
            "axes": axes, "fixed": self.fixed, "settings": self.settings(),
            "designs": list(self.designs)}))

    def with_seed(self, seed: int) -> SweepSpec:
        """The same spec with another seed (its sampled designs redrawn)."""
        return _build(replace(self, seed=_int(seed, "seed", 0)))


def _int(value: object, where: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise ValueError(f"{where} must be an integer >= {low}, got {value!r}")
    return int(value)


def _names(value: object, where: str, allowed: tuple[str, ...]) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value:
        raise ValueError(f"{where} must be a non-empty list drawn from {list(allowed)}, got "
                         f"{value!r}")
    for v in value:
        if v not in allowed:
            raise ValueError(f"{where}: unknown entry {v!r}; choose from {list(allowed)}")
    if len(set(value)) != len(value):
        raise ValueError(f"{where} lists an entry twice: {value}")
    return tuple(value)


def _table(data: Mapping[str, Any], key: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, Mapping):
        raise ValueError(f"[{key}] must be a table, got {value!r}")
    return dict(value)


def parse_spec(data: Mapping[str, Any]) -> SweepSpec:
    """Validate a parsed spec (a dict, as ``tomllib`` reads it) and build its designs."""
    unknown = set(data) - _TOP
    if unknown:
        raise ValueError(f"unknown key(s) {sorted(unknown)} in the spec; allowed: "
                         f"{sorted(_TOP)}")
    model = data.get("model", "flapper4")
    if not isinstance(model, str):
        raise ValueError(f"model must be a model name, got {model!r}")
    model = adapter.resolve_model(model)
    strokes = data.get("strokes", "free")
    if strokes != "free":
        raise ValueError(f"strokes = {strokes!r}: only 'free' strokes (both shape angles "
                         f"independent) can be optimised now; symmetric-stroke constraints are "
                         f"not in the optimiser yet")
    objectives = _names(data.get("objectives", ["smallstroke", "speed"]), "objectives",
                        adapter.OBJECTIVES)
    costs = _names(data.get("costs", ["torque"]), "costs", _COSTS)
    if objectives == ("bound",) and "energy" not in costs:
        raise ValueError("objectives = ['bound'] needs 'energy' in costs: the certified bound "
                         "is on the energy per distance")
    admissible = data.get("admissible", "polygon")
    if admissible not in _ADMISSIBLE:
        raise ValueError(f"admissible = {admissible!r}; choose from {list(_ADMISSIBLE)}")
    polygon = data.get("polygon", "diamond")
    if not isinstance(polygon, str):
        raise ValueError(f"polygon must be a polygon text such as 'diamond', got {polygon!r}")
    try:
        adapter.check_polygon(polygon, admissible)
    except ValueError as exc:
        raise ValueError(f"polygon = {polygon!r}: {exc}") from None
    seed = _int(data.get("seed", 0), "seed", 0)

    params = _table(data, "parameters")
    if not params:
        raise ValueError("[parameters] is empty: name at least one parameter to sweep, e.g. "
                         "b_over_a = [0.05, 0.1, 0.2]")
    for name in params:
        adapter.check_parameter(name, "parameters")
    axes = tuple(parse_axis(name, entry) for name, entry in params.items())
    fixed = _table(data, "fixed")
    for name, value in fixed.items():
        adapter.check_parameter(name, "fixed")
        if name in params:
            raise ValueError(f"fixed.{name}: {name} is also swept in [parameters]; keep one")
        if isinstance(value, bool) or not isinstance(value, numbers.Real) \
                or not math.isfinite(value):
            raise ValueError(f"fixed.{name} must be a finite number, got {value!r}")
    fixed = {k: float(v) for k, v in fixed.items()}

    opt = _table(data, "optimize")
    bad = set(opt) - set(_OPTIMIZE)
    if bad:
        raise ValueError(f"optimize: unknown key(s) {sorted(bad)}; allowed: {sorted(_OPTIMIZE)}")
    optimize = dict(_OPTIMIZE) | opt
    for k, low in _INTEGER.items():
        optimize[k] = _int(optimize[k], f"optimize.{k}", low)
    for k in ("speed", "period"):
        v = optimize[k]
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) \
                or v <= 0:
            raise ValueError(f"optimize.{k} must be a finite number > 0, got {v!r}")
        optimize[k] = float(v)
    d0 = optimize["distance"]
    if isinstance(d0, bool) or not isinstance(d0, numbers.Real) or not math.isfinite(d0) \
            or d0 == 0:
        raise ValueError(f"optimize.distance (D0 of the distance objective) must be a finite "
                         f"non-zero number, got {d0!r}")
    optimize["distance"] = float(d0)

    small = _table(data, "smallstroke")
    if set(small) - {"grid"}:
        raise ValueError(f"smallstroke: unknown key(s) {sorted(set(small) - {'grid'})}; "
                         f"allowed: ['grid']")
    grid = _int(small.get("grid", 201), "smallstroke.grid", 11)
    bnd = _table(data, "bound")
    if set(bnd) - {"grid"}:
        raise ValueError(f"bound: unknown key(s) {sorted(set(bnd) - {'grid'})}; allowed: "
                         f"['grid']")
    bound_grid = _int(bnd.get("grid", 25), "bound.grid", 9)
    spec = SweepSpec(model, objectives, costs, admissible, polygon, seed, axes, fixed, optimize,
                     grid, bound_grid)
    return _build(spec)


def _build(spec: SweepSpec) -> SweepSpec:
    """The spec with its designs, each checked by the model layer (naming the entry)."""
    points = designs(spec.axes, spec.seed)
    for i, d in enumerate(points):
        try:
            adapter.check_design({**spec.fixed, **d})
        except ValueError as exc:
            text = str(exc)
            culprit = next((n for n in (*d, *spec.fixed) if text.startswith(n)
                            or text.startswith(n.split("_")[0] + " ")), None)
            where = ("parameters." if culprit in d else "fixed.") + culprit if culprit \
                else "parameters"
            values = ", ".join(f"{k} = {v:.6g}" for k, v in d.items())
            raise ValueError(f"{where}: design {i} ({values}) is not a valid flapper: "
                             f"{text}") from None
    return replace(spec, designs=tuple(points))


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a TOML sweep spec."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ValueError(f"cannot read the spec {str(p)!r}: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{str(p)!r} is not valid TOML: {exc}") from None
    return parse_spec(data)

"""The one adapter between a sweep and geoflap: every call into the rest of the toolkit that a
sweep makes is in this module, so that a changed signature elsewhere is one fix here.

* :func:`resolve_model`, :func:`check_parameter`, :func:`link_params`: what the model layer can
  express now. Parameters are those of :class:`geoflap.model.params.LinkParams` (``a,
  b_over_a, c, rho_s, rho_f``), the same for every link; per-link names (``link2.b_over_a``),
  ``n_links`` and user model files are recognised and rejected with a message saying so,
  until the model layer has non-identical links (issue 14).
* :func:`admissible_polygon`: the polygon the optimiser works in. ``"collision-free"`` is,
  until the optimiser takes the exact collision constraint, a convex polygon *inside* the
  exact collision-free set (:func:`collision_free_polygon`).
* :func:`evaluate_unit`: the worker. A unit is a plain dict (a design and one objective);
  it returns a plain, JSON-ready record with one or more rows, or a failed row with the error.

Objectives (``value`` of a row, lower is better):

* ``smallstroke``: ``inf delta_0`` over the spec's polygon (:func:`geoflap.analysis.smallstroke.
  infimum`), the least cost per distance of vanishing strokes at period ``T``;
* ``smallstroke_free``: the same over the grid points of the map that are collision-free
  (:func:`geoflap.admissible.collision_free`, as ``geoflap smallstroke --collision-free``);
* ``speed``: the multistart optimum (:func:`geoflap.optimize.multistart.scan`) of the effort
  per distance at mean speed ``U`` (``U^3 W_1/D^4``, energy: ``U E_1/D^2``);
* ``distance``: the least cost at period ``T`` with ``D = D0``;
* ``bound``: the certified lower bound ``U/Lambda^2`` on the energy per distance at speed
  ``U`` (:func:`geoflap.relax.bound.certified_bound`; energy cost only).
"""

from __future__ import annotations

import math
import re
import time
import traceback
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "OBJECTIVES",
    "PARAMETERS",
    "admissible_polygon",
    "check_design",
    "check_parameter",
    "check_polygon",
    "collision_free_polygon",
    "evaluate_unit",
    "link_params",
    "load_stroke",
    "loop_distance",
    "polygon_vertices",
    "save_stroke",
    "resolve_model",
    "rows_of_objective",
]

#: Swept or fixed parameters the model layer takes now (the same for every link).
PARAMETERS = ("a", "b_over_a", "c", "rho_s", "rho_f")
#: Objectives a spec may ask for.
OBJECTIVES = ("smallstroke", "speed", "distance", "bound")
_PER_LINK = re.compile(r"^(link\d+[._])?(a|b_over_a|c|rho_s|rho_f)([._\[]\d+\]?)?$")
_LATER = ("per-link parameters and the number of links need non-identical links in the model "
          "layer (issue 14), which geoflap.model.params.LinkParams cannot express yet")


def rows_of_objective(objective: str, admissible: str) -> tuple[str, ...]:
    """The table rows (``objective`` column) that one objective of the spec produces."""
    if objective == "smallstroke":
        return ("smallstroke", "smallstroke_free") if admissible == "collision-free" \
            else ("smallstroke",)
    return (objective,)


# ---------------------------------------------------------------------------- model layer
def resolve_model(model: str) -> str:
    """The registry name of ``model``; a clear error for unknown names and model files."""
    from geoflap.model.registry import MODELS, get_model

    try:
        return get_model(model).name
    except ValueError as exc:
        if model.endswith((".toml", ".py", ".json", ".yaml")) or "/" in model:
            raise ValueError(f"model = {model!r}: user model files are not read by "
                             f"geoflap.model.registry.get_model yet (issue 14); use one of "
                             f"{', '.join(repr(m) for m in MODELS)}") from None
        raise ValueError(f"model = {model!r}: {exc}") from None


def check_parameter(name: str, where: str) -> None:
    """Accept a parameter name the model layer can vary now; reject others, naming ``where``."""
    if name in PARAMETERS:
        return
    if name in ("n_links", "links", "number_of_links") or _PER_LINK.match(name):
        raise ValueError(f"{where}.{name}: {_LATER}; sweep {', '.join(PARAMETERS)} (the same "
                         f"for every link)")
    raise ValueError(f"{where}.{name}: unknown parameter; choose from {', '.join(PARAMETERS)}")


def link_params(values: Mapping[str, float]):
    """The :class:`geoflap.model.params.LinkParams` of a design (``ValueError`` if invalid)."""
    from geoflap.model.params import LinkParams

    return LinkParams(**{k: float(v) for k, v in values.items()})


def check_design(values: Mapping[str, float]) -> None:
    """``ValueError`` (the model layer's message) unless the model can take the design."""
    from geoflap.model.params import LinkParams

    LinkParams(**{k: float(v) for k, v in values.items()})


# ---------------------------------------------------------------------------- admissible sets
def _polygon(text: str):
    from geoflap.admissible.region import parse_polygon

    return parse_polygon(text)


def check_polygon(text: str, admissible: str = "polygon") -> None:
    """``ValueError`` unless ``text`` names a polygon (geoflap's ``--polygon`` syntax) that,
    for ``admissible = "collision-free"``, holds the straight shape ``theta = 0`` (the
    collision-free polygon is grown from it)."""
    poly = _polygon(text)
    if admissible == "collision-free" and not bool(poly.contains(np.zeros(2))):
        raise ValueError("admissible = 'collision-free' grows its polygon from the straight "
                         "shape theta = (0, 0), which lies outside this polygon; choose one "
                         "that contains it")


def collision_free_polygon(model: str, params, outer, rays: int = 72, check: int = 121,
                           max_rounds: int = 400):
    """A convex polygon inside ``outer`` whose shapes are all collision-free.

    Along ``rays`` rays from the origin (the straight chain, which must be collision-free)
    each ray runs to its first collision or to ``outer``'s edge; the convex hull of those
    points is shrunk, ray by ray, near every point of a ``check x check`` grid (and of its
    densely sampled edges) that collides, until none does. A conservative inner
    approximation: the optimiser then needs no collision constraint. Returns ``None`` when
    the origin itself collides.
    """
    from scipy.spatial import ConvexHull

    from geoflap.admissible.region import Polygon, collision_free

    if not bool(collision_free(model, params, np.zeros(2))):
        return None
    phi = 2 * np.pi * np.arange(rays) / rays
    u = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    lo, hi = outer.vertices.min(axis=0), outer.vertices.max(axis=0)
    reach = float(np.linalg.norm(np.maximum(np.abs(lo), np.abs(hi))))
    s = np.linspace(0.0, reach, 600)
    pts = s[None, :, None] * u[:, None, :]  # (rays, 600, 2)
    ok = outer.contains(pts, tol=1e-12) & collision_free(model, params, pts)
    first_bad = np.where(ok.all(axis=1), s.size, np.argmin(ok, axis=1))
    r = s[np.maximum(first_bad - 1, 0)] * (1 - 1e-3)
    for _ in range(max_rounds):
        p = r[:, None] * u
        verts = p[ConvexHull(p).vertices]
        poly = Polygon.from_vertices(verts)
        a, b = verts.min(axis=0), verts.max(axis=0)
        g = np.stack(np.meshgrid(np.linspace(a[0], b[0], check),
                                 np.linspace(a[1], b[1], check)), axis=-1).reshape(-1, 2)
        t = np.linspace(0, 1, 40, endpoint=False)[:, None, None]
        edges = (verts + t * (np.roll(verts, -1, axis=0) - verts)).reshape(-1, 2)
        g = np.concatenate([g[poly.contains(g, tol=1e-12)], edges])
        bad = g[~collision_free(model, params, g)]
        if bad.size == 0:
            return poly
        ang = np.mod(np.arctan2(bad[:, 1], bad[:, 0]), 2 * np.pi)
        rad = np.linalg.norm(bad, axis=1)
        k = np.floor(ang / (2 * np.pi / rays)).astype(int) % rays
        for kk in (k, (k + 1) % rays):
            np.minimum.at(r, kk, rad * 0.97)
    raise RuntimeError(f"no collision-free inner polygon found in {max_rounds} rounds")


def admissible_polygon(model: str, params, admissible: str, polygon: str):
    """The polygon the optimiser runs in: ``polygon``, or for ``admissible =
    "collision-free"`` the collision-free convex polygon inside it."""
    outer = _polygon(polygon)
    if admissible != "collision-free":
        return outer
    inner = collision_free_polygon(model, params, outer)
    if inner is None:
        raise ValueError("the straight shape theta = 0 collides, so no collision-free polygon "
                         "around it exists")
    return inner


# ---------------------------------------------------------------------------- strokes
def save_stroke(record: Mapping[str, Any], path: Path) -> None:
    """Write a stroke record (``period``, ``theta1``, ``theta2``) as a geoflap stroke file."""
    from geoflap.stroke.stroke import Stroke

    samples = np.stack([record["theta1"], record["theta2"]], axis=-1)
    Stroke(np.asarray(samples, dtype=float), float(record["period"])).save(path)


def load_stroke(path: Path):
    """A saved stroke file as a :class:`geoflap.stroke.stroke.Stroke`."""
    from geoflap.stroke.stroke import Stroke

    return Stroke.load(path)


def loop_distance(a: np.ndarray, b: np.ndarray) -> float:
    """RMS distance (rad) between two loops, minimised over time shifts."""
    from geoflap.optimize.multistart import loop_distance as distance

    return float(distance(a, b))


def polygon_vertices(text: str) -> np.ndarray:
    """Vertices (k, 2) of the polygon named by ``text``."""
    return _polygon(text).vertices


# ---------------------------------------------------------------------------- the worker
def _stroke_record(stroke) -> dict[str, Any]:
    return {"period": float(stroke.period), "theta1": stroke.samples[:, 0].tolist(),
            "theta2": stroke.samples[:, 1].tolist()}


def _number(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _smallstroke(unit: Mapping[str, Any], model: str, params, settings) -> list[dict]:
    from geoflap.admissible.region import collision_free
    from geoflap.analysis.smallstroke import infimum

    t0 = time.perf_counter()
    res = infimum(model, params, _polygon(settings["polygon"]), settings["period"],
                  unit["cost"], settings["grid"])
    at_free = bool(collision_free(model, params, np.array(res.at)).any())
    rows = [{"objective": "smallstroke", "value": _number(res.infimum), "status": "ok",
             "at": [list(a) for a in res.at], "collision_free": at_free,
             "seconds": time.perf_counter() - t0}]
    if settings["admissible"] == "collision-free":
        t1 = time.perf_counter()
        pts = np.stack(np.meshgrid(res.t1, res.t2, indexing="xy"), axis=-1)
        vals = np.where(collision_free(model, params, pts), res.values, np.inf)
        k = np.unravel_index(np.argmin(vals), vals.shape)
        value = float(vals[k])
        rows.append({"objective": "smallstroke_free",
                     "value": _number(value),
                     "status": "ok" if math.isfinite(value) else "no collision-free shape",
                     "at": [[float(res.t1[k[1]]), float(res.t2[k[0]])]], "collision_free": True,
                     "seconds": time.perf_counter() - t1})
    return rows


def _optimum(unit: Mapping[str, Any], model: str, params, settings) -> list[dict]:
    from geoflap.admissible.region import collision_free
    from geoflap.optimize.multistart import scan
    from geoflap.optimize.scp import Problem

    t0 = time.perf_counter()
    objective = unit["objective"]
    poly = admissible_polygon(model, params, settings["admissible"], settings["polygon"])
    problem = Problem(model=model, params=params, objective=objective, cost=unit["cost"],
                      period=settings["period"], speed=settings["speed"],
                      distance=settings["distance"] if objective == "distance" else None,
                      polygon=poly)
    max_iter = settings["max_iter"] if objective == "speed" else settings["distance_max_iter"]
    result = scan(problem, starts=settings["starts"], nodes=settings["nodes"],
                  seed=settings["seed"], workers=1, progress=False, max_iter=max_iter)
    best = result.best
    if best is None:
        errors = "; ".join(f"start {r.index}: {r.error}" for r in result.failed[:3])
        raise RuntimeError(f"every one of the {settings['starts']} starts failed ({errors})")
    fine = best.stroke.resampled(max(4 * best.stroke.n, 256)).samples
    return [{"objective": objective, "value": _number(best.value),
             "status": best.status.name.lower(), "message": best.message,
             "W": _number(best.W), "D": _number(best.D), "E": _number(best.E),
             "period_T": float(best.stroke.period), "minima": len(result.minima),
             "failed_starts": len(result.failed),
             "start_seconds": [r.result.seconds for r in result.results if r.result],
             "start_iterations": [r.result.iterations for r in result.results if r.result],
             "collision_free": bool(collision_free(model, params, fine).all()),
             "polygon": poly.vertices.tolist(), "stroke": _stroke_record(best.stroke),
             "seconds": time.perf_counter() - t0}]


def _bound(unit: Mapping[str, Any], model: str, params, settings) -> list[dict]:
    from geoflap.relax.bound import certified_bound

    t0 = time.perf_counter()
    poly = admissible_polygon(model, params, settings["admissible"], settings["polygon"])
    b = certified_bound(model, poly, grid=settings["bound_grid"], metric="metric",
                        params=params, U=settings["speed"])
    return [{"objective": "bound", "value": _number(b.speed_objective),
             "status": "verified" if b.verified else "unverified",
             "rigorous": bool(b.rigorous), "achievable": _number(b.speed_objective_achievable),
             "seconds": time.perf_counter() - t0}]


_RUNNERS = {"smallstroke": _smallstroke, "speed": _optimum, "distance": _optimum,
            "bound": _bound}


def evaluate_unit(unit: Mapping[str, Any]) -> dict[str, Any]:
    """Compute one unit (a design and one objective); the worker of a sweep.

    ``unit``: ``{"key", "design", "objective", "cost", "model", "fixed", "settings"}``, plain
    data (it runs unchanged in a local process or on a Dask worker). Returns ``{"key",
    "rows": [...]}``; when the computation raises, one row per expected objective row with
    ``status = "failed"`` and the error text (never raises itself).
    """
    t0 = time.perf_counter()
    try:
        model = resolve_model(unit["model"])
        params = link_params({**unit["fixed"], **unit["design"]})
        rows = _RUNNERS[unit["objective"]](unit, model, params, unit["settings"])
    except Exception as exc:  # noqa: BLE001 (a failed design is recorded, not fatal)
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" (at {Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""
        rows = [{"objective": name, "value": None, "status": "failed",
                 "error": f"{type(exc).__name__}: {exc}{where}",
                 "seconds": time.perf_counter() - t0}
                for name in rows_of_objective(unit["objective"], unit["settings"]["admissible"])]
    return {"key": unit["key"], "rows": rows}

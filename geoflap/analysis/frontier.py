"""The effort-displacement frontier ``W*(d)``: least effort per stroke for displacement ``d``.

Traced at period ``T`` by continuation in ``d``: each point solves the ``distance``
objective (:func:`geoflap.optimize.scp.optimize_stroke`) warm-started from the previous optimum.
Every objective ``C / D^p`` picks its optimum on this curve: the paper's ``W/D`` (``p = 1``)
where the ray from the origin is tangent to it, the speed objective ``U^3 W_1 / D^4``
(``p = 4``, from the frontier at ``T = 1``) further out. Since ``W*(d) ~ delta_0 d`` as
``d -> 0`` (:mod:`geoflap.analysis.smallstroke`), a frontier with ``W*(d)/d`` increasing in ``d``
means the
paper's objective has no finite minimiser.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from geoflap.optimize.options import Options
from geoflap.optimize.scp import OptimizeResult, Problem, optimize_stroke
from geoflap.stroke.stroke import Stroke


@dataclass(frozen=True)
class Frontier:
    """``d`` (K,), least effort ``W`` (K,) at the problem's period, the optimal strokes,
    solver statuses, and the indices minimising ``W/d`` (paper) and ``W/d^4`` (speed)."""

    d: np.ndarray
    W: np.ndarray
    strokes: tuple[Stroke, ...]
    status: tuple[str, ...]
    paper_index: int
    speed_index: int
    results: tuple[OptimizeResult, ...]


def trace_frontier(
    problem: Problem,
    initial: Stroke,
    distances: np.ndarray,
    nodes: int | None = None,
    options: Options | None = None,
    progress: Callable[[int, OptimizeResult], None] | None = None,
) -> Frontier:
    """Continuation along ``distances`` (increasing ``|d|``), warm-started point to point;
    ``nodes`` and ``options`` as for :func:`geoflap.optimize.scp.optimize_stroke` (default
    ``Options(max_iter=150)``); ``progress(k, result)`` is called after point ``k``."""
    opts = Options(max_iter=150) if options is None else options
    d = np.asarray(distances, dtype=float)
    if d.ndim != 1 or d.size < 2 or np.any(d == 0) or not np.all(np.isfinite(d)):
        raise ValueError(f"distances must be at least two finite non-zero values, got {d}")
    stroke, results = initial, []
    for target in d:
        res = optimize_stroke(replace(problem, objective="distance", distance=float(target)),
                              stroke, nodes=nodes, options=opts)
        results.append(res)
        if progress is not None:
            progress(len(results) - 1, res)
        stroke = res.stroke
    C = np.array([r.W if problem.cost == "torque" else r.E for r in results])
    ad = np.abs(np.array([r.D for r in results]))
    p_speed = 4 if problem.cost == "torque" else 2
    return Frontier(
        d=np.array([r.D for r in results]), W=C,
        strokes=tuple(r.stroke for r in results), status=tuple(r.status.name for r in results),
        paper_index=int(np.argmin(C / ad)), speed_index=int(np.argmin(C / ad**p_speed)),
        results=tuple(results),
    )

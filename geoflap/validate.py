"""Checks of user-supplied options, with errors that name the value and what is allowed."""

from __future__ import annotations

import functools
import numbers

import numpy as np


def check_int(value: object, name: str, low: int) -> int:
    """``value`` as an ``int`` if it is an integer (not a bool) ``>= low``; else a
    ``ValueError`` naming ``name``, the bound and the value."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


#: Safety factor on the quadrature of :func:`displacement_bound` (the two grids of the
#: quadrature agree to a few 1e-4 on the diamond; the factor keeps the bound above the truth).
REACH_MARGIN = 1.02


def displacement_bound(model, params, polygon, n: int = 241) -> tuple[float, float] | None:
    """Upper bounds ``(D+, D-)`` on ``D`` and ``-D`` of any loop winding once in ``polygon``.

    In an abelian forward frame ``D`` is exactly the curvature integral ``int_S F`` over the
    region ``S`` the loop encloses (Stokes), so a loop winding once moves at most
    ``int_P max(F, 0)`` forward and ``int_P max(-F, 0)`` backward. Computed by the midpoint
    rule on ``n x n`` cells of the polygon's bounding box (points inside the polygon), the
    larger of two grids, times :data:`REACH_MARGIN`. ``None`` for a non-abelian forward frame
    (there ``D`` is ``int_S F`` only to leading order) or when ``F`` is not finite.
    """
    from geoflap.model.registry import get_model

    m = get_model(model)
    fr, row = m.forward_frame()
    if not fr.abelian:
        return None
    return _bound(m.name, params, tuple(map(tuple, polygon.vertices.tolist())), n, row)


@functools.lru_cache(maxsize=16)
def _bound(name: str, params, vertices: tuple, n: int, row: int) -> tuple[float, float] | None:
    from geoflap.admissible.region import Polygon
    from geoflap.geometry.local_connection import curvature
    from geoflap.model.registry import get_model

    m = get_model(name)
    fr, _ = m.forward_frame()
    poly = Polygon.from_vertices(np.array(vertices))
    lo, hi = poly.vertices.min(axis=0), poly.vertices.max(axis=0)
    best = np.zeros(2)
    for cells in (n, 2 * n + 1):
        h = (hi - lo) / cells
        t1 = lo[0] + h[0] * (np.arange(cells) + 0.5)
        t2 = lo[1] + h[1] * (np.arange(cells) + 0.5)
        grid = np.stack(np.meshgrid(t1, t2, indexing="xy"), axis=-1)
        inside = poly.contains(grid, tol=0.0)
        F = curvature(m, grid[inside], params, fr)[..., row]
        if not np.all(np.isfinite(F)):
            return None
        area = h[0] * h[1]
        best = np.maximum(best, [np.maximum(F, 0).sum() * area, np.maximum(-F, 0).sum() * area])
    return float(best[0] * REACH_MARGIN), float(best[1] * REACH_MARGIN)


def check_period(period: float | np.ndarray) -> np.ndarray:
    """The stroke period(s) ``T`` as an array, finite and ``> 0`` (else a ``ValueError`` naming
    the value)."""
    T = np.asarray(period, dtype=float)
    if not np.all(np.isfinite(T)) or np.any(T <= 0):
        raise ValueError(f"period must be finite and > 0, got {period!r}")
    return T

"""geoflap: geometric mechanics of swimming in a perfect fluid.

Conventions (``docs/physics.md``): body velocity ``xi = g^-1 dg/dt = -A(s) sdot`` with rows
``(x, y, beta)`` (SE(2) frames) or ``y`` (the flapper's abelian middle-joint frame);
``dA = dA_.2/ds1 - dA_.1/ds2``, ``DA = dA - [A1, A2]``, ``F = -DA``; reduced metric ``M``;
strokes are periodic samples ``s(kT/N)`` of shape ``(..., N, n)``.

The pipeline stages are subpackages: :mod:`geoflap.model`, :mod:`geoflap.geometry`,
:mod:`geoflap.stroke`, :mod:`geoflap.dynamics`, :mod:`geoflap.admissible`,
:mod:`geoflap.optimize`, :mod:`geoflap.analysis`, :mod:`geoflap.relax`, :mod:`geoflap.plot`,
:mod:`geoflap.jobs` and :mod:`geoflap.cli`. The names below are imported on first use, so
``import geoflap`` stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "MODELS": "geoflap.model",
    "PAPER": "geoflap.model",
    "Frame": "geoflap.model",
    "LinkParams": "geoflap.model",
    "Model": "geoflap.model",
    "get_model": "geoflap.model",
    "Reduced": "geoflap.geometry",
    "connection": "geoflap.geometry",
    "curvature": "geoflap.geometry",
    "exterior_derivative": "geoflap.geometry",
    "forward_curvature": "geoflap.geometry",
    "reduce": "geoflap.geometry",
    "total_curvature": "geoflap.geometry",
    "Stroke": "geoflap.stroke",
    "Efficiency": "geoflap.dynamics",
    "Holonomy": "geoflap.dynamics",
    "Trajectory": "geoflap.dynamics",
    "christoffel": "geoflap.dynamics",
    "discrete_torques": "geoflap.dynamics",
    "displacement_area": "geoflap.dynamics",
    "displacement_line": "geoflap.dynamics",
    "displacement_polygon": "geoflap.dynamics",
    "energy_cost": "geoflap.dynamics",
    "evaluate": "geoflap.dynamics",
    "holonomy": "geoflap.dynamics",
    "net_displacement": "geoflap.dynamics",
    "simulate": "geoflap.dynamics",
    "torque_effort": "geoflap.dynamics",
    "torques": "geoflap.dynamics",
    "Polygon": "geoflap.admissible",
    "collision_free": "geoflap.admissible",
    "diamond": "geoflap.admissible",
    "thin_link_set": "geoflap.admissible",
    "OptimizeResult": "geoflap.optimize",
    "Problem": "geoflap.optimize",
    "ScanResult": "geoflap.optimize",
    "Status": "geoflap.optimize",
    "optimize_stroke": "geoflap.optimize",
    "scan": "geoflap.optimize",
    "Frontier": "geoflap.analysis",
    "infimum": "geoflap.analysis",
    "optimal_small_stroke": "geoflap.analysis",
    "small_stroke_limit": "geoflap.analysis",
    "trace_frontier": "geoflap.analysis",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'geoflap' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))

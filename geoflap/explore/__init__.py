"""An interactive explorer in the browser (Panel + Bokeh): the curvature map, an editable
stroke with its live numbers, the optimiser, and the swimmer in the lab frame.

``geoflap explore`` serves it; in a notebook, ``geoflap.explore.app(...)`` returns the page as
a Panel object. Panel and Bokeh are the ``explore`` extra (``pip install geoflap[explore]``)
and are imported on first use.
"""

from __future__ import annotations

from typing import Any

__all__ = ["Explorer", "app", "serve"]


def __getattr__(name: str) -> Any:
    if name in ("Explorer", "app"):
        from geoflap.explore import page as module

        return getattr(module, name)
    if name == "serve":
        from geoflap.explore.serve import serve

        return serve
    raise AttributeError(f"module 'geoflap.explore' has no attribute {name!r}")

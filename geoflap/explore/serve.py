"""Serve the explorer: one :class:`geoflap.explore.page.Explorer` per page, on a local port."""

from __future__ import annotations

import logging
from typing import Any

from geoflap.model.params import PAPER, LinkParams

log = logging.getLogger("geoflap.explore")


def check_setting(model: str, frame: str | None, params: LinkParams, polygon: str,
                  stroke: str | None) -> None:
    """Fail early (``ValueError`` naming the value) on a bad model, frame, polygon or stroke
    file, before a server is started."""
    from pathlib import Path

    from geoflap.explore import adapters

    adapters.setting(model, frame, params, polygon)
    if stroke is not None:
        try:
            data = Path(stroke).read_bytes()
        except OSError as exc:
            raise ValueError(f"cannot read the stroke file {stroke!r}: {exc.strerror}") from None
        adapters.load_stroke_bytes(str(stroke), data)


def serve(model: str = "flapper4", frame: str | None = None, params: LinkParams = PAPER,
          polygon: str = "diamond", stroke: str | None = None, port: int = 5006,
          host: str = "127.0.0.1", show: bool = False, **kwargs: Any) -> None:
    """Serve the explorer on ``http://host:port/`` until interrupted (blocking).

    Binds ``host`` only (default the loopback address); every page gets its own explorer.
    """
    import panel as pn

    from geoflap.explore.page import app

    check_setting(model, frame, params, polygon, stroke)

    def page() -> Any:
        return app(model, frame, params, polygon, stroke)

    origins = [f"{host}:{port}", f"localhost:{port}", f"127.0.0.1:{port}"]
    pn.serve({"/": page}, port=port, address=host, show=show, title="geoflap explorer",
             websocket_origin=origins, threaded=False, **kwargs)

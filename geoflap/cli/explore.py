"""``geoflap explore``: the interactive explorer in the browser (Panel, imported lazily)."""

from __future__ import annotations

from pathlib import Path

import click

from geoflap.cli.common import fail


@click.command("explore")
@click.option("--model", default="flapper4", show_default=True,
              help="model name (flapper4, chain3) or a model file")
@click.option("--frame", default=None, help="body frame of the curvature map (default: the "
              "model's forward frame)")
@click.option("--polygon", default="diamond", show_default=True, help="admissible polygon")
@click.option("--stroke", type=click.Path(path_type=Path), default=None,
              help="stroke file to start from (.csv or .json); default an ellipse")
@click.option("--port", default=5006, show_default=True, type=click.IntRange(0, 65535),
              help="TCP port")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="address to bind (the default serves this machine only)")
@click.option("--show/--no-show", default=False, help="open a browser tab")
def explore(model: str, frame: str | None, polygon: str, stroke: Path | None, port: int,
            host: str, show: bool) -> None:
    """Serve the interactive explorer: curvature map, editable stroke, live numbers, swimmer."""
    try:
        from geoflap.explore.serve import check_setting, serve
    except ImportError as exc:
        fail(f"the explorer needs the 'explore' extra ({exc.name} is missing): "
             f"pip install 'geoflap[explore]'")
    from geoflap.model.params import PAPER

    stroke_text = None if stroke is None else str(stroke)
    try:
        check_setting(model, frame, PAPER, polygon, stroke_text)
    except ValueError as exc:
        fail(str(exc))
    click.echo(f"geoflap explorer on http://{host}:{port}/ (Ctrl-C stops it)")
    serve(model, frame, PAPER, polygon, stroke_text, port=port, host=host, show=show)

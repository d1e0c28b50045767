"""Pieces every command shares: the physical-parameter options, the stroke and polygon
options, and the one way a command fails (:func:`fail`, a usage error naming the value)."""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

import click
import numpy as np

from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import MODELS, get_model


def fail(message: str) -> NoReturn:
    """Stop the command with a usage error (exit 2) that names the bad value."""
    raise click.UsageError(message)


def physical_options(func: Callable[..., Any]) -> Callable[..., Any]:
    """Add ``--model`` and the physical parameters; pass ``model`` and ``params``."""

    @click.option("--model", default="flapper4", show_default=True,
                  help=f"swimmer: {', '.join(sorted(MODELS))} or a model file (.toml)")
    @click.option("--a", "a", default=1.0, show_default=True, help="semi-major axis a")
    @click.option("--b-over-a", default=0.1, show_default=True, help="aspect ratio b/a (< 1)")
    @click.option("--c", "c", default=0.0, show_default=True, help="joint gap beyond the tips")
    @click.option("--rho-s", default=1.0, show_default=True, help="solid density")
    @click.option("--rho-f", default=1.0, show_default=True, help="fluid density")
    @functools.wraps(func)
    def wrapper(model: str, a: float, b_over_a: float, c: float, rho_s: float, rho_f: float,
                **kwargs: Any) -> Any:
        try:
            params = LinkParams(a=a, b_over_a=b_over_a, c=c, rho_s=rho_s, rho_f=rho_f)
        except ValueError as exc:
            fail(str(exc))
        try:
            resolved = get_model(model)
        except ValueError as exc:
            fail(f"--model: {exc}")
        if resolved.spec is not None and params != PAPER:
            fail(f"--model {model}: the model file sets every link's a, b, c and density; edit "
                 f"the file instead of passing --a, --b-over-a, --c, --rho-s, --rho-f")
        return func(model=resolved, params=params, **kwargs)

    return wrapper


def parse_numbers(text: str, option: str, count: int) -> np.ndarray:
    """``count`` finite numbers ``'v1,...,vn'`` given to ``option``."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        fail(f"{option} takes {count} comma-separated numbers, got {text!r}")
    if len(values) != count or not all(np.isfinite(values)):
        fail(f"{option} takes {count} finite comma-separated numbers, got {text!r}")
    return np.array(values)


def parse_pair(text: str, option: str) -> np.ndarray:
    """Two finite numbers ``'T1,T2'`` given to ``option``."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        fail(f"{option} takes two numbers 'T1,T2', got {text!r}")
    if len(values) != 2 or not all(np.isfinite(values)):
        fail(f"{option} takes two finite numbers 'T1,T2', got {text!r}")
    return np.array(values)


def polygon_option(text: str):
    """The admissible polygon named by ``--polygon`` (diamond, thin, box:..., vertices:...)."""
    from geoflap.admissible.region import parse_polygon

    try:
        return parse_polygon(text)
    except ValueError as exc:
        fail(f"--polygon: {exc}")


def ellipse_spec(text: str) -> tuple[np.ndarray, np.ndarray, float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        fail(f"--ellipse takes 'c1,c2,r1,r2[,tilt]' (numbers), got {text!r}")
    if len(values) not in (4, 5) or not all(np.isfinite(values)):
        fail(f"--ellipse takes 4 or 5 finite numbers 'c1,c2,r1,r2[,tilt]', got {text!r}")
    tilt = values[4] if len(values) == 5 else 0.0
    return np.array(values[:2]), np.array(values[2:4]), tilt


def load_stroke(ellipse: str | None, stroke: Path | None, period: float | None, samples: int):
    """The stroke given on the command line (``--ellipse`` or ``--stroke FILE``)."""
    from geoflap.stroke.stroke import Stroke

    if (ellipse is None) == (stroke is None):
        fail("give exactly one of --ellipse c1,c2,r1,r2[,tilt] or --stroke FILE")
    if period is not None and (not np.isfinite(period) or period <= 0):
        fail(f"--period must be finite and > 0, got {period}")
    try:
        if ellipse is not None:
            centre, radii, tilt = ellipse_spec(ellipse)
            return Stroke.ellipse(centre, radii, tilt, n=samples,
                                  period=1.0 if period is None else period)
        loaded = Stroke.load(stroke)
        return loaded if period is None else loaded.with_period(period)
    except (ValueError, OSError) as exc:
        fail(str(exc))



"""Pieces every command shares: the one error class and exit-code convention, the one
output-path validator, default output folders, strict JSON, finite-number checks, and the
physical-parameter, stroke and polygon options.

Exit codes (``docs/cli.md``):

* :data:`EXIT_OK` (0): done, and every target was met;
* :data:`EXIT_FAILED` (1): the computation ran but its result is not one to use (a target not
  reached, an unconverged best result, a number that is not finite); whatever was written is
  named in the message;
* :data:`EXIT_USAGE` (2): bad input (an option, a stroke file, an output path); nothing was
  computed.

Every failure is a :class:`CommandError` raised by :func:`fail`: one line ``Error: ...`` on
stderr naming the bad value and what is allowed, never a traceback.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import math
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, NoReturn

import click

#: Exit code of a command that did what was asked and met every target.
EXIT_OK = 0
#: Exit code of a command whose result is not acceptable (target missed, not converged,
#: non-finite number).
EXIT_FAILED = 1
#: Exit code of a command given bad input (options, files, output paths).
EXIT_USAGE = 2
#: Every default output lands under this folder (``results/<command>/<settings key>``).
RESULTS = Path("results")
#: Figure formats the figure commands write (a PDF is written beside a PNG).
FIGURE_SUFFIXES = (".png",)
#: The model names, listed here so that ``--help`` needs no generated code (checked against
#: the registry by the tests).
MODEL_NAMES = ("chain3", "flapper4")


class CommandError(click.ClickException):
    """The one error class of the command line: a message and an exit code."""

    def __init__(self, message: str, exit_code: int = EXIT_USAGE) -> None:
        super().__init__(message)
        self.exit_code = exit_code


def fail(message: str, code: int = EXIT_USAGE) -> NoReturn:
    """Stop the command: ``Error: message`` on stderr, exit ``code`` (default: bad input)."""
    raise CommandError(message, code)


# ---------------------------------------------------------------------------- output paths
def output_path(path: str | os.PathLike[str], option: str = "--out", *,
                suffixes: Iterable[str] | None = None, folder: bool = False,
                create: bool = False) -> Path:
    """Check an output path before any work; every command's outputs pass here.

    ``folder``: the path is a folder to write into; otherwise a file whose suffix is one of
    ``suffixes`` (case-insensitive). Fails (exit 2) naming ``option`` when the suffix is not
    allowed, the path is a folder where a file is wanted or a file where a folder is wanted,
    a parent is an existing file, or the folder cannot be created or written. The folder is
    created to prove that it can be, and removed again unless ``create`` (the writer creates
    it when it writes, so a command that fails later leaves nothing behind).
    """
    p = Path(path)
    shown = str(p)
    if not folder:
        allowed = tuple(s.lower() for s in (suffixes or ()))
        if p.is_dir():
            fail(f"{option} {shown!r} is a folder; name a file inside it, e.g. "
                 f"{str(p / ('out' + (allowed[0] if allowed else '')))!r}")
        if allowed and p.suffix.lower() not in allowed:
            what = f"unsupported format {p.suffix!r}" if p.suffix else "no file suffix"
            fail(f"{option} {shown!r}: {what}; use {' or '.join(allowed)}"
                 + (" (a PDF is written beside it)" if allowed == FIGURE_SUFFIXES else ""))
    elif p.exists() and not p.is_dir():
        fail(f"{option} {shown!r} is a file, but a folder is needed (for several outputs); "
             f"name a new or existing folder")
    target = p if folder else p.parent
    for parent in [target, *target.parents]:
        if parent.exists():
            if not parent.is_dir():
                fail(f"{option} {shown!r}: {str(parent)!r} is a file, so no folder can be "
                     f"created inside it; choose another path")
            break
    made = [d for d in [target, *target.parents] if not d.exists()]
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        fail(f"{option} {shown!r}: cannot create the folder {str(target)!r} "
             f"({exc.strerror or exc})")
    writable = os.access(target, os.W_OK | os.X_OK)
    if not create:
        for d in made:  # deepest first
            with contextlib.suppress(OSError):
                d.rmdir()
    if not writable:
        fail(f"{option} {shown!r}: the folder {str(target)!r} is not writable")
    return p


def settings_key(label: str, **settings: Any) -> str:
    """``label-<8 hex>``: a folder or file name keyed by ``settings`` (JSON-serialisable), so
    runs with different settings never share a default output."""
    text = json.dumps(settings, sort_keys=True, default=_plain)
    return f"{label}-{hashlib.sha256(text.encode()).hexdigest()[:8]}"


def _plain(x: Any) -> Any:
    if hasattr(x, "tolist"):
        return x.tolist()
    if hasattr(x, "__dict__"):
        return x.__dict__
    return repr(x)


def default_output(out: Path | None, command: str, key: str, *, suffix: str = "",
                   as_json: bool = False) -> Path | None:
    """The output a command writes: ``out`` when given, else ``results/<command>/<key>``
    (plus ``suffix`` for a file), or ``None`` for a ``--json`` run that asked for no file."""
    if out is not None:
        return out
    if as_json:
        return None
    return RESULTS / command / f"{key}{suffix}"


# ---------------------------------------------------------------------------- numbers
def check_finite(values: dict[str, Any], cause: str) -> None:
    """Fail (exit 1) when a number in ``values`` (name -> float) is NaN or infinite, naming
    it and ``cause`` (the inputs that made it so)."""
    bad = {k: v for k, v in values.items()
           if isinstance(v, float | int) and not isinstance(v, bool) and not math.isfinite(v)}
    if bad:
        shown = ", ".join(f"{k} = {v}" for k, v in bad.items())
        fail(f"the result is not finite ({shown}): {cause}", EXIT_FAILED)


def _find_nonfinite(obj: Any, where: str) -> str | None:
    if isinstance(obj, float) and not math.isfinite(obj):
        return f"{where} = {obj}"
    if isinstance(obj, dict):
        for k, v in obj.items():
            hit = _find_nonfinite(v, f"{where}.{k}" if where else str(k))
            if hit:
                return hit
    if isinstance(obj, list | tuple):
        for i, v in enumerate(obj):
            hit = _find_nonfinite(v, f"{where}[{i}]")
            if hit:
                return hit
    return None


def strict_json(obj: Any, **kwargs: Any) -> str:
    """``obj`` as strict JSON (RFC 8259: no ``NaN``/``Infinity``); a non-finite number is a
    failure (exit 1) naming its key, never a token a strict parser rejects. Numbers with no
    meaning for the run are ``null`` at the source."""
    hit = _find_nonfinite(obj, "")
    if hit:
        fail(f"internal check: the JSON output holds a non-finite number ({hit}); "
             f"no output written", EXIT_FAILED)
    return json.dumps(obj, allow_nan=False, **kwargs)


def echo_json(obj: Any) -> None:
    """Print ``obj`` as one strict-JSON line (:func:`strict_json`)."""
    click.echo(strict_json(obj))


def finite_or_none(x: float) -> float | None:
    """``x`` as a float, or ``None`` (JSON ``null``) when it is not finite: for numbers that
    do not apply to a run (e.g. a metric-only quantity under the Euclidean length)."""
    x = float(x)
    return x if math.isfinite(x) else None


# ---------------------------------------------------------------------------- options
def physical_options(func: Callable[..., Any]) -> Callable[..., Any]:
    """Add ``--model`` and the physical parameters; pass ``model`` and ``params``."""

    @click.option("--model", default="flapper4", show_default=True,
                  help=f"swimmer: {', '.join(MODEL_NAMES)} or a model file (.toml)")
    @click.option("--a", "a", default=1.0, show_default=True, help="semi-major axis a")
    @click.option("--b-over-a", default=0.1, show_default=True, help="aspect ratio b/a (< 1)")
    @click.option("--c", "c", default=0.0, show_default=True, help="joint gap beyond the tips")
    @click.option("--rho-s", default=1.0, show_default=True, help="solid density")
    @click.option("--rho-f", default=1.0, show_default=True, help="fluid density")
    @functools.wraps(func)
    def wrapper(model: str, a: float, b_over_a: float, c: float, rho_s: float, rho_f: float,
                **kwargs: Any) -> Any:
        from geoflap.model.params import PAPER, LinkParams
        from geoflap.model.registry import get_model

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


def extreme_inputs(params: Any, **others: float | None) -> str:
    """The physical inputs far from unit scale (``|log10| > 6``), as options: the likely cause
    of an overflow or underflow."""
    given = {"--a": params.a, "--rho-s": params.rho_s, "--rho-f": params.rho_f,
             **{k: v for k, v in others.items() if v is not None}}
    far = [f"{k} {v:g}" for k, v in given.items()
           if v != 0 and math.isfinite(v) and abs(math.log10(abs(v))) > 6]
    return ", ".join(far)


def parse_numbers(text: str, option: str, count: int):
    """``count`` finite numbers ``'v1,...,vn'`` given to ``option``."""
    import numpy as np

    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        fail(f"{option} takes {count} comma-separated numbers, got {text!r}")
    if len(values) != count or not all(np.isfinite(values)):
        fail(f"{option} takes {count} finite comma-separated numbers, got {text!r}")
    return np.array(values)


def parse_pair(text: str, option: str):
    """Two finite numbers ``'T1,T2'`` given to ``option``."""
    import numpy as np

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


def ellipse_spec(text: str):
    import numpy as np

    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        fail(f"--ellipse takes 'c1,c2,r1,r2[,tilt]' (numbers), got {text!r}")
    if len(values) not in (4, 5) or not all(np.isfinite(values)):
        fail(f"--ellipse takes 4 or 5 finite numbers 'c1,c2,r1,r2[,tilt]', got {text!r}")
    tilt = values[4] if len(values) == 5 else 0.0
    return np.array(values[:2]), np.array(values[2:4]), tilt


def load_stroke(ellipse: str | None, stroke: Path | None, period: float | None, samples: int,
                smooth: float | None = None):
    """The stroke given on the command line (``--ellipse`` or ``--stroke FILE``).

    A stroke file's spectral tail is measured (:func:`geoflap.stroke.spectrum.tail_level`):
    torques take second derivatives, so a noisy tail (e.g. rounding in the file) would inflate
    ``W``. A tail above :data:`~geoflap.stroke.spectrum.TAIL_TOL` that is a noise floor
    (:func:`~geoflap.stroke.spectrum.flatness`) is refused with its measured level, or, with
    ``smooth`` (``--smooth TOL``), filtered by :func:`geoflap.stroke.spectrum.smooth` with a
    note on stderr saying what was removed; a tail that still decays (an under-resolved but
    smooth stroke, e.g. a 48-node optimum) gets a note on stderr.
    """
    from geoflap.stroke import spectrum
    from geoflap.stroke.stroke import Stroke

    TAIL_TOL, tail_level = spectrum.TAIL_TOL, spectrum.tail_level  # noqa: N806

    if (ellipse is None) == (stroke is None):
        fail("give exactly one of --ellipse c1,c2,r1,r2[,tilt] or --stroke FILE")
    if period is not None and (not math.isfinite(period) or period <= 0):
        fail(f"--period must be finite and > 0, got {period}")
    if samples < 8:
        fail(f"--samples must be an integer >= 8, got {samples}")
    if smooth is not None and not (math.isfinite(smooth) and smooth > 0):
        fail(f"--smooth takes a tolerance TOL > 0 (radians), got {smooth}")
    try:
        if ellipse is not None:
            centre, radii, tilt = ellipse_spec(ellipse)
            return Stroke.ellipse(centre, radii, tilt, n=samples,
                                  period=1.0 if period is None else period)
        if stroke.is_dir():
            fail(f"--stroke {str(stroke)!r} is a folder; name a .csv or .json stroke file")
        loaded = Stroke.load(stroke)
    except UnicodeDecodeError:
        fail(f"--stroke {str(stroke)!r}: not a text file (a stroke file is CSV or JSON text "
             f"in UTF-8)")
    except (ValueError, OSError) as exc:
        fail(_file_message(stroke, exc))
    level = tail_level(loaded.samples)
    if smooth is not None:
        filtered, removed = spectrum.smooth(loaded.samples, smooth)
        after = tail_level(filtered)
        click.echo(f"note: --smooth {smooth:g}: removed {removed} Fourier harmonics below "
                   f"{smooth:g} rad from {str(stroke)!r}; tail level {level:.3g} -> "
                   f"{after:.3g}", err=True)
        if after > TAIL_TOL:
            fail(f"--stroke {str(stroke)!r}: after --smooth {smooth:g} the spectral tail is "
                 f"still {after:.3g} (allowed <= {TAIL_TOL:g}); raise TOL above the noise "
                 f"level of the file")
        loaded = Stroke(filtered, loaded.period)
    elif level > TAIL_TOL and spectrum.flatness(loaded.samples) > spectrum.FLAT:
        fail(f"--stroke {str(stroke)!r}: the stroke's spectrum ends in a noise floor: the "
             f"upper half of its {loaded.n // 2} harmonics is flat and carries {level:.3g} of "
             f"its RMS acceleration (allowed <= {TAIL_TOL:g}). Torques take second "
             f"derivatives, so W would be dominated by this noise (e.g. rounding in the "
             f"file). Save the file with more digits or fewer samples, or filter it with "
             f"--smooth TOL (removes harmonics below TOL rad, e.g. --smooth 1e-6 for 6 "
             f"decimals)")
    elif level > TAIL_TOL:
        click.echo(f"note: {str(stroke)!r} is under-resolved at {loaded.n} samples (the upper "
                   f"half of its harmonics carries {level:.3g} of its RMS acceleration): W and "
                   f"E are those of its trigonometric interpolant; more nodes would change "
                   f"them", err=True)
    return loaded if period is None else loaded.with_period(period)


def _file_message(path: Path | None, exc: Exception) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return f"--stroke {str(path)!r}: cannot read the file ({exc.strerror})"
    text = str(exc) or type(exc).__name__
    if path is not None and str(path) not in text:
        text = f"{str(path)!r}: {text}"
    return f"--stroke {text}" if path is not None else text

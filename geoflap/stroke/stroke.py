"""A stroke: a closed loop in shape space together with its timing over one period.

Notation (shared with :mod:`geoflap.dynamics.displacement` and :mod:`geoflap.geometry.fourier`):

* ``theta = (theta1, theta2)`` in radians; ``t`` in time units, ``0 <= t < T`` (``T`` the
  period, default 1, so by default time is measured in periods); ``u = t / T``.
* A :class:`Stroke` holds ``N`` samples ``theta_k = theta(t_k)``, ``t_k = k T / N``,
  ``k = 0..N-1`` (the first sample is not repeated), as an array ``(N, 2)``. Between samples
  the stroke is the trigonometric interpolant of :mod:`geoflap.geometry.continuous` (for even
  ``N`` the Nyquist mode is a pure cosine); every integral and admissibility test is that
  curve's; ``velocity`` and
  ``acceleration`` are its derivatives ``d theta/dt``, ``d2 theta/dt2`` at the samples
  (rad per time unit, and per time unit squared).
* Fourier form: ``theta(t) = mean + sum_{m=1..K} (a_m cos(2 pi m t/T) + b_m sin(2 pi m t/T))``
  with coefficient arrays ``a, b`` of shape ``(K, 2)``.
* Orientation: counter-clockwise in the ``(theta1, theta2)`` plane (``theta1`` horizontal) has
  positive signed :meth:`Stroke.area`; the net motion ``D`` flips sign with the orientation.
* Speed: Euclidean ``|thetadot|`` or metric ``|thetadot|_M = sqrt(thetadot^T M(theta) thetadot)``
  with ``M`` the reduced (locked-out) metric of a model (:func:`geoflap.geometry.reduction.reduce`).

File formats (:meth:`Stroke.save`, :meth:`Stroke.load`), chosen by suffix:

* ``.csv``: optional comment lines starting with ``#``, among them ``# period = T``; then a
  header naming the columns ``theta1``, ``theta2`` and optionally ``t`` (any order); then
  one row per sample.
* ``.json``: ``{"theta1": [...], "theta2": [...], "t": [...], "period": T}`` with ``t`` and
  ``period`` optional.

Samples given with times (``t``) at any spacing are resampled onto the uniform grid by a
periodic cubic spline (:meth:`Stroke.from_samples`).
"""

from __future__ import annotations

import csv
import io
import json
import math
import numbers
import os
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from geoflap.dynamics.displacement import MIN_SAMPLES, periodic_samples
from geoflap.geometry import continuous, fourier
from geoflap.geometry.reduction import as_shapes, reduce
from geoflap.io import atomic_write
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model

#: Ways of measuring speed and length along a stroke.
SPEED_KINDS = ("euclidean", "metric")

_COLUMNS = ("t", "theta1", "theta2")
_JSON_KEYS = ("period", "t", "theta1", "theta2")
_SUFFIXES = (".csv", ".json")
# arc length: the speed's spectrum must fall below this (relative to the mean speed)
_ARC_TOL = 1e-13
_ARC_MAX_POINTS = 1 << 17
# retiming: the new stroke's velocity spectrum must fall below this in its top quarter
_RETIME_TOL = 1e-6
_RETIME_MAX_SAMPLES = 8192


class FourierCoefficients(NamedTuple):
    """``theta(t) = mean + sum_m (cos[m-1] cos(2 pi m t/T) + sin[m-1] sin(2 pi m t/T))``.

    ``mean`` (2,), ``cos`` and ``sin`` (K, 2), radians.
    """

    mean: np.ndarray
    cos: np.ndarray
    sin: np.ndarray


def _show(value: Any) -> str:
    """``repr`` of a user's value, numpy scalars shown as plain Python numbers."""
    return repr(value.item() if isinstance(value, np.generic) else value)


def _check_period(period: Any, name: str = "period") -> float:
    if (
        isinstance(period, bool)
        or not isinstance(period, numbers.Real)
        or not math.isfinite(period)
        or period <= 0
    ):
        raise ValueError(
            f"{name} must be a finite number > 0 (the duration of one stroke), got {_show(period)}"
        )
    return float(period)


def _check_count(n: Any, name: str = "n") -> int:
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < MIN_SAMPLES:
        raise ValueError(f"{name} must be an integer >= {MIN_SAMPLES} (samples per stroke), "
                         f"got {_show(n)}")
    return int(n)


def _check_kind(kind: Any, model: Any, params: Any) -> tuple[str, Any, LinkParams]:
    if kind not in SPEED_KINDS:
        raise ValueError(f"kind must be one of {', '.join(map(repr, SPEED_KINDS))}, got {kind!r}")
    if kind == "euclidean":
        if model is not None or params is not None:
            raise ValueError(
                f"kind='euclidean' takes no model or params (got model={model!r}, "
                f"params={params!r}); pass kind='metric' to use the model's reduced metric"
            )
        return kind, None, PAPER
    if model is None:
        raise ValueError("kind='metric' needs the model whose reduced metric M(theta) measures "
                         "speed, e.g. model='flapper4'")
    return kind, model, PAPER if params is None else params


def _speeds(theta: np.ndarray, thdot: np.ndarray, kind: str, model: Any,
            params: LinkParams) -> np.ndarray:
    """``|thetadot|`` or ``sqrt(thetadot^T M(theta) thetadot)`` at each point (P,)."""
    if kind == "euclidean":
        q = np.einsum("pi,pi->p", thdot, thdot)
    else:
        M = reduce(model, theta, params).M
        q = np.einsum("pi,pij,pj->p", thdot, M, thdot)
    return np.sqrt(np.maximum(q, 0.0))


def _fine(samples: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray]:
    """The interpolant and its ``d/du`` at ``u = j/p`` (``p >= N``), by FFT zero padding
    (:func:`geoflap.geometry.continuous.upsample_with_derivatives`, the one definition)."""
    values, deriv, _ = continuous.upsample_with_derivatives(samples, p)
    return values, deriv


class _ArcLength:
    """Arc length ``L(u) = integral_0^u s`` of a periodic speed ``s(u)`` from its Fourier series.

    ``s`` is sampled at ``p`` points ``u_j = j/p``; with ``s(u) = s0 + sum_m Re(C_m e^{2 pi i m
    u})`` (its trigonometric interpolant), ``L(u) = s0 u + sum_m Re(C_m (e^{2 pi i m u} - 1) /
    (2 pi i m))`` exactly; ``s0`` is the total length.
    """

    def __init__(self, s: np.ndarray) -> None:
        p = s.shape[0]
        c = np.fft.rfft(s) / p
        c[1:] *= 2.0
        if p % 2 == 0:
            c[-1] *= 0.5
        self.mean = float(c[0].real)
        m = np.arange(1, c.shape[0])
        w = c[1:] / (2j * np.pi * m)
        # exact table at the nodes: L_j (by FFT) and s_j
        y = np.zeros(c.shape[0], dtype=complex)
        y[1:] = w * (p / 2)
        if p % 2 == 0:
            y[-1] = 0.0  # the Nyquist cosine's antiderivative vanishes at the nodes
        periodic = np.fft.irfft(y, n=p) - np.real(np.sum(w[: p // 2 - 1 if p % 2 == 0 else None]))
        self.grid_u = np.arange(p + 1) / p
        self.grid_L = np.append(self.mean * self.grid_u[:-1] + periodic, self.mean)
        self.grid_L[0] = 0.0
        self.grid_s = np.append(s, s[0])
        big = np.nonzero(np.abs(c[1:]) > 1e-16 * max(self.mean, 1e-300))[0]
        keep = int(big[-1]) + 1 if big.size else 0
        self.modes = m[:keep]
        self.coef = c[1 : keep + 1]

    def __call__(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``L(u)`` and ``s(u)`` at points ``u`` (M,), from the series."""
        L = self.mean * u
        s = np.full_like(u, self.mean)
        w = self.coef / (2j * np.pi * self.modes)
        for lo in range(0, u.shape[0], 512):  # blocks bound the (block, modes) matrix
            e = np.exp(2j * np.pi * np.outer(u[lo : lo + 512], self.modes))
            L[lo : lo + 512] += np.real(e @ w) - np.real(np.sum(w))
            s[lo : lo + 512] += np.real(e @ self.coef)
        return L, s

    def inverse(self, targets: np.ndarray) -> np.ndarray:
        """``u`` with ``L(u) = target`` for targets in ``[0, s0)``.

        Newton on the cubic Hermite interpolant of the node table (cheap, accurate to
        ``O(p^-4)``), then Newton on the series until the step is below ``1e-13``.
        """
        gu, gL, gs = self.grid_u, self.grid_L, self.grid_s
        j = np.clip(np.searchsorted(gL, targets, side="right") - 1, 0, gu.shape[0] - 2)
        h = gu[j + 1] - gu[j]
        L0, L1, d0, d1 = gL[j], gL[j + 1], gs[j] * h, gs[j + 1] * h
        x = np.clip((targets - L0) / np.maximum(L1 - L0, 1e-300), 0.0, 1.0)
        for _ in range(8):
            h00, h10 = 2 * x**3 - 3 * x**2 + 1, x**3 - 2 * x**2 + x
            h01, h11 = -2 * x**3 + 3 * x**2, x**3 - x**2
            f = h00 * L0 + h10 * d0 + h01 * L1 + h11 * d1 - targets
            df = (6 * x**2 - 6 * x) * (L0 - L1) + (3 * x**2 - 4 * x + 1) * d0 \
                + (3 * x**2 - 2 * x) * d1
            x = np.clip(x - f / np.maximum(df, 1e-300), 0.0, 1.0)
        u = gu[j] + x * h
        for _ in range(10):
            L, s = self(u)
            du = (L - targets) / s
            u = u - du
            if np.max(np.abs(du), initial=0.0) < 1e-9:
                break  # quadratic convergence: the next step would be below 1e-16
        return u


def _unresolved(samples: np.ndarray) -> float:
    """Largest ``m |c_m|`` over the top quarter of harmonics, relative to its peak (0..1)."""
    n = samples.shape[0]
    spec = np.abs(np.fft.rfft(samples, axis=0)).max(axis=1) * np.arange(n // 2 + 1)
    peak = float(spec.max())
    return 0.0 if peak == 0.0 else float(spec[max(1, n // 4) :].max() / peak)


def _times_closed(samples: np.ndarray, times: np.ndarray, period: float) -> None:
    """Reject non-closed data given with times: the closing speed must be like the others."""
    dt = np.diff(np.append(times, times[0] + period))
    steps = np.linalg.norm(np.diff(np.vstack([samples, samples[:1]]), axis=0), axis=1)
    rates = steps / dt
    typical = max(float(np.max(rates[:-1])), 1e-300)
    if rates[-1] > 4.0 * typical:
        raise ValueError(
            f"samples are not a closed loop: the closing step from t={times[-1]:.6g} back to "
            f"the first sample is {steps[-1]:.3g} rad ({rates[-1]:.3g} rad per time unit) but "
            f"the fastest step between samples is {typical:.3g} rad per time unit; pass one "
            f"full period of samples"
        )


def _suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in _SUFFIXES:
        raise ValueError(f"unknown stroke file type {path.suffix!r} (file {str(path)!r}); "
                         f"use one of {', '.join(_SUFFIXES)}")
    return suffix


_PERIOD_LINE = re.compile(r"^#\s*period\s*[=:]\s*(.*?)\s*$", re.IGNORECASE)


def _read_csv(path: Path) -> dict[str, Any]:
    text = path.read_text(encoding="utf-8")
    period = None
    header: list[str] | None = None
    columns: dict[str, list[float]] = {}
    for lineno, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        line = ",".join(row).strip()
        if not line:
            continue
        if line.startswith("#"):
            match = _PERIOD_LINE.match(line)
            if match:
                try:
                    value = float(match.group(1))
                except ValueError:
                    raise ValueError(f"{path}: line {lineno}: the period {match.group(1)!r} "
                                     f"is not a number; write e.g. '# period = 1.0'") from None
                if period is not None and value != period:
                    raise ValueError(f"{path}: line {lineno}: a second period {value} differs "
                                     f"from the first, {period}")
                period = value
            continue
        cells = [c.strip() for c in row]
        if header is None:
            header = [c.lower() for c in cells]
            unknown = [c for c in header if c not in _COLUMNS]
            missing = [c for c in ("theta1", "theta2") if c not in header]
            dup = sorted({c for c in header if header.count(c) > 1})
            if unknown or missing or dup:
                problems = []
                if missing:
                    problems.append(f"missing column(s) {', '.join(map(repr, missing))}")
                if unknown:
                    problems.append(f"unknown column(s) {', '.join(map(repr, unknown))}")
                if dup:
                    problems.append(f"repeated column(s) {', '.join(map(repr, dup))}")
                raise ValueError(
                    f"{path}: line {lineno}: {'; '.join(problems)} in the header {cells!r}; "
                    f"the first non-comment line must name the columns theta1, theta2 and "
                    f"optionally t, e.g. 't,theta1,theta2'"
                )
            columns = {c: [] for c in header}
            continue
        if len(cells) != len(header):
            raise ValueError(f"{path}: line {lineno} has {len(cells)} values {cells!r} but the "
                             f"header names {len(header)} columns {header!r}")
        for name, cell in zip(header, cells, strict=True):
            try:
                columns[name].append(float(cell))
            except ValueError:
                raise ValueError(f"{path}: line {lineno}, column {name!r}: {cell!r} is not a "
                                 f"number") from None
    if header is None:
        raise ValueError(f"{path}: no header line; a stroke CSV needs a header naming the "
                         f"columns theta1, theta2 and optionally t")
    return {"period": period, **columns}


def _read_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as err:
        raise ValueError(f"{path}: not valid JSON ({err})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: a stroke JSON file must hold an object "
                         f'{{"theta1": [...], "theta2": [...]}}, got {type(data).__name__}')
    unknown = [k for k in data if k not in _JSON_KEYS]
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {', '.join(map(repr, unknown))}; allowed "
                         f"keys are {', '.join(map(repr, _JSON_KEYS))}")
    missing = [k for k in ("theta1", "theta2") if k not in data]
    if missing:
        raise ValueError(f"{path}: missing key(s) {', '.join(map(repr, missing))}; a stroke "
                         f'JSON file needs {{"theta1": [...], "theta2": [...]}}')
    out: dict[str, Any] = {"period": None}
    period = data.get("period")
    if period is not None:
        if isinstance(period, bool) or not isinstance(period, int | float):
            raise ValueError(f"{path}: 'period' must be a number, got {period!r}")
        out["period"] = float(period)
    for key in ("t", "theta1", "theta2"):
        if key not in data:
            continue
        values = data[key]
        if not isinstance(values, list):
            raise ValueError(f"{path}: {key!r} must be a list of numbers, got {values!r:.60}")
        for i, v in enumerate(values):
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ValueError(f"{path}: {key}[{i}] = {v!r} is not a number")
        out[key] = [float(v) for v in values]
    return out


@dataclass(frozen=True, eq=False, repr=False)
class Stroke:
    """A closed stroke: samples ``theta(k T/N)`` (N, 2) in radians and the period ``T``.

    ``samples`` is validated by :func:`geoflap.dynamics.displacement.periodic_samples` (finite,
    closed,
    ``N >= MIN_SAMPLES``; a repeated endpoint is dropped) and stored as a read-only copy.
    """

    samples: np.ndarray
    period: float = 1.0

    def __post_init__(self) -> None:
        period = _check_period(self.period)
        arr = np.asarray(self.samples, dtype=float)
        if arr.ndim != 2:
            raise ValueError(f"samples must have shape (N, 2) (one loop of N samples), got "
                             f"shape {arr.shape}")
        arr = np.array(periodic_samples(arr, "samples"), dtype=float, copy=True)
        arr.flags.writeable = False
        object.__setattr__(self, "samples", arr)
        object.__setattr__(self, "period", period)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Stroke):
            return NotImplemented
        return self.period == other.period and np.array_equal(self.samples, other.samples)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        start = tuple(float(x) for x in self.samples[0])
        return f"Stroke(n={self.n}, period={self.period!r}, start={start!r})"

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_samples(
        cls,
        samples: np.ndarray,
        period: float = 1.0,
        times: np.ndarray | None = None,
        n: int | None = None,
    ) -> Stroke:
        """A stroke from samples, at the uniform times ``k T/N`` or at given ``times``.

        ``times`` (N,): strictly increasing, ``0 <= t < T``, any spacing (a last time equal to
        ``T`` is accepted when its sample repeats the first, and dropped). The loop is then
        resampled onto ``k T/n`` by a periodic cubic spline through the closed data
        (error ``O(h^4)`` in the largest time step ``h``); times already on the uniform
        grid keep the samples exactly. ``n`` defaults to the number of samples.
        """
        period = _check_period(period)
        if times is None:
            stroke = cls(samples, period)
            return stroke if n is None else stroke.resampled(n)
        arr = as_shapes(samples, "samples")
        t = np.asarray(times, dtype=float)
        if arr.ndim != 2:
            raise ValueError(f"samples must have shape (N, 2), got shape {arr.shape}")
        if t.ndim != 1 or t.shape[0] != arr.shape[0]:
            raise ValueError(f"times must have shape (N,) = ({arr.shape[0]},), one per sample, "
                             f"got shape {t.shape}")
        if not np.all(np.isfinite(t)):
            bad = int(np.argwhere(~np.isfinite(t))[0, 0])
            raise ValueError(f"times must be finite; times[{bad}] is {float(t[bad])}")
        if t.shape[0] > 1 and t[-1] == period and np.array_equal(arr[-1], arr[0]):
            arr, t = arr[:-1], t[:-1]
        if arr.shape[0] < MIN_SAMPLES:
            raise ValueError(f"samples has {arr.shape[0]} samples per loop; at least "
                             f"{MIN_SAMPLES} are needed")
        steps = np.diff(t)
        if np.any(steps <= 0):
            k = int(np.argmax(steps <= 0))
            raise ValueError(f"times must be strictly increasing; times[{k}] = {float(t[k])!r} "
                             f"is followed by times[{k + 1}] = {float(t[k + 1])!r}")
        out = np.flatnonzero((t < 0) | (t >= period))
        if out.size:
            k = int(out[0])
            raise ValueError(f"times must lie in [0, period) = [0, {period!r}); times[{k}] is "
                             f"{float(t[k])!r} (is the period right?)")
        _times_closed(arr, t, period)
        n_out = arr.shape[0] if n is None else _check_count(n)
        grid = np.arange(n_out) * (period / n_out)
        if n_out == arr.shape[0] and np.allclose(t, grid, rtol=0.0, atol=1e-12 * period):
            return cls(arr, period)
        from scipy.interpolate import CubicSpline

        spline = CubicSpline(np.append(t, t[0] + period), np.vstack([arr, arr[:1]]),
                             axis=0, bc_type="periodic")
        u = t[0] + np.mod(grid - t[0], period)  # fold into the spline's interval
        return cls(spline(u), period)

    @classmethod
    def from_fourier(
        cls,
        mean: np.ndarray,
        cos_coeffs: np.ndarray,
        sin_coeffs: np.ndarray,
        n: int = 256,
        period: float = 1.0,
    ) -> Stroke:
        """``theta(t) = mean + sum_{m=1..K} (a_m cos(2 pi m t/T) + b_m sin(2 pi m t/T))``.

        ``mean`` (2,), ``cos_coeffs = a`` and ``sin_coeffs = b`` (K, 2), radians. Needs
        ``n > 2K`` so every harmonic is resolved (then :meth:`fourier_coefficients` returns
        the same coefficients).
        """
        c0 = as_shapes(mean, "mean")
        a = as_shapes(cos_coeffs, "cos_coeffs")
        b = as_shapes(sin_coeffs, "sin_coeffs")
        if c0.shape != (2,):
            raise ValueError(f"mean must have shape (2,), got shape {c0.shape}")
        if a.ndim != 2 or a.shape != b.shape:
            raise ValueError(f"cos_coeffs and sin_coeffs must both have shape (K, 2), got "
                             f"{a.shape} and {b.shape}")
        n = _check_count(n)
        k = a.shape[0]
        if n <= 2 * k:
            raise ValueError(f"n must be > 2K = {2 * k} to resolve {k} harmonics, got n={n}")
        phase = 2.0 * np.pi * np.outer(np.arange(n), np.arange(1, k + 1)) / n
        samples = c0 + np.cos(phase) @ a + np.sin(phase) @ b
        return cls(samples, period)

    @classmethod
    def ellipse(
        cls,
        centre: np.ndarray,
        radii: np.ndarray,
        tilt: float = 0.0,
        n: int = 256,
        period: float = 1.0,
    ) -> Stroke:
        """``theta(t) = centre + R(tilt) (r1 cos(2 pi t/T), r2 sin(2 pi t/T))``.

        ``R(tilt)`` rotates counter-clockwise by ``tilt`` (rad). Radii of the same sign run
        counter-clockwise, opposite signs clockwise; one zero radius gives a reciprocal stroke
        (a segment traced out and back).
        """
        c = as_shapes(centre, "centre")
        r = as_shapes(radii, "radii")
        if c.shape != (2,) or r.shape != (2,):
            raise ValueError(f"centre and radii must have shape (2,), got {c.shape} and "
                             f"{r.shape}")
        if isinstance(tilt, bool) or not isinstance(tilt, numbers.Real) or not math.isfinite(
            tilt
        ):
            raise ValueError(f"tilt must be a finite angle in radians, got {_show(tilt)}")
        if r[0] == 0 and r[1] == 0:
            raise ValueError(f"radii must not both be zero (that is a point, not a stroke), "
                             f"got {tuple(float(x) for x in r)}")
        n = _check_count(n)
        phase = 2.0 * np.pi * np.arange(n) / n
        ct, st = math.cos(tilt), math.sin(tilt)
        x, y = r[0] * np.cos(phase), r[1] * np.sin(phase)
        samples = np.stack([c[0] + ct * x - st * y, c[1] + st * x + ct * y], axis=-1)
        return cls(samples, period)

    # ------------------------------------------------------------------ files
    @classmethod
    def load(cls, path: str | os.PathLike[str], period: float | None = None,
             n: int | None = None) -> Stroke:
        """Read a ``.csv`` or ``.json`` stroke file (formats in the module docstring).

        The period is the file's; ``period`` supplies it for files without one (a file whose
        period differs from ``period`` is an error). With a ``t`` column the samples are
        resampled onto the uniform grid as in :meth:`from_samples` (``n`` points, default
        as many as the file has).
        """
        p = Path(path)
        data = _read_csv(p) if _suffix(p) == ".csv" else _read_json(p)
        file_period = data["period"]
        if period is not None:
            period = _check_period(period)
            if file_period is not None and file_period != period:
                raise ValueError(f"{p}: the file's period {file_period!r} differs from "
                                 f"period={period!r}; drop the argument or fix the file")
        chosen = file_period if file_period is not None else (1.0 if period is None else period)
        try:
            chosen = _check_period(chosen)
        except ValueError as err:
            raise ValueError(f"{p}: {err}") from None
        th1, th2 = data["theta1"], data["theta2"]
        if not th1 and not th2:
            raise ValueError(f"{p}: the file holds no samples (a header or keys only)")
        if len(th1) != len(th2):
            raise ValueError(f"{p}: theta1 has {len(th1)} values but theta2 has {len(th2)}")
        samples = np.stack([np.asarray(th1, float), np.asarray(th2, float)], axis=-1)
        times = data.get("t")
        if times is not None and len(times) != len(th1):
            raise ValueError(f"{p}: t has {len(times)} values but theta1 has {len(th1)}")
        try:
            return cls.from_samples(samples, chosen, times, n)
        except ValueError as err:
            raise ValueError(f"{p}: {err}") from None

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the stroke (with ``t`` and the period) to ``.csv`` or ``.json``, atomically.

        Values are written with full precision (``repr``), so loading gives the same stroke.
        """
        p = Path(path)
        t = self.times
        if _suffix(p) == ".csv":
            lines = [
                "# geoflap stroke: theta1, theta2 in radians at times t (0 <= t < period)",
                f"# period = {self.period!r}",
                "t,theta1,theta2",
            ]
            lines += [f"{float(tk)!r},{float(a)!r},{float(b)!r}"
                      for tk, (a, b) in zip(t, self.samples, strict=True)]
            text = "\n".join(lines) + "\n"
        else:
            text = json.dumps({"period": self.period, "t": t.tolist(),
                               "theta1": self.samples[:, 0].tolist(),
                               "theta2": self.samples[:, 1].tolist()}, allow_nan=False) + "\n"
        atomic_write(p, text)
        return p

    # ------------------------------------------------------------------ sampling
    @property
    def n(self) -> int:
        """Number of samples ``N``."""
        return int(self.samples.shape[0])

    @property
    def times(self) -> np.ndarray:
        """Sample times ``t_k = k T/N`` (N,)."""
        return np.arange(self.n) * (self.period / self.n)

    @property
    def velocity(self) -> np.ndarray:
        """``d theta/dt`` at the samples (N, 2), rad per time unit (spectral derivative)."""
        return fourier.spectral_derivative(self.samples, self.period)

    @property
    def acceleration(self) -> np.ndarray:
        """``d2 theta/dt2`` of the interpolant at the samples (N, 2), rad per time unit^2.

        For even ``N`` this includes the Nyquist cosine (whose slope, but not curvature,
        vanishes at the samples), so it is the exact second derivative of the interpolant.
        """
        m = np.fft.rfftfreq(self.n, d=1.0 / self.n)
        factor = -((2.0 * np.pi * m / self.period) ** 2)
        spec = np.fft.rfft(self.samples, axis=0) * factor[:, None]
        return np.fft.irfft(spec, n=self.n, axis=0)

    def evaluate(self, t: np.ndarray, derivative: bool = False
                 ) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """The interpolant ``theta(t)`` at times ``t`` (M,) -> (M, 2); with ``d theta/dt``."""
        return fourier.interpolate(self.samples, np.atleast_1d(np.asarray(t, float)),
                                   self.period, derivative)

    def fourier_coefficients(self, k: int) -> FourierCoefficients:
        """``(mean, a, b)`` of the interpolant, ``a, b`` (k, 2) for harmonics ``1..k``.

        Harmonics the samples do not carry (``m > N/2``) are zero; for even ``N`` the
        Nyquist harmonic ``m = N/2`` is a pure cosine (``b = 0``).
        """
        if isinstance(k, bool) or not isinstance(k, numbers.Integral) or k < 0:
            raise ValueError(f"k (number of harmonics) must be an integer >= 0, got {_show(k)}")
        n = self.n
        spec = np.fft.rfft(self.samples, axis=0) / n
        mean = spec[0].real.copy()
        a = np.zeros((int(k), 2))
        b = np.zeros((int(k), 2))
        top = min(int(k), spec.shape[0] - 1)
        a[:top] = 2.0 * spec[1 : top + 1].real
        b[:top] = -2.0 * spec[1 : top + 1].imag
        if n % 2 == 0 and top == n // 2:
            a[top - 1] *= 0.5
            b[top - 1] = 0.0
        return FourierCoefficients(mean, a, b)

    # ------------------------------------------------------------------ new strokes
    def reversed(self) -> Stroke:
        """The same loop run backwards from the same start: samples 0, N-1, ..., 1."""
        return Stroke(np.roll(self.samples[::-1], 1, axis=0), self.period)

    def shifted(self, k: int) -> Stroke:
        """The same stroke started at sample ``k`` (any integer, taken modulo ``N``)."""
        if isinstance(k, bool) or not isinstance(k, numbers.Integral):
            raise ValueError(f"k must be an integer sample index, got {_show(k)}")
        return Stroke(np.roll(self.samples, -int(k), axis=0), self.period)

    def with_period(self, period: float) -> Stroke:
        """The same samples run in time ``period`` (velocities scale by ``T_old / T_new``)."""
        return Stroke(self.samples, _check_period(period))

    def resampled(self, n: int) -> Stroke:
        """The interpolant sampled at ``n`` uniform times
        (:func:`geoflap.geometry.fourier.resample`).

        For ``n >= N`` the interpolant is unchanged; for ``n < N`` harmonics above ``n/2``
        alias onto lower ones.
        """
        n = _check_count(n)
        return Stroke(fourier.resample(self.samples, n), self.period)

    def speed(self, kind: str = "euclidean", model: str | Model | None = None,
              params: LinkParams | None = None) -> np.ndarray:
        """Speed at the samples (N,): ``|thetadot|`` or ``|thetadot|_M`` per time unit."""
        kind, model, params = _check_kind(kind, model, params)
        return _speeds(self.samples, self.velocity, kind, model, params)

    def _arc_length(self, kind: str, model: Any, params: LinkParams) -> _ArcLength:
        """Arc length of the interpolant in ``u = t/T``, resolved to ``_ARC_TOL``."""
        p = self.n * 8
        while p < 2048:
            p *= 2
        while True:
            theta, dtheta = _fine(self.samples, p)
            s = _speeds(theta, dtheta, kind, model, params)
            mean = float(np.mean(s))
            if mean == 0.0 or np.min(s) <= 1e-9 * mean:
                j = int(np.argmin(s))
                t_stop = j * self.period / p
                raise ValueError(
                    f"the stroke stops (speed {s[j] / self.period:.3g} at t={t_stop:.6g}, "
                    f"mean {mean / self.period:.3g}); a constant-speed retiming of a loop "
                    f"with a stop or cusp is not a smooth stroke"
                )
            spec = np.abs(np.fft.rfft(s)) / p
            tail = float(np.max(spec[(3 * spec.shape[0]) // 4 :]))
            if tail <= _ARC_TOL * mean or 2 * p > _ARC_MAX_POINTS:
                break
            p *= 2
        if tail > _ARC_TOL * mean:
            warnings.warn(
                f"arc length resolved only to a relative {tail / mean:.1e} with {p} points "
                f"(the speed is not smooth enough); retimed() will be less accurate",
                RuntimeWarning,
                stacklevel=3,
            )
        return _ArcLength(s)

    def length(self, kind: str = "euclidean", model: str | Model | None = None,
               params: LinkParams | None = None) -> float:
        """Length of the loop: ``closed integral |dtheta|`` (rad) or ``|dtheta|_M``.

        Spectrally accurate (the speed's Fourier series on a fine grid); independent of the
        period and the timing.
        """
        kind, model, params = _check_kind(kind, model, params)
        theta, dtheta = _fine(self.samples, max(8 * self.n, 2048))
        return float(np.mean(_speeds(theta, dtheta, kind, model, params)))

    def retimed(
        self,
        kind: str = "euclidean",
        model: str | Model | None = None,
        params: LinkParams | None = None,
        n: int | None = None,
    ) -> Stroke:
        """The same loop, same start and period, run at constant speed.

        ``kind='euclidean'``: constant ``|thetadot|``; ``kind='metric'``: constant
        ``|thetadot|_M`` with ``M`` the reduced metric of ``model`` (``params`` default
        :data:`geoflap.model.params.PAPER`). The new samples are the old interpolant at the times
        ``u_j`` with ``L(u_j) = j L / n`` (``L`` the arc length, from the speed's Fourier
        series; ``u_j`` by Newton's method). Net motion does not change; torque effort does.
        The retimed stroke has more harmonics than the original when the speed varies a lot
        (the reduced metric of the flapper is strongly anisotropic, so ``kind='metric'``
        often needs several times ``N``). ``n=None``: the first of ``N, 2N, 4N, ...`` (up to
        ``max(N, 8192)``) whose velocity spectrum has decayed to ``1e-6`` of its peak (or to
        the original's level) in its top quarter; an explicit ``n`` is used as given. Either
        way a :class:`RuntimeWarning` says when the result is under-resolved.
        """
        kind, model, params = _check_kind(kind, model, params)
        arc = self._arc_length(kind, model, params)
        target = max(_RETIME_TOL, _unresolved(self.samples))
        if n is None:
            n = self.n
            while True:
                samples = self._retime_at(arc, n)
                tail = _unresolved(samples)
                if tail <= target or 2 * n > max(self.n, _RETIME_MAX_SAMPLES):
                    break
                n *= 2
        else:
            samples = self._retime_at(arc, _check_count(n))
            tail = _unresolved(samples)
        if tail > target:
            warnings.warn(
                f"the retimed stroke is under-resolved with n={n} samples: the top quarter of "
                f"its velocity spectrum is {tail:.1e} of its peak, so its speed is constant only "
                f"to roughly that level; pass a larger n, e.g. n={4 * n}",
                RuntimeWarning,
                stacklevel=2,
            )
        return Stroke(samples, self.period)

    def _retime_at(self, arc: _ArcLength, n: int) -> np.ndarray:
        u = arc.inverse(np.arange(n) * (arc.mean / n))
        samples = np.asarray(fourier.interpolate(self.samples, u))
        samples[0] = self.samples[0]
        return samples

    # ------------------------------------------------------------------ geometry
    def area(self, of: str = "interpolant") -> float:
        """Signed area enclosed, rad^2 (counter-clockwise positive, weighted by winding).

        ``of='interpolant'``: ``1/2 closed integral (theta1 dtheta2 - theta2 dtheta1)`` of the
        trigonometric interpolant, exactly ``pi sum_m m (a1_m b2_m - b1_m a2_m)``;
        ``of='polygon'``: the shoelace formula on the samples.
        """
        if of == "polygon":
            x, y = self.samples[:, 0], self.samples[:, 1]
            return float(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        if of != "interpolant":
            raise ValueError(f"of must be 'interpolant' or 'polygon', got {of!r}")
        _, a, b = self.fourier_coefficients(self.n // 2)
        m = np.arange(1, a.shape[0] + 1)
        return float(np.pi * np.sum(m * (a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1])))

    # ------------------------------------------------------------------ constraints
    def check_admissible(self, polygon: Any = None, allow_outside: bool = False,
                         tol: float = 1e-12) -> np.ndarray:
        """Distances (N,) of the samples outside ``polygon`` (0 inside), in its
        ``violation_unit`` (rad for polygons); the verdict is the whole interpolant's.

        ``polygon``: any admissible region (a :class:`geoflap.admissible.Polygon`, default the
        paper's diamond ``|theta1| + |theta2| <= pi``, or a
        :class:`geoflap.admissible.CollisionFree` set). Unless ``allow_outside``, raises
        :class:`ValueError` when the interpolant's largest violation
        (``polygon.curve_violation``) exceeds ``tol``, naming the samples outside (index,
        theta, excess) and the largest excess, or saying that the curve leaves the region
        between samples that are all inside.
        """
        if polygon is None:
            from geoflap.admissible.polygon import diamond

            polygon = diamond()
        if isinstance(tol, bool) or not isinstance(tol, numbers.Real) or not tol >= 0:
            raise ValueError(f"tol must be a number >= 0 (radians), got {_show(tol)}")
        excess = np.asarray(polygon.violation(self.samples), dtype=float)
        if allow_outside:
            return excess
        curve = float(polygon.curve_violation(self.samples))
        outside = np.nonzero(excess > tol)[0]
        if outside.size:
            first = ", ".join(
                f"k={k} theta=({self.samples[k, 0]:.6g}, {self.samples[k, 1]:.6g}) outside by "
                f"{excess[k]:.3g}"
                for k in outside[:5]
            )
            worst = int(np.argmax(excess))
            raise ValueError(
                f"stroke is not admissible: {outside.size} of {self.n} samples lie outside "
                f"{polygon!r} by more than tol={tol:g} (first: {first}"
                f"{', ...' if outside.size > 5 else ''}); largest excess {excess[worst]:.3g} rad "
                f"at k={worst}, {curve:.3g} on the interpolant; shrink the stroke or pass "
                f"allow_outside=True"
            )
        if curve > tol:
            raise ValueError(
                f"stroke is not admissible: all {self.n} samples lie inside {polygon!r} but "
                f"their trigonometric interpolant leaves it by {curve:.3g} "
                f"({polygon.violation_unit}) between samples; shrink the stroke, add samples "
                f"or pass allow_outside=True"
            )
        return excess

    def is_admissible(self, polygon: Any = None, tol: float = 1e-12) -> bool:
        """True when the whole interpolant lies inside ``polygon`` (default the diamond) up to
        ``tol`` (its ``curve_violation``)."""
        if polygon is None:
            from geoflap.admissible.polygon import diamond

            polygon = diamond()
        return float(polygon.curve_violation(self.samples)) <= tol

    def max_violation(self, polygon: Any = None) -> float:
        """The interpolant's largest violation of ``polygon`` (default the diamond), in its
        ``violation_unit``."""
        if polygon is None:
            from geoflap.admissible.polygon import diamond

            polygon = diamond()
        return float(polygon.curve_violation(self.samples))

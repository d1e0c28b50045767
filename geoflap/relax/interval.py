"""Interval arithmetic on NumPy arrays, with outward rounding: rigorous enclosures of the
generated ``curvature_metric_terms`` over boxes of shapes (:mod:`geoflap.relax.enclosure`).

An :class:`Interval` holds arrays ``lo <= hi``; every operation returns an interval that
contains every value the operation takes on members of its operands. Rounding: each endpoint
is moved outwards by ``|x| 2^-52 + 5e-324`` (at least one ulp) after every ``+ - * /``,
which covers IEEE round-to-nearest (as ``numpy.nextafter`` would, which measured 3x slower
here); integer powers by ``n + 2`` units of relative rounding; ``cos``/``sin`` take the
endpoint values moved out by two ulps (NumPy's ``cos``/``sin`` are within one ulp) and
``+-1`` whenever an extremum lies in the interval (decided with a ``1e-12`` margin, so a
near miss counts as a hit). Float constants are taken as the one-ulp interval around them
(a printed rational such as ``1/3`` is a rounded number). A NaN end (``0 * inf``) becomes
the whole line.

Why not :mod:`mpmath`'s ``iv``: it is scalar. The enclosures of one mesh take about a million
interval evaluations of a 300-operation expression; vectorised here they take seconds, there
hours. The tests check these operations against ``mpmath.iv``.
"""

from __future__ import annotations

import numbers

import numpy as np

__all__ = ["Interval", "cos", "sin"]

_TWO_PI = 2.0 * np.pi


_ULP = 2.0**-52  # |x| 2^-52 is at least one ulp of x; 5e-324 covers 0 and subnormals


def _down(x: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):  # an infinite end gives NaN: see _make
        return x - (np.abs(x) * _ULP + 5e-324)


def _up(x: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return x + (np.abs(x) * _ULP + 5e-324)


def _make(lo: np.ndarray, hi: np.ndarray) -> Interval:
    """An operation's result, unchecked; NaN ends (``0 * inf``, ``inf - inf``) become the
    whole line, which is always a valid enclosure."""
    out = Interval.__new__(Interval)
    out.lo = np.where(np.isnan(lo), -np.inf, lo)
    out.hi = np.where(np.isnan(hi), np.inf, hi)
    return out


class Interval:
    """Arrays ``lo <= hi`` (same shape) standing for every ``x`` with ``lo <= x <= hi``."""

    __slots__ = ("hi", "lo")
    __array_priority__ = 1000  # ``float_array * Interval`` defers to Interval.__rmul__

    def __init__(self, lo, hi=None) -> None:
        lo = np.asarray(lo, dtype=float)
        hi = lo if hi is None else np.asarray(hi, dtype=float)
        if lo.shape != hi.shape:
            raise ValueError(f"interval ends must have one shape, got {lo.shape} and {hi.shape}")
        if np.any(np.isnan(lo)) or np.any(np.isnan(hi)) or np.any(lo > hi):
            raise ValueError("an interval needs lo <= hi (and no NaN)")
        self.lo, self.hi = lo, hi

    @staticmethod
    def constant(c: float) -> Interval:
        """The one-ulp interval around the float ``c``."""
        v = np.asarray(c, dtype=float)
        return Interval(_down(v), _up(v))

    @property
    def width(self) -> np.ndarray:
        return self.hi - self.lo

    def contains(self, x) -> np.ndarray:
        """``lo <= x <= hi``, elementwise."""
        return (self.lo <= x) & (x <= self.hi)

    def intersect(self, other: Interval) -> Interval:
        """Both enclose the same values: keep the tighter ends."""
        return Interval(np.maximum(self.lo, other.lo), np.minimum(self.hi, other.hi))

    def _as_interval(self, other) -> Interval:
        if isinstance(other, Interval):
            return other
        if isinstance(other, numbers.Real) or isinstance(other, np.ndarray):
            return Interval.constant(other)
        return NotImplemented

    def __add__(self, other) -> Interval:
        o = self._as_interval(other)
        if o is NotImplemented:
            return o
        return _make(_down(self.lo + o.lo), _up(self.hi + o.hi))

    __radd__ = __add__

    def __neg__(self) -> Interval:
        return _make(-self.hi, -self.lo)

    def __sub__(self, other) -> Interval:
        o = self._as_interval(other)
        if o is NotImplemented:
            return o
        return _make(_down(self.lo - o.hi), _up(self.hi - o.lo))

    def __rsub__(self, other) -> Interval:
        return self._as_interval(other) - self

    def __mul__(self, other) -> Interval:
        o = self._as_interval(other)
        if o is NotImplemented:
            return o
        with np.errstate(invalid="ignore"):  # 0 * inf: NaN, then the whole line (_make)
            a, b, c, d = self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi
        lo = np.minimum(np.minimum(a, b), np.minimum(c, d))
        hi = np.maximum(np.maximum(a, b), np.maximum(c, d))
        return _make(_down(lo), _up(hi))

    __rmul__ = __mul__

    def reciprocal(self) -> Interval:
        """``1/x``; the whole line where the interval contains 0."""
        zero = (self.lo <= 0.0) & (self.hi >= 0.0)
        with np.errstate(divide="ignore", over="ignore"):  # those become the whole line
            lo, hi = _down(1.0 / self.hi), _up(1.0 / self.lo)
        return _make(np.where(zero, -np.inf, lo), np.where(zero, np.inf, hi))

    def __truediv__(self, other) -> Interval:
        o = self._as_interval(other)
        if o is NotImplemented:
            return o
        return self * o.reciprocal()

    def __rtruediv__(self, other) -> Interval:
        return self._as_interval(other) * self.reciprocal()

    def __pow__(self, n) -> Interval:
        if isinstance(n, float) and n.is_integer():  # SymPy's printer writes x**(-2.0)
            n = int(n)
        if isinstance(n, bool) or not isinstance(n, numbers.Integral):
            raise ValueError(f"Interval powers must be integers, got {n!r}")
        n = int(n)
        if n < 0:
            return (self ** (-n)).reciprocal()
        if n == 0:
            return _make(np.ones_like(self.lo), np.ones_like(self.lo))
        if n == 1:
            return self
        a, b = self.lo**n, self.hi**n
        if n % 2:
            lo, hi = a, b
        else:
            lo = np.where(self.lo >= 0, a, np.where(self.hi <= 0, b, 0.0))
            hi = np.maximum(a, b)
        rel = (n + 2) * np.finfo(float).eps
        return _make(_down(lo - np.abs(lo) * rel), _up(hi + np.abs(hi) * rel))

    def __repr__(self) -> str:
        return f"Interval(lo={self.lo!r}, hi={self.hi!r})"


def _trig(x: Interval, f, peak: float) -> Interval:
    """``f`` (cos or sin, which is 1 at ``peak + 2 k pi`` and -1 at ``peak + pi + 2 k pi``)."""
    a, b = f(x.lo), f(x.hi)
    lo, hi = _down(_down(np.minimum(a, b))), _up(_up(np.maximum(a, b)))
    margin = 1e-12 * (1.0 + np.abs(x.lo) + np.abs(x.hi))

    def hits(phase: float) -> np.ndarray:
        return (np.floor((x.hi - phase + margin) / _TWO_PI)
                >= np.ceil((x.lo - phase - margin) / _TWO_PI))

    wide = x.width >= _TWO_PI
    hi = np.where(wide | hits(peak), 1.0, np.minimum(hi, 1.0))
    lo = np.where(wide | hits(peak + np.pi), -1.0, np.maximum(lo, -1.0))
    return _make(lo, hi)


def cos(x):
    """``cos`` of an :class:`Interval` (or of plain numbers, as NumPy's)."""
    return _trig(x, np.cos, 0.0) if isinstance(x, Interval) else np.cos(x)


def sin(x):
    """``sin`` of an :class:`Interval` (or of plain numbers, as NumPy's)."""
    return _trig(x, np.sin, 0.5 * np.pi) if isinstance(x, Interval) else np.sin(x)

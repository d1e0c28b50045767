"""Is a sampled stroke's spectrum resolved? The tail measurement behind the CLI's noise check.

A stroke of ``N`` samples means its trigonometric interpolant with harmonics
``c_m``, ``m = 0..N/2`` (``numpy.fft.rfft(samples) / N``). Torques take second derivatives,
so the effort ``W`` weighs harmonic ``m`` by ``m^2 |c_m|`` (the acceleration's spectrum).
The *tail level* is the share of the RMS acceleration carried by the upper half of the
harmonics, ``m >= N/4``:

    tail = sqrt( sum_{m >= N/4} m^4 |c_m|^2 / sum_{m >= 1} m^4 |c_m|^2 )   (0..1).

A smooth, resolved stroke has it at rounding level (an ellipse: ``1e-16``); rounding noise in
a file flattens the spectrum, and the tail then dominates ``W`` (6 decimals at 4096 samples:
``W`` 3.3 times too large). :func:`flatness` tells the two kinds of tail apart: the RMS
amplitude of the harmonics ``[N/4, N/2]`` over that of ``[N/8, N/4)``, about 1 for a noise
floor (measured 0.83-1.05 for ellipses rounded to 6-10 decimals at 256-20,000 samples) and
well below it for a spectrum that still decays (0.02-0.07 for the optimiser's 48-node
optima, whose tail is real content of an under-resolved stroke, not noise).
:func:`smooth` removes the harmonics below a stated amplitude.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FLAT", "TAIL_TOL", "flatness", "smooth", "tail_level"]

#: Largest tail level accepted without ``--smooth`` (the tail then changes ``W`` by about
#: ``tail^2 = 1e-6`` relative).
TAIL_TOL = 1e-3


#: :func:`flatness` above this is a noise floor.
FLAT = 0.5


def _weighted(samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(samples, dtype=float)
    n = x.shape[0]
    c = np.fft.rfft(x - x.mean(axis=0), axis=0) / n
    m = np.arange(c.shape[0], dtype=float)
    power = (m[:, None] ** 4 * np.abs(c) ** 2).sum(axis=1)
    return m, power


def tail_level(samples: np.ndarray) -> float:
    """The tail level (module docstring) of samples ``(N, 2)``; 0 for a constant stroke."""
    m, power = _weighted(samples)
    n = np.asarray(samples).shape[0]
    total = float(power.sum())
    if not total > 0:
        return 0.0
    return float(np.sqrt(power[m >= n / 4].sum() / total))


def flatness(samples: np.ndarray) -> float:
    """RMS amplitude of the harmonics ``[N/4, N/2]`` over that of ``[N/8, N/4)`` (module
    docstring): about 1 for a noise floor, small for a decaying spectrum; 0 for ``N < 16``
    or a constant stroke."""
    x = np.asarray(samples, dtype=float)
    n = x.shape[0]
    if n < 16:
        return 0.0
    c = np.abs(np.fft.rfft(x - x.mean(axis=0), axis=0)).max(axis=1)
    below = float(np.sqrt(np.mean(c[n // 8: n // 4] ** 2)))
    return 0.0 if below == 0 else float(np.sqrt(np.mean(c[n // 4:] ** 2)) / below)


def smooth(samples: np.ndarray, tol: float) -> tuple[np.ndarray, int]:
    """The samples with every harmonic ``m >= 1`` of amplitude ``|c_m| < tol`` (radians, per
    coordinate) set to zero, and how many harmonics were removed."""
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a finite number > 0 (radians), got {tol!r}")
    x = np.asarray(samples, dtype=float)
    n = x.shape[0]
    c = np.fft.rfft(x, axis=0)
    amp = np.abs(c) / n * np.where(np.arange(c.shape[0]) == 0, 1.0, 2.0)[:, None]
    drop = amp < tol
    drop[0] = False
    c[drop] = 0.0
    return np.fft.irfft(c, n=n, axis=0), int(drop.any(axis=1).sum())

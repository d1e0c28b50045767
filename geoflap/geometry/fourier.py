"""Periodic samples: spectral derivatives and trigonometric interpolation.

A periodic signal is given by ``N`` samples at ``t_k = k T / N`` (``k = 0..N-1``, the first
sample is not repeated), as an array ``(..., N, d)``. Its trigonometric interpolant uses the
modes ``|m| < N/2`` and, for even ``N``, the Nyquist mode as a pure cosine (so the interpolant
is real and its derivative at the samples is the standard spectral derivative).
"""

from __future__ import annotations

import numpy as np


def _spectrum(samples: np.ndarray) -> tuple[np.ndarray, int]:
    """Coefficients ``c_m`` (..., K, d) with ``f(t) = Re sum_m c_m exp(2 pi i m t / T)``."""
    n = samples.shape[-2]
    coef = np.fft.rfft(samples, axis=-2) / n
    coef[..., 1:, :] *= 2.0
    if n % 2 == 0:
        coef[..., -1, :] *= 0.5
    return coef, n


def spectral_derivative(samples: np.ndarray, period: float = 1.0) -> np.ndarray:
    """``d/dt`` of the interpolant at the sample times, same shape as ``samples``."""
    samples = np.asarray(samples, dtype=float)
    n = samples.shape[-2]
    k = np.fft.rfftfreq(n, d=1.0 / n)
    factor = 2j * np.pi * k / period
    if n % 2 == 0:
        factor[-1] = 0.0  # the Nyquist cosine has zero slope at the samples
    spec = np.fft.rfft(samples, axis=-2) * factor[:, None]
    return np.fft.irfft(spec, n=n, axis=-2)


def interpolate(
    samples: np.ndarray, times: np.ndarray, period: float = 1.0, derivative: bool = False
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Trigonometric interpolant at arbitrary ``times`` (M,): values (..., M, d).

    With ``derivative=True`` also returns ``d/dt`` at those times.
    """
    samples = np.asarray(samples, dtype=float)
    coef, _ = _spectrum(samples)
    m = np.arange(coef.shape[-2])
    angle = 2 * np.pi * np.outer(np.asarray(times, dtype=float) / period, m)
    cos, sin = np.cos(angle), np.sin(angle)
    # for even n the Nyquist bin of rfft is real, so Re(c exp(i pi n t/T)) = c cos(pi n t/T).
    # The batch axes go into the columns: one real matrix product for all loops (a broadcast
    # matmul of a 2-D by a 3-D array would loop over the batch).
    lead, (k, d) = coef.shape[:-2], coef.shape[-2:]
    flat = np.moveaxis(coef, -2, 0).reshape(k, -1)  # (K, batch * d)
    re, im = np.ascontiguousarray(flat.real), np.ascontiguousarray(flat.imag)

    def back(x: np.ndarray) -> np.ndarray:
        return np.moveaxis(x.reshape((x.shape[0],) + lead + (d,)), 0, -2)

    values = back(cos @ re - sin @ im)
    if not derivative:
        return values
    w = 2 * np.pi * m / period
    deriv = back(-(sin * w) @ re - (cos * w) @ im)
    return values, deriv


def interpolate_grid(
    samples: np.ndarray, m: int, shift: float = 0.0, derivative: bool = False
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """The interpolant (period 1) at the shifted uniform grid ``t_j = (j + shift)/m``,
    ``j = 0..m-1``: values (..., m, d), by one FFT of length ``m`` (the same numbers as
    :func:`interpolate` at those times, in ``O(m log m)`` instead of ``O(m N)``)."""
    samples = np.asarray(samples, dtype=float)
    coef, _ = _spectrum(samples)
    k = np.arange(coef.shape[-2])
    if m < k.size:
        return interpolate(samples, (np.arange(m) + shift) / m, 1.0, derivative)
    a = coef * np.exp(2j * np.pi * k * shift / m)[:, None]
    values = np.real(np.fft.ifft(a, n=m, axis=-2)) * m
    if not derivative:
        return values
    deriv = np.real(np.fft.ifft(a * (2j * np.pi * k)[:, None], n=m, axis=-2)) * m
    return values, deriv


def resample(samples: np.ndarray, n: int) -> np.ndarray:
    """The same interpolant sampled at ``n`` equally spaced times."""
    samples = np.asarray(samples, dtype=float)
    return interpolate(samples, np.arange(n) / n)  # type: ignore[return-value]

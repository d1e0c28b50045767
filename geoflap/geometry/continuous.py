"""The continuous stroke: what ``N`` periodic samples mean, and how its integrals are computed.

Definition (the one used by :func:`geoflap.dynamics.efficiency.evaluate`, by
:class:`geoflap.stroke.Stroke` and by the admissibility tests). Samples ``theta_k`` at
``t_k = k T/N`` (``k = 0..N-1``) mean their trigonometric interpolant

    theta(t) = C_0 + sum_{1 <= m < N/2} 2 Re(C_m e^{2 pi i m t/T}) + [N even] C_{N/2} cos(pi N t/T),

``C_m = rfft(theta)_m / N``. For even ``N`` the Nyquist mode is the *pure cosine* (the only
real choice that passes through the samples). Its derivatives, and the quadrature, follow
that one function:

* at the samples themselves the Nyquist cosine has zero slope but curvature
  ``-(pi N/T)^2 C_{N/2} (-1)^k``, so :func:`derivatives` (velocity and acceleration at the
  samples) zeroes the Nyquist factor of the first derivative only;
* :func:`upsample` samples the same function at ``P > N`` points (zero padding, the Nyquist
  bin split equally between ``+N/2`` and ``-N/2``); there the Nyquist mode of the stroke is no
  longer the grid's Nyquist mode, and :func:`derivatives` of the fine samples are the exact
  derivatives of the interpolant.

Quadrature. An integrand ``g(t)`` built from ``theta, thetadot, thetaddot`` and the model's
(analytic, not band-limited) inertia is integrated by the trapezoidal rule on ``P`` points,
whose error is the aliased sum ``sum_{j != 0} g_hat(j P)``. The estimate used here is read off
the integrand's own ``P``-point spectrum ``G`` (:func:`quadrature_error`):
``e = G_hi * min(1, G_hi / G_mid)``, with ``G_hi`` the largest ``|G_m|`` for ``3P/8 <= m <= P/2``
and ``G_mid`` the largest for ``P/8 <= m <= P/4``; for a geometrically decaying spectrum
``rho^m`` the true error ``~ rho^P`` is far below ``e ~ rho^(3P/4)``, so ``e`` is a
conservative bound, and it costs one real FFT of the integrand. :func:`adaptive_integrals`
starts at the samples themselves (``P = N``: no overhead for resolved strokes) and doubles
``P`` for the strokes whose estimate exceeds ``rtol`` times the integral's scale (default
``1e-10``). An exact dealiased product is not available: the inertia ``M(theta)`` is not a
trigonometric polynomial of ``t``, so every integrand has an infinite spectrum.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: Default relative accuracy of every reported integral.
RTOL = 1e-10
#: Most quadrature points per stroke (``P``) the refinement may use.
MAX_POINTS = 1 << 16
#: Integrals smaller than this fraction of ``mean |g|`` are resolved in absolute terms
#: (``D`` of a reciprocal stroke is zero; its relative accuracy is meaningless).
SCALE_FLOOR = 1e-8
#: Spectral tails below this fraction of ``mean |g|`` are rounding noise (~50 eps).
NOISE = 1e-14


def spectrum(samples: np.ndarray) -> np.ndarray:
    """``C_m`` (..., N//2 + 1, d) of the interpolant: ``rfft / N`` along the sample axis."""
    return np.fft.rfft(np.asarray(samples, dtype=float), axis=-2) / samples.shape[-2]


def derivatives(samples: np.ndarray, period: float | np.ndarray = 1.0
                ) -> tuple[np.ndarray, np.ndarray]:
    """``(d theta/dt, d2 theta/dt2)`` of the interpolant at its own samples, (..., N, d) each.

    Exact for the definition above, including the Nyquist cosine of an even ``N`` (zero slope,
    non-zero curvature at the samples). ``period`` broadcasts over the leading axes.
    """
    vel, acc = _node_derivatives(np.asarray(samples, dtype=float))
    T = np.asarray(period, dtype=float)[..., None, None]
    return vel / T, acc / T**2


def upsample(samples: np.ndarray, points: int) -> np.ndarray:
    """The interpolant of ``samples`` (..., N, d) at ``points >= N`` uniform times, exactly."""
    return upsample_with_derivatives(samples, points, derivatives=False)[0]


def upsample_with_derivatives(samples: np.ndarray, points: int, derivatives: bool = True,
                              rfft: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
    """``(theta, d theta/du, d2 theta/du2)`` of the interpolant at ``points >= N`` uniform
    times ``u = j / points`` (period 1), each (..., points, d).

    The derivatives are taken on the stroke's own spectrum (modes above ``N/2`` exactly zero),
    not on the fine samples, so FFT rounding in the padded modes is not amplified by
    ``points^2``. ``points == N`` gives :func:`derivatives` at the samples. ``rfft``: the
    samples' ``np.fft.rfft`` along the sample axis, when already computed.
    """
    th = np.asarray(samples, dtype=float)
    n = th.shape[-2]
    raw = np.fft.rfft(th, axis=-2) if rfft is None else rfft
    if points == n:
        return (th, *_node_derivatives(th, raw)) if derivatives else (th,)
    if points < n:
        raise ValueError(f"upsample needs points >= N = {n}, got {points}")
    spec = raw * (points / n)
    if n % 2 == 0:
        spec[..., n // 2, :] *= 0.5  # the cosine's other half sits at -N/2
    k = spec.shape[-2]
    pad = np.zeros(th.shape[:-2] + (points // 2 + 1, th.shape[-1]), dtype=complex)
    pad[..., :k, :] = spec
    out = [np.fft.irfft(pad, n=points, axis=-2)]
    if derivatives:
        w = (2j * np.pi * np.arange(k))[:, None]
        pad[..., :k, :] = spec * w
        out.append(np.fft.irfft(pad, n=points, axis=-2))
        pad[..., :k, :] = spec * (w * w)
        out.append(np.fft.irfft(pad, n=points, axis=-2))
    return tuple(out)


def _node_derivatives(th: np.ndarray, spec: np.ndarray | None = None
                      ) -> tuple[np.ndarray, np.ndarray]:
    n = th.shape[-2]
    spec = np.fft.rfft(th, axis=-2) if spec is None else spec
    w = 2j * np.pi * np.fft.rfftfreq(n, d=1.0 / n)
    d1 = w.copy()
    if n % 2 == 0:
        d1[-1] = 0.0
    return (np.fft.irfft(spec * d1[:, None], n=n, axis=-2),
            np.fft.irfft(spec * (w * w)[:, None], n=n, axis=-2))


def interpolation_matrix(n: int, points: int) -> np.ndarray:
    """``L (points, n)`` with ``theta(j T/points) = sum_k L[j, k] theta_k`` (the same
    interpolant, so constraints at the fine points are linear in the samples)."""
    return upsample(np.eye(n)[:, :, None], points)[..., 0].T


def quadrature_error(integrand: np.ndarray) -> np.ndarray:
    """Estimated trapezoidal error of the mean of ``integrand`` (..., P) (module docstring)."""
    p = integrand.shape[-1]
    G = np.fft.rfft(integrand, axis=-1)
    top = G.shape[-1] - 1
    hi = np.abs(G[..., max(1, (3 * p) // 8):]).max(axis=-1) / p
    if top < 2:
        return hi
    mid = np.abs(G[..., max(1, p // 8): max(2, p // 4 + 1)]).max(axis=-1) / p
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(mid > 0, np.minimum(1.0, hi / mid), 1.0)
    return 2.0 * hi * ratio  # 2: the +P and -P aliases


@dataclass(frozen=True)
class Integrals:
    """Means over one period of ``k`` integrands, per stroke: ``values (B, k)``, the estimated
    error ``error (B, k)`` of each, the quadrature points ``points (B,)`` used, and
    ``resolved (B,)``: every estimate met the tolerance within :data:`MAX_POINTS`."""

    values: np.ndarray
    error: np.ndarray
    points: np.ndarray
    resolved: np.ndarray


def adaptive_integrals(
    integrands: Callable[[np.ndarray, np.ndarray], np.ndarray],
    samples: np.ndarray,
    rtol: float = RTOL,
    max_points: int = MAX_POINTS,
    checked: int | None = None,
    rfft: np.ndarray | None = None,
) -> Integrals:
    """Period means of ``integrands`` on the interpolant of ``samples (B, N, d)``.

    ``integrands(theta, dtheta, ddtheta, index)`` receives the interpolant and its first two
    derivatives in ``u = t/T`` at ``P`` uniform points, each ``(b, P, d)``
    (:func:`upsample_with_derivatives`), for the strokes ``index (b,)``, and returns
    ``(b, k, P)`` integrand samples (time last: the FFT of the tail test runs on rows).
    Starting at ``P = N`` (the samples themselves), strokes whose estimate
    (:func:`quadrature_error`) exceeds ``rtol * max(|mean|, SCALE_FLOOR * mean |g|)`` in any
    column are upsampled to ``2P`` and computed again, up to ``max_points``. A column whose
    tail is at the rounding level (``NOISE * mean |g|``) counts as resolved: its truncation
    error is below what rounding lets anyone measure. Only the first
    ``checked`` columns (default all) take part in the test; the others are computed on the
    grid those need. ``rfft``: ``np.fft.rfft(samples, axis=1)`` when already computed.
    """
    if not (isinstance(rtol, float | int) and rtol > 0):
        raise ValueError(f"rtol must be a number > 0, got {rtol!r}")
    th = np.asarray(samples, dtype=float)
    b, n = th.shape[0], th.shape[1]
    todo = np.arange(b)
    values = error = None
    points = np.full(b, n)
    resolved = np.zeros(b, dtype=bool)
    p = n
    while todo.size:
        raw = None if rfft is None else (rfft if todo.size == b else rfft[todo])
        g = integrands(*upsample_with_derivatives(th[todo], p, rfft=raw), todo)
        mean = g.mean(axis=-1)
        err = quadrature_error(g)
        good = err <= rtol * np.abs(mean)
        again = np.nonzero(~np.all(good[..., :checked], axis=-1))[0]
        if again.size:  # the floors need mean |g|: only for the strokes that fail without them
            size = np.abs(g[again]).mean(axis=-1)
            good[again] = err[again] <= np.maximum(
                rtol * np.maximum(np.abs(mean[again]), SCALE_FLOOR * size), NOISE * size)
        ok = np.all(good[..., :checked], axis=-1)
        if values is None:
            values, error = np.empty((b, g.shape[-2])), np.empty((b, g.shape[-2]))
        values[todo], error[todo], points[todo] = mean, err, p
        resolved[todo] = ok
        if 2 * p > max_points:
            break
        todo = todo[~ok]
        p *= 2
    return Integrals(values, error, points, resolved)

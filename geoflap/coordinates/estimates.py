"""Net motion of a stroke, exactly and by the three estimates of the geometric toolkit.

A stroke is ``N`` periodic samples ``q(t_k)``, ``t_k = k/N`` of one period, ``(..., N, 2)``
(its trigonometric interpolant); ``xi(t) = -A(q(t)) qdot(t)`` in a body frame
(:class:`~geoflap.coordinates.frame_change.BodyFrame`). Each result is ``(x, y, beta)`` in the
frame at the stroke's start:

* ``exact``: ``g(T)`` of ``g^-1 dg/dt = xi``, ``g(0) = e``: 4th-order Magnus steps with the
  exact SE(2) exponential (``steps``, default ``max(4 N, 512)``).
* ``bvi``: the body-velocity integral ``integral_0^T xi dt = -closed integral of A . dq``
  (Hatton & Choset): trapezoidal rule on ``M`` equally spaced times (spectrally accurate).
* ``cbvi``: the corrected BVI, the area integral of the constraint curvature (total Lie
  bracket) ``F = -DA = -dA + [A_1, A_2]`` over the enclosed region, counted with the loop's
  winding number (GeometricSystemPlotter's ``cBVI``; by Green's theorem ``closed integral of G
  dq_2`` with ``G(q) = integral_{c}^{q_1} F(s, q_2) ds``, Gauss-Legendre in ``s``).
* ``second_order``: ``exp(Omega_1 + Omega_2)``, the Magnus series to second order in the
  body velocity, ``Omega_1 = integral xi dt`` (the BVI) and ``Omega_2 = 1/2 integral_0^T
  [Xi(t), xi(t)] dt``, ``Xi(t) = integral_0^t xi``, for ``dg/dt = g xi`` (the bracket sign of
  right-multiplication). ``Omega_2`` is evaluated in Fourier space: with ``xi = Omega_1 + sum_k
  c_k exp(2 pi i k t)`` and ``Q`` the zero-mean antiderivative of ``xi - Omega_1``,
  ``Omega_2 = 1/2 ([Omega_1, Q(0)] + mean_t [Q(t) - Q(0), xi(t)])``, spectrally accurate.

``bvi`` and ``cbvi`` are se(2) vectors set beside the group element ``g = (x, y, beta)`` as the
field does; ``exp`` and the identity differ at fourth order in the stroke's size, beyond the
estimates' own errors. The two area-type estimates agree with ``log g(T)`` to second order:
their errors are third order (``bvi`` is second order unless ``[A_1, A_2]`` is small, which is
what optimal coordinates arrange).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geoflap.coordinates import adapter
from geoflap.coordinates.frame_change import BodyFrame, curvature

se2 = adapter.se2
fourier = adapter.fourier

#: Names of the estimates, in report order.
ESTIMATES = ("exact", "bvi", "cbvi", "second_order")


@dataclass(frozen=True)
class NetMotionEstimates:
    """The exact net motion and its estimates, each ``(..., 3)`` as ``(x, y, beta)``."""

    exact: np.ndarray
    bvi: np.ndarray
    cbvi: np.ndarray
    second_order: np.ndarray
    frame: str

    def as_dict(self) -> dict[str, dict[str, float]]:
        """``{name: {"x": .., "y": .., "beta": ..}}`` (one stroke)."""
        return {name: dict(zip(adapter.SE2_ROWS, map(float, np.ravel(getattr(self, name))),
                               strict=True)) for name in ESTIMATES}

    def errors(self) -> dict[str, np.ndarray]:
        """Error of each estimate against ``exact``: ``(translation, rotation) (..., 2)``, the
        norm of the ``(x, y)`` difference and ``|beta|`` difference."""
        out = {}
        for name in ESTIMATES[1:]:
            d = getattr(self, name) - self.exact
            out[name] = np.stack([np.hypot(d[..., 0], d[..., 1]), np.abs(d[..., 2])], axis=-1)
        return out


def _velocities(frame: BodyFrame, th: np.ndarray, times: np.ndarray) -> np.ndarray:
    pos, vel = fourier.interpolate(th, times, derivative=True)
    A = frame.connection(pos)
    return -np.einsum("...ri,...i->...r", A, vel)


def exact_net_motion(frame: BodyFrame, samples: np.ndarray, steps: int | None = None
                     ) -> np.ndarray:
    """``g(T) (..., 3)`` by 4th-order Magnus steps ``exp(h/2 (X1 + X2) + sqrt(3)/12 h^2 [X1,
    X2])``, ``X`` at the two Gauss points of each step."""
    th = adapter.periodic_samples(samples)
    steps = max(4 * th.shape[-2], 512) if steps is None else int(steps)
    if steps < 1:
        raise ValueError(f"steps must be a positive integer, got {steps}")
    h = 1.0 / steps
    c = np.array([0.5 - np.sqrt(3) / 6, 0.5 + np.sqrt(3) / 6])
    X = _velocities(frame, th, ((np.arange(steps)[:, None] + c) * h).ravel())
    X = X.reshape(*th.shape[:-2], steps, 2, 3)
    X1, X2 = X[..., 0, :], X[..., 1, :]
    inc = se2.exp(0.5 * h * (X1 + X2) + (np.sqrt(3) / 12) * h * h * se2.bracket(X1, X2))
    g = np.zeros(th.shape[:-2] + (3,))
    for k in range(steps):
        g = se2.compose(g, inc[..., k, :])
    return g


def body_velocity_integral(frame: BodyFrame, samples: np.ndarray, points: int | None = None
                           ) -> np.ndarray:
    """``integral_0^T xi dt (..., 3)`` (trapezoidal rule on ``points`` equal times)."""
    th = adapter.periodic_samples(samples)
    M = max(4 * th.shape[-2], 512) if points is None else int(points)
    return _velocities(frame, th, np.arange(M) / M).mean(axis=-2)


def second_order(frame: BodyFrame, samples: np.ndarray, points: int | None = None
                 ) -> np.ndarray:
    """``exp(Omega_1 + Omega_2) (..., 3)`` (see the module docstring)."""
    th = adapter.periodic_samples(samples)
    M = max(4 * th.shape[-2], 512) if points is None else int(points)
    xi = _velocities(frame, th, np.arange(M) / M)  # (..., M, 3)
    om1 = xi.mean(axis=-2)
    spec = np.fft.rfft(xi, axis=-2)
    k = np.fft.rfftfreq(M, d=1.0 / M)
    div = 2j * np.pi * k
    div[0] = 1.0
    spec = spec / div[:, None]
    spec[..., 0, :] = 0.0
    if M % 2 == 0:
        spec[..., -1, :] = 0.0
    Q = np.fft.irfft(spec, n=M, axis=-2)
    Q0 = Q[..., 0, :]
    om2 = 0.5 * (se2.bracket(om1, Q0)
                 + se2.bracket(Q - Q0[..., None, :], xi).mean(axis=-2))
    return se2.exp(om1 + om2)


def corrected_bvi(frame: BodyFrame, samples: np.ndarray, points: int | None = None,
                  order: int = 24) -> np.ndarray:
    """Area integral of ``F = -DA`` with the winding number, ``(..., 3)`` (Green's theorem)."""
    th = adapter.periodic_samples(samples)
    M = max(4 * th.shape[-2], 512) if points is None else int(points)
    pos, vel = fourier.interpolate(th, np.arange(M) / M, derivative=True)
    ref = th[..., 0].mean(axis=-1)[..., None]  # (..., 1)
    x, w = np.polynomial.legendre.leggauss(order)
    u, w = 0.5 * (x + 1.0), 0.5 * w
    s = ref[..., None] + (pos[..., 0] - ref)[..., None] * u  # (..., M, order)
    pts = np.stack([s, np.broadcast_to(pos[..., 1][..., None], s.shape)], axis=-1)
    F = curvature(frame, pts)  # (..., M, order, 3)
    G = np.einsum("...mqk,q->...mk", F, w) * (pos[..., 0] - ref)[..., None]
    return np.einsum("...mk,...m->...k", G, vel[..., 1]) / M


def estimates(frame: BodyFrame, samples: np.ndarray, steps: int | None = None,
              points: int | None = None) -> NetMotionEstimates:
    """The exact net motion, BVI, corrected BVI and second-order estimate of a stroke."""
    return NetMotionEstimates(
        exact=exact_net_motion(frame, samples, steps),
        bvi=body_velocity_integral(frame, samples, points),
        cbvi=corrected_bvi(frame, samples, points),
        second_order=second_order(frame, samples, points),
        frame=frame.name,
    )

"""The group SE(2) in coordinates ``(x, y, beta)`` and its Lie algebra.

An algebra element ``X = (v_x, v_y, omega)`` is the matrix ``[[0, -omega, v_x], [omega, 0,
v_y], [0, 0, 0]]``; a group element ``g = (x, y, beta)`` is ``[[cos b, -sin b, x], [sin b,
cos b, y], [0, 0, 1]]``. All functions broadcast over leading axes; the last axis has length 3.
"""

from __future__ import annotations

import numpy as np


def bracket(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Lie bracket ``[X, Y] = XY - YX``: ``(w_X J v_Y - w_Y J v_X, 0)``, ``J v = (-v_y, v_x)``."""
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    out = np.empty(np.broadcast_shapes(X.shape, Y.shape))
    out[..., 0] = -X[..., 2] * Y[..., 1] + Y[..., 2] * X[..., 1]
    out[..., 1] = X[..., 2] * Y[..., 0] - Y[..., 2] * X[..., 0]
    out[..., 2] = 0.0
    return out


def _sinc_terms(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``sin(w)/w`` and ``(1 - cos w)/w`` with their series near ``w = 0``."""
    small = np.abs(w) < 1e-4
    ws = np.where(small, 1.0, w)
    w2 = w * w
    s = np.where(small, 1 - w2 / 6 + w2 * w2 / 120, np.sin(ws) / ws)
    c = np.where(small, w / 2 - w * w2 / 24, (1 - np.cos(ws)) / ws)
    return s, c


def exp(X: np.ndarray) -> np.ndarray:
    """Exponential map ``se(2) -> SE(2)`` (exact): rotation ``omega``, translation
    ``V(omega) v``."""
    X = np.asarray(X, dtype=float)
    w = X[..., 2]
    s, c = _sinc_terms(w)
    out = np.empty(X.shape)
    out[..., 0] = s * X[..., 0] - c * X[..., 1]
    out[..., 1] = c * X[..., 0] + s * X[..., 1]
    out[..., 2] = w
    return out


def log(g: np.ndarray) -> np.ndarray:
    """Inverse of :func:`exp` for ``|beta| < pi``."""
    g = np.asarray(g, dtype=float)
    w = g[..., 2]
    s, c = _sinc_terms(w)
    det = s * s + c * c
    out = np.empty(g.shape)
    out[..., 0] = (s * g[..., 0] + c * g[..., 1]) / det
    out[..., 1] = (-c * g[..., 0] + s * g[..., 1]) / det
    out[..., 2] = w
    return out


def compose(g: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Group product ``g h``."""
    g = np.asarray(g, dtype=float)
    h = np.asarray(h, dtype=float)
    cb, sb = np.cos(g[..., 2]), np.sin(g[..., 2])
    out = np.empty(np.broadcast_shapes(g.shape, h.shape))
    out[..., 0] = g[..., 0] + cb * h[..., 0] - sb * h[..., 1]
    out[..., 1] = g[..., 1] + sb * h[..., 0] + cb * h[..., 1]
    out[..., 2] = np.angle(np.exp(1j * (g[..., 2] + h[..., 2])))
    return out


def act(g: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Image ``g . p`` of points ``p (..., 2)``."""
    g = np.asarray(g, dtype=float)
    p = np.asarray(p, dtype=float)
    cb, sb = np.cos(g[..., 2]), np.sin(g[..., 2])
    out = np.empty(np.broadcast_shapes(g.shape[:-1], p.shape[:-1]) + (2,))
    out[..., 0] = g[..., 0] + cb * p[..., 0] - sb * p[..., 1]
    out[..., 1] = g[..., 1] + sb * p[..., 0] + cb * p[..., 1]
    return out

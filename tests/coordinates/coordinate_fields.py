"""Synthetic body frames whose connections are known in closed form (SymPy, exact
derivatives); each a cached function, so one instance per process."""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp


class SymbolicFrame:
    """A body frame with ``A(q) (3, n)`` given as SymPy expressions in ``q0..q{n-1}``."""

    def __init__(self, name, qs, A, metric=None):
        self.name, self.dim = name, len(qs)
        A = sp.Array(A)
        dA = sp.Array([A.diff(q).tolist() for q in qs])
        self._A = self._entries(qs, A)
        self._dA = self._entries(qs, dA)
        self._M = None if metric is None else self._entries(qs, sp.Array(metric))

    @staticmethod
    def _entries(qs, arr):
        """One NumPy function per entry (constant entries broadcast)."""
        return {idx: sp.lambdify(qs, arr[idx], "numpy") for idx in np.ndindex(*arr.shape)}

    @staticmethod
    def _eval(fns, q, shape):
        q = np.asarray(q, dtype=float)
        cols = [q[..., k] for k in range(q.shape[-1])]
        full = np.empty(q.shape[:-1] + shape)
        for idx, fn in fns.items():
            full[(..., *idx)] = fn(*cols)
        return full

    def connection(self, q, derivative=False):
        A = self._eval(self._A, q, (3, self.dim))
        if not derivative:
            return A
        return A, self._eval(self._dA, q, (self.dim, 3, self.dim))

    def metric(self, q):
        return self._eval(self._M, q, (2, 2))


def gauge_connection(qs, b, p):
    """``A = -h0^-1 dh0`` for ``h0 = (R(b) p, b)``: rows ``-(d p + d b J p)`` and ``-d b``.
    SE(2)'s analogue of an exact one-form: flat, every stroke's net motion is the identity,
    and the frame change ``h = h0^-1`` removes it entirely."""
    db = [sp.diff(b, q) for q in qs]
    rows = [[-(sp.diff(p[0], q) - d * p[1]) for q, d in zip(qs, db, strict=True)],
            [-(sp.diff(p[1], q) + d * p[0]) for q, d in zip(qs, db, strict=True)],
            [-d for d in db]]
    return rows


Q2 = sp.symbols("q0 q1")
B2 = 0.4 * sp.sin(Q2[0]) * sp.cos(Q2[1] / 2) + 0.2 * Q2[1]
P2 = (0.3 * sp.exp(Q2[0] / 2) - 0.1 * Q2[1] ** 2, 0.25 * sp.sin(Q2[0] + Q2[1]))
METRIC2 = [[2 + sp.sin(Q2[0]), 0.4 * sp.cos(Q2[0] + Q2[1])],
           [0.4 * sp.cos(Q2[0] + Q2[1]), 1.5 + 0.3 * Q2[1] ** 2]]


@functools.cache
def gauge_frame():
    """A pure-gauge (exact) SE(2) connection with rotation, 2-D."""
    return SymbolicFrame("gauge", Q2, gauge_connection(Q2, B2, P2), METRIC2)


@functools.cache
def gradient_frame():
    """Each translational row a gradient, no rotation: ``A = (grad f_x, grad f_y, 0)``."""
    fx = sp.sin(Q2[0]) * sp.exp(Q2[1] / 3)
    fy = sp.cos(Q2[0] * Q2[1]) + Q2[0] ** 2 / 4
    A = [[sp.diff(fx, q) for q in Q2], [sp.diff(fy, q) for q in Q2], [0, 0]]
    return SymbolicFrame("gradient", Q2, A, METRIC2)


@functools.cache
def curved_frame():
    """The gauge connection plus a part with curvature in every row."""
    A = sp.Matrix(gauge_connection(Q2, B2, P2))
    A += sp.Matrix([[0.5 + 0.2 * Q2[1] ** 2, 0], [0, -0.3 + 0.1 * Q2[0]],
                    [-0.4 * Q2[1] * (1 + 0.2 * Q2[0]), 0.3 * Q2[0]]])
    return SymbolicFrame("curved", Q2, A.tolist(), METRIC2)


@functools.cache
def gauge_frame_3d():
    qs = sp.symbols("q0 q1 q2")
    b = 0.3 * sp.sin(qs[0] + qs[2] / 2) + 0.1 * qs[1] * qs[2]
    p = (0.2 * sp.cos(qs[1]) * qs[2], 0.3 * sp.exp(0.3 * qs[0]) - 0.1 * qs[2] ** 2)
    return SymbolicFrame("gauge3", qs, gauge_connection(qs, b, p))

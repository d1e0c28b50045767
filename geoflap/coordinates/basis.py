"""Polynomials of total degree ``<= p`` in ``n`` variables, in a tensor Legendre basis.

On the box ``lo <= q <= hi`` the variable ``u_k = (2 q_k - lo_k - hi_k) / (hi_k - lo_k)`` lies
in ``[-1, 1]``; the basis functions are ``phi_a(q) = prod_k P_{a_k}(u_k)`` over the multi-indices
``|a| <= p`` (``P_m`` the Legendre polynomials), ordered by total degree then
lexicographically. Values, gradients and Hessians are exact (three-term recurrences for
``P_m, P_m', P_m''``). Arrays: values ``(..., B)``, gradients ``(..., n, B)``, Hessians
``(..., n, n, B)``, ``B`` the number of basis functions.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np


def legendre_table(u: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``P_m(u), P_m'(u), P_m''(u)`` for ``m = 0..p``, each ``(..., p + 1)``.

    ``(m+1) P_{m+1} = (2m+1) u P_m - m P_{m-1}``, ``P_{m+1}' = P_{m-1}' + (2m+1) P_m`` and its
    derivative ``P_{m+1}'' = P_{m-1}'' + (2m+1) P_m'``.
    """
    u = np.asarray(u, dtype=float)
    P = np.zeros(u.shape + (p + 1,))
    D = np.zeros_like(P)
    D2 = np.zeros_like(P)
    P[..., 0] = 1.0
    if p >= 1:
        P[..., 1] = u
        D[..., 1] = 1.0
    for m in range(1, p):
        P[..., m + 1] = ((2 * m + 1) * u * P[..., m] - m * P[..., m - 1]) / (m + 1)
        D[..., m + 1] = D[..., m - 1] + (2 * m + 1) * P[..., m]
        D2[..., m + 1] = D2[..., m - 1] + (2 * m + 1) * D[..., m]
    return P, D, D2


@dataclass(frozen=True)
class LegendreBasis:
    """Total-degree-``degree`` polynomials on the box ``[lo, hi]`` (the region's bounding box).

    ``constant=False`` drops the constant function (a potential is fixed only up to one).
    """

    lo: tuple[float, ...]
    hi: tuple[float, ...]
    degree: int
    constant: bool = True

    def __post_init__(self) -> None:
        if isinstance(self.degree, bool) or not isinstance(self.degree, int | np.integer) or \
                self.degree < 1:
            raise ValueError(f"degree must be an integer >= 1, got {self.degree!r}")
        if len(self.lo) != len(self.hi) or not all(
                a < b for a, b in zip(self.lo, self.hi, strict=True)):
            raise ValueError(f"need lo < hi in every variable, got {self.lo}, {self.hi}")

    @property
    def dim(self) -> int:
        return len(self.lo)

    @property
    def indices(self) -> np.ndarray:
        """Multi-indices ``(B, n)``."""
        n, p = self.dim, int(self.degree)
        idx = [a for a in itertools.product(range(p + 1), repeat=n) if sum(a) <= p]
        idx.sort(key=lambda a: (sum(a), tuple(-x for x in a)))
        if not self.constant:
            idx = idx[1:]
        return np.array(idx, dtype=int).reshape(-1, n)

    @property
    def size(self) -> int:
        return len(self.indices)

    def _scaled(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = np.array(self.lo), np.array(self.hi)
        q = np.asarray(q, dtype=float)
        if q.shape[-1] != self.dim:
            raise ValueError(f"points must have a last axis of length {self.dim}, got shape "
                             f"{q.shape}")
        return (2.0 * q - lo - hi) / (hi - lo), 2.0 / (hi - lo)

    def evaluate(self, q: np.ndarray, order: int = 0) -> tuple[np.ndarray, ...]:
        """Values ``(..., B)``, with ``order >= 1`` gradients ``(..., n, B)``, with ``order
        2`` Hessians ``(..., n, n, B)`` (derivatives with respect to ``q``)."""
        u, s = self._scaled(q)
        n, p = self.dim, int(self.degree)
        idx = self.indices
        tabs = [legendre_table(u[..., k], p) for k in range(n)]
        # factor k of each basis function, with its first and second derivatives
        f = [tabs[k][0][..., idx[:, k]] for k in range(n)]
        df = [tabs[k][1][..., idx[:, k]] * s[k] for k in range(n)]
        ddf = [tabs[k][2][..., idx[:, k]] * s[k] ** 2 for k in range(n)]
        val = np.prod(np.stack(f), axis=0)
        if order == 0:
            return (val,)

        def product(factors: dict[int, np.ndarray]) -> np.ndarray:
            out = np.ones_like(val)
            for k in range(n):
                out = out * factors.get(k, f[k])
            return out

        grad = np.stack([product({k: df[k]}) for k in range(n)], axis=-2)
        if order == 1:
            return val, grad
        hess = np.empty(val.shape[:-1] + (n, n, val.shape[-1]))
        for i in range(n):
            for j in range(n):
                hess[..., i, j, :] = product({i: ddf[i]}) if i == j else product(
                    {i: df[i], j: df[j]})
        return val, grad, hess

    def combine(self, q: np.ndarray, coef: np.ndarray, order: int = 0) -> tuple[np.ndarray, ...]:
        """The polynomials ``sum_a coef[a, f] phi_a`` at ``q``: values ``(..., F)``, with
        ``order >= 1`` gradients ``(..., n, F)``, with ``order 2`` Hessians ``(..., n, n,
        F)``. Cheaper than :meth:`evaluate` for few polynomials at many points: the
        coefficients go into a dense ``(p+1)^n`` tensor contracted one variable at a time."""
        u, s = self._scaled(q)
        n, p = self.dim, int(self.degree)
        coef = np.asarray(coef, dtype=float)
        dense = np.zeros((p + 1,) * n + coef.shape[1:])
        dense[tuple(self.indices.T)] = coef
        flat_u = u.reshape(-1, n)
        tabs = [legendre_table(flat_u[:, k], p) for k in range(n)]

        def contract(derivs: tuple[int, ...]) -> np.ndarray:
            # derivs[k]: order of the derivative in variable k
            T = np.einsum("pi,i...->p...", tabs[0][derivs[0]] * s[0] ** derivs[0], dense)
            for k in range(1, n):
                T = np.einsum("pi,pi...->p...", tabs[k][derivs[k]] * s[k] ** derivs[k], T)
            return T.reshape(u.shape[:-1] + coef.shape[1:])

        zero = (0,) * n
        val = contract(zero)
        if order == 0:
            return (val,)

        def bump(*ks: int) -> tuple[int, ...]:
            d = list(zero)
            for k in ks:
                d[k] += 1
            return tuple(d)

        grad = np.stack([contract(bump(k)) for k in range(n)], axis=u.ndim - 1)
        if order == 1:
            return val, grad
        hess = np.stack([np.stack([contract(bump(i, j)) for j in range(n)], axis=u.ndim - 1)
                         for i in range(n)], axis=u.ndim - 1)
        return val, grad, hess

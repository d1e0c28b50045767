"""Rigorous per-triangle bounds of the displacement density ``F`` and of the metric ``M``, by
interval arithmetic (:mod:`geoflap.interval`) on the generated ``curvature_metric_terms``:
the inputs that make :func:`geoflap.bound.certified_bound` a proof rather than an estimate.

For a box ``X`` of shapes with centre ``c``, a smooth ``f`` with the interval extension
``[f]`` lies in ``[f](X)`` (natural extension) and in ``[f](c) + [grad f](X) . (X - c)``
(mean-value form: the mean-value theorem along the segment from ``c``); the bound is their
intersection. The mean-value form overestimates by ``O(width^2)``, the natural one by
``O(width)``. Each triangle is covered by its bounding box split into ``split x split``
sub-boxes.

* ``F = -dA`` of the forward (abelian) frame: ``Fbar_T`` bounds ``F`` and ``-F`` above on
  ``T``;
* ``Q = M / det M``: with ``Q_T`` the value at the centroid (a float matrix, taken as exact),
  ``eta_T`` is the least ``eta >= 0`` (by bisection, rounded up) for which ``(1 + eta) Q_T -
  [Q]`` is positive semidefinite for every member of the interval matrix ``[Q]``. Sufficient
  for a symmetric 2x2 interval matrix ``[[a, b], [b, d]]``: ``a_lo >= 0``, ``d_lo >= 0`` and
  ``a_lo d_lo >= max b^2``.

Only models whose forward frame is abelian with one group row have the generated terms
(flapper4's ``middle`` frame); other fields fall back to the sampled estimates of
:func:`geoflap.mesh.triangle_bounds`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from geoflap import interval
from geoflap.interval import Interval
from geoflap.models import Model
from geoflap.params import LinkParams

__all__ = ["box_enclosure", "model_enclosure", "psd_margin"]

#: ``Enclosure(lo (n, 2), hi (n, 2)) -> (F, (Q11, Q12, Q22))``: intervals over each box.
Enclosure = Callable[[np.ndarray, np.ndarray], tuple[Interval, tuple[Interval, ...]]]


def _terms(model: Model):
    fr, row = model.forward_frame()
    if not fr.abelian or row != 0:
        return None
    return getattr(fr.module, "curvature_metric_terms", None)


def model_enclosure(model: Model, params: LinkParams) -> Enclosure | None:
    """The enclosure of ``F`` and ``Q = M/det M`` for a model, or ``None`` if its forward frame
    has no generated ``curvature_metric_terms``."""
    terms = _terms(model)
    if terms is None:
        return None
    return functools.partial(box_enclosure, terms, tuple(float(p) for p in params.symbols()))


def _evaluate(terms, consts, t1, t2):
    args = [Interval(np.full(t1.lo.shape, c)) for c in consts]  # exact parameters
    return terms(t1, t2, *args, cos=interval.cos, sin=interval.sin)


def box_enclosure(terms, consts: tuple[float, ...], lo: np.ndarray,
                  hi: np.ndarray) -> tuple[Interval, tuple[Interval, ...]]:
    """``F`` and ``(Q11, Q12, Q22)`` enclosed over the boxes ``[lo, hi]`` (n, 2) (module
    docstring): every polynomial piece, and then ``F = -N/q^2`` and ``Q = P/R``, as the
    natural extension intersected with the mean-value form."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    X = [Interval(lo[:, j], hi[:, j]) for j in (0, 1)]
    mid = 0.5 * (lo + hi)
    C = [Interval(mid[:, j]) for j in (0, 1)]
    dX = [X[j] - C[j] for j in (0, 1)]
    on_box = _evaluate(terms, consts, *X)
    at_centre = _evaluate(terms, consts, *C)

    def mean_value(natural: Interval, centre: Interval, grad) -> Interval:
        return natural.intersect(centre + grad[0] * dX[0] + grad[1] * dX[1])

    # pieces in the generated order: N, q, P11, P12, P22, R, each as (value, d1, d2)
    box, centre, grad = {}, {}, {}
    for k, name in enumerate(("N", "q", "P11", "P12", "P22", "R")):
        g = [on_box[3 * k + 1], on_box[3 * k + 2]]
        box[name] = mean_value(on_box[3 * k], at_centre[3 * k], g)
        centre[name], grad[name] = at_centre[3 * k], g
    N, q = box["N"], box["q"]
    dF = [-(grad["N"][j] * q - 2.0 * (N * grad["q"][j])) / q**3 for j in (0, 1)]
    # F = -dA (PHYSICS.md: F = -DA, DA = dA in an abelian frame), dA = N / q^2
    F = mean_value(-N / q**2, -centre["N"] / centre["q"] ** 2, dF)
    R = box["R"]
    Q = []
    for name in ("P11", "P12", "P22"):
        P = box[name]
        dQ = [(grad[name][j] * R - P * grad["R"][j]) / R**2 for j in (0, 1)]
        Q.append(mean_value(P / R, centre[name] / centre["R"], dQ))
    return F, tuple(Q)


def psd_margin(Q_T: np.ndarray, Q: tuple[Interval, Interval, Interval],
               iterations: int = 60) -> np.ndarray:
    """The least ``eta >= 0`` (within ``1e-12``, rounded up) with ``(1 + eta) Q_T - [Q]``
    positive semidefinite for every member of ``[Q]`` (sufficient test, module docstring);
    ``inf`` where none up to ``eta = 1e6`` is found. ``Q_T``: (n, 2, 2)."""
    a, b, d = Q

    def ok(eta: np.ndarray) -> np.ndarray:
        s = 1.0 + eta
        a_lo = s * Q_T[:, 0, 0] - a.hi
        d_lo = s * Q_T[:, 1, 1] - d.hi
        off = np.maximum(np.abs(s * Q_T[:, 0, 1] - b.lo), np.abs(s * Q_T[:, 0, 1] - b.hi))
        # a margin of 1e-12 relative absorbs the rounding of this float test
        tol = 1e-12 * (np.abs(a_lo) + np.abs(d_lo) + off**2 + 1e-300)
        return (a_lo >= 0) & (d_lo >= 0) & (a_lo * d_lo - off * off >= tol)

    with np.errstate(invalid="ignore", over="ignore"):  # infinite entries fail the test
        return _bisect(ok, Q_T.shape[0], iterations)


def _bisect(ok, n: int, iterations: int) -> np.ndarray:
    low = np.zeros(n)
    high = np.full(n, 1e6)
    good = ok(low)
    feasible = ok(high)
    for _ in range(iterations):
        mid = 0.5 * (low + high)
        m_ok = ok(mid)
        high = np.where(m_ok, mid, high)
        low = np.where(m_ok, low, mid)
    eta = np.where(good, 0.0, high * (1.0 + 1e-12) + 1e-12)
    return np.where(feasible, eta, np.inf)

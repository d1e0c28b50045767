"""Rigorous per-triangle bounds of the displacement density ``F`` and of the metric ``M``, by
interval arithmetic (:mod:`geoflap.relax.interval`) on the generated ``curvature_metric_terms``:
the inputs that make :func:`geoflap.relax.bound.certified_bound` a proof rather than an estimate.

For a box ``X`` of shapes with centre ``c``, a smooth ``f`` with the interval extension
``[f]`` lies in ``[f](X)`` (natural extension) and in ``[f](c) + [grad f](X) . (X - c)``
(mean-value form: the mean-value theorem along the segment from ``c``); the bound is their
intersection. The mean-value form overestimates by ``O(width^2)``, the natural one by
``O(width)``. Each triangle is covered by its bounding box split into ``split x split``
sub-boxes.

* ``F = -dA`` of the forward (abelian) frame: ``Fbar_T`` bounds ``F`` and ``-F`` above on
  ``T``;
* ``Q = M / det M``: with ``Q_T`` the value at the centroid (a float matrix, taken as exact),
  ``eta_T`` is the least ``eta >= 0`` (by bisection) for which ``(1 + eta) Q_T - Q(theta)``
  is positive semidefinite on the triangle: its diagonal entries and its determinant are
  enclosed from below on every sub-box, the determinant by its own mean-value form, so the
  correlation of the entries is kept (an entry-by-entry interval matrix test pairs extremes
  that no single shape has, and measured 2x the eta).

Only models whose forward frame is abelian with one group row have the generated terms
(flapper4's ``middle`` frame); other fields fall back to the sampled estimates of
:func:`geoflap.relax.mesh.triangle_bounds`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from geoflap.model.params import LinkParams
from geoflap.model.registry import Model
from geoflap.relax import interval
from geoflap.relax.interval import Interval

__all__ = ["BoxEnclosure", "box_enclosure", "model_enclosure", "psd_margin"]

#: ``Enclosure(lo (n, 2), hi (n, 2)) -> BoxEnclosure``: intervals over each box.
Enclosure = Callable[[np.ndarray, np.ndarray], "BoxEnclosure"]


def _terms(model: Model):
    fr, row = model.forward_frame()
    if not fr.group.commutative or row != 0:
        return None
    return getattr(getattr(fr, "module", None), "curvature_metric_terms", None)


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


@dataclass(frozen=True)
class BoxEnclosure:
    """Enclosures over a batch of boxes: ``F``; ``Q = (Q11, Q12, Q22)`` over each box, at its
    centre (``Q_centre``) and the gradients over it (``Q_grad[i] = (dQ_i/dtheta1,
    dQ_i/dtheta2)``); ``dX``: the box minus its centre, per axis."""

    F: Interval
    Q: tuple[Interval, Interval, Interval]
    Q_centre: tuple[Interval, Interval, Interval]
    Q_grad: tuple[tuple[Interval, Interval], ...]
    dX: tuple[Interval, Interval]

    @staticmethod
    def concatenate(parts: list[BoxEnclosure]) -> BoxEnclosure:
        def cat(get) -> Interval:
            return Interval(np.concatenate([get(p).lo for p in parts]),
                            np.concatenate([get(p).hi for p in parts]))

        three = range(3)
        return BoxEnclosure(
            cat(lambda p: p.F),
            tuple(cat(lambda p, i=i: p.Q[i]) for i in three),
            tuple(cat(lambda p, i=i: p.Q_centre[i]) for i in three),
            tuple(tuple(cat(lambda p, i=i, j=j: p.Q_grad[i][j]) for j in (0, 1))
                  for i in three),
            tuple(cat(lambda p, j=j: p.dX[j]) for j in (0, 1)))


def box_enclosure(terms, consts: tuple[float, ...], lo: np.ndarray,
                  hi: np.ndarray) -> BoxEnclosure:
    """``F`` and ``Q = M/det M`` enclosed over the boxes ``[lo, hi]`` (n, 2) (module
    docstring): every polynomial piece, and then ``F = -N/q^2`` and ``Q = P/R``, as the
    natural extension intersected with the mean-value form."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    X = [Interval(lo[:, j], hi[:, j]) for j in (0, 1)]
    mid = 0.5 * (lo + hi)
    C = [Interval(mid[:, j]) for j in (0, 1)]
    dX = (X[0] - C[0], X[1] - C[1])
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
    # F = -dA (docs/physics.md: F = -DA, DA = dA in an abelian frame), dA = N / q^2
    F = mean_value(-N / q**2, -centre["N"] / centre["q"] ** 2, dF)
    R = box["R"]
    Q, Qc, dQ = [], [], []
    for name in ("P11", "P12", "P22"):
        P = box[name]
        d = tuple((grad[name][j] * R - P * grad["R"][j]) / R**2 for j in (0, 1))
        Qc.append(centre[name] / centre["R"])
        Q.append(mean_value(P / R, Qc[-1], d))
        dQ.append(d)
    return BoxEnclosure(F, tuple(Q), tuple(Qc), tuple(dQ), dX)


def psd_margin(Q_T: np.ndarray, enc: BoxEnclosure, iterations: int = 20) -> np.ndarray:
    """The least ``eta >= 0`` (to ``2^-iterations`` of a first bracket, rounded up) for
    which ``(1 + eta) Q_T - Q(theta)`` is positive semidefinite at every shape of each box:
    its diagonal entries and its determinant ``g(theta)`` are enclosed from below, ``g`` by
    its own mean-value form (the entries' correlation kept to second order); ``inf`` where
    even ``eta = 1e6`` fails. ``Q_T``: (n, 2, 2), taken as exact."""
    (Q11, Q12, Q22), (C11, C12, C22) = enc.Q, enc.Q_centre
    (g11, g12, g22), dX = enc.Q_grad, enc.dX
    T11, T12, T22 = (Interval(Q_T[:, a, b]) for a, b in ((0, 0), (0, 1), (1, 1)))

    def ok(eta: np.ndarray) -> np.ndarray:
        s = Interval(1.0 + eta)
        a, b, d = s * T11 - Q11, s * T12 - Q12, s * T22 - Q22
        ac, bc, dc = s * T11 - C11, s * T12 - C12, s * T22 - C22
        grad = [2.0 * (b * g12[j]) - g11[j] * d - a * g22[j] for j in (0, 1)]
        g = (a * d - b * b).intersect(ac * dc - bc * bc + grad[0] * dX[0] + grad[1] * dX[1])
        return (a.lo >= 0) & (d.lo >= 0) & (g.lo >= 0)

    with np.errstate(invalid="ignore", over="ignore"):  # infinite entries fail the test
        n = Q_T.shape[0]
        low, high = np.zeros(n), np.full(n, 1e6)
        good, feasible = ok(low), ok(high)
        # bracket from above by decades, then bisect
        for e in range(-6, 7):
            trial = np.full(n, 10.0**e)
            high = np.where(~good & (high == 1e6) & ok(trial), trial, high)
        low = np.where(high < 1e6, 0.1 * high, low)
        low = np.where(high <= 1e-6, 0.0, low)
        for _ in range(iterations):
            mid = 0.5 * (low + high)
            m_ok = ok(mid)
            high, low = np.where(m_ok, mid, high), np.where(m_ok, low, mid)
    eta = np.where(good, 0.0, high)
    return np.where(feasible, eta, np.inf)

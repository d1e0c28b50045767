"""Objectives of the SCP: the merit, its quadratic model and the displacement row.

The SCP (:mod:`geoflap.optimize.scp`) runs one loop for every objective. What differs is
supplied by an :class:`Objective`, written like scipy's ``OdeSolver``: a small contract that
each objective implements, the loop never asking which one it has.

Notation: ``q`` (N, 2) node shapes, ``x = q.ravel()`` (2N,); ``C, D`` the discrete cost and
displacement of :mod:`geoflap.optimize.transcription` with gradients (2N,) and Hessians
(2N, 2N) (:class:`Derivatives`); ``d`` (2N,) a step. Every QP is

    min_d  1/2 d^T (H + lambda S) d + g^T d
    s.t.   |d|_inf <= max_step,  G (q_k + d_k) <= h at every node,  lo <= row . d <= up,

with ``g, H`` from :meth:`Objective.model` and ``row, lo, up`` from :meth:`Objective.row`.

Implemented here:

* :class:`Ratio` (``paper``, ``speed``): ``f = pref C / (sD)^p`` modelled as ``log f`` (``f``
  falls through orders of magnitude while a stroke grows; its logarithm is closer to
  quadratic); the row keeps ``s(D + grad D . d) >= sD/2``. An optional ``target`` ends the run
  once ``sD >= target`` (the distance objective's growth stage).
* :class:`Distance`: least ``C`` with ``D = D0``, the l1 merit ``C/C_k + sigma |D - D0|``,
  the Lagrangian Hessian ``Hess C/C_k + y Hess D``, the equality row aimed at part of the way
  to ``D0`` the feasible set reaches (:func:`reach`), and a second-order correction of every
  trial point aimed at ``D0`` (:meth:`Distance.correct`: the QP solved again with the row
  shifted by the trial point's miss of ``D0``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.optimize import nnls

from geoflap.optimize.globalisation import marquardt_scaling
from geoflap.optimize.options import Options
from geoflap.optimize.problem import Problem
from geoflap.optimize.qp import decrease


@dataclass(frozen=True)
class Derivatives:
    """Discrete cost ``C`` and displacement ``D`` at one iterate with their exact gradients
    (2N,) and Hessians (2N, 2N) (:func:`geoflap.optimize.transcription.second_order`)."""

    C: float
    grad_C: np.ndarray
    hess_C: np.ndarray
    D: float
    grad_D: np.ndarray
    hess_D: np.ndarray


@dataclass(frozen=True)
class QuadraticModel:
    """The model of the merit at an iterate: gradient ``g`` (2N,) and exact Hessian ``H``
    (2N, 2N, not convexified); ``cost_gradient`` the cost's term of ``g`` (the scale of the
    first-order residual), ``free`` an equality's gradient (its multiplier free in the
    residual) or ``None``, and ``scaling`` the diagonal ``S`` of the damping (default:
    Marquardt's, from ``H``)."""

    g: np.ndarray
    H: np.ndarray
    cost_gradient: np.ndarray
    free: np.ndarray | None
    scaling: np.ndarray | None = None


class Objective(Protocol):
    """What the SCP loop asks of an objective.

    Attributes
    ----------
    problem : Problem
        The problem (model, cost, polygon); its :attr:`Problem.cost_period` is where ``C`` is
        evaluated.

    Methods
    -------
    value(C, D) -> float
        The objective's value (``history``, ``discrete_value``).
    model(ev) -> QuadraticModel
        The merit's quadratic model at the iterate ``ev`` (called once per kept step).
    row(ev, q, slack, max_step) -> (row, lo, up)
        The displacement row of the QP (2N,) and its bounds (``lo == up``: an equality);
        ``slack`` (N, m) the polygon's ``h - G q_k``.
    observe(y_row)
        The row's multiplier of the QP just solved (a penalty weight, a Lagrangian).
    predicted(model, ev, d) -> float
        The merit's decrease the model predicts for step ``d``.
    gain(old, new) -> float
        The merit's actual decrease from ``old = (C, D)`` to ``new = (C, D)``.
    correct(ev, d, D_trial) -> (lo, up) or None
        The row's bounds of a second-order correction: the QP solved again with them gives
        the corrected step (``D_trial`` the trial point's ``D``); ``None``: no correction.
    accepted(), rejected()
        The outcome of the step (state such as the row's target).
    finished(ev) -> bool
        Stop now as converged (a stage's goal is met).
    stopped(ev) -> str or None
        At the end of the run: the reason the stationary point does not solve the problem
        (``"unreached"``), or ``None``.
    """

    problem: Problem

    def value(self, C: float, D: float) -> float: ...

    def model(self, ev: Derivatives) -> QuadraticModel: ...

    def row(self, ev: Derivatives, q: np.ndarray, slack: np.ndarray,
            max_step: float) -> tuple[np.ndarray, float, float]: ...

    def observe(self, y_row: float) -> None: ...

    def predicted(self, model: QuadraticModel, ev: Derivatives, d: np.ndarray) -> float: ...

    def gain(self, old: tuple[float, float], new: tuple[float, float]) -> float: ...

    def correct(self, ev: Derivatives, d: np.ndarray,
                D_trial: float) -> tuple[float, float] | None: ...

    def accepted(self) -> None: ...

    def rejected(self) -> None: ...

    def finished(self, ev: Derivatives) -> bool: ...

    def stopped(self, ev: Derivatives) -> str | None: ...


def first_order_residual(g: np.ndarray, normals: np.ndarray, free: np.ndarray | None,
                         norm: float) -> float:
    """``min |g + N^T lam + mu f|_inf / norm`` over ``lam >= 0`` (``N`` (k, 2N) the normals of
    the constraints active at the iterate, ``f`` an equality's gradient with free ``mu``): the
    first-order (KKT) residual of the discrete problem, relative to ``norm``."""
    cols = [normals.T]
    if free is not None:
        cols += [free[:, None], -free[:, None]]
    B = np.hstack(cols)
    r = g
    if B.shape[1]:
        lam, _ = nnls(B, -g)
        r = g + B @ lam
    return float(np.max(np.abs(r)) / max(norm, 1e-300))


class Ratio:
    """``f = pref C / (sD)^p`` (``paper``: ``p = 1``; ``speed``: ``p = 4`` torque, 2 energy),
    modelled as ``log f``:

        g = grad C / C - p grad D / D,
        H = Hess C / C - a a^T - p (Hess D / D - b b^T),  a = grad C / C,  b = grad D / D.

    ``sign``: the stroke's direction ``s``; ``target``: finish once ``sD >= target``;
    ``power``: ``p`` other than the problem's (the distance objective's growth stage)."""

    def __init__(self, problem: Problem, sign: float, target: float | None = None,
                 power: int | None = None):
        if problem.objective == "distance":
            raise ValueError("Ratio needs a ratio objective ('paper' or 'speed')")
        self.problem, self.sign, self.target = problem, float(sign), target
        self.power = problem.power if power is None else int(power)

    def value(self, C: float, D: float) -> float:
        if self.sign * D <= 0:
            return np.inf
        return self.problem.prefactor() * C / (self.sign * D) ** self.power

    def model(self, ev: Derivatives) -> QuadraticModel:
        p = self.power
        a = ev.grad_C / ev.C
        b = ev.grad_D / ev.D
        H = ev.hess_C / ev.C - np.outer(a, a) + p * np.outer(b, b) - (p / ev.D) * ev.hess_D
        return QuadraticModel(a - p * b, H, a, None)

    def row(self, ev, q, slack, max_step):
        return self.sign * ev.grad_D, -0.5 * self.sign * ev.D, np.inf

    def observe(self, y_row: float) -> None:
        pass

    def predicted(self, model, ev, d):
        return decrease(model.H, model.g, d)

    def gain(self, old, new):
        f_old, f_new = self.value(*old), self.value(*new)
        if not (np.isfinite(f_new) and f_new > 0):
            return -np.inf
        return float(np.log(f_old / f_new))

    def correct(self, ev, d, D_trial):
        return None

    def accepted(self) -> None:
        pass

    def rejected(self) -> None:
        pass

    def finished(self, ev):
        return self.target is not None and self.sign * ev.D >= self.target

    def stopped(self, ev):
        return None


class Distance:
    """Least ``C`` with ``D = D0`` (``problem.distance``), merit ``C/C_k + sigma |D - D0|``
    (``C_k`` the cost at the last kept iterate, ``sigma >= penalty |y|``), model

        g = grad C / C_k,   H = Hess C / C_k + y Hess D

    (the Lagrangian's, ``y`` the row's last multiplier), row ``grad D . d = t`` with ``t = D0 -
    D`` clipped to ``pull`` times what the QP's feasible set can reach (:func:`reach`);
    ``target``: the discrete ``D`` aimed at, if not ``D0`` (the interpolant's ``D`` differs
    from the discrete one at second order, :mod:`geoflap.optimize.resolution`)."""

    def __init__(self, problem: Problem, options: Options, target: float | None = None):
        if problem.objective != "distance":
            raise ValueError("Distance needs the 'distance' objective")
        self.problem, self.options = problem, options
        self.target = float(problem.distance if target is None else target)
        self.sigma = 0.0
        self.y = 0.0
        self.scale = 1.0
        self.pull = options.pull
        self.gamma = 0.0
        self.aims = False  # the last row aimed at D0 itself

    def value(self, C: float, D: float) -> float:
        return C

    def model(self, ev: Derivatives) -> QuadraticModel:
        self.scale = max(ev.C, 1e-300)
        g = ev.grad_C / self.scale
        HC = ev.hess_C / self.scale
        H = HC + self.y * ev.hess_D
        # gamma grad D grad D^T changes nothing on the row's tangent space (the step keeps the
        # row), but makes H positive definite along grad D, which the face solver's Cholesky
        # of the node face would otherwise demand of the damping
        a = ev.grad_D
        self.gamma = self.options.augment * float(np.abs(np.diag(HC)).max()) / max(
            float(np.abs(a).max()) ** 2, 1e-300)
        H = H + self.gamma * np.outer(a, a)
        # the damping scales by the cost's curvature: the Lagrangian's diagonal can cancel
        return QuadraticModel(g, H, g, ev.grad_D, marquardt_scaling(HC))

    def row(self, ev, q, slack, max_step):
        G, _ = self.problem.polygon.inequalities()
        n = q.shape[0]
        down, up = reach(ev.grad_D.reshape(n, 2), G, slack, min(max_step, self.options.row_step))
        want = self.target - ev.D
        t = float(np.clip(want, -self.pull * down, self.pull * up))
        self.aims = t == want
        return ev.grad_D, t, t

    def observe(self, y_row: float) -> None:
        self.y = float(y_row)
        self.sigma = max(self.sigma, self.options.penalty * abs(self.y))

    def _merit(self, C: float, D: float) -> float:
        return C / self.scale + self.sigma * abs(D - self.target)

    def predicted(self, model, ev, d):
        ad = float(ev.grad_D @ d)
        lin = ev.D + ad
        return decrease(model.H, model.g, d) + 0.5 * self.gamma * ad**2 + self.sigma * (
            abs(ev.D - self.target) - abs(lin - self.target))

    def gain(self, old, new):
        return self._merit(*old) - self._merit(*new)

    def correct(self, ev, d, D_trial):
        if not self.aims:
            return None
        # row . d' = (D0 - D_trial) + row . d: the linearisation at q shifted by the
        # trial's second-order miss of D0
        t = self.target - D_trial + float(ev.grad_D @ d)
        return t, t

    def accepted(self) -> None:
        self.pull = self.options.pull

    def rejected(self) -> None:
        self.pull *= 0.5

    def finished(self, ev):
        return False

    def stopped(self, ev):
        if abs(ev.D - self.target) > self.options.reached * abs(self.target):
            return "unreached"
        return None


def reach(g: np.ndarray, G: np.ndarray, slack: np.ndarray, rho: float) -> tuple[float, float]:
    """The largest decrease and increase of the linearised ``D + g.d`` over the QP's feasible
    set: ``-min`` and ``max`` of ``g.d`` over ``|d|_inf <= rho`` and ``G d_k <= slack_k`` at
    every node. The set is a product of small convex polygons, so each node's extremes lie on
    one of its vertices: the feasible intersections of two of its constraint lines.

    ``g``: (N, 2); ``G``: (m, 2); ``slack``: (N, m), ``h - G q_k``.
    """
    n, m = slack.shape
    rows = np.vstack([np.eye(2), -np.eye(2), G])  # (4 + m, 2)
    rhs = np.hstack([np.full((n, 4), rho), np.maximum(slack, 0.0)])  # (N, 4 + m)
    i, j = np.triu_indices(rows.shape[0], 1)
    a, b = rows[i], rows[j]  # the line pairs, (P, 2)
    det = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    keep = np.abs(det) > 1e-12
    a, b, det, i, j = a[keep], b[keep], det[keep], i[keep], j[keep]
    ri, rj = rhs[:, i], rhs[:, j]  # (N, P)
    x = (ri * b[:, 1] - rj * a[:, 1]) / det  # Cramer's rule for each node and pair
    y = (a[:, 0] * rj - b[:, 0] * ri) / det
    ok = np.all(x[..., None] * rows[:, 0] + y[..., None] * rows[:, 1]
                <= rhs[:, None, :] + 1e-12 * max(rho, 1.0), axis=-1)
    val = x * g[:, :1] + y * g[:, 1:]
    up = np.where(ok, val, 0.0).max(axis=1)  # d = 0 is feasible: extremes bracket 0
    down = np.where(ok, val, 0.0).min(axis=1)
    return float(-down.sum()), float(up.sum())

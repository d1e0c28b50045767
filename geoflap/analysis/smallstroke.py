"""The small-stroke limit of the paper's objective, in closed form.

A stroke ``theta(t) = theta0 + eps eta(t)`` of period ``T`` has, to leading order in ``eps``,
``tau = eps M(theta0) etaddot`` and ``D = eps^2 F(theta0) a(eta)`` (``a`` the signed area),
so ``W / D`` tends to a finite limit as the stroke shrinks. Write ``eta`` as a Fourier series
``sum_k a_k cos(k w t) + b_k sin(k w t)``, ``w = 2 pi / T``:

    W = eps^2 T/2 sum_k (k w)^4 (|M a_k|^2 + |M b_k|^2),   a = pi sum_k k (a_k x b_k).

Each mode costs ``k^4`` per ``k`` of area, so only the fundamental survives; with ``p = M a``,
``q = M b``: ``a x b = (p x q) / det M`` and ``|p|^2 + |q|^2 >= 2 |p x q|`` (equality for ``p
perp q``, ``|p| = |q|``). Hence the best small stroke at ``theta0`` is the ellipse
``eta = M^-1 (cos w t, sin w t)`` (run so that ``F a > 0``) and

    delta_0(theta0) = inf W/|D| = 16 pi^3 det M(theta0) / (T^3 |F(theta0)|).

For the mechanical-energy cost ``E = integral thetadot^T M thetadot dt`` the same argument
with ``p = M^(1/2) a`` gives ``eta = M^(-1/2) (cos, sin)`` and
``inf E/|D| = 4 pi sqrt(det M) / (T |F|)``.

The paper's objective ``W/|D|`` at fixed ``T`` is therefore bounded below on small strokes
by ``inf_theta delta_0``, and any loop can be beaten by a small one wherever ``delta_0`` is
lower than the loop's ``W/D``: its infimum may be approached by vanishing strokes rather
than attained (see :func:`infimum`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from geoflap.admissible.collision import CollisionFree
from geoflap.admissible.polygon import Polygon, diamond
from geoflap.geometry.local_connection import forward_curvature
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model
from geoflap.stroke.stroke import Stroke

COSTS = ("torque", "energy")


def small_stroke_limit(
    model: str | Model,
    theta: np.ndarray,
    params: LinkParams = PAPER,
    period: float = 1.0,
    cost: str = "torque",
) -> np.ndarray:
    """``delta_0(theta)``: the least cost per distance of vanishing strokes at ``theta``, (...).

    ``inf`` where the curvature vanishes.
    """
    if cost not in COSTS:
        raise ValueError(f"cost must be one of {COSTS}, got {cost!r}")
    if not np.isfinite(period) or period <= 0:
        raise ValueError(f"period must be finite and > 0, got {period!r}")
    th = np.asarray(theta, dtype=float)
    M = reduce(model, th, params).M
    det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
    F = np.abs(forward_curvature(model, th, params))
    with np.errstate(divide="ignore"):
        if cost == "torque":
            return np.where(F > 0, 16 * np.pi**3 * det / (period**3 * F), np.inf)
        return np.where(F > 0, 4 * np.pi * np.sqrt(det) / (period * F), np.inf)


def optimal_small_stroke(
    model: str | Model,
    theta0: np.ndarray,
    size: float,
    params: LinkParams = PAPER,
    period: float = 1.0,
    cost: str = "torque",
    n: int = 256,
) -> Stroke:
    """The optimal ellipse of the small-stroke limit at ``theta0``, of extent ``size`` (rad):
    ``theta0 + size M^-1 (cos, sin) / |M^-1|`` (``M^-1/2`` for the energy cost), oriented
    so that ``D > 0``."""
    m = get_model(model)
    th0 = np.asarray(theta0, dtype=float)
    M = reduce(m, th0, params).M
    lam, vec = np.linalg.eigh(M)
    power = -1.0 if cost == "torque" else -0.5
    S = (vec * lam**power) @ vec.T
    S = S / np.abs(np.linalg.eigvalsh(S)).max()
    t = 2 * np.pi * np.arange(n) / n
    direction = 1.0 if forward_curvature(m, th0, params) >= 0 else -1.0
    circle = np.stack([np.cos(t), direction * np.sin(t)], axis=-1)
    return Stroke(th0 + size * circle @ S.T, period)


@dataclass(frozen=True)
class SmallStrokeMap:
    """``delta_0`` on a grid (``t1`` (n,), ``t2`` (n,), ``values`` (n, n) indexed [i2, i1],
    ``inf`` outside the polygon), its infimum over the polygon and where it is attained."""

    t1: np.ndarray
    t2: np.ndarray
    values: np.ndarray
    infimum: float
    at: tuple[tuple[float, float], ...]
    cost: str
    period: float


def infimum(
    model: str | Model,
    params: LinkParams = PAPER,
    polygon: Polygon | CollisionFree | None = None,
    period: float = 1.0,
    cost: str = "torque",
    n: int = 201,
    within: Polygon | None = None,
) -> SmallStrokeMap:
    """Map ``delta_0`` over an admissible region and locate its infimum.

    ``polygon``: a :class:`~geoflap.admissible.polygon.Polygon` (default the diamond), mapped
    over its bounding box, or a :class:`~geoflap.admissible.collision.CollisionFree` set,
    mapped over ``[-pi, pi]^2`` (``within``: also inside that polygon). The grid minimum is
    refined by SLSQP under the region's constraints (the polygon's linear rows, or every link
    pair's clearance ``sigma >= 0`` with its analytic gradient) from the best grid points;
    minima within ``1e-9`` relative and ``1e-6`` rad are merged, so symmetric minima (e.g. the
    flapper's ``theta -> -theta``) are all reported.
    """
    m = get_model(model)
    poly = polygon if polygon is not None else diamond()
    if isinstance(poly, CollisionFree):
        lo, hi = np.full(2, -np.pi), np.full(2, np.pi)
        cons = [{"type": "ineq", "fun": lambda x: poly.clearance(x),
                 "jac": lambda x: poly.clearance(x, gradient=True)[1]}]

        if within is not None:
            Gw, hw = within.inequalities()
            cons.append({"type": "ineq", "fun": lambda x: hw - Gw @ x, "jac": lambda x: -Gw})

        def inside(x: np.ndarray, tol: float) -> np.ndarray:
            ok = poly.contains(x, tol=tol) & np.all(np.abs(x) <= np.pi + tol, axis=-1)
            return ok if within is None else ok & within.contains(x, tol=tol)

        bounds = [(-np.pi, np.pi)] * 2
    else:
        if within is not None:
            raise ValueError("within= needs a CollisionFree region; intersect polygons with "
                             "Polygon.from_inequalities")
        lo, hi = poly.vertices.min(axis=0), poly.vertices.max(axis=0)
        G, h = poly.inequalities()
        cons = [{"type": "ineq", "fun": lambda x: h - G @ x, "jac": lambda x: -G}]
        inside = poly.contains
        bounds = None
    t1, t2 = np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n)
    grid = np.stack(np.meshgrid(t1, t2, indexing="xy"), axis=-1)
    vals = np.where(inside(grid, 1e-12), small_stroke_limit(m, grid, params, period, cost),
                    np.inf)

    def f(x: np.ndarray) -> float:
        return float(np.log(small_stroke_limit(m, x, params, period, cost)))

    order = np.argsort(vals, axis=None)[:12]
    found: list[tuple[float, np.ndarray]] = []
    for flat in order:
        x0 = grid.reshape(-1, 2)[flat]
        if not np.isfinite(vals.reshape(-1)[flat]):
            continue
        res = optimize.minimize(f, x0, method="SLSQP", constraints=cons, bounds=bounds,
                                options={"ftol": 1e-14, "maxiter": 200})
        x = res.x if inside(res.x, 1e-9) else x0
        found.append((float(np.exp(f(x))), x))
    best = min(v for v, _ in found)
    at: list[np.ndarray] = []
    for v, x in sorted(found, key=lambda p: p[0]):
        if v <= best * (1 + 1e-7) and all(np.linalg.norm(x - y) > 1e-4 for y in at):
            at.append(x)
    return SmallStrokeMap(t1, t2, vals, best, tuple((float(a), float(b)) for a, b in at),
                          cost, period)


@dataclass(frozen=True)
class ClearanceSensitivity:
    """The collision-free small-stroke infimum against the clearance rule's parameter:
    ``joint_clearance (k,)``, ``infimum (k,)`` and ``at`` (one minimiser per value), and the
    logarithmic slope ``d log(inf) / d log(joint_clearance)`` at the middle value (central
    differences on a log scale; zero when the infimum is not on a joint's fold limit)."""

    joint_clearance: np.ndarray
    infimum: np.ndarray
    at: tuple[tuple[float, float], ...]
    log_slope: float


def clearance_sensitivity(
    model: str | Model,
    params: LinkParams = PAPER,
    factors: tuple[float, ...] = (0.5, 0.9, 1.0, 1.1, 2.0),
    period: float = 1.0,
    cost: str = "torque",
    n: int = 201,
    within: Polygon | None = None,
) -> ClearanceSensitivity:
    """:func:`infimum` over the collision-free set (``within`` a polygon, optionally) for
    ``joint_clearance = factor * b``.

    ``factors`` must be increasing and odd in number; the slope is taken between the
    neighbours of the middle one.
    """
    f = np.asarray(factors, dtype=float)
    k = f.size
    if k < 3 or k % 2 == 0 or np.any(np.diff(f) <= 0) or np.any(f <= 0):
        raise ValueError(f"factors must be an odd number >= 3 of increasing positive values, "
                         f"got {factors!r}")
    mid = k // 2
    jc = f * params.b
    maps = [infimum(model, params, CollisionFree(model, params, float(j)), period, cost, n,
                    within) for j in jc]
    inf = np.array([mp.infimum for mp in maps])
    lo, hi = mid - 1, mid + 1
    slope = float(np.log(inf[hi] / inf[lo]) / np.log(jc[hi] / jc[lo]))
    return ClearanceSensitivity(jc, inf, tuple(mp.at[0] for mp in maps), slope)

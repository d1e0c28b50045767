"""Link collisions: the exact ellipse-overlap test, a smooth signed clearance with its
gradient, and the collision-free set as an admissible region.

Ellipse overlap (exact)
-----------------------
An ellipse is ``E = {x : (x - c)^T S^-1 (x - c) <= 1}`` with the shape matrix
``S = R(phi) diag(a^2, b^2) R(phi)^T``. For two ellipses let ``d = c2 - c1``,
``S(mu) = mu S1 + (1 - mu) S2`` and the cubic

    p(mu) = mu (1 - mu) d^T adj(S(mu)) d - det S(mu),        mu in [0, 1].

**Statement.** Let ``Delta = max over mu in [0, 1] of p(mu)``. Then ``Delta > 0`` iff the
closed ellipses are disjoint, ``Delta = 0`` iff they touch (common boundary points, disjoint
interiors), ``Delta < 0`` iff their interiors intersect (this includes nesting). As
``p(0) = -det S2 < 0`` and ``p(1) = -det S1 < 0``, ``Delta > 0`` iff ``p`` has two distinct
roots in ``(0, 1)``; equivalently the characteristic polynomial ``det(lambda C1 - C2)`` of the
two conics (``C_i`` the 3x3 matrices with ``E_i = {X^T C_i X <= 0}``, ``X = (x, y, 1)``) has two
distinct *negative* roots (``det(lambda C1 + C2)``: two distinct positive roots), the planar
case of the Wang-Wang-Kim ellipsoid criterion.

**Proof sketch.** With ``f_i(x) = (x - c_i)^T S_i^-1 (x - c_i) - 1`` (strictly convex), the
interiors meet iff ``min_x max(f1, f2) < 0``. ``max(f1, f2) = max over mu of
(1 - mu) f1 + mu f2``, linear in ``mu`` on the compact ``[0, 1]``, so Sion's minimax theorem
swaps min and max: the sign is that of ``max_mu g(mu)`` with ``g(mu) = min_x ((1 - mu) f1 +
mu f2)``. Minimising the quadratic in closed form, with ``M_i = S_i^-1``,
``g(mu) = mu (1 - mu) d^T M1 M(mu)^-1 M2 d - 1`` where ``M(mu) = (1 - mu) M1 + mu M2``, and
``M1 M(mu)^-1 M2 = S(mu)^-1`` (so ``g`` is the Perram-Wertheim contact function minus 1).
Multiplying by ``det S(mu) > 0`` gives ``p``, which therefore has the sign of ``g`` at every
``mu``; the minimum ``min_x max(f1, f2) = 0`` is touching. (``det C(mu)`` of the conic pencil
``(1 - mu) C1 + mu C2`` is ``det M(mu) g(mu) = det M1 det M2 p(mu)``, hence the link to the
characteristic polynomial via ``lambda = -(1 - mu) / mu``.) ``p`` is a cubic, so its maximum
on ``[0, 1]`` is at an end point or a root of the quadratic ``p'``: a closed form, no sampling.
This form uses the shape matrices (entries ``a^2``, ``b^2``), which stays well conditioned for
slender links where the conic matrices (entries ``1/b^2``) are not.

**Margin.** Shrinking both ellipses about their centres by ``s = 1 - margin`` replaces ``S_i``
by ``s^2 S_i``: the test becomes ``mu (1 - mu) d^T adj(S(mu)) d - s^2 det S(mu)``. A tiny
``margin`` makes exact tangency (e.g. the straight chain with ``c = 0`` tested with
``joint_clearance=0``: neighbours touch at the joint) count as touching under rounding.

Adjacent links
--------------
Neighbouring links meet at their joint, at distance ``l = a + c`` from both centres. With
``c = 0`` both ellipses have a vertex at the joint, with tangent lines perpendicular to their
own axes; when the joint is bent by any angle ``psi != 0`` those tangents cross, so the
interiors *do* overlap in a small lens at the joint (its chord along the bisector is
``2 a sin(psi/2) / (sin^2(psi/2) + (a/b)^2 cos^2(psi/2))``, ~``psi b^2 / a`` for small bends).
Touching without overlap happens only for the straight joint, and no tiny relative shrinking
removes the lens. A hinge's material near the pin is not the link's body, so adjacent pairs are
tested with the joint neighbourhood removed: each of the two ellipses is replaced by its image
under the homothety about its *far* vertex that brings the joint-side vertex back to distance
``joint_clearance`` (default ``b``) from the joint, i.e. semi-axes scaled by
``1 - (joint_clearance - c) / (2 a)`` (0.95 for the default and ``b/a = 0.1``). The shrunk
ellipse lies inside the link, so the rule forgives overlap near the joint (and a 5 % sliver of
width). When ``c >= joint_clearance`` the full ellipses are tested; non-adjacent pairs always
are. With ``b -> 0`` the rule tends to the thin-link rule (neighbours collide only when folded,
``|psi| >= pi``); the fold limit is then ``pi - sqrt(2 b / a)`` to leading order.

The fold limit depends on this modelling choice. Measured for ``b/a = 0.1``, ``c = 0``: a bend
of 145.7, 156.0, 163.8 deg with ``joint_clearance = b/2, b, 2b``. For comparison, the full
ellipses with a real gap (``joint_clearance`` irrelevant) fold to 109.6, 145.3, 155.4 deg for
``c = 0.01, 0.05, 0.1``: with ``c > 0`` neighbours are disjoint when straight but still collide
before the thin-link fold at ``pi``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geoflap.admissible.polygon import parse_polygon, thin_link_set
from geoflap.geometry import continuous
from geoflap.geometry.reduction import as_shapes
from geoflap.model.params import LinkParams
from geoflap.model.registry import Model, get_model


# -- exact ellipse overlap ------------------------------------------------------------------------
def _shape_matrix(phi: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    a2, b2 = a * a, b * b
    S = np.empty(np.broadcast_shapes(c.shape, a2.shape, b2.shape) + (2, 2))
    S[..., 0, 0] = a2 * c * c + b2 * s * s
    S[..., 1, 1] = a2 * s * s + b2 * c * c
    S[..., 0, 1] = S[..., 1, 0] = (a2 - b2) * c * s
    return S


def _adj_quad(S: np.ndarray, d: np.ndarray) -> np.ndarray:
    """``d^T adj(S) d`` for symmetric 2x2 ``S``."""
    return S[..., 1, 1] * d[..., 0] ** 2 - 2 * S[..., 0, 1] * d[..., 0] * d[..., 1] \
        + S[..., 0, 0] * d[..., 1] ** 2


def _contact_cubic(pose1, axes1, pose2, axes2, shrink: float):
    """Coefficients ``(c0, c1, c2, c3)`` of ``p`` (module docstring) divided by
    ``a1 b1 a2 b2``, with both ellipses scaled by ``shrink`` about their centres."""
    pose1, pose2 = np.asarray(pose1, dtype=float), np.asarray(pose2, dtype=float)
    axes1, axes2 = np.asarray(axes1, dtype=float), np.asarray(axes2, dtype=float)
    for arr, name, k in ((pose1, "pose1", 3), (pose2, "pose2", 3), (axes1, "axes1", 2),
                         (axes2, "axes2", 2)):
        if arr.ndim == 0 or arr.shape[-1] != k:
            raise ValueError(f"{name} must have a last axis of length {k}, got shape {arr.shape}")
    if not (np.all(np.isfinite(pose1)) and np.all(np.isfinite(pose2))):
        raise ValueError("ellipse poses (phi, x, y) must be finite")
    a1, b1, a2, b2 = axes1[..., 0], axes1[..., 1], axes2[..., 0], axes2[..., 1]
    if np.any(~(np.minimum(np.minimum(a1, b1), np.minimum(a2, b2)) > 0)):
        raise ValueError("ellipse semi-axes (a, b) must be positive and finite")
    S1 = _shape_matrix(pose1[..., 0], a1, b1)
    S2 = _shape_matrix(pose2[..., 0], a2, b2)
    d = pose2[..., 1:3] - pose1[..., 1:3]
    D = S1 - S2
    # det(S2 + mu D) = q0 + q1 mu + q2 mu^2,  d^T adj(S2 + mu D) d = L0 + L1 mu
    q0 = (a2 * b2) ** 2
    q1 = S2[..., 0, 0] * D[..., 1, 1] + S2[..., 1, 1] * D[..., 0, 0] \
        - 2 * S2[..., 0, 1] * D[..., 0, 1]
    q2 = D[..., 0, 0] * D[..., 1, 1] - D[..., 0, 1] ** 2
    L0, L1 = _adj_quad(S2, d), _adj_quad(D, d)
    s2 = shrink * shrink
    norm = a1 * b1 * a2 * b2
    return (-s2 * q0 / norm, (L0 - s2 * q1) / norm, (L1 - L0 - s2 * q2) / norm, -L1 / norm)


def _cubic_max_01(c0, c1, c2, c3) -> np.ndarray:
    """Exact maximum of ``c0 + c1 mu + c2 mu^2 + c3 mu^3`` over ``mu in [0, 1]``."""
    c0, c1, c2, c3 = np.broadcast_arrays(*(np.asarray(c, dtype=float) for c in (c0, c1, c2, c3)))

    def p(mu):
        return c0 + mu * (c1 + mu * (c2 + mu * c3))

    best = np.maximum(p(np.zeros_like(c0)), p(np.ones_like(c0)))
    # critical points: 3 c3 mu^2 + 2 c2 mu + c1 = 0, solved stably
    disc = c2 * c2 - 3 * c3 * c1
    sq = np.sqrt(np.maximum(disc, 0.0))
    q = -(c2 + np.copysign(sq, c2))
    with np.errstate(divide="ignore", invalid="ignore"):
        roots = (q / (3 * c3), c1 / q, -c1 / (2 * c2))
    # Evaluating p at extra points of [0, 1] (a spurious or clipped root) cannot exceed the max.
    for r in roots:
        best = np.maximum(best, p(np.clip(np.where(np.isfinite(r), r, 0.0), 0.0, 1.0)))
    return best


def ellipse_separation(pose1, axes1, pose2, axes2, margin: float = 0.0) -> np.ndarray:
    """Exact separation indicator ``Delta`` of two ellipses (module docstring), ``(...,)``.

    ``pose = (phi, x, y)`` (major-axis orientation and centre, ``(..., 3)``), ``axes = (a, b)``
    (semi-axes, ``(..., 2)``); all broadcast together. ``Delta > 0``: disjoint, ``= 0``:
    touching, ``< 0``: interiors overlap. ``Delta`` is dimensionless (``max p / (a1 b1 a2
    b2)``); for two circles of radius ``r`` at gap ``g`` it is ``g/r + g^2/(4 r^2)``. With
    ``margin`` both ellipses are first shrunk about their centres by ``1 - margin``.
    """
    if not 0 <= margin < 1:
        raise ValueError(f"margin must satisfy 0 <= margin < 1, got {margin}")
    return _cubic_max_01(*_contact_cubic(pose1, axes1, pose2, axes2, 1.0 - margin))


def ellipses_overlap(pose1, axes1, pose2, axes2, margin: float = 0.0) -> np.ndarray:
    """``(...,)`` bool: the interiors of the two ellipses (shrunk by ``1 - margin`` about their
    centres) intersect. Exact (no sampling); see :func:`ellipse_separation`."""
    return ellipse_separation(pose1, axes1, pose2, axes2, margin) < 0


# -- links of a model -----------------------------------------------------------------------------
def _joint_direction(p1: np.ndarray, p2: np.ndarray, l: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors from each centre towards the joint the two links share, ``(..., 2)``."""
    u1 = np.stack([np.cos(p1[..., 0]), np.sin(p1[..., 0])], axis=-1)
    u2 = np.stack([np.cos(p2[..., 0]), np.sin(p2[..., 0])], axis=-1)
    c1, c2 = p1[..., 1:3], p2[..., 1:3]
    best = None
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):
            gap = np.hypot(*np.moveaxis(c1 + s1 * l * u1 - c2 - s2 * l * u2, -1, 0))
            if best is None:
                best, e1, e2 = gap, s1 * u1, s2 * u2
            else:
                take = (gap < best)[..., None]
                best = np.minimum(gap, best)
                e1, e2 = np.where(take, s1 * u1, e1), np.where(take, s2 * u2, e2)
    if np.any(best > 1e-8 * l):
        raise ValueError("consecutive links of the model do not share a joint at distance "
                         f"l = {l} from both centres (largest mismatch {np.max(best):.3g})")
    return e1, e2


def _clearance(params: LinkParams, joint_clearance: float | None) -> float:
    delta = params.b if joint_clearance is None else float(joint_clearance)
    if not math.isfinite(delta) or delta < 0 or delta >= 2 * params.a + params.c:
        raise ValueError(f"joint_clearance must satisfy 0 <= joint_clearance < 2a + c = "
                         f"{2 * params.a + params.c}, got {joint_clearance}")
    return delta


def _trimmed(pose: np.ndarray, e: np.ndarray, params: LinkParams, delta: float):
    """Pose and axes of a link shrunk about its far vertex so the joint-side vertex lies at
    distance ``delta`` from the joint (unchanged when ``c >= delta``)."""
    a, b = params.a, params.b
    cut = max(delta - params.c, 0.0)
    a_new = a - cut / 2
    out = np.array(pose, dtype=float, copy=True)
    out[..., 1:3] -= (a - a_new) * e
    return out, np.array([a_new, b * a_new / a])


def link_pairs(model: str | Model) -> list[tuple[int, int]]:
    """All pairs ``(i, j)``, ``i < j``, of link indices (``link_poses`` order); consecutive
    links are jointed."""
    n = get_model(model).n_links
    return [(i, j) for i in range(n) for j in range(i + 1, n)]


def link_separations(
    model: str | Model,
    params: LinkParams,
    theta,
    *,
    joint_clearance: float | None = None,
    margin: float = 0.0,
) -> np.ndarray:
    """``Delta`` (:func:`ellipse_separation`) of every link pair, ``(..., P)`` in the order
    of :func:`link_pairs`; adjacent pairs use the joint-clearance rule (module docstring)."""
    m = get_model(model)
    t = as_shapes(theta)
    delta = _clearance(params, joint_clearance)
    poses = m.frame().link_poses(t, m.resolve_params(params))  # (..., N, 3)
    full = np.array([params.a, params.b])
    out = []
    for i, j in link_pairs(m):
        p1, p2 = poses[..., i, :], poses[..., j, :]
        ax1 = ax2 = full
        if j == i + 1:
            e1, e2 = _joint_direction(p1, p2, params.l)
            p1, ax1 = _trimmed(p1, e1, params, delta)
            p2, ax2 = _trimmed(p2, e2, params, delta)
        out.append(ellipse_separation(p1, ax1, p2, ax2, margin))
    return np.stack(out, axis=-1)


def collision_free(
    model: str | Model,
    params: LinkParams,
    theta,
    *,
    joint_clearance: float | None = None,
    margin: float = 1e-9,
) -> np.ndarray:
    """``(...,)`` bool: no two links of ``model`` overlap at the shapes ``theta (..., 2)``.

    Each link is the ellipse of semi-axes ``params.a``, ``params.b`` at its centre, major axis
    along its orientation. Exact test (:func:`ellipse_separation`) with every ellipse shrunk
    by the relative ``margin`` (so that touching counts as free under rounding). Adjacent
    links are tested with the joint neighbourhood of radius ``joint_clearance`` (default
    ``params.b``) removed, see the module docstring.
    """
    sep = link_separations(model, params, theta, joint_clearance=joint_clearance, margin=margin)
    return np.all(sep >= 0, axis=-1)


def collision_free_grid(
    model: str | Model,
    params: LinkParams,
    n: int = 201,
    box: tuple[float, float] = (-math.pi, math.pi),
    **kwargs,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(T1, T2, mask)`` on an ``n x n`` grid of ``box = (lo, hi)`` in both angles.

    ``T1[i, j] = t[j]``, ``T2[i, j] = t[i]`` (``np.meshgrid`` "xy" order, ready for
    ``plt.contourf(T1, T2, mask)``); ``kwargs`` go to :func:`collision_free`.
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
        raise ValueError(f"n must be an integer >= 2, got {n!r}")
    lo, hi = (float(x) for x in box)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"box must be (lo, hi) with finite lo < hi, got {box!r}")
    t = np.linspace(lo, hi, int(n))
    T1, T2 = np.meshgrid(t, t)
    return T1, T2, collision_free(model, params, np.stack([T1, T2], axis=-1), **kwargs)


# -- smooth signed clearance ----------------------------------------------------------------------
#: Bisection steps on the contact function's stationarity condition (then Newton polishes).
_BISECTIONS = 34
#: Curves are sampled at this multiple of their sample count (at least ``_MIN_CURVE_POINTS``)
#: before the grid minima of the clearance are refined.
CURVE_OVERSAMPLING = 8
_MIN_CURVE_POINTS = 256
# grid minima of a clearance above this cannot come near zero between grid points
_REFINE_BELOW = 0.05


def _rot90(v: np.ndarray) -> np.ndarray:
    """``J v`` with ``J = [[0, -1], [1, 0]]``."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _contact(S1: np.ndarray, S2: np.ndarray, d: np.ndarray):
    """Maximiser ``mu*``, ``F(mu*)`` and ``w = S(mu*)^-1 d`` of the Perram-Wertheim function
    ``F(mu) = mu (1 - mu) d^T S(mu)^-1 d``, ``S(mu) = mu S1 + (1 - mu) S2`` (concave on
    ``[0, 1]``, zero at both ends): the root of ``h = (mu (1 - mu) N)' Q - mu (1 - mu) N Q'``
    with ``N = d^T adj S(mu) d`` (linear) and ``Q = det S(mu)`` (quadratic), by bisection then
    Newton."""
    D = S1 - S2
    q0 = S2[..., 0, 0] * S2[..., 1, 1] - S2[..., 0, 1] ** 2
    q1 = S2[..., 0, 0] * D[..., 1, 1] + S2[..., 1, 1] * D[..., 0, 0] \
        - 2 * S2[..., 0, 1] * D[..., 0, 1]
    q2 = D[..., 0, 0] * D[..., 1, 1] - D[..., 0, 1] ** 2
    L0, L1 = _adj_quad(S2, d), _adj_quad(D, d)

    def h(mu):
        n3 = mu * (1 - mu) * (L0 + L1 * mu)
        dn3 = L0 + 2 * (L1 - L0) * mu - 3 * L1 * mu * mu
        Q = q0 + mu * (q1 + q2 * mu)
        return dn3 * Q - n3 * (q1 + 2 * q2 * mu), n3, dn3, Q

    lo, hi = np.zeros_like(L0), np.ones_like(L0)
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        pos = h(mid)[0] > 0
        lo, hi = np.where(pos, mid, lo), np.where(pos, hi, mid)
    mu = 0.5 * (lo + hi)
    for _ in range(2):
        val, n3, dn3, Q = h(mu)
        d2n3 = 2 * (L1 - L0) - 6 * L1 * mu
        dh = d2n3 * Q - n3 * 2 * q2
        with np.errstate(divide="ignore", invalid="ignore"):
            mu = np.clip(np.where(dh < 0, mu - val / dh, mu), lo, hi)
    _, n3, _, Q = h(mu)
    F = n3 / Q
    S = mu[..., None, None] * S1 + (1 - mu)[..., None, None] * S2
    adj_d = np.stack([S[..., 1, 1] * d[..., 0] - S[..., 0, 1] * d[..., 1],
                      S[..., 0, 0] * d[..., 1] - S[..., 0, 1] * d[..., 0]], axis=-1)
    return mu, F, adj_d / Q[..., None]


def ellipse_clearance(pose1, axes1, pose2, axes2, gradient: bool = False):
    """Smooth signed clearance ``sigma = sqrt(F*) - 1`` of two ellipses, ``(...,)``.

    ``F* = max_mu F(mu)`` is the Perram-Wertheim contact function (module docstring):
    scaling both ellipses about their centres by ``sqrt(F*)`` makes them touch, so
    ``sigma > 0`` disjoint (they could grow by the fraction ``sigma``), ``= 0`` touching,
    ``< 0`` overlapping (they must shrink by the fraction ``-sigma``); dimensionless, and of the
    same sign as :func:`ellipse_separation`. It is smooth (``F`` is concave in ``mu`` with a
    unique maximiser). With ``gradient=True`` also returns ``d sigma / d(phi1, x1, y1, phi2,
    x2, y2)`` ``(..., 6)`` by the envelope theorem (``dF*/dp = dF/dp`` at ``mu*``):
    ``dF/dc2 = -dF/dc1 = 2 mu (1 - mu) w``, ``dF/dphi1 = 2 mu^2 (1 - mu) (J w)^T S1 w``,
    ``dF/dphi2 = 2 mu (1 - mu)^2 (J w)^T S2 w`` with ``w = S(mu*)^-1 d``.
    """
    pose1, pose2 = np.asarray(pose1, dtype=float), np.asarray(pose2, dtype=float)
    axes1, axes2 = np.asarray(axes1, dtype=float), np.asarray(axes2, dtype=float)
    S1 = _shape_matrix(pose1[..., 0], axes1[..., 0], axes1[..., 1])
    S2 = _shape_matrix(pose2[..., 0], axes2[..., 0], axes2[..., 1])
    d = pose2[..., 1:3] - pose1[..., 1:3]
    S1, S2, d = np.broadcast_arrays(S1, S2, d[..., None])
    d = d[..., 0]
    mu, F, w = _contact(S1, S2, d)
    root = np.sqrt(np.maximum(F, 1e-300))
    sigma = root - 1.0
    if not gradient:
        return sigma
    Jw = _rot90(w)
    Sw1 = np.einsum("...ij,...j->...i", S1, w)
    Sw2 = np.einsum("...ij,...j->...i", S2, w)
    k = 2 * mu * (1 - mu)
    grad = np.empty(sigma.shape + (6,))
    grad[..., 0] = k * mu * np.sum(Jw * Sw1, axis=-1)
    grad[..., 1:3] = -k[..., None] * w
    grad[..., 3] = k * (1 - mu) * np.sum(Jw * Sw2, axis=-1)
    grad[..., 4:6] = k[..., None] * w
    return sigma, grad / (2 * root)[..., None]


def ellipses_overlap_sampled(pose1, axes1, pose2, axes2, points: int = 4096) -> np.ndarray:
    """``(...,)`` bool: some of ``points`` boundary points of either ellipse lie strictly inside
    the other, or a centre does. Independent of the contact function (for tests); misses only
    overlaps thinner than the boundary sampling resolves."""
    pose1, pose2 = np.asarray(pose1, dtype=float), np.asarray(pose2, dtype=float)
    axes1, axes2 = np.asarray(axes1, dtype=float), np.asarray(axes2, dtype=float)
    s = 2 * np.pi * np.arange(points) / points

    def boundary(pose, axes):
        c, sn = np.cos(pose[..., 0])[..., None], np.sin(pose[..., 0])[..., None]
        x, y = axes[..., 0, None] * np.cos(s), axes[..., 1, None] * np.sin(s)
        return np.stack([pose[..., 1, None] + c * x - sn * y,
                         pose[..., 2, None] + sn * x + c * y], axis=-1)

    def inside(pts, pose, axes):
        rel = pts - pose[..., None, 1:3]
        c, sn = np.cos(pose[..., 0])[..., None], np.sin(pose[..., 0])[..., None]
        u = c * rel[..., 0] + sn * rel[..., 1]
        v = -sn * rel[..., 0] + c * rel[..., 1]
        return (u / axes[..., 0, None]) ** 2 + (v / axes[..., 1, None]) ** 2 < 1.0

    one = inside(boundary(pose1, axes1), pose2, axes2).any(axis=-1)
    two = inside(boundary(pose2, axes2), pose1, axes1).any(axis=-1)
    centres = inside(pose1[..., None, :][..., 1:3], pose2, axes2)[..., 0]
    return one | two | centres


def _pose_jacobian(m: Model, theta: np.ndarray, l: float) -> np.ndarray:
    """``d phi_i / d theta`` (..., L, 2) of the link orientations (linear in the shape)."""
    poses = m.frame().module.link_poses
    cols = [0.5 * (poses(theta[..., 0] + dx, theta[..., 1] + dy, l)[..., 0]
                   - poses(theta[..., 0] - dx, theta[..., 1] - dy, l)[..., 0])
            for dx, dy in ((1.0, 0.0), (0.0, 1.0))]
    return np.stack(cols, axis=-1)


def link_clearances(
    model: str | Model,
    params: LinkParams,
    theta,
    *,
    joint_clearance: float | None = None,
    gradient: bool = False,
):
    """Signed clearance ``sigma`` (:func:`ellipse_clearance`) of every link pair at shapes
    ``theta (..., 2)`` -> ``(..., P)`` in the order of :func:`link_pairs`; with
    ``gradient=True`` also ``d sigma / d theta (..., P, 2)``.

    Clearance rule: non-adjacent links are the full ellipses; adjacent links are each trimmed
    about their far vertex so the joint-side vertex lies ``joint_clearance`` (default
    ``params.b``) from the joint (module docstring, "Adjacent links"), so the pair's
    clearance measures contact *beyond* the joint. The gradient is exact: the envelope
    theorem for ``sigma`` and the chain's kinematics for the poses (each centre moves with the
    joints before it; the clearance is invariant under rigid motions, so the frame's own
    motion drops out).
    """
    m = get_model(model)
    t = as_shapes(theta)
    delta = _clearance(params, joint_clearance)
    l = params.l
    poses = m.frame().module.link_poses(t[..., 0], t[..., 1], l)  # (..., L, 3)
    n_links = poses.shape[-2]
    full = np.array([params.a, params.b])
    if gradient:
        dphi = _pose_jacobian(m, t, l)  # (..., L, 2)
        dphi = dphi - dphi[..., :1, :]  # link 0 held fixed: a rigid motion of the chain
        dc = np.zeros(t.shape[:-1] + (n_links, 2, 2))  # (..., L, xy, theta)
        for i in range(n_links - 1):
            e1, e2 = _joint_direction(poses[..., i, :], poses[..., i + 1, :], l)
            dc[..., i + 1, :, :] = (dc[..., i, :, :]
                                    + l * _rot90(e1)[..., :, None] * dphi[..., i, None, :]
                                    - l * _rot90(e2)[..., :, None] * dphi[..., i + 1, None, :])
    sig, grads = [], []
    for i, j in link_pairs(m):
        p1, p2 = poses[..., i, :], poses[..., j, :]
        ax1 = ax2 = full
        shift1 = shift2 = None
        if j == i + 1:
            e1, e2 = _joint_direction(p1, p2, l)
            p1n, ax1 = _trimmed(p1, e1, params, delta)
            p2n, ax2 = _trimmed(p2, e2, params, delta)
            shift1, shift2 = (params.a - ax1[0]) * e1, (params.a - ax2[0]) * e2
            p1, p2 = p1n, p2n
        if not gradient:
            sig.append(ellipse_clearance(p1, ax1, p2, ax2))
            continue
        s, g = ellipse_clearance(p1, ax1, p2, ax2, gradient=True)
        sig.append(s)
        out = np.zeros(t.shape)
        for k, shift, lo in ((i, shift1, 0), (j, shift2, 3)):
            dck = dc[..., k, :, :]
            if shift is not None:  # the trimmed centre c - s e moves with e: -s J e dphi
                dck = dck - _rot90(shift)[..., :, None] * dphi[..., k, None, :]
            out += g[..., lo, None] * dphi[..., k, :] + np.einsum("...x,...xj->...j",
                                                                  g[..., lo + 1:lo + 3], dck)
        grads.append(out)
    if not gradient:
        return np.stack(sig, axis=-1)
    return np.stack(sig, axis=-1), np.stack(grads, axis=-2)


@dataclass(frozen=True)
class CollisionFree:
    """The exact collision-free set of a model's links as an admissible region.

    ``violation(theta) = max(0, -min_pairs sigma)``, dimensionless: the fraction by which the
    worst overlapping pair (joint-trimmed for neighbours, :func:`link_clearances`) would have
    to shrink about its centres to stop overlapping. ``joint_clearance`` (default
    ``params.b``) is the clearance rule's parameter.
    """

    model: str | Model
    params: LinkParams
    joint_clearance: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "model", get_model(self.model))
        _clearance(self.params, self.joint_clearance)  # validates

    violation_unit = ("relative scale (the fraction by which the worst overlapping pair of "
                      "link ellipses, trimmed at the joints, must shrink about its centres)")

    def __repr__(self) -> str:
        jc = self.params.b if self.joint_clearance is None else self.joint_clearance
        return f"CollisionFree({self.model.name!r}, joint_clearance={jc:g})"

    def clearance(self, theta, gradient: bool = False):
        """:func:`link_clearances` at ``theta (..., 2)``."""
        return link_clearances(self.model, self.params, theta,
                               joint_clearance=self.joint_clearance, gradient=gradient)

    def violation(self, theta) -> np.ndarray:
        """``(...)``: ``max(0, -min_pairs sigma)`` (``violation_unit``)."""
        return np.maximum(-self.clearance(theta).min(axis=-1), 0.0)

    def contains(self, theta, tol: float = 0.0) -> np.ndarray:
        """``(...)`` bool: every pair's clearance is at least ``-tol``."""
        return self.clearance(theta).min(axis=-1) >= -tol

    def curve_min_clearance(self, samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Least clearance over each stroke's interpolant ``samples (..., N, 2)`` -> ``(...)``
        and the time (in periods) where it occurs.

        The interpolant is sampled at ``max(CURVE_OVERSAMPLING N, 256)`` points; every grid
        local minimum of a pair's clearance below ``0.05`` is refined by golden-section search
        in its two grid cells (to ``1e-13`` of a period), so a violation is reported to
        rounding accuracy (tested against 64x sampling).
        """
        th = np.asarray(samples, dtype=float)
        shape, n = th.shape[:-2], th.shape[-2]
        flat = th.reshape(-1, n, 2)
        p = max(CURVE_OVERSAMPLING * n, _MIN_CURVE_POINTS)
        sig = self.clearance(continuous.upsample(flat, p))  # (b, P, pairs)
        j = np.argmin(sig.min(axis=-1), axis=-1)
        best = sig.min(axis=(-1, -2))
        when = j / p
        prev, nxt = np.roll(sig, 1, axis=-2), np.roll(sig, -1, axis=-2)
        ib, ij, ip = np.nonzero((sig <= prev) & (sig <= nxt) & (sig < _REFINE_BELOW))
        if ib.size:
            coef = continuous.spectrum(flat)[ib]  # (c, K, 2)
            if n % 2 == 0:
                coef[:, -1] *= 0.5
            coef[:, 1:] *= 2.0
            w = 2j * np.pi * np.arange(coef.shape[1])

            def f(t):
                pts = np.real(np.einsum("ck,ckd->cd", np.exp(np.outer(t, w)), coef))
                return self.clearance(pts)[np.arange(t.size), ip]

            lo, hi = (ij - 1) / p, (ij + 1) / p
            g = (np.sqrt(5.0) - 1) / 2
            x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
            f1, f2 = f(x1), f(x2)
            while np.max(hi - lo) > 1e-13:
                left = f1 < f2
                hi = np.where(left, x2, hi)
                lo = np.where(left, lo, x1)
                x2n = np.where(left, x1, lo + g * (hi - lo))
                x1n = np.where(left, hi - g * (hi - lo), x2)
                fx = f(np.where(left, x1n, x2n))
                f2, f1 = np.where(left, f1, fx), np.where(left, fx, f2)
                x1, x2 = x1n, x2n
            tm = 0.5 * (lo + hi)
            val = f(tm)
            for k in np.argsort(-val):  # ascending writes: the smallest value wins
                if val[k] < best[ib[k]]:
                    best[ib[k]], when[ib[k]] = val[k], tm[k] % 1.0
        return best.reshape(shape), when.reshape(shape)

    def curve_violation(self, samples: np.ndarray, rfft: np.ndarray | None = None
                        ) -> np.ndarray:
        """Largest :meth:`violation` over each stroke's interpolant, ``(...)`` (``rfft`` is
        accepted for the :class:`~geoflap.admissible.polygon.Region` protocol and unused)."""
        return np.maximum(-self.curve_min_clearance(samples)[0], 0.0)


@dataclass(frozen=True)
class LinearisedClearance:
    """Clearance of a stroke's interpolant at ``points`` uniform times, linearised in its
    ``N`` samples: ``sigma(theta + d) ~ values + jacobian . d`` with ``values (P, pairs)`` and
    ``jacobian (P, pairs, N, 2)`` (``d`` the change of the samples ``(N, 2)``); ``times (P,)``
    in periods, ``pairs`` as :func:`link_pairs`."""

    times: np.ndarray
    values: np.ndarray
    jacobian: np.ndarray
    pairs: tuple[tuple[int, int], ...]


def clearance_rows(
    model: str | Model,
    params: LinkParams,
    samples: np.ndarray,
    *,
    oversampling: int = 4,
    joint_clearance: float | None = None,
) -> LinearisedClearance:
    """The clearance constraints ``sigma_p(theta(t_j)) >= 0`` of a stroke ``samples (N, 2)`` at
    ``P = oversampling N`` points of its interpolant, linearised in the samples (for the SCP):
    ``d sigma_p(t_j) / d theta_k = grad sigma_p(theta(t_j)) L[j, k]`` with ``L`` the
    interpolation matrix (:func:`geoflap.geometry.continuous.interpolation_matrix`)."""
    th = np.asarray(samples, dtype=float)
    if th.ndim != 2 or th.shape[1] != 2:
        raise ValueError(f"samples must have shape (N, 2), got {th.shape}")
    if isinstance(oversampling, bool) or not isinstance(oversampling, int) or oversampling < 1:
        raise ValueError(f"oversampling must be an integer >= 1, got {oversampling!r}")
    n = th.shape[0]
    p = oversampling * n
    L = continuous.interpolation_matrix(n, p)  # (P, N)
    sig, grad = link_clearances(model, params, L @ th, joint_clearance=joint_clearance,
                                gradient=True)
    jac = grad[:, :, None, :] * L[:, None, :, None]
    return LinearisedClearance(np.arange(p) / p, sig, jac, tuple(link_pairs(model)))


def parse_region(text: str, model: str | Model, params: LinkParams,
                 joint_clearance: float | None = None):
    """Admissible region from a command-line spec: ``collision-free`` (:class:`CollisionFree`
    of ``model``), ``hexagon`` (the thin-link hexagon), or any :func:`parse_polygon` form
    (``diamond``, ``diamond:R``, ``thin``, ``box:...``, ``vertices:...``)."""
    key = text.strip().lower() if isinstance(text, str) else text
    if key == "collision-free":
        return CollisionFree(model, params, joint_clearance)
    if key == "hexagon":
        return thin_link_set()
    return parse_polygon(text)

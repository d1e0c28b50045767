"""Net motion per stroke, three ways.

A closed stroke is given by periodic samples ``theta(t_k)``, ``t_k = k T / N``, ``k = 0..N-1``
(first sample not repeated; a repeated endpoint is accepted and dropped), array ``(..., N, 2)``.
Net motion depends only on the loop, so the period never enters.

(a) :func:`displacement_line`  ``-closed integral of A . dtheta`` (..., k): trapezoidal rule on
    the spectral derivative, spectrally accurate for smooth loops.
(b) :func:`displacement_area`  ``integral of w(theta) F(theta) dtheta1 dtheta2`` over the plane,
    ``w`` the winding number of the loop, ``F = -DA`` (:mod:`geoflap.geometry.local_connection`),
    evaluated by
    Green's theorem as ``closed integral of G dtheta2`` with ``G = integral_{c}^{theta1} F(s,
    theta2) ds`` (Gauss-Legendre in ``s``), so self-crossing loops count each region with its
    winding number; :func:`displacement_polygon` does the same for polygons, edge by edge.
(c) :func:`holonomy`  the Lie-group integral of ``g^-1 dg/dt = -A(theta) dtheta/dt`` on SE(2)
    (4th-order Magnus, 2-point Gauss, exact exponential map), returning the net pose and
    the displacement of the model's named points (e.g. the flapper's middle joint).

In an abelian frame (a), (b) and (c) are the same number. In an SE(2) frame (a) and (b) are
the first-order (area-rule) approximations of ``log g(T)``; (c) is the motion itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geoflap.geometry import fourier, se2
from geoflap.geometry.local_connection import connection, curvature, exterior_derivative
from geoflap.geometry.reduction import as_shapes, reduce
from geoflap.model.contract import ModelFrame
from geoflap.model.group import SE2_ROWS, Group
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model, resolve_frame

#: Fewest samples accepted for a stroke.
MIN_SAMPLES = 8


def periodic_samples(samples: np.ndarray, name: str = "samples", n: int | None = 2) -> np.ndarray:
    """Validate periodic samples (..., N, n): finite, ``N >= MIN_SAMPLES``, closed
    (``n=None``: any number of shape variables).

    A repeated endpoint (last sample equal to the first) is dropped. A loop whose closing gap
    (last to first) is far larger than its steps is rejected as not closed.
    """
    arr = as_shapes(samples, name, n)
    if arr.ndim < 2:
        raise ValueError(f"{name} must have shape (..., N, {n or 'n'}) with N samples, got "
                         f"{arr.shape}")
    scale = max(1.0, float(np.abs(arr).max()))
    if arr.shape[-2] > 1 and np.all(np.abs(arr[..., -1, :] - arr[..., 0, :]) <= 1e-12 * scale):
        arr = arr[..., :-1, :]
    n = arr.shape[-2]
    if n < MIN_SAMPLES:
        raise ValueError(f"{name} has {n} samples per loop; at least {MIN_SAMPLES} are needed")
    steps = np.linalg.norm(np.diff(arr, axis=-2), axis=-1)
    gap = np.linalg.norm(arr[..., 0, :] - arr[..., -1, :], axis=-1)
    typical = np.maximum(np.max(steps, axis=-1), 1e-300)
    bad = gap > 4.0 * typical
    if np.any(bad):
        idx = np.argwhere(np.atleast_1d(bad))[0]
        g = np.atleast_1d(gap)[tuple(idx)]
        t = np.atleast_1d(typical)[tuple(idx)]
        raise ValueError(
            f"{name} is not a closed loop: the gap from the last sample back to the first is "
            f"{g:.3g} rad but the largest step between samples is {t:.3g} rad "
            f"(loop {tuple(int(i) for i in idx)}); pass periodic samples theta(kT/N), k=0..N-1"
        )
    return arr


def displacement_line(
    model: str | Model,
    samples: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
) -> np.ndarray:
    """(a) ``-closed integral of A(theta) . dtheta``, shape (..., k) (any number of shape
    variables)."""
    m, fr = resolve_frame(model, frame)
    th = periodic_samples(samples, n=m.n_shape)
    A = connection(m, th, params, fr)
    thdot = fourier.spectral_derivative(th)
    return -np.einsum("...nri,...ni->...r", A, thdot) / th.shape[-2]


def _gauss(order: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(order)
    return 0.5 * (x + 1.0), 0.5 * w


def _density(m: Model, fr: ModelFrame, params: LinkParams, pts: np.ndarray, bracket: bool):
    if bracket:
        return curvature(m, pts, params, fr)
    return -exterior_derivative(m, pts, params, fr)


def _antiderivative(
    m: Model,
    fr: ModelFrame,
    params: LinkParams,
    theta: np.ndarray,
    ref: np.ndarray,
    order: int,
    bracket: bool = True,
) -> np.ndarray:
    """``G(theta) = integral_{ref}^{theta1} F(s, theta2) ds`` (..., P, k) at points (..., P, 2)."""
    u, w = _gauss(order)
    t1 = theta[..., 0]
    r = ref[..., None]
    s = r[..., None] + (t1 - r)[..., None] * u
    pts = np.stack([s, np.broadcast_to(theta[..., 1][..., None], s.shape)], axis=-1)
    F = _density(m, fr, params, pts, bracket)
    return np.einsum("...pqk,q->...pk", F, w) * (t1 - r)[..., None]


def displacement_area(
    model: str | Model,
    samples: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
    order: int = 24,
    bracket: bool = True,
) -> np.ndarray:
    """(b) Area integral of ``F`` weighted by the winding number, shape (..., k).

    ``bracket=False`` integrates ``-dA`` alone (the paper's ``exp(-integral dA)``), which in
    an SE(2) frame misses the Lie-bracket term. The boundary is the trigonometric
    interpolant of the samples (the same smooth loop (a) integrates along); ``order``
    Gauss points integrate ``F`` across from ``theta1 = c``, the loop's mean ``theta1``.
    """
    m, fr = resolve_frame(model, frame)
    th = periodic_samples(samples)
    ref = th[..., 0].mean(axis=-1)
    G = _antiderivative(m, fr, params, th, ref, order, bracket)
    thdot = fourier.spectral_derivative(th)
    return np.einsum("...nk,...n->...k", G, thdot[..., 1]) / th.shape[-2]


def displacement_polygon(
    model: str | Model,
    vertices: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
    order: int = 24,
    bracket: bool = True,
) -> np.ndarray:
    """(b) for a closed polygon with vertices (..., V, 2) (any winding, self-crossing allowed)."""
    m, fr = resolve_frame(model, frame)
    v = as_shapes(vertices, "vertices")
    if v.ndim < 2 or v.shape[-2] < 3:
        raise ValueError(f"a polygon needs at least 3 vertices, got shape {v.shape}")
    p, q = v, np.roll(v, -1, axis=-2)
    u, w = _gauss(order)
    pts = p[..., None, :] + (q - p)[..., None, :] * u[:, None]
    flat = pts.reshape(*pts.shape[:-3], -1, 2)
    ref = v[..., 0].mean(axis=-1)
    G = _antiderivative(m, fr, params, flat, ref, order, bracket).reshape(*pts.shape[:-1], -1)
    d2 = (q - p)[..., 1]
    return np.einsum("...eqk,q,...e->...k", G, w, d2)


@dataclass(frozen=True)
class Holonomy:
    """Net motion over one stroke from the Lie-group integration, starting at ``g(0) = e``.

    ``g``: the body frame's final pose ``(x, y, beta)`` in its initial frame (..., 3);
    ``points``: net displacement (..., 2) of each named point of the model, in the initial
    body frame (for the flapper: ``middle_joint``); ``steps``: Magnus steps used.
    """

    g: np.ndarray
    points: dict[str, np.ndarray]
    steps: int


def body_velocity(A: np.ndarray, thetadot: np.ndarray, rows: tuple[str, ...]) -> np.ndarray:
    """The body velocity ``xi = g^-1 dg/dt = -A(theta) thetadot`` as an se(2) vector ``(x, y,
    beta)`` (..., 3): ``A (..., k, n)`` the connection of a frame with rows ``rows`` (``k``
    names among ``'x'``, ``'y'``, ``'beta'``), ``thetadot (..., n)``; the frame's missing rows
    are 0 (the flapper's abelian frame moves along ``y`` only). Same as
    ``Group(rows).body_velocity(A, thetadot)``."""
    return Group(tuple(rows)).body_velocity(A, thetadot)


def _magnus_increments(
    m: Model, fr: ModelFrame, params: LinkParams, th: np.ndarray, steps: int
) -> np.ndarray:
    """The 4th-order Magnus step ``exp(h/2 (X1 + X2) + sqrt(3)/12 h^2 [X1, X2])`` of each
    of ``steps`` equal steps over one period (..., steps, 3), ``X`` at the Gauss points."""
    h = 1.0 / steps
    c = np.array([0.5 - np.sqrt(3) / 6, 0.5 + np.sqrt(3) / 6])
    # the Gauss points of all steps are two shifted uniform grids: one FFT each
    (p0, v0), (p1, v1) = (fourier.interpolate_grid(th, steps, ci, derivative=True) for ci in c)
    pos = np.stack([p0, p1], axis=-2).reshape(*th.shape[:-2], 2 * steps, th.shape[-1])
    vel = np.stack([v0, v1], axis=-2).reshape(*th.shape[:-2], 2 * steps, th.shape[-1])
    X = fr.group.body_velocity(reduce(m, pos, params, fr).A, vel)
    X = X.reshape(*th.shape[:-2], steps, 2, 3)
    X1, X2 = X[..., 0, :], X[..., 1, :]
    return se2.exp(0.5 * h * (X1 + X2) + (np.sqrt(3) / 12) * h * h * se2.bracket(X1, X2))


def _points(m: Model, fr: ModelFrame, params, th0: np.ndarray, g: np.ndarray) -> dict:
    p = m.resolve_params(params)
    out = {}
    for name in fr.points:
        p0 = fr.point(name, th0, p)
        out[name] = se2.act(g, p0) - p0
    return out


def holonomy(
    model: str | Model,
    samples: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
    steps: int | None = None,
) -> Holonomy:
    """(c) Integrate ``g^-1 dg/dt = -A(theta) dtheta/dt`` exactly on SE(2) over one stroke.

    4th-order Magnus: ``g_{n+1} = g_n exp(h/2 (X1 + X2) + sqrt(3)/12 h^2 [X1, X2])`` with
    ``X`` at the two Gauss points of each step, ``theta`` and ``thetadot`` from the loop's
    trigonometric interpolant (any number of shape variables). Default ``steps = max(4 N,
    512)``. The product of the steps is the frame's group's (:meth:`Group.holonomy`).
    """
    m, fr = resolve_frame(model, frame)
    th = periodic_samples(samples, n=m.n_shape)
    steps = max(4 * th.shape[-2], 512) if steps is None else int(steps)
    if steps < 1:
        raise ValueError(f"steps must be a positive integer, got {steps}")
    g = fr.group.holonomy(_magnus_increments(m, fr, params, th, steps))
    return Holonomy(g, _points(m, fr, params, th[..., 0, :], g), steps)


def _line_motion(m: Model, fr: ModelFrame, params, th: np.ndarray,
                 A: np.ndarray | None = None) -> np.ndarray:
    """Net motion of a commutative group: the line integral, embedded in (x, y, beta)."""
    if A is None:
        A = connection(m, th, params, fr)
    thdot = fourier.spectral_derivative(th)
    return fr.group.embed(-np.einsum("...nri,...ni->...r", A, thdot) / th.shape[-2])


def _magnus_motion(m: Model, fr: ModelFrame, params, th: np.ndarray,
                   A: np.ndarray | None = None) -> np.ndarray:
    return holonomy(m, th, params, fr).g


#: How each group's net motion is computed exactly (:attr:`Group.holonomy_method`).
HOLONOMY_METHODS = {"line": _line_motion, "magnus": _magnus_motion}


def net_motion(
    model: str | Model,
    samples: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
    A: np.ndarray | None = None,
) -> np.ndarray:
    """Net motion ``g(0)^-1 g(T)`` of a stroke as ``(x, y, beta)`` in the frame at the stroke's
    start, shape (..., 3), by the frame's group's exact method (line integral in a
    commutative group, the Magnus integrator in SE(2)). ``A``: the connection at the samples,
    when already at hand."""
    m, fr = resolve_frame(model, frame)
    th = periodic_samples(samples, n=m.n_shape)
    return HOLONOMY_METHODS[fr.group.holonomy_method](m, fr, params, th, A)


@dataclass(frozen=True)
class BodyPath:
    """The body frame's pose ``g(t_k)`` (..., N+1, 3) at the sample times ``t_k = k T/N``,
    ``k = 0..N`` (``g(t_0) = e``, ``g(t_N)`` the net motion), and the path of each named point
    (..., N+1, 2) in the initial body frame."""

    g: np.ndarray
    points: dict[str, np.ndarray]


def body_path(
    model: str | Model,
    samples: np.ndarray,
    params: LinkParams = PAPER,
    frame: str | ModelFrame | None = None,
    substeps: int = 4,
) -> BodyPath:
    """Lab-frame motion during one stroke: the Magnus integration of :func:`holonomy` with
    ``substeps`` steps per sample interval, recorded at every sample time."""
    m, fr = resolve_frame(model, frame)
    th = periodic_samples(samples, n=m.n_shape)
    n = th.shape[-2]
    steps = n * int(substeps)
    inc = _magnus_increments(m, fr, params, th, steps)
    g = np.zeros(th.shape[:-2] + (n + 1, 3))
    cur = np.zeros(th.shape[:-2] + (3,))
    for k in range(steps):
        cur = se2.compose(cur, inc[..., k, :])
        if (k + 1) % substeps == 0:
            g[..., (k + 1) // substeps, :] = cur
    closed = np.concatenate([th, th[..., :1, :]], axis=-2)
    points = {}
    p = m.resolve_params(params)
    for name in fr.points:
        body = fr.point(name, closed, p)
        points[name] = se2.act(g, body) - body[..., :1, :]
    return BodyPath(g, points)


def net_displacement(
    model: str | Model, samples: np.ndarray, params: LinkParams = PAPER
) -> np.ndarray:
    """Distance travelled per stroke ``D`` along the model's forward direction, shape (...).

    Flapper: the exact abelian reduction (middle joint along the symmetry axis). Other
    models: the forward row of the net motion in their forward frame (:func:`net_motion`).
    """
    m = get_model(model)
    fr, row = m.forward_frame()
    return forward_displacement(m, samples, params, fr, row)


def forward_displacement(m: Model, samples: np.ndarray, params, fr: ModelFrame, row: int,
                         A: np.ndarray | None = None) -> np.ndarray:
    """Row ``row`` (of the frame's group) of the net motion, shape (...); ``A``: the
    connection at the samples when already at hand (reused by the line integral)."""
    g = net_motion(m, samples, params, fr, A)
    return g[..., SE2_ROWS.index(fr.group.rows[row])]

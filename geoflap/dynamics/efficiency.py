"""Distance, effort and efficiency of strokes, one at a time or in vectorised batches.

A stroke given by samples ``(..., N, 2)`` means their trigonometric interpolant
(:mod:`geoflap.geometry.continuous`); every number below is that curve's, at period ``T``:

* ``D``: net displacement per stroke along the model's forward direction
  (:func:`geoflap.dynamics.displacement.net_displacement`), independent of ``T`` and of the timing;
* ``W = integral |tau|^2 dt`` (:func:`geoflap.dynamics.torque.torque_effort`), ``W ~ T^-3``;
* ``E = integral thetadot^T M thetadot dt`` (:func:`geoflap.dynamics.torque.energy_cost`),
  ``E ~ T^-1``;
* ``delta = W / |D|`` (the paper's inefficiency) and ``E / |D|``;
* net rotation ``-closed integral of A_beta . dtheta`` of an SE(2) frame (exact: the
  rotation part of SE(2) is abelian); zero for symmetric strokes of the flapper;
* ``max_violation``: the largest violation of the admissible region over the whole curve,
  in the region's ``violation_unit``; ``admissible`` when it is at most ``ADMISSIBLE_TOL``.

The integrals are accurate to a relative ``rtol`` (default ``1e-10``): each stroke's
quadrature starts at its own samples and is refined (upsampled 2x at a time) only when the
integrands' spectral tail says so; ``points`` and ``resolved`` report what it took.

A stroke is *degenerate* when ``|D|`` is at rounding level (reciprocal strokes, zero area);
its ``delta`` is ``inf`` and the ``degenerate`` flag says so.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from geoflap.admissible.polygon import Region, diamond
from geoflap.dynamics.displacement import holonomy, periodic_samples
from geoflap.dynamics.torque import discrete_torques, inverse_dynamics
from geoflap.geometry import continuous
from geoflap.geometry.local_connection import connection
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model
from geoflap.validate import check_period

#: ``|D|`` below this fraction of the loop's squared extent counts as zero displacement.
DEGENERATE_RTOL = 1e-12
#: A curve whose largest violation is at most this (in the region's unit) is admissible.
ADMISSIBLE_TOL = 1e-12
#: Large batches are processed in blocks of about this many samples, so the temporaries
#: of the elementwise algebra stay in cache (measured: 1.5x faster than one huge block).
BLOCK_SAMPLES = 65_536


@dataclass(frozen=True)
class Efficiency:
    """Per-stroke numbers; every array field has the batch shape of the input (scalars for
    one). ``points``: quadrature points the stroke's integrals needed; ``resolved``: their
    error estimates met ``rtol``; ``violation_unit``: the unit of ``max_violation``."""

    D: np.ndarray
    W: np.ndarray
    E: np.ndarray
    delta: np.ndarray
    energy_per_distance: np.ndarray
    net_rotation: np.ndarray
    admissible: np.ndarray
    max_violation: np.ndarray
    degenerate: np.ndarray
    period: np.ndarray
    points: np.ndarray
    resolved: np.ndarray
    violation_unit: str = ""

    def as_dict(self) -> dict[str, object]:
        """Plain Python numbers/lists (JSON-ready)."""
        return {k: np.asarray(v).tolist() for k, v in self.__dict__.items()}


_ARRAY_FIELDS = tuple(k for k in Efficiency.__dataclass_fields__ if k != "violation_unit")


def net_rotation(model: str | Model, samples: np.ndarray, params: LinkParams = PAPER,
                 rtol: float = continuous.RTOL):
    """Net rotation per stroke of the model's first SE(2) frame (rad), shape (...), on the
    interpolant (quadrature refined to ``rtol`` relative, or ``SCALE_FLOOR`` absolute of
    ``mean |A_beta . thetadot|``); zeros when the model has no SE(2) frame."""
    m = get_model(model)
    th = periodic_samples(samples)
    fr = _rotation_frame(m)
    if fr is None:
        return np.zeros(th.shape[:-2])
    k = fr.rows.index("beta")

    def integrand(fine, vel, acc, index: np.ndarray) -> np.ndarray:
        A = connection(m, fine, params, fr)[..., k, :]
        return -np.einsum("...ni,...ni->...n", A, vel)[..., None, :]

    flat = th.reshape(-1, *th.shape[-2:])
    res = continuous.adaptive_integrals(integrand, flat, rtol)
    return res.values[:, 0].reshape(th.shape[:-2])


def _abelian_integrands(fr, th: np.ndarray, vel0: np.ndarray, acc0: np.ndarray, T: np.ndarray,
                        params: LinkParams) -> np.ndarray:
    """Integrands ``(-A.thetadot, |tau|^2, thetadot^T M thetadot)`` (..., 3, P) at the samples
    ``th`` (..., P, 2) of the interpolant (``vel0``, ``acc0``: its derivatives in ``u = t/T``),
    in an abelian frame, with scalar algebra only.

    Their period means are ``D``, ``W`` and ``E`` (time in periods: ``W`` carries ``T^-3``,
    ``E`` ``T^-1``). With ``Q = I_loc``, ``P = I_cpl``, ``S = I_shp``, ``u = P.v``, ``w = P.a``:
    ``M x = S x - P (P.x)/Q``; ``(dM/dt) v = S' v - (P' u + P (P'.v))/Q + P u Q'/Q^2`` with
    ``X' = sum_j v_j d_j X``; ``v^T d_i M v = v^T d_i S v - 2 (d_i P.v) u/Q + u^2 d_i Q/Q^2``;
    ``tau = M a + (dM/dt) v - 1/2 v^T dM v``, ``A.v = u/Q``, ``v^T M v = v^T S v - u^2/Q``.
    """
    (loc, cpl, shp), (dloc, dcpl, dshp) = fr.inertia_blocks(th, params, (0, 1))
    Q = loc[..., 0, 0]
    P1, P2 = cpl[..., 0, 0], cpl[..., 0, 1]
    S11, S12, S22 = shp[..., 0, 0], shp[..., 0, 1], shp[..., 1, 1]
    v1, v2 = vel0[..., 0], vel0[..., 1]
    a1, a2 = acc0[..., 0], acc0[..., 1]
    iq = 1.0 / Q
    u = P1 * v1 + P2 * v2
    w = P1 * a1 + P2 * a2
    # time derivatives along the stroke: X' = v1 d_1 X + v2 d_2 X
    Qd = v1 * dloc[..., 0, 0, 0] + v2 * dloc[..., 1, 0, 0]
    P1d = v1 * dcpl[..., 0, 0, 0] + v2 * dcpl[..., 1, 0, 0]
    P2d = v1 * dcpl[..., 0, 0, 1] + v2 * dcpl[..., 1, 0, 1]
    S11d = v1 * dshp[..., 0, 0, 0] + v2 * dshp[..., 1, 0, 0]
    S12d = v1 * dshp[..., 0, 0, 1] + v2 * dshp[..., 1, 0, 1]
    S22d = v1 * dshp[..., 0, 1, 1] + v2 * dshp[..., 1, 1, 1]
    Pdv = P1d * v1 + P2d * v2
    uq = u * iq
    out = np.empty(th.shape[:-2] + (3, th.shape[-2]))
    tau_sq = np.zeros(th.shape[:-1])
    for i, (Pi, Pid, Sa, Sv) in enumerate((  # noqa: B007 (Pi, Pid: row i of P, P')
        (P1, P1d, S11 * a1 + S12 * a2, S11d * v1 + S12d * v2),
        (P2, P2d, S12 * a1 + S22 * a2, S12d * v1 + S22d * v2),
    )):
        dSi = dshp[..., i, :, :]
        vdSv = dSi[..., 0, 0] * v1 * v1 + 2 * dSi[..., 0, 1] * v1 * v2 + dSi[..., 1, 1] * v2 * v2
        dPiv = dcpl[..., i, 0, 0] * v1 + dcpl[..., i, 0, 1] * v2
        qform = vdSv - 2 * dPiv * uq + uq * uq * dloc[..., i, 0, 0]
        m_acc = Sa - Pi * w * iq
        mdot_v = Sv - (Pid * u + Pi * Pdv) * iq + Pi * uq * Qd * iq
        tau_sq += (m_acc + mdot_v - 0.5 * qform) ** 2
    Tn = T[..., None]
    out[..., 0, :] = -uq
    out[..., 1, :] = tau_sq / Tn**3
    out[..., 2, :] = (S11 * v1 * v1 + 2 * S12 * v1 * v2 + S22 * v2 * v2 - u * uq) / Tn
    return out


def _general_integrands(m: Model, fr, row: int, th: np.ndarray, vel: np.ndarray,
                        acc: np.ndarray, T: np.ndarray, params: LinkParams) -> np.ndarray:
    """As :func:`_abelian_integrands` from the reduced metric, for any frame (..., P, 3);
    row 0 is ``-A_row . thetadot`` (``D`` itself only in an abelian frame)."""
    r = reduce(m, th, params, fr, order=1)
    Tn = T[..., None, None]
    out = np.empty(th.shape[:-2] + (3, th.shape[-2]))
    out[..., 0, :] = -np.einsum("...ni,...ni->...n", r.A[..., row, :], vel)
    tau = inverse_dynamics(r, vel / Tn, acc / Tn**2)
    out[..., 1, :] = np.sum(tau**2, axis=-1) * T[..., None]
    v = vel / Tn
    M = r.M
    out[..., 2, :] = (M[..., 0, 0] * v[..., 0] ** 2 + 2 * M[..., 0, 1] * v[..., 0] * v[..., 1]
                   + M[..., 1, 1] * v[..., 1] ** 2) * T[..., None]
    return out


def _length_scale(m: Model, params: LinkParams) -> float:
    """The model's length scale: the (largest) link semi-axis ``a``."""
    rp = m.resolve_params(params)
    links = getattr(rp, "links", None)
    return float(max(link.a for link in links)) if links else float(rp.a)


def _rotation_frame(m: Model):
    for fr in m.frames.values():
        if "beta" in fr.rows:
            return fr
    return None


def _integrals(m: Model, th: np.ndarray, T: np.ndarray, params: LinkParams, rotation: bool,
               rtol: float, rfft: np.ndarray) -> tuple[np.ndarray, continuous.Integrals]:
    """``(D, W, E, rotation)`` columns (B, 4) of strokes ``th (B, N, 2)`` on their interpolant."""
    fr, row = m.forward_frame()
    rot_fr = _rotation_frame(m) if rotation else None

    def integrands(fine, vel, acc, index: np.ndarray) -> np.ndarray:
        Tb = T[index]
        if fr.group.commutative:
            g = _abelian_integrands(fr, fine, vel, acc, Tb, m.resolve_params(params))
        else:
            g = _general_integrands(m, fr, row, fine, vel, acc, Tb, params)
        if rot_fr is None:
            return g
        A = connection(m, fine, params, rot_fr)[..., rot_fr.rows.index("beta"), :]
        return np.concatenate([g, -np.einsum("...ni,...ni->...n", A, vel)[..., None, :]],
                              axis=-2)

    # the rotation column (zero by symmetry for the flapper: rounding noise) is computed on
    # the grid the other three need, not tested
    res = continuous.adaptive_integrals(integrands, th, rtol, checked=3, rfft=rfft)
    cols = res.values
    if rot_fr is None:
        cols = np.concatenate([cols, np.full(cols.shape[:-1] + (1,), np.nan)], axis=-1)
    if not fr.group.commutative:
        # D of an SE(2) frame is the holonomy's component, not the line integral
        cols[:, 0] = _holonomy_component(m, fr, row, th, params, rtol)
    return cols, res


def _holonomy_component(m: Model, fr, row: int, th: np.ndarray, params: LinkParams,
                        rtol: float) -> np.ndarray:
    """The forward component of the SE(2) holonomy, Magnus steps doubled until it changes
    by less than ``rtol`` (relative to ``max(|D|, SCALE_FLOOR)``)."""
    comp = ("x", "y", "beta").index(fr.rows[row])
    steps = max(4 * th.shape[-2], 512)
    prev = holonomy(m, th, params, fr, steps).g[..., comp]
    out = prev.copy()
    todo = np.arange(th.shape[0])
    while todo.size and steps < continuous.MAX_POINTS:
        steps *= 2
        cur = holonomy(m, th[todo], params, fr, steps).g[..., comp]
        done = np.abs(cur - prev[todo]) <= rtol * np.maximum(np.abs(cur), continuous.SCALE_FLOOR)
        out[todo] = cur
        prev[todo] = cur
        todo = todo[~done]
    return out


def evaluate(
    model: str | Model,
    samples: np.ndarray,
    period: float | np.ndarray = 1.0,
    params: LinkParams = PAPER,
    polygon: Region | None = None,
    torque_method: str = "continuous",
    rotation: bool = True,
    workers: int = 1,
    rtol: float = continuous.RTOL,
) -> Efficiency:
    """Evaluate ``D, W, E, delta``, rotation and admissibility of strokes (..., N, 2).

    Every number is the trigonometric interpolant's (:mod:`geoflap.geometry.continuous`):
    the integrals to the relative accuracy ``rtol`` (the quadrature is refined per stroke
    until its error estimate meets it; ``points`` says how many points each stroke needed,
    ``resolved`` whether ``rtol`` was met), admissibility for the whole curve
    (``polygon``: any region with ``curve_violation``, default the paper's diamond; see
    :mod:`geoflap.admissible`). ``torque_method='discrete'`` uses the midpoint discrete
    torques at the samples instead (the discretisation's own effort, not the interpolant's).

    Large batches run in cache-sized blocks; ``workers > 1`` runs the blocks on that many
    threads (NumPy releases the GIL in its kernels, so the batch is shared, not copied).
    ``rotation=False`` skips the net rotation (reported as NaN), which needs an SE(2) frame;
    for the flapper it is zero by symmetry.
    """
    m = get_model(model)
    th = periodic_samples(samples)
    poly = polygon if polygon is not None else diamond()
    if not hasattr(poly, "curve_violation"):
        raise ValueError(f"polygon must be an admissible region (a geoflap.admissible Polygon "
                         f"or CollisionFree), got {poly!r}")
    if torque_method not in ("continuous", "discrete"):
        raise ValueError(f"torque_method must be 'continuous' or 'discrete', got "
                         f"{torque_method!r}")
    if isinstance(rtol, bool) or not isinstance(rtol, float | int) or not 1e-14 <= rtol < 1:
        raise ValueError(f"rtol must be a number in [1e-14, 1), got {rtol!r}")
    T = np.broadcast_to(check_period(period), th.shape[:-2])
    per_block = max(1, BLOCK_SAMPLES // th.shape[-2])
    batch = int(np.prod(th.shape[:-2]))
    if not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    if batch > per_block:
        flat, Tf = th.reshape(batch, *th.shape[-2:]), T.reshape(batch)

        def block(i: int) -> Efficiency:
            return evaluate(m, flat[i:i + per_block], Tf[i:i + per_block], params, poly,
                            torque_method, rotation, 1, rtol)

        starts = range(0, batch, per_block)
        if workers == 1:
            parts = [block(i) for i in starts]
        else:
            with ThreadPoolExecutor(workers) as pool:
                parts = list(pool.map(block, starts))
        return Efficiency(**{
            key: np.concatenate([getattr(p, key) for p in parts]).reshape(th.shape[:-2])
            for key in _ARRAY_FIELDS}, violation_unit=poly.violation_unit)
    flat = th.reshape(batch, *th.shape[-2:])
    Tf = np.ascontiguousarray(T).reshape(batch)
    raw = np.fft.rfft(flat, axis=-2)  # shared by the quadrature and the curve test
    cols, res = _integrals(m, flat, Tf, params, rotation, rtol, raw)
    D, W, E, rot = cols.T
    if torque_method == "discrete":
        tau = discrete_torques(m, flat, Tf, params)
        W = Tf * np.mean(np.sum(tau**2, axis=-1), axis=-1)
    shape = th.shape[:-2]
    # scale-aware: |D| against the loop's squared extent in units of the link length a, with
    # the extent floored at sqrt(eps) (a point stroke's D is rounding, not displacement)
    extent = np.maximum(np.ptp(flat, axis=-2).max(axis=-1), np.sqrt(np.finfo(float).eps))
    degenerate = np.abs(D) <= DEGENERATE_RTOL * _length_scale(m, params) * extent**2
    absd = np.where(degenerate, 1.0, np.abs(D))
    violation = np.asarray(poly.curve_violation(flat, rfft=raw), dtype=float)
    fields = dict(
        D=D, W=W, E=E, delta=np.where(degenerate, np.inf, W / absd),
        energy_per_distance=np.where(degenerate, np.inf, E / absd), net_rotation=rot,
        admissible=violation <= ADMISSIBLE_TOL, max_violation=violation,
        degenerate=degenerate, period=Tf, points=res.points, resolved=res.resolved,
    )
    return Efficiency(**{k: v.reshape(shape) for k, v in fields.items()},
                      violation_unit=poly.violation_unit)

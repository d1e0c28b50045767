"""Distance, effort and efficiency of strokes, one at a time or in vectorised batches.

For a stroke (periodic samples ``(..., N, 2)``) at period ``T``:

* ``D``: net displacement per stroke along the model's forward direction
  (:func:`geoflap.dynamics.displacement.net_displacement`), independent of ``T`` and of the timing;
* ``W = integral |tau|^2 dt`` (:func:`geoflap.dynamics.torque.torque_effort`), ``W ~ T^-3``;
* ``E = integral thetadot^T M thetadot dt`` (:func:`geoflap.dynamics.torque.energy_cost`), ``E ~
T^-1``;
* ``delta = W / |D|`` (the paper's inefficiency) and ``E / |D|``;
* net rotation ``-closed integral of A_beta . dtheta`` of an SE(2) frame (exact: the
  rotation part of SE(2) is abelian); zero for symmetric strokes of the flapper.

A stroke is *degenerate* when ``|D|`` is at rounding level (reciprocal strokes, zero area);
its ``delta`` is ``inf`` and the ``degenerate`` flag says so.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from geoflap.admissible.region import Polygon, diamond
from geoflap.dynamics.displacement import displacement_line, holonomy, periodic_samples
from geoflap.dynamics.torque import _period, discrete_torques, energy_cost_from, torques_from
from geoflap.geometry import fourier
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model

#: ``|D|`` below this fraction of the loop's squared extent counts as zero displacement.
DEGENERATE_RTOL = 1e-12
#: Large batches are processed in blocks of about this many samples, so the temporaries
#: of the elementwise algebra stay in cache (measured: 1.5x faster than one huge block).
BLOCK_SAMPLES = 65_536


@dataclass(frozen=True)
class Efficiency:
    """Per-stroke numbers; every field has the batch shape of the input (scalars for one)."""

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

    def as_dict(self) -> dict[str, object]:
        """Plain Python numbers/lists (JSON-ready)."""
        return {k: np.asarray(v).tolist() for k, v in self.__dict__.items()}


def net_rotation(model: str | Model, samples: np.ndarray, params: LinkParams = PAPER):
    """Net rotation per stroke of the model's first SE(2) frame (rad), shape (...)."""
    m = get_model(model)
    for fr in m.frames.values():
        if "beta" in fr.rows:
            return displacement_line(m, samples, params, fr)[..., fr.rows.index("beta")]
    return np.zeros(np.shape(samples)[:-2])


def _abelian_costs(fr, th: np.ndarray, T: np.ndarray, params: LinkParams):
    """``(D, W, E)`` in an abelian frame from the generated blocks with scalar algebra only.

    With ``Q = I_loc``, ``P = I_cpl``, ``S = I_shp``, ``u = P.v``, ``w = P.a``:
    ``M x = S x - P (P.x)/Q``; ``(dM/dt) v = S' v - (P' u + P (P'.v))/Q + P u Q'/Q^2`` with
    ``X' = sum_j v_j d_j X``; ``v^T d_i M v = v^T d_i S v - 2 (d_i P.v) u/Q + u^2 d_i Q/Q^2``;
    ``tau = M a + (dM/dt) v - 1/2 v^T dM v``, ``A.v = u/Q``, ``v^T M v = v^T S v - u^2/Q``.
    """
    n = th.shape[-2]
    spec = np.fft.rfft(th, axis=-2)
    d1 = 2j * np.pi * np.fft.rfftfreq(n, d=1.0 / n)
    if n % 2 == 0:
        d1[-1] = 0.0  # as fourier.spectral_derivative, applied twice for the acceleration
    vel0 = np.fft.irfft(spec * d1[:, None], n=n, axis=-2)  # d/dt at period 1
    acc0 = np.fft.irfft(spec * (d1 * d1)[:, None], n=n, axis=-2)
    args = (th[..., 0], th[..., 1], *params.symbols())
    both = getattr(fr.module, "inertia_blocks_with_d1", None)  # generated modules have it
    if both is not None:
        loc, cpl, shp, dloc, dcpl, dshp = both(*args)
    else:
        loc, cpl, shp = fr.module.inertia_blocks(*args)
        dloc, dcpl, dshp = fr.module.inertia_blocks_d1(*args)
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
    tau = []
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
        tau.append(m_acc + mdot_v - 0.5 * qform)
    Tn = T[..., None]
    tau_sq = (tau[0] ** 2 + tau[1] ** 2) / Tn**4
    W = T * np.mean(tau_sq, axis=-1)
    vsv = S11 * v1 * v1 + 2 * S12 * v1 * v2 + S22 * v2 * v2 - u * uq
    E = np.mean(vsv, axis=-1) / T
    D = -np.mean(uq, axis=-1)
    return D, W, E


def evaluate(
    model: str | Model,
    samples: np.ndarray,
    period: float | np.ndarray = 1.0,
    params: LinkParams = PAPER,
    polygon: Polygon | None = None,
    torque_method: str = "continuous",
    rotation: bool = True,
    workers: int = 1,
) -> Efficiency:
    """Evaluate ``D, W, E, delta``, rotation and admissibility of strokes (..., N, 2).

    Large batches run in cache-sized blocks; ``workers > 1`` runs the blocks on that many
    threads (NumPy releases the GIL in its kernels, so the batch is shared, not copied).

    One evaluation of the connection and metric at the samples serves ``D``, ``W`` and ``E``
    (in the model's forward frame). ``rotation=False`` skips the net rotation (reported as
    NaN), which needs an SE(2) frame; for the flapper it is zero by symmetry.
    """
    m = get_model(model)
    th = periodic_samples(samples)
    poly = polygon if polygon is not None else diamond()
    T = np.broadcast_to(_period(period), th.shape[:-2])
    per_block = max(1, BLOCK_SAMPLES // th.shape[-2])
    batch = int(np.prod(th.shape[:-2]))
    if not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    if batch > per_block:
        flat, Tf = th.reshape(batch, *th.shape[-2:]), T.reshape(batch)

        def block(i: int) -> Efficiency:
            return evaluate(m, flat[i:i + per_block], Tf[i:i + per_block], params, poly,
                            torque_method, rotation)

        starts = range(0, batch, per_block)
        if workers == 1:
            parts = [block(i) for i in starts]
        else:
            with ThreadPoolExecutor(workers) as pool:
                parts = list(pool.map(block, starts))
        return Efficiency(**{
            key: np.concatenate([getattr(p, key) for p in parts]).reshape(th.shape[:-2])
            for key in Efficiency.__dataclass_fields__})
    fr, row = m.forward_frame()
    if fr.abelian and torque_method == "continuous":
        D, W, E = _abelian_costs(fr, th, T, params)
        return _finish(m, th, T, params, poly, D, W, E, rotation)
    r = reduce(m, th, params, fr, order=1)
    if fr.abelian:
        thdot = fourier.spectral_derivative(th)
        D = -np.einsum("...ni,...ni->...", r.A[..., row, :], thdot) / th.shape[-2]
    else:
        D = holonomy(m, th, params, fr).g[..., ("x", "y", "beta").index(fr.rows[row])]
    if torque_method == "continuous":
        tau = torques_from(r, th, T)
    elif torque_method == "discrete":
        tau = discrete_torques(m, th, T, params)
    else:
        raise ValueError(f"torque_method must be 'continuous' or 'discrete', got "
                         f"{torque_method!r}")
    W = T * np.mean(np.sum(tau**2, axis=-1), axis=-1)
    E = energy_cost_from(r, th, T)
    return _finish(m, th, T, params, poly, D, W, E, rotation)


def _finish(m, th, T, params, poly, D, W, E, rotation) -> Efficiency:
    # scale-aware: |D| against the loop's squared extent in units of the link length a, with
    # the extent floored at sqrt(eps) (a point stroke's D is rounding, not displacement)
    extent = np.maximum(np.ptp(th, axis=-2).max(axis=-1), np.sqrt(np.finfo(float).eps))
    degenerate = np.abs(D) <= DEGENERATE_RTOL * params.a * extent**2
    absd = np.where(degenerate, 1.0, np.abs(D))
    delta = np.where(degenerate, np.inf, W / absd)
    e_per_d = np.where(degenerate, np.inf, E / absd)
    violation = poly.violation(th).max(axis=-1)
    rot = net_rotation(m, th, params) if rotation else np.full(D.shape, np.nan)
    return Efficiency(
        D=D, W=W, E=E, delta=delta, energy_per_distance=e_per_d,
        net_rotation=rot, admissible=violation <= 1e-12,
        max_violation=violation, degenerate=degenerate, period=np.asarray(T),
    )

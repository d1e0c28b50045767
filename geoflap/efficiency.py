"""Distance, effort and efficiency of strokes, one at a time or in vectorised batches.

For a stroke (periodic samples ``(..., N, 2)``) at period ``T``:

* ``D``: net displacement per stroke along the model's forward direction
  (:func:`geoflap.displacement.net_displacement`), independent of ``T`` and of the timing;
* ``W = integral |tau|^2 dt`` (:func:`geoflap.torque.torque_effort`), ``W ~ T^-3``;
* ``E = integral thetadot^T M thetadot dt`` (:func:`geoflap.torque.energy_cost`), ``E ~ T^-1``;
* ``delta = W / |D|`` (the paper's inefficiency) and ``E / |D|``;
* net rotation ``-closed integral of A_beta . dtheta`` of an SE(2) frame (exact: the
  rotation part of SE(2) is abelian); zero for symmetric strokes of the flapper.

A stroke is *degenerate* when ``|D|`` is at rounding level (reciprocal strokes, zero area);
its ``delta`` is ``inf`` and the ``degenerate`` flag says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geoflap import fourier
from geoflap.admissible import Polygon, diamond
from geoflap.displacement import displacement_line, holonomy, periodic_samples
from geoflap.models import Model, get_model
from geoflap.params import PAPER, LinkParams
from geoflap.reduction import reduce
from geoflap.torque import _period, discrete_torques, energy_cost_from, torques_from

#: ``|D|`` below this fraction of the loop's squared extent counts as zero displacement.
DEGENERATE_RTOL = 1e-12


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


def evaluate(
    model: str | Model,
    samples: np.ndarray,
    period: float | np.ndarray = 1.0,
    params: LinkParams = PAPER,
    polygon: Polygon | None = None,
    torque_method: str = "continuous",
    rotation: bool = True,
) -> Efficiency:
    """Evaluate ``D, W, E, delta``, rotation and admissibility of strokes (..., N, 2).

    One evaluation of the connection and metric at the samples serves ``D``, ``W`` and ``E``
    (in the model's forward frame). ``rotation=False`` skips the net rotation (reported as
    NaN), which needs an SE(2) frame; for the flapper it is zero by symmetry.
    """
    m = get_model(model)
    th = periodic_samples(samples)
    poly = polygon if polygon is not None else diamond()
    T = np.broadcast_to(_period(period), th.shape[:-2])
    fr, row = m.forward_frame()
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
    extent = np.ptp(th, axis=-2).max(axis=-1)
    degenerate = np.abs(D) <= DEGENERATE_RTOL * np.maximum(extent, 1e-300) ** 2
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

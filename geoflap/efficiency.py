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

from geoflap.admissible import Polygon, diamond
from geoflap.displacement import displacement_line, net_displacement, periodic_samples
from geoflap.models import Model, get_model
from geoflap.params import PAPER, LinkParams
from geoflap.torque import energy_cost, torque_effort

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
) -> Efficiency:
    """Evaluate ``D, W, E, delta``, rotation and admissibility of strokes (..., N, 2)."""
    m = get_model(model)
    th = periodic_samples(samples)
    poly = polygon if polygon is not None else diamond()
    T = np.broadcast_to(np.asarray(period, dtype=float), th.shape[:-2])
    D = net_displacement(m, th, params)
    W = torque_effort(m, th, T, params, method=torque_method)
    E = energy_cost(m, th, T, params)
    extent = np.ptp(th, axis=-2).max(axis=-1)
    degenerate = np.abs(D) <= DEGENERATE_RTOL * np.maximum(extent, 1e-300) ** 2
    absd = np.where(degenerate, 1.0, np.abs(D))
    delta = np.where(degenerate, np.inf, W / absd)
    e_per_d = np.where(degenerate, np.inf, E / absd)
    violation = poly.violation(th).max(axis=-1)
    return Efficiency(
        D=D, W=W, E=E, delta=delta, energy_per_distance=e_per_d,
        net_rotation=net_rotation(m, th, params), admissible=violation <= 1e-12,
        max_violation=violation, degenerate=degenerate, period=np.asarray(T),
    )

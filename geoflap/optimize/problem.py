"""The optimal-stroke problem: model, parameters, objective, cost and admissible polygon.

Objectives (``C`` the cost: torque effort ``W`` or energy ``E``; ``D`` the displacement per
stroke along the model's forward direction):

* ``paper``     ``C / |D|`` at period ``T`` (Ross's ``delta``; ill-posed here, see
  :mod:`geoflap.analysis.smallstroke`),
* ``speed``     effort per distance at mean speed ``U`` with ``T = D/U``: ``W = W_1 / T^3`` so
  ``W/D = U^3 W_1 / D^4`` (``E/D = U E_1 / D^2``), ``W_1, E_1`` at period 1; the optimal loop
  is independent of ``U``,
* ``distance``  least ``C`` at period ``T`` with ``D = D0``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from geoflap.admissible.region import Polygon, diamond
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import get_model

OBJECTIVES = ("paper", "speed", "distance")
COSTS = ("torque", "energy")


@dataclass(frozen=True)
class Problem:
    """An optimal-stroke problem: model, parameters, objective, cost and constraints."""

    model: str = "flapper4"
    params: LinkParams = PAPER
    objective: str = "speed"
    cost: str = "torque"
    period: float = 1.0
    speed: float = 1.0
    distance: float | None = None
    polygon: Polygon = field(default_factory=diamond)

    def __post_init__(self) -> None:
        get_model(self.model)
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        if self.cost not in COSTS:
            raise ValueError(f"cost must be one of {COSTS}, got {self.cost!r}")
        for name in ("period", "speed"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0:
                raise ValueError(f"{name} must be finite and > 0, got {v!r}")
        if self.objective == "distance":
            if self.distance is None or not np.isfinite(self.distance) or self.distance == 0:
                raise ValueError(
                    f"the distance objective needs a finite non-zero distance D0 "
                    f"(--distance), got {self.distance!r}"
                )

    @property
    def power(self) -> int:
        """``p`` of the ratio ``C / D^p`` (0 for the distance objective)."""
        if self.objective == "paper":
            return 1
        if self.objective == "speed":
            return 4 if self.cost == "torque" else 2
        return 0

    @property
    def cost_period(self) -> float:
        """The period at which ``C`` is computed (1 for ``speed``: ``C_1``)."""
        return 1.0 if self.objective == "speed" else self.period

    def prefactor(self) -> float:
        """``U^3`` (torque) or ``U`` (energy) for ``speed``; 1 otherwise."""
        if self.objective != "speed":
            return 1.0
        return self.speed**3 if self.cost == "torque" else self.speed

    def value(self, C: float, D: float) -> float:
        """The objective from the cost (at :attr:`cost_period`) and the displacement."""
        if self.objective == "distance":
            return C
        return self.prefactor() * C / abs(D) ** self.power

"""The continuous problem behind the discrete one: the stroke is the nodes' trigonometric
interpolant.

The SCP optimises the second-order variational transcription on ``N`` nodes
(:mod:`geoflap.optimize.transcription`). What it reports and what it guarantees refer to the
interpolant ``q(t)`` of the nodes (:mod:`geoflap.geometry.fourier`):

* values: ``W, E, D`` integrated on the interpolant sampled at ``u N`` points (``u =
  Options.upsample``, 16 by default). Products such as ``|tau|^2`` have twice the bandwidth
  of ``q`` and are not band-limited at all through ``M(q)``; the N-point average aliases
  them (1.5 % at N = 48), the trapezoidal rule at ``16 N`` points converges exponentially
  (measured: relative change below ``1e-10`` from ``u = 8`` to ``u = 16`` at the optima);
* the polygon holds for the interpolant at those ``u N`` points, not only at the nodes: the
  nodes' constraints ``G q_k <= h - m_k`` are tightened by margins ``m_k`` (N, m) raised by
  the interpolant's overshoot next to node ``k`` (:func:`tightened_margins`), and the SCP is
  re-run warm until no fine sample leaves the polygon. The constraints stay one node each,
  so the QP keeps its structure;
* ``D = D0`` holds for the interpolant's ``D``: the discrete target is rescaled by ``D0 /
  D_interpolant`` and the SCP re-run warm until they agree to ``Options.distance_rtol``.

:func:`next_nodes` and :class:`ResolutionStep` serve the accuracy-driven choice of ``N`` in
:func:`geoflap.optimize.scp.optimize_stroke` (``nodes="auto"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geoflap.admissible.region import Polygon
from geoflap.geometry import fourier


@dataclass(frozen=True)
class ResolutionStep:
    """One resolution of an accuracy-driven run: ``nodes`` N, the continuous ``value``, the
    relative ``change`` from the previous resolution (NaN for the first), SCP
    ``iterations``, ``status`` name and wall ``seconds``."""

    nodes: int
    value: float
    change: float
    iterations: int
    status: str
    seconds: float


def fine(q: np.ndarray, upsample: int) -> np.ndarray:
    """The interpolant of the nodes ``q`` (N, 2) at ``upsample N`` uniform times."""
    return fourier.resample(q, upsample * q.shape[0])


def interpolant_violation(polygon: Polygon, q: np.ndarray, upsample: int) -> np.ndarray:
    """``G q(t) - h`` (u N, m) at the fine times ``t_j`` (positive: outside), each local
    maximum replaced by the vertex of the parabola through it and its two neighbours: the
    arc's maximum to ``O(dt^4)`` (at the optima, sampling alone misses it by ``1e-7`` rad at
    ``u = 16``)."""
    G, h = polygon.inequalities()
    phi = fine(q, upsample) @ G.T - h
    before, after = np.roll(phi, 1, axis=0), np.roll(phi, -1, axis=0)
    curv = before - 2.0 * phi + after
    peak = (phi >= before) & (phi >= after) & (curv < 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = phi - (after - before) ** 2 / (8.0 * curv)
    return np.where(peak, np.maximum(vertex, phi), phi)


def tightened_margins(polygon: Polygon, q: np.ndarray, margin: np.ndarray,
                      upsample: int, slack: float = 1e-9) -> tuple[np.ndarray, float]:
    """Margins (N, m) for the nodes' constraints ``G q_k <= h - m_k`` after one round, and
    the interpolant's largest violation (rad) before it.

    Twice the interpolant's overshoot of edge ``e`` between nodes ``k`` and ``k + 1`` (its
    largest value outside, :func:`interpolant_violation`), plus ``slack`` (rad), is added to
    both nodes' margin for that edge. Pulling the two nodes in by ``v`` pulls the arc between
    them in by about ``v/2`` (the interpolant is linear in the nodes, and its neighbours stay
    on the edge): with the overshoot alone the violation halved per round (measured), with
    twice it, it vanishes in 2-4."""
    n = q.shape[0]
    over = interpolant_violation(polygon, q, upsample)  # (u N, m)
    worst = float(max(over.max(), 0.0))
    if worst <= 0.0:
        return margin, 0.0
    per_arc = over.reshape(n, upsample, -1).max(axis=1)  # arc k: from node k to k + 1
    bump = np.where(per_arc > 0.0, 2.0 * per_arc + slack, 0.0)
    new = margin + np.maximum(bump, np.roll(bump, 1, axis=0))
    return new, worst


def into(q: np.ndarray, G: np.ndarray, bound: np.ndarray, rounds: int = 50) -> np.ndarray:
    """Nodes ``q`` (N, 2) moved into ``{G x <= bound_k}`` (``bound`` (N, m), ``G`` unit rows)
    by alternating projections onto the violated edge lines (nodes inside are unchanged)."""
    q = np.array(q, dtype=float)
    for _ in range(rounds):
        over = q @ G.T - bound
        if float(over.max()) <= 0.0:
            break
        q -= np.maximum(over, 0.0) @ G
    return q


def next_nodes(n: int, factor: float) -> int:
    """The next resolution: ``factor n`` rounded up to an even count."""
    return 2 * math.ceil(factor * n / 2)

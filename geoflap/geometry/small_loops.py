"""The best infinitesimal stroke at a shape, in a shape space of any dimension ``n``.

A small elliptical stroke ``s(t) = s0 + eps (u cos wt + v sin wt)``, ``w = 2 pi / T``, moves the
body by ``log g = -pi eps^2 DA(u, v) + O(eps^3)`` with ``DA(u, v) = sum_ij u_i v_j DA_ij``
(:func:`geoflap.geometry.local_connection.curvature_components`), and costs to leading order

    E = integral sdot^T M sdot dt   = eps^2 w^2 T/2 (u^T M u + v^T M v)       (G = M)
    W = integral |tau|^2 dt         = eps^2 w^4 T/2 (|M u|^2 + |M v|^2)      (G = M^2)

(``tau = M sddot + O(eps^2)``). For one row ``r`` of the group the best plane maximises
``|u^T F v| / (1/2 (u^T G u + v^T G v))``, ``F = DA_r`` (an antisymmetric ``n x n`` matrix): with
``G = L L^T`` and ``K = L^-1 F L^-T`` (antisymmetric) the maximum is the largest singular value
``sigma`` of ``K``, the generalised eigenvalue problem ``F x = i sigma G x``; the plane is
spanned by ``u = L^-T p``, ``v = L^-T q`` for the singular pair ``K q = sigma p``. For ``n = 2``
it is ``|DA_12| / sqrt(det G)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geoflap.geometry.local_connection import curvature_components
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model


@dataclass(frozen=True)
class SmallLoop:
    """The best infinitesimal stroke at ``s0``: ``sigma`` (largest ``|u^T F v|`` over planes
    normalised by ``1/2 (u^T G u + v^T G v) = 1``), the plane ``(u, v)`` so normalised
    (counter-clockwise from ``u`` to ``v`` moves the body by ``-pi eps^2 sigma_sign sigma``
    along the row, ``sign`` below), and every singular value of ``K`` (pairs, descending)."""

    sigma: float
    u: np.ndarray
    v: np.ndarray
    sign: float
    spectrum: np.ndarray


def best_small_loop(model: str | Model, s0: np.ndarray, params: LinkParams = PAPER,
                    cost: str = "energy", row: str | None = None,
                    frame: str | None = None) -> SmallLoop:
    """The plane and rate of the best infinitesimal stroke at shape ``s0`` (``(n,)``) for the
    cost ``"energy"`` (``G = M``) or ``"torque"`` (``G = M^2``), along ``row`` of the frame
    (default: the model's forward frame and row)."""
    m = get_model(model)
    if frame is None and row is None:
        fr, r = m.forward_frame()
    else:
        fr = m.frame(frame)
        r = fr.group.row(row if row is not None else fr.rows[0])
    if cost not in ("energy", "torque"):
        raise ValueError(f"cost must be 'energy' or 'torque', got {cost!r}")
    s0 = np.asarray(s0, dtype=float)
    F = curvature_components(m, s0, params, fr)[..., r]
    M = reduce(m, s0, params, fr).M
    G = M if cost == "energy" else M @ M
    L = np.linalg.cholesky(G)
    Linv = np.linalg.inv(L)
    K = Linv @ F @ Linv.T
    U, S, Vt = np.linalg.svd(K)
    p, q = U[:, 0], Vt[0]  # K q = S[0] p
    u, v = Linv.T @ p, Linv.T @ q
    value = float(u @ F @ v)
    return SmallLoop(float(S[0]), u, v, float(np.sign(value)), S)

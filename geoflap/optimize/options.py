"""Every constant of the SCP (:func:`geoflap.optimize.scp.optimize_stroke`) in one place.

The defaults were chosen by measurement (iteration counts and times over the default scan's
16 starts and the benchmark's starts; see ``docs/optimizer.md``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Options:
    """Settings of :func:`geoflap.optimize.scp.optimize_stroke`.

    Stopping

    * ``max_iter``: QPs solved per SCP run (one resolution; the distance objective's growth
      stage counts against it).
    * ``tol``: converged when the model's predicted decrease of the merit (``log f`` for the
      ratios, ``C/C_k + sigma |D - D0|`` for ``distance``) is below ``tol`` ...
    * ``kkt_tol``: ... and the first-order residual (NNLS over the active normals, relative to
      the cost's gradient term) below ``kkt_tol``.
    * ``min_size``: the stroke counts as shrinking to a point (``DEGENERATE``) when its extent
      in both shape coordinates falls below this (rad).

    Globalisation (Levenberg-Marquardt on the merit, :mod:`geoflap.optimize.globalisation`)

    * ``max_step``: cap on any node's move per iteration (rad; the box rows of the QP).
    * ``damping_start``: initial ``lambda`` (relative to Marquardt's diagonal).
    * ``damping_max``: ``lambda`` beyond which the trust region counts as collapsed.
    * ``damping_decrease``: the smallest factor of Nielsen's update after a good step.
    * ``indefinite_raise``: factor on ``lambda`` when the damped Hessian is not positive
      definite on a face (4 measured best of 2, 4, 8: 1303, 1136, 1189 iterations over 16
      starts).
    * ``failure_raise``: factor on ``lambda`` after a QP failure or a step without model
      decrease; ``max_failures`` consecutive failures end the run (``SOLVER_FAILURE``).
    * ``accept``: a step is kept when the actual decrease is at least this fraction of the
      predicted one.

    QP (:mod:`geoflap.optimize.qp`)

    * ``face_rounds``: rounds of the node-face active-set iteration from the last active set
      before OSQP is asked for a face (200: then OSQP was never needed from the default
      ellipse at N = 48, 96, 192, and the runs took 0.85, 0.83, 0.64 of the time with 15);
      ``face_rounds_restart``: from OSQP's multipliers when the first did not settle.
    * ``osqp_eps``, ``osqp_max_iter``: OSQP's tolerance and iteration cap (it only has to find
      the active set; no Ruiz scaling: on these QPs it makes ADMM 2.5x slower).

    Distance objective (``D = D0``)

    * ``pull``: the fraction of the QP's reach in ``D`` the linearised row aims at (so the
      row is always attainable); halved after a rejected step, restored after a kept one.
    * ``row_step``: the reach is computed for node moves of at most this (rad): ``D`` moves
      towards ``D0`` gradually while the cost adapts (0.03 measured best of 0.01, 0.03, 0.05,
      0.1 on the starts whose growth stage settles short of ``D0``).
    * ``growth_power``: a start short of ``|D0|`` is first grown by the speed objective
      ``C/D^p``; when that settles short of ``|D0|``, ``p`` is doubled up to this (4: no
      doubling, measured best; the doubled powers grow ragged loops).
    * ``penalty``: the l1 penalty weight ``sigma`` of ``|D - D0|`` is kept above ``penalty``
      times the row's multiplier.
    * ``augment``: the weight ``gamma`` of ``gamma grad D grad D^T`` added to the Lagrangian
      Hessian, in units of ``max |diag Hess C| / max |grad D|^2`` (0: none; 1 and 10 took
      146 and 195 iterations against 126 from the scan's first start).
    * ``reached``: ``|D/D0 - 1|`` above which a stationary point is ``UNREACHED``.

    The continuous problem (:mod:`geoflap.optimize.resolution`)

    * ``continuous``: hold the polygon and ``D = D0`` for the trigonometric interpolant (not
      only at the nodes) by corrections of the node constraints, and report the
      interpolant's value; ``False`` is the bare discrete problem (benchmarks).
    * ``upsample``: the interpolant is checked at ``upsample`` points per node.
    * ``continuous_rounds``: correction rounds (each a warm-started SCP run).
    * ``distance_rtol``: ``|D/D0 - 1|`` of the interpolant's ``D`` the corrections aim at.
    * ``rtol``: with ``nodes="auto"``, ``N`` is refined until the continuous value changes by
      less than ``rtol`` (relative) ...
    * ``refine_factor``: ... multiplying ``N`` by this each time (rounded up to even), ...
    * ``max_nodes``: ... up to this many nodes (status ``UNRESOLVED`` beyond).
    """

    max_iter: int = 200
    tol: float = 1e-9
    kkt_tol: float = 1e-6
    min_size: float = 1e-3
    max_step: float = 1.0
    damping_start: float = 1e-2
    damping_max: float = 1e12
    damping_decrease: float = 1.0 / 3.0
    indefinite_raise: float = 4.0
    failure_raise: float = 4.0
    max_failures: int = 8
    accept: float = 0.1
    face_rounds: int = 200
    face_rounds_restart: int = 20
    osqp_eps: float = 1e-4
    osqp_max_iter: int = 1000
    pull: float = 0.5
    row_step: float = 0.03
    growth_power: int = 4
    penalty: float = 1.5
    augment: float = 0.0
    reached: float = 1e-6
    continuous: bool = True
    upsample: int = 16
    continuous_rounds: int = 8
    distance_rtol: float = 1e-9
    rtol: float = 1e-4
    refine_factor: float = 1.5
    max_nodes: int = 768

    def __post_init__(self) -> None:
        for name in ("max_iter", "max_failures", "face_rounds", "face_rounds_restart",
                     "osqp_max_iter", "upsample", "growth_power", "max_nodes"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 1:
                raise ValueError(f"Options.{name} must be an integer >= 1, got {v!r}")
        if self.continuous_rounds < 0:
            raise ValueError(f"Options.continuous_rounds must be >= 0, got "
                             f"{self.continuous_rounds!r}")
        for name in ("tol", "kkt_tol", "min_size", "max_step", "damping_start", "damping_max",
                     "osqp_eps", "reached", "distance_rtol", "rtol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0 < v < float("inf")):
                raise ValueError(f"Options.{name} must be a finite number > 0, got {v!r}")
        if not 0 < self.damping_decrease < 1:
            raise ValueError(f"Options.damping_decrease must lie in (0, 1), got "
                             f"{self.damping_decrease!r}")
        for name in ("indefinite_raise", "failure_raise", "refine_factor"):
            if not getattr(self, name) > 1:
                raise ValueError(f"Options.{name} must be > 1, got {getattr(self, name)!r}")
        if not 0 < self.accept < 1:
            raise ValueError(f"Options.accept must lie in (0, 1), got {self.accept!r}")
        if not 0 < self.pull <= 1:
            raise ValueError(f"Options.pull must lie in (0, 1], got {self.pull!r}")
        if not self.augment >= 0:
            raise ValueError(f"Options.augment must be >= 0, got {self.augment!r}")
        if not self.penalty > 1:
            raise ValueError(f"Options.penalty must be > 1, got {self.penalty!r}")

"""The fastest run of a closed stroke under a torque limit (and a power limit), and the fastest
loop: time-optimal path following as a convex program (Verscheure et al. 2009, own code).

Notation. A loop ``q(s)``, ``s in [0, 1)``, is the trigonometric interpolant of samples
``(N, 2)`` taken at ``s = k/N``; ``q' = dq/ds``, ``q'' = d2q/ds2``. A timing is a periodic
``b(s) = sdot^2 > 0``; then ``sddot = a(s) = b'(s)/2`` and, with the reduced dynamics of
:mod:`geoflap.dynamics.torque` (no potential),

    tau(s) = M q' a + (M q'' + Gamma(q', q')) b = c_a(s) a + c_b(s) b      (2,)
    T      = integral_0^1 ds / sqrt(b)
    P(s)   = tau . qdot = (m/2) b' sqrt(b) + (m'/2) b^(3/2),   m = q'^T M q'

(``P`` is ``dK/dt``, ``K = m b / 2`` the kinetic energy). In ``b`` the torque limit
``|tau_i| <= tau_max`` is linear and ``T`` is convex (``b^-1/2``), so the fastest timing is
a convex program. In ``x = sdot^3 = b^(3/2)`` (``b' = (2/3) x' x^-1/3``):

    tau = x^(-1/3) (c_a x'/3 + c_b x),  |c_a x'/3 + c_b x| <= tau_max x^(1/3)  (|affine| <= concave)
    P   = (m/3) x' + (m'/2) x                                                  (linear)
    T   = integral x^(-1/3) ds                                                 (convex)

so torque and power limits together are one exact convex program too (no sequence of
approximations). The timing is discretised spectrally: ``b`` (or ``x``) is a trigonometric
polynomial with ``harmonics`` harmonics, ``b'`` its exact derivative, the limits are imposed
at ``points`` uniform collocation points and ``T`` is the trapezoidal rule there. The optimum
of that program is an upper bound on the true ``T*`` (a restricted timing class) that
decreases towards it as ``harmonics`` grows; the true optimum is bang-bang in ``a`` and is
approached slowly (docs/time-optimal.md gives measured convergence). Between collocation
points the limits can be exceeded by the interpolation error of a smooth function (stated as
``excess`` by :func:`check_limits`).

Scaling. The discrete program is homogeneous: ``b -> lambda^2 b`` maps torques to
``lambda^2 tau`` and power to ``lambda^3 P``, ``T -> T/lambda``. Hence ``T*(tau_max) ~
tau_max^-1/2`` and ``U* = D/T* ~ tau_max^1/2`` exactly; with both limits
``U*(lambda^2 tau_max, lambda^3 P_max) = lambda U*(tau_max, P_max)``. A power limit alone
does not bound the speed of a periodic stroke: the constant-kinetic-energy timing
``b = c/m`` needs ``P = dK/dt = 0`` at every speed ``c`` (rejected with a clear error).
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

import numpy as np

from geoflap.admissible.polygon import Polygon, diamond
from geoflap.dynamics.efficiency import evaluate
from geoflap.dynamics.torque import inverse_dynamics, torques
from geoflap.geometry import continuous, fourier
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model
from geoflap.stroke import Stroke

#: A limit counts as active where the constraint is within this fraction of its bound.
ACTIVE_RTOL = 1e-4
#: Default collocation points and harmonics of the timing.
POINTS = 512
HARMONICS = 32


@dataclass(frozen=True)
class FastestTiming:
    """The fastest timing of one loop under the limits.

    ``T`` period, ``D`` net displacement per stroke (timing-independent), ``U = D/T``; on the
    collocation grid ``s (P,)``: times ``t (P,)`` (``t(0) = 0``), ``sdot (P,)``, torques
    ``tau (P, 2)`` and power ``power (P,)`` of the optimum (the program's own values),
    ``active_torque (P, 2)`` and ``active_power (P,)`` where a limit is active (within
    :data:`ACTIVE_RTOL`); ``stroke``: the loop resampled uniformly in time at period ``T``;
    ``T_uniform``: the shortest period of the loop's own timing (``sdot`` constant) under the
    same limits (by ``T^-2`` torque and ``T^-3`` power scaling), always ``>= T``.
    """

    T: float
    D: float
    U: float
    s: np.ndarray
    t: np.ndarray
    sdot: np.ndarray
    tau: np.ndarray
    power: np.ndarray
    active_torque: np.ndarray
    active_power: np.ndarray
    stroke: Stroke
    T_uniform: float
    tau_max: float | None
    power_max: float | None
    status: str

    def __post_init__(self) -> None:
        for name in ("T", "T_uniform"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and > 0, got {value!r}")
        if not math.isfinite(self.D):
            raise ValueError(f"D must be finite, got {self.D!r}")

    @property
    def active_fraction(self) -> dict[str, float]:
        """Fraction of the period (in time) each limit is active: ``tau1``, ``tau2``,
        ``power``, ``any``."""
        dt = np.diff(np.append(self.t, self.T))
        frac = {f"tau{i + 1}": float(dt[self.active_torque[:, i]].sum() / self.T)
                for i in range(2)}
        frac["power"] = float(dt[self.active_power].sum() / self.T)
        anything = self.active_torque.any(axis=1) | self.active_power
        frac["any"] = float(dt[anything].sum() / self.T)
        return frac

    def as_dict(self) -> dict[str, object]:
        """JSON-ready summary (no arrays but the active fractions)."""
        return {"T": self.T, "D": self.D, "U": self.U, "T_uniform": self.T_uniform,
                "tau_max": self.tau_max, "power_max": self.power_max, "status": self.status,
                "active_fraction": self.active_fraction}


def _limits(tau_max: float | None, power_max: float | None) -> tuple[float | None, float | None]:
    for name, value in (("tau_max", tau_max), ("power_max", power_max)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int | float)
                                  or not math.isfinite(value) or value <= 0):
            raise ValueError(f"{name} must be a finite number > 0 (or None), got {value!r}")
    if tau_max is None:
        if power_max is None:
            raise ValueError("give a torque limit tau_max (and optionally power_max)")
        raise ValueError(
            "a power limit alone does not bound the speed of a periodic stroke: the timing at "
            "constant kinetic energy needs zero power (tau . qdot = dK/dt = 0) at any speed; "
            "give a torque limit tau_max as well")
    return float(tau_max), None if power_max is None else float(power_max)


def _check_grid(points: int, harmonics: int, n: int) -> None:
    if isinstance(harmonics, bool) or not isinstance(harmonics, int) or harmonics < 0:
        raise ValueError(f"harmonics must be an integer >= 0, got {harmonics!r}")
    if isinstance(points, bool) or not isinstance(points, int) or points <= 2 * harmonics:
        raise ValueError(f"points must be an integer > 2 harmonics = {2 * harmonics}, "
                         f"got {points!r}")
    if points < n:
        raise ValueError(f"points must be >= the loop's N = {n} samples, got {points}")


def _basis(points: int, harmonics: int) -> tuple[np.ndarray, np.ndarray]:
    """``(B, B')`` (points, 2K+1): ``1, cos 2 pi k s, sin 2 pi k s`` and their s-derivatives."""
    s = np.arange(points) / points
    k = np.arange(1, harmonics + 1)
    ph = 2 * np.pi * np.outer(s, k)
    B = np.hstack([np.ones((points, 1)), np.cos(ph), np.sin(ph)])
    w = 2 * np.pi * k
    dB = np.hstack([np.zeros((points, 1)), -w * np.sin(ph), w * np.cos(ph)])
    return B, dB


@dataclass(frozen=True)
class TorqueCoefficients:
    """``tau = c_a a + c_b b`` and ``P = (m/2) b' sqrt(b) + (m'/2) b^3/2`` at the grid."""

    ca: np.ndarray  # (P, 2): M q'
    cb: np.ndarray  # (P, 2): M q'' + Gamma(q', q')
    m: np.ndarray  # (P,): q'^T M q'
    dm: np.ndarray  # (P,): m' = 2 q'^T c_b


def loop_coefficients(model: str | Model, samples: np.ndarray, points: int,
                      params: LinkParams = PAPER) -> TorqueCoefficients:
    """The coefficients of the torques in ``(a, b)`` at ``points`` uniform ``s``."""
    q, dq, ddq = continuous.upsample_with_derivatives(np.asarray(samples, float), points)
    r = reduce(model, q, params, order=1)
    ca = inverse_dynamics(r, np.zeros_like(dq), dq)  # M q'
    cb = inverse_dynamics(r, dq, ddq)  # M q'' + Gamma(q', q')
    m, dm = np.einsum("pi,pi->p", dq, ca), 2 * np.einsum("pi,pi->p", dq, cb)
    return TorqueCoefficients(ca, cb, m, dm)


class _Program:
    """The timing program on a fixed grid, built once with CVXPY parameters (DPP), so new
    loops only update numbers. Normalised: ``tau_max = 1`` (power limit ``p_n``)."""

    def __init__(self, points: int, harmonics: int, power: bool) -> None:
        import cvxpy as cp

        self.points, self.harmonics, self.power = points, harmonics, power
        B, dB = _basis(points, harmonics)
        self.B, self.dB = B, dB
        z = cp.Variable(2 * harmonics + 1)
        self.z = z
        self.ca = [cp.Parameter(points) for _ in range(2)]
        self.cb = [cp.Parameter(points) for _ in range(2)]
        y, dy = B @ z, dB @ z
        cons = []
        if not power:  # y = b: linear torque rows, T = mean b^-1/2
            for i in range(2):
                tau = cp.multiply(self.ca[i] / 2, dy) + cp.multiply(self.cb[i], y)
                cons += [tau <= 1, tau >= -1]
            cons.append(y >= 0)
            objective = cp.sum(cp.power(y, -0.5)) / points
        else:  # y = x = sdot^3
            root = cp.power(y, 1.0 / 3.0)
            for i in range(2):
                lin = cp.multiply(self.ca[i] / 3, dy) + cp.multiply(self.cb[i], y)
                cons += [lin <= root, -lin <= root]
            self.m = cp.Parameter(points)
            self.half_dm = cp.Parameter(points)
            self.p_n = cp.Parameter(nonneg=True)
            pw = cp.multiply(self.m / 3, dy) + cp.multiply(self.half_dm, y)
            cons += [pw <= self.p_n, -pw <= self.p_n]
            objective = cp.sum(cp.power(y, -1.0 / 3.0)) / points
        self.problem = cp.Problem(cp.Minimize(objective), cons)

    def solve(self, c: TorqueCoefficients, p_n: float | None) -> tuple[str, np.ndarray | None]:
        import cvxpy as cp

        for i in range(2):
            self.ca[i].value = c.ca[:, i]
            self.cb[i].value = c.cb[:, i]
        if self.power:
            self.m.value, self.half_dm.value, self.p_n.value = c.m, c.dm / 2, p_n
        try:
            with warnings.catch_warnings():  # "inaccurate" is reported in the status instead
                warnings.filterwarnings("ignore", "Solution may be inaccurate")
                self.problem.solve(solver=cp.CLARABEL, tol_gap_abs=1e-9, tol_gap_rel=1e-9,
                                   tol_feas=1e-9, max_iter=400)
        except cp.error.SolverError as err:
            return f"solver failed: {err}", None
        status = self.problem.status
        if status not in ("optimal", "optimal_inaccurate") or self.z.value is None:
            return status, None
        return status, np.asarray(self.z.value, float)


@functools.lru_cache(maxsize=8)
def _program(points: int, harmonics: int, power: bool) -> _Program:
    # compiled programs are reused: compiling costs ~0.1-1 s, a re-solve only the solver
    return _Program(points, harmonics, power)


def _normalised_period(model, samples, points, harmonics, params, p_n):
    """Solve the normalised program: ``(status, T_n, y on the grid, coefficients)``."""
    c = loop_coefficients(model, samples, points, params)
    prog = _program(points, harmonics, p_n is not None)
    # conditioning: solve for beta = b_n / sigma, sigma = 1 / max |c_b|, so the loop's own
    # timing is beta = 1 and the solver sees numbers of order one whatever the loop's scale
    sigma = 1.0 / float(np.abs(c.cb).max())
    scaled = TorqueCoefficients(c.ca * sigma, c.cb * sigma, c.m, c.dm)
    status, z = prog.solve(scaled, None if p_n is None else p_n / sigma**1.5)
    if z is None:
        return status, math.inf, None, c
    z = z * (sigma if p_n is None else sigma**1.5)
    y = prog.B @ z
    if np.any(y <= 0):
        return "timing not positive at a collocation point", math.inf, None, c
    T = float(np.mean(y ** (-0.5 if p_n is None else -1.0 / 3.0)))
    return status, T, z, c


def _uniform_period(c: TorqueCoefficients, tau_max: float, power_max: float | None) -> float:
    """Shortest period of the loop's own (constant ``sdot``) timing: ``b = 1/T^2``,
    ``tau = c_b / T^2``, ``P = (m'/2) / T^3``."""
    T = math.sqrt(float(np.abs(c.cb).max()) / tau_max)
    if power_max is not None:
        T = max(T, (float(np.abs(c.dm).max()) / 2 / power_max) ** (1.0 / 3.0))
    return T


def _times(sdot_inv_fine: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``t(s) = integral_0^s ds'/sdot`` from ``1/sdot`` at uniform fine points (spectral;
    the modes below rounding level, ``1e-16`` of the mean, are dropped)."""
    p = sdot_inv_fine.size
    G = np.fft.rfft(sdot_inv_fine) / p
    G = G[: p // 2]  # the Nyquist mode has no periodic antiderivative of a real cosine
    big = np.flatnonzero(np.abs(G) > 1e-16 * abs(G[0]))
    G = G[: big.max() + 1]
    k = np.arange(1, G.size)
    w = 2j * np.pi * k
    ph = np.exp(np.outer(s, w))
    return G[0].real * s + 2 * np.real((ph - 1) @ (G[1:] / w))


def fastest_timing(
    model: str | Model,
    loop: Stroke | np.ndarray,
    tau_max: float | None,
    params: LinkParams = PAPER,
    power_max: float | None = None,
    points: int = POINTS,
    harmonics: int = HARMONICS,
    n_out: int = 512,
) -> FastestTiming:
    """Minimum period of a closed loop under ``|tau_i(t)| <= tau_max`` (and ``|tau . qdot| <=
    power_max``) over all periodic timings (module docstring for the program).

    ``loop``: a :class:`~geoflap.stroke.Stroke` or samples ``(N, 2)`` (its interpolant; its
    own timing is ignored, only the loop and its orientation count). ``points``, ``harmonics``:
    collocation points and harmonics of ``b`` (or ``sdot^3``). ``n_out``: samples of the
    returned stroke (uniform in time). Raises ``RuntimeError`` naming the solver status when
    the program is not solved.
    """
    m = get_model(model)
    tau_max, power_max = _limits(tau_max, power_max)
    samples = loop.samples if isinstance(loop, Stroke) else Stroke(loop).samples
    _check_grid(points, harmonics, samples.shape[0])
    lam = math.sqrt(tau_max)  # b = lam^2 b_n: torques lam^2, power lam^3, T / lam
    p_n = None if power_max is None else power_max / lam**3
    status, T_n, z, c = _normalised_period(m, samples, points, harmonics, params, p_n)
    if z is None:
        raise RuntimeError(f"the fastest-timing program was not solved: {status}")
    prog = _program(points, harmonics, power_max is not None)
    y, dy = prog.B @ z, prog.dB @ z
    if power_max is None:
        b_n, db_n = y, dy
    else:
        b_n = y ** (2.0 / 3.0)
        db_n = (2.0 / 3.0) * dy * y ** (-1.0 / 3.0)
    b, db = lam**2 * b_n, lam**2 * db_n
    tau = c.ca * (db / 2)[:, None] + c.cb * b[:, None]
    power = (c.m / 2) * db * np.sqrt(b) + (c.dm / 2) * b**1.5
    s = np.arange(points) / points
    # times: 1/sdot on a fine grid of the timing polynomial (a smooth positive function)
    fine = max(8 * points, 4096)
    Bf, _ = _basis(fine, harmonics)
    yf = Bf @ z
    if np.any(yf <= 0):
        raise RuntimeError("the optimal timing is not positive between collocation points; "
                           "increase points")
    inv_sdot = (lam**2 * (yf if power_max is None else yf ** (2.0 / 3.0))) ** -0.5
    T = float(np.mean(inv_sdot))
    t = _times(inv_sdot, s)
    # the stroke uniform in time: s_k with t(s_k) = k T / n_out (interp, then Newton)
    tk = np.arange(n_out) * (T / n_out)
    sf = np.arange(fine + 1) / fine
    tf = _times(inv_sdot, sf)
    sk = np.interp(tk, tf, sf)
    for _ in range(3):
        inv_k = (lam**2 * np.maximum(_eval(z, sk, harmonics), 1e-300)
                 ** (1.0 if power_max is None else 2.0 / 3.0)) ** -0.5
        sk = sk - (_times(inv_sdot, sk) - tk) / inv_k
    stroke = Stroke(np.asarray(fourier.interpolate(samples, sk)), T)
    D = float(evaluate(m, samples, 1.0, params, polygon=_anywhere(), rotation=False).D)
    tol = ACTIVE_RTOL
    active_t = np.abs(tau) >= (1 - tol) * tau_max
    active_p = (np.zeros(points, bool) if power_max is None
                else np.abs(power) >= (1 - tol) * power_max)
    return FastestTiming(T=T, D=D, U=D / T, s=s, t=t, sdot=np.sqrt(b), tau=tau, power=power,
                         active_torque=active_t, active_power=active_p, stroke=stroke,
                         T_uniform=_uniform_period(c, tau_max, power_max), tau_max=tau_max,
                         power_max=power_max, status=status)


def _eval(z: np.ndarray, s: np.ndarray, harmonics: int) -> np.ndarray:
    k = np.arange(1, harmonics + 1)
    ph = 2 * np.pi * np.outer(s, k)
    return z[0] + np.cos(ph) @ z[1:harmonics + 1] + np.sin(ph) @ z[harmonics + 1:]


def _anywhere() -> Polygon:
    # D does not depend on admissibility; a large box keeps evaluate from judging the loop
    from geoflap.admissible.polygon import box

    return box((-1e6, -1e6), (1e6, 1e6))


@dataclass(frozen=True)
class LimitCheck:
    """Torques and power of a stroke's interpolant at ``points`` uniform times:
    ``max_tau`` (2,), ``max_power``, and ``excess``: the largest relative excess over the
    limits (``max |tau_i| / tau_max - 1``, likewise for power; negative when inside)."""

    max_tau: np.ndarray
    max_power: float
    excess: float


def check_limits(model: str | Model, stroke: Stroke, tau_max: float | None,
                 power_max: float | None = None, params: LinkParams = PAPER,
                 points: int | None = None) -> LimitCheck:
    """Evaluate the torques of ``stroke`` (its interpolant, at its period) with
    :func:`geoflap.dynamics.torque.torques` at ``points`` (default ``8 N``) uniform times."""
    p = 8 * stroke.n if points is None else int(points)
    fine = continuous.upsample(stroke.samples, p)
    tau = torques(model, fine, stroke.period, params)
    vel, _ = continuous.derivatives(fine, stroke.period)
    pw = np.abs(np.einsum("pi,pi->p", tau, vel))
    max_tau = np.abs(tau).max(axis=0)
    excess = -math.inf
    if tau_max is not None:
        excess = max(excess, float(max_tau.max()) / tau_max - 1)
    if power_max is not None:
        excess = max(excess, float(pw.max()) / power_max - 1)
    return LimitCheck(max_tau, float(pw.max()), excess)


@dataclass(frozen=True)
class MaxSpeed:
    """The fastest loop found: ``timing`` (its :class:`FastestTiming`: ``T, D, U``, stroke),
    the loop's Fourier coefficients ``mean (2,)``, ``cos (K, 2)``, ``sin (K, 2)``, the
    ``U`` of every start (``starts_U``), the optimiser's ``status`` and ``evaluations``."""

    timing: FastestTiming
    mean: np.ndarray
    cos: np.ndarray
    sin: np.ndarray
    starts_U: np.ndarray
    status: str
    evaluations: int

    @property
    def U(self) -> float:
        return self.timing.U


def max_speed(
    model: str | Model,
    tau_max: float,
    params: LinkParams = PAPER,
    power_max: float | None = None,
    region: Polygon | None = None,
    loop_harmonics: int = 1,
    starts: int = 2,
    seed: int = 0,
    n: int = 32,
    points: int = 64,
    harmonics: int = 8,
    maxiter: int = 30,
) -> MaxSpeed:
    """Maximise the mean speed ``U = D/T*`` over loops of ``loop_harmonics`` harmonics inside
    ``region`` (default the paper's diamond), each timed by :func:`fastest_timing`.

    SLSQP with forward-difference gradients of ``U`` (steps of 1e-4 rad) from ``starts``
    ellipses; the region is imposed at ``16 n`` points of each loop (linear in the
    coefficients), tightened by the curve's excursion bound between them. The search runs on
    a coarse timing grid (``points``, ``harmonics``); the best loop is then re-timed on the
    default grid. By the scaling law the best loop does not depend on ``tau_max``: the search
    runs at ``tau_max = 1`` (``power_max`` as ``power_max / tau_max^3/2``) and ``U`` is
    rescaled by ``tau_max^1/2``.
    """
    from scipy.optimize import minimize

    m = get_model(model)
    tau_max, power_max = _limits(tau_max, power_max)
    poly = region if region is not None else diamond()
    K = loop_harmonics
    if isinstance(K, bool) or not isinstance(K, int) or K < 1 or n <= 2 * K:
        raise ValueError(f"loop_harmonics must be an integer >= 1 with n > 2 loop_harmonics, "
                         f"got {loop_harmonics!r} (n={n})")
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 1:
        raise ValueError(f"starts must be an integer >= 1, got {starts!r}")
    p_n = None if power_max is None else power_max / tau_max**1.5
    k = np.arange(n)
    ph = 2 * np.pi * np.outer(k, np.arange(1, K + 1)) / n
    # samples = S @ v, v = [mean (2), cos (K, 2), sin (K, 2)] flattened row-major
    S = np.zeros((n, 2, 2 + 4 * K))
    for d in range(2):
        S[:, d, d] = 1.0
        S[:, d, 2 + 2 * np.arange(K) + d] = np.cos(ph)
        S[:, d, 2 + 2 * K + 2 * np.arange(K) + d] = np.sin(ph)
    L = continuous.interpolation_matrix(n, 16 * n)  # (16n, n)
    G, h = poly.inequalities()
    rows = np.einsum("pk,ed,kdv->pev", L, G, S).reshape(-1, S.shape[-1])
    rhs = np.broadcast_to(h, (L.shape[0], h.size)).reshape(-1)
    count = [0]

    def speed(v: np.ndarray) -> float:
        count[0] += 1
        samples = S @ v
        status, T, z, _ = _normalised_period(m, samples, points, harmonics, params, p_n)
        if z is None:
            return 0.0
        D = float(evaluate(m, samples, 1.0, params, polygon=_anywhere(), rotation=False,
                           rtol=1e-12).D)
        return D / T

    def grad(v: np.ndarray, step: float = 1e-4) -> np.ndarray:
        # forward differences: the inner optimum is accurate to ~1e-9 relative, so steps of
        # 1e-4 rad give U' to ~1e-4 relative at half the cost of central ones
        f0 = speed(v)
        g = np.empty_like(v)
        for i in range(v.size):
            e = np.zeros_like(v)
            e[i] = step
            g[i] = (speed(v + e) - f0) / step
        return g

    def inside(v: np.ndarray) -> np.ndarray:
        # the rows at 16 n points, tightened by the bound on the curve's excursion between
        # them (Polygon.curve_margin), so a feasible loop is admissible everywhere
        return rhs - rows @ v - poly.curve_margin(S @ v, L.shape[0])

    rng = np.random.default_rng(seed)
    best, results = None, []
    for _ in range(starts):
        v0 = np.zeros(S.shape[-1])
        r = 0.6 + 0.3 * rng.random()
        ang = rng.uniform(0, np.pi)
        u1, u2 = np.array([np.cos(ang), np.sin(ang)]), np.array([-np.sin(ang), np.cos(ang)])
        v0[2:4] = r * u1
        v0[2 + 2 * K:4 + 2 * K] = r * 0.7 * u2
        if speed(v0) < 0:
            v0[2 + 2 * K:] *= -1  # the orientation that swims forward
        res = minimize(lambda v: -speed(v), v0, jac=lambda v: -grad(v), method="SLSQP",
                       constraints=[{"type": "ineq", "fun": inside, "jac": lambda v: -rows}],
                       options={"maxiter": maxiter, "ftol": 1e-9})
        results.append(-float(res.fun))
        if best is None or -res.fun > -best.fun:
            best = res
    v = best.x
    loop = S @ v
    timing = fastest_timing(m, loop, tau_max, params, power_max)
    return MaxSpeed(timing=timing, mean=v[:2].copy(), cos=v[2:2 + 2 * K].reshape(K, 2),
                    sin=v[2 + 2 * K:].reshape(K, 2),
                    starts_U=np.array(results) * math.sqrt(tau_max),
                    status=str(best.message), evaluations=count[0])

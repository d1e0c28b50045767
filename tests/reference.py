"""Independent plain-NumPy reference for the planar chain of ellipses in a perfect fluid.

Written from the physics conventions (``docs/physics.md``) only: it uses none of geoflap's
generated code, none of its derivations (``geoflap.model.derive``) and not
``geoflap.geometry.reduction``; it imports nothing from geoflap at all.
The tests in ``test_reference.py`` compare geoflap against it.

Model
-----
``N`` rigid ellipses (identical, or each with its own ``a_i, b_i, c_i, rho_s,i``), semi-axes
``a`` (along the link) and ``b``; link ``i`` has orientation ``phi_i`` and centre ``p_i`` in the
lab. Every link axis points along the chain (from link ``i`` towards ``i+1``); the joint
between links ``i`` and ``i+1`` is at ``p_i + l_i e(phi_i) = p_{i+1} - l_{i+1} e(phi_{i+1})``
with ``l_i = a_i + c_i`` and ``e(phi) = (cos phi, sin phi)``; the joint angle is ``q_i =
phi_{i+1} - phi_i``. Each link carries the body-frame inertia ``diag(J_i, m1_i, m2_i)`` on its
body velocity ``(Omega, v_long, v_trans)``, no inter-link fluid coupling, so the kinetic
energy is

    L = 1/2 sum_i (J_i phidot_i^2 + m1_i (e_i . pdot_i)^2 + m2_i (n_i . pdot_i)^2),  n_i = J e_i.

Configuration: the FULL set ``Q = (x, y, beta, q_1 .. q_{N-1})``, where ``(x, y, beta)`` is the
lab pose (centre, orientation) of a chosen ``base`` link. No symmetry is used anywhere: the
group velocities are eliminated in the lab frame from the momentum ``p_g = dL/d(gdot)`` (lab
components: linear momentum and angular momentum about the base centre).

Numerics
--------
* ``link_jacobians``: analytic derivatives of every link's ``(phi_i, p_i)`` with respect to
  ``Q`` (a revolute joint rotates everything beyond it, seen from the base, about the joint;
  ``beta`` rotates the whole chain about the base centre). The test suite checks them against
  complex-step derivatives of :func:`link_states`.
* ``L = 1/2 Qdot^T M(Q) Qdot`` with ``M = sum_i B_i^T diag(J, m1, m2) B_i``, ``B_i`` the map
  from ``Qdot`` to link ``i``'s body velocity.
* Every function is written with plain arithmetic, ``cos``/``sin`` and ``np.linalg.solve``, so
  it accepts complex input: shape derivatives (of the connection, the metric, ``L``) are taken
  by the complex step ``f'(x) = Im f(x + i h) / h`` (exact to rounding, no cancellation).
  :func:`central_difference` is also provided.
* Net motion: ``scipy.integrate.solve_ivp`` on ``gdot = -M_gg^-1 M_gs qdot`` (zero momentum).
* Torques: the paper's eq. (8), ``tau = d/dt dL/dQdot - dL/dQ`` on the full Lagrangian along the
  zero-momentum trajectory, ``dL/dQ`` by complex step, ``d/dt`` spectrally (periodic strokes).

Conventions of the reported connection (docs/physics.md): for a body frame with lab pose ``h``,
``xi = h^-1 hdot = -A(theta) thetadot``, ``xi`` ordered ``(x, y, beta)`` in that body frame.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

ROWS = ("x", "y", "beta")


# --------------------------------------------------------------------------- one ellipse
def ellipse_inertia(
    a: float, b: float, rho_s: float, rho_f: float
) -> tuple[float, float, float]:
    """``(J, m1, m2)`` of one ellipse: solid inertia plus Newman's potential-flow added inertia.

    Solid ``m = rho_s pi a b``, ``I = m (a^2 + b^2)/4``; added ``I_f = rho_f pi (a^2-b^2)^2/8``,
    ``m1_f = rho_f pi b^2`` (along the major axis), ``m2_f = rho_f pi a^2`` (across it).
    """
    m = rho_s * np.pi * a * b
    inertia = m * (a * a + b * b) / 4.0
    i_f = rho_f * np.pi * (a * a - b * b) ** 2 / 8.0
    return (inertia + i_f, m + rho_f * np.pi * b * b, m + rho_f * np.pi * a * a)


# --------------------------------------------------------------------------- kinematics
def _unit(angle):
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def _perp(v):
    """``Jrot v`` with ``Jrot = [[0, -1], [1, 0]]`` (rotation by +90 degrees)."""
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _offsets(l, n: int) -> np.ndarray:
    """Joint-to-centre distances ``l_i`` of the ``n`` links (a scalar: all equal)."""
    arr = np.broadcast_to(np.asarray(l, dtype=float), (n,))
    return arr


def link_states(g, joint_angles, base: int = 0, l=1.0):
    """Lab orientation ``phi (..., N)`` and centre ``p (..., N, 2)`` of every link.

    ``g = (x, y, beta)`` is the lab pose (centre, orientation) of link ``base`` (0-based);
    ``joint_angles (..., N-1)`` with ``q_i = phi_{i+1} - phi_i``; ``l``: the joint offset of
    every link (a scalar or one per link). Broadcasts over leading axes and accepts complex
    input.
    """
    g = np.asarray(g)
    q = np.asarray(joint_angles)
    n = q.shape[-1] + 1
    l = _offsets(l, n)
    if not 0 <= base < n:
        raise ValueError(f"base must be in 0..{n - 1}, got {base}")
    phi: list = [None] * n
    p: list = [None] * n
    phi[base] = g[..., 2]
    p[base] = g[..., :2]
    for i in range(base + 1, n):
        phi[i] = phi[i - 1] + q[..., i - 1]
        p[i] = p[i - 1] + l[i - 1] * _unit(phi[i - 1]) + l[i] * _unit(phi[i])
    for i in range(base - 1, -1, -1):
        phi[i] = phi[i + 1] - q[..., i]
        p[i] = p[i + 1] - l[i + 1] * _unit(phi[i + 1]) - l[i] * _unit(phi[i])
    lead = np.broadcast_shapes(g.shape[:-1], q.shape[:-1])
    phi = np.stack([np.broadcast_to(f, lead) for f in phi], axis=-1)
    p = np.stack([np.broadcast_to(c, lead + (2,)) for c in p], axis=-2)
    return phi, p


def joint_position(phi, p, joint: int, l=1.0):
    """Lab position of the joint between links ``joint`` and ``joint + 1`` (0-based)."""
    return p[..., joint, :] + _offsets(l, phi.shape[-1])[joint] * _unit(phi[..., joint])


def link_jacobians(Q, base: int = 0, l=1.0):
    """``phi (N,)``, ``p (N, 2)``, ``dphi (N, n_Q)``, ``dp (N, 2, n_Q)`` at one configuration
    ``Q = (x, y, beta, q_1..q_{N-1})`` (analytic; complex input allowed)."""
    Q = np.asarray(Q)
    nq = Q.shape[0]
    n = nq - 2
    phi, p = link_states(Q[:3], Q[3:], base, l)
    dtype = np.result_type(Q.dtype, float)
    dphi = np.zeros((n, nq), dtype=dtype)
    dp = np.zeros((n, 2, nq), dtype=dtype)
    dp[:, 0, 0] = 1.0
    dp[:, 1, 1] = 1.0
    dphi[:, 2] = 1.0
    dp[:, :, 2] = _perp(p - p[base])
    for k in range(n - 1):
        joint = joint_position(phi, p, k, l)
        # seen from the base, joint k moves links k+1.. (q_k up: they turn ccw about it) or
        # links ..k (q_k up: they turn cw about it, since phi_k = phi_{k+1} - q_k)
        moved, sign = (range(k + 1, n), 1.0) if k >= base else (range(k + 1), -1.0)
        for i in moved:
            dphi[i, 3 + k] = sign
            dp[i, :, 3 + k] = sign * _perp(p[i] - joint)
    return phi, p, dphi, dp


def body_velocity_maps(Q, base: int = 0, l=1.0):
    """``B (N, 3, n_Q)``: link ``i``'s body velocity ``(Omega, v_long, v_trans) = B_i Qdot``."""
    phi, _, dphi, dp = link_jacobians(Q, base, l)
    c, s = np.cos(phi)[:, None], np.sin(phi)[:, None]
    v_long = c * dp[:, 0, :] + s * dp[:, 1, :]
    v_trans = -s * dp[:, 0, :] + c * dp[:, 1, :]
    return np.stack([dphi, v_long, v_trans], axis=1)


# --------------------------------------------------------------------------- chain dynamics
@dataclass(frozen=True)
class Chain:
    """``n_links`` links ``diag(J, m1, m2)``, joint offsets ``l`` (scalars: identical links, or
    tuples with one entry per link); ``base`` link carries the group variables ``g = (x, y,
    beta)``."""

    n_links: int
    J: float | tuple
    m1: float | tuple
    m2: float | tuple
    l: float | tuple  # noqa: E741 - the paper's symbol
    base: int = 0

    @classmethod
    def ellipses(cls, n_links: int, a=1.0, b_over_a=0.1, c=0.0, rho_s=1.0, rho_f=1.0,
                 base: int = 0) -> Chain:
        J, m1, m2 = ellipse_inertia(a, a * b_over_a, rho_s, rho_f)
        return cls(n_links, J, m1, m2, a + c, base)

    @classmethod
    def uneven(cls, links, rho_f=1.0, base: int = 0) -> Chain:
        """Links given as ``(a, b, c, rho_s)`` each, in chain order."""
        inertia = [ellipse_inertia(a, b, rho_s, rho_f) for a, b, _, rho_s in links]
        J, m1, m2 = (tuple(float(x[k]) for x in inertia) for k in range(3))
        return cls(len(links), J, m1, m2, tuple(float(a + c) for a, _, c, _ in links), base)

    def _diag(self) -> np.ndarray:
        """``(N, 3)``: ``(J, m1, m2)`` of every link."""
        n = self.n_links
        return np.stack([np.broadcast_to(np.asarray(x, dtype=float), (n,))
                         for x in (self.J, self.m1, self.m2)], axis=-1)

    @property
    def n_q(self) -> int:
        """Number of full configuration variables ``3 + (N - 1)``."""
        return self.n_links + 2

    def states(self, Q):
        """``(phi, p)`` of every link at configuration ``Q``."""
        Q = np.asarray(Q)
        return link_states(Q[..., :3], Q[..., 3:], self.base, self.l)

    def mass_matrix(self, Q):
        """``M(Q)`` with ``L = 1/2 Qdot^T M Qdot`` (n_Q, n_Q)."""
        B = body_velocity_maps(Q, self.base, self.l)
        return np.einsum("iak,ia,ial->kl", B, self._diag(), B)

    def lagrangian(self, Q, Qdot):
        """Kinetic energy ``1/2 sum_i (J Omega_i^2 + m1 v_long_i^2 + m2 v_trans_i^2)``."""
        B = body_velocity_maps(Q, self.base, self.l)
        v = B @ np.asarray(Qdot)  # (N, 3) link body velocities
        return 0.5 * (self._diag() * v**2).sum()

    def momentum(self, Q, Qdot):
        """``dL/dQdot = M(Q) Qdot``; the first three entries are ``p_g`` (lab frame)."""
        return self.mass_matrix(Q) @ np.asarray(Qdot)

    def group_velocity(self, g, q, qdot):
        """Lab ``gdot`` keeping ``p_g = 0``: ``gdot = -M_gg^-1 M_gs qdot``."""
        M = self.mass_matrix(np.concatenate([np.asarray(g), np.asarray(q)]))
        return -np.linalg.solve(M[:3, :3], M[:3, 3:] @ np.asarray(qdot))


# --------------------------------------------------------------------------- body frames
@dataclass(frozen=True)
class FrameSpec:
    """A body frame: the centre/axis of link ``index`` (``kind='link'``) or the joint between
    links ``index`` and ``index+1`` with x axis bisecting the two link axes (``kind='joint'``);
    ``rows`` are the connection rows reported."""

    kind: str
    index: int
    rows: tuple[str, ...] = ROWS


def frame_pose(chain: Chain, Q, frame: FrameSpec):
    """Lab pose ``(X, Y, Psi)`` of a body frame and its Jacobian ``(3, n_Q)`` w.r.t. ``Q``."""
    phi, p, dphi, dp = link_jacobians(Q, chain.base, chain.l)
    i = frame.index
    if frame.kind == "link":
        pos, dpos, psi, dpsi = p[i], dp[i], phi[i], dphi[i]
    elif frame.kind == "joint":
        pos = joint_position(phi, p, i, chain.l)
        li = _offsets(chain.l, chain.n_links)[i]
        dpos = dp[i] + li * _perp(_unit(phi[i]))[:, None] * dphi[i][None, :]
        psi = 0.5 * (phi[i] + phi[i + 1])
        dpsi = 0.5 * (dphi[i] + dphi[i + 1])
    else:
        raise ValueError(f"unknown frame kind {frame.kind!r}")
    return np.array([pos[0], pos[1], psi]), np.vstack([dpos, dpsi[None, :]])


def body_twist_map(chain: Chain, Q, frame: FrameSpec):
    """``(3, n_Q)`` map from ``Qdot`` to the frame's body velocity ``h^-1 hdot`` (x, y, beta)."""
    pose, jac = frame_pose(chain, Q, frame)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    rot_t = np.array([[c, s], [-s, c]])
    return np.vstack([rot_t @ jac[:2], jac[2:]])


@dataclass(frozen=True)
class RefModel:
    """A chain with an affine shape map ``q = S theta + q0`` and named body frames and points."""

    chain: Chain
    S: np.ndarray
    frames: dict[str, FrameSpec] = field(default_factory=dict)
    points: dict[str, FrameSpec] = field(default_factory=dict)
    #: joint angles at theta = 0 (q = S theta + q0)
    q0: np.ndarray | None = None

    def joint_angles(self, theta):
        q = np.asarray(theta) @ self.S.T
        return q if self.q0 is None else q + self.q0

    def config(self, theta, g=(0.0, 0.0, 0.0)):
        theta = np.asarray(theta)
        g = np.asarray(g, dtype=np.result_type(theta.dtype, float))
        return np.concatenate([g, self.joint_angles(theta)])

    def zero_momentum_velocity(self, theta, g=(0.0, 0.0, 0.0)):
        """``V (n_Q, n)``: ``Qdot = V thetadot`` on the zero-momentum set (lab frame)."""
        Q = self.config(theta, g)
        M = self.chain.mass_matrix(Q)
        G = -np.linalg.solve(M[:3, :3], M[:3, 3:] @ self.S)
        return np.vstack([G, self.S.astype(G.dtype)])

    def connection(self, theta, frame: str, g=(0.0, 0.0, 0.0)):
        """``A (k, n)`` in the named frame, ``xi = -A thetadot``; any lab pose ``g`` of the base
        link (the result must not depend on it)."""
        fr = self.frames[frame]
        Q = self.config(theta, g)
        xi = body_twist_map(self.chain, Q, fr) @ self.zero_momentum_velocity(theta, g)
        return -xi[[ROWS.index(r) for r in fr.rows]]

    def reduced_metric(self, theta, g=(0.0, 0.0, 0.0)):
        """``M_red (n, n)``: ``1/2 thetadot^T M_red thetadot`` is ``L`` at zero momentum."""
        Q = self.config(theta, g)
        V = self.zero_momentum_velocity(theta, g)
        return V.T @ self.chain.mass_matrix(Q) @ V

    def reduced_metric_schur(self, theta):
        """The same as ``S^T (M_ss - M_sg M_gg^-1 M_gs) S`` (Schur complement)."""
        M = self.chain.mass_matrix(self.config(theta))
        schur = M[3:, 3:] - M[3:, :3] @ np.linalg.solve(M[:3, :3], M[:3, 3:])
        return self.S.T @ schur @ self.S


def flapper4(base: int = 0, **link) -> RefModel:
    """Ross's symmetric four-link flapper: joint angles ``(theta1, theta2, theta1)``.

    Frames (docs/physics.md): ``middle`` / ``middle-se2`` at the middle joint (links 2-3), x axis
    bisecting the inner links so the symmetry axis is +y (link 3 then has orientation
    ``theta2/2``); ``link3`` = centre and axis of link 3. ``base`` (default link 1) is
    deliberately not geoflap's choice.
    """
    chain = Chain.ellipses(4, base=base, **link)
    S = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
    frames = {
        "middle": FrameSpec("joint", 1, ("y",)),
        "middle-se2": FrameSpec("joint", 1),
        "link3": FrameSpec("link", 2),
    }
    return RefModel(chain, S, frames, {"middle_joint": FrameSpec("joint", 1)})


def chain3(base: int = 0, **link) -> RefModel:
    """Three-link swimmer, shape = joint angles ``(alpha1, alpha2)``, frame on the middle link."""
    chain = Chain.ellipses(3, base=base, **link)
    frames = {"middle": FrameSpec("link", 1)}
    return RefModel(chain, np.eye(2), frames, {"middle_centre": FrameSpec("link", 1)})


# --------------------------------------------------------------------------- derivatives
def complex_step(f: Callable, x, h: float = 1e-30):
    """``df/dx_j`` stacked on a new leading axis ``j``: ``Im f(x + i h e_j) / h``."""
    x = np.asarray(x, dtype=float)
    out = []
    for j in range(x.shape[-1]):
        xc = x.astype(complex)
        xc[..., j] += 1j * h
        out.append(np.imag(f(xc)) / h)
    return np.stack(out)


def central_difference(f: Callable, x, h: float = 1e-5):
    """Fourth-order central difference ``df/dx_j`` stacked on a new leading axis ``j``."""
    x = np.asarray(x, dtype=float)
    out = []
    for j in range(x.shape[-1]):
        e = np.zeros_like(x)
        e[..., j] = h
        out.append((8 * (f(x + e) - f(x - e)) - (f(x + 2 * e) - f(x - 2 * e))) / (12 * h))
    return np.stack(out)


def se2_bracket_matrix(X, Y):
    """``[X, Y] = XY - YX`` of ``se(2)`` elements ``(v_x, v_y, omega)`` via 3x3 matrices."""
    def hat(v):
        return np.array([[0.0, -v[2], v[0]], [v[2], 0.0, v[1]], [0.0, 0.0, 0.0]])
    C = hat(X) @ hat(Y) - hat(Y) @ hat(X)
    return np.array([C[0, 2], C[1, 2], C[1, 0]])


def exterior_derivative(model: RefModel, theta, frame: str, step=complex_step):
    """``dA_r = dA_{r,2}/dtheta1 - dA_{r,1}/dtheta2`` (k,)."""
    d = step(lambda th: model.connection(th, frame), theta)  # d[j, r, i]
    return d[0, :, 1] - d[1, :, 0]


def total_curvature(model: RefModel, theta, frame: str, step=complex_step):
    """``DA = dA - [A_1, A_2]`` (SE(2) frames) or ``dA`` (the abelian ``y``-only frame)."""
    dA = exterior_derivative(model, theta, frame, step)
    rows = model.frames[frame].rows
    if rows != ROWS:
        return dA
    A = model.connection(theta, frame)
    return dA - se2_bracket_matrix(A[:, 0], A[:, 1])


# --------------------------------------------------------------------------- periodic signals
def spectral_derivative(samples, period: float):
    """``d/dt`` of periodic samples ``(N, ...)`` at ``t_k = k T / N`` (Nyquist mode dropped)."""
    samples = np.asarray(samples, dtype=float)
    n = samples.shape[0]
    k = np.fft.fftfreq(n, d=1.0 / n)
    if n % 2 == 0:
        k[n // 2] = 0.0
    factor = (2j * np.pi * k / period).reshape((n,) + (1,) * (samples.ndim - 1))
    return np.real(np.fft.ifft(np.fft.fft(samples, axis=0) * factor, axis=0))


# --------------------------------------------------------------------------- net motion
@dataclass(frozen=True)
class NetMotion:
    """Result of :func:`net_motion_solve_ivp`.

    ``g``: lab pose of the base link at ``T`` (started at the identity); ``points[name]``:
    lab pose ``(X, Y, Psi)`` of each named frame at ``t = 0`` and ``t = T`` (array (2, 3)).
    """

    g: np.ndarray
    points: dict[str, np.ndarray]
    nfev: int
    sol: object


def net_motion_solve_ivp(
    chain: Chain,
    joint_angle_fn: Callable[[float], np.ndarray],
    joint_rate_fn: Callable[[float], np.ndarray],
    T: float,
    points: dict[str, FrameSpec] | None = None,
    rtol: float = 1e-11,
    atol: float = 1e-13,
    t_eval: Sequence[float] | None = None,
) -> NetMotion:
    """Integrate the zero-momentum group velocity ``gdot = -M_gg^-1 M_gs qdot(t)`` on the full
    Lagrangian (lab frame, no symmetry), from rest with ``g(0) = identity``, over ``[0, T]``."""

    def rhs(t, g):
        return chain.group_velocity(g, joint_angle_fn(t), joint_rate_fn(t))

    sol = solve_ivp(rhs, (0.0, T), np.zeros(3), method="DOP853", rtol=rtol, atol=atol,
                    t_eval=t_eval, dense_output=t_eval is not None)
    if not sol.success:
        raise RuntimeError(sol.message)
    gT = sol.sol(T) if t_eval is not None else sol.y[:, -1]
    out = {}
    for name, fr in (points or {}).items():
        p0, _ = frame_pose(chain, np.concatenate([np.zeros(3), joint_angle_fn(0.0)]), fr)
        p1, _ = frame_pose(chain, np.concatenate([gT, joint_angle_fn(T)]), fr)
        out[name] = np.array([p0, p1])
    return NetMotion(gT, out, sol.nfev, sol)


def relative_pose(p0, p1):
    """``p0^-1 p1`` of two lab poses ``(X, Y, Psi)``: ``p1`` seen in the frame ``p0``."""
    c, s = np.cos(p0[2]), np.sin(p0[2])
    d = np.asarray(p1[:2]) - np.asarray(p0[:2])
    dpsi = np.angle(np.exp(1j * (p1[2] - p0[2])))
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], dpsi])


# --------------------------------------------------------------------------- torques
@dataclass(frozen=True)
class Torques:
    """Eq. (8) on the full Lagrangian at ``t_k = k T / n`` along the zero-momentum trajectory.

    ``tau (n, n_Q)``: generalised forces conjugate to ``Q = (x, y, beta, q...)`` (the group
    entries must vanish: the zero-momentum motion is force-free in the group directions);
    ``energy (n,)``: kinetic energy ``L``; ``Q``, ``Qdot (n, n_Q)``; ``momentum (n, n_Q)``.
    """

    t: np.ndarray
    Q: np.ndarray
    Qdot: np.ndarray
    momentum: np.ndarray
    dLdQ: np.ndarray
    tau: np.ndarray
    energy: np.ndarray


def joint_torques(
    chain: Chain,
    joint_angle_fn: Callable[[float], np.ndarray],
    joint_rate_fn: Callable[[float], np.ndarray],
    T: float,
    n: int = 128,
    rtol: float = 1e-11,
    atol: float = 1e-13,
) -> Torques:
    """``tau = d/dt dL/dQdot - dL/dQ`` for a T-periodic joint-angle stroke.

    ``dL/dQdot = M(Q) Qdot`` (exact for a quadratic ``L``), ``dL/dQ`` by complex step of
    :meth:`Chain.lagrangian`, ``d/dt`` spectrally over ``n`` samples (``dL/dqdot`` is periodic
    since it is invariant under rigid motions of the whole chain).
    """
    t = np.arange(n) * T / n
    net = net_motion_solve_ivp(chain, joint_angle_fn, joint_rate_fn, T, rtol=rtol, atol=atol,
                               t_eval=t)
    g = net.sol.sol(t).T
    Qs, Qdots, ps, dLs, Es = [], [], [], [], []
    for k, tk in enumerate(t):
        q, qdot = np.asarray(joint_angle_fn(tk)), np.asarray(joint_rate_fn(tk))
        Q = np.concatenate([g[k], q])
        Qdot = np.concatenate([chain.group_velocity(g[k], q, qdot), qdot])
        Qs.append(Q)
        Qdots.append(Qdot)
        ps.append(chain.momentum(Q, Qdot))
        dLs.append(complex_step(lambda x, v=Qdot: chain.lagrangian(x, v), Q))
        Es.append(chain.lagrangian(Q, Qdot))
    p = np.array(ps)
    dLdQ = np.array(dLs)
    tau = spectral_derivative(p, T) - dLdQ
    return Torques(t, np.array(Qs), np.array(Qdots), p, dLdQ, tau, np.array(Es))

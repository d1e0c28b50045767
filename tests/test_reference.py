"""geoflap against the independent reference of ``tests/reference.py`` (plain NumPy, full
Lagrangian in lab coordinates, no symmetry, no generated code).

Expected values are either textbook limits or the reference's own numbers; nothing else is
hard-coded.
"""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
import reference as ref
from scipy.integrate import dblquad

from geoflap.geometry import se2
from geoflap.geometry.local_connection import (
    connection,
    curvature,
    exterior_derivative,
    total_curvature,
)
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER, LinkParams

HAS_DISPLACEMENT = importlib.util.find_spec("geoflap.dynamics.displacement") is not None
needs_displacement = pytest.mark.skipif(
    not HAS_DISPLACEMENT, reason="geoflap.dynamics.displacement not importable yet"
)

PARAM_SETS = [
    PAPER,
    LinkParams(b_over_a=0.3, c=0.2, rho_s=2.0, rho_f=0.5),
    LinkParams(a=1.7, b_over_a=0.5, c=0.1, rho_s=1.0, rho_f=0.0),
    LinkParams(a=0.6, b_over_a=0.05, c=0.0, rho_s=0.0, rho_f=1.3),
]
PARAM_IDS = ["paper", "thick-gap", "vacuum", "massless"]

FRAMES = [("flapper4", "middle"), ("flapper4", "middle-se2"), ("flapper4", "link3"),
          ("chain3", "middle")]


def link_kwargs(p: LinkParams) -> dict:
    return dict(a=p.a, b_over_a=p.b_over_a, c=p.c, rho_s=p.rho_s, rho_f=p.rho_f)


def ref_model(name: str, p: LinkParams, base: int = 0) -> ref.RefModel:
    return {"flapper4": ref.flapper4, "chain3": ref.chain3}[name](base=base, **link_kwargs(p))


def random_shapes(n: int, seed: int) -> np.ndarray:
    """``n`` shapes uniformly in the open diamond ``|theta1| + |theta2| < pi``."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        th = rng.uniform(-np.pi, np.pi, 2)
        if np.abs(th).sum() < 0.98 * np.pi:
            out.append(th)
    return np.array(out)


def rel_err(x, y) -> float:
    x, y = np.asarray(x), np.asarray(y)
    return float(np.abs(x - y).max() / np.abs(y).max())


# ----------------------------------------------------------------- strokes (T-periodic)
def ellipse_stroke(centre=(0.4, 0.3), radii=(0.6, 0.4), T=1.0, phase=0.0):
    """``theta(t)``, ``thetadot(t)`` on an ellipse in shape space (counter-clockwise)."""
    c1, c2 = centre
    r1, r2 = radii
    w = 2 * np.pi / T

    def th(t):
        s = w * np.asarray(t) + phase
        return np.stack([c1 + r1 * np.cos(s), c2 + r2 * np.sin(s)], axis=-1)

    def thd(t):
        s = w * np.asarray(t) + phase
        return np.stack([-w * r1 * np.sin(s), w * r2 * np.cos(s)], axis=-1)

    return th, thd


def joint_fns(model: ref.RefModel, th, thd):
    return (lambda t: model.joint_angles(th(t))), (lambda t: model.joint_angles(thd(t)))


def samples_of(th, T: float, n: int) -> np.ndarray:
    return th(np.arange(n) * T / n)


# ================================================================= a. one ellipse
def test_circle_limit_of_added_mass():
    for a, rho_f in [(1.0, 1.0), (0.7, 2.5)]:
        p = LinkParams(a=a, b_over_a=1 - 1e-9, rho_f=rho_f)
        i_f, m1_f, m2_f = p.added_inertia
        disc = rho_f * np.pi * a**2  # displaced fluid mass of a circular cylinder
        assert m1_f == pytest.approx(disc, rel=1e-8)
        assert m2_f == pytest.approx(disc, rel=1e-12)
        assert abs(i_f) < 1e-15 * disc * a**2 + 1e-16


def test_flat_plate_limit_of_added_mass():
    for a, rho_f in [(1.0, 1.0), (1.9, 0.4)]:
        p = LinkParams(a=a, b_over_a=1e-9, rho_f=rho_f)
        i_f, m1_f, m2_f = p.added_inertia
        assert m2_f == pytest.approx(rho_f * np.pi * a**2, rel=1e-12)
        assert m1_f < 1e-15 * m2_f
        assert i_f == pytest.approx(rho_f * np.pi * a**4 / 8, rel=1e-12)


@pytest.mark.parametrize("a,b_over_a,rho_s", [(1.0, 0.1, 1.0), (1.3, 0.45, 2.7), (0.5, 0.9, 0.3)])
def test_solid_mass_and_inertia_against_area_integral(a, b_over_a, rho_s):
    p = LinkParams(a=a, b_over_a=b_over_a, rho_s=rho_s)
    b = a * b_over_a

    def half(x):
        return b * np.sqrt(max(0.0, 1 - (x / a) ** 2))

    area, _ = dblquad(lambda y, x: 1.0, -a, a, lambda x: -half(x), half, epsabs=1e-13,
                      epsrel=1e-13)
    polar, _ = dblquad(lambda y, x: x * x + y * y, -a, a, lambda x: -half(x), half,
                       epsabs=1e-13, epsrel=1e-13)
    assert p.mass == pytest.approx(rho_s * area, rel=1e-9)
    assert p.moment_of_inertia == pytest.approx(rho_s * polar, rel=1e-9)


@pytest.mark.parametrize("p", PARAM_SETS, ids=PARAM_IDS)
def test_link_inertia_matches_reference(p):
    assert np.allclose(p.inertia, ref.ellipse_inertia(p.a, p.b, p.rho_s, p.rho_f),
                       rtol=1e-14, atol=0)
    assert p.l == pytest.approx(p.a + p.c, rel=1e-15)


# ================================================================= reference self-checks
def test_reference_kinematics_close_the_chain():
    rng = np.random.default_rng(1)
    for base in range(4):
        g = rng.normal(size=3)
        q = rng.uniform(-1, 1, 3)
        phi, p = ref.link_states(g, q, base, l=1.3)
        assert np.allclose(phi[base], g[2]) and np.allclose(p[base], g[:2])
        assert np.allclose(np.diff(phi), q, atol=1e-15)
        for i in range(3):
            left = p[i] + 1.3 * np.array([np.cos(phi[i]), np.sin(phi[i])])
            right = p[i + 1] - 1.3 * np.array([np.cos(phi[i + 1]), np.sin(phi[i + 1])])
            assert np.allclose(left, right, atol=1e-14)


def test_reference_flapper_geometry_matches_physics_md():
    """Middle-joint frame: link 3 at angle theta2/2, centre l e(theta2/2); link 4 at
    theta2/2 + theta1, centre 2 l e(alpha) + l e(alpha + theta1); links 2, 1 mirrored."""
    model = ref.flapper4(**link_kwargs(LinkParams(c=0.25)))
    l = model.chain.l  # noqa: E741
    for th in random_shapes(5, 2):
        Q = model.config(th, g=(0.4, -0.2, 0.9))
        pose, _ = ref.frame_pose(model.chain, Q, model.frames["middle"])
        phi, p = model.chain.states(Q)
        c, s = np.cos(pose[2]), np.sin(pose[2])
        local_p = (p - pose[:2]) @ np.array([[c, -s], [s, c]])  # rows: R(-Psi) (p - o)
        local_phi = phi - pose[2]
        alpha = th[1] / 2

        def e(x):
            return np.array([np.cos(x), np.sin(x)])

        assert np.isclose(local_phi[2], alpha)
        assert np.allclose(local_p[2], l * e(alpha))
        assert np.isclose(local_phi[3], alpha + th[0])
        assert np.allclose(local_p[3], 2 * l * e(alpha) + l * e(alpha + th[0]))
        mirror = np.array([-1.0, 1.0])
        assert np.allclose(local_p[1], mirror * local_p[2])
        assert np.allclose(local_p[0], mirror * local_p[3])
        # mirror orientation pi - phi; chain direction reversed (+pi) -> -phi
        assert np.allclose(np.exp(1j * local_phi[:2]), np.exp(-1j * local_phi[[3, 2]]))


def test_reference_jacobians_against_complex_step():
    rng = np.random.default_rng(3)
    for base in range(4):
        Q = np.concatenate([rng.normal(size=3), rng.uniform(-1, 1, 3)])
        phi, p, dphi, dp = ref.link_jacobians(Q, base, 1.2)
        cs_phi = ref.complex_step(lambda x, b=base: ref.link_states(x[:3], x[3:], b, 1.2)[0], Q)
        cs_p = ref.complex_step(lambda x, b=base: ref.link_states(x[:3], x[3:], b, 1.2)[1], Q)
        assert np.allclose(dphi, cs_phi.T, atol=1e-14)
        assert np.allclose(dp, np.moveaxis(cs_p, 0, -1), atol=1e-13)


def test_reference_lagrangian_against_link_velocities():
    """``1/2 Qdot^T M Qdot`` equals the energy of link velocities taken directly (complex
    step along ``Qdot``) from :func:`reference.link_states`; ``M Qdot`` equals ``dL/dQdot``."""
    rng = np.random.default_rng(4)
    chain = ref.Chain.ellipses(4, **link_kwargs(PARAM_SETS[1]), base=2)
    for _ in range(3):
        Q = np.concatenate([rng.normal(size=3), rng.uniform(-1, 1, 3)])
        Qdot = rng.normal(size=6)

        def along(s, i, Q=Q, Qdot=Qdot):
            x = Q + s[0] * Qdot
            return ref.link_states(x[:3], x[3:], 2, chain.l)[i]

        omega = ref.complex_step(lambda s: along(s, 0), np.zeros(1))[0]
        vel = ref.complex_step(lambda s: along(s, 1), np.zeros(1))[0]
        phi, _ = chain.states(Q)
        v_long = np.cos(phi) * vel[:, 0] + np.sin(phi) * vel[:, 1]
        v_trans = -np.sin(phi) * vel[:, 0] + np.cos(phi) * vel[:, 1]
        direct = 0.5 * (chain.J * omega**2 + chain.m1 * v_long**2 + chain.m2 * v_trans**2).sum()
        assert chain.lagrangian(Q, Qdot) == pytest.approx(direct, rel=1e-13)
        assert 0.5 * Qdot @ chain.mass_matrix(Q) @ Qdot == pytest.approx(direct, rel=1e-13)
        dL = ref.complex_step(lambda v, Q=Q: chain.lagrangian(Q, v), Qdot)
        assert np.allclose(dL, chain.momentum(Q, Qdot), rtol=1e-13, atol=1e-13)


def test_reference_connection_is_frame_and_base_invariant():
    """The body-frame connection does not depend on the lab pose or on which link is base."""
    p = PARAM_SETS[1]
    models = [ref.flapper4(base=b, **link_kwargs(p)) for b in range(4)]
    for th in random_shapes(4, 5):
        A0 = models[0].connection(th, "link3")
        for b, m in enumerate(models):
            A = m.connection(th, "link3", g=(1.0 + b, -2.0, 0.7 * b - 1.0))
            assert np.allclose(A, A0, atol=1e-13)
        # zero momentum really is zero momentum
        m = models[1]
        thd = np.array([0.3, -1.1])
        Q = m.config(th, g=(0.2, 0.5, -1.3))
        Qdot = m.zero_momentum_velocity(th, g=(0.2, 0.5, -1.3)) @ thd
        assert np.abs(m.chain.momentum(Q, Qdot)[:3]).max() < 1e-13
        assert np.allclose(m.reduced_metric(th), m.reduced_metric_schur(th), rtol=1e-13)


def test_reference_complex_step_agrees_with_central_differences():
    model = ref_model("chain3", PARAM_SETS[0])
    for th in random_shapes(3, 6):
        cs = ref.complex_step(lambda x: model.connection(x, "middle"), th)
        cd = ref.central_difference(lambda x: model.connection(x, "middle"), th, h=1e-3)
        assert np.abs(cs - cd).max() < 1e-7 * np.abs(cs).max()


# ================================================================= b. connection
@pytest.mark.parametrize("p", PARAM_SETS, ids=PARAM_IDS)
@pytest.mark.parametrize("model,frame", FRAMES)
def test_connection_against_reference(model, frame, p):
    shapes = random_shapes(20, 10)
    m = ref_model(model, p)
    A_geo = connection(model, shapes, p, frame)  # vectorised over the 20 shapes
    k = len(m.frames[frame].rows)
    assert A_geo.shape == (20, k, 2)
    for th, Ag in zip(shapes, A_geo, strict=True):
        A_ref = m.connection(th, frame)
        assert rel_err(Ag, A_ref) < 1e-10, (th, Ag, A_ref)


def test_flapper_middle_frame_is_the_y_row_of_its_se2_frame():
    """By symmetry the SE(2) middle-joint connection has vanishing x and beta rows."""
    for p in PARAM_SETS:
        m = ref_model("flapper4", p)
        for th in random_shapes(5, 11):
            A = m.connection(th, "middle-se2")
            scale = np.abs(A).max()
            assert np.abs(A[[0, 2]]).max() < 1e-13 * scale
            assert np.allclose(connection("flapper4", th, p, "middle")[0], A[1], rtol=1e-10,
                               atol=1e-13 * scale)


# ================================================================= c. curvature
@pytest.mark.parametrize("p", PARAM_SETS, ids=PARAM_IDS)
@pytest.mark.parametrize("model,frame", FRAMES)
def test_curvature_against_reference(model, frame, p):
    shapes = random_shapes(8, 12)
    m = ref_model(model, p)
    dA_geo = exterior_derivative(model, shapes, p, frame)
    DA_geo = total_curvature(model, shapes, p, frame)
    F_geo = curvature(model, shapes, p, frame)
    for i, th in enumerate(shapes):
        dA = ref.exterior_derivative(m, th, frame)
        DA = ref.total_curvature(m, th, frame)
        # (in vacuum the middle frame's curvature vanishes identically: scale by A too)
        scale = max(np.abs(DA).max(), np.abs(dA).max(), np.abs(m.connection(th, frame)).max())
        assert np.abs(dA_geo[i] - dA).max() < 1e-9 * scale
        assert np.abs(DA_geo[i] - DA).max() < 1e-9 * scale
        assert np.abs(F_geo[i] + DA).max() < 1e-9 * scale
        # and against plain central differences of the reference connection
        dA_cd = ref.exterior_derivative(m, th, frame,
                                        step=lambda f, x: ref.central_difference(f, x, 1e-3))
        assert np.abs(dA_geo[i] - dA_cd).max() < 1e-7 * scale


def test_se2_bracket_is_the_matrix_commutator():
    rng = np.random.default_rng(13)
    for _ in range(5):
        X, Y = rng.normal(size=3), rng.normal(size=3)
        assert np.allclose(se2.bracket(X, Y), ref.se2_bracket_matrix(X, Y), atol=1e-15)


# ================================================================= d. reduced metric
@pytest.mark.parametrize("p", PARAM_SETS, ids=PARAM_IDS)
@pytest.mark.parametrize("model,frame", FRAMES)
def test_reduced_metric_against_reference(model, frame, p):
    shapes = random_shapes(10, 14)
    m = ref_model(model, p)
    r = reduce(model, shapes, p, frame, order=1)
    for i, th in enumerate(shapes):
        M = m.reduced_metric(th)
        dM = ref.complex_step(m.reduced_metric, th)  # dM[j, p, q] = dM_pq / dtheta_j
        assert rel_err(r.M[i], M) < 1e-11
        assert np.abs(r.dM[i] - dM).max() < 1e-10 * np.abs(M).max()
        dM_cd = ref.central_difference(m.reduced_metric, th, 1e-3)
        assert np.abs(r.dM[i] - dM_cd).max() < 1e-7 * np.abs(M).max()


# ================================================================= e. net motion
def flapper_net_motion(p: LinkParams, th, thd, T: float = 1.0, base: int = 0):
    """Reference middle-joint motion over one stroke: (D along the initial symmetry axis,
    the sideways displacement, the net rotation of the axis)."""
    m = ref_model("flapper4", p, base)
    q, qd = joint_fns(m, th, thd)
    net = ref.net_motion_solve_ivp(m.chain, q, qd, T, m.points)
    dx, dy, dpsi = ref.relative_pose(*net.points["middle_joint"])
    return dy, dx, dpsi


@needs_displacement
@pytest.mark.parametrize("i", [0, 1, 3], ids=[PARAM_IDS[i] for i in (0, 1, 3)])
def test_flapper_displacement_against_full_lagrangian(i):
    p = PARAM_SETS[i]
    from geoflap.dynamics.displacement import displacement_line

    th, thd = ellipse_stroke()
    D_ref, sideways, rotation = flapper_net_motion(p, th, thd)
    D_geo = displacement_line("flapper4", samples_of(th, 1.0, 256), p, "middle")
    assert D_geo.shape == (1,)
    assert abs(D_geo[0] - D_ref) < 1e-8 * abs(D_ref)
    assert abs(sideways) < 1e-10 * abs(D_ref)
    assert abs(rotation) < 1e-10
    D_se2 = displacement_line("flapper4", samples_of(th, 1.0, 256), p, "middle-se2")
    assert np.allclose(D_se2, [0.0, D_ref, 0.0], rtol=0, atol=1e-8 * abs(D_ref))


@needs_displacement
def test_flapper_does_not_move_in_vacuum():
    """Without fluid the centre of mass stays put, so a closed stroke of a symmetric body
    gives no net motion (rho_f = 0)."""
    from geoflap.dynamics.displacement import displacement_line

    p = PARAM_SETS[2]
    assert p.rho_f == 0
    th, thd = ellipse_stroke()
    D_ref, sideways, rotation = flapper_net_motion(p, th, thd)
    D_geo = displacement_line("flapper4", samples_of(th, 1.0, 256), p, "middle")
    assert max(abs(D_ref), abs(sideways), abs(rotation), abs(D_geo[0])) < 1e-11 * p.l


def test_flapper_reference_motion_is_independent_of_base_and_period():
    th, thd = ellipse_stroke(T=2.5, phase=0.3)
    a = flapper_net_motion(PAPER, th, thd, T=2.5, base=0)
    b = flapper_net_motion(PAPER, *ellipse_stroke(phase=0.3), T=1.0, base=3)
    assert abs(a[0] - b[0]) < 1e-9 * abs(a[0])
    # reversing the stroke reverses D
    rth, rthd = ellipse_stroke(radii=(0.6, -0.4), phase=-0.3)
    c = flapper_net_motion(PAPER, rth, rthd, T=1.0, base=0)
    assert abs(a[0] + c[0]) < 1e-9 * abs(a[0])


@needs_displacement
def test_displacement_retiming_reversal_and_reciprocal_strokes():
    from geoflap.dynamics.displacement import displacement_line

    n = 256
    s = np.arange(n) / n
    th, _ = ellipse_stroke()
    base = displacement_line("flapper4", th(s), PAPER)
    retimed = displacement_line("flapper4", th(s + 0.08 * np.sin(2 * np.pi * s)), PAPER)
    reversed_ = displacement_line("flapper4", th(-s), PAPER)
    assert abs(retimed[0] - base[0]) < 1e-10 * abs(base[0])
    assert abs(reversed_[0] + base[0]) < 1e-12 * abs(base[0])
    recip = np.stack([0.2 + 0.7 * np.sin(2 * np.pi * s), -0.1 + 0.5 * np.sin(2 * np.pi * s)], -1)
    assert np.abs(displacement_line("flapper4", recip, PAPER)).max() < 1e-14
    assert np.abs(displacement_line("chain3", recip, PAPER)).max() < 1e-14


@needs_displacement
def test_chain3_line_integral_against_reference_connection():
    """SE(2) frames: ``-closed integral of A . dtheta`` with the reference connection (an
    exact quadrature: trapezoid on a periodic integrand with the analytic derivative)."""
    from geoflap.dynamics.displacement import displacement_line

    p = PARAM_SETS[1]
    m = ref_model("chain3", p)
    th, thd = ellipse_stroke(centre=(0.1, -0.2), radii=(0.8, 0.5))
    n = 128
    t = np.arange(n) / n
    want = -np.mean([m.connection(a, "middle") @ b for a, b in zip(th(t), thd(t), strict=True)],
                    axis=0)
    got = displacement_line("chain3", th(t), p)
    assert rel_err(got, want) < 1e-10


def test_symmetric_two_and_three_link_chains_do_not_move():
    """Two links (one joint angle) and three links with mirrored angles (q, q): one shape
    variable, so every periodic stroke is reciprocal and the net motion is the identity."""
    T = 1.3
    w = 2 * np.pi / T

    def q(t):
        return 0.9 * np.sin(w * t) + 0.4 * np.cos(2 * w * t) + 0.2

    def qd(t):
        return 0.9 * w * np.cos(w * t) - 0.8 * w * np.sin(2 * w * t)

    two = ref.Chain.ellipses(2, **link_kwargs(PARAM_SETS[1]))
    net2 = ref.net_motion_solve_ivp(two, lambda t: np.array([q(t)]),
                                    lambda t: np.array([qd(t)]), T,
                                    {"joint": ref.FrameSpec("joint", 0)})
    three = ref.Chain.ellipses(3, **link_kwargs(PAPER), base=1)
    net3 = ref.net_motion_solve_ivp(three, lambda t: np.array([q(t), q(t)]),
                                    lambda t: np.array([qd(t), qd(t)]), T,
                                    {"middle": ref.FrameSpec("link", 1)})
    for net in (net2, net3):
        moved = max(np.abs(net.sol.y[:2]).max(), 1e-3)  # the body does move during the stroke
        assert np.abs(net.g).max() < 1e-9 * moved
        for pose in net.points.values():
            assert np.abs(ref.relative_pose(*pose)).max() < 1e-9 * moved
    # ... while an asymmetric three-link stroke does move
    th, thd = ellipse_stroke(centre=(0.0, 0.0), radii=(0.7, 0.7), T=T)
    net = ref.net_motion_solve_ivp(three, th, thd, T)
    assert np.abs(net.g[:2]).max() > 1e-3


def _has_holonomy() -> bool:
    try:
        return hasattr(importlib.import_module("geoflap.dynamics.displacement"), "holonomy")
    except ImportError:
        return False


HAS_HOLONOMY = _has_holonomy()


@pytest.mark.skipif(not HAS_HOLONOMY, reason="geoflap.dynamics.displacement.holonomy not available")
@pytest.mark.parametrize("model,frame", [("flapper4", "middle"), ("flapper4", "link3"),
                                         ("chain3", "middle")])
def test_holonomy_against_full_lagrangian(model, frame):
    """The SE(2) net motion of the body frame (and of the named points) per stroke."""
    from geoflap.dynamics.displacement import holonomy

    p = PARAM_SETS[1]
    m = ref_model(model, p)
    th, thd = ellipse_stroke(centre=(0.3, -0.2), radii=(0.7, 0.5))
    q, qd = joint_fns(m, th, thd)
    net = ref.net_motion_solve_ivp(m.chain, q, qd, 1.0,
                                   {"frame": m.frames[frame], **m.points})
    want = ref.relative_pose(*net.points["frame"])
    hol = holonomy(model, samples_of(th, 1.0, 128), p, frame)
    got = hol.g
    assert np.abs(got - want).max() < 1e-8 * np.abs(want[:2]).max()
    frame0 = net.points["frame"][0]
    for name, pose in net.points.items():
        if name == "frame":
            continue
        c, s = np.cos(frame0[2]), np.sin(frame0[2])
        d = pose[1, :2] - pose[0, :2]
        want_pt = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
        assert np.abs(hol.points[name] - want_pt).max() < 1e-8 * np.abs(want_pt).max()


# ================================================================= torques (eq. 8)
def reduced_torques(M, dM, thd, T):
    """``tau = d/dt(M thetadot) - 1/2 thetadot^T dM thetadot`` on periodic samples."""
    momentum = np.einsum("npq,nq->np", M, thd)
    return ref.spectral_derivative(momentum, T) - 0.5 * np.einsum("njpq,np,nq->nj", dM, thd, thd)


@pytest.mark.parametrize("model", ["flapper4", "chain3"])
def test_full_lagrangian_torques(model):
    """Eq. (8) on the full Lagrangian: force-free group directions, energy balance
    ``dE/dt = tau . thetadot``, and equality with geoflap's reduced-metric torques."""
    p = PARAM_SETS[1]
    T = 1.7
    m = ref_model(model, p)
    th, thd = ellipse_stroke(centre=(0.4, 0.3), radii=(0.6, 0.4), T=T)
    q, qd = joint_fns(m, th, thd)
    res = ref.joint_torques(m.chain, q, qd, T, n=96)
    tau_theta = res.tau[:, 3:] @ m.S  # chain rule: flapper tau1 = outer joints together
    scale = np.abs(tau_theta).max()
    assert np.abs(res.tau[:, :3]).max() < 1e-8 * scale
    assert np.abs(res.momentum[:, :3]).max() < 1e-12 * np.abs(res.momentum).max()
    thetadot = thd(res.t)
    power = np.einsum("ni,ni->n", tau_theta, thetadot)
    dE = ref.spectral_derivative(res.energy, T)
    assert np.abs(dE - power).max() < 1e-8 * np.abs(power).max()
    # the reduced picture, with the reference metric and with geoflap's
    shapes = th(res.t)
    M_ref = np.array([m.reduced_metric(x) for x in shapes])
    dM_ref = np.array([ref.complex_step(m.reduced_metric, x) for x in shapes])
    assert np.abs(reduced_torques(M_ref, dM_ref, thetadot, T) - tau_theta).max() < 1e-8 * scale
    r = reduce(model, shapes, p, order=1)
    assert np.abs(reduced_torques(r.M, r.dM, thetadot, T) - tau_theta).max() < 1e-8 * scale
    # geoflap's public torques: (a) spectral inverse dynamics on samples of the same stroke,
    # (b) the discrete Euler-Lagrange torques, which converge at second order in T/N
    from geoflap.dynamics.torque import discrete_torques, torques

    assert np.abs(torques(model, shapes, T, p) - tau_theta).max() < 1e-8 * scale
    assert np.abs(discrete_torques(model, shapes, T, p) - tau_theta).max() < 2e-2 * scale

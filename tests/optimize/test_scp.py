"""The SCP optimiser, the small-stroke limit and the frontier."""

from __future__ import annotations

import types

import numpy as np
import pytest

from geoflap.admissible.region import box, diamond
from geoflap.analysis.frontier import trace_frontier
from geoflap.analysis.smallstroke import infimum, optimal_small_stroke, small_stroke_limit
from geoflap.dynamics.efficiency import evaluate
from geoflap.model.registry import Frame, Model
from geoflap.optimize import transcription as discrete
from geoflap.optimize.multistart import loop_distance
from geoflap.optimize.options import Options
from geoflap.optimize.scp import Problem, Status, optimize_stroke
from geoflap.stroke.stroke import Stroke

F0 = 0.8


def _constant_model(F0: float = F0) -> Model:
    """An abelian model with reduced metric M = I and constant curvature F = F0:
    I_loc = 1, I_cpl = (F0 theta2/2, -F0 theta1/2), I_shp = I + I_cpl^T I_cpl."""
    dc = np.array([[0.0, -F0 / 2], [F0 / 2, 0.0]])  # d I_cpl / d theta_j, rows j

    def blocks(t1, t2, *_):
        t1, t2 = np.broadcast_arrays(np.asarray(t1, float), np.asarray(t2, float))
        cpl = np.stack([F0 * t2 / 2, -F0 * t1 / 2], axis=-1)[..., None, :]
        loc = np.ones(t1.shape + (1, 1))
        shp = np.eye(2) + np.swapaxes(cpl, -1, -2) @ cpl
        return loc, cpl, shp

    def d1(t1, t2, *_):
        loc, cpl, _ = blocks(t1, t2)
        shape = loc.shape[:-2]
        dcpl = np.broadcast_to(dc[:, None, :], shape + (2, 1, 2)).copy()
        cplT = np.swapaxes(cpl, -1, -2)[..., None, :, :]
        dshp = np.swapaxes(dcpl, -1, -2) @ cpl[..., None, :, :] + cplT @ dcpl
        return np.zeros(shape + (2, 1, 1)), dcpl, dshp

    def d2(t1, t2, *_):
        loc, _, _ = blocks(t1, t2)
        shape = loc.shape[:-2]
        dd = np.zeros((2, 2, 2, 2))
        for i in range(2):
            for j in range(2):
                dd[i, j] = np.outer(dc[i], dc[j]) + np.outer(dc[j], dc[i])
        return (np.zeros(shape + (2, 2, 1, 1)), np.zeros(shape + (2, 2, 1, 2)),
                np.broadcast_to(dd, shape + (2, 2, 2, 2)).copy())

    def d3(t1, t2, *_):  # the blocks are at most quadratic in theta
        loc, _, _ = blocks(t1, t2)
        shape = loc.shape[:-2] + (2, 2, 2)
        return (np.zeros(shape + (1, 1)), np.zeros(shape + (1, 2)), np.zeros(shape + (2, 2)))

    def connection(t1, t2, *_):
        loc, cpl, _ = blocks(t1, t2)
        return cpl / loc

    module = types.SimpleNamespace(inertia_blocks=blocks, inertia_blocks_d1=d1,
                                   inertia_blocks_d2=d2,
                                   inertia_blocks_d3=d3, connection=connection, POINTS=(),
                                   GROUP_ROWS=("y",))
    frame = Frame("plane", ("y",), module)
    return Model("constant", "M = I, F = F0", ("theta1", "theta2"), {"plane": frame},
                 "plane", ("plane", "y"), 0, False)


def test_constant_model_has_the_intended_metric_and_curvature():
    from geoflap.geometry.local_connection import forward_curvature
    from geoflap.geometry.reduction import reduce

    m = _constant_model()
    th = np.random.default_rng(0).uniform(-1, 1, (5, 2))
    np.testing.assert_allclose(reduce(m, th).M, np.broadcast_to(np.eye(2), (5, 2, 2)),
                               atol=1e-14)
    np.testing.assert_allclose(forward_curvature(m, th), F0, rtol=1e-14)


def test_distance_objective_finds_the_circle():
    """Least W for D = D0 with M = I, F = F0: a circle of area D0/F0 at constant speed,
    W* = 16 pi^3 D0 / (F0 T^3)."""
    m = _constant_model()
    d0, T = 0.3, 1.0
    start = Stroke.ellipse([0.3, -0.2], [0.5, 0.2], tilt=0.4, n=32)
    r = optimize_stroke(Problem(model=m, objective="distance", distance=d0, period=T,
                                cost="torque", polygon=box([-3, -3], [3, 3])), start,
                        options=Options(max_iter=100))
    exact = 16 * np.pi**3 * d0 / (F0 * T**3)
    assert r.status is Status.CONVERGED
    assert r.D == pytest.approx(d0, rel=1e-2)
    assert exact * 0.999 <= r.value / r.D * d0 <= exact * 1.01  # W at D0, a true minimum
    radii = np.linalg.norm(r.stroke.samples - r.stroke.samples.mean(axis=0), axis=1)
    assert np.ptp(radii) / radii.mean() < 0.02  # a circle
    speed = np.linalg.norm(r.stroke.velocity, axis=1)
    assert np.ptp(speed) / speed.mean() < 0.02  # run at constant speed


@pytest.mark.parametrize("direction", [1, -1])
def test_distance_objective_from_a_tiny_start_finds_the_circle(direction):
    """A start with 1 % of D0 (and one swimming the other way, D < 0 < D0) still reaches the
    circle: it is grown by the ratio objective first, and reversed in time if needed."""
    m = _constant_model()
    d0, T = 0.3, 1.0
    start = Stroke.ellipse([1.5, -1.2], [0.05, direction * 0.03], tilt=0.4, n=32)
    r = optimize_stroke(Problem(model=m, objective="distance", distance=d0, period=T,
                                polygon=box([-3, -3], [3, 3])), start,
                                    options=Options(max_iter=100))
    exact = 16 * np.pi**3 * d0 / (F0 * T**3)
    assert r.status is Status.CONVERGED
    assert r.D == pytest.approx(d0, rel=1e-2)
    assert r.value / r.D * d0 == pytest.approx(exact, rel=1e-6)
    radii = np.linalg.norm(r.stroke.samples - r.stroke.samples.mean(axis=0), axis=1)
    assert np.ptp(radii) / radii.mean() < 1e-6


def test_distance_objective_from_a_small_far_start_reaches_the_common_minimum():
    """flapper4, N = 48: a small ellipse far from the optimum (D = 0.04 for D0 = 1) converges
    to the minimum a large start finds (it used to end on a ragged loop with W 24x
    larger at the iteration limit)."""
    p = Problem(objective="distance", distance=1.0)
    small = Stroke.ellipse([0.86, -1.45], [0.27, 0.25], tilt=0.3, n=48)
    near = Stroke.ellipse([-0.34, -2.0], [0.45, 0.45], n=48)
    a = optimize_stroke(p, small, options=Options(max_iter=200))
    b = optimize_stroke(p, near, options=Options(max_iter=200))
    assert a.status is Status.CONVERGED and b.status is Status.CONVERGED
    # D = D0 for the interpolant (an independent fine evaluation), not only the discrete D
    fine = a.stroke.resampled(16 * 48)
    assert float(evaluate("flapper4", fine.samples, fine.period).D) == pytest.approx(1.0,
                                                                                    rel=1e-9)
    assert a.value == pytest.approx(b.value, rel=1e-6)  # (mirror images)


def test_unreachable_distance_is_reported_not_converged():
    """With M = I, F = F0 in the box [-1, 1]^2 a loop's D is F0 times its winding area (at
    most 4 F0 a turn): asking for D0 = 10 from a small ellipse must end UNREACHED, with the
    D it got to, not CONVERGED."""
    p = Problem(model=_constant_model(), objective="distance", distance=10.0,
                polygon=box([-1, -1], [1, 1]))
    r = optimize_stroke(p, Stroke.ellipse([0.1, 0.0], [0.5, 0.3], n=32),
        options=Options(max_iter=100))
    assert r.status is Status.UNREACHED
    d = discrete.displacement(p.model, r.stroke.samples)[0]  # F0 x the node polygon's area
    assert 0.9 * 4 * F0 < d < 10 * (1 - 1e-3)
    assert "D0 = 10" in r.message and f"D = {r.D:.6g}" in r.message


def test_reach_is_the_linear_program_optimum():
    """The distance step's reach (largest change of grad D . d over the box and the polygon
    at every node, by vertex enumeration) equals scipy's LP solution, inside and on the
    polygon."""
    from scipy.optimize import linprog

    from geoflap.optimize.objective import reach

    G, h = diamond().inequalities()
    rng = np.random.default_rng(3)
    for trial in range(12):
        q = rng.uniform(-2.0, 2.0, (6, 2))
        q = diamond().project(q) if trial % 2 else 0.5 * q  # nodes on edges and corners
        g, rho = rng.standard_normal((6, 2)), float(rng.uniform(0.01, 1.0))
        slack = h[None, :] - q @ G.T
        lp = {s: linprog(s * g.ravel(), A_ub=np.kron(np.eye(6), G), b_ub=slack.ravel(),
                         bounds=[(-rho, rho)] * 12) for s in (1, -1)}
        down, up = reach(g, G, slack, rho)
        assert up == pytest.approx(-lp[-1].fun, rel=1e-9, abs=1e-12)
        assert down == pytest.approx(-lp[1].fun, rel=1e-9, abs=1e-12)


def test_paper_objective_matches_the_small_stroke_formula_on_the_constant_model():
    """W/D is scale invariant here: every constant-speed circle gives 16 pi^3 det M/(T^3 F)."""
    m = _constant_model()
    start = Stroke.ellipse([0.0, 0.0], [0.6, 0.3], n=32)
    r = optimize_stroke(Problem(model=m, objective="paper", polygon=box([-3, -3], [3, 3])),
                        start, options=Options(max_iter=60))
    expected = float(small_stroke_limit(m, np.zeros(2)))
    assert expected == pytest.approx(16 * np.pi**3 / F0, rel=1e-14)
    assert r.value == pytest.approx(expected, rel=1e-2)
    assert r.value >= expected * (1 - 1e-9)


def test_small_stroke_formula_matches_small_ellipses_at_second_order():
    th0 = np.array([0.3, 1.2])
    for cost, key in (("torque", "delta"), ("energy", "energy_per_distance")):
        d0 = float(small_stroke_limit("flapper4", th0, cost=cost))
        errs = []
        for eps in (0.1, 0.05, 0.025):
            s = optimal_small_stroke("flapper4", th0, eps, cost=cost)
            errs.append(float(getattr(evaluate("flapper4", s.samples), key)) / d0 - 1)
        assert np.all(np.array(errs) > 0)  # the limit is a lower bound approached from above
        slopes = np.diff(np.log(errs)) / np.log(2)
        assert np.all(slopes < -1.8)
    # and any other small ellipse at the same point does worse
    other = Stroke.ellipse(th0, [0.02, 0.01], tilt=0.5)
    d0 = float(small_stroke_limit("flapper4", th0))
    assert float(evaluate("flapper4", other.samples).delta) > 5 * d0


def test_infimum_of_the_paper_objective_lies_at_the_diamond_corners():
    res = infimum("flapper4", n=81)
    assert len(res.at) == 2  # theta -> -theta symmetry
    for a in res.at:
        assert abs(a[0]) < 1e-5 and abs(abs(a[1]) - np.pi) < 1e-5
    grid_min = np.min(res.values[np.isfinite(res.values)])
    assert res.infimum <= grid_min


def test_paper_objective_degenerates_towards_the_infimum():
    """The SCP on W/D (energy cost, quick) shrinks the stroke to the corner and says so."""
    start = Stroke.ellipse([0.3, 2.0], [0.3, 0.2], n=24)
    r = optimize_stroke(Problem(objective="paper", cost="energy"), start,
        options=Options(max_iter=200))
    inf = infimum("flapper4", cost="energy", n=41).infimum
    assert r.status is Status.DEGENERATE
    assert r.theta_star is not None and abs(abs(r.theta_star[1]) - np.pi) < 0.05
    assert r.value == pytest.approx(inf, rel=5e-3)
    assert "theta*" in r.message


def test_iterates_stay_admissible_and_the_objective_decreases():
    """The bare discrete problem (one SCP run: the continuous corrections tighten the
    constraints between runs, which raises the discrete value)."""
    start = Stroke.ellipse([0.4, 0.3], [0.6, 0.4], n=24)
    poly = diamond()
    r = optimize_stroke(Problem(objective="speed", cost="energy", polygon=poly), start,
                        options=Options(max_iter=60, continuous=False))
    assert np.all(poly.violation(r.stroke.samples) <= 1e-9)
    h = np.array(r.history)
    assert np.all(np.diff(h) <= 1e-12 * np.abs(h[:-1]))
    assert r.status is Status.CONVERGED and r.residual < 1e-2


def test_reversed_start_gives_the_mirror_optimum():
    start = Stroke.ellipse([0.4, 0.3], [0.6, 0.4], n=24)
    p = Problem(objective="speed", cost="energy")
    a = optimize_stroke(p, start, options=Options(max_iter=60))
    b = optimize_stroke(p, start.reversed(), options=Options(max_iter=60))
    assert b.value == pytest.approx(a.value, rel=1e-6)
    assert b.D == pytest.approx(-a.D, rel=1e-6)


def test_frontier_is_increasing_and_its_ratio_tends_to_the_small_stroke_limit():
    start = optimal_small_stroke("flapper4", [0.2, 2.6], 0.05, cost="energy", n=24)
    f = trace_frontier(Problem(cost="energy"), start, [0.01, 0.05, 0.2], nodes=24,
                       options=Options(max_iter=80))
    ratio = f.W / np.abs(f.d)
    assert np.all(np.diff(f.W) > 0) and np.all(np.diff(ratio) > 0)
    assert f.paper_index == 0  # W*/d is least for the smallest stroke
    assert ratio[0] >= infimum("flapper4", cost="energy", n=41).infimum * (1 - 1e-6)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"objective": "fastest"}, "objective must be one of"),
        ({"cost": "work"}, "cost must be one of"),
        ({"objective": "distance"}, "needs a finite non-zero distance"),
        ({"period": -1.0}, "period must be finite and > 0"),
        ({"model": "fish"}, "unknown model 'fish'"),
    ],
)
def test_bad_problems_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Problem(**kwargs)


def test_bad_starts_are_named():
    with pytest.raises(ValueError, match="leaves the admissible polygon"):
        optimize_stroke(Problem(), Stroke.ellipse([2.0, 2.0], [0.5, 0.5], n=16))
    with pytest.raises(ValueError, match="nodes must be an integer >= 8"):
        optimize_stroke(Problem(), Stroke.ellipse([0.0, 0.0], [0.5, 0.5], n=16), nodes=4)
    t = np.arange(16) / 16
    flat = np.stack([0.5 * np.sin(2 * np.pi * t), 0.2 * np.sin(2 * np.pi * t)], -1)
    with pytest.raises(ValueError, match="zero displacement"):
        optimize_stroke(Problem(), flat)


@pytest.mark.parametrize("cost, power", [("torque", 3), ("energy", 1)])
def test_speed_objective_loop_does_not_depend_on_the_speed(cost, power):
    """T = D/U gives C/D = U^3 W_1/D^4 (torque) or U E_1/D^2 (energy): U only scales it
    (the bare discrete problem: one SCP run each)."""
    start = Stroke.ellipse([0.4, 0.3], [0.6, 0.4], n=16)
    a = optimize_stroke(Problem(objective="speed", cost=cost, speed=1.0), start,
        options=Options(max_iter=40, continuous=False))
    b = optimize_stroke(Problem(objective="speed", cost=cost, speed=2.5), start,
        options=Options(max_iter=40, continuous=False))
    assert a.status is b.status is Status.CONVERGED
    # the same loop (up to where its samples start), to the accuracy the two runs converged
    # to (a first-order residual below 1e-6; the iterates differ only by rounding)
    assert loop_distance(b.stroke.samples, a.stroke.samples) < 1e-6
    # the discrete objective is stationary there (second order in the loops' difference)
    assert b.discrete_value == pytest.approx(2.5**power * a.discrete_value, rel=1e-10)
    assert b.value == pytest.approx(2.5**power * a.value, rel=1e-6)
    assert b.stroke.period == pytest.approx(abs(b.D) / 2.5, rel=1e-12)  # T = D/U
    assert b.stroke.period == pytest.approx(a.stroke.period / 2.5, rel=1e-6)


@pytest.mark.parametrize("objective", ["speed", "distance"])
def test_se2_frame_model_converges(objective):
    """chain3 (SE(2) holonomy for D, its Hessian by differences of the exact gradient): the
    SCP converges to a first-order point inside a box."""
    p = Problem(model="chain3", objective=objective, cost="energy",
                distance=0.05 if objective == "distance" else None,
                polygon=box([-1.5, -1.5], [1.5, 1.5]))
    r = optimize_stroke(p, Stroke.ellipse([0.2, -0.1], [0.5, 0.4], n=16))
    assert r.status is Status.CONVERGED
    assert r.residual < 1e-6
    assert np.all(p.polygon.violation(r.stroke.samples) <= 1e-12)
    if objective == "distance":

        # D = D0 holds for the interpolant's D; the discrete one differs at O(h^2)
        fine = r.stroke.resampled(16 * 16)
        assert float(evaluate("chain3", fine.samples, fine.period).D) == pytest.approx(
            0.05, rel=1e-9)
        assert discrete.displacement("chain3", r.stroke.samples)[0] != pytest.approx(
            0.05, rel=1e-3)


def _fine_numbers(r, model: str = "flapper4", factor: int = 16):
    """An independent evaluation of the returned stroke's interpolant, upsampled."""
    s = r.stroke.resampled(factor * r.stroke.n)
    return evaluate(model, s.samples, s.period)


@pytest.mark.parametrize("objective, cost", [("speed", "torque"), ("speed", "energy"),
                                             ("distance", "torque")])
def test_returned_value_is_the_interpolants(objective, cost):
    """The value reported is the continuous problem's: it equals ``evaluate`` of the stroke
    upsampled 16x to 1e-6 (and of its nodes, the same interpolant, to 1e-9), and the distance
    objective's ``D = D0`` holds for the interpolant to 1e-9."""
    p = Problem(objective=objective, cost=cost,
                distance=1.0 if objective == "distance" else None)
    start = Stroke.ellipse([-0.34, -2.0], [0.45, 0.45], n=32)
    r = optimize_stroke(p, start, options=Options(max_iter=300))
    assert r.status is Status.CONVERGED
    e = _fine_numbers(r)
    C = float(e.W if cost == "torque" else e.E)
    fine_value = C / abs(float(e.D)) if objective == "speed" else C
    assert r.value == pytest.approx(fine_value, rel=1e-6)
    # evaluate of the nodes themselves integrates the same interpolant
    nodes = evaluate("flapper4", r.stroke.samples, r.stroke.period)
    node_value = float(nodes.W if cost == "torque" else nodes.E)
    node_value /= abs(float(nodes.D)) if objective == "speed" else 1
    assert node_value == pytest.approx(fine_value, rel=1e-9)
    if objective == "distance":
        assert float(e.D) == pytest.approx(1.0, rel=1e-9)
    assert float(diamond().violation(r.stroke.resampled(64 * 32).samples).max()) <= 1e-9


def _outside_between_nodes(seed: int, n: int = 16) -> Stroke:
    """A random stroke whose nodes lie inside the diamond but whose interpolant does not:
    a loop hugging two edges, its nodes pushed onto them."""
    rng = np.random.default_rng(seed)
    base = Stroke.ellipse(rng.uniform(-0.3, 0.3, 2), [2.6, 1.4], tilt=rng.uniform(0, 3.0),
                          n=n)
    q = diamond().project(base.samples * 1.02)
    return Stroke(q)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_strokes_inside_only_at_their_nodes_are_never_returned(seed):
    start = _outside_between_nodes(seed)
    poly = diamond()
    assert np.all(poly.violation(start.samples) <= 1e-12)
    assert float(poly.violation(start.resampled(64 * 16).samples).max()) > 1e-5  # premise
    r = optimize_stroke(Problem(objective="speed", cost="energy"), start,
                        options=Options(max_iter=60))
    worst = float(poly.violation(r.stroke.resampled(256 * 16).samples).max())
    assert r.status is Status.INADMISSIBLE or worst <= 1e-9
    assert r.status is not Status.INADMISSIBLE  # and here the corrections succeed


def test_interpolant_violation_finds_the_arcs_maxima():
    """The parabola through a fine sample and its neighbours locates the interpolant's
    maximum outside an edge better than the samples do (against 1024 points per node), on
    an under-resolved discrete optimum whose interpolant leaves the diamond far."""
    from geoflap.optimize.resolution import interpolant_violation

    r = optimize_stroke(Problem(objective="speed"), Stroke.ellipse([0.4, 0.3], [0.6, 0.4],
                                                                   n=24),
                        options=Options(max_iter=100, continuous=False))
    q, poly = np.array(r.stroke.samples), diamond()
    dense = interpolant_violation(poly, q, 1024).max(axis=0)
    rough = (r.stroke.resampled(16 * 24).samples @ poly.G.T - poly.h).max(axis=0)
    est = interpolant_violation(poly, q, 16).max(axis=0)
    out = dense > 0
    assert out.sum() >= 2 and np.all(est >= rough)
    assert np.all(np.abs(est - dense)[out] < np.abs(rough - dense)[out])


@pytest.mark.slow
def test_auto_resolution_refines_until_the_value_settles():
    """``nodes="auto"``: N grows by ``refine_factor`` from the start's, warm-started, until
    the continuous value changes by less than ``rtol``; the changes shrink with N."""
    start = Stroke.ellipse([0.4, 0.3], [0.6, 0.4], n=16)
    r = optimize_stroke(Problem(objective="speed", cost="energy"), start, nodes="auto",
                        options=Options(rtol=1e-3, max_iter=100))
    table = r.resolution
    assert r.status is Status.CONVERGED and len(table) >= 3
    assert [t.nodes for t in table[:3]] == [16, 24, 36]
    assert table[-1].change < 1e-3 <= table[-2].change
    assert r.value == table[-1].value and r.stroke.n == table[-1].nodes
    changes = np.array([t.change for t in table[1:]])
    assert np.all(np.diff(changes) < 0)
    fine = r.stroke.resampled(16 * r.stroke.n)
    assert float(diamond().violation(fine.samples).max()) <= 1e-9

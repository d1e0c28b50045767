"""Convex relaxation (geoflap.relax.program): exact answers for a constant density, the coarea
identities of the level-set code, seeds, and the certified bound against random strokes."""

from __future__ import annotations

import json
import math

import cvxpy as cp
import numpy as np
import pytest
from click.testing import CliRunner
from conftest import ellipse_samples

from geoflap.admissible.region import box, diamond
from geoflap.cli.main import main
from geoflap.dynamics.displacement import net_displacement
from geoflap.relax import (
    Field,
    Relaxation,
    Status,
    as_field,
    build_mesh,
    certified_bound,
    extract_seed,
    model_field,
    seeds,
)
from geoflap.stroke.stroke import Stroke


def constant_field(value: float) -> Field:
    return Field(lambda th: np.full(th.shape[:-1], value), None, f"F = {value}")


def rounded_square(side: float, radius: float) -> tuple[float, float]:
    """Area and perimeter of a square with its corners rounded to circular arcs."""
    return side**2 - (4 - math.pi) * radius**2, 4 * side - 2 * (4 - math.pi) * radius


def cheeger_ratio(side: float) -> float:
    """sup |E| / Per(E) over regions E of a square: the inverse Cheeger constant."""
    return side * (2 - math.sqrt(math.pi)) / (4 - math.pi)


# ------------------------------------------------------------------------------------ mesh
def test_mesh_covers_the_polygon_and_its_operators_are_exact():
    mesh = build_mesh(diamond(), 17)
    assert mesh.areas.min() > 0
    assert mesh.areas.sum() == pytest.approx(diamond().area, rel=1e-12)
    # P1 gradients of a linear function are exact
    u = mesh.nodes @ np.array([0.3, -0.7]) + 1.0
    grad = np.einsum("ki,kid->kd", u[mesh.triangles], mesh.gradients)
    np.testing.assert_allclose(grad, np.broadcast_to([0.3, -0.7], grad.shape), atol=1e-12)
    # the degree-4 rule: integral of x^4 over |x| + |y| <= pi is 4 pi^6 / 30
    total = mesh.integrate(lambda p: p[..., 0] ** 4 + p[..., 0] * p[..., 1] ** 3).sum()
    assert total == pytest.approx(4 * math.pi**6 / 30, rel=1e-12)
    # boundary edges run counter-clockwise along the polygon
    a, b = mesh.nodes[mesh.boundary[:, 0]], mesh.nodes[mesh.boundary[:, 1]]
    assert np.sum(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]) / 2 == pytest.approx(diamond().area)


# ------------------------------------------------------------- constant F, Euclidean length
def test_constant_density_gives_the_rounded_diamond_converging_with_the_grid():
    """max F |E| - mu Per(E) in a square: the square with corners rounded to radius mu/F."""
    F0, mu = 2.0, 0.8
    side = math.pi * math.sqrt(2)
    area, per = rounded_square(side, mu / F0)
    assert F0 * area - mu * per > 0  # beats the empty region
    errors = []
    for grid in (17, 33, 65):
        rel = Relaxation(constant_field(F0), diamond(), grid)
        r = rel.solve(mu)
        assert r.status is Status.OPTIMAL
        h = rel.mesh.h
        assert abs(r.area() - area) < 0.5 * h * per
        assert abs(r.displacement() - F0 * area) < 0.5 * F0 * h * per
        assert abs(r.D - F0 * area) < 0.5 * F0 * h * per
        assert abs(r.perimeter() - per) < 2 * h * per
        errors.append(abs(r.area() - area) + abs(r.perimeter() - per))
    assert errors[2] < errors[1] < errors[0]
    assert errors[2] < 0.25 * errors[0]


def test_radius_scales_as_mu_over_F_and_the_empty_region_wins_past_the_threshold():
    side = 2.0
    rel = Relaxation(constant_field(1.0), box(-1, 1), 41)
    for F0, mu in ((1.0, 0.2), (3.0, 0.9)):  # the same radius 0.2: the same region
        rel_f = rel if F0 == 1.0 else Relaxation(constant_field(F0), box(-1, 1), 41)
        area, _ = rounded_square(side, mu / F0)
        assert rel_f.solve(mu).area() == pytest.approx(area, abs=0.02)
    lam = cheeger_ratio(side)
    assert rel.solve(1.1 * lam).empty
    assert not rel.solve(0.9 * lam).empty


def test_thresholds_agree_and_the_coarea_identities_hold():
    """Every level set of an optimal u is optimal (continuum); on the mesh the levels agree
    to a band of one element, and the averages over levels are exactly D(u) and TV(u)."""
    F0, mu = 2.0, 0.8
    rel = Relaxation(constant_field(F0), diamond(), 33)
    r = rel.solve(mu)
    _, per = rounded_square(math.pi * math.sqrt(2), mu / F0)
    values = [r.displacement(level) for level in (0.1, 0.25, 0.5, 0.75, 0.9)]
    assert max(values) - min(values) < F0 * rel.mesh.h * per
    levels = (np.arange(400) + 0.5) / 400
    assert np.mean([r.displacement(s) for s in levels]) == pytest.approx(r.D, rel=1e-5)
    assert np.mean([r.perimeter(s) for s in levels]) == pytest.approx(r.length, rel=1e-5)


def test_level_loops_are_closed_and_oriented_with_the_region_on_the_left():
    rel = Relaxation(constant_field(1.0), diamond(), 25)
    r = rel.solve(0.3)
    loops = r.loops()
    assert len(loops) == 1
    x, y = loops[0][:, 0], loops[0][:, 1]
    signed = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert signed == pytest.approx(r.area(), rel=1e-9)


def test_cheeger_constant_is_bracketed_and_the_bracket_narrows():
    """Primal (P1) <= exact sup |E|/Per(E) <= dual (RT0, exact margins for constant F)."""
    exact = cheeger_ratio(2.0)
    gaps = []
    for grid in (17, 33):
        b = certified_bound(constant_field(1.0), box(-1, 1), grid)
        assert b.verified
        assert b.ratio_lower <= exact <= b.ratio
        assert b.upper[-1] == 0.0  # -F < 0 everywhere: no region moves backwards
        gaps.append(b.ratio - b.ratio_lower)
    assert gaps[1] < 0.6 * gaps[0]


def test_the_weighted_problem_is_dpp_and_compiles_once():
    rel = Relaxation(constant_field(1.0), box(-1, 1), 17)
    assert rel._weighted.is_dpp() and rel._ratio.is_dpp()
    first = rel.solve(0.2)
    again = rel.solve(0.2)
    np.testing.assert_allclose(first.u, again.u, atol=1e-6)
    assert rel._weighted.compilation_time is not None


def test_fields_and_arguments_are_checked():
    with pytest.raises(ValueError, match="metric must be one of"):
        model_field("flapper4", metric="riemann")
    with pytest.raises(ValueError, match="conflicts"):
        as_field(constant_field(1.0), metric="metric")
    with pytest.raises(ValueError, match="one value per shape"):
        Relaxation(Field(lambda th: np.ones(3)), diamond(), 9)
    rel = Relaxation(constant_field(1.0), diamond(), 9)
    with pytest.raises(ValueError, match="direction must be"):
        rel.solve(0.1, direction=2)
    with pytest.raises(ValueError, match="mu must be"):
        rel.solve(-1.0)
    with pytest.raises(ValueError, match="grid must be"):
        build_mesh(diamond(), 3)
    with pytest.raises(ValueError, match="timing='metric' needs"):
        extract_seed(rel.solve(0.1), timing="metric")
    assert cp.CLARABEL in cp.installed_solvers()


# --------------------------------------------------------------------------------- flapper4
@pytest.fixture(scope="module")
def flapper():
    rel = Relaxation("flapper4", diamond(), 25, refine=1)
    return rel, rel.frontier(3)


def test_flapper_frontier_is_monotone_and_symmetric(flapper):
    _, front = flapper
    for d in (1, -1):
        pts = front.direction(d)  # by decreasing length
        assert all(p.status is Status.OPTIMAL for p in pts)
        D = [d * p.D for p in pts]
        assert all(x > 0 for x in D)
        assert all(a >= b - 1e-9 for a, b in zip(D, D[1:], strict=False))
    # F is odd and the diamond centrally symmetric: both directions agree
    assert front.ratio[1] == pytest.approx(front.ratio[-1], rel=1e-3)


@pytest.mark.slow
def test_seeds_are_admissible_closed_strokes_with_the_region_displacement(flapper):
    _, front = flapper
    count = 0
    for region in front.regions:
        seed = extract_seed(region)
        assert seed is not None
        s = seed.stroke
        assert isinstance(s, Stroke) and s.is_admissible(diamond())
        D = float(net_displacement("flapper4", s.samples))
        assert D == pytest.approx(seed.D, rel=1e-9)
        assert np.sign(D) == region.direction
        assert D == pytest.approx(seed.D_region, rel=0.03)
        assert seed.speed_spread < 1e-3  # constant metric speed
        count += 1
    assert count == len(front.regions)
    assert len(seeds(front)) == count


@pytest.mark.slow
def test_certified_bound_is_never_beaten_by_random_strokes(flapper):
    """D/L of random admissible ellipses (and of the relaxation's own seeds) never exceeds
    the certified sup D/L. (If it did, the discretisation would under-estimate length.)"""
    rel, front = flapper
    b = certified_bound(relaxation=rel)
    assert b.verified
    assert b.ratio_lower <= b.ratio
    assert b.speed_objective == pytest.approx(1.0 / b.ratio**2)
    # the best region's stroke: its actual D/L is a true lower bound, and it runs at constant
    # metric speed, so its E/D at U = 1 is (L/D)^2 and at least the certified minimum
    assert b.optimum_ratio <= b.ratio
    assert b.optimum_speed_objective == pytest.approx(1.0 / b.optimum_ratio**2, rel=1e-3)
    assert b.optimum_speed_objective >= b.speed_objective
    rng = np.random.default_rng(2024)
    poly = diamond()
    best, tried = 0.0, 0
    while tried < 300:
        c = rng.uniform(-2.5, 2.5, 2)
        r = rng.uniform(0.05, 1.6, 2)
        samples = ellipse_samples(c[0], c[1], r[0], r[1], n=128, tilt=rng.uniform(0, np.pi))
        if not np.all(poly.contains(samples)):
            continue
        tried += 1
        s = Stroke(samples)
        ratio = abs(float(net_displacement("flapper4", samples))) / s.length(
            "metric", "flapper4")
        assert ratio <= b.ratio, (c, r, ratio, b.ratio)
        best = max(best, ratio)
    for region in front.regions:
        seed = extract_seed(region)
        assert abs(seed.D) / seed.length <= b.ratio
    assert best < b.ratio


# -------------------------------------------------------------------------------------- CLI
@pytest.mark.slow
def test_cli_writes_frontier_bound_seeds_and_figure(tmp_path):
    out = tmp_path / "relax"
    r = CliRunner().invoke(main, ["relax", "--grid", "13", "--refine", "0", "--mus", "2",
                                  "--out", str(out), "--json"], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert {"frontier", "bound", "seeds"} <= set(data)
    assert all({"mu", "D", "length"} <= set(p) for p in data["frontier"])
    assert data["bound"]["verified"] and data["bound"]["rigorous"]
    assert data["bound"]["speed_objective"] == pytest.approx(
        1.0 / data["bound"]["sup_D_over_L"] ** 2)
    for entry in data["seeds"]:
        s = Stroke.load(entry["file"])
        assert s.is_admissible(diamond())
    assert (out / "relax.png").stat().st_size > 10_000
    text = CliRunner().invoke(main, ["relax", "--grid", "13", "--refine", "0", "--mus", "2",
                                     "--no-bound", "--out", str(out)])
    assert text.exit_code == 0 and "D/L" in text.output
    sampled = CliRunner().invoke(main, ["relax", "--grid", "13", "--refine", "0", "--mus", "2",
                                        "--sampled", "--out", str(out)])
    assert sampled.exit_code == 0 and "per-triangle maxima sampled" in sampled.stdout
    # only the rigorous bound is called certified
    assert "estimated <=" in sampled.stdout and "certified" not in sampled.stdout
    assert "certified <=" in CliRunner().invoke(main, [
        "relax", "--grid", "13", "--refine", "0", "--mus", "1", "--quiet",
        "--out", str(out)]).stdout

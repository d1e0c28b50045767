"""The smooth signed clearance between links: sign, meaning, gradient, linearisation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from geoflap.admissible import (
    CollisionFree,
    clearance_rows,
    collision_free,
    ellipse_clearance,
    ellipse_separation,
    ellipses_overlap_sampled,
    link_clearances,
    link_pairs,
    parse_region,
)
from geoflap.geometry import continuous
from geoflap.model.params import PAPER


def random_pairs(count: int, seed: int):
    rng = np.random.default_rng(seed)
    pose1 = np.column_stack([rng.uniform(0, np.pi, count), np.zeros(count), np.zeros(count)])
    pose2 = np.column_stack([rng.uniform(0, np.pi, count), rng.uniform(-2.5, 2.5, (count, 2))])
    axes1 = np.column_stack([np.ones(count), rng.uniform(0.05, 1.0, count)])
    axes2 = np.column_stack([rng.uniform(0.3, 1.5, count), rng.uniform(0.05, 0.3, count)])
    return pose1, axes1, pose2, axes2


def test_clearance_has_the_sign_of_the_exact_test_and_of_boundary_sampling():
    p1, a1, p2, a2 = random_pairs(3000, 1)
    sigma = ellipse_clearance(p1, a1, p2, a2)
    exact = ellipse_separation(p1, a1, p2, a2)
    clear = np.abs(sigma) > 1e-9
    assert np.array_equal(np.sign(sigma[clear]), np.sign(exact[clear]))
    far = np.abs(sigma) > 1e-3  # the sampled test resolves overlaps of that depth
    sampled = ellipses_overlap_sampled(p1[far], a1[far], p2[far], a2[far])
    assert np.array_equal(sampled, sigma[far] < 0)
    assert 0.2 < np.mean(sigma < 0) < 0.8  # both kinds are present


def test_clearance_is_the_scale_at_which_the_ellipses_touch():
    """Scaling both ellipses about their centres by 1 + sigma makes them touch exactly."""
    p1, a1, p2, a2 = random_pairs(200, 2)
    sigma = ellipse_clearance(p1, a1, p2, a2)
    s = (1 + sigma)[:, None]
    touching = ellipse_separation(p1, a1 * s, p2, a2 * s)
    assert np.max(np.abs(touching)) < 1e-9
    # circles of radius r at distance L: sigma = L / (2 r) - 1
    assert float(ellipse_clearance([0, 0, 0], [0.5, 0.5], [1, 3.0, 4.0], [0.5, 0.5])) == \
        pytest.approx(4.0, rel=1e-13)


def test_clearance_is_invariant_under_rigid_motions():
    p1, a1, p2, a2 = random_pairs(100, 3)
    rot, shift = 0.7, np.array([0.3, -1.1])
    c, s = np.cos(rot), np.sin(rot)
    R = np.array([[c, -s], [s, c]])

    def moved(p):
        return np.column_stack([p[:, 0] + rot, p[:, 1:] @ R.T + shift])

    np.testing.assert_allclose(ellipse_clearance(moved(p1), a1, moved(p2), a2),
                               ellipse_clearance(p1, a1, p2, a2), rtol=1e-10, atol=1e-12)


def test_pair_gradient_against_finite_differences():
    p1, a1, p2, a2 = random_pairs(100, 4)
    _, g = ellipse_clearance(p1, a1, p2, a2, gradient=True)
    h = 1e-6
    for k in range(6):
        dp = np.zeros(6)
        dp[k] = h
        up = ellipse_clearance(p1 + dp[:3], a1, p2 + dp[3:], a2)
        dn = ellipse_clearance(p1 - dp[:3], a1, p2 - dp[3:], a2)
        np.testing.assert_allclose(g[:, k], (up - dn) / (2 * h), rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("model, params, jc", [
    ("flapper4", PAPER, None),
    ("flapper4", dataclasses.replace(PAPER, c=0.05), 0.02),
    ("flapper4", dataclasses.replace(PAPER, b_over_a=0.2), 0.1),
    ("chain3", PAPER, None),
])
def test_link_clearance_gradient_against_finite_differences(model, params, jc):
    """Analytic (envelope theorem + chain kinematics) against central differences."""
    rng = np.random.default_rng(5)
    th = rng.uniform(-3.0, 3.0, (300, 2))
    sig, grad = link_clearances(model, params, th, joint_clearance=jc, gradient=True)
    assert grad.shape == sig.shape + (2,)
    h = 1e-6
    for j in range(2):
        e = np.eye(2)[j] * h
        fd = (link_clearances(model, params, th + e, joint_clearance=jc)
              - link_clearances(model, params, th - e, joint_clearance=jc)) / (2 * h)
        np.testing.assert_allclose(grad[..., j], fd, rtol=1e-6, atol=1e-6)


def test_collision_free_region_agrees_with_the_exact_test():
    rng = np.random.default_rng(6)
    th = rng.uniform(-np.pi, np.pi, (4000, 2))
    region = CollisionFree("flapper4", PAPER)
    sig = region.clearance(th).min(axis=-1)
    exact = collision_free("flapper4", PAPER, th, margin=0.0)
    clear = np.abs(sig) > 1e-9
    assert np.array_equal((sig >= 0)[clear], exact[clear])
    assert np.array_equal(region.violation(th) > 0, sig < 0)
    assert "shrink" in region.violation_unit


def test_flapper_collisions_by_an_independent_test():
    """Every link pair of the flapper at random shapes: the clearance's sign against sampling
    the boundary of one (joint-trimmed) ellipse inside the other."""
    from geoflap.model.registry import get_model

    rng = np.random.default_rng(7)
    th = rng.uniform(-np.pi, np.pi, (600, 2))
    sig = link_clearances("flapper4", PAPER, th)
    poses = get_model("flapper4").frame().module.link_poses(th[:, 0], th[:, 1], PAPER.l)
    a, b, jc = PAPER.a, PAPER.b, PAPER.b
    for k, (i, j) in enumerate(link_pairs("flapper4")):
        p1, p2 = poses[:, i].copy(), poses[:, j].copy()
        ax1 = ax2 = np.broadcast_to([a, b], (len(th), 2))
        if j == i + 1:  # trim as the rule says: joint-side vertex jc from the joint
            u = np.column_stack([np.cos(p1[:, 0]), np.sin(p1[:, 0])])
            ends = [p1[:, 1:] + sign * a * u for sign in (1.0, -1.0)]  # c = 0: the vertices
            near = [np.abs(np.linalg.norm(e - p2[:, 1:], axis=1) - a) for e in ends]
            joint = np.where((near[0] < near[1])[:, None], ends[0], ends[1])
            s = 1 - jc / (2 * a)
            ax1 = ax2 = np.broadcast_to([a * s, b * s], (len(th), 2))
            for p in (p1, p2):
                p[:, 1:] += (1 - s) * a * (p[:, 1:] - joint) / np.linalg.norm(
                    p[:, 1:] - joint, axis=1, keepdims=True)
        deep = np.abs(sig[:, k]) > 1e-3
        sampled = ellipses_overlap_sampled(p1[deep], ax1[deep], p2[deep], ax2[deep])
        assert np.array_equal(sampled, sig[deep, k] < 0), (i, j)


def test_clearance_rows_linearise_the_interpolant():
    """values + J . d predicts the clearance of the perturbed stroke to second order."""
    n = 16
    t = 2 * np.pi * np.arange(n) / n
    nodes = np.stack([0.2 + 0.5 * np.cos(t), 2.2 + 0.4 * np.sin(t)], -1)
    rows = clearance_rows("flapper4", PAPER, nodes, oversampling=3)
    assert rows.values.shape == (3 * n, 6) and rows.jacobian.shape == (3 * n, 6, n, 2)
    np.testing.assert_allclose(rows.values, link_clearances(
        "flapper4", PAPER, continuous.upsample(nodes, 3 * n)), atol=1e-14)
    d = np.random.default_rng(8).normal(size=(n, 2))
    errs = []
    for eps in (1e-2, 5e-3, 2.5e-3):
        new = link_clearances("flapper4", PAPER, continuous.upsample(nodes + eps * d, 3 * n))
        pred = rows.values + eps * np.einsum("pqnk,nk->pq", rows.jacobian, d)
        errs.append(np.abs(new - pred).max())
    order = np.polyfit(np.log([1e-2, 5e-3, 2.5e-3]), np.log(errs), 1)[0]
    assert 1.8 < order < 2.2


def test_parse_region_and_bad_clearance():
    assert isinstance(parse_region("collision-free", "flapper4", PAPER), CollisionFree)
    assert parse_region("hexagon", "flapper4", PAPER).area == pytest.approx(3 * np.pi**2)
    assert parse_region("diamond", "flapper4", PAPER).area == pytest.approx(2 * np.pi**2)
    with pytest.raises(ValueError, match="joint_clearance must satisfy"):
        CollisionFree("flapper4", PAPER, joint_clearance=-0.1)
    with pytest.raises(ValueError, match="oversampling must be"):
        clearance_rows("flapper4", PAPER, np.zeros((8, 2)), oversampling=0)

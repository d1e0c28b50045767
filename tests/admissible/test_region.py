"""Admissible-shape polygons and the exact link-collision test (geoflap.admissible.region)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from scipy.spatial import ConvexHull

from geoflap.admissible.region import (
    Polygon,
    box,
    collision_free,
    collision_free_grid,
    diamond,
    ellipse_separation,
    ellipses_overlap,
    link_pairs,
    link_separations,
    parse_polygon,
    thin_link_set,
)
from geoflap.model.params import LinkParams

PI = math.pi


# -- polygons ------------------------------------------------------------------------------------
def test_diamond_inequalities_vertices_area():
    d = diamond()
    G, h = d.inequalities()
    assert G.shape == (4, 2) and h.shape == (4,)
    np.testing.assert_allclose(np.hypot(G[:, 0], G[:, 1]), 1.0)
    np.testing.assert_allclose(h, PI / math.sqrt(2))
    np.testing.assert_allclose(d.vertices, [(0, -PI), (PI, 0), (0, PI), (-PI, 0)], atol=1e-15)
    assert d.area == pytest.approx(2 * PI**2, rel=1e-14)
    assert diamond(1.5).area == pytest.approx(2 * 1.5**2)
    # CCW: positive cross product at every vertex
    v = d.vertices
    e = np.roll(v, -1, axis=0) - v
    assert np.all(e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
                  > 0)


def test_membership_vectorised_and_on_vertices():
    d = diamond()
    assert np.all(d.contains(d.vertices))  # exactly, tol = 0
    pts = np.array([[0, 0], [PI / 2, PI / 2], [PI / 2 + 1e-9, PI / 2], [-1, -2.1], [3.2, 0]])
    np.testing.assert_array_equal(d.contains(pts), [True, True, False, True, False])
    assert d.contains([PI / 2 + 1e-9, PI / 2], tol=1e-8)
    grid = np.random.default_rng(0).uniform(-4, 4, (3, 5, 2))
    inside = d.contains(grid)
    assert inside.shape == (3, 5)
    np.testing.assert_array_equal(inside, np.abs(grid).sum(-1) <= PI)


def test_thin_link_set_is_the_hexagon():
    hexagon = thin_link_set()
    assert len(hexagon.vertices) == 6
    assert hexagon.area == pytest.approx(3 * PI**2, rel=1e-14)
    pts = np.random.default_rng(1).uniform(-4, 4, (2000, 2))
    expect = (np.abs(pts[:, 0]) <= PI) & (np.abs(pts[:, 1]) <= PI) & (np.abs(pts.sum(-1)) <= PI)
    np.testing.assert_array_equal(hexagon.contains(pts), expect)
    rows = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, -1)]
    same = Polygon.from_inequalities(rows, [PI] * 6)
    np.testing.assert_allclose(same.vertices, hexagon.vertices, atol=1e-14)
    assert thin_link_set().contains(diamond().vertices).all()


def _random_convex(rng, n):
    pts = rng.normal(size=(n, 2)) * rng.uniform(0.5, 3, 2) + rng.normal(size=2)
    return pts[ConvexHull(pts).vertices]


@pytest.mark.parametrize("seed", range(5))
def test_round_trips(seed):
    rng = np.random.default_rng(seed)
    for poly in (diamond(), thin_link_set(), box((-1, -2), (3, 0.5)),
                 Polygon.from_vertices(_random_convex(rng, 30))):
        again = Polygon.from_inequalities(*poly.inequalities())
        np.testing.assert_allclose(again.vertices, poly.vertices, atol=1e-12)
        np.testing.assert_allclose(again.G, poly.G, atol=1e-12)
        np.testing.assert_allclose(again.h, poly.h, atol=1e-12)
        back = Polygon.from_vertices(poly.vertices[::-1])  # clockwise input
        np.testing.assert_allclose(back.vertices, poly.vertices, atol=1e-12)
        # shuffled, scaled rows plus redundant ones give the same polygon
        G, h = poly.inequalities()
        k = rng.uniform(0.1, 10, len(h))
        G2 = np.vstack([G * k[:, None], [[1.0, 0.0], [0.3, -0.7]]])
        h2 = np.concatenate([h * k, [100.0, 50.0]])
        perm = rng.permutation(len(h2))
        again = Polygon.from_inequalities(G2[perm], h2[perm])
        assert len(again.h) == len(h)
        np.testing.assert_allclose(again.vertices, poly.vertices, atol=1e-12)


def test_from_vertices_cleans_closing_and_collinear_vertices():
    square = Polygon.from_vertices([(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)])
    assert len(square.vertices) == 4
    with_mid = Polygon.from_vertices([(0, 0), (0.5, 0), (1, 0), (1, 1), (1, 1), (0, 1)])
    np.testing.assert_allclose(with_mid.vertices, square.vertices)
    np.testing.assert_allclose(square.vertices, box(0, 1).vertices)
    assert square.area == pytest.approx(1.0)


def test_violation_and_margin_are_distances():
    d = diamond()
    pts = np.array([[PI, PI], [0, 0], [2 * PI, 0], [0, -3 * PI], [1, 0.5]])
    np.testing.assert_allclose(d.violation(pts), [PI / math.sqrt(2), 0, PI / math.sqrt(2),
                                                  2 * PI / math.sqrt(2), 0], atol=1e-15)
    np.testing.assert_allclose(d.margin(pts[[1, 4]]),
                               [PI / math.sqrt(2), (PI - 1.5) / math.sqrt(2)], atol=1e-15)
    b = box((0, 0), (1, 2))
    np.testing.assert_allclose(b.violation([[1.5, 1.0], [0.5, -0.25], [0.5, 1.0]]),
                               [0.5, 0.25, 0.0])
    # violation is the distance to the polygon where only one row is violated
    q = np.array([2.0, 2.5])  # nearest diamond point (0.825.., 2.316..) on the edge x + y = pi
    assert d.violation(q) == pytest.approx((q.sum() - PI) / math.sqrt(2))
    np.testing.assert_allclose(d.margin(pts[0]), -d.violation(pts[0]))


def test_arrays_are_read_only_copies():
    verts = np.array([(0.0, 0.0), (2.0, 0.0), (0.0, 1.0)])
    tri = Polygon.from_vertices(verts)
    verts[0] = (5, 5)
    assert tri.vertices[0].tolist() == [0.0, 0.0]
    for arr in (tri.G, tri.h, tri.vertices):
        with pytest.raises(ValueError):
            arr[0] = 1.0
    G, _ = tri.inequalities()
    G[:] = 7.0  # a writable copy
    assert np.all(tri.G != 7.0)


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: Polygon.from_vertices([(0, 0), (1, 0)]), ["at least 3", "2"]),
        (lambda: Polygon.from_vertices([(0, 0), (1, 1), (2, 2)]), ["collinear", "zero area"]),
        (lambda: Polygon.from_vertices([(0, 0), (2, 0), (1, 0.5), (2, 2), (0, 2)]),
         ["convex", "[1.0, 0.5]"]),
        (lambda: Polygon.from_vertices([(0, 0), (1, 0), (0, 1), (1, 1)]), ["in order"]),
        (lambda: Polygon.from_vertices([(0, 0), (2, 0), (1, 1), (3, 1)]), ["convex"]),
        (lambda: Polygon.from_vertices(
            [(math.cos(t), math.sin(t)) for t in 4 * PI / 5 * np.arange(5)]), ["wind", "2"]),
        (lambda: Polygon.from_vertices([(0, 0), (1, np.nan), (0, 1)]), ["finite", "nan"]),
        (lambda: Polygon.from_vertices([0, 1, 2]), ["shape", "(3,)"]),
        (lambda: Polygon.from_inequalities([(1, 0), (-1, 0), (0, 1)], [1, 1, 1]),
         ["unbounded", "(0, -1)"]),
        (lambda: Polygon.from_inequalities([(1, 0), (0, 1)], [1, 1]), ["unbounded", "2"]),
        (lambda: Polygon.from_inequalities([(1, 0), (-1, 0), (0, 1), (0, -1)], [1, -2, 1, 1]),
         ["empty"]),
        (lambda: Polygon.from_inequalities([(1, 0), (-1, 0), (0, 1), (0, -1)], [1, -1, 1, 1]),
         ["zero area"]),
        (lambda: Polygon.from_inequalities([(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)],
                                           [-1, 1, 1, 1, 1]), ["empty", "0 <= -1"]),
        (lambda: Polygon.from_inequalities([(1, 0), (-1, 0), (0, 1)], [1, 1, np.inf]),
         ["finite", "inf"]),
        (lambda: Polygon.from_inequalities([(1, 0), (-1, 0), (0, 1)], [1, 1]), ["shape"]),
        (lambda: diamond(-1.0), ["radius", "-1.0"]),
        (lambda: diamond(float("nan")), ["radius", "nan"]),
        (lambda: box((0, 1), (1, 1)), ["lo < hi", "[0.0, 1.0]", "[1.0, 1.0]"]),
        (lambda: box((0, 1, 2), 3), ["lo", "pair"]),
        (lambda: diamond().contains([1.0, 2.0, 3.0]), ["length 2", "(3,)"]),
        (lambda: diamond().violation([np.nan, 0.0]), ["finite", "nan"]),
    ],
)
def test_errors_name_the_bad_value(call, words):
    with pytest.raises(ValueError) as info:
        call()
    for w in words:
        assert w in str(info.value), (w, str(info.value))


def test_direct_constructor_checks_consistency():
    d = diamond()
    with pytest.raises(ValueError, match="row i"):
        Polygon(d.G, d.h, np.roll(d.vertices, 1, axis=0))
    with pytest.raises(ValueError, match="from_vertices"):
        Polygon(d.G[::-1], d.h, d.vertices[::-1])
    same = Polygon(2 * d.G, 2 * d.h, d.vertices)  # rows are normalised
    np.testing.assert_allclose(same.G, d.G)


def test_parse_polygon_forms_and_errors():
    np.testing.assert_allclose(parse_polygon("diamond").vertices, diamond().vertices)
    np.testing.assert_allclose(parse_polygon("diamond:2.5").vertices, diamond(2.5).vertices)
    np.testing.assert_allclose(parse_polygon(" Diamond : pi/2 ").vertices,
                               diamond(PI / 2).vertices)
    np.testing.assert_allclose(parse_polygon("thin").vertices, thin_link_set().vertices)
    np.testing.assert_allclose(parse_polygon("box:-pi/2,-1,0.5pi,2*pi/3").vertices,
                               box((-PI / 2, -1), (PI / 2, 2 * PI / 3)).vertices)
    tri = parse_polygon("vertices:0,0;1,0;0,1e-1;")
    np.testing.assert_allclose(tri.vertices, [(0, 0), (1, 0), (0, 0.1)])
    for bad, words in [("circle", ["'circle'", "diamond:R", "box:lo1,lo2,hi1,hi2",
                                   "vertices:x1,y1;x2,y2"]),
                       ("diamond:", ["allowed forms"]),
                       ("thin:3", ["allowed forms"]),
                       ("box:1,2,3", ["4 numbers", "3"]),
                       ("diamond:two", ["'two'", "allowed forms"]),
                       ("vertices:0,0;1;0,1", ["'1'", "x,y"]),
                       ("vertices:0,0;1,1;2,2", ["collinear"])]:
        with pytest.raises(ValueError) as info:
            parse_polygon(bad)
        for w in words:
            assert w in str(info.value), (w, str(info.value))


# -- exact ellipse overlap -----------------------------------------------------------------------
def _shape(phi, a, b):
    c, s = math.cos(phi), math.sin(phi)
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag([a * a, b * b]) @ R.T


def _conic(pose, axes):
    M = np.linalg.inv(_shape(pose[0], *axes))
    c = np.asarray(pose[1:3])
    C = np.zeros((3, 3))
    C[:2, :2], C[:2, 2], C[2, :2], C[2, 2] = M, -M @ c, -M @ c, c @ M @ c - 1
    return C


def _boundary(pose, axes, scale, n):
    t = np.linspace(0, 2 * PI, n, endpoint=False)
    c, s = math.cos(pose[0]), math.sin(pose[0])
    x, y = scale * axes[0] * np.cos(t), scale * axes[1] * np.sin(t)
    return np.stack([pose[1] + c * x - s * y, pose[2] + s * x + c * y], axis=-1)


def _inside(pts, pose, axes, scale):
    d = pts - np.asarray(pose[1:3])
    Minv = np.linalg.inv(_shape(pose[0], scale * axes[0], scale * axes[1]))
    return np.einsum("...i,ij,...j->...", d, Minv, d) < 1


def _brute_overlap(e1, e2, scale=1.0, n=20000):
    """Sampling: a boundary point of one strictly inside the other, or nesting."""
    (p1, ax1), (p2, ax2) = e1, e2
    return bool(np.any(_inside(_boundary(p1, ax1, scale, n), p2, ax2, scale))
                or np.any(_inside(_boundary(p2, ax2, scale, n), p1, ax1, scale))
                or _inside(np.asarray(p1[1:3]), p2, ax2, scale)
                or _inside(np.asarray(p2[1:3]), p1, ax1, scale))


def _random_pairs(rng, n):
    pairs = []
    for k in range(n):
        a1, a2 = rng.uniform(0.2, 2, 2)
        ax1 = (a1, a1 * rng.uniform(0.02, 1))
        ax2 = (a2, a2 * rng.uniform(0.02, 1))
        p1 = (rng.uniform(-PI, PI), *rng.normal(size=2))
        if k % 6 == 0:  # nested: a smaller ellipse near the centre of the first
            ax2 = (0.3 * ax1[1], 0.2 * ax1[1])
            p2 = (rng.uniform(-PI, PI), p1[1] + 0.1 * ax1[1], p1[2])
        else:
            r, w = rng.uniform(0, 1.2 * (a1 + a2)), rng.uniform(-PI, PI)
            p2 = (rng.uniform(-PI, PI), p1[1] + r * math.cos(w), p1[2] + r * math.sin(w))
        pairs.append(((p1, ax1), (p2, ax2)))
    return pairs


def _distinct_real_roots(lam, sign):
    lam = lam[np.isfinite(lam)]
    real = lam[np.abs(lam.imag) <= 1e-7 * (1 + np.abs(lam))].real
    real = np.sort(real[sign * real > 0])
    return len(real) >= 2 and np.max(np.diff(real)) > 1e-6 * (1 + np.max(np.abs(real)))


def test_exact_overlap_matches_brute_force_on_random_pairs():
    rng = np.random.default_rng(7)
    eta = 1e-2
    counts = {"overlap": 0, "disjoint": 0, "ambiguous": 0}
    for e1, e2 in _random_pairs(rng, 60):
        sure_overlap = _brute_overlap(e1, e2, 1 - eta)  # a certificate: true overlap
        sure_disjoint = not _brute_overlap(e1, e2, 1 + eta)
        if not (sure_overlap or sure_disjoint):
            counts["ambiguous"] += 1
            continue
        exact = bool(ellipses_overlap(e1[0], e1[1], e2[0], e2[1]))
        assert exact == sure_overlap == _brute_overlap(e1, e2), (e1, e2)
        counts["overlap" if exact else "disjoint"] += 1
        # the same statement through the conics' characteristic polynomial, both conventions:
        # disjoint iff det(lambda C1 - C2) has two distinct negative roots, iff
        # det(lambda C1 + C2) has two distinct positive roots
        C1, C2 = _conic(*e1), _conic(*e2)
        assert _distinct_real_roots(scipy.linalg.eigvals(C2, C1), -1) == (not exact)
        assert _distinct_real_roots(scipy.linalg.eigvals(-C2, C1), +1) == (not exact)
        # symmetric in the two ellipses
        assert bool(ellipses_overlap(e2[0], e2[1], e1[0], e1[1])) == exact
    assert counts["overlap"] >= 15 and counts["disjoint"] >= 15 and counts["ambiguous"] <= 6


def _support(S, n):
    return S @ n / math.sqrt(n @ S @ n)


@pytest.mark.parametrize("thin", [False, True])
@pytest.mark.parametrize("eps", [1e-6, -1e-6])
def test_near_tangent_pairs_both_signs(eps, thin):
    # Place E2 at c1 + (1 + eps) (s1(n) + s2(n)), s_i the support points of the centred
    # ellipses for the normal n: eps = 0 touches, eps > 0 is separated, eps < 0 overlaps.
    rng = np.random.default_rng(3 if thin else 4)
    for _ in range(40):
        ax1 = (1.0, 1e-3 if thin else rng.uniform(0.05, 1))
        ax2 = (rng.uniform(0.3, 2), 0.0)
        ax2 = (ax2[0], ax2[0] * (1e-3 if thin else rng.uniform(0.05, 1)))
        phi1, phi2, w = rng.uniform(-PI, PI, 3)
        n = np.array([math.cos(w), math.sin(w)])
        p = _support(_shape(phi1, *ax1), n) + _support(_shape(phi2, *ax2), n)
        c1 = rng.normal(size=2)
        c2 = c1 + (1 + eps) * p
        delta = ellipse_separation((phi1, *c1), ax1, (phi2, *c2), ax2)
        assert (delta > 0) == (eps > 0), (eps, delta)
        touch = ellipse_separation((phi1, *c1), ax1, (phi2, *(c1 + p)), ax2)
        assert abs(touch) < 1e-8


def test_separation_of_circles_and_nesting():
    # two unit circles at gap g: Delta = g + g^2 / 4
    for g in (0.5, 1e-4, 0.0, -0.3):
        delta = ellipse_separation((0, 0, 0), (1, 1), (0.3, 2 + g, 0), (1, 1))
        assert delta == pytest.approx(g + g * g / 4, abs=1e-14)
    # concentric, nested and crossing ellipses all overlap
    assert ellipses_overlap((0, 0, 0), (2, 1), (0.4, 0.1, 0), (0.5, 0.2))
    assert ellipses_overlap((0, 0, 0), (2, 0.1), (PI / 2, 0, 0), (2, 0.1))
    # margin: both shrunk by 1 - margin about their centres
    assert ellipses_overlap((0, 0, 0), (1, 1), (0, 1.99, 0), (1, 1))
    assert not ellipses_overlap((0, 0, 0), (1, 1), (0, 1.99, 0), (1, 1), margin=0.01)
    with pytest.raises(ValueError, match="margin"):
        ellipse_separation((0, 0, 0), (1, 1), (0, 3, 0), (1, 1), margin=1.5)
    with pytest.raises(ValueError, match="positive"):
        ellipse_separation((0, 0, 0), (1, 0), (0, 3, 0), (1, 1))


# -- links of the models -------------------------------------------------------------------------
def _fold_limit(params, index, **kw):
    """Largest bend of theta_index (the other angle 0) without collision, by bisection."""
    lo, hi = 0.0, PI
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        th = (mid, 0.0) if index == 0 else (0.0, mid)
        lo, hi = (mid, hi) if collision_free("flapper4", params, th, **kw) else (lo, mid)
    return lo


def test_adjacent_links_with_c0_overlap_in_a_lens_at_the_joint():
    # c = 0: the joint tangents cross when bent, so the raw ellipses overlap for any bend;
    # checked by sampling the bisector chord of predicted length (module docstring).
    a, b = 1.0, 0.1
    for psi in (1e-3, 0.1, 1.0, 2.5):
        e1 = ((0.0, -a, 0.0), (a, b))
        e2 = ((psi, a * math.cos(psi), a * math.sin(psi)), (a, b))
        assert ellipses_overlap(*e1, *e2)
        chord = 2 * a * math.sin(psi / 2) / (math.sin(psi / 2) ** 2
                                             + (a / b) ** 2 * math.cos(psi / 2) ** 2)
        w = (PI + psi) / 2  # interior bisector of the joint angle
        pt = 0.999 * chord * np.array([math.cos(w), math.sin(w)])
        out = 1.001 * chord * np.array([math.cos(w), math.sin(w)])
        assert _inside(pt, *e1, 1.0) and _inside(pt, *e2, 1.0)
        assert not _inside(out, *e1, 1.0)
    straight = ellipse_separation((0, -a, 0), (a, b), (0, a, 0), (a, b))
    assert abs(straight) < 1e-12  # tangent at the joint
    params = LinkParams(b_over_a=0.1)
    assert collision_free("flapper4", params, (0.0, 0.0), joint_clearance=0.0)
    assert not collision_free("flapper4", params, (0.01, 0.0), joint_clearance=0.0)
    # with the default clearance (b) the fold limit is a measured 2.723 rad (156.0 deg)
    assert _fold_limit(params, 0) == pytest.approx(2.72296, abs=1e-4)
    assert _fold_limit(params, 1) == pytest.approx(2.72296, abs=1e-4)


def test_adjacent_links_with_positive_gap_do_not_touch_until_folded():
    for c, limit in ((0.05, 2.5361), (0.1, 2.7119)):
        params = LinkParams(b_over_a=0.1, c=c)
        th = np.stack(np.meshgrid(*(np.linspace(-0.95 * limit, 0.95 * limit, 41),) * 2), -1)
        sep = link_separations("flapper4", params, th, joint_clearance=0.0)
        adjacent = [k for k, (i, j) in enumerate(link_pairs("flapper4")) if j == i + 1]
        assert np.all(sep[..., adjacent] > 0)
        # straight chain: gap 2c between the tips
        straight = link_separations("flapper4", params, (0.0, 0.0), joint_clearance=0.0)
        assert np.all(straight[adjacent] > 0)
        # the clearance rule is inactive when c >= joint_clearance
        np.testing.assert_array_equal(
            sep, link_separations("flapper4", params, th, joint_clearance=c))
        assert _fold_limit(params, 0, joint_clearance=0.0) == pytest.approx(limit, abs=1e-3)
        assert not collision_free("flapper4", params, (limit + 0.01, 0.0), joint_clearance=0)


def _brute_links(params, theta, clearance):
    """Sampling check of collision_free on the ellipses collision_free is meant to test."""
    from geoflap.model.registry import get_model

    poses = get_model("flapper4").frame().module.link_poses(*theta, params.l)
    a, b, l = params.a, params.b, params.l
    cut = max(clearance - params.c, 0.0)
    for i, j in link_pairs("flapper4"):
        p1, p2 = np.array(poses[i]), np.array(poses[j])
        ax1 = ax2 = (a, b)
        if j == i + 1:
            u1, u2 = (np.array([math.cos(p[0]), math.sin(p[0])]) for p in (p1, p2))
            s1, s2 = min(((s, t) for s in (1, -1) for t in (1, -1)), key=lambda st: np.hypot(
                *(p1[1:3] + st[0] * l * u1 - p2[1:3] - st[1] * l * u2)))
            p1[1:3] -= cut / 2 * s1 * u1  # shrink about the far vertex: the centre moves
            p2[1:3] -= cut / 2 * s2 * u2  # away from the joint by cut / 2
            ax1 = ax2 = (a - cut / 2, b * (a - cut / 2) / a)
        if _brute_overlap((p1, ax1), (p2, ax2), n=4000):
            return False
    return True


def test_flapper_collisions_match_sampling():
    params = LinkParams(b_over_a=0.1)
    rng = np.random.default_rng(11)
    shapes = rng.uniform(-PI, PI, (40, 2))
    exact = collision_free("flapper4", params, shapes)
    agree = [exact[k] == _brute_links(params, shapes[k], params.b) for k in range(len(shapes))]
    assert sum(agree) >= len(shapes) - 1  # sampling may miss a sliver of overlap
    assert 5 <= exact.sum() <= 35


def test_thin_links_reproduce_the_hexagon():
    params = LinkParams(b_over_a=1e-3)
    T1, T2, mask = collision_free_grid("flapper4", params, n=201)
    th = np.stack([T1, T2], -1)
    hexagon = thin_link_set()
    inside = hexagon.contains(th)
    # nothing outside the hexagon is free (grid points on its edges may go either way)
    assert not np.any(mask & ~hexagon.contains(th, tol=1e-12))
    differ = mask != inside
    # disagreement only within a band of width ~sqrt(2 b / a) = 0.045 along the edges
    assert np.all(np.abs(hexagon.margin(th[differ])) < 0.05)
    assert differ.mean() < 0.03
    assert _fold_limit(params, 0) == pytest.approx(PI - math.sqrt(2e-3), abs=2e-3)


def test_finite_width_set_between_diamond_and_hexagon():
    params = LinkParams(b_over_a=0.1)
    T1, T2, mask = collision_free_grid("flapper4", params, n=241)
    th = np.stack([T1, T2], -1)
    assert not np.any(mask & ~thin_link_set().contains(th, tol=1e-12))
    margin = diamond().margin(th)
    lost = ~mask & (margin >= 0)
    # the diamond minus a band of width 0.30 is free; the band is set by folding at the
    # vertices (fold limit 2.723 rad, diamond margin (pi - 2.723)/sqrt 2 = 0.296)
    assert np.all(mask[margin > 0.30])
    assert 0.25 < margin[lost].max() < 0.30
    cell = (2 * PI / 240) ** 2
    assert lost.sum() * cell / PI**2 == pytest.approx(0.073, abs=0.01)
    assert mask.sum() * cell / PI**2 == pytest.approx(2.465, abs=0.03)
    assert diamond(2.72).contains(th[~mask]).sum() == 0


def test_grid_layout_and_other_model():
    T1, T2, mask = collision_free_grid("flapper4", LinkParams(), n=5, box=(-1.0, 1.0))
    assert T1.shape == T2.shape == mask.shape == (5, 5)
    np.testing.assert_allclose(T1[0], np.linspace(-1, 1, 5))
    np.testing.assert_allclose(T2[:, 0], np.linspace(-1, 1, 5))
    assert mask.all()
    params = LinkParams(b_over_a=0.1)
    assert collision_free("chain3", params, (0.0, 0.0))
    assert not collision_free("chain3", params, (3.0, 0.0))
    np.testing.assert_array_equal(collision_free("chain3", params, np.zeros((2, 3, 2))),
                                  np.ones((2, 3), bool))
    with pytest.raises(ValueError, match="n must be"):
        collision_free_grid("flapper4", params, n=1)
    with pytest.raises(ValueError, match="joint_clearance"):
        collision_free("flapper4", params, (0.0, 0.0), joint_clearance=-1.0)
    with pytest.raises(ValueError, match="theta"):
        collision_free("flapper4", params, (0.0, np.nan))


@pytest.mark.parametrize("poly", [diamond(), box([-1, -2], [2, 0.5]), thin_link_set()])
def test_projection_is_the_nearest_admissible_point(poly):
    """Inside points stay; outside points land on the polygon with ``(x - p).(y - p) <= 0``
    for every vertex ``y`` (the variational inequality of the projection onto a convex set)."""
    x = np.random.default_rng(11).uniform(-5, 5, (400, 2))
    p = poly.project(x)
    assert np.all(poly.violation(p) <= 1e-12)
    inside = poly.contains(x)
    np.testing.assert_array_equal(p[inside], x[inside])
    gap = np.einsum("pi,pvi->pv", x - p, poly.vertices[None] - p[:, None])
    assert np.all(gap[~inside] <= 1e-12 * np.abs(x).max() ** 2)
    assert np.all(np.abs(poly.margin(p[~inside])) <= 1e-12)  # on the boundary

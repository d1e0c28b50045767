"""Interval arithmetic (geoflap.relax.interval) against mpmath's, the generated polynomial pieces
against the float pipeline, and the per-triangle enclosures against dense samples."""

from __future__ import annotations

import mpmath
import numpy as np
import pytest

from geoflap.admissible.region import diamond
from geoflap.geometry.local_connection import forward_curvature
from geoflap.geometry.reduction import reduce
from geoflap.model.params import PAPER
from geoflap.model.registry import get_model
from geoflap.relax import interval
from geoflap.relax.bound import certified_bound
from geoflap.relax.interval import Interval
from geoflap.relax.mesh import build_mesh, sub_lattice, triangle_enclosures
from geoflap.relax.program import Field, Relaxation, model_field

RNG = np.random.default_rng(7)


def _random_intervals(n: int, scale: float = 3.0) -> Interval:
    a, b = RNG.uniform(-scale, scale, (2, n))
    w = RNG.uniform(0.0, 1.0, n) ** 3  # many narrow ones, some wide
    return Interval(np.minimum(a, b), np.minimum(a, b) + w * np.abs(a - b))


def _mp(x: Interval, k: int):
    return mpmath.iv.mpf([float(x.lo[k]), float(x.hi[k])])


def _mp_reference(op: str, a, b):
    if op == "add":
        return a + b
    if op == "sub":
        return a - b
    if op == "mul":
        return a * b
    if op == "div":
        return a / b
    if op in ("pow2", "pow3"):
        return a ** int(op[-1])
    if op == "pow-2":
        return (a + 3.1) ** -2
    if op in ("cos", "sin"):
        return getattr(mpmath.iv, op)(a)
    return a * mpmath.iv.mpf(1) / 3  # const: x times the float 1/3


@pytest.mark.parametrize("op", ["add", "sub", "mul", "div", "pow2", "pow3", "pow-2", "cos",
                                "sin", "const"])
def test_interval_operations_contain_mpmath_iv(op):
    """Every result contains mpmath.iv's (rigorous, outward-rounded) enclosure of the same
    operation, and is no wider than it by more than a few ulps (plus, for cos and sin, the
    extremum margin)."""
    n = 300
    x, y = _random_intervals(n), _random_intervals(n)
    if op == "div":
        y = Interval(y.lo + 3.1, y.hi + 3.1)  # in [0.1, 6.1], away from 0
    ours = {"add": lambda: x + y, "sub": lambda: x - y, "mul": lambda: x * y,
            "div": lambda: x / y, "pow2": lambda: x**2, "pow3": lambda: x**3,
            "pow-2": lambda: Interval(x.lo + 3.1, x.hi + 3.1) ** -2.0,
            "cos": lambda: interval.cos(x), "sin": lambda: interval.sin(x),
            "const": lambda: 1.0 / 3.0 * x}[op]()
    for k in range(n):
        ref = _mp_reference(op, _mp(x, k), _mp(y, k))
        lo, hi = float(ref.a), float(ref.b)
        assert ours.lo[k] <= lo and ours.hi[k] >= hi, (op, k, ours.lo[k], ours.hi[k], lo, hi)
        slack = 1e-14 * (1.0 + abs(lo) + abs(hi))
        assert ours.lo[k] >= lo - slack and ours.hi[k] <= hi + slack, (op, k)


def test_pow_of_an_interval_across_zero_is_not_negative():
    x = Interval(np.array([-1.0, -2.0]), np.array([2.0, -1.0]))
    sq = x**2
    assert -1e-300 <= sq.lo[0] <= 0.0 and sq.hi[0] >= 4.0
    assert sq.lo[1] <= 1.0 <= sq.lo[1] + 1e-14 and sq.hi[1] >= 4.0
    assert np.all(np.isinf((Interval(np.array([-1.0]), np.array([1.0])) ** -2).hi))


def test_products_with_infinite_ends_stay_valid():
    """0 * inf is NaN in floating point; the product's enclosure is then the whole line, and
    the reciprocal of an interval around 0 is too."""
    whole = Interval(np.array([-1.0]), np.array([1.0])).reciprocal()
    assert whole.lo[0] == -np.inf and whole.hi[0] == np.inf
    p = Interval(np.array([0.0]), np.array([2.0])) * whole
    assert p.lo[0] == -np.inf and p.hi[0] == np.inf
    s = whole - whole
    assert s.lo[0] == -np.inf and s.hi[0] == np.inf


def test_bad_intervals_are_named():
    with pytest.raises(ValueError, match="lo <= hi"):
        Interval(np.array([1.0]), np.array([0.0]))
    with pytest.raises(ValueError, match="powers must be integers"):
        Interval(np.array([1.0])) ** 0.5


def test_generated_pieces_match_the_float_pipeline():
    """flapper4: -N/q^2 is the forward curvature F, P/R is M/det M, and the emitted gradients
    are the derivatives (central differences)."""
    m = get_model("flapper4")
    fr, _ = m.forward_frame()
    terms = fr.module.curvature_metric_terms
    theta = RNG.uniform(-1.5, 1.5, (200, 2))
    out = terms(theta[:, 0], theta[:, 1], *PAPER.symbols())
    N, q, R = out[0], out[3], out[15]
    F = forward_curvature(m, theta, PAPER)
    np.testing.assert_allclose(-N / q**2, F, rtol=1e-12, atol=1e-12 * np.abs(F).max())
    M = reduce(m, theta, PAPER).M
    Q = M / np.linalg.det(M)[:, None, None]
    for k, (a, b) in zip((6, 9, 12), ((0, 0), (0, 1), (1, 1)), strict=True):
        np.testing.assert_allclose(out[k] / R, Q[:, a, b], rtol=1e-11)
    h = 1e-6
    for j in (0, 1):
        e = np.zeros(2)
        e[j] = h
        up = terms(*(theta + e).T, *PAPER.symbols())
        dn = terms(*(theta - e).T, *PAPER.symbols())
        for k in range(0, 18, 3):
            fd = (up[k] - dn[k]) / (2 * h)
            assert np.max(np.abs(fd - out[k + 1 + j])) <= 1e-7 * (1 + np.abs(out[k]).max())


def test_triangle_enclosures_contain_dense_samples():
    """On a coarse diamond mesh: F at 91 points of every triangle lies in [-Fbar_-, Fbar_+],
    and M/det M there is at most (1 + eta_T) M_T/det M_T (as quadratic forms)."""
    field = model_field("flapper4")
    mesh = build_mesh(diamond(), 9)
    tb = triangle_enclosures(mesh, field, split=4)
    bary, _ = sub_lattice(12)
    pts = np.einsum("pi,tid->tpd", bary, mesh.corners)
    F = field.F(pts)
    assert np.all(F.max(axis=1) <= tb.f_pos) and np.all(-F.min(axis=1) <= tb.f_neg)
    Ms = field.M(pts)
    Qs = Ms / np.linalg.det(Ms)[..., None, None]
    CtC = np.einsum("tji,tjk->tik", tb.C, tb.C)  # (1 + eta) M_T/det M_T
    gap = np.linalg.eigvalsh(CtC[:, None] - Qs)[..., 0]
    assert np.all(gap >= -1e-12 * np.abs(CtC).max())
    assert np.all(tb.eta >= 0) and np.all(np.isfinite(tb.eta))


def test_enclosures_tighten_with_the_split():
    field = model_field("flapper4")
    mesh = build_mesh(diamond(), 9)
    coarse, fine = triangle_enclosures(mesh, field, 2), triangle_enclosures(mesh, field, 6)
    assert np.median(fine.eta) < np.median(coarse.eta)
    assert np.median(fine.osc) < np.median(coarse.osc)


def test_certified_bound_says_whether_it_is_rigorous():
    rel = Relaxation("flapper4", None, 9, refine=0)
    assert certified_bound(relaxation=rel).rigorous
    assert not certified_bound(relaxation=rel, rigorous=False).rigorous
    custom = Field(lambda th: np.full(th.shape[:-1], 1.0), None, "F = 1")
    crel = Relaxation(custom, None, 9, refine=0)
    assert not certified_bound(relaxation=crel).rigorous
    with pytest.raises(ValueError, match="needs an interval enclosure of the field 'F = 1'"):
        certified_bound(relaxation=crel, rigorous=True)


def test_interval_check_of_the_dual_agrees_with_the_float_check():
    """The a posteriori check in interval arithmetic gives the float check's bound, rounded
    up by at most 1e-8 relative, and refuses a metric factor that is too small."""
    from dataclasses import replace

    from geoflap.relax.bound import _Dual

    rel = Relaxation("flapper4", None, 9, refine=0)
    tb = triangle_enclosures(rel.mesh, rel.field, 4)
    dual = _Dual(rel.mesh, tb.C, rel.solver, rel.solver_options)
    plain, ok_plain, _ = dual.bound(tb.f_pos)
    proved, ok_proved, _ = dual.bound(tb.f_pos, tb)
    assert ok_plain and ok_proved
    assert plain <= proved <= plain * (1 + 1e-8)
    small = replace(tb, C=0.9 * tb.C)
    up, ok, _ = _Dual(rel.mesh, small.C, rel.solver, rel.solver_options).bound(small.f_pos,
                                                                               small)
    assert not ok and up == np.inf

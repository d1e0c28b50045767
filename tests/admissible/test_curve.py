"""Admissibility of the whole interpolant (not only its samples), for polygons and the
collision-free set."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from geoflap.admissible import CollisionFree, diamond, thin_link_set
from geoflap.dynamics.efficiency import evaluate
from geoflap.geometry import continuous, fourier
from geoflap.model.params import PAPER


def wiggly_strokes(count: int, n: int, seed: int) -> np.ndarray:
    """Loops touching the diamond's edge at a sample, with sizeable harmonics up to N/2
    (Nyquist included)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / n
    m = np.arange(1, n // 2 + 1)
    out = []
    for _ in range(count):
        amp = 0.35 * 0.8 ** (m - 1)
        a, b = rng.normal(size=(2, m.size, 2)) * amp[:, None]
        ph = 2 * np.pi * np.outer(t, m)
        base = np.stack([1.3 * np.cos(2 * np.pi * t), 1.3 * np.sin(2 * np.pi * t)], -1)
        loop = rng.uniform(-0.2, 0.2, 2) + base + np.cos(ph) @ a + np.sin(ph) @ b
        # scaled about the origin so its farthest sample sits just inside the edge
        out.append(loop * (np.pi - 1e-7) / np.abs(loop).sum(axis=-1).max())
    return np.array(out)


def true_max(poly, samples: np.ndarray) -> float:
    """Largest edge excess of the interpolant by dense sampling (64x) then bounded Brent."""
    n = samples.shape[0]
    p = 64 * n
    t = np.arange(p) / p
    pts = fourier.interpolate(samples, t)
    best = -np.inf
    for g, h in zip(poly.G, poly.h, strict=True):
        f = pts @ g - h
        j = int(np.argmax(f))
        res = minimize_scalar(lambda u, g=g, h=h: -(fourier.interpolate(samples, [u]) @ g - h)[0],
                              bounds=((j - 1) / p, (j + 1) / p), method="bounded",
                              options={"xatol": 1e-12})
        best = max(best, f[j], -res.fun)
    return max(best, 0.0)


@pytest.mark.parametrize("n", [16, 24, 33])
def test_nodes_inside_but_curve_outside_is_inadmissible(n):
    """The issue's check: strokes whose samples satisfy the polygon but whose interpolant
    leaves it are reported inadmissible, with the interpolant's largest excess (to 1e-9)."""
    poly = diamond()
    found = 0
    for s in wiggly_strokes(20, n, n):
        nodes_inside = poly.violation(s).max() == 0.0
        v = float(poly.curve_violation(s))
        exact = true_max(poly, s)
        assert v <= exact + 1e-12
        assert v == pytest.approx(exact, abs=1e-9)
        if nodes_inside and exact > 1e-6:
            found += 1
            e = evaluate("flapper4", s, polygon=poly)
            assert not bool(e.admissible)
            assert float(e.max_violation) == pytest.approx(exact, abs=1e-9)
    assert found >= 10  # the sample really contains such strokes


def test_curve_violation_is_exact_for_an_ellipse():
    """Centre c, radii r: the largest L1 excess of the ellipse is known in closed form."""
    t = 2 * np.pi * np.arange(32) / 32
    c, r = np.array([1.0, 0.9]), np.array([1.2, 0.9])
    s = c + np.stack([r[0] * np.cos(t), r[1] * np.sin(t)], -1)
    expect = (c.sum() + np.hypot(*r) - np.pi) / np.sqrt(2)  # max of x + y over the ellipse
    assert float(diamond().curve_violation(s)) == pytest.approx(expect, abs=1e-12)
    assert float(diamond().violation(s).max()) < expect - 1e-4  # the samples miss it


def test_strokes_well_inside_cost_nothing_more_and_report_zero():
    t = 2 * np.pi * np.arange(64) / 64
    s = np.stack([0.5 * np.cos(t), 0.4 * np.sin(t)], -1)
    assert float(diamond().curve_violation(s)) == 0.0
    assert float(thin_link_set().curve_violation(s)) == 0.0
    assert "sqrt 2" in diamond().violation_unit


def test_collision_free_curve_violation_matches_dense_sampling():
    """The clearance minimum over the interpolant: grid + golden section against 64x."""
    region = CollisionFree("flapper4", PAPER)
    rng = np.random.default_rng(3)
    n = 24
    t = np.arange(n) / n
    for _ in range(4):
        c = np.array([rng.uniform(-0.3, 0.3), rng.uniform(2.0, 2.4)])
        r = rng.uniform(0.2, 0.6, 2)
        s = c + np.stack([r[0] * np.cos(2 * np.pi * t), r[1] * np.sin(2 * np.pi * t)], -1)
        sig, when = region.curve_min_clearance(s)
        dense = region.clearance(continuous.upsample(s, 64 * 8 * n)).min()
        assert float(sig) <= dense + 1e-12
        assert float(sig) == pytest.approx(dense, abs=1e-9)
        at = fourier.interpolate(s, [float(when)])
        assert region.clearance(at).min() == pytest.approx(float(sig), abs=1e-12)
        e = evaluate("flapper4", s, polygon=region)
        assert bool(e.admissible) == (float(sig) >= 0)
        assert float(e.max_violation) == pytest.approx(max(-float(sig), 0.0), abs=1e-15)


def test_curve_rows_and_margin_prove_admissibility():
    """The linear rows at 4N points equal the edge functions there; tightened by the margin
    they imply the whole curve is inside."""
    poly = diamond()
    for s in wiggly_strokes(10, 16, 7):
        A, b = poly.curve_rows(16, 4)
        lhs = np.einsum("rnk,nk->r", A, s) - b
        fine = continuous.upsample(s, 64)
        np.testing.assert_allclose(lhs.reshape(64, 4), fine @ poly.G.T - poly.h, atol=1e-12)
        margin = float(poly.curve_margin(s, 64))
        assert true_max(poly, s) <= max(lhs.max() + margin, 0.0) + 1e-12
    with pytest.raises(ValueError, match="oversampling must be"):
        poly.curve_rows(16, 0)

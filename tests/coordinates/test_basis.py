"""The Legendre basis: derivatives against finite differences, orthogonality, indexing."""

from __future__ import annotations

import numpy as np

from geoflap.coordinates.basis import LegendreBasis, legendre_table
from geoflap.coordinates.domain import Box


def test_table_matches_numpy_legendre():
    u = np.linspace(-1, 1, 7)
    P, D, D2 = legendre_table(u, 9)
    for m in range(10):
        c = np.zeros(m + 1)
        c[m] = 1
        leg = np.polynomial.Legendre(c)
        np.testing.assert_allclose(P[:, m], leg(u), atol=1e-13)
        np.testing.assert_allclose(D[:, m], leg.deriv()(u), atol=1e-11)
        np.testing.assert_allclose(D2[:, m], leg.deriv(2)(u), atol=1e-9)


def test_gradient_and_hessian_against_differences():
    basis = LegendreBasis((-1.0, 0.0, 2.0), (1.0, 3.0, 2.5), 5)
    assert basis.size == 56  # C(5 + 3, 3)
    q = np.array([0.3, 1.1, 2.2])
    v, g, H = basis.evaluate(q, order=2)
    h = 1e-6
    for k in range(3):
        e = np.eye(3)[k] * h
        np.testing.assert_allclose(g[k], (basis.evaluate(q + e)[0] - basis.evaluate(q - e)[0])
                                   / (2 * h), atol=1e-6)
        np.testing.assert_allclose(H[k], (basis.evaluate(q + e, 1)[1] -
                                          basis.evaluate(q - e, 1)[1]) / (2 * h), atol=1e-5)


def test_basis_is_orthogonal_on_its_box():
    box = Box((-2.0, 1.0), (1.0, 2.0))
    basis = LegendreBasis(box.lo, box.hi, 6, constant=False)
    pts, w = box.quadrature(8)
    V = basis.evaluate(pts)[0]
    G = (V * w[:, None]).T @ V
    off = G - np.diag(np.diag(G))
    assert np.abs(off).max() < 1e-13 * np.abs(np.diag(G)).max()
    assert not np.any(np.all(basis.indices == 0, axis=1))  # no constant


def test_combine_agrees_with_the_basis_table():
    basis = LegendreBasis((-1.0, 0.0, 2.0), (1.0, 3.0, 2.5), 4)
    rng = np.random.default_rng(1)
    coef = rng.normal(size=(basis.size, 2))
    q = rng.uniform([-1, 0, 2], [1, 3, 2.5], (4, 3, 3))
    full = basis.evaluate(q, order=2)
    fast = basis.combine(q, coef, order=2)
    for a, b in zip(full, fast, strict=True):
        np.testing.assert_allclose(a @ coef, b, atol=1e-12)

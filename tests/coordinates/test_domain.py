"""Quadrature on boxes and convex polygons against exact integrals."""

from __future__ import annotations

import numpy as np
import pytest

from geoflap.coordinates.domain import Box, ConvexPolygon


def test_box_rule_integrates_polynomials_exactly():
    box = Box((-1.0, 0.5), (2.0, 1.5))
    pts, w = box.quadrature(5)  # exact to degree 9 per variable
    f = pts[:, 0] ** 7 * pts[:, 1] ** 3
    exact = (2.0**8 - 1.0) / 8 * (1.5**4 - 0.5**4) / 4
    assert np.sum(w * f) == pytest.approx(exact, rel=1e-14)


def test_box_rule_in_three_dimensions():
    box = Box.square(0.7, n=3)
    pts, w = box.quadrature(4)
    assert np.sum(w) == pytest.approx(1.4**3, rel=1e-14)
    assert np.sum(w * pts[:, 0] ** 2 * pts[:, 2] ** 4) == pytest.approx(
        (2 * 0.7**3 / 3) * 1.4 * (2 * 0.7**5 / 5), rel=1e-13)


def test_polygon_rule_against_green():
    # moments of a convex pentagon by Green's theorem on its edges (independent formula)
    v = np.array([[0.0, 0.0], [2.0, -0.5], [3.0, 1.0], [1.5, 2.5], [-0.5, 1.5]])
    poly = ConvexPolygon(tuple(map(tuple, v)))
    pts, w = poly.quadrature(6)  # exact to total degree 10
    # integral of x^3 y^2 = closed integral of x^4 y^2 / 4 dy; edges are straight, so
    # Gauss-Legendre along each edge with enough points is exact
    s, ws = np.polynomial.legendre.leggauss(8)
    s, ws = 0.5 * (s + 1), 0.5 * ws
    total = area = 0.0
    for a, b in zip(v, np.roll(v, -1, axis=0), strict=True):
        p = a + s[:, None] * (b - a)
        total += np.sum(ws * p[:, 0] ** 4 * p[:, 1] ** 2 / 4) * (b - a)[1]
        area += np.sum(ws * p[:, 0]) * (b - a)[1]
    assert np.sum(w) == pytest.approx(area, rel=1e-14)
    assert np.sum(w * pts[:, 0] ** 3 * pts[:, 1] ** 2) == pytest.approx(total, rel=1e-13)
    assert poly.contains(pts).all()


def test_clockwise_polygon_is_reoriented_and_nonconvex_rejected():
    cw = ConvexPolygon(((0, 0), (0, 1), (1, 1), (1, 0)))
    v = np.array(cw.vertices)
    signed = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    assert signed == 1.0
    with pytest.raises(ValueError, match="convex"):
        ConvexPolygon(((0, 0), (2, 0), (1, 0.2), (2, 2), (0, 2)))
    with pytest.raises(ValueError, match="lo < hi"):
        Box((0.0, 1.0), (1.0, 1.0))

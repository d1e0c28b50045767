"""The Hodge-Helmholtz projection: gradients kept, divergence-free no-flux fields removed,
spectral convergence, n-D."""

from __future__ import annotations

import numpy as np
import pytest

from geoflap.coordinates.basis import LegendreBasis
from geoflap.coordinates.domain import Box, ConvexPolygon
from geoflap.coordinates.hodge import potential


def _grad_phi(q):
    # phi = sin(q0) exp(q1 / 2) + q0 q1^2 / 3
    return np.stack([np.cos(q[:, 0]) * np.exp(q[:, 1] / 2) + q[:, 1] ** 2 / 3,
                     0.5 * np.sin(q[:, 0]) * np.exp(q[:, 1] / 2) + 2 * q[:, 0] * q[:, 1] / 3],
                    axis=-1)


def _curl_psi_box(q, w):
    # psi = (w^2 - q0^2)^2 (w^2 - q1^2)^2 vanishes with its gradient on the box's boundary:
    # its curl (d1 psi, -d0 psi) is divergence-free with no normal flux
    a, b = w**2 - q[:, 0] ** 2, w**2 - q[:, 1] ** 2
    return np.stack([a**2 * 2 * b * (-2 * q[:, 1]), -(2 * a * (-2 * q[:, 0]) * b**2)], axis=-1)


def _solve(region, degree, field):
    lo, hi = region.bounds
    basis = LegendreBasis(tuple(lo), tuple(hi), degree, constant=False)
    pts, w = region.quadrature(degree + 10)
    c = potential(basis, pts, w, field(pts))
    return basis, c, pts, w


def test_decomposition_recovers_the_exact_part_on_a_box():
    box = Box.square(1.0)
    field = lambda q: _grad_phi(q) + _curl_psi_box(q, 1.0)  # noqa: E731
    basis, c, pts, w = _solve(box, 18, field)
    grad = basis.evaluate(pts, 1)[1] @ c
    err = np.sqrt(np.sum(w * np.sum((grad - _grad_phi(pts)) ** 2, axis=-1)))
    assert err < 1e-10


def test_polynomial_gradient_is_recovered_to_rounding_on_a_polygon():
    poly = ConvexPolygon(((-1.0, -0.5), (1.2, -1.0), (1.5, 0.8), (0.0, 1.3), (-1.2, 0.6)))
    field = lambda q: np.stack([3 * q[:, 0] ** 2 * q[:, 1], q[:, 0] ** 3 - 2 * q[:, 1]],  # noqa
                               axis=-1)
    basis, c, pts, w = _solve(poly, 5, field)
    grad = basis.evaluate(pts, 1)[1] @ c
    assert np.abs(grad - field(pts)).max() < 1e-12


def test_spectral_convergence_order():
    box = Box((-1.0, -0.5), (1.5, 1.0))
    errs = []
    degrees = [4, 6, 8, 10, 12]
    for d in degrees:
        basis, c, pts, w = _solve(box, d, _grad_phi)
        grad = basis.evaluate(pts, 1)[1] @ c
        errs.append(np.sqrt(np.sum(w * np.sum((grad - _grad_phi(pts)) ** 2, axis=-1))))
    rate = -np.polyfit(degrees, np.log(errs), 1)[0]
    # exponential convergence: the error shrinks by e^rate per degree
    assert rate > 1.5, errs
    assert np.all(np.diff(np.log(errs)) < 0)


@pytest.mark.slow
def test_three_dimensional_gradient():
    box = Box.square(0.8, n=3)

    def field(q):
        return np.stack([np.cos(q[:, 0]) * q[:, 2], q[:, 2] ** 2, np.sin(q[:, 0]) + 2 * q[:, 1]
                         * q[:, 2]], axis=-1)  # grad of sin(q0) q2 + q1 q2^2

    basis, c, pts, w = _solve(box, 9, field)
    grad = basis.evaluate(pts, 1)[1] @ c
    assert np.abs(grad - field(pts)).max() < 1e-6


@pytest.mark.parametrize("scale", [0.1, 7.0])
def test_metric_weighting_is_conformally_invariant_in_2d(scale):
    # the Dirichlet energy integral a^T M^-1 a sqrt(det M) does not change under M -> c M
    box = Box.square(1.0)
    lo, hi = box.bounds
    basis = LegendreBasis(tuple(lo), tuple(hi), 8, constant=False)
    pts, w = box.quadrature(18)
    M = np.empty((len(pts), 2, 2))
    M[:, 0, 0] = 2 + np.sin(pts[:, 0])
    M[:, 1, 1] = 1.5 + 0.3 * pts[:, 1] ** 2
    M[:, 0, 1] = M[:, 1, 0] = 0.4 * np.cos(pts.sum(axis=1))
    field = _grad_phi(pts) + _curl_psi_box(pts, 1.0)
    c1 = potential(basis, pts, w, field, np.linalg.inv(M), np.sqrt(np.linalg.det(M)))
    Ms = scale * M
    c2 = potential(basis, pts, w, field, np.linalg.inv(Ms), np.sqrt(np.linalg.det(Ms)))
    c0 = potential(basis, pts, w, field)
    np.testing.assert_allclose(c1, c2, atol=1e-12)
    assert np.abs(c1 - c0).max() > 1e-3  # the metric does change the decomposition

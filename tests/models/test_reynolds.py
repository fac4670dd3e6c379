"""Reynolds operators (gfb_casadi.models.bearings.foil.reynolds) against exact derivatives.

Manufactured fields (no solve): p = 1 + 0.3 sin(theta) cos(pi z), h = 1 + 0.4 cos(theta) on
theta in [0, 2 pi], z in [-1/2, 1/2] (p = 1 on the boundary). The continuous operator
L = d/dth(p h^3 dp/dth) + A d/dz(p h^3 dp/dz) - Lam d/dth(p h) is written out by the product
rule below; the discrete operator must approach it at 2nd order (central) and 1st order
(upwind: the thesis's backward difference (2.1.21) has truncation error Lam dth/2 d2(ph)/dth2).
"""
import casadi as ca
import numpy as np
import pytest

from gfb_casadi.models.bearings.foil.reynolds import ReynoldsGrid, smooth_max, smooth_max_slope

A, LAM = 0.25, 3.0


def exact(th, z):
    s, c = np.sin(th), np.cos(np.pi * z)
    p = 1 + 0.3 * s * c
    pt, ptt = 0.3 * np.cos(th) * c, -0.3 * s * c
    pz, pzz = -0.3 * np.pi * s * np.sin(np.pi * z), -0.3 * np.pi ** 2 * s * c
    h, ht = 1 + 0.4 * np.cos(th), -0.4 * np.sin(th)
    a = p * h ** 3
    at, az = pt * h ** 3 + 3 * p * h ** 2 * ht, pz * h ** 3
    return p, h, (at * pt + a * ptt) + A * (az * pz + a * pzz) - LAM * (pt * h + p * ht)


def truncation_error(n, scheme, z_lower="dirichlet"):
    g = ReynoldsGrid(n, n // 2, 0.0, z_lower)
    th, z = np.meshgrid(g.theta, g.z, indexing="ij")
    p, h, L = exact(th, z)
    r = np.asarray(g.reynolds(ca.DM(p), ca.DM(h), LAM, A, scheme))
    return np.max(np.abs(r - L[1:-1, g.j_first:-1]))


@pytest.mark.parametrize("scheme,order", [("central", 2), ("upwind", 1)])
def test_truncation_order(scheme, order):
    e1, e2 = truncation_error(40, scheme), truncation_error(80, scheme)
    rate = np.log2(e1 / e2)
    assert abs(rate - order) < 0.25, (e1, e2, rate)


def test_symmetry_half_domain_equals_full_domain():
    """The mirror stencil at z = 0 (z_lower='symmetry') is the full-domain central
    stencil for an even field: both grids share nodes and must give the same residual."""
    full, half = ReynoldsGrid(24, 8, 0.3), ReynoldsGrid(24, 4, 0.3, "symmetry")
    th, z = np.meshgrid(full.theta, full.z, indexing="ij")
    p, h, _ = exact(th - 0.3, z)
    rf = np.asarray(full.reynolds(ca.DM(p), ca.DM(h), LAM, A))
    rh = np.asarray(half.reynolds(ca.DM(p[:, 4:]), ca.DM(h[:, 4:]), LAM, A))
    assert np.allclose(rf[:, 3:], rh, atol=1e-12)


def test_integration_weights_exact_for_trapezoid_cases():
    """Trapezoid weights: integral of 1 over (theta, z) is 2 pi; of cos^2(theta) (periodic,
    integrated exactly by the trapezoid rule) times (1/4 - z^2) is pi/6; for a quadratic the
    trapezoid rule's error is exactly (b - a) dz^2 f''/12 = -dz^2/6, so T = pi (1/6 - dz^2/6)."""
    g = ReynoldsGrid(30, 10, 1.0)
    th, z = np.meshgrid(g.theta, g.z, indexing="ij")
    assert abs(g.integrate(np.ones_like(th)) - 2 * np.pi) < 1e-12
    val = g.integrate(np.cos(th) ** 2 * (0.25 - z ** 2))
    assert abs(val - np.pi * (1 / 6 - g.dz ** 2 / 6)) < 1e-12


def test_field_roundtrip_and_smooth_max():
    g = ReynoldsGrid(8, 4, 0.0)
    v = np.arange(g.n_interior, dtype=float)
    f = g.field_np(v)
    assert np.array_equal(g.interior_np(f), v)
    assert np.allclose(np.asarray(g.field(ca.DM(v))), f)
    x = np.linspace(-1, 1, 11)
    assert np.all(np.abs(smooth_max(x, 1e-3) - np.maximum(x, 0)) <= 0.5e-3 + 1e-15)
    fd = (smooth_max(x + 1e-7, 0.1) - smooth_max(x - 1e-7, 0.1)) / 2e-7
    assert np.allclose(fd, smooth_max_slope(x, 0.1), atol=1e-7)

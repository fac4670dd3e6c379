"""Deformable ring (gfb_casadi.models.bearings.foil.ring) and the excited static problem."""
import numpy as np
import pytest

from gfb_casadi.models.bearings.foil.static import FoilBearing
from gfb_casadi.models.bearings.foil.ring import Ring, excited_coefficients, first_harmonic

R, L, C, CHI = 0.015, 0.03, 31.06e-6, np.pi / 2


def test_thin_ring_limit_is_the_classical_diametral_load_shape():
    """t / R -> 0: k1, k2 -> 1 and (2.3.4) gives the classical thin ring under two opposite
    loads: radial displacement ratio dv/dh = -(pi/4 - 2/pi) / (2/pi - 1/2) (Roark Table 9.2
    case 1, Timoshenko: diameter changes 0.1488 and 0.1366 W R^3 / (E I))."""
    ring = Ring(0.1, 0.1001, 0.01, 2.1e11)
    k1, k2 = ring.kappas()
    assert abs(k1 - 1) < 1e-5 and abs(k2 - 1) < 1e-5
    ch, cv = ring.compliances()
    assert abs(cv / ch + (np.pi / 4 - 2 / np.pi) / (2 / np.pi - 0.5)) < 1e-4
    # 4.2e11 of (2.3.4) is 2 E for steel: E enters as 1/E, I_r = w t^3 / 12
    r2 = Ring(0.1, 0.1001, 0.01, 7.0e10)
    assert abs(r2.force_for(1e-6) / ring.force_for(1e-6) - 7.0e10 / 2.1e11) < 1e-12
    assert abs(ring.second_moment - 0.01 * 1e-4 ** 3 / 12) < 1e-25


def test_ring_displacement_shape_and_rate():
    """(2.3.6): q_r(0) = dh (1 + sin phi), q_r(pi/2) = dv (1 + sin phi); the rate equals the
    phase derivative (central differences)."""
    ring = Ring(0.02, 0.025, 0.03, 2.1e11)
    ch, cv = ring.compliances()
    dh = 1e-7
    th = np.array([0.0, np.pi / 2, np.pi, 1.0])
    phi = 0.7
    q, dq = ring.displacement(th, phi, dh)
    assert np.allclose(q[:3], np.array([dh, dh * cv / ch, dh]) * (1 + np.sin(phi)), rtol=1e-9)
    qp, _ = ring.displacement(th, phi + 1e-5, dh)
    qm, _ = ring.displacement(th, phi - 1e-5, dh)
    assert np.allclose(dq, (qp - qm) / 2e-5, rtol=1e-6, atol=1e-18)


def test_bad_ring_input():
    with pytest.raises(ValueError, match="outer_radius"):
        Ring(0.02, 0.01, 0.03, 2.1e11)
    with pytest.raises(ValueError, match="youngs_modulus"):
        Ring(0.02, 0.025, 0.03, -1.0)


def test_uniform_base_equals_larger_clearance():
    """A uniform foil-base displacement delta (in units of c) is, exactly, a bearing of
    clearance c (1 + delta): dividing h = (1 + delta) h' makes (2.2.14) the same equation
    with Lambda' = Lambda / (1 + delta)^2, alpha_f' = alpha_f / (1 + delta), and
    eps = (1 + delta) eps', K_bar = K_bar' / (1 + delta), C_bar = C_bar' / (1 + delta) (the
    load equations do not change)."""
    delta, lam, a = 0.2, 1.0, 1.0
    b = FoilBearing(R, L, C, CHI, 1e5, 1.8e-5, a, 0.1, 24, 8)
    b2 = FoilBearing(R, L, C, CHI, 1e5, 1.8e-5, a / (1 + delta), 0.1, 24, 8)
    co = b.coefficients(0.5, lam, base=np.full(25, delta))
    co2 = b2.coefficients(0.5, lam / (1 + delta) ** 2)
    assert co.success and co2.success
    assert abs(co.static.eccentricity - (1 + delta) * co2.static.eccentricity) < 1e-8
    assert abs(co.static.attitude_angle - co2.static.attitude_angle) < 1e-8
    assert np.allclose(co.K, co2.K / (1 + delta), atol=1e-8)
    assert np.allclose(co.C, co2.C / (1 + delta), atol=1e-8)


def test_first_harmonic_of_a_sinusoid():
    """mean + |mean| delta sin(phi + psi) sampled at 24 phases (plus a 2nd harmonic that
    the first harmonic must ignore) gives back mean, delta, psi."""
    phi = 2 * np.pi * np.arange(24) / 24
    v = -2.0 + 0.6 * np.sin(phi + 0.4) + 0.1 * np.cos(2 * phi)
    mean, delta, psi = first_harmonic(v)
    assert abs(mean + 2.0) < 1e-12 and abs(delta - 0.3) < 1e-12 and abs(psi - 0.4) < 1e-12


def test_excited_coefficients_vanishing_ring_gives_plain_coefficients():
    """dh = 0: every phase is the plain equilibrium; amplitude ratios vanish."""
    b = FoilBearing(R, L, C, CHI, 1e5, 1.8e-5, 1.0, 0.1, 24, 8)
    ring = Ring(0.02, 0.025, 0.03, 2.1e11)
    ex = excited_coefficients(b, ring, 0.5, 1.0, 500.0, 0.0, n_phase=4)
    co = b.coefficients(0.5, 1.0)
    assert ex.success.all()
    assert np.allclose(ex.K, co.K[None], atol=1e-9) and np.allclose(ex.C, co.C[None], atol=1e-9)
    assert np.all(ex.harmonics["K"][1] < 1e-6)

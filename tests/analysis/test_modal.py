"""Modal analysis, Campbell diagram, unbalance response: closed forms and cross-checks."""
import numpy as np
import pytest

from gfb_casadi.models.rotor import (BearingCoefficients, Disk, Material, ShaftSection,
                                     X, Y, assemble_rotor, constant_bearing, system_matrices)
from gfb_casadi.models.rotor import reduction
from gfb_casadi.analysis import modal
from gfb_casadi.analysis.campbell import campbell

LIGHT = Material(2.11e11, 1e30, 1e-4)       # (nearly) massless, shear-rigid shaft
STEEL = Material(2.11e11, 8.12e10, 7810.0)


def jeffcott(ip=0.05, idia=0.1, mass=10.0, length=0.6, d=0.02, alpha=0.0):
    """Centred disk (node 3) on a massless shaft, k = 48 EI/L^3, k_theta = 12 EI/L."""
    sec = ShaftSection(length / 2, d, 0.0, 3, LIGHT, shear_factor=1.0)
    rot = assemble_rotor([sec, sec], [Disk(3, mass, ip, idia)], rayleigh_alpha=alpha)
    ei = LIGHT.youngs_modulus * np.pi * d**4 / 64
    return rot, 48 * ei / length**3, 12 * ei / length


def pins(k=1e13):
    return [constant_bearing(n, k * np.eye(2), np.zeros((2, 2))) for n in (0, 6)]


def test_log_decrement_and_damping_ratio_of_damped_jeffcott():
    """m x'' + alpha m x' + k x = 0: lambda = -alpha/2 + i sqrt(k/m - alpha^2/4)."""
    rot, k, _ = jeffcott(alpha=40.0)
    r = modal.eigen(rot, pins(), 0.0, 2)
    sigma, wd = -20.0, np.sqrt(k / 10.0 - 400.0)
    np.testing.assert_allclose(r.eigenvalues, sigma + 1j * wd, rtol=1e-6)
    np.testing.assert_allclose(r.log_decrement, 2 * np.pi * 20.0 / wd, rtol=1e-5)
    np.testing.assert_allclose(r.damping_ratio, 20.0 / np.sqrt(k / 10.0), rtol=1e-5)


def test_overdamped_modes_are_flagged_apart():
    """Critical damping exceeded (alpha^2/4 > k/m): the translational modes become real
    pairs lambda = -alpha/2 +- sqrt(alpha^2/4 - k/m) and leave the oscillating list."""
    rot, k, _ = jeffcott(alpha=500.0)
    r = modal.eigen(rot, pins(), 0.0, 6)
    expected = -250.0 + np.sqrt(250.0**2 - k / 10.0) * np.array([1, -1])
    found = r.overdamped
    for e in expected:
        assert np.min(np.abs(found - e)) < 1e-3 * abs(e)   # double root: round-off
    assert r.n_overdamped >= 4
    assert np.all(r.damped_frequency > 200.0)            # only the tilt modes oscillate


def test_campbell_critical_speeds_closed_form():
    """Centred disk: translation critical speed sqrt(k/m); forward tilt
    Id w^2 - Ip W w - k_theta = 0 with w = W gives W = sqrt(k_theta / (Id - Ip))."""
    ip, idia = 0.05, 0.1
    rot, k, kt = jeffcott(ip, idia)
    speeds = np.linspace(0.0, 1500.0, 151)
    c = campbell(rot, pins(), speeds, 4)
    ref = np.sort([np.sqrt(k / 10.0), np.sqrt(kt / (idia - ip))])
    assert ref[1] < speeds[-1]
    assert len(c.critical_speeds) == 2          # forward whirl only (the x/y pair is split
    assert c.critical_speeds[0] == pytest.approx(ref[0], rel=1e-8)   # into fwd + bwd)
    # the forward tilt frequency is curved: found by root finding on the followed mode
    # (linear interpolation between the 10 rad/s steps was off by ~1e-3)
    assert c.critical_speeds[1] == pytest.approx(ref[1], rel=1e-8)
    # isotropic: the translational pair is one backward and one forward circular whirl
    pair = np.isclose(c.damped_frequency, ref[0], rtol=1e-6)
    assert np.all(pair.sum(axis=1) == 2)
    assert np.all(((c.whirl == 1) & pair).sum(axis=1) == 1)
    assert np.isnan(c.threshold_speed) and not c.unstable_from_start
    assert c.damped_frequency.shape == (151, 4)


def test_threshold_speed_with_cross_coupled_stiffness():
    """Disk with damping c and cross-coupling q = a Omega (K = [[0, q], [-q, 0]]):
    the forward translational mode is unstable once q > c sqrt(k/m), i.e.
    Omega_th = c sqrt(k/m) / a (exact: lambda = i w with w^2 = k/m). Rayleigh mass
    damping alpha adds alpha m to c and keeps the tilt modes damped."""
    rot, k, _ = jeffcott(alpha=1.0)
    a, m = 2.0, 10.0
    c = 50.0 + 1.0 * m

    def coefficients(speed):
        q = a * speed
        return np.array([[0.0, q], [-q, 0.0]]), 50.0 * np.eye(2)

    bearings = pins() + [BearingCoefficients(3, coefficients)]
    speeds = np.linspace(0.0, 8000.0, 81)
    res = campbell(rot, bearings, speeds, 4)
    ref = c * np.sqrt(k / m) / a
    assert res.threshold_speed == pytest.approx(ref, rel=1e-3)
    r = modal.eigen(rot, bearings, 1.1 * ref, 4)
    assert r.log_decrement[r.forward].min() < 0 < r.log_decrement[~r.forward].min()


def test_unbalance_response_matches_real_block_system():
    """Complex solution = X_c - i X_s of the real system (2.4.38), solved separately, on a
    flexible steel rotor with anisotropic, cross-coupled, damped bearings at speed."""
    secs = [ShaftSection(0.5, 0.03, 0.0, 10, STEEL)]
    rot = assemble_rotor(secs, [Disk(4, 1.2, 0.002, 0.0012)], rayleigh_beta=2e-6)
    kb = np.array([[1e6, 2e5], [-1e5, 2e6]])
    cb = np.array([[150.0, 10.0], [5.0, 300.0]])
    bearings = [constant_bearing(1, kb, cb), constant_bearing(9, kb, cb)]
    unb = [(4, 2e-5, 0.3), (7, 1e-5, 2.0)]
    speed = 900.0
    q = modal.unbalance_response(rot, bearings, [speed], unb)[0]
    m, d, k = system_matrices(rot, bearings, speed)
    n = rot.ndof
    fc, fs = np.zeros(n), np.zeros(n)
    for node, me, ph in unb:            # me W^2 cos(Wt + ph), me W^2 sin(Wt + ph)
        fc[4 * node + X] += me * speed**2 * np.cos(ph)
        fs[4 * node + X] += -me * speed**2 * np.sin(ph)
        fc[4 * node + Y] += me * speed**2 * np.sin(ph)
        fs[4 * node + Y] += me * speed**2 * np.cos(ph)
    kk = k - speed**2 * m
    big = np.block([[kk, speed * d], [-speed * d, kk]])
    xc_xs = np.linalg.solve(big, np.concatenate([fc, fs]))
    np.testing.assert_allclose(q, xc_xs[:n] - 1j * xc_xs[n:], rtol=1e-8,
                               atol=1e-10 * np.abs(q).max())


def test_modal_and_unbalance_on_reduced_model():
    """A reduced model goes through the same functions; with a complete Craig-Bampton
    basis it reproduces the full results, and Guyan on many masters is close."""
    secs = [ShaftSection(0.5, 0.03, 0.0, 10, STEEL)]
    rot = assemble_rotor(secs, [Disk(4, 1.2, 0.002, 0.0012)])
    bearings = [constant_bearing(n, 1e6 * np.eye(2), 100 * np.eye(2)) for n in (1, 9)]
    full = modal.eigen(rot, bearings, 1000.0, 4)
    cb = reduction.reduce(rot, "component_modes", [1, 4, 9], n_modes=10_000)
    red = modal.eigen(cb, bearings, 1000.0, 4)
    np.testing.assert_allclose(red.eigenvalues, full.eigenvalues, rtol=1e-6)
    np.testing.assert_array_equal(red.forward, full.forward)
    assert red.shapes.shape == (rot.ndof, 4)
    # modes 0, 1 are a nearly double pair (gap 2e-4): their vectors are sensitive
    np.testing.assert_allclose(np.abs(red.shapes[:, 2:]), np.abs(full.shapes[:, 2:]), rtol=1e-5)
    np.testing.assert_allclose(red.forward_fraction, full.forward_fraction, atol=1e-3)
    g = reduction.reduce(rot, "guyan", [1, 2, 4, 6, 8, 9])
    speeds = [300.0, 800.0]
    q_full = modal.unbalance_response(rot, bearings, speeds, [(4, 1e-5, 0.0)])
    q_g = modal.unbalance_response(g, bearings, speeds, [(4, 1e-5, 0.0)])
    assert q_g.shape == q_full.shape
    np.testing.assert_allclose(np.abs(q_g[:, 4 * 4]), np.abs(q_full[:, 4 * 4]), rtol=1e-2)


def test_iso1940_permissible_unbalance():
    """ISO 1940-1 (2003) Fig. 2: G 2.5 at 3000 r/min gives e_per = 8 um (7.96);
    G 6.3 at 3000 r/min gives 20 um."""
    omega = 3000 * 2 * np.pi / 60
    assert modal.iso1940_unbalance(2.5, 1.0, omega) == pytest.approx(7.96e-6, rel=1e-3)
    assert modal.iso1940_unbalance(6.3, 100.0, omega) == pytest.approx(100 * 20.05e-6, rel=1e-3)
    with pytest.raises(ValueError):
        modal.iso1940_unbalance(1.0, 1.0, 0.0)


def test_spinning_pinned_rayleigh_beam_forward_backward_closed_form():
    """Distributed gyroscopics: a pinned, spinning, shear-rigid (Rayleigh) beam has, for
    u = x + i y = U sin(kz) exp(i w t), k = j pi / L,
    (rho A + rho I k^2) w^2 -+ rho J Omega k^2 w - E I k^4 = 0 (- forward, + backward),
    rho J = 2 rho I (e.g. Lee, "Vibration Analysis of Rotors", 1993, ch. 4)."""
    d, length, speed = 0.08, 0.5, 3.0e4
    rot = assemble_rotor([ShaftSection(length, d, 0.0, 24, Material(2.11e11, 1e30, 7810.0),
                                       shear_factor=1.0)])
    fixed = [0, 1, 4 * (rot.n_node - 1), 4 * (rot.n_node - 1) + 1]
    free = np.setdiff1d(np.arange(rot.ndof), fixed)
    sub = np.ix_(free, free)
    lam, vec = modal.quadratic_eigen(rot.M[sub], speed * rot.G[sub], rot.K[sub])
    keep = lam.imag > 0
    order = np.argsort(lam.imag[keep])[:6]
    w = lam.imag[keep][order]
    shapes = np.zeros((rot.ndof, len(order)), dtype=complex)
    shapes[free] = vec[:, keep][:, order]
    fwd = modal.whirl_fraction(shapes) > 0.5
    rho_a = 7810.0 * np.pi * d**2 / 4
    rho_i = 7810.0 * np.pi * d**4 / 64
    ei = 2.11e11 * np.pi * d**4 / 64
    for j in (1, 2, 3):
        k = j * np.pi / length
        a, b = rho_a + rho_i * k**2, 2 * rho_i * speed * k**2
        root = np.sqrt(b**2 + 4 * a * ei * k**4)
        wf, wb = (b + root) / (2 * a), (-b + root) / (2 * a)
        assert (wf - wb) / wf > 0.01                       # a visible split
        assert w[~fwd][j - 1] == pytest.approx(wb, rel=5e-5)
        assert w[fwd][j - 1] == pytest.approx(wf, rel=5e-5)
    np.testing.assert_allclose(np.abs(lam[keep].real), 0, atol=1e-6 * w.max())


def test_overdamped_element_modes_left_out_at_speed():
    """Stiffness-proportional damping (beta) makes the stiff element modes overdamped;
    at speed gyroscopic coupling gives their real pairs a tiny imaginary part. They
    must not be reported as low-frequency modes: the first modes stay the bending modes
    of the beta = 0 rotor, lightly damped; at speed 0 their damping ratio is the
    first-order (Rayleigh quotient) value beta phi^H K_s phi / (2 w phi^H M phi)."""
    secs = [ShaftSection(0.6, 0.03, 0.0, 24, Material(7e10, 2.63e10, 2720.0))]
    disks = [Disk(8, 0.7, 4e-4, 2.2e-4), Disk(16, 0.7, 4e-4, 2.2e-4)]
    bearings = [constant_bearing(n, 1e6 * np.eye(2), np.zeros((2, 2))) for n in (4, 20)]
    beta = 1e-5
    rot0, rot = assemble_rotor(secs, disks), assemble_rotor(secs, disks, rayleigh_beta=beta)
    plain = modal.eigen(rot0, bearings, 1000.0, 4)
    damped = modal.eigen(rot, bearings, 1000.0, 4)
    assert damped.n_overdamped > 20
    assert np.all(np.abs(damped.overdamped) > 1e4)
    np.testing.assert_allclose(damped.damped_frequency, plain.damped_frequency, rtol=1e-3)
    assert np.all((damped.damping_ratio > 0) & (damped.damping_ratio < 0.01))
    plain, damped = modal.eigen(rot0, bearings, 0.0, 4), modal.eigen(rot, bearings, 0.0, 4)
    phi = plain.shapes
    quotient = (np.einsum("im,ij,jm->m", phi.conj(), rot.K, phi).real
                / np.einsum("im,ij,jm->m", phi.conj(), rot.M, phi).real)
    np.testing.assert_allclose(damped.damping_ratio,
                               beta * quotient / (2 * plain.damped_frequency), rtol=1e-2)

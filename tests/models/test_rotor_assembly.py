"""Assembled rotor against exact beam and rotor solutions."""
import numpy as np
import pytest
import scipy.linalg

from gfb_casadi.models.rotor import (X, Y, Disk, Material, ShaftSection,
                                     assemble_rotor, constant_bearing, dofs)
from gfb_casadi.analysis import modal

STEEL = Material(youngs_modulus=2.11e11, shear_modulus=8.12e10, density=7810.0)
NO_SHEAR = Material(youngs_modulus=2.11e11, shear_modulus=1e30, density=7810.0)


def pinned_frequencies(rot, n):
    """Lowest n distinct natural frequencies [rad/s], x and y pinned at both ends
    (each frequency is double: one per plane; take every other)."""
    fixed = dofs([0, rot.n_node - 1], (X, Y))
    free = np.setdiff1d(np.arange(rot.ndof), fixed)
    w2 = scipy.linalg.eigh(rot.K[np.ix_(free, free)], rot.M[np.ix_(free, free)],
                           eigvals_only=True, subset_by_index=[0, 2 * n - 1])
    return np.sqrt(w2[::2])


def euler_bernoulli_pinned(n, length, ei, rho_a):
    k = np.arange(1, n + 1) * np.pi / length
    return k**2 * np.sqrt(ei / rho_a)


def timoshenko_pinned(n, length, e, g, kappa, rho, area, inertia):
    """Simply supported Timoshenko beam: w = W sin(kz), psi = P cos(kz), k = j pi / L;
    det [[rho A w^2 - kGA k^2, kGA k], [kGA k, rho I w^2 - E I k^2 - kGA]] = 0,
    a quadratic in w^2 (Timoshenko 1921); the lower root is the flexural mode."""
    out = []
    kga = kappa * g * area
    for j in range(1, n + 1):
        k = j * np.pi / length
        a = rho * area * rho * inertia
        b = -(rho * area * (e * inertia * k**2 + kga) + rho * inertia * kga * k**2)
        c = kga * k**2 * (e * inertia * k**2 + kga) - (kga * k) ** 2
        out.append(np.sqrt((-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)))
    return np.array(out)


def test_slender_pinned_beam_euler_bernoulli_within_0p1_percent():
    d, length = 0.01, 1.0                       # L/D = 100
    rot = assemble_rotor([ShaftSection(length, d, 0.0, 10, STEEL)])
    ei = STEEL.youngs_modulus * np.pi * d**4 / 64
    ref = euler_bernoulli_pinned(3, length, ei, STEEL.density * np.pi * d**2 / 4)
    w = pinned_frequencies(rot, 3)
    assert np.max(np.abs(w / ref - 1)) < 1e-3


def test_hollow_section_with_separate_stiffness_diameters():
    """Mass from the mass diameters, EI from the stiffness diameters (Table 2.4.1):
    the slender pinned beam follows EB with EI_s and rho A_m."""
    sec = ShaftSection(1.5, 0.02, 0.012, 20, NO_SHEAR, stiffness_outer_diameter=0.018,
                       stiffness_inner_diameter=0.012, shear_factor=1.0)
    rot = assemble_rotor([sec])
    ei = NO_SHEAR.youngs_modulus * np.pi * (0.018**4 - 0.012**4) / 64
    rho_a = NO_SHEAR.density * np.pi * (0.02**2 - 0.012**2) / 4
    ref = euler_bernoulli_pinned(3, 1.5, ei, rho_a)
    assert np.max(np.abs(pinned_frequencies(rot, 3) / ref - 1)) < 1e-3


def test_thick_beam_matches_timoshenko_frequency_equation():
    """The interdependent element has constant shear strain per element, so with shear
    the frequency error falls like h^2 (h^4 in the shear-rigid limit, see below):
    compare 80 elements directly and the Richardson extrapolation of 40/80."""
    d, length = 0.1, 0.4                        # L/D = 4: shear and rotary inertia matter
    nu = STEEL.youngs_modulus / (2 * STEEL.shear_modulus) - 1
    kappa = 6 * (1 + nu) / (7 + 6 * nu)
    ref = timoshenko_pinned(3, length, STEEL.youngs_modulus, STEEL.shear_modulus, kappa,
                            STEEL.density, np.pi * d**2 / 4, np.pi * d**4 / 64)
    eb = euler_bernoulli_pinned(3, length, STEEL.youngs_modulus * np.pi * d**4 / 64,
                                STEEL.density * np.pi * d**2 / 4)
    w40, w80 = (pinned_frequencies(assemble_rotor([ShaftSection(length, d, 0.0, n, STEEL)]), 3)
                for n in (40, 80))
    assert np.all(eb / ref - 1 > 0.03)          # the effect tested is large ...
    np.testing.assert_allclose(w80, ref, rtol=5e-4)   # ... and reproduced
    np.testing.assert_allclose((4 * w80 - w40) / 3, ref, rtol=2e-5)


def _mesh_errors(material, ref, d, length, meshes):
    errs = []
    for ne in meshes:
        rot = assemble_rotor([ShaftSection(length, d, 0.0, ne, material, shear_factor=0.9)])
        errs.append(pinned_frequencies(rot, 3) / ref - 1)
    return np.array(errs)


def test_mesh_convergence_of_first_three_frequencies():
    """Errors of the first three frequencies against the exact solutions fall with the
    expected order: h^4 for the shear-rigid (Rayleigh) beam, whose exact frequencies are
    w^2 = E I k^4 / (rho A + rho I k^2); h^2 asymptotically with shear (constant shear
    strain per element), against the Timoshenko frequency equation."""
    d, length, meshes = 0.05, 1.0, (4, 8, 16, 32)
    area, inertia = np.pi * d**2 / 4, np.pi * d**4 / 64
    k = np.arange(1, 4) * np.pi / length
    rayleigh = np.sqrt(NO_SHEAR.youngs_modulus * inertia * k**4
                       / (NO_SHEAR.density * (area + inertia * k**2)))
    errs = _mesh_errors(NO_SHEAR, rayleigh, d, length, meshes[:3])
    assert np.all(errs > 0)                     # consistent mass: upper bounds
    assert np.all(np.log2(errs[:-1] / errs[1:]) > 3.8)
    ref = timoshenko_pinned(3, length, STEEL.youngs_modulus, STEEL.shear_modulus, 0.9,
                            STEEL.density, area, inertia)
    errs = _mesh_errors(STEEL, ref, d, length, meshes)
    order = np.log2(errs[:-1] / errs[1:])
    assert np.all(errs > 0) and np.all(order > 1.9)
    assert np.max(errs[-1]) < 2e-4


def test_free_rotor_has_four_zero_frequency_modes():
    sec = ShaftSection(0.5, 0.04, 0.01, 10, STEEL)
    rot = assemble_rotor([sec], [Disk(3, 3.0, 0.01, 0.006)])
    w2 = scipy.linalg.eigh(rot.K, rot.M, eigvals_only=True)
    assert np.all(np.abs(w2[:4]) < 1e-9 * w2[4])
    assert w2[4] > 0
    # and the first flexible pair is a double (x, y) free-free mode
    assert w2[5] == pytest.approx(w2[4], rel=1e-9)


def test_symmetry_and_rayleigh_damping():
    secs = [ShaftSection(0.2, 0.04, 0.0, 4, STEEL), ShaftSection(0.3, 0.05, 0.02, 5, STEEL)]
    rot = assemble_rotor(secs, [Disk(4, 2.0, 0.02, 0.011)], rayleigh_alpha=3.0,
                         rayleigh_beta=1e-5)
    for a in (rot.M, rot.K, rot.C):
        np.testing.assert_allclose(a, a.T, rtol=0, atol=1e-12 * np.abs(a).max())
    np.testing.assert_allclose(rot.G, -rot.G.T, atol=0)
    np.testing.assert_allclose(rot.C, 3.0 * rot.M + 1e-5 * rot.K)
    assert np.all(np.linalg.eigvalsh(rot.M) > 0)
    assert rot.node_positions[-1] == pytest.approx(0.5) and rot.n_node == 10


def jeffcott(ip, idia, mass=10.0, length=0.6, d=0.02, alpha=0.0):
    """Centred disk on a (nearly) massless, shear-rigid shaft."""
    light = Material(2.11e11, 1e30, 1e-4)
    sec = ShaftSection(length / 2, d, 0.0, 3, light, shear_factor=1.0)
    rot = assemble_rotor([sec, sec], [Disk(3, mass, ip, idia)], rayleigh_alpha=alpha)
    ei = light.youngs_modulus * np.pi * d**4 / 64
    return rot, 48 * ei / length**3, 12 * ei / length


def stiff_pins(rot, k=1e13, c=0.0):
    return [constant_bearing(n, k * np.eye(2), c * np.eye(2)) for n in (0, rot.n_node - 1)]


def test_jeffcott_forward_and_backward_whirl_closed_form():
    """Centred disk: translation sqrt(k/m) independent of speed; tilt
    Id w^2 -+ Ip Omega w - k_theta = 0 (k_theta = 12 EI / L), forward above backward."""
    ip, idia = 0.1, 0.06
    rot, k, kt = jeffcott(ip, idia)
    speed = 800.0
    r = modal.eigen(rot, stiff_pins(rot), speed, 4)
    root = np.sqrt((ip * speed) ** 2 + 4 * idia * kt)
    wf, wb = (ip * speed + root) / (2 * idia), (-ip * speed + root) / (2 * idia)
    w = r.damped_frequency
    np.testing.assert_allclose(w[:2], np.sqrt(k / 10.0), rtol=1e-6)
    assert w[2] == pytest.approx(wb, rel=1e-6) and w[3] == pytest.approx(wf, rel=1e-6)
    assert r.whirl[2] == "backward" and r.whirl[3] == "forward"
    assert r.forward_fraction[3] > 1 - 1e-6 and r.forward_fraction[2] < 1e-6


def test_jeffcott_unbalance_response_closed_form():
    """Centred disk with Rayleigh mass damping (c = alpha m on the disk) on flexible
    isotropic bearings: k_eq = 1 / (1/k_s + 1/(2 k_b)), X = me W^2 / (k_eq - m W^2 + i c W),
    y = -i x (circular forward orbit); each journal moves k_eq X / (2 k_b)."""
    m, me, alpha, kb = 10.0, 1e-4, 20.0, 5e5
    rot, ks, _ = jeffcott(0.1, 0.06, mass=m, alpha=alpha)
    keq = 1 / (1 / ks + 1 / (2 * kb))
    bearings = [constant_bearing(n, kb * np.eye(2), np.zeros((2, 2))) for n in (0, 6)]
    speeds = np.linspace(50.0, 400.0, 8)
    q = modal.unbalance_response(rot, bearings, speeds, [(3, me, 0.0)])
    x_ref = me * speeds**2 / (keq - m * speeds**2 + 1j * alpha * m * speeds)
    np.testing.assert_allclose(q[:, 4 * 3 + X], x_ref, rtol=1e-5)
    np.testing.assert_allclose(q[:, 4 * 3 + Y], -1j * x_ref, rtol=1e-5)
    np.testing.assert_allclose(q[:, X], keq * x_ref / (2 * kb), rtol=1e-5)


def test_static_reactions_two_bearings_lever_rule():
    """Overhung shaft with a disk on two bearings: the reactions follow from force and
    moment balance of the whole rotor, and their sum is the weight."""
    secs = [ShaftSection(0.1, 0.03, 0.0, 2, STEEL), ShaftSection(0.4, 0.03, 0.0, 8, STEEL),
            ShaftSection(0.15, 0.03, 0.0, 3, STEEL)]
    disks = [Disk(13, 1.5, 0.003, 0.002), Disk(4, 0.8, 0.001, 0.0007)]
    rot = assemble_rotor(secs, disks)
    g = 9.81
    ra, rb = rot.static_reactions([2, 10], g)
    shaft_mass = STEEL.density * np.pi * 0.03**2 / 4 * 0.65
    weight = g * (shaft_mass + 1.5 + 0.8)
    za, zb = 0.1, 0.5
    moment = g * (shaft_mass * 0.325 + 1.5 * 0.65 + 0.8 * rot.node_positions[4])
    rb_ref = (moment - weight * za) / (zb - za)
    assert ra + rb == pytest.approx(weight, rel=1e-12)
    assert rb == pytest.approx(rb_ref, rel=1e-10)


def test_static_reactions_three_bearings_continuous_beam():
    """Uniform beam on three equally spaced supports under its own weight (two equal
    spans a, load w per length): reactions 3/8 wa, 10/8 wa, 3/8 wa (classical result,
    e.g. Roark's Formulas, continuous beams). EB: shear deformation off."""
    a = 0.4
    rot = assemble_rotor([ShaftSection(2 * a, 0.03, 0.0, 8, NO_SHEAR, shear_factor=1.0)])
    w = NO_SHEAR.density * np.pi * 0.03**2 / 4 * 9.81
    r = rot.static_reactions([0, 4, 8], 9.81)
    np.testing.assert_allclose(r, np.array([3, 10, 3]) / 8 * w * a, rtol=1e-10)
    q, _ = rot.static_deflection([0, 4, 8], 9.81)
    assert np.all(q[Y::4] <= 1e-15) and np.all(q[X::4] == 0)
    # each span is a propped cantilever (fixed at the middle support by symmetry):
    # sag w x (a^3 - 3 a x^2 + 2 x^3) / (48 EI) (AISC Manual, beam case 12), so
    # w a^4 / (192 EI) at x = a/2 (node 2); Hermite elements are nodally exact here.
    ei = NO_SHEAR.youngs_modulus * np.pi * 0.03**4 / 64
    assert q[4 * 2 + Y] == pytest.approx(-w * a**4 / (192 * ei), rel=1e-9)


def test_gravity_load_sums_to_weight_and_unbalance_force_rotates_forward():
    rot = assemble_rotor([ShaftSection(0.5, 0.04, 0.0, 5, STEEL)], [Disk(2, 1.0, 0.002, 0.001)])
    f = rot.gravity_load(9.81)
    assert f[Y::4].sum() == pytest.approx(-9.81 * rot.total_mass)
    assert np.all(f[X::4] == 0)
    u = rot.unbalance_force_amplitudes(2, 1e-4, phase=0.3)
    t = np.linspace(0, 1, 7)
    fx = np.real(u[8] * np.exp(1j * t))
    fy = np.real(u[9] * np.exp(1j * t))
    np.testing.assert_allclose(fx, 1e-4 * np.cos(t + 0.3))
    np.testing.assert_allclose(fy, 1e-4 * np.sin(t + 0.3))
    assert rot.static_reactions([0, 4], 0.0) == pytest.approx([0.0, 0.0])
    with pytest.raises(ValueError):
        rot.static_reactions([1], 9.81)


def test_gravity_sag_with_shear_deformation():
    """Simply supported thick beam under its weight: midspan sag
    5 w L^4 / (384 EI) + w L^2 / (8 kappa G A) (bending + shear, Timoshenko & Gere);
    the interdependent element with the consistent load is nodally exact."""
    length, d, kappa = 0.4, 0.1, 0.9
    rot = assemble_rotor([ShaftSection(length, d, 0.0, 4, STEEL, shear_factor=kappa)])
    q, r = rot.static_deflection([0, 4], 9.81)
    w = STEEL.density * np.pi * d**2 / 4 * 9.81
    ei = STEEL.youngs_modulus * np.pi * d**4 / 64
    kga = kappa * STEEL.shear_modulus * np.pi * d**2 / 4
    shear = w * length**2 / (8 * kga)
    bending = 5 * w * length**4 / (384 * ei)
    assert shear / (bending + shear) > 0.05
    assert q[4 * 2 + Y] == pytest.approx(-(bending + shear), rel=1e-12)
    assert r == pytest.approx([w * length / 2] * 2, rel=1e-12)

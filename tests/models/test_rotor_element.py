"""Timoshenko rotating beam element (thesis 2.4) against closed forms from the literature.

The element is built by quadrature of the energies; here it is compared entry by entry
with the closed-form matrices of Przemieniecki, "Theory of Matrix Structural Analysis"
(1968), sec. 5.6 (stiffness) and Friswell, Penny, Garvey & Lees, "Dynamics of Rotating
Machines" (2010), sec. 5.4.3 / Nelson (1980) (translational and rotary mass, gyroscopic).
"""
import numpy as np
import pytest

from gfb_casadi.models.rotor import (PHI_X, PHI_Y, X, Y, Disk, Material, ShaftSection,
                                     assemble_rotor, cowper_shear_factor, disk_from_geometry,
                                     element_matrices)
from gfb_casadi.models.rotor.element import element_properties

STEEL = Material(youngs_modulus=2.11e11, shear_modulus=8.12e10, density=7810.0)
# planar DOFs of each bending plane inside the 8x8 element, and the sign that maps the
# element DOF to the planar vector [w1, dw/dz_1, w2, dw/dz_2]
PLANE_X = ([0, 3, 4, 7], np.array([1, 1, 1, 1]))
PLANE_Y = ([1, 2, 5, 6], np.array([1, -1, 1, -1]))


def thick_element():
    sec = ShaftSection(0.05, 0.06, 0.02, 1, STEEL)
    return element_properties(sec, 0.05)


def planar(mat8, plane):
    idx, s = plane
    return s[:, None] * mat8[np.ix_(idx, idx)] * s[None, :]


def closed_form_stiffness(p):
    l, phi = p.length, p.shear_parameter
    return p.ei / (l**3 * (1 + phi)) * np.array([
        [12, 6 * l, -12, 6 * l],
        [6 * l, (4 + phi) * l**2, -6 * l, (2 - phi) * l**2],
        [-12, -6 * l, 12, -6 * l],
        [6 * l, (2 - phi) * l**2, -6 * l, (4 + phi) * l**2]])


def closed_form_mass(p):
    l, f = p.length, p.shear_parameter
    mt = p.rho_area * l / (840 * (1 + f) ** 2) * np.array([
        [312 + 588 * f + 280 * f**2, (44 + 77 * f + 35 * f**2) * l,
         108 + 252 * f + 140 * f**2, -(26 + 63 * f + 35 * f**2) * l],
        [0, (8 + 14 * f + 7 * f**2) * l**2, (26 + 63 * f + 35 * f**2) * l,
         -(6 + 14 * f + 7 * f**2) * l**2],
        [0, 0, 312 + 588 * f + 280 * f**2, -(44 + 77 * f + 35 * f**2) * l],
        [0, 0, 0, (8 + 14 * f + 7 * f**2) * l**2]])
    mr = p.rho_inertia / (30 * (1 + f) ** 2 * l) * np.array([
        [36, (3 - 15 * f) * l, -36, (3 - 15 * f) * l],
        [0, (4 + 5 * f + 10 * f**2) * l**2, (-3 + 15 * f) * l, (-1 - 5 * f + 5 * f**2) * l**2],
        [0, 0, 36, (-3 + 15 * f) * l],
        [0, 0, 0, (4 + 5 * f + 10 * f**2) * l**2]])
    sym = lambda a: np.triu(a) + np.triu(a, 1).T  # noqa: E731
    return sym(mt), sym(mr)


def test_stiffness_matches_przemieniecki_in_both_planes():
    p = thick_element()
    assert p.shear_parameter > 0.3          # genuinely shear-deformable
    _, k, _ = element_matrices(p)
    ref = closed_form_stiffness(p)
    for plane in (PLANE_X, PLANE_Y):
        np.testing.assert_allclose(planar(k, plane), ref, rtol=1e-12, atol=1e-9 * ref.max())
    # no coupling between the planes
    assert np.abs(k[np.ix_(PLANE_X[0], PLANE_Y[0])]).max() == 0.0


def test_mass_matches_nelson_friswell_closed_form():
    p = thick_element()
    m, _, _ = element_matrices(p)
    mt, mr = closed_form_mass(p)
    for plane in (PLANE_X, PLANE_Y):
        np.testing.assert_allclose(planar(m, plane), mt + mr, rtol=1e-12,
                                   atol=1e-12 * np.abs(mt).max())


def test_gyroscopic_is_polar_rotary_kernel_and_skew():
    """G couples phi_x with phi_y through 2 x (rotary inertia pattern), Nelson (1980):
    in planar terms G[y-plane, x-plane] = -M_R(rho J) with the y-plane slope = -phi_x."""
    p = thick_element()
    m, k, g = element_matrices(p)
    np.testing.assert_allclose(g, -g.T, atol=0)
    _, mr = closed_form_mass(p)
    polar = 2 * mr                                    # rho J = 2 rho I (circular section)
    iy, sy = PLANE_Y
    ix, sx = PLANE_X
    block = sy[:, None] * g[np.ix_(iy, ix)] * sx[None, :]
    np.testing.assert_allclose(block, -polar, rtol=1e-12, atol=1e-12 * polar.max())
    assert np.abs(g[np.ix_(ix, ix)]).max() == 0.0 and np.abs(g[np.ix_(iy, iy)]).max() == 0.0


def test_euler_bernoulli_limit_sign_convention():
    """phi_y = +dx/dz and phi_x = -dy/dz: for the classical EB element the moment
    entry K[x1, phi_y1] is +6EI/l^2 and K[y1, phi_x1] is -6EI/l^2 (Friswell eq. 5.56)."""
    mat = Material(2.11e11, 1e30, 7810.0)
    p = element_properties(ShaftSection(0.1, 0.01, 0.0, 1, mat, shear_factor=1.0), 0.1)
    _, k, _ = element_matrices(p)
    assert k[X, PHI_Y] == pytest.approx(6 * p.ei / 0.1**2, rel=1e-9)
    assert k[Y, PHI_X] == pytest.approx(-6 * p.ei / 0.1**2, rel=1e-9)


def test_rigid_body_motions_strain_free_and_inertia_exact():
    """The four rigid motions (two translations, two tilts about the centre) give
    K r = 0, and r^T M r is the exact mass / diametral inertia of the tube."""
    sec = ShaftSection(0.3, 0.06, 0.02, 3, STEEL)
    rot = assemble_rotor([sec])
    z = rot.node_positions - 0.15
    n = rot.n_node
    rig = np.zeros((rot.ndof, 4))
    rig[X::4, 0] = 1
    rig[Y::4, 1] = 1
    rig[X::4, 2] = z
    rig[PHI_Y::4, 2] = 1          # tilt about y: x = z phi_y
    rig[Y::4, 3] = -z
    rig[PHI_X::4, 3] = 1          # tilt about x: y = -z phi_x
    assert np.abs(rot.K @ rig).max() < 1e-6 * np.abs(rot.K).max() * 1e-3
    area = np.pi * (0.06**2 - 0.02**2) / 4
    mass = STEEL.density * area * 0.3
    i_d = mass * (3 * (0.03**2 + 0.01**2) + 0.3**2) / 12       # tube about a diameter
    gram = rig.T @ rot.M @ rig
    np.testing.assert_allclose(np.diag(gram), [mass, mass, i_d, i_d], rtol=1e-12)
    assert n == 4


def test_cowper_published_values():
    """Cowper (1966), J. Appl. Mech. 33, Table 1: solid circle 6(1+nu)/(7+6nu),
    thin-walled tube 2(1+nu)/(4+3nu)."""
    nu = 0.3
    assert cowper_shear_factor(1.0, 0.0, nu) == pytest.approx(6 * 1.3 / 8.8)
    assert cowper_shear_factor(1.0, 1.0 - 1e-9, nu) == pytest.approx(2 * 1.3 / 4.9, rel=1e-6)


def test_disk_from_geometry_equals_short_tube_inertia():
    """A disk of given geometry has the mass, polar inertia and diametral inertia of
    the same tube modelled as a (rigid) shaft section (independent: FE integration)."""
    d = disk_from_geometry(0, 0.2, 0.04, 0.03, 7800.0)
    tube = assemble_rotor([ShaftSection(0.03, 0.2, 0.04, 1, Material(2e11, 8e10, 7800.0))])
    z = tube.node_positions - 0.015
    tx = np.zeros(tube.ndof)
    tx[X::4] = 1
    tilt = np.zeros(tube.ndof)
    tilt[X::4] = z
    tilt[PHI_Y::4] = 1
    tilt_x = np.zeros(tube.ndof)
    tilt_x[Y::4] = -z
    tilt_x[PHI_X::4] = 1
    assert d.mass == pytest.approx(tx @ tube.M @ tx, rel=1e-12)
    assert d.diametral_inertia == pytest.approx(tilt @ tube.M @ tilt, rel=1e-12)
    assert d.polar_inertia == pytest.approx(tilt_x @ tube.G @ tilt, rel=1e-12)


def test_disk_adds_to_mass_and_gyroscopic_matrix():
    sec = ShaftSection(0.2, 0.03, 0.0, 2, STEEL)
    bare = assemble_rotor([sec])
    disk = Disk(1, 2.0, 0.01, 0.006)
    rot = assemble_rotor([sec], [disk])
    dm = rot.M - bare.M
    dg = rot.G - bare.G
    i = 4
    assert np.diag(dm)[i:i + 4] == pytest.approx([2.0, 2.0, 0.006, 0.006])
    assert dg[i + PHI_X, i + PHI_Y] == pytest.approx(0.01)
    assert dg[i + PHI_Y, i + PHI_X] == pytest.approx(-0.01)
    assert rot.total_mass == pytest.approx(bare.total_mass + 2.0)

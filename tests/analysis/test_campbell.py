"""Campbell diagrams whose columns are modes: against an independent reference, each
eigenpair (lambda, phi) of (lambda^2 M + lambda D(Omega) + K(Omega)) phi = 0 continued in
speed by Newton's method on fine steps (an analytic branch: it crosses where modes are
decoupled and veers where they are coupled), and the critical speeds against their
definition omega_d(Omega) = Omega."""
import numpy as np
import pytest

from gfb_casadi.analysis import modal
from gfb_casadi.analysis.campbell import campbell, mac
from gfb_casadi.models.rotor import (BearingCoefficients, Disk, Material, ShaftSection,
                                     assemble_rotor, constant_bearing, system_matrices)

STEEL = Material(2.11e11, 8.12e10, 7810.0)
LIGHT = Material(2.11e11, 1e30, 1e-4)


def newton_path(model, bearings, speeds, lam, phi, substeps=20):
    """lambda (n_speed,) of the eigenpair (lam, phi) at speeds[0], continued over
    ``speeds`` with ``substeps`` Newton-corrected steps per interval: unknowns (lambda,
    phi), equations Q(lambda) phi = 0 and c^H phi = 1 with c the previous phi."""
    out = [lam]
    for a, b in zip(speeds[:-1], speeds[1:]):
        for s in np.linspace(a, b, substeps + 1)[1:]:
            m, d, k = system_matrices(model, bearings, s)
            c = phi / np.vdot(phi, phi)
            for _ in range(30):
                q = lam ** 2 * m + lam * d + k
                r = np.r_[q @ phi, np.vdot(c, phi) - 1.0]
                jac = np.block([[q, ((2 * lam * m + d) @ phi)[:, None]],
                                [c.conj()[None, :], np.zeros((1, 1))]])
                step = np.linalg.solve(jac, -r)
                phi, lam = phi + step[:-1], lam + step[-1]
                if np.max(np.abs(step)) < 1e-13 * max(1.0, abs(lam)):
                    break
        out.append(lam)
    return np.array(out)


def references(model, bearings, speeds, n_modes):
    """The first n_modes modes at speeds[0] (by frequency), each continued by Newton."""
    m, d, k = system_matrices(model, bearings, speeds[0])
    lam, vec = modal.quadratic_eigen(m, d, k)
    up = np.flatnonzero(lam.imag > 1e-6 * np.abs(lam))
    first = up[np.argsort(lam[up].imag)][:n_modes]
    return np.array([newton_path(model, bearings, speeds, lam[j], vec[:, j])
                     for j in first]).T                         # (n_speed, n_modes)


def gyroscopic_rotor():
    """Steel shaft with a disk of large polar inertia at mid-span on stiff isotropic
    bearings: the falling backward tilt mode crosses the (symmetric, decoupled)
    forward and backward bending modes near 2800 rad/s."""
    rot = assemble_rotor([ShaftSection(0.8, 0.03, 0.0, 8, STEEL)], [Disk(4, 5.0, 0.12, 0.06)])
    return rot, [constant_bearing(n, 1e7 * np.eye(2), 50 * np.eye(2)) for n in (0, 8)]


def test_a_falling_backward_mode_crosses_the_forward_mode():
    rot, bearings = gyroscopic_rotor()
    speeds = np.linspace(250.0, 6000.0, 24)
    c = campbell(rot, bearings, speeds, 4)
    ref = references(rot, bearings, speeds, 4)
    np.testing.assert_allclose(c.eigenvalues, ref, rtol=1e-9)
    # the ranks change (joining by frequency rank would veer here) ...
    assert np.any(np.argsort(c.damped_frequency[0]) != np.argsort(c.damped_frequency[-1]))
    # ... the columns keep their whirl: backward, forward, backward, forward
    assert (c.whirl == [-1, 1, -1, 1]).all()
    assert np.nanmin(c.mac) > 0.99


def test_critical_speeds_solve_their_definition():
    """omega_d(Omega) = Omega of the forward bending mode and the forward tilt mode,
    checked by an eigen-analysis at each critical speed."""
    rot, bearings = gyroscopic_rotor()
    c = campbell(rot, bearings, np.linspace(250.0, 6000.0, 24), 4)
    assert len(c.critical_speeds) == 2 and list(c.critical_modes) == [1, 3]
    for s, j in zip(c.critical_speeds, c.critical_modes):
        r = modal.eigen(rot, bearings, s, 8)
        assert np.min(np.abs(r.damped_frequency[r.forward] - s)) < 1e-7 * s


def planar_pair(coupling):
    """A disk of no polar inertia on a stiff massless shaft (48 EI / L^3 = 6e6 N/m) on
    soft supports, 3e5 N/m in y and stiffening with speed in x (1e5 (1 + Omega / 1000)
    N/m), coupled by kxy = kyx = coupling: without coupling the x and y modes cross at
    2000 rad/s; with it they veer."""
    sec = ShaftSection(0.3, 0.04, 0.0, 3, LIGHT, shear_factor=1.0)
    rot = assemble_rotor([sec, sec], [Disk(3, 10.0, 0.0, 0.0)])

    def coefficients(speed):
        k = np.array([[1e5 * (1 + speed / 1000.0), coupling], [coupling, 3e5]])
        return k, 20.0 * np.eye(2)
    return rot, [BearingCoefficients(n, coefficients) for n in (0, 6)]


@pytest.mark.parametrize("coupling", [0.0, 3e4])
def test_crossings_cross_and_veerings_veer(coupling):
    rot, bearings = planar_pair(coupling)
    # a grid that steps over 2000 rad/s, where the decoupled modes are equal and
    # Newton's reference would be singular
    speeds = np.linspace(510.0, 4010.0, 15)
    c = campbell(rot, bearings, speeds, 2)
    ref = references(rot, bearings, speeds, 2)
    np.testing.assert_allclose(c.eigenvalues, ref, rtol=1e-8)
    lower_first = c.damped_frequency[:, 0] < c.damped_frequency[:, 1]
    if coupling == 0.0:
        assert lower_first[0] and not lower_first[-1]           # they cross
    else:
        # coupled: the branches do not cross, the shapes exchange over the veering
        assert lower_first.all()
        assert mac(c.shapes[0], c.shapes[-1])[0, 0] < 0.2


def test_a_crossing_met_exactly_on_a_grid_speed_keeps_the_directions():
    """At 2000 rad/s the decoupled x and y modes are one double eigenvalue: any
    combination is a mode. The followed x mode stays x (and y stays y) through it."""
    rot, bearings = planar_pair(0.0)
    speeds = np.linspace(500.0, 4000.0, 15)
    assert 2000.0 in speeds
    c = campbell(rot, bearings, speeds, 2)
    x, y = np.abs(c.shapes[:, 0::4]).sum(axis=1), np.abs(c.shapes[:, 1::4]).sum(axis=1)
    assert np.all(x[:, 0] > 1e6 * y[:, 0]) and np.all(y[:, 1] > 1e6 * x[:, 1])
    assert np.isfinite(c.damped_frequency).all() and np.nanmin(c.mac) > 0.99


def test_mac_is_one_for_the_same_shape_and_zero_across_whirl():
    x = np.array([1.0, 0.3, -0.2])
    fwd = np.ravel(np.column_stack([x, -1j * x]))        # (x, y) per node, y = -i x
    bwd = np.ravel(np.column_stack([x, 1j * x]))
    m = mac(np.c_[fwd, bwd], np.c_[2j * fwd, bwd])
    np.testing.assert_allclose(m, np.eye(2), atol=1e-15)

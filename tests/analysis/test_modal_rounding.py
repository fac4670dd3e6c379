"""Modal results that must not depend on rounding: planar modes (forward fraction 0.5 to
1e-14), degenerate pairs cut by n_modes, and mode-shape normalisation with tied
amplitudes, each checked under 1e-15 relative perturbations of the stiffness matrix
(the size of the differences between BLAS kernels) and against closed forms."""
import numpy as np
import pytest

from gfb_casadi.analysis import modal
from gfb_casadi.analysis.campbell import campbell
from gfb_casadi.models.rotor import (Disk, Material, ShaftSection, X, Y, assemble_rotor,
                                     constant_bearing)

LIGHT = Material(2.11e11, 1e30, 1e-4)       # (nearly) massless, shear-rigid shaft
STEEL = Material(2.11e11, 8.12e10, 7810.0)


def perturbed(monkeypatch, seed):
    """Make modal.system_matrices return K * (1 + 1e-15 u), u uniform in (-1, 1)."""
    original = modal.system_matrices
    rng = np.random.default_rng(seed)

    def system_matrices(model, bearings, speed):
        m, d, k = original(model, bearings, speed)
        if seed:
            k = k * (1 + 1e-15 * rng.uniform(-1, 1, k.shape))
            k = (k + k.T) / 2
        return m, d, k
    monkeypatch.setattr(modal, "system_matrices", system_matrices)


def rotated_orthotropic(kx, ky, angle):
    r = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    return r @ np.diag([kx, ky]) @ r.T


def jeffcott_planar():
    """Point mass m = 10 kg centred on a massless shaft (k_s = 48 EI/L^3) on undamped
    supports of stiffness kx, ky along axes turned 0.4 rad: no gyroscopic coupling
    (zero polar inertia), so every mode is planar, of frequency sqrt(k_eff / m) along
    each principal axis, k_eff = 1 / (1 / k_s + 1 / (2 k_b)), whatever the speed."""
    length, d, mass = 0.6, 0.02, 10.0
    sec = ShaftSection(length / 2, d, 0.0, 3, LIGHT, shear_factor=1.0)
    rot = assemble_rotor([sec, sec], [Disk(3, mass, 0.0, 0.0)])
    ks = 48 * LIGHT.youngs_modulus * np.pi * d ** 4 / 64 / length ** 3
    kb = (2e5, 6e5)
    k = rotated_orthotropic(*kb, 0.4)
    bearings = [constant_bearing(n, k, np.zeros((2, 2))) for n in (0, 6)]
    exact = [np.sqrt(1 / (1 / ks + 1 / (2 * b)) / mass) for b in kb]
    return rot, bearings, np.array(exact)


@pytest.mark.parametrize("seed", range(6))
def test_planar_modes_give_their_critical_speeds_under_rounding(monkeypatch, seed):
    perturbed(monkeypatch, seed)
    rot, bearings, exact = jeffcott_planar()
    speeds = np.linspace(0.0, 1500.0, 151)
    c = campbell(rot, bearings, speeds, 2)
    assert np.all(np.abs(c.forward_fraction - 0.5) < modal.WHIRL_TOL)
    assert np.all(c.whirl == 0)                        # planar: not forward ...
    r = modal.eigen(rot, bearings, 700.0, 2)
    assert list(r.whirl) == ["planar", "planar"]
    # ... but an unbalance excites it: one critical speed per mode, at its frequency
    # (constant over speed, so linear interpolation is exact)
    assert exact.max() < 1500.0
    np.testing.assert_allclose(c.critical_speeds, exact, rtol=1e-9)
    np.testing.assert_array_equal(c.critical_modes, [0, 1])


@pytest.mark.parametrize("seed", range(6))
def test_an_odd_number_of_modes_keeps_a_pure_whirl(monkeypatch, seed):
    """Isotropic rotor at rest: every frequency is double; with n_modes = 3 the third
    mode is one member of the second pair, split before the list is cut into the pure
    backward whirl (forward fraction 0), not an arbitrary mix."""
    perturbed(monkeypatch, seed)
    rot = assemble_rotor([ShaftSection(0.5, 0.03, 0.0, 10, STEEL)],
                         [Disk(4, 1.2, 0.002, 0.0012)])
    iso = [constant_bearing(n, 1e6 * np.eye(2), 100 * np.eye(2)) for n in (1, 9)]
    r = modal.eigen(rot, iso, 0.0, 3)
    np.testing.assert_allclose(r.forward_fraction, [0.0, 1.0, 0.0], atol=1e-9)
    assert list(r.whirl) == ["backward", "forward", "backward"]


def test_mode_shapes_are_normalised_the_same_way_under_rounding(monkeypatch):
    """Circular whirl (|x| = |y| at each node) and a symmetric rotor (equal amplitudes at
    mirrored nodes) tie the largest entry; the reference is the first of the ties in
    the order x_0, y_0, x_1, ..., so the stored shape is the same for every rounding."""
    rot = assemble_rotor([ShaftSection(0.5, 0.03, 0.0, 10, STEEL)],
                         [Disk(5, 1.2, 0.002, 0.0012)])
    iso = [constant_bearing(n, 1e6 * np.eye(2), 100 * np.eye(2)) for n in (1, 9)]
    shapes = []
    for seed in range(8):
        with monkeypatch.context() as m:
            perturbed(m, seed)
            shapes.append(modal.eigen(rot, iso, 1000.0, 4).shapes)
    def ones(s):
        """The entries of each mode that are 1 (to rounding): the reference."""
        return [np.flatnonzero(np.abs(c - 1.0) < 1e-14).tolist() for c in s.T]
    reference = ones(shapes[0])
    assert all(len(r) == 1 for r in reference)
    for s in shapes:
        # the same entry is the reference in every run; the shapes of this nearly
        # double pair move by 1e-6 under the perturbation
        assert ones(s) == reference
        np.testing.assert_allclose(s, shapes[0], atol=1e-4)
    trans = np.vstack([shapes[0][X::4], shapes[0][Y::4]])
    assert np.all(np.abs(np.max(np.abs(trans), axis=0) - 1.0) <= modal.SHAPE_TIE)

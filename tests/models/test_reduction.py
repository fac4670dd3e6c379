"""Guyan and Craig-Bampton reduction against the full model."""
import numpy as np
import pytest
import scipy.linalg

from gfb_casadi.models.rotor import (Disk, Material, ShaftSection, assemble_rotor,
                                     bearing_matrices, constant_bearing, dofs)
from gfb_casadi.models.rotor import reduction

STEEL = Material(youngs_modulus=2.11e11, shear_modulus=8.12e10, density=7810.0)


@pytest.fixture(scope="module")
def rotor():
    """Uniform flexible shaft, 0.8 m, two disks, 16 elements; bearings at nodes 2, 14."""
    secs = [ShaftSection(0.8, 0.03, 0.0, 16, STEEL)]
    return assemble_rotor(secs, [Disk(6, 2.0, 0.004, 0.0025), Disk(10, 2.0, 0.004, 0.0025)],
                          rayleigh_beta=1e-6)


BEARINGS = [constant_bearing(n, 1e6 * np.eye(2), np.zeros((2, 2))) for n in (2, 14)]


def undamped(model, n):
    """Lowest n distinct undamped frequencies [rad/s] on BEARINGS at speed 0."""
    kb, _ = bearing_matrices(model, BEARINGS, 0.0)
    w2 = scipy.linalg.eigh(model.K + kb, model.M, eigvals_only=True)
    return np.sqrt(w2[::2][:n])


def test_guyan_is_exact_for_static_deflection(rotor):
    """Loads on master DOFs only: Guyan gives the full static solution (2.4.27)."""
    masters = dofs([2, 6, 10, 14])
    red = reduction.guyan(rotor, masters)
    kb_full, _ = bearing_matrices(rotor, BEARINGS, 0.0)
    kb_red, _ = bearing_matrices(red, BEARINGS, 0.0)
    f = np.zeros(rotor.ndof)
    f[masters] = np.random.default_rng(1).normal(size=len(masters))
    q_full = np.linalg.solve(rotor.K + kb_full, f)
    q_red = red.expand(np.linalg.solve(red.K + kb_red, red.T.T @ f))
    np.testing.assert_allclose(q_red, q_full, rtol=1e-9, atol=1e-12 * np.abs(q_full).max())


def test_guyan_converges_monotonically_as_masters_are_added(rotor):
    """Guyan is a Rayleigh-Ritz projection: nested master sets give upper bounds that
    decrease towards the full frequencies, exact when every node is a master."""
    full = undamped(rotor, 4)
    sets = [[2, 6, 10, 14], [0, 2, 4, 6, 8, 10, 12, 14, 16], list(range(17))]
    prev = np.inf
    for nodes in sets:
        w = undamped(reduction.reduce(rotor, "guyan", nodes), 4)
        assert np.all(w >= full * (1 - 1e-10))
        assert np.all(w <= prev * (1 + 1e-10))
        prev = w
    np.testing.assert_allclose(prev, full, rtol=1e-10)
    coarse = undamped(reduction.reduce(rotor, "guyan", sets[1]), 4)
    assert np.max(coarse / full - 1) < 0.01


def test_component_modes_more_accurate_than_guyan(rotor):
    nodes = [2, 6, 10, 14]
    full = undamped(rotor, 4)
    g = undamped(reduction.reduce(rotor, "guyan", nodes), 4)
    cb = undamped(reduction.reduce(rotor, "component_modes", nodes, n_modes=8), 4)
    err_g, err_cb = np.abs(g / full - 1), np.abs(cb / full - 1)
    assert np.all(err_cb < err_g / 10)
    assert np.all(cb >= full * (1 - 1e-10))           # also a Ritz upper bound
    every = undamped(reduction.component_modes(rotor, dofs(nodes), 10_000), 4)
    np.testing.assert_allclose(every, full, rtol=1e-9)  # complete basis: exact


def test_reduced_matrices_keep_structure(rotor):
    red = reduction.reduce(rotor, "component_modes", [2, 14], n_modes=6)
    assert red.M.shape == (8 + 6, 8 + 6) and red.T.shape == (rotor.ndof, 14)
    np.testing.assert_allclose(red.G, -red.G.T, atol=0)
    np.testing.assert_allclose(red.M, red.M.T, atol=0)
    np.testing.assert_allclose(red.C, 1e-6 * red.K, rtol=1e-9, atol=1e-9 * np.abs(red.C).max())
    # master rows of T are the identity: master coordinates are physical DOFs
    np.testing.assert_allclose(red.T[red.master_dofs, :8], np.eye(8))
    assert red.ndof == rotor.ndof and red.n_node == rotor.n_node


def test_frequency_error_reports_reduced_vs_full(rotor):
    red = reduction.reduce(rotor, "guyan", [2, 6, 10, 14])
    err = reduction.frequency_error(rotor, red, BEARINGS, 0.0, 4)
    full = undamped(rotor, 2)
    # light stiffness damping barely moves the frequencies; each is a double (x, y)
    np.testing.assert_allclose(err.full[::2], full, rtol=1e-5)
    np.testing.assert_allclose(err.relative_error, err.reduced / err.full - 1)
    assert np.all(err.relative_error > 0)


def test_guyan_rejects_bad_masters(rotor):
    with pytest.raises(ValueError):
        reduction.guyan(rotor, [0, 0, 1])
    with pytest.raises(ValueError):
        reduction.reduce(rotor, "modal_truncation", [2, 14])

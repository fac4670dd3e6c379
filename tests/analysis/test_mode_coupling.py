"""The first-order modal coupling of a harmonic modulation
(gfb_casadi/analysis/mode_coupling.py): against eigenvalue perturbation (finite
differences), the exact symmetry zero of a symmetric two-mass system modulated in phase,
and the Floquet exponents of the modulated system at a difference combination resonance
(monodromy by time integration)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gfb_casadi.analysis.mode_coupling import (coupled_partner, difference_coupling,
                                               modal_coupling)


def two_mass(kc=0.8, c=0.02):
    """State matrix (4, 4) of two unit masses on unit springs coupled by kc, with
    light damping c: modes (1, 1) at 1 rad/s and (1, -1) at sqrt(1 + 2 kc) rad/s."""
    K = np.array([[1 + kc, -kc], [-kc, 1 + kc]])
    C = c * np.eye(2)
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-K, -C]])


def stiffness_modulation(dk):
    """(4, 4) state-matrix amplitude of a stiffness modulation diag(dk)."""
    B = np.zeros((4, 4))
    B[2:, :2] = -np.diag(dk)
    return B


def upper_modes(lam):
    up = np.flatnonzero(lam.imag > 0)
    return up[np.argsort(lam.imag[up])]


def test_diagonal_is_the_eigenvalue_derivative():
    rng = np.random.default_rng(3)
    A = two_mass() + 0.05 * rng.standard_normal((4, 4))
    Bc = rng.standard_normal((4, 4))
    lam, V, Gp, Gm = modal_coupling(A, Bc, np.zeros((4, 4)))
    eps = 1e-6
    lp = np.linalg.eigvals(A + eps * Bc)
    lm = np.linalg.eigvals(A - eps * Bc)
    for k in range(4):
        d = (lp[np.argmin(abs(lp - lam[k]))] - lm[np.argmin(abs(lm - lam[k]))]) / (2 * eps)
        assert abs(d - (Gp[k, k] + Gm[k, k])) < 1e-7 * max(1.0, abs(d))
    assert np.allclose(A @ V, V * lam[None, :], atol=1e-12)


def test_symmetric_modulation_does_not_couple_opposite_symmetry():
    A = two_mass()
    lam, _, Gp, Gm = modal_coupling(A, stiffness_modulation([0.1, 0.1]), np.zeros((4, 4)))
    lo, hi = upper_modes(lam)
    assert abs(difference_coupling(lam, Gp, Gm, lo, hi)) < 1e-15
    # one end modulated: the pair couples; undamped, mass-normalised modes phi_j give
    # Gp[2, 1] = i k12 / (4 w2), Gm[1, 2] = i k12 / (4 w1), k12 = phi_2^T dK phi_1 = dk / 2
    lam, _, Gp, Gm = modal_coupling(A, stiffness_modulation([0.1, 0.0]), np.zeros((4, 4)))
    lo, hi = upper_modes(lam)
    w1, w2 = 1.0, np.sqrt(1 + 2 * 0.8)
    assert difference_coupling(lam, Gp, Gm, lo, hi) == pytest.approx(
        -(0.1 / 2) ** 2 / (16 * w1 * w2), rel=2e-2)    # damping 0.02 shifts it slightly


def test_partner_skips_uncoupled_nearer_gap():
    """Three masses in a symmetric chain modulated at both ends in phase: the
    antisymmetric mode is uncoupled from the two symmetric ones, so the partner of the
    lowest mode is the far symmetric one even for the antisymmetric mode's gap."""
    K = np.array([[2.0, -1, 0], [-1, 2, -1], [0, -1, 2]])
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-K, -0.01 * np.eye(3)]])
    B = np.zeros((6, 6))
    B[3:, :3] = -np.diag([0.1, 0.0, 0.1])
    lam, _, Gp, Gm = modal_coupling(A, B, np.zeros((6, 6)))
    up = upper_modes(lam)                              # (1, r, 1), (1, 0, -1), (1, -r, 1)
    c = up[0]
    gap_anti = lam[up[1]].imag - lam[c].imag
    assert coupled_partner(lam, Gp, Gm, c, gap_anti, up) == up[2]
    B[3:, :3] = -np.diag([0.1, 0.0, 0.0])              # one end: all pairs couple
    lam, _, Gp, Gm = modal_coupling(A, B, np.zeros((6, 6)))
    assert coupled_partner(lam, Gp, Gm, c, gap_anti, up) == up[1]


def test_averaged_exponents_match_floquet_at_difference_resonance():
    """At w = omega_2 - omega_1 the averaged pair's exponents (module docstring) against
    the Floquet exponents of the modulated system (monodromy over 2 pi / w); the
    averaging error is of second order in the modulation."""
    A = two_mass(c=0.0)
    A[2:, 2:] = -0.02 * (-A[2:, :2])                   # C = 0.02 K: modal damping differs
    B = stiffness_modulation([0.08, 0.0])
    lam, _, Gp, Gm = modal_coupling(A, B, np.zeros((4, 4)))
    lo, hi = upper_modes(lam)
    w = lam[hi].imag - lam[lo].imag
    T = 2 * np.pi / w
    mono = solve_ivp(lambda t, z: ((A + B * np.cos(w * t)) @ z.reshape(4, 4)).ravel(),
                     (0, T), np.eye(4).ravel(), method="DOP853", rtol=1e-12,
                     atol=1e-14).y[:, -1].reshape(4, 4)
    floquet = np.sort(np.log(np.abs(np.linalg.eigvals(mono))) / T)
    d = (lam[hi] - 1j * w - lam[lo]) / 2
    root = np.sqrt(d * d + difference_coupling(lam, Gp, Gm, lo, hi))
    mean = (lam[lo] + lam[hi] - 1j * w) / 2
    averaged = np.sort([(mean + root).real, (mean - root).real])
    unexcited = np.sort([lam[lo].real, lam[hi].real])
    shift = np.abs(averaged - unexcited).max()
    assert shift > 1e-3                                # the resonance moves the damping
    for a in averaged:                                 # each pair of multipliers is double
        assert np.min(np.abs(floquet - a)) < 0.03 * shift

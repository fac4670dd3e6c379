"""Equilibrium of the nonlinear rotor-GFB system and its linearisation (analysis/equilibrium.py)."""
import numpy as np
import pytest

from gfb_casadi.analysis import modal
from gfb_casadi.analysis.equilibrium import (foil_coefficients, initial_guess, linearise,
                                             solve_equilibrium)
from gfb_casadi.models.rotor import reduction
from gfb_casadi.models.bearings.foil.transient import TransientGFB
from gfb_casadi.models.rotor import Disk, Material, ShaftSection, assemble_rotor, constant_bearing
from gfb_casadi.models.system import FoilBearing, LinearBearing, RotorBearingSystem

AL = Material(70e9, 26.3e9, 2616.0)
GFB = dict(radius=0.015, length=0.03, clearance=31.06e-6, foil_start_angle=np.pi / 2,
           ambient_pressure=1e5, viscosity=1.8e-5, loss_factor=0.1, compliance=1.0)
SPEED = 3000.0


@pytest.fixture(scope="module")
def setup():
    """Thesis-like rotor (0.6 m x 0.03 m aluminium shaft, 1.4 kg mid disk, bearings at
    0.115 m and 0.485 m), Guyan-reduced, on two coarse reduced-model GFBs."""
    secs = [ShaftSection(0.115, 0.03, 0, 2, AL), ShaftSection(0.185, 0.03, 0, 3, AL),
            ShaftSection(0.185, 0.03, 0, 3, AL), ShaftSection(0.115, 0.03, 0, 2, AL)]
    rot = assemble_rotor(secs, [Disk(5, 1.4, 1.75e-3, 1.38e-3)], 0.0, 1e-5)
    red = reduction.guyan(rot, [4 * n + k for n in (0, 2, 5, 8, 10) for k in range(4)])
    tr = TransientGFB(**GFB, n_theta=20, model="reduced")
    sys_ = RotorBearingSystem(red, [FoilBearing("gfb1", 2, tr), FoilBearing("gfb2", 8, tr)],
                              static_load=red.T.T @ rot.gravity_load(9.81), name="t_eq",
                              compiled=False)
    eq = solve_equilibrium(sys_, SPEED)
    return rot, red, tr, sys_, eq


def test_equilibrium_balances_gravity_and_matches_bearing_alone(setup):
    rot, red, tr, sys_, eq = setup
    assert eq.success and eq.residual_norm < 1e-9
    weight = rot.total_mass * 9.81
    assert eq.forces[:, 1].sum() == pytest.approx(weight, rel=1e-9)
    assert np.abs(eq.forces[:, 0].sum()) < 1e-9 * weight
    # symmetric rotor: each bearing carries half the weight; the journal sits where the
    # bearing alone (steady film + foil, Newton on (x, y)) carries that load
    xy, _, ok = tr.equilibrium_at_load([0.0, 0.5 * weight / tr.force_scale], SPEED / tr.time_scale)
    assert ok
    assert np.allclose(eq.journals[0], xy * tr.clearance, rtol=1e-7, atol=1e-13)
    assert np.allclose(eq.journals[1], xy * tr.clearance, rtol=1e-7, atol=1e-13)


def test_eigenvalues_solve_rotor_equation_with_bearing_impedance(setup):
    """Each rotor eigenvalue lambda of the coupled Jacobian makes the rotor's dynamic
    stiffness, with the bearing impedance H(lambda) from the bearing-alone linearisation
    (C (lambda I - A)^-1 B + D), singular: an independent assembly of the same problem."""
    rot, red, tr, sys_, eq = setup
    lin = linearise(sys_, eq, n_modes=6)
    assert len(lin.mode_eigenvalues) == 6
    cf = tr.foil_damping(SPEED / tr.time_scale)
    for lam in lin.mode_eigenvalues:
        D = lam ** 2 * red.M + lam * (red.C + SPEED * red.G) + red.K
        for i, b in enumerate(sys_.bearings):
            off = sys_.offsets[i]
            A, B, C, Dm = tr.linearisation(eq.state[off:off + tr.n_state],
                                           [*eq.journals[i] / tr.clearance, 0, 0],
                                           SPEED / tr.time_scale, cf)
            s = lam / tr.time_scale
            Z = C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + Dm
            H = (Z[:, :2] + s * Z[:, 2:]) * tr.force_scale / tr.clearance     # N/m
            Tb = sys_.bearing_rows(b)
            D = D - Tb.T @ H @ Tb
        sv = np.linalg.svd(D, compute_uv=False)
        assert sv[-1] < 1e-8 * sv[0]


def test_eigenvalues_agree_with_modal_analysis_on_frequency_matched_coefficients(setup):
    """Fig 4.1.4c: modal analysis of the rotor on the foil bearings' linear coefficients
    (taken from the transient model at each mode's damped frequency) reproduces the
    nonlinear model's linearised eigenvalues to within 3 % of |lambda| (measured <= 2 %;
    the remainder is the coefficients' frequency dependence over the mode's decay)."""
    rot, red, tr, sys_, eq = setup
    lin = linearise(sys_, eq, n_modes=6)
    for lam in lin.mode_eigenvalues:
        K, C = foil_coefficients(sys_, eq, 0, [lam.imag])
        K2, C2 = foil_coefficients(sys_, eq, 1, [lam.imag])
        ref = modal.eigen(red, [constant_bearing(2, K[0], C[0]), constant_bearing(8, K2[0], C2[0])],
                          SPEED, 8).eigenvalues
        assert np.min(np.abs(ref - lam)) < 0.03 * abs(lam)


def test_eigenvalues_agree_with_modal_analysis_on_linear_approach_coefficients():
    """Same check with the coefficients of the linear approach (models/foil_bearing.py,
    axial-mean foil, the same model as the 2-D transient bearing used here), computed at
    each bearing's load from the equilibrium and at the whirl ratio of each mode."""
    from gfb_casadi.models.bearings.foil.static import FoilBearing as LinearApproach
    secs = [ShaftSection(0.115, 0.03, 0, 2, AL), ShaftSection(0.185, 0.03, 0, 3, AL),
            ShaftSection(0.185, 0.03, 0, 3, AL), ShaftSection(0.115, 0.03, 0, 2, AL)]
    rot = assemble_rotor(secs, [Disk(5, 1.4, 1.75e-3, 1.38e-3)], 0.0, 1e-5)
    red = reduction.guyan(rot, [4 * n + k for n in (0, 2, 5, 8, 10) for k in range(4)])
    tr = TransientGFB(**GFB, n_theta=16, n_z=3, model="full", clamp_width=1e-3)
    sys_ = RotorBearingSystem(red, [FoilBearing("gfb1", 2, tr), FoilBearing("gfb2", 8, tr)],
                              static_load=red.T.T @ rot.gravity_load(9.81), name="t_eq_lin",
                              compiled=False)
    eq = solve_equilibrium(sys_, SPEED)
    assert eq.success
    lin = linearise(sys_, eq, n_modes=6)
    la = LinearApproach(**GFB, n_theta=16, n_z=6, foil_model="axial_mean", clamp_width=1e-3)
    load = eq.forces[0, 1] / (GFB["ambient_pressure"] * GFB["radius"] ** 2)
    for lam in lin.mode_eigenvalues:
        co = la.coefficients(load, la.bearing_number(SPEED), whirl_ratio=lam.imag / SPEED)
        assert co.success
        K, C = la.to_si(co.K, co.C, SPEED)
        ref = modal.eigen(red, [constant_bearing(2, K, C), constant_bearing(8, K, C)],
                          SPEED, 8).eigenvalues
        assert np.min(np.abs(ref - lam)) < 0.03 * abs(lam)


def test_guess_on_stiff_linear_bearings_is_the_exact_equilibrium():
    """Stiff linear bearings (1e8 N/m, K ~ 1e9 in the rotor): the rigid-support guess with
    the journals moved by R/k is the exact equilibrium (K + K_b) q = F of the linear
    system; checked against a direct solve. Before the constraint rows were scaled, the
    journals were missed by 60 % and |f| was 3e3 times the gravity term."""
    steel = Material(211e9, 81.2e9, 7810.0)
    rot = assemble_rotor([ShaftSection(1.0, 0.05, 0.0, 10, steel)],
                         [Disk(5, 32.59, 0.32956, 0.17809)])
    k = 1e8
    bearings = [LinearBearing("l", 0, k * np.eye(2), np.zeros((2, 2))),
                LinearBearing("r", 10, k * np.eye(2), np.zeros((2, 2)))]
    F = rot.gravity_load(9.81)
    sys_ = RotorBearingSystem(rot, bearings, static_load=F, scales=(1e-5, 1e3, 1.0),
                              name="t_stiff", compiled=False)
    Kb = rot.K.copy()
    for node in (0, 10):
        Kb[4 * node, 4 * node] += k
        Kb[4 * node + 1, 4 * node + 1] += k
    q_direct = np.linalg.solve(Kb, F)
    y = initial_guess(sys_, 0.0)
    np.testing.assert_allclose(y[:sys_.n] * sys_.length_scale, q_direct,
                               atol=1e-9 * np.max(np.abs(q_direct)))
    eq = solve_equilibrium(sys_, 0.0)
    assert eq.success, eq.message

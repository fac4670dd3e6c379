"""Time integration (analysis/transient.py): nonlinear response against the linearised
model, slow run-up against the harmonic solution, integrators against each other."""
import numpy as np
import pytest

from gfb_casadi.analysis import modal
from gfb_casadi.analysis.equilibrium import foil_coefficients, solve_equilibrium
from gfb_casadi.analysis.transient import (constant_speed, envelope, integrate, node_displacements,
                                           revolution_times, run_up)
from gfb_casadi.models.rotor import reduction
from gfb_casadi.models.bearings.foil.transient import TransientGFB
from gfb_casadi.models.rotor import Disk, Material, ShaftSection, assemble_rotor, constant_bearing
from gfb_casadi.models.system import FoilBearing, LinearBearing, RotorBearingSystem, Unbalance

AL = Material(70e9, 26.3e9, 2616.0)
GFB = dict(radius=0.015, length=0.03, clearance=31.06e-6, foil_start_angle=np.pi / 2,
           ambient_pressure=1e5, viscosity=1.8e-5, loss_factor=0.1, compliance=1.0)
ME = 2.51 * 1e-3 / 3000          # G1 at 3000 rad/s service speed, kg m


def rotor():
    secs = [ShaftSection(0.115, 0.03, 0, 2, AL), ShaftSection(0.185, 0.03, 0, 3, AL),
            ShaftSection(0.185, 0.03, 0, 3, AL), ShaftSection(0.115, 0.03, 0, 2, AL)]
    rot = assemble_rotor(secs, [Disk(5, 1.4, 1.75e-3, 1.38e-3)], 0.0, 1e-5)
    return rot, reduction.guyan(rot, [4 * n + k for n in (0, 2, 5, 8, 10) for k in range(4)])


@pytest.fixture(scope="module")
def gfb_system():
    rot, red = rotor()
    tr = TransientGFB(**GFB, n_theta=20, model="reduced")
    sys_ = RotorBearingSystem(red, [FoilBearing("gfb1", 2, tr), FoilBearing("gfb2", 8, tr)],
                              static_load=red.T.T @ rot.gravity_load(9.81),
                              unbalances=[Unbalance(5, ME)], name="t_tr", compiled=False)
    return red, sys_


def test_small_unbalance_orbit_equals_linearised_response(gfb_system):
    """G1 unbalance keeps the journal near equilibrium: after 60 revolutions the orbit's
    half peak-to-peak equals the harmonic response of the rotor on the bearings' linear
    coefficients (from the transient model at synchronous whirl) -- measured 0.02 %."""
    red, sys_ = gfb_system
    w = 1500.0
    eq, res = constant_speed(sys_, w, 60, 32, method="cvodes", rtol=1e-8, atol=1e-10)
    assert res.success
    amp = envelope(res.speed, node_displacements(sys_, res.y, [2]), 32)[1][-1, 0]
    K, C = foil_coefficients(sys_, eq, 0, [w])
    Q = modal.unbalance_response(red, [constant_bearing(2, K[0], C[0]),
                                       constant_bearing(8, K[0], C[0])], [w], [(5, ME, 0.0)])[0]
    assert amp == pytest.approx(np.abs(Q[[8, 9]]), rel=2e-3)


def test_bdf_with_generated_jacobian_equals_cvodes(gfb_system):
    red, sys_ = gfb_system
    w = 1500.0
    eq = solve_equilibrium(sys_, w)
    t = revolution_times(w, 0.0, 5, 16)
    p = sys_.params(w, 0.0, 30.0, 1.0)              # 30 x G1: visibly nonlinear forces
    a = integrate(sys_, eq.state, t, p, method="BDF", rtol=1e-9, atol=1e-11)
    b = integrate(sys_, eq.state, t, p, method="cvodes", rtol=1e-9, atol=1e-11)
    assert a.success and b.success
    da, db = node_displacements(sys_, a.y, [2]), node_displacements(sys_, b.y, [2])
    scale = np.abs(da - da[0]).max()
    assert np.max(np.abs(da - db)) < 1e-5 * scale


def test_slow_run_up_follows_harmonic_response_on_linear_bearings():
    """Linear bearings, run-up 300 -> 600 rad/s at 100 rad/s^2: each revolution's
    half peak-to-peak follows the steady harmonic amplitude at that speed (1 %)."""
    rot, red = rotor()
    Kb = np.diag([1.0e6, 1.2e6])
    Cb = np.diag([200.0, 200.0])
    sys_ = RotorBearingSystem(red, [LinearBearing("a", 2, Kb, Cb), LinearBearing("b", 8, Kb, Cb)],
                              unbalances=[Unbalance(5, 1e-5)], scales=(1e-6, 1000.0, 1.0),
                              name="t_tr_lin", compiled=False)
    eq, res = run_up(sys_, (300.0, 600.0), 100.0, 32, method="cvodes", rtol=1e-8, atol=1e-8)
    assert eq.success and res.success
    sp, amp, _ = envelope(res.speed, node_displacements(sys_, res.y, [2]), 32)
    Q = modal.unbalance_response(red, [constant_bearing(2, Kb, Cb), constant_bearing(8, Kb, Cb)],
                                 sp, [(5, 1e-5, 0.0)])
    late = sp > 400.0                                          # start-up transient decayed
    ref = np.abs(Q[:, [8, 9]])
    assert np.max(np.abs(amp[late, 0] / ref[late] - 1)) < 0.01

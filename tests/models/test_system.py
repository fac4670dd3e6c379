"""Rotor + bearings ODE (models/system.py) against the rotor layer's modal analysis,
energy conservation, harmonic unbalance response, and the FD Jacobian."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gfb_casadi.analysis import modal
from gfb_casadi.models.rotor import reduction
from gfb_casadi.models.bearings.foil.transient import TransientGFB
from gfb_casadi.models.rotor import (Disk, Material, ShaftSection, assemble_rotor,
                                     constant_bearing)
from gfb_casadi.models.system import FoilBearing, LinearBearing, RotorBearingSystem, Unbalance

STEEL = Material(211e9, 81.2e9, 7810.0)
KB = np.array([[2.0e6, 3.0e5], [-2.0e5, 3.0e6]])
CB = np.array([[300.0, 20.0], [10.0, 400.0]])


def small_rotor(alpha=0.0, beta=2e-5):
    secs = [ShaftSection(0.4, 0.03, 0.0, 4, STEEL)]
    return assemble_rotor(secs, [Disk(2, 3.0, 0.01, 0.006)], alpha, beta)


def eig_system(sys_, speed):
    y0 = np.zeros(sys_.n_state)
    J = sys_.jacobian(0.0, y0, sys_.params(speed), sparse=False)
    return np.linalg.eigvals(J) * sys_.time_scale


@pytest.mark.parametrize("reduced", [False, True])
def test_linear_bearing_eigenvalues_equal_modal_analysis(reduced):
    rotor = small_rotor()
    model = reduction.guyan(rotor, [4 * n + k for n in (0, 2, 4) for k in range(4)]) if reduced else rotor
    bearings = [LinearBearing("a", 0, KB, CB), LinearBearing("b", 4, KB, CB)]
    sys_ = RotorBearingSystem(model, bearings, scales=(1e-5, 300.0, 10.0), name="t_sys_lin")
    speed = 800.0
    lam = eig_system(sys_, speed)
    ref = modal.eigen(model, [constant_bearing(0, KB, CB), constant_bearing(4, KB, CB)],
                      speed, 6).eigenvalues
    for l in ref:
        assert np.min(np.abs(lam - l)) < 1e-8 * abs(l)


def test_speed_table_interpolated_like_the_rotor_layer():
    rotor = small_rotor()
    speeds = [0.0, 1000.0]
    Kt = np.stack([KB, 3 * KB])
    Ct = np.stack([CB, 0.5 * CB])
    sys_ = RotorBearingSystem(rotor, [LinearBearing("a", 0, Kt, Ct, speeds),
                                      LinearBearing("b", 4, Kt, Ct, speeds)],
                              scales=(1e-5, 300.0, 10.0), name="t_sys_tab")
    lam = eig_system(sys_, 250.0)
    K, C = 1.5 * KB, 0.875 * CB                    # linear interpolation at 250 rad/s
    ref = modal.eigen(rotor, [constant_bearing(0, K, C), constant_bearing(4, K, C)], 250.0, 4)
    for l in ref.eigenvalues:
        assert np.min(np.abs(lam - l)) < 1e-8 * abs(l)


def test_energy_conserved_without_damping():
    """Undamped rotor on symmetric springs spinning at 1000 rad/s: gyroscopic forces do
    no work, so 1/2 v'Mv + 1/2 q'Kq (incl. bearings) stays constant."""
    rotor = small_rotor(0.0, 0.0)
    Ks = np.array([[2e6, 1e5], [1e5, 3e6]])
    sys_ = RotorBearingSystem(rotor, [LinearBearing("a", 0, Ks, np.zeros((2, 2))),
                                      LinearBearing("b", 4, Ks, np.zeros((2, 2)))],
                              scales=(1e-5, 1000.0, 10.0), name="t_sys_energy")
    n = sys_.n
    Ktot = rotor.K.copy()
    for node in (0, 4):
        r = [4 * node, 4 * node + 1]
        Ktot[np.ix_(r, r)] += Ks
    rng = np.random.default_rng(0)
    y0 = np.concatenate([rng.standard_normal(n), rng.standard_normal(n)])
    p = sys_.params(1000.0)

    def energy(y):
        q, v = y[:n] * sys_.length_scale, y[n:] * sys_.length_scale * sys_.time_scale
        return 0.5 * v @ rotor.M @ v + 0.5 * q @ Ktot @ q

    sol = solve_ivp(lambda t, y: sys_.rhs(t, y, p), (0, 20.0), y0, method="DOP853",
                    rtol=1e-11, atol=1e-12)
    e = np.array([energy(y) for y in sol.y.T])
    assert np.max(np.abs(e / e[0] - 1)) < 1e-7


def test_unbalance_response_matches_harmonic_solution():
    """Constant speed with unbalance, linear bearings: after transients decay the orbit
    at the bearing node equals the rotor layer's harmonic solution (2.4.38)."""
    rotor = small_rotor(alpha=20.0)
    bearings = [LinearBearing("a", 0, KB, CB), LinearBearing("b", 4, KB, CB)]
    ub = [Unbalance(2, 1e-4, 0.3)]
    sys_ = RotorBearingSystem(rotor, bearings, unbalances=ub, scales=(1e-5, 600.0, 10.0),
                              name="t_sys_unb")
    speed = 600.0
    p = sys_.params(speed)
    T = 2 * np.pi / (speed / sys_.time_scale)
    sol = solve_ivp(lambda t, y: sys_.rhs(t, y, p), (0, 60 * T), np.zeros(sys_.n_state),
                    method="BDF", jac=lambda t, y: sys_.jacobian(t, y, p),
                    rtol=1e-9, atol=1e-9, dense_output=True)
    tt = np.linspace(59 * T, 60 * T, 40)
    xy = sys_.journals(sol.sol(tt).T)[:, 0, :]                    # (time, 2) m
    Q = modal.unbalance_response(rotor, [constant_bearing(0, KB, CB), constant_bearing(4, KB, CB)],
                                 [speed], [(2, 1e-4, 0.3)])[0]
    ref_x = np.real(Q[0] * np.exp(1j * speed * tt / sys_.time_scale))
    ref_y = np.real(Q[1] * np.exp(1j * speed * tt / sys_.time_scale))
    amp = np.abs(Q[:2]).max()
    assert np.max(np.abs(xy[:, 0] - ref_x)) < 1e-4 * amp
    assert np.max(np.abs(xy[:, 1] - ref_y)) < 1e-4 * amp


def test_foil_system_jacobian_equals_finite_differences():
    rotor = small_rotor()
    model = reduction.guyan(rotor, [4 * n + k for n in (0, 2, 4) for k in range(4)])
    gfb = TransientGFB(radius=0.015, length=0.03, clearance=31.06e-6,
                       foil_start_angle=np.pi / 2, ambient_pressure=1e5, viscosity=1.8e-5,
                       compliance=1.0, loss_factor=0.1, n_theta=8)
    sys_ = RotorBearingSystem(model, [FoilBearing("g1", 0, gfb), LinearBearing("b", 4, KB, CB)],
                              static_load=model.T.T @ rotor.gravity_load(9.81),
                              unbalances=[Unbalance(2, 1e-5)], name="t_sys_fd")
    rng = np.random.default_rng(2)
    y0 = 0.1 * rng.standard_normal(sys_.n_state)
    p = sys_.params(1500.0, 300.0)
    J = sys_.jacobian(0.7, y0, p, sparse=False)
    fd = np.zeros_like(J)
    e = 1e-6
    for i in range(y0.size):
        d = np.zeros_like(y0)
        d[i] = e
        fd[:, i] = (sys_.rhs(0.7, y0 + d, p) - sys_.rhs(0.7, y0 - d, p)) / (2 * e)
    assert np.max(np.abs(J - fd)) < 1e-6 * np.max(np.abs(J))
    assert len(sys_.state_names) == sys_.n_state
    assert sys_.state_names[0] == "rotor.node0.x"
    assert "bearing.g1.foil[7]" in sys_.state_names

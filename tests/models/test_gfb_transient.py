"""Transient foil-bearing model (thesis 2.1): shape function, Jacobian, static limit,
reduction error, mass balance, linearisation."""
import numpy as np
import casadi as ca
import pytest
from scipy.integrate import solve_ivp

from gfb_casadi.models.bearings.foil.transient import (TransientGFB, axial_shape, axial_shape_integrals,
                                             smooth_max)

BASE = dict(radius=0.015, length=0.03, clearance=31.06e-6, foil_start_angle=np.pi / 2,
            ambient_pressure=1e5, viscosity=1.8e-5, loss_factor=0.1)


def bearing(**kw):
    return TransientGFB(**{**BASE, "compliance": 1.0, "n_theta": 24, **kw})


def test_shape_function_integrals_exact_for_m_a_1():
    # phi = 1 - 4 z^2: int phi = 1/3, int phi^2 = 4/15, int phi^3 = 8/35,
    # int phi'^2 = int 64 z^2 = 8/3, int phi phi'^2 = 64 (1/24 - 4/160) = 16/15
    I = axial_shape_integrals(1.0)
    assert I["F1"] == pytest.approx(1 / 3, rel=1e-13)
    assert I["F2"] == pytest.approx(4 / 15, rel=1e-13)
    assert I["F3"] == pytest.approx(8 / 35, rel=1e-13)
    assert I["G2"] == pytest.approx(8 / 3, rel=1e-13)
    assert I["G3"] == pytest.approx(16 / 15, rel=1e-13)


@pytest.mark.parametrize("m_a", [1.0, 1.5, 2.7])
def test_shape_function_boundary_conditions(m_a):
    phi, dphi = axial_shape(np.array([0.0, 0.5]), m_a)
    assert phi[0] == pytest.approx(1.0) and abs(phi[1]) < 1e-14     # p = p0 at the edge
    assert abs(dphi[0]) < 1e-14                                     # symmetry at mid-plane
    # derivative against a central difference
    z = np.linspace(0.05, 0.45, 5)
    e = 1e-6
    fd = (axial_shape(z + e, m_a)[0] - axial_shape(z - e, m_a)[0]) / (2 * e)
    assert np.allclose(axial_shape(z, m_a)[1], fd, rtol=1e-7)


@pytest.mark.parametrize("model", ["reduced", "full"])
def test_jacobian_equals_finite_differences(model):
    b = bearing(model=model, n_theta=10, n_z=4, subambient_forces="integrate")
    rng = np.random.default_rng(1)
    s0 = b.rest_state() + 0.1 * rng.standard_normal(b.n_state)
    j0 = np.array([0.2, -0.3, 0.05, -0.02])
    s, j = ca.SX.sym("s", b.n_state), ca.SX.sym("j", 4)
    rate, force = b.function(s, j, 1.3, 0.4)
    out = ca.vertcat(rate, force)
    J = ca.Function("J", [s, j], [ca.jacobian(out, ca.vertcat(s, j))])(s0, j0).full()
    f = ca.Function("f", [s, j], [out])
    x0 = np.concatenate([s0, j0])
    fd = np.zeros_like(J)
    e = 1e-6
    for i in range(x0.size):
        xp, xm = x0.copy(), x0.copy()
        xp[i] += e
        xm[i] -= e
        fd[:, i] = (f(xp[:b.n_state], xp[b.n_state:]).full()
                    - f(xm[:b.n_state], xm[b.n_state:]).full()).ravel() / (2 * e)
    assert np.max(np.abs(J - fd)) < 1e-6 * max(1.0, np.max(np.abs(J)))


def test_time_integration_converges_to_static_solution():
    """Start from ambient pressure on a fixed, eccentric journal; BDF in time must settle
    on the Newton solution of the steady equations (two independent methods)."""
    b = bearing(n_theta=24)
    ob = 1.0
    cf = b.foil_damping(ob)
    s_static, F_static, ok = b.steady_state([0.1, -0.5], ob)
    assert ok
    s, jv = ca.SX.sym("s", b.n_state), [0.1, -0.5, 0.0, 0.0]
    rate, force = b.function(s, jv, ob, cf)
    f = ca.Function("f", [s], [rate])
    jac = ca.Function("J", [s], [ca.jacobian(rate, s)])
    sol = solve_ivp(lambda t, y: f(y).full().ravel(), (0, 200.0), b.rest_state(),
                    method="BDF", jac=lambda t, y: jac(y).full(), rtol=1e-9, atol=1e-11)
    assert sol.success
    yT = sol.y[:, -1]
    F_T = b.function(yT, jv, ob, cf)[1].full().ravel()
    assert np.max(np.abs(yT - s_static)) < 1e-6
    assert np.allclose(F_T, F_static, rtol=1e-6)


@pytest.mark.parametrize("compliance", [0.0, 1.0])
def test_reduced_and_full_models_agree_in_static_load(compliance):
    """Galerkin reduction (m_a = 1) against the 2-D model on the same circumferential mesh:
    measured 0.5 % (rigid) and 0.2 % (alpha_f = 1) in |F| at eps = 0.5, Lambda = 1."""
    red = bearing(compliance=compliance, n_theta=36, model="reduced")
    full = bearing(compliance=compliance, n_theta=36, model="full", n_z=10)
    _, Fr, ok1 = red.steady_state([0.0, -0.5], 1.0)
    _, Ff, ok2 = full.steady_state([0.0, -0.5], 1.0)
    assert ok1 and ok2
    assert np.linalg.norm(Fr - Ff) / np.linalg.norm(Ff) < 0.01


def test_mass_balance_of_reduced_model():
    """d/dtau of the film's gas content equals inflow through the two ends minus axial
    leakage, computed here independently from the state (conservative discretisation)."""
    b = bearing(n_theta=16, compliance=0.5, subambient_forces="integrate")
    I = axial_shape_integrals(b.axial_shape)
    rng = np.random.default_rng(3)
    P = np.concatenate([[0], 0.3 * rng.random(15), [0]])
    q_end = 0.5 * float(smooth_max(0.0, b.clamp_width))        # alpha_f d/2 at the clamped ends
    q = np.concatenate([[q_end], 0.2 * rng.random(15), [q_end]])
    jv = np.array([0.2, -0.4, 0.3, 0.1])
    ob, cf = 2.0, 0.3
    rate = b.function(np.concatenate([P[1:-1], q[1:-1]]), jv, ob, cf)[0].full().ravel()
    Pt, qt = np.concatenate([[0], rate[:15], [0]]), np.concatenate([[0], rate[15:], [0]])
    th, dth = b.theta, 2 * np.pi / 16
    h = 1 - jv[0] * np.cos(th) - jv[1] * np.sin(th) + q
    ht = -jv[2] * np.cos(th) - jv[3] * np.sin(th) + qt
    m = (I["F1"] + I["F2"] * P) * h
    mt = I["F2"] * Pt * h + (I["F1"] + I["F2"] * P) * ht
    dM = 2 * dth * np.sum(mt[1:-1])                       # 2 * d/dtau sum(m) dtheta
    G = h ** 3 * (I["F2"] + I["F3"] * P)
    flux_end = 0.5 * (G[-1] + G[-2]) * (P[-1] - P[-2]) / dth
    flux_start = 0.5 * (G[0] + G[1]) * (P[1] - P[0]) / dth
    couette = ob * (m[-1] + m[-2] - m[1] - m[0]) / 2          # central-difference telescoping
    leak = (b.radius / b.length) ** 2 * np.sum(h[1:-1] ** 3 * P[1:-1] * (I["G2"] + I["G3"] * P[1:-1])) * dth
    assert dM == pytest.approx(flux_end - flux_start - couette - leak, rel=1e-12)


def test_static_stiffness_from_impedance_equals_finite_difference_of_static_force():
    """Z(i nu) at nu -> 0 is the derivative of the steady force in journal position
    (the latter by re-solving the steady state at displaced journals)."""
    b = bearing(n_theta=24)
    ob = 1.0
    x0 = np.array([0.05, -0.4])
    s0, F0, ok = b.steady_state(x0, ob)
    H = b.impedance(s0, [*x0, 0, 0], ob, b.foil_damping(ob), whirl_bar=1e-7)
    e = 1e-5
    fd = np.zeros((2, 2))
    for i in range(2):
        dx = np.zeros(2)
        dx[i] = e
        fd[:, i] = (b.steady_state(x0 + dx, ob, s0)[1] - b.steady_state(x0 - dx, ob, s0)[1]) / (2 * e)
    assert np.allclose(H.real, fd, rtol=1e-4, atol=1e-6 * np.abs(fd).max())


def test_forces_converge_as_clamp_width_vanishes():
    """smooth_max(x, d) -> max(x, 0): the discarded-subambient force converges linearly."""
    F = []
    for d in (1e-2, 1e-3, 1e-4):
        F.append(bearing(n_theta=24, clamp_width=d).steady_state([0.0, -0.6], 2.0)[1])
    e1, e2 = np.linalg.norm(F[0] - F[2]), np.linalg.norm(F[1] - F[2])
    assert e2 < 0.2 * e1
    assert float(smooth_max(-1.0, 1e-4)) < 1e-8

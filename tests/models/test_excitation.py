"""Coefficient modulation and the autonomising oscillator (thesis 2.3.1-2.3.2, 2.5.1-2.5.2)."""
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gfb_casadi.models.excitation import (CoefficientModulation, modulated_coefficients,
                                          oscillator_rhs)

K = np.array([[2.0e6, 3.0e5], [-4.0e5, 1.5e6]])
C = np.array([[120.0, 10.0], [-15.0, 90.0]])


def test_synchronous_modulation_is_thesis_form():
    mod = CoefficientModulation.synchronous(0.3)
    for wt in np.linspace(0, 2 * np.pi, 7):
        kt, ct = modulated_coefficients(K, C, np.sin(wt), np.cos(wt), mod)
        np.testing.assert_allclose(kt, K * (1 + 0.3 * np.sin(wt)), rtol=1e-15)
        np.testing.assert_allclose(ct, C * (1 + 0.3 * np.sin(wt)), rtol=1e-15)


def test_symbolic_equals_numeric_with_phases():
    rng = np.random.default_rng(1)
    mod = CoefficientModulation(delta_k=rng.uniform(0, .4, (2, 2)), delta_c=rng.uniform(0, .4, (2, 2)),
                                phase_k=rng.uniform(-3, 3, (2, 2)), phase_c=rng.uniform(-3, 3, (2, 2)))
    t = ca.SX.sym("t")
    kt, ct = modulated_coefficients(K, C, ca.sin(2.0 * t), ca.cos(2.0 * t), mod)
    f = ca.Function("f", [t], [kt, ct])
    for tv in (0.1, 1.3):
        k_num = K * (1 + mod.delta_k * np.sin(2.0 * tv + mod.phase_k))
        c_num = C * (1 + mod.delta_c * np.sin(2.0 * tv + mod.phase_c))
        k_sym, c_sym = f(tv)
        np.testing.assert_allclose(np.array(k_sym), k_num, rtol=1e-13)
        np.testing.assert_allclose(np.array(c_sym), c_num, rtol=1e-13)


def test_oscillator_limit_cycle_and_multiplier():
    omega = 3.0
    period = 2 * np.pi / omega

    def rhs(t, z):
        ds, dc = oscillator_rhs(z[0], z[1], omega)
        return [ds, dc]

    sol = solve_ivp(rhs, (0, 3 * period), [0.0, 1.0], rtol=1e-11, atol=1e-13, dense_output=True)
    ts = np.linspace(0, 3 * period, 50)
    np.testing.assert_allclose(sol.sol(ts)[0], np.sin(omega * ts), atol=1e-8)
    # Radial perturbation decays as exp(-2 t): the nontrivial multiplier exp(-4 pi / omega).
    pert = solve_ivp(rhs, (0, period), [0.0, 1.0 + 1e-6], rtol=1e-12, atol=1e-15)
    r_end = np.hypot(*pert.y[:, -1])
    assert (r_end - 1) / 1e-6 == pytest.approx(np.exp(-4 * np.pi / omega), rel=1e-4)


def test_bad_modulation():
    with pytest.raises(ValueError, match="delta_k"):
        CoefficientModulation(delta_k=np.ones(3), delta_c=0.1)

"""Continuation and special points against exact or independently computed answers."""
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from gfb_casadi.continuation import (OdeProblem, autonomise, continue_periodic,
                                     orbit_from_branch, period_doubling_guess,
                                     solve_periodic)
from gfb_casadi.continuation.examples import bautin_normal_form, jeffcott_unbalance


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("GFB_CASADI_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))


def _circle(r, n=30):
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[r * np.cos(th), r * np.sin(th)]


@pytest.mark.parametrize("beta", [1.0, 0.6])
def test_bautin_cycle_fold(beta):
    """Bautin normal form r' = r (mu + beta r^2 - r^4): cycle fold at mu = -beta^2/4,
    radius sqrt(beta/2); multipliers of the cycles exp(T r dg/dr) on either side."""
    prob = bautin_normal_form(name="bautin")
    mu0 = -0.1 * beta ** 2
    r0 = np.sqrt((beta + np.sqrt(beta ** 2 + 4 * mu0)) / 2)        # the stable cycle
    orbit = solve_periodic(prob, _circle(r0), {"mu": mu0, "beta": beta}, period=6.0,
                           ntst=16, ncol=4)
    assert orbit.success
    br = continue_periodic(prob, orbit, "mu", ds=-0.02, max_steps=12,
                           bounds={"mu": (-beta ** 2, 0.0)})
    folds = [sp for sp in br.special_points if sp.kind == "fold"]
    assert folds, br.stop_reason
    fold = folds[0]
    assert abs(fold.parameter + beta ** 2 / 4) < 1e-8
    r = np.hypot(*br.state[fold.index].T)
    np.testing.assert_allclose(r, np.sqrt(beta / 2), rtol=1e-5)      # sqrt(mu error)
    np.testing.assert_allclose(np.abs(fold.multipliers), [1.0, 1.0], atol=1e-5)
    # stable before the fold, unstable after (up to the next special point);
    # multipliers exp(2 pi r g'(r))
    nxt = br.special_points[1].index if len(br.special_points) > 1 else len(br)
    assert br.stable[:fold.index].all() and not br.stable[fold.index + 1:nxt].any()
    for k in (1, fold.index + 2):
        rk = np.hypot(*br.state[k].T).mean()
        exact = np.exp(2 * np.pi * rk * (2 * beta * rk - 4 * rk ** 3))
        mu_nt = br.multipliers[k][np.argmax(np.abs(br.multipliers[k] - 1))]
        assert abs(mu_nt - exact) < 1e-6 * max(1, exact)


def _jeffcott_exact(Om, wn, zeta, e):
    r = e * Om ** 2 / np.hypot(wn ** 2 - Om ** 2, 2 * zeta * wn * Om)
    lam = -zeta * wn + 1j * wn * np.sqrt(1 - zeta ** 2)
    T = 2 * np.pi / Om
    mu = np.exp(lam * T)
    return r, np.array([mu, mu, np.conj(mu), np.conj(mu)])


def test_jeffcott_unbalance_response_and_multipliers():
    """Forced linear Jeffcott rotor: circular orbit of the closed-form radius, multipliers
    exp(lambda T) (twice each), continued through the resonance in Omega."""
    prob = jeffcott_unbalance()
    pars = {"Omega": 0.5, "omega_n": 1.0, "zeta": 0.05, "e": 0.01}
    orbit = solve_periodic(prob, np.zeros((8, 4)), pars, ntst=20, ncol=4)
    assert orbit.success
    br = continue_periodic(prob, orbit, "Omega", ds=0.05, max_steps=60,
                           bounds={"Omega": (0.5, 1.6)})
    assert br.parameter.max() > 1.6 and not br.special_points
    for k in range(len(br)):
        Om = br.parameter[k]
        r, mu = _jeffcott_exact(Om, 1.0, 0.05, 0.01)
        np.testing.assert_allclose(np.hypot(br.state[k][:, 0], br.state[k][:, 1]), r,
                                   rtol=1e-6)
        np.testing.assert_allclose(br.period[k], 2 * np.pi / Om, rtol=1e-14)
        got = br.multipliers[k]
        for m in mu:
            assert np.min(np.abs(got - m)) < 1e-6
    assert br.stable.all()


def test_autonomised_oscillator_gives_the_same_orbit_and_multipliers():
    """Thesis oscillator (2.5.2): same orbit, forced multipliers plus 1 and exp(-2 T)."""
    prob = jeffcott_unbalance(name="jeff_forced")
    pars = {"Omega": 0.9, "omega_n": 1.0, "zeta": 0.05, "e": 0.01}
    forced = solve_periodic(prob, np.zeros((8, 4)), pars, ntst=20, ncol=4)
    auto = autonomise(prob)
    T = 2 * np.pi / 0.9
    tt = forced.tau * T
    guess = np.c_[forced.state, np.sin(0.9 * tt), np.cos(0.9 * tt)]
    orbit = solve_periodic(auto, guess * 1.02, pars, period=T * 1.01, tau=forced.tau,
                           ntst=20, ncol=4)
    assert forced.success and orbit.success
    assert abs(orbit.period - T) < 1e-9
    np.testing.assert_allclose(np.hypot(orbit.state[:, 0], orbit.state[:, 1]),
                               np.hypot(forced.state[:, 0], forced.state[:, 1]).mean(),
                               rtol=1e-7)
    expected = np.concatenate([forced.multipliers, [1.0, np.exp(-2 * T)]])
    for m in expected:
        assert np.min(np.abs(orbit.multipliers - m)) < 1e-7
    # the same branch in Omega from both formulations
    b1 = continue_periodic(prob, forced, "Omega", ds=0.04, max_steps=4)
    b2 = continue_periodic(auto, orbit, "Omega", ds=0.04, max_steps=4)
    rad = lambda b: np.hypot(b.state[:, :, 0], b.state[:, :, 1]).mean(axis=1)
    for b in (b1, b2):
        assert len(b) == 5 and b.parameter[-1] > 0.91
        for k in range(len(b)):
            r, mu = _jeffcott_exact(b.parameter[k], 1.0, 0.05, 0.01)
            assert abs(rad(b)[k] - r) < 1e-6 * r
            for m in mu:
                assert np.min(np.abs(b.multipliers[k] - m)) < 1e-6
    T2 = b2.period[-1]
    assert abs(T2 - 2 * np.pi / b2.parameter[-1]) < 1e-9
    assert np.min(np.abs(b2.multipliers[-1] - np.exp(-2 * T2))) < 1e-7


def _duffing_mathieu():
    t = ca.SX.sym("t")
    y = ca.SX.sym("y", 2)
    p = ca.SX.sym("p", 3)
    a, q, c = p[0], p[1], p[2]
    rhs = ca.vertcat(y[1], -c * y[1] - (a - 2 * q * ca.cos(2 * t)) * y[0] - y[0] ** 3)
    return OdeProblem(rhs, y, p, t=t, period=ca.pi, param_names=["a", "q", "c"],
                      name="duffing_mathieu")


def test_period_doubling_location_and_switch():
    """Damped Duffing-Mathieu x'' + c x' + (a - 2 q cos 2t) x + x^3 = 0: the zero
    solution period-doubles where the Mathieu monodromy (solve_ivp, independent) has a
    multiplier -1; the switched branch is a genuine 2 pi-periodic orbit."""
    prob = _duffing_mathieu()
    q, c = 0.3, 0.1
    orbit = solve_periodic(prob, np.zeros((10, 2)), {"a": 0.3, "q": q, "c": c}, ntst=20,
                           ncol=4)
    br = continue_periodic(prob, orbit, "a", ds=0.05, max_steps=40,
                           bounds={"a": (0.3, 1.5)}, locate_tol=0)   # to |phi| 1e-11
    pds = [sp for sp in br.special_points if sp.kind == "period-doubling"]
    assert len(pds) == 2                          # both edges of the first tongue

    def trace_condition(a):
        def f(t, Y):
            k = a - 2 * q * np.cos(2 * t)
            return [Y[1], -c * Y[1] - k * Y[0], Y[3], -c * Y[3] - k * Y[2]]
        sol = solve_ivp(f, (0, np.pi), [1, 0, 0, 1], method="DOP853", rtol=1e-12,
                        atol=1e-14)
        M = sol.y[:, -1].reshape(2, 2).T
        return np.trace(M) + 1 + np.linalg.det(M)              # det(M + I) = 0
    a_pd = brentq(trace_condition, 0.4, 0.95, xtol=1e-14)
    assert abs(pds[0].parameter - a_pd) < 1e-8
    assert abs(pds[1].parameter - brentq(trace_condition, 1.0, 1.5, xtol=1e-14)) < 1e-8
    for sp in pds:
        assert np.min(np.abs(sp.multipliers + 1)) < 1e-7
    pd_orbit = orbit_from_branch(prob, br, pds[0].index)
    prob2, guess = period_doubling_guess(prob, pd_orbit, "a", amplitude=0.1)
    orbit2 = solve_periodic(prob2, guess, None, ntst=40, ncol=4)
    assert orbit2.success and abs(orbit2.period - 2 * np.pi) < 1e-12
    x0 = orbit2.state[0]
    a2 = orbit2.params["a"]

    def f(t, Y):
        return [Y[1], -c * Y[1] - (a2 - 2 * q * np.cos(2 * t)) * Y[0] - Y[0] ** 3]
    sol = solve_ivp(f, (0, 2 * np.pi), x0, method="DOP853", rtol=1e-12, atol=1e-13,
                    dense_output=True)
    assert np.max(np.abs(sol.y[:, -1] - x0)) < 1e-7               # 2 pi-periodic
    assert np.max(np.abs(sol.sol(np.pi) - x0)) > 0.05             # not pi-periodic
    assert 0.08 < np.max(np.abs(orbit2.state[:, 0])) < 0.12


def test_si_scaled_rotor_through_resonance():
    """Jeffcott rotor in SI units (e = 10 um, omega_n = 1000 rad/s): the steps and the
    convergence test must not depend on the states being 1e-6 m while Omega is 1e3."""
    prob = jeffcott_unbalance(name="jeff_si")
    pars = {"Omega": 500.0, "omega_n": 1000.0, "zeta": 0.02, "e": 1e-5}
    orbit = solve_periodic(prob, np.zeros((8, 4)), pars, ntst=20, ncol=4)
    br = continue_periodic(prob, orbit, "Omega", ds=20.0, max_steps=80,
                           bounds={"Omega": (500.0, 1500.0)})
    assert br.stop_reason == "parameter left its bounds"
    for k in range(len(br)):
        r, mu = _jeffcott_exact(br.parameter[k], 1000.0, 0.02, 1e-5)
        np.testing.assert_allclose(np.hypot(br.state[k][:, 0], br.state[k][:, 1]), r,
                                   rtol=1e-7)
        for m in mu:
            assert np.min(np.abs(br.multipliers[k] - m)) < 1e-6

"""Periodic orbits by collocation against exact solutions (Hopf normal form).

Hopf normal form x' = mu x - w y - x r^2, y' = w x + mu y - y r^2: orbit radius sqrt(mu),
period 2 pi / w, multipliers 1 and exp(-2 mu T); linear modes z' = -lambda z add
exp(-lambda T); a fixed orthogonal change of variables changes none of these.
"""
import numpy as np
import pytest

from gfb_casadi.continuation import (continue_equilibrium, continue_periodic,
                                     solve_periodic)
from gfb_casadi.continuation.bvp import PeriodicBVP
from gfb_casadi.continuation.collocation import Basis
from gfb_casadi.continuation.examples import hopf_normal_form, hopf_orbit


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("GFB_CASADI_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))


def _radius(orbit, Q):
    u = orbit.state @ Q.T                 # back to normal-form coordinates
    return np.hypot(u[:, 0], u[:, 1]), u


@pytest.mark.parametrize("scheme", ["gauss", "radau"])
def test_hopf_normal_form_exact(scheme):
    prob = hopf_normal_form()
    mu, om = 0.3, 1.7
    guess, T = hopf_orbit(prob, 0.5, om)                  # wrong radius on purpose
    orbit = solve_periodic(prob, guess, {"mu": mu, "omega": om}, period=1.1 * T,
                           ntst=20, ncol=4, scheme=scheme)
    assert orbit.success and orbit.status == 0
    T = 2 * np.pi / om
    assert abs(orbit.period - T) < 1e-9 * T
    r, _ = _radius(orbit, prob.mixing)
    np.testing.assert_allclose(r, np.sqrt(mu), rtol=1e-8)
    np.testing.assert_allclose(orbit.multipliers, [1.0, np.exp(-2 * mu * T)], rtol=1e-7)
    assert orbit.trivial_multiplier_error < 1e-9 and orbit.stable


@pytest.mark.parametrize("mixed", [False, True])
def test_hopf_embedded_in_linear_modes(mixed):
    lambdas = np.array([0.3, 0.8, 1.5, 2.5])
    prob = hopf_normal_form(lambdas, mixed=mixed, name=f"embed{int(mixed)}")
    mu, om = 0.2, 1.0
    guess, T = hopf_orbit(prob, mu, om)
    orbit = solve_periodic(prob, guess * 1.1, {"mu": mu, "omega": om}, period=T,
                           ntst=30, ncol=5)
    assert orbit.success
    assert abs(orbit.period - T) < 1e-9
    exact = np.sort(np.r_[1.0, np.exp(-2 * mu * T), np.exp(-lambdas * T)])[::-1]
    np.testing.assert_allclose(np.abs(orbit.multipliers), exact, rtol=1e-7)
    np.testing.assert_allclose(orbit.multipliers.imag, 0, atol=1e-9)
    r, u = _radius(orbit, prob.mixing)
    np.testing.assert_allclose(r, np.sqrt(mu), rtol=1e-8)
    np.testing.assert_allclose(u[:, 2:], 0, atol=1e-10)


@pytest.mark.parametrize("scheme, ncol, measure, order", [
    ("gauss", 2, "period", 4), ("gauss", 3, "period", 6),      # superconvergence h^(2m)
    ("gauss", 3, "all points", 4),                             # stage order h^(m+1)
    ("radau", 3, "mesh points", 5)])                           # Radau IIA h^(2m-1)
def test_collocation_error_order(scheme, ncol, measure, order):
    """Errors against the exact orbit fall at the expected order as ntst doubles."""
    prob = hopf_normal_form(name="order")
    mu, om = 1.0, 1.0
    guess, T = hopf_orbit(prob, mu, om)
    errs = []
    for ntst in (8, 16, 32):
        orbit = solve_periodic(prob, guess, {"mu": mu, "omega": om}, period=T,
                               ntst=ntst, ncol=ncol, scheme=scheme, tol=1e-13)
        assert orbit.success
        r = np.hypot(*orbit.state.T)
        errs.append({"period": abs(orbit.period - T),
                     "all points": np.abs(r - 1).max(),
                     "mesh points": np.abs(r[::ncol] - 1).max()}[measure])
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print(scheme, ncol, measure, errs, rates)
    assert abs(rates[-1] - order) < 0.5 and abs(rates[0] - order) < 1.0


def test_collocation_jacobian_equals_finite_differences():
    """dR/dY (CSC and dense blocks), dR/dT, dR/dp of the generated model vs central FD."""
    prob = hopf_normal_form([0.7], mixed=True, name="fdcoll", symbolic="SX")
    bvp = PeriodicBVP(prob, [0.3, 1.3], ntst=3, ncol=3, free="mu")
    rng = np.random.default_rng(2)
    Y = rng.standard_normal((bvp.coll.n_points, prob.n))
    T, p = 4.0, np.array([0.3, 1.3])
    lin = bvp.coll.linearize(Y, T, p)
    J = lin["J"].toarray()
    h = 1e-6
    fd = np.zeros_like(J)
    for k in range(Y.size):
        e = np.zeros(Y.size)
        e[k] = h
        fd[:, k] = (bvp.coll.residual(Y + e.reshape(Y.shape), T, p)
                    - bvp.coll.residual(Y - e.reshape(Y.shape), T, p)) / (2 * h)
    np.testing.assert_allclose(J, fd, atol=1e-7)
    fd_T = (bvp.coll.residual(Y, T + h, p) - bvp.coll.residual(Y, T - h, p)) / (2 * h)
    np.testing.assert_allclose(lin["dT"], fd_T, atol=1e-7)
    for i in range(2):
        e = np.eye(2)[i] * h
        fd_p = (bvp.coll.residual(Y, T, p + e) - bvp.coll.residual(Y, T, p - e)) / (2 * h)
        np.testing.assert_allclose(lin["dp"][:, i], fd_p, atol=1e-7)
    # the dense per-interval blocks are the same matrix
    blocks = bvp.coll.dense_blocks(lin)
    n, m = prob.n, bvp.coll.m
    for i in range(bvp.coll.N):
        rows = slice(i * m * n, (i + 1) * m * n)
        cols = (bvp.coll.idx[i][:, None] * n + np.arange(n)).ravel()
        np.testing.assert_allclose(blocks[i], J[rows][:, cols], atol=1e-13)


def test_condensed_and_sparse_solvers_agree():
    """Newton with the condensed LU and with SuperLU give the same orbit and multipliers."""
    prob = hopf_normal_form([0.5, 1.0], mixed=True, name="solvers")
    guess, T = hopf_orbit(prob, 0.2, 1.0)
    a = solve_periodic(prob, guess, {"mu": 0.2, "omega": 1.0}, period=T, ntst=15,
                       ncol=4, linear_solver="splu")
    b = solve_periodic(prob, guess, {"mu": 0.2, "omega": 1.0}, period=T, ntst=15,
                       ncol=4, linear_solver="condensed")
    assert a.success and b.success
    np.testing.assert_allclose(a.state, b.state, atol=1e-10)
    np.testing.assert_allclose(a.multipliers, b.multipliers, atol=1e-10)


def test_continuation_follows_sqrt_mu():
    prob = hopf_normal_form([0.5], mixed=True, name="contsqrt")
    guess, T = hopf_orbit(prob, 0.1, 2.0)
    orbit = solve_periodic(prob, guess, {"mu": 0.1, "omega": 2.0}, period=T, ntst=20,
                           ncol=4)
    br = continue_periodic(prob, orbit, "mu", ds=0.05, max_steps=12,
                           bounds={"mu": (0.0, 1.0)})
    assert len(br) > 5 and br.stop_reason in ("parameter left its bounds",
                                              "max_steps reached")
    for k in range(len(br)):
        u = br.state[k] @ prob.mixing.T
        np.testing.assert_allclose(np.hypot(u[:, 0], u[:, 1]), np.sqrt(br.parameter[k]),
                                   rtol=1e-8)
        mu = br.parameter[k]
        np.testing.assert_allclose(np.sort(np.abs(br.multipliers[k])),
                                   np.sort([1, np.exp(-2 * mu * np.pi), np.exp(-0.5 * np.pi)]),
                                   rtol=1e-7)
    assert np.all(np.diff(br.parameter) > 0) and br.stable.all()


def test_equilibrium_hopf_detected_but_not_located_is_kept_at_the_next_point(monkeypatch):
    """When location fails (secant_locate gives None, as it does for a bracket without
    a sign change), the Hopf point detected by the eigenvalue count is still recorded,
    at the first point past it, with its frequency, instead of being dropped."""
    from gfb_casadi.continuation import bifurcation
    monkeypatch.setattr(bifurcation, "secant_locate", lambda *a, **k: None)
    prob = hopf_normal_form([0.4], mixed=True, name="eqhopf")
    eq = continue_equilibrium(prob, np.zeros(3), {"mu": -0.5, "omega": 1.5}, "mu",
                              ds=0.07, max_steps=40, bounds={"mu": (-1.0, 0.5)})
    hopf = [sp for sp in eq.special_points if sp.kind == "hopf"]
    assert len(hopf) == 1
    k = hopf[0].index
    assert eq.parameter[k] == hopf[0].parameter > 0 and eq.parameter[k - 1] < 0
    assert abs(eq.hopf[k][0] - 1.5) < 1e-9


def test_equilibrium_hopf_point_and_switch_to_orbits():
    prob = hopf_normal_form([0.4], mixed=True, name="eqhopf")
    eq = continue_equilibrium(prob, np.zeros(3), {"mu": -0.5, "omega": 1.5}, "mu",
                              ds=0.07, max_steps=40, bounds={"mu": (-1.0, 0.5)})
    assert eq.success and eq.status == 0 and eq.message == "parameter left its bounds"
    hopf = [sp for sp in eq.special_points if sp.kind == "hopf"]
    assert len(hopf) == 1 and abs(hopf[0].parameter) < 1e-9
    omega, _ = eq.hopf[hopf[0].index]
    assert abs(omega - 1.5) < 1e-9
    assert eq.stable[eq.parameter < -1e-6].all() and not eq.stable[eq.parameter > 1e-6].any()
    guess = eq.hopf_orbit_guess(0, amplitude=0.05)
    orbit = solve_periodic(prob, guess, None, ntst=20, ncol=4)
    assert orbit.success
    mu = orbit.params["mu"]
    u = orbit.state @ prob.mixing.T
    r = np.hypot(u[:, 0], u[:, 1])
    assert 0 < mu < 0.01
    np.testing.assert_allclose(r, np.sqrt(mu), rtol=1e-7)
    assert abs(r.max() - 0.05) < 0.005
    br = continue_periodic(prob, orbit, "mu", ds=0.02, max_steps=8,
                           bounds={"mu": (0.0, 0.3)})
    assert br.parameter[-1] > br.parameter[0]                 # away from the Hopf point
    u = br.state[-1] @ prob.mixing.T
    np.testing.assert_allclose(np.hypot(u[:, 0], u[:, 1]), np.sqrt(br.parameter[-1]),
                               rtol=1e-7)


def test_gauss_and_radau_stability_functions():
    """R(z) of the collocation schemes: Pade (m, m) for Gauss, (m-1, m) for Radau IIA."""
    from scipy.interpolate import pade
    from math import factorial
    taylor = [1.0 / factorial(k) for k in range(12)]
    for m in (2, 3, 4):
        for scheme, (nn, nd) in (("gauss", (m, m)), ("radau", (m - 1, m))):
            num, den = pade(taylor[:nn + nd + 1], nd, nn)
            z = -3.7
            assert abs(Basis(m, scheme).stability_function(z) - num(z) / den(z)) < 1e-12


def test_an_orbit_whose_residual_is_not_small_against_its_terms_is_refused():
    """Newton's step test can pass a point that is not a solution (seen: residual 0.052
    with tolerance 1e-9 on a continuation with delta 1e6). The orbit is accepted only if
    the collocation residual is below RELATIVE_RESIDUAL of the terms that cancel in it:
    the converged orbit passes, the same orbit moved by 1e-5 does not, whatever Newton
    reported."""
    from gfb_casadi.continuation.bvp import RELATIVE_RESIDUAL
    from gfb_casadi.continuation.newton import NewtonResult
    prob = hopf_normal_form(name="residual_check")
    guess, T = hopf_orbit(prob, 0.3, 1.7)
    orbit = solve_periodic(prob, guess, {"mu": 0.3, "omega": 1.7}, period=T, ntst=10,
                           ncol=4)
    assert orbit.success
    bvp = PeriodicBVP(prob, [0.3, 1.7], 10, 4)
    bvp.set_phase_reference(orbit.z)
    said_ok = NewtonResult(True, 0, "converged", orbit.z, 3, 0.0)
    assert bvp.orbit(orbit.z, said_ok).success
    moved = orbit.z * (1 + 1e-5 * np.cos(np.arange(orbit.z.size)))
    refused = bvp.orbit(moved, NewtonResult(True, 0, "converged", moved, 3, 0.0))
    assert not refused.success and "relative to the equations' terms" in refused.message
    assert f"above {RELATIVE_RESIDUAL:g}" in refused.message

"""Invariant 2-tori (continuation/torus.py, torus_branch.py) against independent results.

- linear 2-DOF system forced at w1 = 1, w2 = sqrt(2): the superposition of the two
  steady harmonic responses X(w) = (K - w^2 M + i w C)^-1 F (closed form); its Lyapunov
  exponents are the real parts of the eigenvalues of the constant state matrix;
- Duffing oscillator x'' + c x' + k x + a x^3 = F1 cos theta1 + F2 cos theta2 against
  long time integration (solve_ivp DOP853, rtol 1e-13) on the stroboscopic section
  t = 2 pi j / w2 after the transient has decayed (exp(-c t / 2) < 1e-14);
- geometric convergence in the number of harmonics; grid independence for N >= 4h + 1
  (a cubic nonlinearity is alias-free there);
- commensurate frequencies w1 / w2 = 2 / 3: the periodic orbit of period 2 pi 3 / w2 by
  the collocation engine (solve_periodic) from a guess taken on the torus, and its
  Floquet multipliers;
- Liouville: the exponents sum to -c (trace of df/dy); on an unstable torus, the
  exponents against a QR (Benettin) average of the variational equation integrated
  here with the Duffing Jacobian written in numpy;
- continuation through the resonance of a hardening Duffing oscillator: stability is
  lost and regained at the two folds, located independently (sign change of dp/ds and
  of the leading exponent).
"""
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gfb_casadi.continuation import (
    OdeProblem,
    continue_torus,
    phase_locked_problem,
    read_torus_branch,
    solve_periodic,
    solve_torus,
)

W = (1.0, np.sqrt(2.0))
DUFFING = {"c": 0.3, "k": 2.5, "a": 1.0, "F1": 0.6, "F2": 0.4, "w1": 1.0}


def duffing_problem(name="torus_duffing", sym=ca.SX):
    th1, th2 = sym.sym("theta1"), sym.sym("theta2")
    y, p = sym.sym("y", 2), sym.sym("p", 6)
    c, k, a, F1, F2 = (p[i] for i in range(5))
    rhs = ca.vertcat(y[1], -c * y[1] - k * y[0] - a * y[0] ** 3
                     + F1 * ca.cos(th1) + F2 * ca.cos(th2))
    return OdeProblem(rhs, y, p, phases=(th1, th2), param_names=list(DUFFING),
                      state_names=["x", "v"], name=name)


@pytest.fixture(scope="module")
def duffing():
    return duffing_problem()


def duffing_rhs(P, w):
    def f(t, y):
        return [y[1], -P["c"] * y[1] - P["k"] * y[0] - P["a"] * y[0] ** 3
                + P["F1"] * np.cos(w[0] * t) + P["F2"] * np.cos(w[1] * t)]
    return f


def test_phases_exclude_time():
    y, p, t, th = ca.SX.sym("y"), ca.SX.sym("p"), ca.SX.sym("t"), ca.SX.sym("th", 2)
    with pytest.raises(ValueError):
        OdeProblem(-y + ca.cos(th[0]), y, p, t=t, period=1.0, phases=(th[0], th[1]))


def test_linear_superposition_and_exponents():
    """2-DOF M x'' + C x' + K x = (F1 cos theta1, F2 sin theta2): exact to 1e-10."""
    M = np.diag([1.0, 2.0])
    K = np.array([[3.0, -1.0], [-1.0, 2.0]])
    C = 0.05 * M + 0.02 * K
    F1, F2 = 1.0, 0.5
    th1, th2 = ca.SX.sym("theta1"), ca.SX.sym("theta2")
    y, p = ca.SX.sym("y", 4), ca.SX.sym("p", 1)
    force = ca.vertcat(F1 * ca.cos(th1), F2 * ca.sin(th2))
    acc = ca.mtimes(ca.DM(np.linalg.inv(M)),
                    force - ca.mtimes(ca.DM(C), y[2:]) - ca.mtimes(ca.DM(K), y[:2]))
    prob = OdeProblem(ca.vertcat(y[2:], acc * p[0]), y, p, phases=(th1, th2),
                      param_names=["scale"], name="torus_linear2")
    rng = np.random.default_rng(1)
    t1, t2 = rng.uniform(0, 2 * np.pi, (2, 7, 9))
    X1 = np.linalg.solve(K - W[0] ** 2 * M + 1j * W[0] * C, [F1, 0.0])
    X2 = np.linalg.solve(K - W[1] ** 2 * M + 1j * W[1] * C, [0.0, -1j * F2])
    q = (np.multiply.outer(np.exp(1j * t1), X1) + np.multiply.outer(np.exp(1j * t2), X2))
    v = (np.multiply.outer(1j * W[0] * np.exp(1j * t1), X1)
         + np.multiply.outer(1j * W[1] * np.exp(1j * t2), X2))
    exact = np.concatenate([q.real, v.real], axis=-1)              # (7, 9, 4)
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    rates = np.sort(np.linalg.eigvals(A).real)[::-1]
    for h in ((1, 1), (3, 2)):
        torus = solve_torus(prob, {"scale": 1.0}, W, harmonics=h)
        assert torus.success, torus.message
        u = torus.evaluate(t1, t2)
        assert u.shape == (7, 9, 4)
        np.testing.assert_allclose(u, exact, rtol=0, atol=1e-10)
        np.testing.assert_allclose(torus.stability.exponents, rates, rtol=0, atol=1e-9)
        assert torus.stability.stable
        assert torus.stability.leading_exponent == pytest.approx(rates[0], abs=1e-9)


def test_duffing_against_time_integration(duffing):
    """The torus at (w1 t, w2 t) on the section t = 2 pi j / w2 vs solve_ivp: 1e-6."""
    torus = solve_torus(duffing, DUFFING, W, harmonics=(10, 10), stability=False)
    assert torus.success and torus.relative_residual < 1e-12
    T2 = 2 * np.pi / W[1]
    ts = T2 * np.arange(50, 70)          # exp(-0.15 t) < 4e-15 from t = 50 T2
    sol = solve_ivp(duffing_rhs(DUFFING, W), (0, ts[-1]), [0.0, 0.0], method="DOP853",
                    rtol=1e-13, atol=1e-14, t_eval=ts)
    err = np.max(np.abs(sol.y.T - torus.at_time(ts)))
    assert err < 1e-6                    # measured 1e-8 (h = 10), 2e-10 (h = 12)


def test_harmonic_convergence_and_grid(duffing):
    """Error against h = 14 falls geometrically with h; the cubic balance is alias-free
    for grids N >= 4 h + 1 (the discrete solution does not change with N)."""
    th = np.linspace(0, 2 * np.pi, 13)
    ref = solve_torus(duffing, DUFFING, W, harmonics=(14, 14), stability=False)
    u_ref = ref.evaluate(th[:, None], th[None, :])
    errors = []
    for h in (2, 4, 6, 8):
        tor = solve_torus(duffing, DUFFING, W, harmonics=(h, h), stability=False)
        errors.append(np.max(np.abs(tor.evaluate(th[:, None], th[None, :]) - u_ref)))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(ratios > 10), errors                  # measured 38, 37, 44
    assert errors[-1] < 1e-6
    a = solve_torus(duffing, DUFFING, W, harmonics=(6, 6), stability=False)
    b = solve_torus(duffing, DUFFING, W, harmonics=(6, 6), grid=(37, 31), stability=False)
    np.testing.assert_allclose(a.coefficients, b.coefficients, rtol=0, atol=1e-13)


def test_commensurate_orbit_and_multipliers(duffing):
    """w1 / w2 = 2 / 3: the orbit of period 4 pi on the torus by collocation, to 1e-8;
    Floquet exponents log|mu| / T equal the torus's exponents."""
    w = (1.0, 1.5)
    T = 2 * np.pi * 3 / w[1]
    torus = solve_torus(duffing, DUFFING, w, harmonics=(12, 12))
    assert torus.success
    locked = phase_locked_problem(duffing, w, T, name="torus_duffing_locked")
    tau = np.linspace(0, 1, 60, endpoint=False)
    orbit = solve_periodic(locked, torus.at_time(tau * T), DUFFING, tau=tau, ntst=80,
                           ncol=6)
    assert orbit.success, orbit.message
    # measured 2.3e-10 (ncol 5: 4.6e-9, the collocation's error; h = 14 changes nothing)
    np.testing.assert_allclose(orbit.state, torus.at_time(orbit.tau * T), rtol=0, atol=1e-8)
    floquet = np.sort(np.log(np.abs(orbit.multipliers)) / T)[::-1]
    np.testing.assert_allclose(torus.stability.exponents, floquet, rtol=0, atol=1e-7)  # 3e-13


def benettin(P, torus, theta0=0.3, periods=1600, warmup=200):
    """Lyapunov exponents (2,) by QR along the torus: Phi over one T2 at the phases
    (theta0 + j rho, 0), j < periods, integrated at once (numpy Jacobian), then
    re-orthonormalised products, averaged after ``warmup`` periods (error O(1/periods):
    measured 1e-3, 2.5e-4, 8e-5 for 400, 1600, 4000 periods without warm-up)."""
    w1, w2 = torus.frequencies
    T2 = 2 * np.pi / w2
    theta1 = theta0 + w1 * T2 * np.arange(periods)

    def rhs(t, z):
        x = torus.evaluate(theta1 + w1 * t, w2 * t)[:, 0]
        Z = z.reshape(periods, 2, 2)
        J = np.zeros((periods, 2, 2))
        J[:, 0, 1] = 1.0
        J[:, 1, 0] = -P["k"] - 3 * P["a"] * x ** 2
        J[:, 1, 1] = -P["c"]
        return (J @ Z).ravel()
    z0 = np.tile(np.eye(2), (periods, 1, 1)).ravel()
    Phi = solve_ivp(rhs, (0, T2), z0, method="DOP853", rtol=1e-10,
                    atol=1e-12).y[:, -1].reshape(periods, 2, 2)
    Q, logs = np.eye(2), np.zeros(2)
    for j, F in enumerate(Phi):
        Q, R = np.linalg.qr(F @ Q)
        if j >= warmup:
            logs += np.log(np.abs(np.diag(R)))
    return np.sort(logs / ((periods - warmup) * T2))[::-1]


def test_mx_problem(duffing):
    """An MX rhs (a rotor model's) gives the same torus as the SX one."""
    mx = duffing_problem("torus_duffing_mx", ca.MX)
    a = solve_torus(duffing, DUFFING, W, harmonics=(4, 4), stability=False)
    b = solve_torus(mx, DUFFING, W, harmonics=(4, 4), stability=False)
    np.testing.assert_allclose(a.coefficients, b.coefficients, rtol=0, atol=1e-13)


def test_failure_is_reported(duffing):
    torus = solve_torus(duffing, DUFFING, W, harmonics=(4, 4), max_iter=1)
    assert not torus.success and "no convergence" in torus.message
    assert torus.stability is None


def test_duffing_exponents_liouville(duffing):
    torus = solve_torus(duffing, DUFFING, W, harmonics=(8, 8))
    st = torus.stability
    assert st.stable and st.exponents.sum() == pytest.approx(-DUFFING["c"], abs=1e-8)


HARDENING = {"c": 0.1, "k": 1.0, "a": 1.0, "F1": 0.15, "F2": 0.1, "w1": 0.8}


def test_continuation_loses_stability_at_folds(duffing, tmp_path):
    """Hardening resonance in w1 (w2 = sqrt 5 fixed): the upper torus loses stability at
    the upper fold and the lower regains it at the lower fold; each stability change is
    located (leading exponent) at the fold located from dp/ds, to 1e-8. Between the
    folds the exponents agree with a QR average; the branch reads back from HDF5."""
    w = ("w1", np.sqrt(5.0))
    start = solve_torus(duffing, HARDENING, w, harmonics=(7, 3))
    assert start.success and start.stability.stable
    branch = continue_torus(duffing, start, "w1", ds=0.05, max_steps=16,
                            bounds={"w1": (0.5, 1.6)}, path=tmp_path / "torus.h5")
    kinds = [s.kind for s in branch.special_points]
    assert kinds == ["fold", "stability-loss", "fold", "stability-gain"], kinds
    fold_hi, loss, fold_lo, gain = (s.parameter for s in branch.special_points)
    assert loss == pytest.approx(fold_hi, abs=1e-8)
    assert gain == pytest.approx(fold_lo, abs=1e-8)
    assert 1.2 < fold_lo < fold_hi < 1.5
    i_loss, i_gain = branch.special_points[1].index, branch.special_points[3].index
    stable = branch.stable
    assert stable[:i_loss - 1].all() and not stable[i_loss + 1:i_gain - 1].any()
    assert stable[i_gain + 1:].all()
    k = (i_loss + i_gain) // 2                         # a point on the unstable part
    P = dict(zip(duffing.param_names, branch.params[k]))
    torus = solve_torus(duffing, P, w, harmonics=(7, 3), guess=_series(branch, k))
    assert torus.newton_iterations <= 2                # the stored point, re-solved
    assert torus.success and torus.stability.leading_exponent > 0.01
    np.testing.assert_allclose(torus.stability.exponents, benettin(P, torus), atol=3e-4)
    back = read_torus_branch(tmp_path / "torus.h5")
    np.testing.assert_array_equal(back.parameter, branch.parameter)
    np.testing.assert_array_equal(back.coefficients, branch.coefficients)
    assert back.stop_reason == branch.stop_reason == "parameter left its bounds"
    assert [s.kind for s in back.special_points] == kinds


def _series(branch, k):
    """u(theta1, theta2) of stored point k summed from its coefficients."""
    c = branch.coefficients[k]                          # (2 h1 + 1, 2 h2 + 1, n)
    h1, h2 = (c.shape[0] - 1) // 2, (c.shape[1] - 1) // 2

    def u(theta1, theta2):
        e = np.exp(1j * (np.multiply.outer(theta1, np.arange(-h1, h1 + 1))[..., :, None]
                         + np.multiply.outer(theta2, np.arange(-h2, h2 + 1))[..., None, :]))
        return np.einsum("...ab,abn->...n", e, c).real
    return u

"""Neimark-Sacker detection and mesh adaptation, against exact / independent answers."""
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gfb_casadi.continuation import OdeProblem, continue_periodic, solve_periodic
from gfb_casadi.continuation.bvp import PeriodicBVP


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("GFB_CASADI_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))


def _ns_focus(name="nsfocus"):
    """Hopf cycle beside a linear focus z' = [[a, -b], [b, a]] z (b 0.7), its orbit at
    a = -0.15: the focus's multipliers exp((a +- i b) T) leave the unit circle at a = 0
    exactly (T = 2 pi, b T = 1.4 pi)."""
    y = ca.SX.sym("y", 4)
    p = ca.SX.sym("p", 2)
    r2 = y[0] ** 2 + y[1] ** 2
    b = 0.7
    rhs = ca.vertcat(0.5 * y[0] - y[1] - y[0] * r2, y[0] + 0.5 * y[1] - y[1] * r2,
                     p[0] * y[2] - b * y[3], b * y[2] + p[0] * y[3])
    prob = OdeProblem(rhs, y, p, param_names=["a", "unused"], name=name)
    th = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    guess = np.c_[np.sqrt(0.5) * np.cos(th), np.sqrt(0.5) * np.sin(th), 0 * th, 0 * th]
    orbit = solve_periodic(prob, guess, {"a": -0.15, "unused": 0.0}, period=6.3, ntst=20,
                           ncol=4)
    return prob, orbit, b


def test_neimark_sacker_at_exact_parameter():
    """The focus beside a Hopf cycle (``_ns_focus``): Neimark-Sacker at a = 0 exactly."""
    prob, orbit, b = _ns_focus()
    assert orbit.success and orbit.stable
    br = continue_periodic(prob, orbit, "a", ds=0.04, max_steps=20,
                           bounds={"a": (-0.2, 0.1)}, locate_tol=0)   # to |phi| 1e-11
    ns = [sp for sp in br.special_points if sp.kind == "neimark-sacker"]
    assert len(ns) == 1 and len(br.special_points) == 1
    assert abs(ns[0].parameter) < 1e-9
    T = 2 * np.pi
    expected = np.exp(1j * b * T)
    assert np.min(np.abs(ns[0].multipliers - expected)) < 1e-8
    assert br.stable[br.parameter < -1e-6].all() and not br.stable[br.parameter > 1e-6].any()



def test_default_location_tolerance_is_met_with_fewer_corrections(monkeypatch):
    """The default ``locate_tol`` 1e-6: the Neimark-Sacker point of the focus within 1e-6
    of a = 0 (scale max(|a|, 1) = 1), in fewer corrections than to |phi| <= 1e-11;
    its crossing pair, off the circle by up to 2 pi 1e-6 (more than UNIT_TOL), counts
    as neutral: the point is stable, the one after it not."""
    from gfb_casadi.continuation import bifurcation
    calls = []
    real = bifurcation._corrected

    def counted(*args):
        calls.append(args[1])
        return real(*args)
    monkeypatch.setattr(bifurcation, "_corrected", counted)
    prob, orbit, b = _ns_focus("nsfocus_tol")
    found = {}
    for tol in (0.0, 1e-6):
        calls.clear()
        br = continue_periodic(prob, orbit, "a", ds=0.04, max_steps=20,
                               bounds={"a": (-0.2, 0.1)}, locate_tol=tol)
        (ns,) = br.special_points
        found[tol] = (ns, len(calls), br)
    (exact, n_exact, _), (loose, n_loose, br) = found[0.0], found[1e-6]
    assert abs(exact.parameter) < 1e-9 and abs(loose.parameter) <= 1e-6
    assert n_loose < n_exact
    assert br.stable[loose.index] and not br.stable[loose.index + 1]


def test_a_located_point_counts_its_crossing_multipliers_as_neutral():
    """Located to ``locate_tol``, the crossing multiplier may sit just outside the unit
    circle (by more than UNIT_TOL): it counts as on it, the others decide."""
    from gfb_casadi.continuation.bifurcation import UNIT_TOL, stable_when_located
    off = 1.0 + 1e3 * UNIT_TOL
    pair = off * np.exp(1j * np.array([0.7, -0.7]))
    inside = np.array([0.5, -0.2 + 0.1j, -0.2 - 0.1j])
    assert stable_when_located("neimark-sacker", np.r_[pair, inside], False, pair[0])
    assert not stable_when_located("neimark-sacker", np.r_[pair, inside, 1.1], False,
                                   pair[0])
    assert stable_when_located("period-doubling", np.r_[-off, inside], False)
    assert stable_when_located("fold", np.r_[off, inside], False)
    assert not stable_when_located("fold", np.r_[off, -off, inside], False)
    assert stable_when_located("stability-loss", np.r_[pair, inside], False)


def _van_der_pol(mu):
    y = ca.SX.sym("y", 2)
    p = ca.SX.sym("p", 1)
    rhs = ca.vertcat(y[1], p[0] * (1 - y[0] ** 2) * y[1] - y[0])
    prob = OdeProblem(rhs, y, p, param_names=["mu"], name="vdp")

    def f(t, Y):
        return [Y[1], mu * (1 - Y[0] ** 2) * Y[1] - Y[0]]

    def ev(t, Y):
        return Y[1]
    ev.direction = -1
    sol = solve_ivp(f, (0, 150), [2, 0], rtol=1e-12, atol=1e-12, events=ev,
                    dense_output=True, method="DOP853")
    t0, t1 = sol.t_events[0][-2:]
    samples = sol.sol(np.linspace(t0, t1, 200, endpoint=False)).T
    return prob, samples, t1 - t0


def test_mesh_adaptation_reduces_the_error():
    """van der Pol, mu = 5 (a relaxation oscillation): the equidistributed mesh gives a
    period far closer to the solve_ivp period (independent) than the uniform mesh."""
    prob, samples, T_ref = _van_der_pol(5.0)
    uniform = solve_periodic(prob, samples, {"mu": 5.0}, period=T_ref, ntst=40, ncol=4)
    assert uniform.success
    bvp = PeriodicBVP(prob, [5.0], 40, 4, mesh=uniform.mesh)
    mesh = bvp.coll.adapted_mesh(uniform.state[:-1])
    adapted = solve_periodic(prob, uniform, None, mesh=mesh, ntst=40, ncol=4)
    assert adapted.success
    e_uni, e_ad = abs(uniform.period - T_ref), abs(adapted.period - T_ref)
    print(e_uni, e_ad)
    assert e_ad < 1e-6 * T_ref and e_ad < e_uni / 100
    assert np.diff(mesh).max() / np.diff(mesh).min() > 5      # really non-uniform


def test_continuation_with_mesh_adaptation():
    prob, samples, T_ref = _van_der_pol(4.0)
    orbit = solve_periodic(prob, samples, {"mu": 4.0}, period=T_ref, ntst=40, ncol=4)
    br = continue_periodic(prob, orbit, "mu", ds=0.3, max_steps=6, adapt_every=2,
                           bounds={"mu": (3.0, 6.0)})
    assert len(br) >= 4
    mesh = br.tau[-1][::4]
    assert np.diff(mesh).max() / np.diff(mesh).min() > 3
    _, _, T_end = _van_der_pol(float(br.parameter[-1]))
    assert abs(br.period[-1] - T_end) < 1e-5 * T_end


def test_branch_point_of_a_forced_problem():
    """x' = a x - x^3 + eps y, y' = -y + cos t (period 2 pi): the periodic orbit with
    x = 0 (eps = 0) has the multiplier exp(2 pi a), through +1 at a = 0 without a fold:
    a branch point (pitchfork)."""
    t = ca.SX.sym("t")
    y = ca.SX.sym("y", 2)
    p = ca.SX.sym("p", 1)
    rhs = ca.vertcat(p[0] * y[0] - y[0] ** 3, -y[1] + ca.cos(t))
    prob = OdeProblem(rhs, y, p, t=t, period=2 * ca.pi, param_names=["a"], name="pitch")
    tau = np.linspace(0, 1, 20, endpoint=False)
    guess = np.c_[0 * tau, 0.5 * (np.cos(2 * np.pi * tau) + np.sin(2 * np.pi * tau))]
    orbit = solve_periodic(prob, guess, {"a": -0.3}, ntst=20, ncol=4)
    br = continue_periodic(prob, orbit, "a", ds=0.05, max_steps=20, bounds={"a": (-1, 0.3)},
                           locate_tol=0)                             # to |phi| 1e-11
    kinds = [sp.kind for sp in br.special_points]
    assert kinds == ["branch-point"]
    sp = br.special_points[0]
    assert abs(sp.parameter) < 1e-9
    assert np.min(np.abs(sp.multipliers - 1)) < 1e-8
    np.testing.assert_allclose(np.sort(np.abs(br.multipliers[-1])),
                               np.sort([np.exp(-2 * np.pi), np.exp(2 * np.pi * br.parameter[-1])]),
                               rtol=1e-6)


def test_secant_locate_stays_in_its_bracket():
    """Regula falsi on phi(s) = s - 0.3 over (0, 1) is exact in one step; ends of the
    same sign (a point detected by multiplier counts only) give None instead of an
    extrapolation outside the step, without correcting any point."""
    from gfb_casadi.continuation.bifurcation import secant_locate
    calls = []

    def value_at(s):
        calls.append(s)
        return s - 0.3, s
    s, _ = secant_locate(value_at, 1.0, -0.3, 0.7)
    assert s == pytest.approx(0.3, abs=1e-12)
    calls.clear()
    assert secant_locate(value_at, 1.0, 0.2, 0.7) is None and calls == []


def test_interpolating_locate_finds_a_zero_near_one_end_of_a_long_bracket():
    """A test function that rises steeply, then flattens (|mu| - 1 of a crossing pair
    along a long step): phi(s) = 0.25 (1 - exp(-s / 20)) - 0.02 on (0, 300), zero at
    s* = -20 ln(0.92) = 1.67; and a flat one, s^3 - 1e-3 on (0, 1). Each is located to
    |phi| <= 1e-11 with every correction inside the bracket and no more corrections than
    Brent's method (secant_locate) takes, with and without a guess and the point before
    the bracket; a bracket without a sign change gives None without correcting any
    point, as secant_locate."""
    from gfb_casadi.continuation.bifurcation import interpolating_locate, secant_locate

    def steep(s):
        return 0.25 * (1.0 - np.exp(-s / 20.0)) - 0.02

    def flat(s):
        return s ** 3 - 1e-3
    for phi, s_b, root, hints in (
            (steep, 300.0, -20.0 * np.log(0.92), {"guess": 1.0, "known": [(-20.0, steep(-20.0))]}),
            (steep, 300.0, -20.0 * np.log(0.92), {}),
            (flat, 1.0, 0.1, {})):
        counts = []
        for locate in (interpolating_locate, secant_locate):
            calls = []

            def value_at(s):
                calls.append(s)
                return phi(s), s
            kw = hints if locate is interpolating_locate else \
                {k: v for k, v in hints.items() if k == "guess"}
            s, _ = locate(value_at, s_b, phi(0.0), phi(s_b), **kw)
            assert s == pytest.approx(root, abs=1e-9) and abs(phi(s)) <= 1e-11
            assert all(0.0 < c < s_b for c in calls)
            counts.append(len(calls))
        assert counts[0] <= counts[1]
    calls = []
    assert interpolating_locate(lambda s: (calls.append(s), (s, s))[1], 1.0, 0.2,
                                0.7) is None and calls == []


def test_two_pairs_leaving_together_are_located_as_a_stability_loss():
    """Two identical decoupled oscillators x'' - 2 a x' + w0^2 x = cos(w t): both pairs
    of multipliers exp((a +- i sqrt(w0^2 - a^2)) T) leave the unit circle at a = 0
    exactly, together, so no Neimark-Sacker test sees one pair cross (the count of
    complex multipliers outside changes by 4). The branch must still be unstable past
    a = 0 only, with its loss located there (max |mu| - 1, ``loss_without_kind``) and
    named by its critical multiplier: complex, a Neimark-Sacker point."""
    y, p, t = ca.SX.sym("y", 4), ca.SX.sym("p", 2), ca.SX.sym("t")
    a, w = p[0], p[1]
    w0 = 1.7
    rhs = ca.vertcat(y[1], 2 * a * y[1] - w0 ** 2 * y[0] + ca.cos(w * t),
                     y[3], 2 * a * y[3] - w0 ** 2 * y[2] + ca.cos(w * t))
    prob = OdeProblem(rhs, y, p, t=t, period=2 * ca.pi / w, param_names=["a", "w"],
                      name="twin_pairs")
    orbit = solve_periodic(prob, np.zeros((10, 4)), {"a": -0.1, "w": 1.0}, ntst=10,
                           ncol=4)
    assert orbit.success and orbit.stable
    br = continue_periodic(prob, orbit, "a", ds=0.03, max_steps=20,
                           bounds={"a": (-0.2, 0.1)}, locate_tol=0)  # to |phi| 1e-11
    assert [sp.kind for sp in br.special_points] == ["neimark-sacker"]
    assert abs(br.special_points[0].parameter) < 1e-9
    T = 2 * np.pi
    expected = np.exp(1j * w0 * T)
    mu = br.special_points[0].multipliers
    assert np.max(np.abs(np.abs(mu) - 1.0)) < 1e-9         # both pairs on the circle
    # at exp(+-i w0 T), to the collocation error of ntst 10, ncol 4 (7e-7)
    assert np.sum(np.abs(mu - expected) < 1e-5) == 2
    assert np.sum(np.abs(mu - np.conj(expected)) < 1e-5) == 2
    assert br.stable[br.parameter < -1e-6].all() and not br.stable[br.parameter > 1e-6].any()

"""Frequencies as (parameter name, factor) pairs (continuation/torus.py): a problem in a
scaled time tau = t / t_ref whose forcing frequency parameter is in rad/s of t. The
same Duffing torus in t and in tau: the displacement coefficients agree, the velocity
ones differ by t_ref, the exponents by 1 / t_ref; continue_torus follows the factor and
calls on_point once per recorded point."""
import casadi as ca
import numpy as np

from gfb_casadi.continuation import OdeProblem, continue_torus, solve_torus

P = {"c": 0.3, "k": 2.5, "a": 1.0, "F1": 0.6, "F2": 0.4, "w1": 1.0}
T_REF = 0.25


def problem(scale, name):
    """dy/dtau with tau = t / scale; y = (x, dx/dtau)."""
    th1, th2 = ca.SX.sym("theta1"), ca.SX.sym("theta2")
    y, p = ca.SX.sym("y", 2), ca.SX.sym("p", 6)
    c, k, a, F1, F2 = (p[i] for i in range(5))
    v = y[1] / scale
    acc = -c * v - k * y[0] - a * y[0] ** 3 + F1 * ca.cos(th1) + F2 * ca.cos(th2)
    return OdeProblem(scale * ca.vertcat(v, acc) * ca.vertcat(1, scale), y, p,
                      phases=(th1, th2), param_names=list(P), name=name)


def test_scaled_time_frequencies():
    w2 = np.sqrt(2.0)
    ref = solve_torus(problem(1.0, "torus_unscaled"), P, ("w1", w2), (6, 6))
    scaled = problem(T_REF, "torus_scaled")
    tor = solve_torus(scaled, P, (("w1", T_REF), w2 * T_REF), (6, 6))
    assert ref.success and tor.success
    np.testing.assert_allclose(tor.frequencies, np.array(ref.frequencies) * T_REF)
    c_ref, c = ref.coefficients, tor.coefficients
    scale = np.abs(c_ref).max()
    assert np.abs(c[..., 0] - c_ref[..., 0]).max() < 1e-10 * scale
    assert np.abs(c[..., 1] - T_REF * c_ref[..., 1]).max() < 1e-10 * scale
    assert abs(tor.stability.leading_exponent / T_REF
               - ref.stability.leading_exponent) < 1e-6
    seen = []
    branch = continue_torus(scaled, tor, "w1", ds=0.05, max_steps=2, locate=False,
                            on_point=lambda i, t, pt: seen.append((i, pt["parameter"])))
    assert [i for i, _ in seen] == list(range(len(branch)))
    assert np.allclose([p for _, p in seen], branch.parameter)
    f = branch.frequencies
    np.testing.assert_allclose(f[:, 0], T_REF * branch.parameter, rtol=1e-14)


def test_radau_stability_matches_dop853():
    """The implicit (Radau IIA) fundamental matrices give the DOP853 exponents; the
    bias shrinks like the step to the third power (order 3) or faster."""
    prob = problem(1.0, "torus_unscaled")
    tor = solve_torus(prob, P, ("w1", np.sqrt(2.0)), (6, 6))
    ref = tor.stability.leading_exponent
    errs = []
    for h in (0.05, 0.025):
        prob.torus_stability_options = {"method": "radau", "max_step": h}
        from gfb_casadi.continuation.torus_stability import torus_stability
        st = torus_stability(prob, tor)
        errs.append(abs(st.leading_exponent - ref))
        assert np.allclose(np.sort(st.exponents), np.sort(tor.stability.exponents),
                           atol=20 * h ** 3)
    prob.torus_stability_options = {}
    assert errs[1] < errs[0] / 6 and errs[1] < 1e-5


def test_one_fundamental_matrix_for_a_linear_parametric_system():
    """A damped Mathieu oscillator forced at theta1: df/dy depends on theta2 only, so one
    fundamental matrix serves the whole circle; the spectrum equals the one from every
    section point integrated (the general path, forced), and the Duffing Jacobian is
    recognised as depending on y."""
    from gfb_casadi.continuation.torus_stability import (jacobian_depends_on_circle,
                                                         torus_stability)
    th1, th2 = ca.SX.sym("theta1"), ca.SX.sym("theta2")
    y, p = ca.SX.sym("y", 2), ca.SX.sym("p", 1)
    acc = -0.1 * y[1] - (2.0 + 0.4 * ca.cos(th2)) * y[0] + ca.cos(th1)
    prob = OdeProblem(ca.vertcat(y[1], acc * p[0]), y, p, phases=(th1, th2),
                      param_names=["s"], name="torus_mathieu")
    assert not jacobian_depends_on_circle(prob)
    assert jacobian_depends_on_circle(problem(1.0, "torus_duffing_t"))
    tor = solve_torus(prob, {"s": 1.0}, (1.0, np.sqrt(5.0)), harmonics=(1, 6))
    assert tor.success, tor.message
    fast = tor.stability
    prob._jacobian_on_circle = True                       # force every point integrated
    full = torus_stability(prob, tor)
    np.testing.assert_allclose(np.abs(fast.multipliers), np.abs(full.multipliers),
                               rtol=1e-9, atol=1e-12)
    assert abs(fast.leading_exponent - full.leading_exponent) < 1e-9

"""Parametric anti-resonance of a two-degree-of-freedom system, engine vs averaging theory.

System (mass-normalised modal coordinates; one self-excited mode, beta_1 < 0):

    q_i'' + 2 beta_i q_i' + omega_i^2 q_i + eps cos(eta t) sum_j Q_ij q_j = 0,  Q = [[0,1],[1,0]].

First-order averaging (derived here; the result is Tondl's quenching condition, see
A. Tondl, "To the problem of quenching self-excited vibrations", Acta Technica CSAV 43
(1998) 109-116, and F. Dohnal, "Damping by parametric stiffness excitation: resonance and
anti-resonance", J. Vibration and Control 14 (2008) 669-688, eqs. (17)-(20)):
with q_i = A_i exp(i omega_i t) + c.c. and eta = omega_2 - omega_1 + sigma, the slow flow is

    A_1' = -beta_1 A_1 + i k_1 A_2 exp(-i sigma t),   k_1 = eps Q_12 / (4 omega_1)
    A_2' = -beta_2 A_2 + i k_2 A_1 exp(+i sigma t),   k_2 = eps Q_21 / (4 omega_2)

(the diagonal terms of Q resonate only near eta = 2 omega_i). In the frame
a_1 = A_1 exp(i sigma t / 2), a_2 = A_2 exp(-i sigma t / 2) it is autonomous,
a' = S a with S = [[-beta_1 + i sigma/2, i k_1], [i k_2, -beta_2 - i sigma/2]], and the
trivial solution is stable iff both eigenvalues of S have negative real part. At exact
tuning (sigma = 0) this gives beta_1 + beta_2 > 0 and
beta_1 beta_2 + eps^2 Q_12 Q_21 / (16 omega_1 omega_2) > 0, so the self-excited mode is
quenched for eps > eps_crit = 4 sqrt(-omega_1 omega_2 beta_1 beta_2) / |Q_12|.
"""
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from gfb_casadi.continuation import OdeProblem, continue_periodic, solve_periodic

OMEGA = (1.0, 2.5)      # rad/s
BETA = (-0.01, 0.03)    # 1/s, mode 1 self-excited


def averaged_growth_rate(eps, sigma):
    """Largest real part of the slow-flow eigenvalues (1/s), from the averaged system."""
    k1, k2 = eps / (4 * OMEGA[0]), eps / (4 * OMEGA[1])
    s = np.array([[-BETA[0] + 0.5j * sigma, 1j * k1], [1j * k2, -BETA[1] - 0.5j * sigma]])
    return np.max(np.linalg.eigvals(s).real)


def monodromy_radius(eps, eta):
    """Spectral radius of the monodromy matrix by direct integration (independent check)."""
    w2 = np.diag(np.square(OMEGA)); d = np.diag(2 * np.array(BETA)); q = np.array([[0, 1], [1, 0]])

    def rhs(t, y):
        z = y.reshape(4, 4, order="F")
        x, v = z[:2], z[2:]
        a = -d @ v - (w2 + eps * np.cos(eta * t) * q) @ x
        return np.vstack([v, a]).ravel(order="F")

    sol = solve_ivp(rhs, (0, 2 * np.pi / eta), np.eye(4).ravel(order="F"), method="DOP853",
                    rtol=1e-11, atol=1e-13)
    return np.max(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(4, 4, order="F"))))


def problem():
    t = ca.SX.sym("t"); y = ca.SX.sym("y", 4); p = ca.SX.sym("p", 2)   # p = (eps, eta)
    eps, eta = p[0], p[1]
    x, v = y[:2], y[2:]
    coupling = eps * ca.cos(eta * t) * ca.vertcat(x[1], x[0])
    acc = ca.vertcat(-2 * BETA[0] * v[0] - OMEGA[0] ** 2 * x[0],
                     -2 * BETA[1] * v[1] - OMEGA[1] ** 2 * x[1]) - coupling
    return OdeProblem(rhs=ca.vertcat(v, acc), y=y, p=p, t=t, period=2 * ca.pi / eta,
                      param_names=["eps", "eta"])


def test_quenching_threshold_at_difference_tuning(tmp_path):
    eta = OMEGA[1] - OMEGA[0]
    eps_theory = 4 * np.sqrt(-OMEGA[0] * OMEGA[1] * BETA[0] * BETA[1])
    eps_direct = brentq(lambda e: monodromy_radius(e, eta) - 1.0, 0.02, 0.4, xtol=1e-10)
    # First-order averaging errs by O(eps^2): measured 1e-4 relative here.
    assert eps_direct == pytest.approx(eps_theory, rel=1e-3)

    prob = problem()
    orbit = solve_periodic(prob, guess=np.zeros((20, 4)), params={"eps": 0.01, "eta": eta},
                           ntst=30, ncol=4)
    assert orbit.success
    assert np.max(np.abs(orbit.multipliers)) > 1.0          # self-excited, not yet quenched
    branch = continue_periodic(prob, orbit, free="eps", ds=0.02, max_steps=60,
                               bounds={"eps": (0.0, 0.4)}, path=tmp_path / "b.h5")
    ns = [sp for sp in branch.special_points if sp.kind == "neimark-sacker"]
    assert len(ns) == 1
    assert ns[0].parameter == pytest.approx(eps_direct, rel=1e-6)
    assert branch.stable[-1] and not branch.stable[0]


def test_detuned_boundary_matches_averaging():
    # Half-width of the quenching band at eps = 2 eps_crit from averaging theory, against
    # the direct monodromy: the band is centred near omega_2 - omega_1.
    eps_theory = 4 * np.sqrt(-OMEGA[0] * OMEGA[1] * BETA[0] * BETA[1])
    eps = 2 * eps_theory
    sigma_theory = brentq(lambda s: averaged_growth_rate(eps, s), 1e-6, 1.0)
    eta0 = OMEGA[1] - OMEGA[0]
    for side in (+1, -1):
        edge = brentq(lambda e: monodromy_radius(eps, e) - 1.0, eta0,
                      eta0 + side * 3 * sigma_theory, xtol=1e-10)
        # measured: +0.0353 and -0.0340 against +-0.0346 (band centre shifts by O(eps^2))
        assert side * (edge - eta0) == pytest.approx(sigma_theory, rel=0.05)

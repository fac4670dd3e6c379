"""Stability boundaries of the damped Mathieu equation: engine vs direct monodromy.

    x'' + c x' + (a - 2 q cos 2t) x = 0,   period pi.

The first instability tongue (around a = 1) is bounded by a Floquet multiplier through -1
(period doubling of the trivial orbit). Independent reference: the monodromy matrix by
high-accuracy direct integration, with the boundary where trace(M) = -(1 + det M),
det M = exp(-c pi) (Liouville), located by Brent's method.
"""
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from gfb_casadi.continuation import OdeProblem, continue_periodic, solve_periodic

Q, C = 0.5, 0.1


def monodromy(a):
    def rhs(t, y):
        z = y.reshape(2, 2, order="F")
        return np.vstack([z[1], -C * z[1] - (a - 2 * Q * np.cos(2 * t)) * z[0]]).ravel(order="F")
    sol = solve_ivp(rhs, (0, np.pi), np.eye(2).ravel(order="F"), method="DOP853",
                    rtol=1e-12, atol=1e-14)
    return sol.y[:, -1].reshape(2, 2, order="F")


def pd_indicator(a):
    """trace(M) + 1 + det(M): zero where a multiplier is -1."""
    return np.trace(monodromy(a)) + 1.0 + np.exp(-C * np.pi)


def test_first_tongue_boundaries(tmp_path):
    # Bracket the two boundaries around the undamped ones a = 1 -+ q (Abramowitz & Stegun
    # 20.2.25, first order in q), then refine on the direct monodromy.
    lower = brentq(pd_indicator, 0.3, 1.0, xtol=1e-12)
    upper = brentq(pd_indicator, 1.0, 1.8, xtol=1e-12)
    assert 0.3 < lower < 1 - 0.3 * Q and 1 + 0.3 * Q < upper < 1.8

    t = ca.SX.sym("t"); y = ca.SX.sym("y", 2); p = ca.SX.sym("p", 2)
    rhs = ca.vertcat(y[1], -C * y[1] - (p[0] - 2 * p[1] * ca.cos(2 * t)) * y[0])
    prob = OdeProblem(rhs=rhs, y=y, p=p, t=t, period=ca.pi, param_names=["a", "q"])
    orbit = solve_periodic(prob, guess=np.zeros((20, 2)), params={"a": 0.2, "q": Q},
                           ntst=40, ncol=4)
    assert orbit.success and np.max(np.abs(orbit.multipliers)) < 1
    np.testing.assert_allclose(np.sort_complex(orbit.multipliers),
                               np.sort_complex(np.linalg.eigvals(monodromy(0.2))), atol=1e-8)
    branch = continue_periodic(prob, orbit, free="a", ds=0.05, max_steps=200,
                               bounds={"a": (0.2, 2.0)}, path=tmp_path / "mathieu.h5")
    pds = sorted(sp.parameter for sp in branch.special_points if sp.kind == "period-doubling")
    assert len(pds) == 2
    assert pds[0] == pytest.approx(lower, abs=1e-6)
    assert pds[1] == pytest.approx(upper, abs=1e-6)
    inside = (branch.parameter > lower + 1e-3) & (branch.parameter < upper - 1e-3)
    outside = (branch.parameter < lower - 1e-3) | (branch.parameter > upper + 1e-3)
    assert not branch.stable[inside].any() and branch.stable[outside].all()

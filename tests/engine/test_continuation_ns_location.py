"""Neimark-Sacker location on a branch of forced orbits, against a closed-form threshold.

Point-mass rotor on a bearing with cross-coupled stiffness q*Omega (Omega the free
parameter), a constant load, and a nominal forcing period T = 2 pi / 150 s:

    m x'' + c x' + k x + q Omega y = 0,   m y'' + c y' + k y - q Omega x = -m g.

The orbit is the static deflection; its multipliers are exp(lambda T) with lambda the
eigenvalues of the linear system, and the forward mode loses stability (a complex pair of
multipliers through the unit circle) exactly at Omega_th = c sqrt(k/m) / q (with
lambda = i w: w^2 = k/m and c w = q Omega). Here 2000 rad/s. Two decoupled, lightly
damped tilt modes (w = 100 rad/s, multipliers of modulus 0.81) ride along, as on a rotor;
with them the former all-pairs (bialternate) test function located the point 0.3 % low.
"""
import casadi as ca
import numpy as np
import pytest

from gfb_casadi.continuation import OdeProblem, continue_periodic, solve_periodic

M, C, K, Q = 1.0, 20.0, 1.0e4, 1.0                # kg, N s/m, N/m, N/m per rad/s
OMEGA_TH = C * np.sqrt(K / M) / Q                  # 2000 rad/s


def test_neimark_sacker_located_at_exact_threshold(tmp_path):
    t = ca.SX.sym("t"); y = ca.SX.sym("y", 8); p = ca.SX.sym("p", 1)
    x, yy, vx, vy = y[0], y[1], y[4], y[5]
    tilt, tilt_rate = y[2:4], y[6:8]
    # forced problem: the explicit time t is given, the orbit is the static deflection (mm)
    ax = (-C * vx - K * x - Q * p[0] * yy) / M
    ay = (-C * vy - K * yy + Q * p[0] * x) / M - 9.81e3
    tilt_acc = -10.0 * tilt_rate - 1.0e4 * tilt
    prob = OdeProblem(rhs=ca.vertcat(vx, vy, tilt_rate, ax, ay, tilt_acc), y=y, p=p, t=t,
                      period=2 * np.pi / 150.0,
                      param_names=["speed"])
    guess = np.tile([0.0, -9.81e3 / K, 0, 0, 0, 0, 0, 0], (20, 1))
    orbit = solve_periodic(prob, guess, {"speed": 1000.0}, ntst=20, ncol=4)
    assert orbit.success and np.max(np.abs(orbit.multipliers)) < 1
    branch = continue_periodic(prob, orbit, free="speed", ds=100.0, max_steps=60,
                               bounds={"speed": (1000.0, 3000.0)}, path=tmp_path / "ns.h5")
    ns = [sp for sp in branch.special_points if sp.kind == "neimark-sacker"]
    assert len(ns) == 1
    assert ns[0].parameter == pytest.approx(OMEGA_TH, rel=1e-8)
    assert np.max(np.abs(ns[0].multipliers)) == pytest.approx(1.0, abs=1e-8)


def test_stop_on_loss_ends_the_branch_at_the_located_threshold():
    t = ca.SX.sym("t"); y = ca.SX.sym("y", 4); p = ca.SX.sym("p", 1)
    x, yy, vx, vy = y[0], y[1], y[2], y[3]
    ax = (-C * vx - K * x - Q * p[0] * yy) / M
    ay = (-C * vy - K * yy + Q * p[0] * x) / M - 9.81e3
    prob = OdeProblem(rhs=ca.vertcat(vx, vy, ax, ay), y=y, p=p, t=t,
                      period=2 * np.pi / 150.0, param_names=["speed"])
    orbit = solve_periodic(prob, np.tile([0.0, -9.81e3 / K, 0, 0], (20, 1)),
                           {"speed": 1000.0}, ntst=20, ncol=4)
    full = continue_periodic(prob, orbit, free="speed", ds=100.0, max_steps=60,
                             bounds={"speed": (1000.0, 3000.0)})
    short = continue_periodic(prob, orbit, free="speed", ds=100.0, max_steps=60,
                              bounds={"speed": (1000.0, 3000.0)}, stop_on_loss=True)
    assert full.parameter[-1] >= 3000.0 - 1e-6 and short.parameter[-1] < 3000.0
    assert short.stop_reason.startswith("stability lost")
    assert not short.stable[-1] and short.stable[-2]
    np.testing.assert_allclose(short.parameter, full.parameter[:len(short)], rtol=1e-12)
    assert short.special_points[0].parameter == pytest.approx(OMEGA_TH, rel=1e-8)

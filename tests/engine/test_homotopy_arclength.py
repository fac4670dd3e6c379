"""The forcing-amplitude homotopy past a fold (continuation/homotopy.py): the hardening
Duffing oscillator x'' + c x' + x + x^3 = F cos(w t) above its resonance (w = 1.6)
jumps. By harmonic balance, A^2 ((1 - w^2 + 3 A^2 / 4)^2 + (c w)^2) = F^2: the lower
branch ends at a fold near F = 0.87 (A = 0.83), the middle one turns at F ~ 0.12 near
A = 1.44, the upper one reaches F = 1 at A ~ 1.70. From F = 0 the natural-parameter
homotopy stops at the fold; the pseudo-arclength one goes round both folds and lands on
the upper branch, which is checked by integrating one period with solve_ivp (independent
of the collocation)."""
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gfb_casadi.continuation import (OdeProblem, continue_to, continue_to_arclength,
                                     solve_periodic)

W, C = 1.6, 0.05


def duffing():
    t = ca.SX.sym("t")
    y = ca.SX.sym("y", 2)
    p = ca.SX.sym("p", 1)
    rhs = ca.vertcat(y[1], -C * y[1] - y[0] - y[0] ** 3 + p[0] * ca.cos(W * t))
    return OdeProblem(rhs, y, p, t=t, period=2 * np.pi / W, param_names=["F"],
                      name="duffing_forced_fold")


def harmonic_balance_F(A):
    return A * np.sqrt((1 - W ** 2 + 0.75 * A ** 2) ** 2 + (C * W) ** 2)


def test_arclength_homotopy_passes_the_folds_that_stop_the_natural_one():
    prob = duffing()
    start = solve_periodic(prob, np.zeros((10, 2)), {"F": 0.0}, ntst=16, ncol=4)
    assert start.success and np.max(np.abs(start.state)) < 1e-12
    natural = continue_to(prob, start, "F", 1.0)
    assert not natural.success                     # stopped short of the fold
    part = continue_to(prob, start, "F", 1.0, partial=True)   # its last orbit instead
    assert part.success and 0.5 < part.params["F"] < harmonic_balance_F(0.833) + 0.01
    orbit = continue_to_arclength(prob, start, "F", 1.0, ds=0.1, max_steps=200)
    assert orbit.success and orbit.params["F"] == 1.0
    A = 0.5 * (np.max(orbit.state[:, 0]) - np.min(orbit.state[:, 0]))
    # the upper branch: harmonic balance (one harmonic, a few % off) gives A ~ 1.70
    A_hb = next(a for a in np.linspace(1.44, 2.5, 20001) if harmonic_balance_F(a) >= 1.0)
    assert abs(A - A_hb) < 0.05 * A_hb and A > 1.44
    sol = solve_ivp(lambda t, y: [y[1], -C * y[1] - y[0] - y[0] ** 3 + np.cos(W * t)],
                    (0.0, orbit.period), orbit.state[0], method="DOP853", rtol=1e-12,
                    atol=1e-12)
    assert np.max(np.abs(sol.y[:, -1] - orbit.state[0])) < 1e-6


def test_arclength_homotopy_reports_a_target_it_does_not_reach():
    prob = duffing()
    start = solve_periodic(prob, np.zeros((10, 2)), {"F": 0.0}, ntst=16, ncol=4)
    short = continue_to_arclength(prob, start, "F", 1.0, ds=0.1, max_steps=3)
    assert not short.success and "F reached" in short.message
    for bad in ({"ds": 0.0}, {"ds": float("nan")}):
        with pytest.raises(ValueError, match="ds must be finite"):
            continue_to_arclength(prob, start, "F", 1.0, **bad)


def test_arclength_homotopy_stops_where_its_path_turns_back_past_the_floor():
    """From the lower branch at F = 0.5 the path to F = 1 runs back along the middle
    branch to its fold at F ~ 0.12 (harmonic balance) before it can rise on the upper
    one: with the default room behind the start (down to 0.5 - 0.5 = 0) it arrives;
    with ``floor`` 0.3 it stops at its first point below 0.3, before the fold, and says
    so."""
    prob = duffing()
    start = solve_periodic(prob, np.zeros((10, 2)), {"F": 0.0}, ntst=16, ncol=4)
    lower = continue_to(prob, start, "F", 0.5)
    assert lower.success
    free = continue_to_arclength(prob, lower, "F", 1.0, ds=0.1, max_steps=200)
    assert free.success and free.params["F"] == 1.0
    floored = continue_to_arclength(prob, lower, "F", 1.0, ds=0.1, max_steps=200,
                                    floor=0.3)
    assert not floored.success and "bounds" in floored.message
    reached = float(floored.message.split("reached ")[1].split()[0])
    assert 0.13 < reached < 0.3
    with pytest.raises(ValueError, match="floor"):
        continue_to_arclength(prob, lower, "F", 1.0, ds=0.1, floor=0.6)
    # from F = 0.8 on the same path the default room (down to 0.6) stops it on the
    # middle branch; a floor farther back than that, 0 (the path's start), gives the
    # room it had from 0.5 and it arrives on the upper branch
    later = continue_to(prob, lower, "F", 0.8)
    assert later.success
    short = continue_to_arclength(prob, later, "F", 1.0, ds=0.1, max_steps=200)
    assert not short.success and "bounds" in short.message
    assert 0.13 < float(short.message.split("reached ")[1].split()[0]) < 0.6
    room = continue_to_arclength(prob, later, "F", 1.0, ds=0.1, max_steps=200, floor=0.0)
    assert room.success and room.params["F"] == 1.0
    amplitude = 0.5 * np.ptp(room.state[:, 0])
    # the orbit reached from 0.5 (the upper branch, amplitude ~1.7 > the lower fold's
    # 0.83), not one of the lower branch
    assert amplitude == pytest.approx(0.5 * np.ptp(free.state[:, 0]), rel=1e-8)
    assert amplitude > 1.4


def _counting_factor(monkeypatch):
    """Count PeriodicBVP.factor calls (list of the points factored)."""
    from gfb_casadi.continuation import bvp as bvp_module
    calls = []
    original = bvp_module.PeriodicBVP.factor

    def factor(self, z, **kw):
        calls.append(np.array(z))
        return original(self, z, **kw)
    monkeypatch.setattr(bvp_module.PeriodicBVP, "factor", factor)
    return calls


def test_far_start_is_not_refactored_a_near_stalled_one_is(monkeypatch):
    """``solve_refactoring``: a chord pass from a start whose first correction is above
    ``FAR_PREDICTOR`` of the unknowns' size fails without refactorisations (and says
    so); from a near start whose chord stalls (the factorisation from the linear orbit
    at F = 0, the target at F = 0.8 on the lower branch, amplitude ~0.8) the Jacobian
    is factored again and the orbit found, the same as Newton's."""
    from gfb_casadi.continuation import bvp as bvp_module
    prob = duffing()
    start = solve_periodic(prob, np.zeros((10, 2)), {"F": 0.0}, ntst=16, ncol=4)
    target = continue_to(prob, start, "F", 0.8)
    assert target.success
    b = bvp_module.PeriodicBVP(prob, prob.param_vector({"F": 0.8}), 16, 4, "gauss",
                               target.mesh)
    z_star = b.pack(target.state[:-1], None)
    b.set_phase_reference(z_star)
    F0 = b.factor(b.pack(start.state[:-1], None))         # the linear (F = 0) Jacobian
    calls = _counting_factor(monkeypatch)
    far = b.solve_refactoring(F0, 3.0 * z_star, refactor=2)
    assert not far.success and far.first_step > bvp_module.FAR_PREDICTOR
    assert "too far to refactor" in far.message and len(calls) == 0
    near = b.solve_refactoring(F0, 1.02 * z_star, refactor=2)
    assert near.first_step < bvp_module.FAR_PREDICTOR
    assert near.success and len(calls) >= 1 and near.refactored is not None
    assert np.max(np.abs(near.z - z_star)) < 1e-8 * np.max(np.abs(z_star))


def test_natural_homotopy_reuses_refactorisations_but_not_for_its_orbit(monkeypatch):
    """``continue_to`` takes a refactorisation made on a step's way as the next step's
    chord matrix, but the orbit it returns has its multipliers from the Jacobian at the
    orbit itself: the same as those of a new factorisation there, and (forced Duffing,
    no trivial multiplier) their product equals exp(-c T) by Liouville's formula. With
    3 chord iterations per pass the last step is rescued by a refactorisation (whose
    multipliers, at an iterate, were 2e-9 off)."""
    from gfb_casadi.continuation import bvp as bvp_module
    prob = duffing()
    start = solve_periodic(prob, np.zeros((10, 2)), {"F": 0.0}, ntst=16, ncol=4)
    calls = _counting_factor(monkeypatch)
    orbit = continue_to(prob, start, "F", 0.8, chord_iter=3)
    assert orbit.success and orbit.params["F"] == 0.8
    z = orbit.z
    assert any(np.array_equal(c, z) for c in calls)       # factored at the orbit itself
    b = bvp_module.PeriodicBVP(prob, prob.param_vector({"F": 0.8}), 16, 4, "gauss",
                               orbit.mesh)
    b.set_phase_reference(z)
    from gfb_casadi.continuation.newton import NewtonResult
    fresh = b.orbit(z, NewtonResult(True, 0, "converged", z, 0, 0.0), b.factor(z))
    np.testing.assert_allclose(np.sort_complex(orbit.multipliers),
                               np.sort_complex(fresh.multipliers), rtol=0, atol=1e-12)
    assert abs(np.prod(orbit.multipliers) - np.exp(-C * orbit.period)) < 1e-9


def test_path_only_continuation_lies_on_the_branch_with_fewer_factorisations(monkeypatch):
    """``continue_periodic(floquet=False)`` (the arclength homotopy's path): the points
    (after the start) have no multipliers, each is an orbit of its own F (Newton from it at that F moves
    it by < 1e-8), the path passes the same folds to F = 1 (the upper branch, amplitude
    above the middle branch's fold) with fewer factorisations than with multipliers,
    and a path only is refused a file or special points."""
    from gfb_casadi.continuation import continue_periodic
    prob = duffing()
    start = solve_periodic(prob, np.zeros((10, 2)), {"F": 0.0}, ntst=16, ncol=4)
    counts = {}
    for floquet in (True, False):
        calls = _counting_factor(monkeypatch)
        br = continue_periodic(prob, start, "F", ds=0.1, ds_max=0.4, max_steps=200,
                               bounds={"F": (-1.0, 1.0)}, locate=False, floquet=floquet)
        counts[floquet] = len(calls)
        monkeypatch.undo()
        assert br.stop_reason == "parameter left its bounds"
        assert 0.5 * (np.max(br.state[-1][:, 0]) - np.min(br.state[-1][:, 0])) > 1.44
    assert np.all(np.isnan(br.multipliers[1:])) and not np.any(br.stable[1:])
    assert counts[False] < counts[True], counts
    for k in range(1, len(br), 7):
        F = float(br.parameter[k])
        again = solve_periodic(prob, br.state[k][:-1], {"F": F}, ntst=16, ncol=4,
                               tau=br.tau[k][:-1])
        assert again.success and np.max(np.abs(again.state - br.state[k])) < 1e-8
    for bad in ({"locate": True}, {"stop_on_loss": True, "locate": False}):
        with pytest.raises(ValueError, match="paths only"):
            continue_periodic(prob, start, "F", ds=0.1, floquet=False, **bad)

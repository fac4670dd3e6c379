"""A periodic orbit carried to another value of one parameter (a homotopy): natural-
parameter continuation with the orbit's derivative in the parameter as predictor and
chord iterations on the last point's factorisation as corrector (factored again where they
stall, ``PeriodicBVP.solve_refactoring``).

Used to reach an orbit that Newton does not find from a poor guess, e.g. a strongly
forced orbit from the unforced equilibrium (forcing amplitude 0 -> target). The first
step tries the whole way (its predictor is the linear response); a step whose chord
iterations do not contract is halved, one that converges fast is doubled.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .bvp import PeriodicBVP
from .newton import LINALG_ERRORS, NewtonResult


def parameter_derivative(bvp: PeriodicBVP, F, j: int) -> np.ndarray:
    """dz/dp_j (z: Y and, autonomous, T) at F's point with the other parameters fixed:
    solves ``[A, dR/dT; phase, 0] dz = -[dR/dp_j; 0]`` with the factorisation F."""
    dp = F.lin["dp"][:, j]
    x, e = bvp.bordered(F).solve(-dp, np.zeros(bvp.n_extra))
    return np.concatenate([x, e])


def continue_to(problem, orbit, param, target: float, tol: float = 1e-9,
                max_steps: int = 12, chord_iter: int = 24, min_fraction: float = 1e-3,
                linear_solver: str = "auto", partial: bool = False):
    """The orbit at ``param = target`` from ``orbit`` (a PeriodicOrbit) at another
    value, on its mesh (see module docstring); one not converged (``success`` False) is
    first solved by Newton at its own parameter values.

    param: a parameter name or index; tol: the corrector's relative step tolerance (as
    ``solve_periodic``); max_steps: successful predictor-corrector steps at most, and
    three times as many attempts (a target beyond a fold in the parameter is not
    reached: 40 steps crept to a fifth of the way on the ring-excited rotor at 570
    rad/s; counting the failed attempts too, as before, 4 of the 39 excited first
    orbits of ``thesis_stability_nonlinear``'s nonlinear map ran out of steps after a
    few halvings, and their fallback, Newton at tenths of the way, took 130-210
    factorisations, now 34-44); chord_iter: chord
    iterations per step at most; min_fraction: give up when a step falls below this
    fraction of the whole way. Returns a PeriodicOrbit with Floquet multipliers,
    ``success`` False (never an exception) when the target is not reached, with the
    message saying where it stopped; with ``partial``, the last orbit reached instead
    (converged, ``params[param]`` short of the target: a start for
    :func:`continue_to_arclength`) when it got anywhere.
    """
    j = problem.param_index(param)
    p = problem.param_vector(orbit.params)
    bvp = PeriodicBVP(problem, p, orbit.ntst, orbit.ncol, orbit.scheme, orbit.mesh,
                      linear_solver=linear_solver)
    z = bvp.pack(orbit.state[:-1], orbit.period if not problem.forced else None)
    value, target = float(p[j]), float(target)
    total = target - value
    res = NewtonResult(True, 0, "start", z, 0, orbit.residual_norm)
    try:
        bvp.set_phase_reference(z)
        if not orbit.success:               # a guess: Newton at the start value first
            res = bvp.solve(z, tol=tol)
            if not res.success:
                return bvp.orbit(res.z, res)
            z = res.z
            bvp.set_phase_reference(z)
        F = bvp.factor(z)
    except LINALG_ERRORS as exc:
        return bvp.orbit(z, NewtonResult(False, 3, f"singular start: {exc}", z, 0, np.inf))
    step = total
    steps = attempts = 0
    while value != target:
        if steps >= max_steps or attempts >= 3 * max_steps:
            break
        attempts += 1
        trial = target - value if abs(step) >= abs(target - value) else step
        dz = parameter_derivative(bvp, F, j)
        bvp.p[j] = value + trial if trial != target - value else target
        bvp.set_phase_reference(z)
        r = bvp.solve_refactoring(F, z + trial * dz, tol=tol, max_iter=chord_iter)
        # the next step's derivative and chord matrix: a refactorisation made on the
        # way (at an iterate near r.z) serves as well as a new one at r.z
        Fn = r.refactored if r.success else None
        if r.success and Fn is None:
            try:
                Fn = bvp.factor(r.z)
            except LINALG_ERRORS:
                Fn = None
        if Fn is None:
            bvp.p[j] = value
            step = trial / 2
            if abs(step) < min_fraction * abs(total):
                res = NewtonResult(False, 1, f"{problem.param_names[j]} stopped at "
                                   f"{value:.10g} on the way to {target:.10g}: {r.message}",
                                   z, r.iterations, r.residual_norm)
                break
            continue
        z, F, res = r.z, Fn, r
        reached = r                     # the last converged step (for ``partial``)
        value = float(bvp.p[j])
        steps += 1
        step = 2 * trial if r.iterations <= 8 else trial
    try:                        # the orbit's multipliers need the Jacobian at z itself
        F = F if np.array_equal(F.z, z) else bvp.factor(z, multipliers=True)
    except LINALG_ERRORS as exc:
        return bvp.orbit(z, NewtonResult(False, 3, f"singular Jacobian: {exc}", z, 0,
                                         np.inf))
    if value != target and partial and steps:  # however it stopped: from the last orbit
        return bvp.orbit(z, reached, F)
    if value != target and res.success:
        res = NewtonResult(False, 1, f"{problem.param_names[j]} reached only "
                           f"{value:.10g} of {target:.10g} in {steps} steps "
                           f"({attempts} attempts)", z, res.iterations, res.residual_norm)
    return bvp.orbit(z, res, F)


def continue_to_arclength(problem, orbit, param, target: float, ds: float,
                          max_steps: int = 100, tol: float = 1e-9,
                          floor: float | None = None):
    """The orbit at ``param = target`` from ``orbit`` by pseudo-arclength continuation in
    ``param`` (``continue_periodic``, no special points located) until a point passes
    the target, then Newton at the target from the linear interpolation in ``param``
    between the two points around it: where :func:`continue_to` creeps, because the
    orbit changes fast in the parameter (the ring-excited rotor at 570 rad/s, dh/c 0 ->
    0.2: ``continue_to`` stalled at 0.027 after 62 factorisations, this took 72 points
    and 152), or cannot pass a fold in the parameter.

    ds: first arclength step (the unknowns' weighted norm and the parameter, as in
    ``continue_periodic``; up to 4 ds), its sign set towards the target; the branch may
    turn back at folds down to the start minus the whole way, or to ``floor`` when
    given (the end of the parameter's meaningful range behind the start, nearer or
    farther: the path stops there; an orbit already part of the way along a path from
    the range's end goes on with the same room behind it). Returns a PeriodicOrbit,
    ``success`` False (never an exception) with the reason when the target is not
    reached in ``max_steps`` points."""
    from .arclength import continue_periodic
    from .bvp import PeriodicGuess, solve_periodic
    if not (np.isfinite(ds) and ds != 0 and np.isfinite(target)):
        raise ValueError(f"continue_to_arclength: ds must be finite and nonzero and the "
                         f"target finite, got ds={ds!r}, target={target!r}")
    start, target = float(orbit.params[param]), float(target)
    total = target - start
    if total == 0:
        return orbit
    back = start - total
    if floor is not None:
        if not np.isfinite(floor) or (start - floor) * np.sign(total) < 0:
            raise ValueError(f"continue_to_arclength: floor {floor!r} must lie behind "
                             f"the start {start!r} (away from the target)")
        back = floor
    lo, hi = sorted((back, target))
    branch = continue_periodic(problem, orbit, free=param, ds=np.copysign(abs(ds), total),
                               ds_max=4 * abs(ds), max_steps=max_steps,
                               bounds={param: (lo, hi)}, locate=False, tol=tol,
                               floquet=False)
    p = branch.parameter
    k = len(p) - 2
    if k < 0 or (p[-1] - target) * np.sign(total) < 0:
        why = f"{param} reached {p[-1]:.10g} of {target:.10g} in {len(p) - 1} points " \
              f"({branch.stop_reason})"
        return dataclasses.replace(orbit, success=False, message=why)
    w = (target - p[k]) / (p[k + 1] - p[k])
    guess = PeriodicGuess((1 - w) * branch.state[k] + w * branch.state[k + 1],
                          branch.tau[k], float((1 - w) * branch.period[k]
                                               + w * branch.period[k + 1]),
                          dict(orbit.params, **{param: target}), mesh=orbit.mesh)
    return solve_periodic(problem, guess, ntst=orbit.ntst, ncol=orbit.ncol,
                          scheme=orbit.scheme, tol=tol)

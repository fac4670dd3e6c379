"""One periodic branch in rotor speed of the excited rotor (linear, or nonlinear: the
ring-excited transient GFB model, ``periodic_model.NonlinearExcited``): a picklable sweep job.

``branch_job(args)`` rebuilds the model from ``periodic_model.model_data``'s dict,
finds the gravity-loaded periodic orbit of period 2 pi / Omega_ex at the first speed,
continues it in rotor speed (pseudo-arclength, Floquet multipliers, fold / period-doubling
/ Neimark-Sacker / branch points located by the engine) and returns plain arrays: the
engine's Branch (period converted to s), the max/min of the named outputs per point and
the stability threshold. Jobs hold no compiled objects; each worker compiles (or loads
from the code-generation cache) the same model library.
"""
from __future__ import annotations

import hashlib
import pickle

import numpy as np

from scipy.optimize import brentq

from gfb_casadi import progress
from gfb_casadi.continuation import (PeriodicGuess, continue_periodic, continue_to,
                                     continue_to_arclength, solve_periodic)
from gfb_casadi.continuation.bifurcation import nontrivial

from . import model as pm

LOSS_KINDS = ("neimark-sacker", "period-doubling", "branch-point", "fold")
# the stop reasons of a branch that covered what it was asked to
COMPLETE = ("parameter left its bounds", "stability lost (stop_on_loss)")


def threshold(parameter, stable, special_points, lo=None):
    """First loss of stability along a branch, in the order of its points (the order
    of the continuation: a run-up from the branch's start).

    parameter (n,), stable (n,) bool, special_points [SpecialPoint] (``index``: the
    point it was recorded as). Returns (value, kind): the located special point at the
    first stable -> unstable change (kind of that point), else the midpoint between the
    two samples ("bracket"); the branch's start if unstable from the start
    ("unstable_from_start"); (nan, "none") when stable throughout. Points below ``lo``
    are ignored. Along the points, not sorted by parameter: on a branch with folds the
    sort mixed the sheets of an S-shaped loop (the 175 rad/s branch of
    ``cases/thesis_stability_nonlinear.yaml`` has six), where the run-up loses
    stability at the first fold it meets.
    """
    p, s = np.asarray(parameter, float), np.asarray(stable, bool)
    index = np.arange(len(p))
    if lo is not None:
        keep = p >= lo - 1e-9
        p, s, index = p[keep], s[keep], index[keep]
    if not len(p):
        return float("nan"), "none"
    if not s[0]:
        return float(p[0]), "unstable_from_start"
    bad = np.nonzero(~s)[0]
    if not len(bad):
        return float("nan"), "none"
    k = bad[0]
    pair = (index[k - 1], index[k])
    inside = [sp for sp in special_points if sp.kind in LOSS_KINDS and sp.index in pair]
    if inside:
        sp = min(inside, key=lambda q: q.index)
        return float(sp.parameter), sp.kind
    return float(0.5 * (p[k - 1] + p[k])), "bracket"


def growth(prob, model, form, speed, wex, delta, ntst, ncol, guess_orbit=None):
    """max |nontrivial Floquet multiplier| - 1 of the orbit at a fixed speed (nan if the
    orbit is not found). guess_orbit: (tau (n_time,), state (n_time, n_state)) of a
    nearby orbit to start Newton from (else, or if that fails, the static state at
    ``speed``, which for the nonlinear model costs an equilibrium solve)."""
    params = {"speed": speed, "excitation_frequency": wex, "delta": delta}
    orbit = None
    if guess_orbit is not None:
        tau, state = guess_orbit
        orbit = solve_periodic(prob, state, params, period=pm.orbit_period(model, wex),
                            ntst=ntst, ncol=ncol, tau=tau)
    if orbit is None or not orbit.success:
        guess, period = pm.initial_guess(model, speed, wex, form)
        orbit = first_orbit(prob, model, guess, params, period, ntst, ncol)
    if not orbit.success:
        return float("nan")
    return float(np.max(np.abs(nontrivial(orbit.multipliers, not prob.forced))) - 1.0)


# the ring-amplitude homotopy: natural-parameter steps while they are cheap (the linear
# response reaches most first orbits of thesis_stability_nonlinear's map in one step),
# then pseudo-arclength in delta from the last orbit reached (ARCLENGTH_DS: its first
# step in the arclength of the states' weighted norm and delta together, no unit)
NATURAL_STEPS, NATURAL_MIN_FRACTION = 12, 1e-3
ARCLENGTH_DS, ARCLENGTH_STEPS = 0.1, 100


def first_orbit(prob, model, guess, params, period, ntst, ncol, start=None):
    """The orbit at ``params`` from the static ``guess``. For the nonlinear model with
    the rings moving: the unexcited orbit (the equilibrium, ``delta`` 0) carried to
    ``delta`` by the engine's homotopy (``continuation.continue_to``: the linear
    response as the first predictor, chord corrections; at most ``NATURAL_STEPS``
    steps, none below ``NATURAL_MIN_FRACTION`` of the way), then from the last orbit it
    reached by pseudo-arclength continuation in ``delta``
    (``continuation.continue_to_arclength``, the path free to turn back down to delta
    0). Without the unexcited orbit: Newton from the static guess at the whole
    amplitude, then Newton at tenths of it (``_amplitude_ramp``).

    start: a ``first_orbit_data`` dict of an orbit on that path at the same speed and
    excitation frequency and a smaller delta (the first orbit of the map's job at the
    delta before): the homotopy goes on from it instead of from delta 0, along the
    same path (the orbits at delta 0.3 and 0.4 of thesis_stability_nonlinear's map
    equal those from delta 0 within 1e-9 relative, at 58.6 s of CPU instead of 130 s
    for the 26 jobs). Ignored when it does not fit (another speed, excitation
    frequency or mesh, a delta not below ``params``'s) or Newton does not converge
    on it.

    On the 39 excited first orbits of thesis_stability_nonlinear's map the natural
    homotopy with a fallback to the ramp at tenths of the amplitude took 2121
    factorisations and missed 5 (each failure 120-220 factorisations): it crept in
    steps of 1/16-1/80 of the way where the orbit changes fast in delta, and the ramp
    started again from delta 0."""
    ringed = params["delta"] > 0 and isinstance(model, pm.NonlinearExcited)
    if ringed:
        base = _chained_start(prob, start, params, ntst, ncol)
        if base is None:
            base = solve_periodic(prob, guess, dict(params, delta=0.0), period=period,
                                  ntst=ntst, ncol=ncol)
        if base.success:
            orbit = continue_to(prob, base, "delta", params["delta"],
                                max_steps=NATURAL_STEPS,
                                min_fraction=NATURAL_MIN_FRACTION, partial=True)
            # the path in delta stops where it turns back below delta 0 (a ring at -delta
            # moves as one at +delta half an excitation period later: nothing new, and
            # 690 rad/s at dh/c 0.4 spent its last points between 0 and -0.2)
            start = orbit if orbit.success else base
            if start.params["delta"] != params["delta"]:
                orbit = continue_to_arclength(prob, start, "delta", params["delta"],
                                              ds=ARCLENGTH_DS, max_steps=ARCLENGTH_STEPS,
                                              floor=0.0)
            return orbit
    orbit = solve_periodic(prob, guess, params, period=period, ntst=ntst, ncol=ncol)
    if not orbit.success and ringed:
        orbit = _amplitude_ramp(prob, guess, params, period, ntst, ncol)
    return orbit


def first_orbit_data(orbit) -> dict:
    """What a later job needs to start from a converged first orbit: state (n_time, n)
    in the model's scaled units at tau (n_time,) in [0, 1], period (model time), mesh
    (ntst + 1,) or None (uniform), ntst, ncol and params ({name: value}: speed,
    excitation_frequency in rad/s, delta)."""
    mesh = None if orbit.mesh is None else np.asarray(orbit.mesh, float)
    return {"state": np.asarray(orbit.state, float), "tau": np.asarray(orbit.tau, float),
            "period": float(orbit.period), "mesh": mesh,
            "ntst": int(orbit.ntst), "ncol": int(orbit.ncol),
            "params": {k: float(v) for k, v in orbit.params.items()}}


def _chained_start(prob, start, params, ntst, ncol):
    """The converged orbit at ``start`` (``first_orbit_data``), or None where there is
    none, it does not fit ``params`` and the mesh (``first_orbit``) or Newton fails."""
    if not start:
        return None
    p = start["params"]
    fits = (int(start["ntst"]) == ntst and int(start["ncol"]) == ncol
            and all(p.get(k) == params[k] for k in ("speed", "excitation_frequency"))
            and 0.0 < p.get("delta", -1.0) < params["delta"])
    state, tau = np.asarray(start["state"], float), np.asarray(start["tau"], float)
    if not fits or state.shape != (tau.size, prob.n) or not np.all(np.isfinite(state)):
        return None
    guess = PeriodicGuess(state, tau,
                          float(start["period"]), dict(params, delta=p["delta"]),
                          mesh=None if start.get("mesh") is None
                          else np.asarray(start["mesh"], float))
    orbit = solve_periodic(prob, guess, ntst=ntst, ncol=ncol)
    return orbit if orbit.success else None


def refine_threshold(prob, model, form, branch, wex, delta, ntst, ncol, xtol=1e-6):
    """Threshold speed by Brent's method on ``growth`` between the last stable and the
    first unstable point along the branch (orbits solved at fixed speed, each from the
    branch's orbit at the last stable point): for a loss that the engine detected by
    the multipliers' moduli but could not locate as a special point (kind "bracket").
    When the first unstable point's growth is +-1e-12 (a located point), it is the
    answer. Returns nan when there is no such bracket or an orbit inside is not found."""
    p, st = np.asarray(branch.parameter), np.asarray(branch.stable, bool)
    bad = np.nonzero(~st)[0]
    if not len(bad) or bad[0] == 0:
        return float("nan")
    k = bad[0]
    start = (branch.tau[k - 1], branch.state[k - 1])

    def f(speed):
        return growth(prob, model, form, speed, wex, delta, ntst, ncol, guess_orbit=start)
    a, fa = p[k - 1], f(p[k - 1])
    if abs(fa) < 1e-9:
        return float(a)
    b, fb = p[k], f(p[k])
    if abs(fb) < 1e-9:
        return float(b)
    if not (np.isfinite(fa) and np.isfinite(fb)) or fa * fb > 0:
        return float("nan")
    lo, hi = sorted((a, b))
    try:
        return float(brentq(f, lo, hi, xtol=xtol, rtol=1e-12))
    except ValueError:          # an orbit not found inside (e.g. at a branch point)
        return float("nan")


def _unlocated(branch, value) -> bool:
    """The special point at ``value`` (rad/s) was detected but not located: the engine
    recorded it at the unstable end of its step (a located one sits on the unit circle
    and counts as stable), so its speed is only the step's end."""
    at = [sp for sp in branch.special_points if sp.parameter == value]
    return bool(at) and not bool(branch.stable[at[0].index])


def mesh_size(args, wex) -> int:
    """Collocation intervals: ``ntst`` if given, else enough for ``max_frequency``
    (rad/s, default 2500: the rotor-bearing modes that matter) to have at most half an
    oscillation per interval over the period 2 pi / Omega_ex, and at least 12
    (ncol 6: the threshold then changes by < 1e-4 relative on doubling the mesh)."""
    ntst = args.get("ntst", "auto")
    if ntst not in (None, "auto", 0):
        return int(ntst)
    return max(12, int(np.ceil(2.0 * float(args.get("max_frequency", 2500.0)) / wex)))


def _amplitude_ramp(prob, guess, params, period, ntst, ncol,
                    steps=tuple(np.linspace(0.1, 1.0, 10))):
    """The orbit at ``params["delta"]`` reached through smaller amplitudes, each orbit the
    guess of the next (nonlinear model: large ring amplitudes from the equilibrium; in
    steps of a tenth: quarters missed the orbit of the thesis rotor at dh/c = 0.2,
    Omega_ex = 690 rad/s, 1800 rad/s, which tenths reach)."""
    delta, tau, orbit = params["delta"], None, None
    for f in steps:
        orbit = solve_periodic(prob, guess, dict(params, delta=f * delta), period=period,
                            ntst=ntst, ncol=ncol, tau=tau)
        if not orbit.success:
            return orbit
        guess, tau, period = orbit.state, orbit.tau, orbit.period
    return orbit


def _step_progress(prefix, lo, hi):
    """on_point for continue_periodic: the share of the speed range [lo, hi] (rad/s)
    covered, with the time left (``gfb_casadi.progress``); None without a prefix."""
    if not prefix:
        return None
    emit = progress.stderr_lines("") if progress.in_worker() else None
    tracker = progress.Progress(prefix, hi - lo, "rad/s", emit=emit, every=15.0)

    def on_point(index, speed):
        tracker.update(speed - lo, f"point {index}, {speed:.6g} rad/s")
    on_point.close = tracker.close          # a branch may stop short of hi
    return on_point


_BUILT: dict = {}             # (digest of the model data, form, name) -> (model, problem)


def model_and_problem(data: dict, form: str, name: str):
    """(model, engine problem) of ``periodic_model.model_data``'s dict, built once per
    process for the same data, form and name: a map's jobs all carry the same model, and
    building it (its CasADi Jacobians, the generated C that keys the compiled library)
    took 0.8-1 s of each nonlinear job. The objects hold no state of a solve, so a job's
    result does not depend on which jobs ran before it in the worker."""
    key = (hashlib.sha256(pickle.dumps(data, protocol=5)).hexdigest(), form, name)
    if key not in _BUILT:
        if len(_BUILT) >= 4:
            _BUILT.pop(next(iter(_BUILT)))
        model = pm.build_model(data)
        _BUILT[key] = (model, pm.problem(model, form, name))
    return _BUILT[key]


def locate_tol(args: dict, nonlinear: bool) -> float:
    """The relative precision of a branch's located special points: the case's
    ``locate_tol``, else 1e-6 for the nonlinear model (its corrections take 0.1 s each)
    and 0 for the linear one (|phi| <= 1e-11: its corrections take milliseconds)."""
    value = args.get("locate_tol")
    if value is None:
        return 1e-6 if nonlinear else 0.0
    return float(value)


def branch_job(args: dict) -> dict:
    """Continue one branch. args: model (model_data dict), form ("forced"|"oscillator"),
    excitation_frequency (rad/s), delta, speed_range [lo, hi] (rad/s), ds (rad/s),
    max_steps, ntst, ncol, outputs (names), name (problem name); optional locate_tol
    (``locate_tol``), refine (Brent
    refinement of the threshold, default True), stop_on_loss (end the branch at the
    first loss of stability, default False), progress (prefix of the progress lines
    of the steps; none without it), start (``first_orbit_data`` of the first orbit of
    the job at a smaller delta, where the ring homotopy goes on from: ``first_orbit``).

    Returns {branch (engine Branch, period in s), outputs, output_max, output_min
    (n_point, n_out) m, threshold (rad/s or nan: refined by ``refine_threshold``),
    threshold_located (the engine's special point), threshold_kind,
    excitation_frequency, delta, success, message, first_orbit (``first_orbit_data``
    of the branch's first orbit for the nonlinear model, else None)}.
    """
    form = args.get("form", "forced")
    model, prob = model_and_problem(args["model"], form, args.get("name", "linear_excited"))
    lo, hi = (float(v) for v in args["speed_range"])
    wex, delta = float(args["excitation_frequency"]), float(args["delta"])
    guess, period = pm.initial_guess(model, lo, wex, form)
    params = {"speed": lo, "excitation_frequency": wex, "delta": delta}
    ntst, ncol = mesh_size(args, wex), int(args.get("ncol", 6))
    orbit = first_orbit(prob, model, guess, params, period, ntst, ncol,
                        start=args.get("start"))
    nonlinear = args["model"].get("kind") == "nonlinear"
    # the start of the job at the next delta (the nonlinear model's ring homotopy)
    start = first_orbit_data(orbit) if orbit.success and nonlinear else None
    out = {"excitation_frequency": wex, "delta": delta, "outputs": list(args.get("outputs", [])),
           "time_scale": model.time_scale, "state_scale": model.state_scale(form == "oscillator"),
           "first_orbit": start}
    if not orbit.success:
        return dict(out, success=False, message=f"first orbit: {orbit.message}",
                    branch=None, threshold=float("nan"), threshold_kind="none")
    steps = _step_progress(args.get("progress"), lo, hi)
    branch = continue_periodic(prob, orbit, free="speed", ds=float(args.get("ds", 25.0)),
                               on_point=steps,
                               ds_max=float(args.get("ds_max", 4 * args.get("ds", 25.0))),
                               max_steps=int(args.get("max_steps", 400)),
                               bounds={"speed": (lo, hi)}, tol=1e-9,
                               stop_on_loss=bool(args.get("stop_on_loss", False)),
                               locate_tol=locate_tol(args, nonlinear))
    if steps is not None:
        steps.close()
    branch.period = branch.period * model.time_scale
    for sp in branch.special_points:
        sp.period *= model.time_scale
    O = model.output_matrix(out["outputs"], form == "oscillator")
    values = np.einsum("ok,ptk->pto", O, branch.state)
    located, kind = threshold(branch.parameter, branch.stable, branch.special_points)
    th = located
    # a located special point is the zero of its test function (to 1e-11, or within
    # 1e-6 of the speed for the nonlinear model): solving orbits at fixed speed again
    # around it (1-10 Newton solves of 2-6 factorisations each) only repeated it
    if (kind == "bracket" or _unlocated(branch, located)) and args.get("refine", True):
        xtol = 1e-6 if not nonlinear else 1e-5 * lo        # rad/s (nonlinear: 4 s/orbit)
        refined = refine_threshold(prob, model, form, branch, wex, delta, ntst, ncol,
                                   xtol=xtol)
        th = refined if np.isfinite(refined) else located
    complete = branch.stop_reason in COMPLETE
    message = branch.stop_reason if complete else (
        f"the branch stopped at {branch.parameter[-1]:.6g} rad/s, short of the speed range "
        f"[{lo:g}, {hi:g}]: {branch.stop_reason}")
    # a branch that stopped early has no threshold above its last point: unknown, not
    # "stable throughout"
    good = len(branch) > 1 and (complete or kind not in ("none",))
    return dict(out, success=good, complete=complete, message=message, branch=branch,
                output_max=values.max(axis=1), output_min=values.min(axis=1),
                threshold=th, threshold_kind=kind, threshold_located=located)

"""Pseudo-arclength continuation of periodic orbits (thesis 2.5.11-2.5.14).

Tangent predictor; corrector: chord iterations
with the factorisation made at the last point (which also gives its multipliers and
tangent), the Jacobian factored again where they stop contracting (once), the
step halved if that fails too (Newton from the predictor without a factorisation);
adaptive step (``ContinuationSettings.next_step``: 2x after at most 4 chord
iterations, 1.5x after at most 8, unchanged after a failed attempt; halved on failure,
stop below ``ds_min`` with the reason recorded), special points located by inverse
interpolation in arclength (``bifurcation.interpolating_locate``), optional mesh
adaptation every ``adapt_every`` steps, every point appended to HDF5 as computed, and
``resume_periodic`` to continue a branch stored in a file.
"""
from __future__ import annotations

import json

import numpy as np

from . import bifurcation as bif
from .branch import (BranchWriter, SpecialPoint, append_point, branch_from_group,
                     empty_branch, find_branch_group, _open_group)
from .bvp import PeriodicBVP
from .newton import LINALG_ERRORS
from .settings import ContinuationSettings


# refactorisations of a stalled chord corrector before the step is halved: one (of the
# rules tried on the 175 rad/s branch of thesis_stability_nonlinear up to 2700 rad/s,
# the fewest factorisations among those that kept its six folds: 386 for 214 points,
# against 442-553 with two; a second one rarely rescued the step)
REFACTOR = 1
LOCATE_REFACTOR = 2        # for the corrected points of a special point's location
# A fold's location stops after FOLD_STALL corrections in a row that did not halve the
# smallest |tangent's parameter component| so far: near a sharp fold the component of
# the unit tangent is computed to 5e-8-1e-6 only (the bordered system's condition), so
# |phi| <= 1e-11 was never met and every fold took all 12 corrections (the first fold of
# the 175 rad/s branch of thesis_stability_nonlinear: 6 now, the same fold to 1e-11
# rad/s); a smooth fold still meets 1e-11 (its multiplier within 1e-9 of 1:
# tests/engine/test_rounding.py).
FOLD_STALL = 2


class _Continuation:
    """State of one running continuation: bvp, current point, tangent, step, output."""

    def __init__(self, problem, bvp, z, t, ds, settings, bounds, writer, branch,
                 progress):
        self.problem, self.bvp, self.z, self.t, self.ds = problem, bvp, z, t, ds
        self.settings, self.bounds, self.writer, self.branch = settings, bounds, writer, branch
        self.progress = progress
        self.on_point = None            # callable(index, free parameter) per point
        self.auto = not problem.forced
        self.F = None
        self.floquet = True             # multipliers at every point (else a path only)
        self.chord_iterations = self.newton_iterations = 0
        self.s = float(branch.arclength[-1]) if len(branch) else 0.0

    # ------------------------------------------------------------------ points
    def record(self, orbit, t, ds, next_ds=None):
        """Append a converged orbit with tangent t and step ds to file and memory;
        next_ds: the step proposed from it (kept in the branch's attribute
        ``next_step_size`` with the point, for ``resume_periodic``)."""
        self.s += abs(ds)
        point = {"parameter": orbit.params[self.settings.free], "period": orbit.period,
                 "multipliers": orbit.multipliers, "stable": orbit.stable,
                 "newton_iterations": orbit.newton_iterations,
                 "residual_norm": orbit.residual_norm, "step_size": ds,
                 "arclength": self.s, "params": np.array(list(orbit.params.values())),
                 "amplitude_max": orbit.amplitude_max, "amplitude_min": orbit.amplitude_min,
                 "tangent": t, "orbits/state": orbit.state, "orbits/tau": orbit.tau,
                 "trivial_multiplier_error": orbit.trivial_multiplier_error}
        if self.writer is not None:
            if next_ds is not None:
                self.writer.group.attrs["next_step_size"] = float(next_ds)
            self.writer.append(point)
        append_point(self.branch, point)
        if self.on_point is not None:
            self.on_point(len(self.branch) - 1, float(point["parameter"]))
        return len(self.branch) - 1

    def special(self, kind, index, orbit):
        sp = SpecialPoint(kind, index, float(orbit.params[self.settings.free]),
                          float(orbit.period), orbit.multipliers)
        self.branch.special_points.append(sp)
        if self.writer is not None:
            self.writer.add_special(sp)
        self.log(f"  {kind} at {self.settings.free} = {sp.parameter:.10g}")

    def log(self, msg):
        if self.progress is not None:
            self.progress(msg)

    # ------------------------------------------------------------------ steps
    def correct(self, z, t, ds, F=None, start=None, refactor=None):
        """Corrector from (z, t) at arclength ds: chord iterations with the
        factorisation F (at z, or at a point near the solution), refactored where they
        stall (``PeriodicBVP.solve_refactoring``), when F is given, else Newton, both
        from ``start`` (default the tangent predictor ``z + ds t``).

        Returns (NewtonResult, Factorization at the new point or None)."""
        bvp, st = self.bvp, self.settings
        bvp.arc = (z, t, ds)
        bvp.set_phase_reference(z)
        res = None
        z0 = z + ds * t if start is None else start
        if F is not None:
            res = bvp.solve_refactoring(F, z0, tol=st.tol, max_iter=3 * st.max_iter,
                                        refactor=REFACTOR if refactor is None else refactor)
            self.chord_iterations += res.iterations
        # Newton from the predictor only without a factorisation: after the chord
        # iterations and their refactorisations failed, it failed as well near a sharp
        # fold, at 8 factorisations per failed step, where a halved step succeeds
        if res is None:
            res = bvp.solve(z0, tol=st.tol, max_iter=st.max_iter)
            self.newton_iterations += res.iterations
        if not res.success:
            return res, None
        if not self.floquet and res.refactored is not None:
            return res, res.refactored      # near res.z: enough for a path's tangent
        try:
            return res, bvp.factor(res.z, multipliers=self.floquet)
        except LINALG_ERRORS as exc:
            res.success, res.status = False, 3
            res.message = f"singular Jacobian at the corrected point: {exc}"
            return res, None

    def locate_points(self, kinds, z_a, t_a, F_a, orbit_a, ds, orbit_b, t_b):
        """Locate each detected special point between a and b; record them in order."""
        found = []
        for kind in kinds:
            crossing = None
            if kind == "neimark-sacker":
                crossing = bif.ns_crossing(orbit_a.multipliers, orbit_b.multipliers,
                                           self.auto)

            def value(orbit, t, s):
                if crossing is not None:        # the crossing pair, by continuity
                    ref = crossing[0] + (s / ds) * (crossing[1] - crossing[0])
                    return bif.ns_tracked_value(orbit.multipliers, ref, self.auto)
                return bif.orbit_test_value(kind, orbit.multipliers, self.auto, t[-1])

            # the last corrected point: the next one starts from its tangent line and
            # chord iterations with its factorisation (nearer than a's)
            near = {"s": 0.0, "z": z_a, "t": t_a, "F": F_a}

            def value_at(s):
                start = near["z"] + (s - near["s"]) * near["t"]
                # a trial that fails leaves the point unlocated: a second
                # refactorisation first (one lost the Neimark-Sacker point of the
                # nonlinear map at dh/c 0.4, 390 rad/s)
                res, F = self.correct(z_a, t_a, s, near["F"], start=start,
                                      refactor=LOCATE_REFACTOR)
                if not res.success:
                    return np.nan, None
                orb = self.bvp.orbit(res.z, res, F)
                if not orb.success:
                    return np.nan, None
                t = self.bvp.tangent(self.bvp.bordered(F, res.z), t_a)
                near.update(s=s, z=res.z, t=t, F=F)
                return value(orb, t, s), (orb, t)

            phi_a, phi_b = value(orbit_a, t_a, 0.0), value(orbit_b, t_b, ds)
            guess, known = None, ()
            if crossing is not None and len(self.branch) >= 2:
                # the parabola through the point before a as well
                h = float(self.branch.arclength[-1] - self.branch.arclength[-2])
                phi_prev = bif.ns_tracked_value(self.branch.multipliers[-2], crossing[0],
                                                self.auto)
                guess = bif.quadratic_root(-h, phi_prev, ds, phi_a, phi_b)
                known = [(-h, phi_prev)]
            scale = max(abs(float(orbit_a.params[self.settings.free])), 1.0)
            best = bif.interpolating_locate(value_at, ds, phi_a, phi_b, guess=guess,
                                            known=known,
                                            stall=FOLD_STALL if kind == "fold" else 0,
                                            xtol=self.settings.locate_tol * scale)
            if best is not None:
                ref = None if crossing is None else \
                    crossing[0] + (best[0] / ds) * (crossing[1] - crossing[0])
                found.append((best[0], kind, best[1], ref))
        s_a = self.s
        for s, kind, (orb, t), ref in sorted(found, key=lambda item: abs(item[0])):
            orb.stable = bif.stable_when_located(kind, orb.multipliers, self.auto, ref)
            self.s = s_a
            idx = self.record(orb, t, s)
            if kind == "stability-loss":
                kind = bif.loss_kind(orb.multipliers, self.auto)
            self.special(kind, idx, orb)
        self.s = s_a
        return [k for k in kinds if k not in {f[1] for f in found}
                and k != "stability-loss"]

    def in_bounds(self, p) -> bool:
        for name, (lo, hi) in self.bounds.items():
            v = p[self.problem.param_index(name)]
            if not lo <= v <= hi:
                return False
        return True

    def run(self, max_steps: int, orbit_a) -> str:
        """Take up to ``max_steps`` steps from the current point; return the stop reason."""
        st = self.settings
        steps = failures = 0
        while steps < max_steps:                # failed attempts do not count
            res, F = self.correct(self.z, self.t, self.ds, self.F)
            # a converged point also needs its residual small against its terms
            orbit = None if not res.success else self.bvp.orbit(res.z, res, F) \
                if self.floquet else self.bvp.path_orbit(res.z, res, F)
            if orbit is None or not orbit.success:
                why = res.message if orbit is None else orbit.message
                self.log(f"  step {self.ds:.3g} failed ({why}); halving")
                self.ds /= 2
                failures += 1
                if abs(self.ds) < st.ds_min:
                    return f"step size below ds_min ({st.ds_min:g}): {why}"
                continue
            steps += 1
            next_ds = st.next_step(self.ds, res.iterations, failures)
            failures = 0
            t_new = self.bvp.tangent(self.bvp.bordered(F, res.z), self.t)
            missed = []
            if st.locate:
                sig_a = bif.orbit_signature(orbit_a.multipliers, self.auto)
                sig_b = bif.orbit_signature(orbit.multipliers, self.auto)
                kinds = bif.detect_orbit(sig_a, sig_b, self.t[-1], t_new[-1])
                if bif.loss_without_kind(sig_a, sig_b, kinds):
                    kinds = ["stability-loss"]
                if kinds:
                    missed = self.locate_points(kinds, self.z, self.t, self.F, orbit_a,
                                                self.ds, orbit, t_new)
            idx = self.record(orbit, t_new, self.ds, next_ds)
            for kind in missed:                 # detected but not located: keep at b
                self.log(f"  {kind} detected but not located; recorded at point {idx}")
                self.special(kind, idx, orbit)
            p = orbit.params[st.free]
            self.log(f"point {idx}: {st.free} = {p:.8g}, period = {orbit.period:.8g}, "
                     f"ds = {self.ds:.3g}, newton {res.iterations}, "
                     f"{'stable' if orbit.stable else 'unstable'}")
            self.z, self.t, self.F, orbit_a = res.z, t_new, F, orbit
            self.ds = next_ds
            if st.stop_on_loss and not orbit.stable and np.any(self.branch.stable):
                return "stability lost (stop_on_loss)"
            if not self.in_bounds(self.bvp.unpack(self.z)[2]):
                return "parameter left its bounds"
            if st.max_period and orbit.period > st.max_period:
                return f"period above max_period ({st.max_period:g})"
            if st.adapt_every and (len(self.branch) % st.adapt_every == 0):
                self.adapt_mesh()
        return "max_steps reached"

    def adapt_mesh(self):
        """Equidistribute the error estimate; move z and t onto the new mesh."""
        old = self.bvp
        Y, T, p = old.unpack(self.z)
        new_mesh = old.coll.adapted_mesh(Y)
        new = PeriodicBVP(self.problem, old.p, old.coll.N, old.coll.m, old.coll.scheme,
                          new_mesh, free=old.free, linear_solver=old.linear_solver)
        Yt = self.t[:old.nY].reshape(Y.shape)
        z = np.concatenate([old.coll.evaluate(Y, new.coll.tau_basis).ravel(),
                            self.z[old.nY:]])
        t = np.concatenate([old.coll.evaluate(Yt, new.coll.tau_basis).ravel(),
                            self.t[old.nY:]])
        self.bvp, self.z, self.F = new, z, None
        self.t = t / np.sqrt(new.inner(t, t))


def continue_periodic(problem, orbit, free, ds=0.01, max_steps=100, bounds=None,
                      path=None, ds_min=1e-6, ds_max=None, tol=1e-9, max_iter=8,
                      adapt_every=0, max_period=None, locate=True, progress=None,
                      linear_solver="auto", stop_on_loss=False, on_point=None,
                      locate_tol=1e-6, floquet=True):
    """Continue the periodic ``orbit`` of ``problem`` in parameter ``free``.

    ds: first step (its sign sets the direction of the free parameter); max_steps: the
    most points; bounds: {name: (lo, hi)}; path: HDF5 file path or h5py Group (the
    analysis group) to append every point to; progress: callable(str) for progress
    lines; on_point: callable(index, value of ``free``) after each point is recorded
    (a progress bar, an estimate of the time left); floquet False: a path only (a
    homotopy; no file, no special points, no stop on a loss): no multipliers (NaN,
    ``stable`` False), and a point's factorisation may be one made on the corrector's
    way, near it, for its tangent and the next chord (the arclength homotopy of the
    map's first orbits: about one factorisation per point instead of two); the other
    keywords are the fields of :class:`ContinuationSettings` (ds_max default 10 |ds|).
    Returns a Branch whose ``stop_reason`` says why it ended (also stored in the file).
    """
    if not floquet and (path is not None or locate or stop_on_loss):
        raise ValueError("continue_periodic: floquet=False is for paths only: no path, "
                         "locate=False, stop_on_loss=False")
    bounds = dict(bounds or {})
    st = ContinuationSettings(free, ds_min=ds_min,
                              ds_max=abs(ds) * 10 if ds_max is None else ds_max, tol=tol,
                              max_iter=max_iter, adapt_every=adapt_every,
                              max_period=max_period or 0.0, locate=locate,
                              linear_solver=linear_solver, stop_on_loss=stop_on_loss,
                              locate_tol=locate_tol)
    bvp = PeriodicBVP(problem, problem.param_vector(orbit.params), orbit.ntst, orbit.ncol,
                      orbit.scheme, orbit.mesh, free=free, linear_solver=linear_solver)
    Y = orbit.state[:-1]
    z = bvp.pack(Y, orbit.period if not problem.forced else None)
    t = getattr(orbit, "tangent", None)
    start_error = "" if orbit.success else f"starting orbit not converged: {orbit.message}"
    F0 = None
    if not start_error:
        try:
            F0 = bvp.factor(z)
            if t is None or t.size != z.size:
                t = bvp.initial_tangent(z, np.sign(ds), F0)
        except LINALG_ERRORS as exc:
            start_error = f"singular Jacobian at the starting orbit: {exc}"
    if t is None or t.size != z.size:
        t = np.zeros(z.size)
    ds = abs(ds)
    attrs = st.attributes(orbit, problem, bounds)
    n_time, n = orbit.state.shape
    writer = None
    if path is not None:
        writer = BranchWriter(path, attrs, n_time, n, z.size, problem.state_names,
                              problem.param_names, param_units=problem.param_units)
    branch = empty_branch(free, problem.state_names, problem.param_names, attrs,
                          n_time, n, z.size, problem.param_units)
    cont = _Continuation(problem, bvp, z, t, ds, st, bounds, writer, branch, progress)
    cont.on_point, cont.floquet = on_point, floquet
    cont.F, F0 = F0, None           # only cont holds it: its arrays are large
    cont.record(orbit, t, 0.0)
    return _finish(cont, 0 if start_error else max_steps, orbit, start_error)


def _finish(cont, max_steps, orbit, reason=""):
    """Run the continuation and record why it stopped (also when interrupted)."""
    final = "stopped by an exception"
    try:
        final = reason or cont.run(max_steps, orbit)
    except KeyboardInterrupt:
        final = "interrupted"
        raise
    except Exception as exc:
        final = f"stopped by an exception: {exc!r}"
        raise
    finally:
        cont.branch.status, cont.branch.stop_reason = "finished", final
        cont.log(f"branch stopped: {final}")
        if cont.writer is not None:
            cont.writer.finish(final)
            cont.writer.close()
    return cont.branch


def resume_periodic(problem, target, max_steps=100, index=None, progress=None,
                    bounds=None):
    """Continue the branch stored in ``target`` (path or Group) from its last point.

    The new points are appended to the same branch group. Returns the whole Branch.
    """
    fh, group = _open_group(target)
    g = find_branch_group(group if fh is None else fh, index)
    old = branch_from_group(g)
    attrs = old.settings
    st = ContinuationSettings.from_attributes(attrs)
    m = int(attrs["ncol"])
    mesh = old.tau[-1][::m]
    p = old.params[-1]
    bvp = PeriodicBVP(problem, p, int(attrs["ntst"]), m, str(attrs["scheme"]), mesh,
                      free=st.free, linear_solver=st.linear_solver)
    z = bvp.pack(old.state[-1][:-1], old.period[-1] if not problem.forced else None)
    t = old.tangent[-1]
    if "next_step_size" in g.attrs:                    # proposed with the last point
        ds = float(g.attrs["next_step_size"])
    else:                                              # a branch of an older version
        ds = float(old.step_size[-1]) or st.ds_max / 10
        if int(old.newton_iterations[-1]) <= st.fast_iterations:
            ds = min(ds * 1.5, st.ds_max)
    if bounds is None:
        bounds = {k: tuple(v) for k, v in json.loads(str(attrs.get("bounds", "{}"))).items()}
    writer = _Reopened(fh, g)
    cont = _Continuation(problem, bvp, z, t, ds, st, bounds, writer, old, progress)
    cont.F = bvp.factor(z, multipliers=True)
    res_orbit = bvp.orbit(z, _Converged(int(old.newton_iterations[-1]),
                                        float(old.residual_norm[-1])), cont.F)
    return _finish(cont, max_steps, res_orbit)


class _Converged:
    """Stand-in Newton result for a point read back from a file."""
    success, status, message = True, 0, "read from file"

    def __init__(self, iterations, residual_norm):
        self.iterations, self.residual_norm = iterations, residual_norm


class _Reopened(BranchWriter):
    """A BranchWriter on an existing branch group (resume)."""

    def __init__(self, fh, group):
        self.file, self.group = fh, group
        self.autonomous = bool(group.attrs.get("autonomous", False))
        self.index = int(group.name.rsplit("/", 1)[-1])
        group.attrs["status"] = "running"
        self.flush()

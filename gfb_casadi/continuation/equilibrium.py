"""Continuation of equilibria ``f(y, p) = 0`` with fold and Hopf detection.

Pseudo-arclength in ``z = (y (n,), p_free)`` with dense linear algebra (equilibria are
small systems), eigenvalues of df/dy at every point, Hopf points located by secant in
arclength on the real part of the critical complex pair, and
``EquilibriumBranch.hopf_orbit_guess`` for switching onto the emerging periodic branch.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import bifurcation as bif
from .branch import SpecialPoint
from .bvp import PeriodicGuess


@dataclass
class EquilibriumBranch:
    """Equilibria over the free parameter (arrays over points).

    parameter (n_point,); state (n_point, n); params (n_point, n_p); eigenvalues
    (n_point, n) complex, sorted by real part, descending; stable (n_point,);
    special_points: SpecialPoint list (kind "fold" or "hopf"); hopf: {point index:
    (omega rad/s, eigenvector (n,) complex with J v = i omega v)}.
    """
    free: str
    parameter: np.ndarray
    state: np.ndarray
    params: np.ndarray
    eigenvalues: np.ndarray
    stable: np.ndarray
    special_points: list
    param_names: list
    hopf: dict = field(default_factory=dict)
    stop_reason: str = ""

    @property
    def success(self) -> bool:
        return len(self.parameter) > 1

    @property
    def status(self) -> int:
        """0: continued (stopped by bounds or max_steps), 1: stopped early, 2: no start."""
        if not len(self.parameter):
            return 2
        return 0 if self.stop_reason in ("max_steps reached",
                                         "parameter left its bounds") else 1

    @property
    def message(self) -> str:
        return self.stop_reason

    def hopf_orbit_guess(self, k: int, amplitude: float, n_time: int = 64) -> PeriodicGuess:
        """Start of the periodic branch at the k-th Hopf point (k counts Hopf points).

        The returned PeriodicGuess makes ``solve_periodic`` take one pseudo-arclength
        step from the Hopf point (a constant orbit of period 2 pi / omega) along the
        eigenfunction Re(v exp(i omega t)), scaled so that its maximum is ``amplitude``,
        with the free parameter free: it lands on the orbit branch on whichever side the
        branch emerges.
        """
        hopfs = [sp for sp in self.special_points if sp.kind == "hopf"]
        idx = hopfs[k].index
        omega, v = self.hopf[idx]
        tau = np.linspace(0, 1, n_time, endpoint=False)
        phi = (np.outer(np.cos(2 * np.pi * tau), v.real)
               - np.outer(np.sin(2 * np.pi * tau), v.imag))
        phi /= np.max(np.abs(phi))
        base = np.repeat(self.state[idx][None], n_time, axis=0)
        params = dict(zip(self.param_names, self.params[idx]))
        return PeriodicGuess(base, tau, 2 * np.pi / omega, params, free=self.free,
                             direction=phi, ds=amplitude)


class _EqSystem:
    def __init__(self, problem, p, free):
        self.problem, self.p = problem, np.array(p, float)
        self.free = problem.param_index(free)
        self.n = problem.n

    def split(self, z):
        p = self.p.copy()
        p[self.free] = z[-1]
        return z[:-1], p

    def jac(self, z):
        """(f (n,), [df/dy | df/dp_free] (n, n+1))."""
        y, p = self.split(z)
        f, fy, fp, _ = self.problem.evaluate([0.0], y[None], p)
        return f[0], np.hstack([fy[0], fp[0][:, self.free:self.free + 1]])

    def correct(self, z_pred, row, rhs_fn, tol=1e-10, max_iter=10):
        """Newton on [f; row (z - .) - ds] from z_pred; (z, success, iterations)."""
        z = z_pred.copy()
        for it in range(1, max_iter + 1):
            f, J = self.jac(z)
            H = np.concatenate([f, [rhs_fn(z)]])
            K = np.vstack([J, row])
            try:
                dz = np.linalg.solve(K, -H)
            except np.linalg.LinAlgError:
                return z, False, it
            z = z + dz
            if not np.all(np.isfinite(z)):
                return z, False, it
            if np.max(np.abs(dz)) <= tol * (1 + np.max(np.abs(z))):
                return z, True, it
        return z, False, max_iter

    def tangent(self, z, t_prev):
        _, J = self.jac(z)
        K = np.vstack([J, t_prev])
        t = np.linalg.solve(K, np.eye(self.n + 1)[-1])
        return t / np.linalg.norm(t)

    def eig(self, z):
        _, J = self.jac(z)
        lam, vec = np.linalg.eig(J[:, :-1])
        order = np.argsort(-lam.real, kind="stable")
        return lam[order], vec[:, order]


def continue_equilibrium(problem, y0, params, free, ds=0.01, max_steps=100, bounds=None,
                         ds_min=1e-8, ds_max=None, tol=1e-10, progress=None,
                         locate=True, path=None) -> EquilibriumBranch:
    """Continue the equilibrium near ``y0`` (n,) in parameter ``free``.

    params: {name: value}; ds: first step, its sign the direction of ``free``;
    bounds: {name: (lo, hi)}. Folds and Hopf points are detected and located.
    path: HDF5 file path or h5py Group to write the branch to when it ends (also when
    stopped by an exception), as ``equilibria/<k>`` (:mod:`.equilibrium_store`).
    """
    held = []                           # the branch so far, also if an exception stops it
    try:
        return _continue(problem, y0, params, free, ds, max_steps, bounds, ds_min, ds_max,
                         tol, progress, locate, held)
    except BaseException as exc:
        if held and not held[0].stop_reason:
            held[0].stop_reason = f"stopped by an exception: {exc!r}"
        raise
    finally:
        if path is not None and held:
            from .equilibrium_store import write_equilibrium
            write_equilibrium(path, held[0], problem.param_units, problem.state_names)


def _continue(problem, y0, params, free, ds, max_steps, bounds, ds_min, ds_max, tol,
              progress, locate, held) -> EquilibriumBranch:
    if problem.forced:
        raise ValueError("equilibria need an autonomous problem")
    sysm = _EqSystem(problem, problem.param_vector(params), free)
    fi = sysm.free
    bounds = dict(bounds or {})
    ds_max = abs(ds) * 10 if ds_max is None else ds_max
    e_p = np.zeros(problem.n + 1)
    e_p[-1] = 1.0
    z0 = np.concatenate([np.asarray(y0, float), [sysm.p[fi]]])
    z, ok, _ = sysm.correct(z0, e_p, lambda z: z[-1] - z0[-1], tol)
    br = EquilibriumBranch(free, np.zeros(0), np.zeros((0, problem.n)),
                           np.zeros((0, problem.n_p)), np.zeros((0, problem.n), complex),
                           np.zeros(0, bool), [], list(problem.param_names))
    held.append(br)
    if not ok:
        br.stop_reason = "initial equilibrium did not converge"
        return br
    t = sysm.tangent(z, e_p)
    t *= np.sign(ds) * np.sign(t[-1] if t[-1] != 0 else 1.0)
    ds = abs(ds)

    def add(z, kind=None, omega=np.nan):
        y, p = sysm.split(z)
        lam, vec = sysm.eig(z)
        br.parameter = np.append(br.parameter, p[fi])
        br.state = np.vstack([br.state, y])
        br.params = np.vstack([br.params, p])
        br.eigenvalues = np.vstack([br.eigenvalues, lam])
        br.stable = np.append(br.stable, not bool(np.any(bif.unstable_eigenvalues(lam))))
        k = len(br.parameter) - 1
        if kind is not None:
            br.special_points.append(SpecialPoint(kind, k, float(p[fi]), np.nan, lam))
            if kind == "hopf":
                upper = np.flatnonzero(lam.imag > 0)
                c = upper[np.argmin(np.abs(lam[upper] - 1j * omega))] if np.isfinite(
                    omega) else upper[np.argmin(np.abs(lam[upper].real))]
                v = vec[:, c]
                br.hopf[k] = (float(lam[c].imag), v / np.linalg.norm(v))
            if progress:
                progress(f"  {kind} at {free} = {p[fi]:.10g}")
        return lam

    lam_a = add(z)
    reason = "max_steps reached"
    for _ in range(max_steps):
        zc, ok, it = sysm.correct(z + ds * t, t, lambda x, z=z, t=t, ds=ds:
                                  t @ (x - z) - ds, tol)
        if not ok:
            ds /= 2
            if ds < ds_min:
                reason = "step size below ds_min"
                break
            continue
        t_new = sysm.tangent(zc, t)
        lam_b, _ = sysm.eig(zc)
        missed, omega = [], np.nan
        if locate:
            found = []
            if t[-1] * t_new[-1] < 0:
                found.append(("fold", lambda zz, tt, lam: tt[-1]))
            if bif.hopf_signature(lam_a) != bif.hopf_signature(lam_b):
                omega = bif.hopf_crossing(lam_a, lam_b)
                found.append(("hopf", lambda zz, tt, lam, w=omega: bif.hopf_test_value(lam, w)))
            for kind, val in found:
                def value_at(s, z=z, t=t, val=val):
                    zs, good, _ = sysm.correct(z + s * t, t, lambda x: t @ (x - z) - s, tol)
                    if not good:
                        return np.nan, None
                    ts = sysm.tangent(zs, t)
                    return val(zs, ts, sysm.eig(zs)[0]), zs
                best = bif.secant_locate(value_at, ds, val(z, t, lam_a),
                                         val(zc, t_new, lam_b), tol=1e-10)
                if best is not None:
                    add(best[1], kind, omega)
                else:                   # detected, not located: recorded at the point
                    missed.append(kind)
        lam_a = add(zc, missed[0] if missed else None, omega)
        for kind in missed[1:]:
            br.special_points.append(SpecialPoint(kind, len(br.parameter) - 1,
                                                  float(zc[-1]), np.nan, lam_a))
        if progress:
            progress(f"equilibrium {len(br.parameter) - 1}: {free} = {zc[-1]:.8g}, "
                     f"newton {it}")
        z, t = zc, t_new
        if it <= 3:
            ds = min(ds * 1.5, ds_max)
        y, p = sysm.split(z)
        if any(not lo <= p[problem.param_index(k)] <= hi for k, (lo, hi) in bounds.items()):
            reason = "parameter left its bounds"
            break
    br.stop_reason = reason
    return br

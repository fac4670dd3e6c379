"""Pseudo-arclength continuation of invariant tori in one parameter, and their HDF5 file.

As ``continue_periodic`` (thesis 2.5.11-2.5.14): unknowns z = (x (n_real n,), p_free),
the harmonic-balance residual bordered by ``<z - z_a, t_a> = ds``; tangent predictor,
Newton corrector with the analytic Jacobian [[dR/dx, dR/dp], [t_a^T]]; the step grows by
1.5 after at most 4 iterations, halves on failure, and the run stops below ``ds_min``.
Stability (``torus.torus_stability``) at every point; a sign change of the leading
exponent is located by secant in arclength (``bifurcation.secant_locate``) and recorded
as a special point ("stability-loss" or "stability-gain"); a sign change of dp/ds is a
"fold" (recorded at the point after it). Every point is appended to HDF5 as computed.

HDF5 layout (``<analysis>/branches/<k>/``, default analysis group ``/torus``), per point:
``parameter`` (n_point,), ``params`` (n_point, n_p), ``frequencies`` (n_point, 2) rad/s,
``leading_exponent`` 1/s, ``exponents`` (n_point, n) 1/s, ``max_multiplier_modulus``,
``stable``, ``amplitude_max``/``amplitude_min`` (n_point, n), ``coefficients``
(n_point, 2 h1 + 1, 2 h2 + 1, n) complex, ``newton_iterations``, ``residual_norm``,
``step_size``, ``arclength``, ``tangent`` (n_point, n_unknown); ``special_points``
(index, kind, parameter, leading_exponent); attributes: free, harmonics, grid,
frequency_spec, status, stop_reason.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field

import h5py
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from .. import nexus
from .bifurcation import secant_locate
from .newton import LINALG_ERRORS
from .torus import Harmonics, TorusSolution, TorusSystem, _solution

_FIELDS = [  # name, units, description, axes after "point"
    ("parameter", "1", "free continuation parameter", ()),
    ("params", "1", "all parameters of the problem at the point", ("param",)),
    ("frequencies", "rad/s", "forcing frequencies (w1, w2)", ("frequency",)),
    ("leading_exponent", "1/s", "largest Lyapunov exponent of the torus (> 0: unstable)", ()),
    ("exponents", "1/s", "Lyapunov exponents of the torus, descending", ("state",)),
    ("max_multiplier_modulus", "1", "largest |multiplier| of the stroboscopic map", ()),
    ("stable", "1", "leading exponent < 0", ()),
    ("amplitude_max", "1", "maximum over the torus of each state", ("state",)),
    ("amplitude_min", "1", "minimum over the torus of each state", ("state",)),
    ("coefficients", "1", "Fourier coefficients c[k1 + h1, k2 + h2, state]",
     ("k1", "k2", "state")),
    ("newton_iterations", "1", "Newton iterations of the corrector", ()),
    ("residual_norm", "1", "max-norm of the last harmonic-balance residual", ()),
    ("step_size", "1", "pseudo-arclength step that reached the point", ()),
    ("arclength", "1", "cumulative pseudo-arclength", ()),
    ("tangent", "1", "unit tangent of the branch in the real unknowns", ("unknown",)),
]


@dataclass
class TorusBranch:
    """A continued torus branch (arrays over points, as in the HDF5 layout)."""
    free: str
    points: dict
    special_points: list = field(default_factory=list)
    stop_reason: str = ""
    status: str = "running"
    settings: dict = field(default_factory=dict)

    def __getattr__(self, name):
        points = self.__dict__.get("points", {})
        if name in points:
            return np.asarray(points[name])
        raise AttributeError(name)

    def __len__(self):
        return len(self.points["parameter"])


@dataclass
class TorusSpecialPoint:
    kind: str                 # "stability-loss", "stability-gain", "fold"
    index: int
    parameter: float
    leading_exponent: float


class _Writer:
    """Append torus points to ``<analysis>/branches/<k>`` and flush after each."""

    def __init__(self, target, attrs, sizes, names):
        if isinstance(target, (h5py.Group, h5py.File)):
            self.file, analysis = None, target
        else:
            self.file = h5py.File(os.fspath(target), "a")
            analysis = self.file.require_group("torus")
        branches = analysis.require_group("branches")
        index = 1 + max((int(k) for k in branches if k.isdigit()), default=-1)
        g = self.group = branches.create_group(str(index))
        dtypes = {"coefficients": complex, "stable": bool, "newton_iterations": np.int64}
        for name, units, desc, axes in _FIELDS:
            shape = tuple(sizes[a] for a in axes)
            ds = g.create_dataset(name, shape=(0,) + shape, maxshape=(None,) + shape,
                                  dtype=dtypes.get(name, float), chunks=(1,) + shape)
            ds.attrs["units"], ds.attrs["description"] = units, desc
            nexus.label_dims(ds, ("parameter",) + axes)
        for key, values in names.items():
            g.create_dataset(key, data=np.array(values, dtype=h5py.string_dtype()))
        sp_dtype = np.dtype([("index", np.int64), ("kind", h5py.string_dtype()),
                             ("parameter", float), ("leading_exponent", float)])
        g.create_dataset("special_points", shape=(0,), maxshape=(None,), dtype=sp_dtype,
                         chunks=(16,))
        for key, value in attrs.items():
            g.attrs[key] = value
        g.attrs["status"], g.attrs["stop_reason"] = "running", ""
        self.file_flush()

    def append(self, point):
        for name, *_ in _FIELDS:
            ds = self.group[name]
            ds.resize(ds.shape[0] + 1, axis=0)
            ds[-1] = point[name]
        self.file_flush()

    def special(self, s: TorusSpecialPoint):
        ds = self.group["special_points"]
        ds.resize(ds.shape[0] + 1, axis=0)
        ds[-1] = (s.index, s.kind, s.parameter, s.leading_exponent)
        self.file_flush()

    def finish(self, reason):
        self.group.attrs["status"], self.group.attrs["stop_reason"] = "finished", reason
        self.file_flush()
        if self.file is not None:
            self.file.close()

    def file_flush(self):
        self.group.file.flush()


def read_torus_branch(target, index=None) -> TorusBranch:
    """Read a torus branch from a file path or group (last branch unless ``index``)."""
    def read(g):
        if "branches" in g:
            keys = sorted(g["branches"], key=int)
            g = g["branches"][keys[-1] if index is None else str(index)]
        elif "torus" in g:
            return read(g["torus"])
        pts = {name: g[name][()] for name, *_ in _FIELDS}
        special = [TorusSpecialPoint(r["kind"].decode() if isinstance(r["kind"], bytes)
                                     else str(r["kind"]), int(r["index"]),
                                     float(r["parameter"]), float(r["leading_exponent"]))
                   for r in g["special_points"][()]]
        attrs = {k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in g.attrs.items()}
        return TorusBranch(str(attrs["free"]), pts, special, str(attrs["stop_reason"]),
                           str(attrs["status"]), attrs)
    if isinstance(target, (h5py.Group, h5py.File)):
        return read(target)
    with h5py.File(os.fspath(target), "r") as fh:
        return read(fh)


class _TorusContinuation:
    """One running continuation: system, free index, current point, tangent, output."""

    def __init__(self, system: TorusSystem, p, free, tol, max_iter, section_points):
        self.system, self.p, self.free = system, np.array(p, float), free
        self.tol, self.max_iter, self.section_points = tol, max_iter, section_points
        self.shape = (system.basis.n_real, system.problem.n)

    def split(self, z):
        p = self.p.copy()
        p[self.free] = z[-1]
        return z[:-1].reshape(self.shape), p

    def linear(self, z):
        """(sparse [dR/dx, dR/dp] (N, N + 1), R (N,))."""
        x, p = self.split(z)
        A, R, dR = self.system.jacobian(x, p, free=self.free)
        return sp.hstack([A, dR[:, None]]).tocsc(), R.ravel()

    def tangent(self, z, t_ref):
        """Unit tangent at z, oriented along t_ref."""
        AB, _ = self.linear(z)
        M = sp.vstack([AB, sp.csr_matrix(t_ref[None])]).tocsc()
        rhs = np.zeros(z.size)
        rhs[-1] = 1.0
        t = splu(M).solve(rhs)
        t /= np.linalg.norm(t)
        return t if t @ t_ref >= 0 else -t

    def correct(self, z_a, t_a, ds):
        """Newton on the bordered system from z_a + ds t_a: (z, iterations) or None."""
        z = z_a + ds * t_a
        for it in range(1, self.max_iter + 1):
            AB, R = self.linear(z)
            M = sp.vstack([AB, sp.csr_matrix(t_a[None])]).tocsc()
            rhs = np.concatenate([R, [t_a @ (z - z_a) - ds]])
            try:
                dz = splu(M).solve(rhs)
            except LINALG_ERRORS:
                return None
            if not np.all(np.isfinite(dz)):
                return None
            z = z - dz
            if np.max(np.abs(dz)) <= self.tol * (1.0 + np.max(np.abs(z))):
                x, p = self.split(z)
                R, scale = self.system.residual(x, p, terms=True)
                if np.max(np.abs(R)) <= 1e-8 * max(scale, 1e-300):
                    return z, it
        return None

    def torus(self, z, iterations, stability=True) -> TorusSolution | None:
        """The TorusSolution at converged z, or None if its stability failed."""
        x, p = self.split(z)
        try:
            return _solution(self.system, x, p, iterations, "", stability,
                             self.section_points)
        except (RuntimeError,) + tuple(LINALG_ERRORS):
            return None


def _point(torus: TorusSolution, free, t, ds, s) -> dict:
    st = torus.stability
    amax, amin = torus.amplitude()
    return {"parameter": torus.params[free], "params": np.array(list(torus.params.values())),
            "frequencies": np.array(torus.frequencies), "leading_exponent": st.leading_exponent,
            "exponents": st.exponents, "max_multiplier_modulus": st.max_multiplier_modulus,
            "stable": st.stable, "amplitude_max": amax, "amplitude_min": amin,
            "coefficients": torus.coefficients, "newton_iterations": torus.newton_iterations,
            "residual_norm": torus.residual_norm, "step_size": ds, "arclength": s,
            "tangent": t}


def continue_torus(problem, torus: TorusSolution, free, ds=0.01, max_steps=50,
                   bounds=None, path=None, ds_min=1e-6, ds_max=None, tol=1e-10,
                   max_iter=8, locate=True, section_points=None, progress=None,
                   on_point=None):
    """Continue the invariant ``torus`` of ``problem`` in parameter ``free``.

    ds: first step (its sign sets the direction of the free parameter); max_steps: the
    most points after the first; bounds: {name: (lo, hi)}; path: HDF5 file path or
    h5py Group (the analysis group) to append every point to; ds_max default 10 |ds|;
    locate: locate sign changes of the leading exponent and of dp/ds by secant; progress:
    callable(str); on_point: callable(index, torus, point) after each point is recorded
    (point: the dict of the HDF5 fields; index from 0, the starting torus). The torus's harmonics, grid and frequency spec are kept (a frequency
    given as a parameter name follows that parameter). Returns a TorusBranch whose
    ``stop_reason`` says why it ended.
    """
    if not torus.success:
        raise ValueError(f"starting torus not converged: {torus.message}")
    j = problem.param_index(free)
    free_name = problem.param_names[j]
    bounds = dict(bounds or {})
    ds_max = abs(ds) * 10 if ds_max is None else ds_max
    system = TorusSystem(problem, Harmonics(torus.harmonics, torus.grid),
                         torus.frequency_spec)
    p0 = problem.param_vector(torus.params)
    cont = _TorusContinuation(system, p0, j, tol, max_iter, section_points)
    z = np.concatenate([torus.x.ravel(), [p0[j]]])
    AB, _ = cont.linear(z)
    v = splu(AB[:, :-1].tocsc()).solve(-AB[:, -1].toarray().ravel())
    t = np.concatenate([v, [1.0]]) * np.sign(ds)
    t /= np.linalg.norm(t)
    if torus.stability is None:
        torus = cont.torus(z, torus.newton_iterations)
    n = problem.n
    attrs = {"free": free_name, "harmonics": list(torus.harmonics), "grid": list(torus.grid),
             "frequency_spec": json.dumps([list(f) if isinstance(f, tuple) else float(f)
                                           for f in torus.frequency_spec]),
             "bounds": json.dumps(bounds), "tol": tol}
    h1, h2 = torus.harmonics
    sizes = {"param": problem.n_p, "frequency": 2, "state": n, "k1": 2 * h1 + 1,
             "k2": 2 * h2 + 1, "unknown": z.size}
    writer = None if path is None else _Writer(
        path, attrs, sizes, {"state_names": problem.state_names,
                             "param_names": problem.param_names})
    branch = TorusBranch(free_name, {name: [] for name, *_ in _FIELDS}, settings=attrs)
    state = {"s": 0.0}

    def log(msg):
        if progress is not None:
            progress(msg)

    def record(tor, tt, step, advance=True):
        """Append a point reached by ``step`` from the last main point."""
        pt = _point(tor, free_name, tt, step, state["s"] + abs(step))
        if advance:
            state["s"] += abs(step)
        for key, value in pt.items():
            branch.points[key].append(value)
        if writer is not None:
            writer.append(pt)
        index = len(branch.points["parameter"]) - 1
        if on_point is not None:
            on_point(index, tor, pt)
        return index

    def special(kind, index, tor):
        spt = TorusSpecialPoint(kind, index, float(tor.params[free_name]),
                                float(tor.stability.leading_exponent))
        branch.special_points.append(spt)
        if writer is not None:
            writer.special(spt)
        log(f"  {kind} at {free_name} = {spt.parameter:.10g}")

    def in_bounds(p):
        return all(lo <= p[problem.param_index(k)] <= hi for k, (lo, hi) in bounds.items())

    record(torus, t, 0.0)
    step, reason, done = abs(ds), "stopped by an exception", 0
    try:
        while True:
            if done >= max_steps:
                reason = "max_steps reached"
                break
            out = cont.correct(z, t, step)
            tor = cont.torus(*out) if out is not None else None
            if tor is None or tor.stability is None:
                step /= 2
                log(f"  step failed; halving to {step:.3g}")
                if step < ds_min:
                    reason = f"step size below ds_min ({ds_min:g})"
                    break
                continue
            done += 1
            z_new, its = out
            t_new = cont.tangent(z_new, t)
            missed = _locate_all(cont, (z, t, torus), step, (tor, t_new), record,
                                 special, locate)
            idx = record(tor, t_new, step)
            for kind in missed:                 # detected, not located: kept at the point
                special(kind, idx, tor)
            log(f"point {idx}: {free_name} = {z_new[-1]:.8g}, ds = {step:.3g}, "
                f"newton {its}, exponent {tor.stability.leading_exponent:.4g}")
            z, t, torus = z_new, t_new, tor
            if its <= 4:
                step = min(step * 1.5, ds_max)
            if not in_bounds(cont.split(z)[1]):
                reason = "parameter left its bounds"
                break
    finally:
        branch.status, branch.stop_reason = "finished", reason
        if writer is not None:
            writer.finish(reason)
    log(f"branch stopped: {reason}")
    return branch


# test functions: zero at the special point; (torus, tangent) -> float, and whether
# they need the torus's stability
_TESTS = {"stability": (lambda tor, t: tor.stability.leading_exponent, True),
          "fold": (lambda tor, t: t[-1], False)}


def _locate_all(cont, a, step, b, record, special, locate=True):
    """Locate the sign changes of the test functions between point a = (z, t, torus)
    and b = (torus, t) reached by ``step``; record them in arclength order. Returns the
    kinds detected but not located (or all detected, without ``locate``)."""
    z_a, t_a, tor_a = a
    found, missed = [], []
    for name, (test, needs_stability) in _TESTS.items():
        phi_a, phi_b = test(tor_a, t_a), test(*b)
        if phi_a * phi_b >= 0:
            continue
        kind = "fold" if name == "fold" else (
            "stability-loss" if phi_b > 0 else "stability-gain")
        if not locate:
            missed.append(kind)
            continue

        def value_at(s, test=test, needs=needs_stability):
            out = cont.correct(z_a, t_a, s)
            tor = cont.torus(*out, stability=needs) if out is not None else None
            if tor is None or (needs and tor.stability is None):
                return np.nan, None
            tt = cont.tangent(out[0], t_a)
            return test(tor, tt), (out, tor, tt)

        best = secant_locate(value_at, step, phi_a, phi_b, tol=1e-12)
        if best is None:
            missed.append(kind)
            continue
        s, (out, tor, tt) = best
        if tor.stability is None:
            tor = cont.torus(*out)
        if tor is None or tor.stability is None:
            missed.append(kind)
        else:
            found.append((s, kind, (tor, tt)))
    for s, kind, (tor, tt) in sorted(found, key=lambda f: f[0]):
        special(kind, record(tor, tt, s, advance=False), tor)
    return missed

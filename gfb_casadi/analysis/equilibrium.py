"""Static equilibrium of the nonlinear rotor-bearing system, its linearisation, and the
foil bearings' dynamic coefficients from the transient model (thesis 2.1, 3.1, Fig 4.1.4c).

* :func:`solve_equilibrium` -- ``f(y; Omega) = 0`` of :class:`RotorBearingSystem` by Newton
  with the generated sparse Jacobian (``splu``), backtracking and a pseudo-transient
  fallback, from a guess built from the rigid-support reactions
  (:func:`initial_guess`: each foil bearing alone at its reaction, the rotor bent to meet
  the journals).
* :func:`linearise` -- eigenvalues of ``df/dy`` at the equilibrium (1/s), the share of
  each eigenvector in the rotor coordinates, and the rotor modes (damped natural
  frequency, log decrement, damping ratio).
* :func:`foil_coefficients` -- ``K + i nu C = -F0/c (C_b (i nu I - A_b)^-1 B_b + D_b)`` of a
  foil bearing's internal states about the equilibrium, at any whirl frequency ``nu``.

The runner of ``type: equilibrium`` is :func:`run_equilibrium` (its keys:
:class:`gfb_casadi.case.schema.analyses.EquilibriumSpec`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from gfb_casadi.models.bearings.foil.transient import TransientGFB
from gfb_casadi.models.system import FoilBearing, RotorBearingSystem


# --------------------------------------------------------------------------- equilibrium

@dataclass
class Equilibrium:
    """Equilibrium at ``speed`` (rad/s). state (n_state,) dimensionless (system layout);
    journals (n_bearing, 2) m; forces (n_bearing, 2) N on the shaft; residual_norm
    (inf-norm of f); iterations; message; params: the parameter vector it solved for
    (None: ``system.params(speed, 0, 0, 1)``)."""
    success: bool
    speed: float
    state: np.ndarray
    journals: np.ndarray
    forces: np.ndarray
    residual_norm: float
    iterations: int
    message: str = ""
    params: np.ndarray | None = None


def _held_deflection(system: RotorBearingSystem, load, journals):
    """Rotor deflection q (n,) m under ``load`` (n,) N with the bearing nodes held at
    ``journals`` (n_bearing, 2) m, and the holding forces (n_bearing, 2) N on the shaft.

    Solves the saddle system [[K, s TB^T], [s TB, 0]] [q; lam] = [F; s journals], the
    constraint rows scaled by s = max|K| so that they are not lost to round-off beside
    K (~1e9 N/m against rows of ones)."""
    n, K = system.n, system.rotor.K
    TB = np.vstack([system.bearing_rows(b) for b in system.bearings])
    s = float(np.max(np.abs(K)))
    A = np.block([[K, s * TB.T], [s * TB, np.zeros((len(TB), len(TB)))]])
    rhs = np.concatenate([load, s * np.ravel(journals)])
    try:
        sol = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:          # e.g. a single bearing: rigid tilt left free
        sol = np.linalg.lstsq(A, rhs, rcond=None)[0]
    return sol[:n], -s * sol[n:].reshape(-1, 2)


def support_reactions(system: RotorBearingSystem, load=None) -> np.ndarray:
    """(n_bearing, 2) N: forces the bearings exert on the shaft when every bearing node is
    held rigidly in x and y under the static load (Lagrange multipliers)."""
    F = system.static_load if load is None else load
    return _held_deflection(system, F, np.zeros((len(system.bearings), 2)))[1]


def initial_guess(system: RotorBearingSystem, speed: float) -> np.ndarray:
    """State with zero velocities: each foil bearing alone at its rigid-support reaction
    (steady film, foil), linear bearings deflected by it, rotor bent to meet the journals."""
    y = system.rest_state()
    R = support_reactions(system)
    journals = np.zeros((len(system.bearings), 2))
    for i, (b, off) in enumerate(zip(system.bearings, system.offsets)):
        if isinstance(b, FoilBearing):
            m = b.model
            xy, s, _ = m.equilibrium_at_load(R[i] / m.force_scale, speed / m.time_scale)
            y[off:off + m.n_state] = s
            journals[i] = xy * m.clearance
        else:
            journals[i] = -np.linalg.solve(b.table.at(speed)[0], R[i])
    n = system.n
    y[:n] = _held_deflection(system, system.static_load, journals)[0] / system.length_scale
    return y


def solve_equilibrium(system: RotorBearingSystem, speed: float, y0=None, tol=1e-10,
                      max_iter=60, params=None) -> Equilibrium:
    """Newton on ``f(y) = 0`` at constant ``speed`` (rad/s), no unbalance, at t = 0.
    params: the system's parameter vector instead of ``system.params(speed, 0, 0, 1)``
    (e.g. a ring held at its mean deformation: ``excitation_frequency`` 0, amplitude
    dh/c, see ``models/system.py``).

    Converged when ``max|f| < tol * max(1, max|J| max|y|)``: relative to the size of the
    terms that cancel in f, so that stiff rotors (terms ~1e6 in the dimensionless
    state) are not held to a tolerance below their round-off."""
    p = system.params(speed, 0.0, 0.0, 1.0) if params is None else np.asarray(params, float)
    y = initial_guess(system, speed) if y0 is None else np.array(y0, float)
    I = sp.identity(system.n_state, format="csc")
    f = system.rhs(0.0, y, p)
    J = system.jacobian(0.0, y, p)
    tol = tol * max(1.0, float(abs(J).max()) * max(1.0, float(np.max(np.abs(y)))))
    dt, it = 1e-2, 0
    for it in range(1, max_iter + 1):
        nf = np.max(np.abs(f))
        if nf < tol:
            break
        if it > 1:
            J = system.jacobian(0.0, y, p)
        moved = False
        try:
            dy = spla.splu(sp.csc_matrix(J), permc_spec="MMD_AT_PLUS_A").solve(-f)
            for a in (1.0, 0.5, 0.25, 0.125, 0.0625):
                fn = system.rhs(0.0, y + a * dy, p)
                if np.all(np.isfinite(fn)) and np.max(np.abs(fn)) < (1 - 1e-4 * a) * nf:
                    y, f, moved = y + a * dy, fn, True
                    break
        except RuntimeError:
            pass
        if not moved:                                        # pseudo-transient step
            dy = spla.splu(sp.csc_matrix(I / dt - J)).solve(f)
            fn = system.rhs(0.0, y + dy, p)
            if np.all(np.isfinite(fn)):
                y, f, dt = y + dy, fn, 2 * dt
            else:
                dt *= 0.25
    nf = float(np.max(np.abs(f)))
    ok = nf < tol
    forces = system.bearing_forces(0.0, y, p).reshape(-1, 2)
    return Equilibrium(ok, float(speed), y, system.journals(y), forces, nf, it,
                       "converged" if ok else f"not converged, |f| = {nf:.3g}",
                       None if params is None else p)


# --------------------------------------------------------------------------- linearisation

@dataclass
class Linearisation:
    """Eigen-analysis of ``df/dy`` at an equilibrium.

    eigenvalues (n_state,) complex 1/s, all; rotor_fraction (n_state,) share of each
    (unit) eigenvector in the rotor coordinates (displacements and velocities);
    modes: the rotor modes (Im > 0, rotor_fraction >= threshold), sorted by damped
    frequency -- mode_eigenvalues, damped_frequency (rad/s), log_decrement,
    damping_ratio, mode_rotor_fraction, each (n_mode,)."""
    eigenvalues: np.ndarray
    rotor_fraction: np.ndarray
    mode_eigenvalues: np.ndarray
    damped_frequency: np.ndarray
    log_decrement: np.ndarray
    damping_ratio: np.ndarray
    mode_rotor_fraction: np.ndarray


def linearise(system: RotorBearingSystem, eq: Equilibrium, threshold=0.4,
              n_modes: int | None = None) -> Linearisation:
    p = system.params(eq.speed, 0.0, 0.0, 1.0) if eq.params is None else eq.params
    A = system.jacobian(0.0, eq.state, p, sparse=False)
    lam, vec = scipy.linalg.eig(A)
    lam = lam * system.time_scale
    v = np.abs(vec) ** 2
    frac = v[:2 * system.n].sum(axis=0) / v.sum(axis=0)
    sel = (lam.imag > 1e-9 * np.abs(lam)) & (frac >= threshold)
    order = np.argsort(lam.imag[sel])
    lm, fr = lam[sel][order], frac[sel][order]
    if n_modes is not None:
        lm, fr = lm[:n_modes], fr[:n_modes]
    return Linearisation(lam, frac, lm, lm.imag, -2 * np.pi * lm.real / lm.imag,
                         -lm.real / np.abs(lm), fr)


def foil_coefficients(system: RotorBearingSystem, eq: Equilibrium, index: int,
                      whirl_frequencies):
    """Dynamic coefficients of foil bearing ``system.bearings[index]`` about ``eq`` from its
    transient model: ``(K (n_w, 2, 2) N/m, C (n_w, 2, 2) N s/m)`` at the whirl frequencies
    (rad/s), rotor x/y axes, force on the shaft ``-K [x, y] - C [x', y']``."""
    b = system.bearings[index]
    m: TransientGFB = b.model
    off = system.offsets[index]
    s0 = eq.state[off:off + m.n_state]
    journal = np.concatenate([eq.journals[index] / m.clearance, [0.0, 0.0]])
    ob = eq.speed / m.time_scale
    nu_d = system.foil_damping_frequency or max(abs(eq.speed), system.min_foil_frequency)
    cf = m.foil_damping(nu_d / m.time_scale) if not m.rigid_foil else 1.0
    A, B, C, D = m.linearisation(s0, journal, ob, cf)
    s = m.force_scale / m.clearance
    Ks, Cs = [], []
    for nu in np.atleast_1d(np.asarray(whirl_frequencies, float)):
        iw = 1j * nu / m.time_scale
        Z = C @ np.linalg.solve(iw * np.eye(A.shape[0]) - A, B) + D if A.size else D.astype(complex)
        H = Z[:, :2] + iw * Z[:, 2:]
        Ks.append(-H.real * s)
        Cs.append(-H.imag * s / nu)
    return np.array(Ks), np.array(Cs)


def threshold_speed(speeds, max_real, refine=None) -> float:
    """First speed (rad/s) where the largest real part crosses zero upwards (linear
    interpolation between the bracketing speeds; with ``refine``, a callable speed ->
    largest real part, Brent's method on it inside the bracket); NaN if none."""
    for k in range(1, len(speeds)):
        a, b = max_real[k - 1], max_real[k]
        if np.isfinite(a) and np.isfinite(b) and a < 0 <= b:
            if refine is not None:
                from scipy.optimize import brentq
                return float(brentq(refine, speeds[k - 1], speeds[k], xtol=1e-3))
            return float(speeds[k - 1] + (speeds[k] - speeds[k - 1]) * (-a) / (b - a))
    return float("nan")


def _linear_modes(ctx, group, speeds, n_modes):
    """Modal analysis of the full and the reduced rotor on the bearings' linear coefficients."""
    from gfb_casadi.analysis import modal
    from gfb_casadi.io.results import write_dataset
    try:
        bearings = ctx.bearing_coefficients(speeds)
    except Exception as err:                     # the linear layer may fail or be missing
        ctx.log(f"linear comparison skipped ({type(err).__name__}: {err})")
        return
    for label, model in (("full", ctx.rotor()), ("reduced", ctx.reduced_rotor() or ctx.rotor())):
        wd, dec = np.full((len(speeds), n_modes), np.nan), np.full((len(speeds), n_modes), np.nan)
        for k, w in enumerate(speeds):
            try:
                r = modal.eigen(model, bearings, w, n_modes)
            except Exception as err:
                ctx.log(f"linear {label} modes at {w:g} rad/s failed ({type(err).__name__}: {err})")
                continue
            m = len(r.damped_frequency)
            wd[k, :m], dec[k, :m] = r.damped_frequency, r.log_decrement
        write_dataset(group, f"linear_{label}_damped_frequency", wd, "rad/s", f"damped natural "
                      f"frequency, {label} rotor on the linear coefficients", dims=["speed", "mode"])
        write_dataset(group, f"linear_{label}_log_decrement", dec, "1", f"log decrement, {label} "
                      "rotor on the linear coefficients", dims=["speed", "mode"])


def run_equilibrium(ctx, spec, group) -> bool:
    """Runner of ``type: equilibrium`` (keys in the module docstring)."""
    from gfb_casadi.io.results import write_dataset
    speeds = np.asarray(spec.speeds, float)
    n_modes = spec.modes
    whirl = spec.whirl_frequencies
    system = ctx.system(spec)
    ctx.log(f"{spec.name}: {system.n_state} states ({system.n} rotor coordinates, "
            f"{len(system.bearings)} bearings)")
    nb, ns = len(system.bearings), len(speeds)
    ok_all = np.zeros(ns, bool)
    journals = np.full((ns, nb, 2), np.nan)
    forces = np.full((ns, nb, 2), np.nan)
    lam = np.full((ns, n_modes), np.nan + 0j)
    wd, dec, zeta, share = (np.full((ns, n_modes), np.nan) for _ in range(4))
    foils = [i for i, b in enumerate(system.bearings) if isinstance(b, FoilBearing)]
    nw = 1 if whirl is None else len(whirl)
    K = np.full((ns, len(foils), nw, 2, 2), np.nan)
    C = np.full_like(K, np.nan)
    states = np.full((ns, system.n_state), np.nan)
    max_re = np.full(ns, np.nan)
    y0 = None
    for k, w in enumerate(speeds):
        eq = solve_equilibrium(system, w, y0)
        ctx.progress(spec.name, k + 1, ns, f"{w:.4g} rad/s, {eq.message}")
        ok_all[k] = eq.success
        if not eq.success:
            continue
        y0 = eq.state
        states[k], journals[k], forces[k] = eq.state * system.state_scale, eq.journals, eq.forces
        lin = linearise(system, eq, threshold=spec.rotor_fraction, n_modes=n_modes)
        max_re[k] = lin.eigenvalues.real.max()
        m = len(lin.mode_eigenvalues)
        lam[k, :m], wd[k, :m], dec[k, :m], zeta[k, :m], share[k, :m] = (
            lin.mode_eigenvalues, lin.damped_frequency, lin.log_decrement, lin.damping_ratio,
            lin.mode_rotor_fraction)
        for j, i in enumerate(foils):
            K[k, j], C[k, j] = foil_coefficients(system, eq, i, [w] if whirl is None else whirl)
    write_dataset(group, "speed", speeds, "rad/s", "rotor speed", dims=["speed"])
    write_dataset(group, "converged", ok_all, "1", "Newton converged", dims=["speed"])
    write_dataset(group, "journal_position", journals, "m",
                  "journal centre (x horizontal, y up) at each bearing", dims=["speed", "bearing", "axis"],
                  bearings=[b.name for b in system.bearings])
    write_dataset(group, "bearing_force", forces, "N", "force of each bearing on the shaft",
                  dims=["speed", "bearing", "axis"])
    write_dataset(group, "state", states, "SI", "equilibrium state (rotor m, rad; bearing "
                  "states dimensionless)", dims=["speed", "state"])
    write_dataset(group, "state_names", np.array(system.state_names, dtype=object), "1",
                  "names of the state vector entries", dims=["state"])
    write_dataset(group, "eigenvalues", lam, "1/s", "rotor-mode eigenvalues of the linearisation",
                  dims=["speed", "mode"])
    write_dataset(group, "damped_frequency", wd, "rad/s", "damped natural frequency", dims=["speed", "mode"])
    write_dataset(group, "log_decrement", dec, "1", "logarithmic decrement", dims=["speed", "mode"])
    write_dataset(group, "damping_ratio", zeta, "1", "damping ratio -Re/|lambda|", dims=["speed", "mode"])
    write_dataset(group, "max_real_part", max_re, "1/s", "largest real part of all eigenvalues "
                  "of the linearisation (> 0: the equilibrium is unstable)", dims=["speed"])
    thr = threshold_speed(speeds, max_re)
    group.attrs["threshold_speed"] = thr
    if np.isfinite(thr):
        ctx.log(f"{spec.name}: onset of instability at {thr:.5g} rad/s")
    write_dataset(group, "rotor_fraction", share, "1", "share of the eigenvector in the rotor "
                  "coordinates (dimensionless state scaling)", dims=["speed", "mode"])
    if spec.compare_linear:
        _linear_modes(ctx, group, speeds, n_modes)
    if foils:
        write_dataset(group, "whirl_frequency", np.asarray(whirl if whirl is not None else [np.nan], float),
                      "rad/s", "whirl frequencies of the coefficients (NaN: synchronous)",
                      dims=["whirl_frequency"])
        write_dataset(group, "stiffness_si", K, "N/m", "foil-bearing stiffness from the "
                      "linearised transient model, rotor x/y axes", dims=["speed", "foil_bearing",
                      "whirl", "row", "col"], bearings=[system.bearings[i].name for i in foils])
        write_dataset(group, "damping_si", C, "N s/m", "foil-bearing damping from the "
                      "linearised transient model, rotor x/y axes", dims=["speed", "foil_bearing",
                      "whirl", "row", "col"])
    group.attrs["length_scale"] = system.length_scale
    group.attrs["time_scale"] = system.time_scale
    group.attrs["force_scale"] = system.force_scale
    return bool(ok_all.all())

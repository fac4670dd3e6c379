"""Time integration of the nonlinear rotor-bearing system (thesis 3.2, Fig 4.1.4a,b).

:func:`integrate` runs a stiff integrator on :class:`RotorBearingSystem`'s dimensionless
ODE: CasADi's ``cvodes`` (variable-order BDF on the generated C right-hand side and
Jacobian; the fastest here, ``python benchmarks/transient.py`` prints the figures), or
scipy ``BDF``/``Radau`` with the generated sparse Jacobian, or ``jacobian="fd"`` for
scipy's finite-difference Jacobian.
:func:`run_up`, :func:`constant_speed` and :func:`initial_value` start from the static
equilibrium (:mod:`gfb_casadi.analysis.equilibrium`); :func:`envelope` turns a sampled
response into amplitudes per shaft revolution.

The runner of ``type: transient`` is :func:`run_transient` (its keys:
:class:`gfb_casadi.case.schema.analyses.TransientSpec`).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from gfb_casadi.analysis.equilibrium import solve_equilibrium
from gfb_casadi.conventions import N_DOF_NODE
from gfb_casadi.models.system import RotorBearingSystem


@dataclass
class TransientResult:
    """t (n_time,) s; y (n_time, n_state) dimensionless states; speed (n_time,) rad/s;
    nfev, njev (right-hand side / Jacobian evaluations); wall (s)."""
    success: bool
    message: str
    t: np.ndarray
    y: np.ndarray
    speed: np.ndarray
    nfev: int
    njev: int
    wall: float


def integrate(system: RotorBearingSystem, y0, t_eval, p, method="cvodes", rtol=1e-6,
              atol=1e-8, jacobian="analytic", max_step=np.inf, chunk=512,
              progress=None) -> TransientResult:
    """Integrate ``dy/dtau = f(tau, y, p)`` from ``t_eval[0]`` to ``t_eval[-1]`` (SI, s),
    returning the states at ``t_eval`` (NaN after a failure).  method: "BDF" | "Radau"
    (scipy) | "cvodes" (in chunks of ``chunk`` output points, so a failure keeps the
    points before it); jacobian: "analytic" (generated, sparse) | "fd" (scipy's);
    progress: callable(k, n, t) after each cvodes chunk (k of n output intervals done,
    up to time t in s)."""
    lam = system.time_scale
    tau = np.asarray(t_eval, float) * lam
    p = np.asarray(p, float)
    t0 = time.perf_counter()
    if method == "cvodes":
        return _integrate_cvodes(system, y0, tau, p, rtol, atol, t0, chunk, progress)
    fun = lambda t, y: system.rhs(t, y, p)
    jac = (lambda t, y: system.jacobian(t, y, p)) if jacobian == "analytic" else None
    sol = solve_ivp(fun, (tau[0], tau[-1]), y0, method=method, t_eval=tau, jac=jac,
                    rtol=rtol, atol=atol, max_step=max_step)
    ys = sol.y.T
    if ys.shape[0] < len(tau):
        ys = np.vstack([ys, np.full((len(tau) - ys.shape[0], ys.shape[1]), np.nan)])
    return TransientResult(bool(sol.success), sol.message, tau / lam, ys,
                           lam * (p[0] + p[1] * tau), int(sol.nfev), int(sol.njev),
                           time.perf_counter() - t0)


def _integrate_cvodes(system, y0, tau, p, rtol, atol, t0, chunk, progress=None):
    dae = system.dae_function                     # generated C (with its Jacobian) or VM
    opts = {"abstol": atol, "reltol": rtol, "max_num_steps": 1000000}
    lam = system.time_scale
    ys = np.full((len(tau), len(y0)), np.nan)
    ys[0] = y0
    ok, msg, nf, nj = True, "cvodes: done", 0, 0
    k = 0
    while k < len(tau) - 1:
        k1 = min(k + chunk, len(tau) - 1)
        F = ca.integrator("transient", "cvodes", dae, float(tau[k]), tau[k + 1:k1 + 1].tolist(), opts)
        try:
            ys[k + 1:k1 + 1] = np.asarray(F(x0=ys[k], p=p)["xf"]).T
        except RuntimeError as err:
            ok, msg = False, f"cvodes failed after t = {tau[k] / lam:.6g} s: {str(err).splitlines()[-1]}"
            break
        st = F.stats()
        nf += int(st.get("nfevals", 0))
        nj += int(st.get("n_call_jacF", 0))
        k = k1
        if progress is not None:
            progress(k, len(tau) - 1, float(tau[k] / lam))
    return TransientResult(ok, msg, tau / lam, ys, lam * (p[0] + p[1] * tau), nf, nj,
                           time.perf_counter() - t0)


def revolution_times(speed0, acceleration, n_rev, samples_per_rev):
    """(n_rev * samples_per_rev + 1,) s: equal steps of shaft angle for
    ``Omega(t) = speed0 + acceleration t``."""
    phi = 2 * np.pi * np.arange(n_rev * samples_per_rev + 1) / samples_per_rev
    if acceleration == 0:
        return phi / speed0
    return (-speed0 + np.sqrt(speed0 ** 2 + 2 * acceleration * phi)) / acceleration


def run_up(system, speed_range, acceleration, samples_per_rev=32, **kw):
    """Run-up at constant ``acceleration`` (rad/s^2) from the equilibrium at
    ``speed_range[0]`` to ``speed_range[1]`` (rad/s), unbalance on."""
    w0, w1 = map(float, speed_range)
    eq = solve_equilibrium(system, w0)
    t_end = (w1 - w0) / acceleration
    n_rev = int((w0 * t_end + 0.5 * acceleration * t_end ** 2) / (2 * np.pi))
    t = revolution_times(w0, acceleration, n_rev, samples_per_rev)
    p = system.params(w0, acceleration, 1.0, 1.0)
    return eq, integrate(system, eq.state, t, p, **kw)


def constant_speed(system, speed, revolutions, samples_per_rev=32, **kw):
    """Constant speed with unbalance from the static equilibrium."""
    eq = solve_equilibrium(system, speed)
    t = revolution_times(speed, 0.0, int(revolutions), samples_per_rev)
    return eq, integrate(system, eq.state, t, system.params(speed, 0.0, 1.0, 1.0), **kw)


def initial_value(system, speed, revolutions, node, dx, dy, samples_per_rev=32, **kw):
    """Free motion (no unbalance) from the equilibrium with the rotor displaced by
    ``(dx, dy)`` m at ``node`` (least-squares in the rotor coordinates)."""
    eq = solve_equilibrium(system, speed)
    y0 = eq.state.copy()
    rows = system.T[[N_DOF_NODE * node, N_DOF_NODE * node + 1]]
    y0[:system.n] += np.linalg.lstsq(rows, np.array([dx, dy]), rcond=None)[0] / system.length_scale
    t = revolution_times(speed, 0.0, int(revolutions), samples_per_rev)
    return eq, integrate(system, y0, t, system.params(speed, 0.0, 0.0, 1.0), **kw)


def node_displacements(system, y, nodes) -> np.ndarray:
    """(n_time, n_node, 2) m: x, y of full-model ``nodes`` from states (n_time, n_state)."""
    q = np.asarray(y)[:, :system.n] * system.length_scale
    return np.stack([q @ system.T[[N_DOF_NODE * n, N_DOF_NODE * n + 1]].T for n in nodes],
                    axis=1)


def envelope(speed, disp, samples_per_rev):
    """Per-revolution response: speed (n_rev,) rad/s mean over the revolution;
    half peak-to-peak (n_rev, n_node, 2) m of x and y; radius (n_rev, n_node) m, the
    largest distance from the revolution's mean position."""
    n_rev = (len(speed) - 1) // samples_per_rev
    sp, amp, rad = [], [], []
    for k in range(n_rev):
        s = slice(k * samples_per_rev, (k + 1) * samples_per_rev + 1)
        d = disp[s]
        sp.append(np.mean(speed[s]))
        amp.append(0.5 * (d.max(axis=0) - d.min(axis=0)))
        rad.append(np.max(np.linalg.norm(d - d.mean(axis=0), axis=-1), axis=0))
    return np.array(sp), np.array(amp), np.array(rad)


# --------------------------------------------------------------------------- runner

def _linear_responses(ctx, nodes, speeds, unb):
    """(full, reduced) linear unbalance response amplitudes (n_speed, n_node, 2) m on the
    bearings' linear coefficients (ctx.bearing_coefficients), NaN where unavailable."""
    from gfb_casadi.analysis import modal
    out = []
    bearings = ctx.bearing_coefficients(speeds)
    u = [(x.node, x.mass_eccentricity, x.phase) for x in unb]
    for model in (ctx.rotor(), ctx.reduced_rotor() or ctx.rotor()):
        q = modal.unbalance_response(model, bearings, speeds, u)
        dofs = N_DOF_NODE * np.asarray(nodes)
        out.append(np.abs(np.stack([q[:, dofs], q[:, dofs + 1]], -1)))
    return out


def run_transient(ctx, spec, group) -> bool:
    """Runner of ``type: transient`` (keys in the module docstring)."""
    from gfb_casadi.io.results import write_dataset
    unb = ctx.unbalances(spec)
    system = ctx.system(spec, unbalances=unb)
    mode = spec.mode
    spr = spec.samples_per_revolution
    kw = dict(method=spec.method, rtol=spec.rtol, atol=spec.atol,
              progress=lambda k, n, t: ctx.progress(spec.name, k, n, f"t = {t:.4g} s"))
    nodes = list(spec.output_nodes or [b.node for b in system.bearings])
    ctx.log(f"{spec.name}: {mode}, {system.n_state} states, {kw['method']}")
    if mode == "run_up":
        eq, res = run_up(system, spec.speed_range, spec.acceleration, spr, **kw)
    elif mode == "constant_speed":
        eq, res = constant_speed(system, spec.speed, spec.revolutions, spr, **kw)
    else:                                               # initial_value
        d = spec.initial_displacement
        node = nodes[0] if d is None or d.node is None else d.node
        eq, res = initial_value(system, spec.speed, spec.revolutions, node,
                                0.0 if d is None else d.x, 0.0 if d is None else d.y, spr,
                                **kw)
    ctx.log(f"{spec.name}: {res.message}; {res.wall:.1f} s, {res.nfev} f, {res.njev} Jacobians")
    disp = node_displacements(system, res.y, nodes)
    forces = np.array([system.bearing_forces(t * system.time_scale, y, system.params(
        res.speed[0], spec.acceleration if mode == "run_up" else 0.0,
        1.0 if mode != "initial_value" else 0.0)) for t, y in zip(res.t, res.y)]).reshape(
        len(res.t), -1, 2) if res.success else np.full((len(res.t), len(system.bearings), 2), np.nan)
    write_dataset(group, "time", res.t, "s", "time from the start")
    write_dataset(group, "speed", res.speed, "rad/s", "rotor speed", dims=["time"])
    write_dataset(group, "output_node", np.array(nodes), "1", "node of each output")
    write_dataset(group, "displacement", disp, "m", "x (horizontal), y (up) of the output "
                  "nodes", dims=["time", "output_node", "axis"])
    write_dataset(group, "bearing_force", forces, "N", "force of each bearing on the shaft",
                  dims=["time", "bearing", "axis"], bearings=[b.name for b in system.bearings])
    write_dataset(group, "equilibrium_displacement", node_displacements(system, eq.state[None], nodes)[0],
                  "m", "static equilibrium at the start speed", dims=["output_node", "axis"])
    sp, amp, rad = envelope(res.speed, disp, spr)
    write_dataset(group, "revolution_speed", sp, "rad/s", "mean speed of each revolution")
    write_dataset(group, "amplitude", amp, "m", "half peak-to-peak of x and y per revolution",
                  dims=["revolution_speed", "output_node", "axis"])
    write_dataset(group, "orbit_radius", rad, "m", "largest distance from the revolution's "
                  "mean position", dims=["revolution_speed", "output_node"])
    if spec.compare_linear and unb and len(sp):
        try:
            full, red = _linear_responses(ctx, nodes, sp, unb)
            write_dataset(group, "linear_full_amplitude", full, "m", "linear response |Q| of the "
                          "full rotor on the bearings' linear coefficients",
                          dims=["revolution_speed", "output_node", "axis"])
            write_dataset(group, "linear_reduced_amplitude", red, "m", "linear response |Q| of "
                          "the reduced rotor on the bearings' linear coefficients",
                          dims=["revolution_speed", "output_node", "axis"])
        except Exception as err:                  # the linear layer may be missing
            ctx.log(f"{spec.name}: linear comparison skipped ({type(err).__name__}: {err})")
    group.attrs["mode"] = mode
    group.attrs["method"] = kw["method"]
    group.attrs["wall_time"] = res.wall
    group.attrs["length_scale"] = system.length_scale
    group.attrs["time_scale"] = system.time_scale
    group.attrs["force_scale"] = system.force_scale
    group.attrs["unbalance_mass_eccentricity"] = [u.mass_eccentricity for u in unb]
    return bool(res.success and eq.success)

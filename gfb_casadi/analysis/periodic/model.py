"""The adapter from a case to the engine: the parametrically excited rotor of a case as
plain, picklable data, and the engine problem built from it.

Linear model (``model: linear``, :func:`model_data`): the rotor on each bearing's
coefficient table over speed, modulated (thesis 2.5.1-2.5.5). Nonlinear (``model:
nonlinear``, :func:`nonlinear_model_data`): the rotor on the transient GFB models, each
foil bearing with a ``ring`` block excited by ``F0 (1 + sin(Omega_ex t))`` moving its foil
base (thesis 2.5.6-2.5.7); there ``delta`` is the ring's ``dh/c`` of (2.3.4). Either way the
problem's parameters are ``speed``, ``excitation_frequency`` (rad/s) and ``delta``.

The data dicts hold numpy arrays and tables only, so that sweep jobs rebuild the model
in a worker process (:func:`build_model`) and compile it there through the
code-generation cache. The models come from the case by :mod:`gfb_casadi.case.build`.
"""
from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from gfb_casadi.case import build
from gfb_casadi.continuation import OdeProblem
from gfb_casadi.conventions import N_DOF_NODE, output_node
from gfb_casadi.models.linear_excited import PARAM_NAMES as PERIODIC_PARAMS
from gfb_casadi.models.excitation import CoefficientModulation
from gfb_casadi.models.linear_excited import ExcitedBearing, LinearExcitedRotor

# SI units of the engine problems' parameters (PERIODIC_PARAMS), written with the branches
PARAM_UNITS = {"speed": "rad/s", "excitation_frequency": "rad/s", "delta": "1"}


class _Matrices:
    """A rotor given by its matrices (what LinearExcitedRotor reads)."""

    def __init__(self, M, K, C, G, T=None, master_dofs=None):
        self.M, self.K, self.C, self.G = M, K, C, G
        if T is not None:
            self.T, self.master_dofs = T, master_dofs


def rotor_data(ctx) -> dict:
    """The (reduced, if the case says so) rotor as arrays: M, K, C, G (n, n) SI, T
    (ndof_full, n) and master_dofs (None without a reduction), static_load (n,) N (the
    gravity load in the rotor's coordinates)."""
    red, full = ctx.reduced_rotor(), ctx.rotor()
    rot = red if red is not None else full
    load = full.gravity_load(ctx.case.rotor.gravity)
    static = red.T.T @ load if red is not None else load
    return {"M": np.asarray(rot.M), "K": np.asarray(rot.K), "C": np.asarray(rot.C),
            "G": np.asarray(rot.G), "T": None if red is None else np.asarray(red.T),
            "master_dofs": None if red is None else np.asarray(red.master_dofs),
            "static_load": np.asarray(static)}


def rotor_of(data) -> _Matrices:
    """The rotor of a model-data dict (what the linear models read)."""
    return _Matrices(data["M"], data["K"], data["C"], data["G"], data["T"],
                     data["master_dofs"])


def critical_whirl(ctx, spec, speeds, log=None):
    """The whirl frequency (n_speed,) rad/s of the critical mode of the unexcited rotor
    (``rotor_data``'s) at each of ``speeds``, every mode at its own whirl frequency
    (``bearing_whirl: modal``, gfb_casadi/analysis/own_whirl.py), and the rotor bearings'
    (synchronous, over-whirl) table pairs it used. The critical mode: the one that turns
    unstable first (the lowest log decrement at the first speed where one is negative; if
    none is, the lowest over ``speeds``), followed by its shape (a Campbell diagram), so
    that the bearings keep one mode's frequency where the least-damped mode changes;
    where it is lost (no own-whirl root, or no match), the frequency at the nearest speed
    where it is known (logged)."""
    from gfb_casadi.analysis import campbell
    from gfb_casadi.analysis.rotordynamics import bearings_of
    rotor = rotor_of(rotor_data(ctx))
    n_modes = getattr(spec, "modes", 8)
    bearings, band = bearings_of(ctx, spec, rotor, speeds, 2 * n_modes + 4)
    c = campbell.campbell(rotor, bearings, speeds, n_modes, whirl="modal")
    dec = np.where(np.isfinite(c.log_decrement), c.log_decrement, np.inf)
    unstable = np.flatnonzero((dec < 0).any(axis=1))
    row = dec[unstable[0]] if unstable.size else dec.min(axis=0)
    j = int(np.argmin(row))
    lowest = dec.min(axis=0)
    nu = c.damped_frequency[:, j]
    known = np.isfinite(nu)
    if not known.any():
        raise ValueError(f"{spec.name}: no own-whirl critical mode over the speed range")
    if not known.all():         # where it is lost: the nearest speed's frequency, said
        if log is not None:
            log(f"{spec.name}: the critical mode is lost at "
                f"{speeds[~known][0]:.6g} rad/s; the bearings keep the whirl frequency of "
                "the nearest speed where it is known")
        nu = np.interp(speeds, speeds[known], nu[known])
    if log is not None:
        log(f"{spec.name}: bearings at the whirl frequency of the critical mode (its log "
            f"decrement down to {lowest[j]:.3g}), {nu.min():.4g} to {nu.max():.4g} rad/s "
            "over the speed range")
    return nu, ctx.whirl_tables(speeds, np.geomspace(band[0], band[1], spec.whirl_points))


def bearing_tables(ctx, speeds, log=None, spec=None) -> list[dict]:
    """[{name, node, table}] for every rotor bearing: its coefficients at ``speeds``
    (rad/s), B-spline interpolated between them (foil bearings under their static
    reaction); with ``spec.bearing_whirl == "modal"`` the foil bearings' at the whirl
    frequency of the unexcited rotor's critical mode at each speed
    (:func:`critical_whirl`; ``whirl_frequency`` (n_speed,) rad/s added to each entry)."""
    foil = any(b.type == "foil" for b in ctx.rotor_bearings)
    if foil and getattr(spec, "bearing_whirl", "synchronous") == "modal":
        nu, pairs = critical_whirl(ctx, spec, np.asarray(speeds, float), log)
        at = dict(zip(np.asarray(speeds, float).tolist(), nu.tolist()))
        out = []
        for b, (sync, whirl) in zip(ctx.rotor_bearings, pairs):
            table = sync if whirl is None else whirl.at_whirl_of(lambda s: at[s], speeds)
            out.append({"name": b.name, "node": int(b.node),
                        "table": table.resampled(speeds), "whirl_frequency": nu})
        return out
    loads = ctx.static_reactions()
    out, tables = [], []
    for i, (b, load) in enumerate(zip(ctx.rotor_bearings, loads)):
        twin = build.foil_twin(ctx.rotor_bearings, loads, i)
        if b.type == "linear":
            table = build.linear_table(b)
        elif twin is not None:
            table = build.renamed(tables[twin], b.name)
            if log is not None:
                log(f"bearing {b.name}: the coefficients of {out[twin]['name']} (the same "
                    f"bearing under the same load)")
        else:
            if log is not None:
                log(f"bearing {b.name}: coefficients at {len(speeds)} speeds, load "
                    f"{load:.4g} N")
            table = build.foil_table(b, float(load), np.asarray(speeds))
        tables.append(table)
        out.append({"name": b.name, "node": int(b.node), "table": table.resampled(speeds)})
    return out


def _modulation(spec, name) -> dict:
    """Relative amplitude ratios and phases of one bearing's K and C from the analysis's
    ``modulation: {delta_k, delta_c, phase_k, phase_c}`` (numbers or 2x2), optionally
    per bearing under ``modulation: {<bearing>: {...}}``; default synchronous (1, 0)."""
    mod = dict(spec.modulation or {})
    if name in mod:
        mod = dict(mod[name])
    return {k: np.broadcast_to(np.asarray(mod.get(k, 1.0 if k.startswith("delta") else 0.0),
                                          float), (2, 2)).copy()
            for k in ("delta_k", "delta_c", "phase_k", "phase_c")}


def modulation_from_results(g, source) -> dict:
    """Relative ratios and phases of K and C from a ``coefficients_excited`` group ``g``.

    source: a ModulationSource (analysis name, speed rad/s, excitation_frequency
    rad/s); the nearest
    tabulated journal speed and excitation frequency are taken. That group stores
    ``c(t) ~ mean + |mean| delta sin(Omega_ex t + psi)``; here
    ``c(t) = c (1 + r sin(Omega_ex t + psi))``, so ``r = sign(mean) delta`` (used with
    the analysis's ``deltas: [1.0]``)."""
    il = int(np.argmin(np.abs(g["speed"][()] - source.speed)))
    ie = int(np.argmin(np.abs(g["excitation_frequency"][()] - source.excitation_frequency)))
    out = {}
    for key, name in (("k", "stiffness"), ("c", "damping")):
        mean = g[f"{name}_mean"][()][il, ie]
        out[f"delta_{key}"] = np.sign(mean) * g[f"{name}_amplitude_ratio"][()][il, ie]
        out[f"phase_{key}"] = np.asarray(g[f"{name}_phase"][()][il, ie], float)
    return out


def model_data(ctx, spec, log=None, earlier=None) -> dict:
    """Picklable description of the case's linear excited rotor (see module docstring).

    spec: the analysis; uses ``speed_range`` [lo, hi] rad/s (table range),
    ``table_points``, ``modulation`` or ``modulation_from`` (the group of that earlier
    analysis from ``earlier(name)``).
    """
    lo, hi = spec.speed_range
    speeds = np.linspace(lo, hi, spec.table_points)
    clearance = [b.geometry.clearance for b in ctx.rotor_bearings if b.type == "foil"]
    data = dict(rotor_data(ctx), bearings=bearing_tables(ctx, speeds, log, spec),
                length_scale=float(clearance[0]) if clearance else 1e-5, time_scale=1e-3)
    source = spec.modulation_from
    for b in data["bearings"]:
        if source is not None:
            g = None if earlier is None else earlier(source.analysis)
            if g is None:
                raise ValueError(f"modulation_from: no results of analysis "
                                 f"{source.analysis!r} (run it first, in the same case)")
            b["modulation"] = modulation_from_results(g, source)
        else:
            b["modulation"] = _modulation(spec, b["name"])
    return data


def build_model(data):
    """LinearExcitedRotor (or NonlinearExcited, ``kind: nonlinear``) from the dict of
    ``model_data`` / ``nonlinear_model_data``."""
    if data.get("kind") == "nonlinear":
        return NonlinearExcited(data)
    bearings = [ExcitedBearing(b["name"], b["node"], b["table"],
                               CoefficientModulation(**b["modulation"]))
                for b in data["bearings"]]
    return LinearExcitedRotor(rotor_of(data), bearings, data["static_load"],
                              data["length_scale"], data["time_scale"])


def engine_problem(e: dict, name: str, compile: bool = True) -> OdeProblem:
    """The engine's OdeProblem of a model's ``forced()`` or ``oscillator()`` dict
    ({t (forced only), y, p, rhs, period (forced only), state_names, param_names})."""
    units = [PARAM_UNITS.get(k, "1") for k in e["param_names"]]
    if "t" in e:
        return OdeProblem(e["rhs"], e["y"], e["p"], t=e["t"], period=e["period"],
                          param_names=e["param_names"], state_names=e["state_names"],
                          name=name, compile=compile, param_units=units)
    return OdeProblem(e["rhs"], e["y"], e["p"], param_names=e["param_names"],
                      state_names=e["state_names"], name=name, compile=compile,
                      param_units=units)


def _form(model, form):
    if form not in ("forced", "oscillator"):
        raise ValueError(f"form must be 'forced' or 'oscillator', got {form!r}")
    return model.forced() if form == "forced" else model.oscillator()


def system_problem(system, form="forced", name=None, compile=True) -> OdeProblem:
    """The engine problem of a ring-excited RotorBearingSystem in its own parameters
    (``forced`` or the thesis's ``oscillator`` form, 2.5.2)."""
    return engine_problem(_form(system, form), name or f"{system.name}_{form}", compile)


def problem(model, form="forced", name="linear_excited") -> OdeProblem:
    """The engine problem of the model: ``forced`` or ``oscillator`` (thesis 2.5.2)."""
    if isinstance(model, NonlinearExcited):
        return model.problem(form, name)
    suffix = "_forced" if form == "forced" else "_osc"
    return engine_problem(_form(model, form), name + suffix)


def orbit_period(model, excitation_frequency) -> float:
    """2 pi / Omega_ex (Omega_ex in rad/s) in model time."""
    return 2 * np.pi / (excitation_frequency * model.time_scale)


def initial_guess(model, speed, excitation_frequency, form="forced",
                  n_time=20) -> tuple[np.ndarray, float]:
    """(guess (n_time, n_state), period in model time): the static deflection, plus the
    oscillator's circle (sin, cos) in the oscillator form."""
    y0 = model.static_state(speed)
    period = orbit_period(model, excitation_frequency)
    guess = np.repeat(y0[None], n_time, axis=0)
    if form == "oscillator":
        ph = np.linspace(0, 2 * np.pi, n_time, endpoint=False)
        guess = np.hstack([guess, np.sin(ph)[:, None], np.cos(ph)[:, None]])
    return guess, period


# --------------------------------------------------------------------------- nonlinear
def nonlinear_model_data(ctx, spec, log=None) -> dict:
    """Picklable description of the case's ring-excited nonlinear rotor: reduced rotor
    matrices, static load, every bearing (foil: the TransientGFB's fields and its ring;
    linear: its coefficients). Needs at least one foil bearing with a ``ring`` block.
    spec: the analysis (``bearing_model``, ``foil_damping_frequency`` rad/s)."""
    bearings = []
    for b in ctx.rotor_bearings:
        if b.type == "foil":
            ring = getattr(b, "ring", None)
            bearings.append({"type": "foil", "name": b.name, "node": int(b.node),
                             "model": dataclasses.asdict(build.transient_bearing(
                                 b, spec.bearing_model)),
                             "ring": None if ring is None else dataclasses.asdict(ring)})
        else:
            bearings.append({"type": "linear", "name": b.name, "node": int(b.node),
                             "stiffness": np.asarray(b.stiffness, float),
                             "damping": np.asarray(b.damping, float),
                             "speeds": None if b.speeds is None else list(b.speeds)})
    if not any(b["type"] == "foil" and b["ring"] is not None for b in bearings):
        raise ValueError("model: nonlinear needs a foil bearing with a ring block "
                         "(bearings[i].ring)")
    if log is not None:
        log("nonlinear excited model: rings on "
            + ", ".join(b["name"] for b in bearings if b.get("ring")))
    name = "nlx_" + "".join(ch if ch.isalnum() else "_" for ch in ctx.case.name)
    return dict(rotor_data(ctx), kind="nonlinear", bearings=bearings,
                foil_damping_frequency=spec.foil_damping_frequency, name=name[:36])


FLOQUET_FLOOR = 0.1


class NonlinearExcited:
    """The ring-excited nonlinear rotor-bearing system (thesis 2.5.6-2.5.8) with the
    interface the periodic runners use (as LinearExcitedRotor's): SI parameters
    ``[speed, excitation_frequency, delta]`` (``delta`` = each ring's dh/c),
    ``time_scale`` (s per unit of model time), ``state_scale``, ``output_matrix``,
    ``static_state`` (the unexcited equilibrium). ``system``: the RotorBearingSystem,
    rebuilt from ``nonlinear_model_data``'s dict (or given directly)."""

    def __init__(self, data=None, system=None):
        self.system = self._build(data) if system is None else system
        self.time_scale = 1.0 / self.system.time_scale
        self._static_states = {}            # speed (rad/s) -> static_state

    @staticmethod
    def _build(data):
        from gfb_casadi.models.bearings.foil.transient import TransientGFB
        from gfb_casadi.models.bearings.foil.ring import Ring
        from gfb_casadi.models.system import (FoilBearing, LinearBearing,
                                              RotorBearingSystem, Unbalance)
        bearings = []
        for b in data["bearings"]:
            if b["type"] == "foil":
                r = b["ring"]
                ring = None if r is None else Ring(r["inner_radius"], r["outer_radius"],
                                                   r["width"], r["youngs_modulus"],
                                                   r["poisson_ratio"])
                bearings.append(FoilBearing(b["name"], b["node"], TransientGFB(**b["model"]),
                                            ring=ring,
                                            dh_over_clearance=None if ring is None else 1.0))
            else:
                bearings.append(LinearBearing(b["name"], b["node"], b["stiffness"],
                                              b["damping"], b["speeds"]))
        return RotorBearingSystem(rotor_of(data), bearings, static_load=data["static_load"],
                                  unbalances=[Unbalance(*u) for u in
                                              data.get("unbalances", ())],
                                  foil_damping_frequency=data["foil_damping_frequency"],
                                  name=data["name"])

    def _sys_params(self, q):
        """System parameters (6,) from SI [speed, excitation_frequency, delta] (no
        unbalance, full static load)."""
        lam = self.system.time_scale
        return ca.vertcat(q[0] / lam, 0, 0, 1, q[1] / lam, q[2])

    def problem(self, form="forced", name="nonlinear_excited", compile=True) -> OdeProblem:
        """The engine problem in the SI parameters [speed, excitation_frequency, delta]."""
        q = ca.SX.sym("q", 3)
        e = dict(_form(self.system, form))
        e.update(rhs=ca.substitute(e["rhs"], e["p"], self._sys_params(q)), p=q,
                 param_names=list(PERIODIC_PARAMS))
        if form == "forced":
            e["period"] = 2 * ca.pi * self.system.time_scale / q[1]
        prob = engine_problem(e, name + ("_forced" if form == "forced" else "_osc"), compile)
        # The films' strongly damped modes give multipliers down to 1e-18 and below:
        # asking 1e-8 relative accuracy of those forces the lifted eigenproblem (0.5 s
        # per point at 220 states, 10x the product). Stability needs those near the unit
        # circle: 1e-8 relative above 0.1 (below it, 1e-9 absolute).
        prob.floquet_floor = FLOQUET_FLOOR
        return prob

    def state_scale(self, oscillator=False) -> np.ndarray:
        s = np.asarray(self.system.state_scale)
        return np.r_[s, [1.0, 1.0]] if oscillator else s

    def output_matrix(self, names, oscillator=False) -> np.ndarray:
        """(n_out, n_state) state -> named outputs in m (bearing.<name>.x|y,
        rotor.node<k>.x|y)."""
        sys_ = self.system
        out = np.zeros((len(names), sys_.n_state + (2 if oscillator else 0)))
        for i, nm in enumerate(names):
            node, axis = output_node(nm, sys_.bearings)
            out[i, :sys_.n] = sys_.T[N_DOF_NODE * node + axis]
        return out * sys_.length_scale

    def static_state(self, speed) -> np.ndarray:
        """(n_state,) unexcited equilibrium at ``speed`` (rad/s), gravity only (kept per
        speed: a map's jobs all start at the same speed)."""
        from gfb_casadi.analysis.equilibrium import solve_equilibrium
        cache = self._static_states
        if float(speed) not in cache:
            eq = solve_equilibrium(self.system, float(speed))
            if not eq.success:
                raise RuntimeError(f"no equilibrium at {speed:g} rad/s: {eq.message}")
            cache[float(speed)] = eq.state
        return cache[float(speed)].copy()

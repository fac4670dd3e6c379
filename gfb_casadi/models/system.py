"""Rotor + bearings as one CasADi ODE with a named state layout (thesis 2.4.30, 2.4.39-2.4.40, 3.2).

The (reduced or full) rotor ``M q'' + (C + Omega G) q' + K q = F_static + F_unbalance + F_b``
is coupled to any number of bearings: foil bearings (nonlinear transient model,
:class:`gfb_casadi.models.bearings.foil.transient.TransientGFB`, with internal pressure and foil
states) and linear bearings (``F_b = -K(Omega) x - C(Omega) x'``, constant or tabulated
over speed).  A reduced rotor (``rotor.T``, (ndof_full, n)) is coupled through the rows of
``T`` at each bearing node: journal ``[x, y] = T_b q``, generalized force ``T_b^T F``.

Dimensionless form (thesis 2.4.39-2.4.40, generalised to several bearings): with a
reference clearance ``c`` (m), time scale ``Lambda`` (1/s, ``tau = Lambda t``) and force
scale ``F0`` (N) -- by default those of the first foil bearing (``c``, ``p0 c^2/(6 mu R^2)``,
``p0 R L``) --

    Mbar = M c Lambda^2 / F0,  Cbar = C c Lambda / F0,  Gbar = G c Lambda^2 / F0,  Kbar = K c / F0,
    Mbar x'' + (Cbar + Obar Gbar) x' + Kbar x = Fbar,   x = q / c,  ' = d/dtau,  Obar = Omega/Lambda.

State ``y`` (n_state,): ``[x (n), x' (n), bearing 1 states, bearing 2 states, ...]``; names
from :attr:`RotorBearingSystem.state_names` (``rotor.node3.x``, ``rotor.node3.x_dot``,
``bearing.gfb1.pressure[12]``, ``bearing.gfb1.foil[4]``); :attr:`state_scale` converts to SI
(m, rad, m/s, rad/s; bearing states are dimensionless and keep scale 1).

Parameters ``p`` (4,): ``[omega_bar, accel_bar, unbalance_factor, load_factor]``
(:data:`PARAM_NAMES`), and when a foil bearing carries a ring excitation (6,):
``[..., excitation_frequency_bar, excitation_amplitude_factor]`` (:data:`EXCITED_PARAM_NAMES`;
``Omega_ex / Lambda`` and the factor on each ring's dh; 0 is no excitation). The ring's
phase is ``Omega_ex t = excitation_frequency_bar tau``: :meth:`RotorBearingSystem.forced`
gives the forced problem of period ``2 pi / excitation_frequency_bar`` and
:meth:`RotorBearingSystem.oscillator` the thesis's autonomous form (2.5.2), the phase
``(sin, cos)`` carried by two oscillator states; the rotor speed stays a parameter.
Unexcited systems keep the 4-vector (generated libraries and exports unchanged).

speed ``Omega(tau) = Lambda (omega_bar + accel_bar tau)`` (run-up at constant acceleration,
``accel_bar = alpha / Lambda^2``), a factor on the unbalance forces and one on the static
load (gravity).  Unbalance phase ``phi = omega_bar tau + accel_bar tau^2 / 2 + phase_0``;
forces ``me (Omega^2 cos phi + alpha sin phi, Omega^2 sin phi - alpha cos phi)``.
The foil damping ``cbar_f = eta kbar_f / nubar`` uses the synchronous frequency
``nubar = Omega`` (floored at ``min_foil_frequency`` rad/s) unless a fixed
``foil_damping_frequency`` (rad/s) is given.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple, Sequence

import casadi as ca
import numpy as np

from gfb_casadi.codegen import compile_functions
from gfb_casadi.conventions import N_DOF_NODE, coordinate_names
from gfb_casadi.models.bearings.coefficients import CoefficientTable
from gfb_casadi.models.bearings.foil.transient import TransientGFB

PARAM_NAMES = ("omega_bar", "accel_bar", "unbalance_factor", "load_factor")
EXCITED_PARAM_NAMES = PARAM_NAMES + ("excitation_frequency_bar", "excitation_amplitude_factor")


@dataclass(frozen=True)
class LinearBearing:
    """Linear bearing at full-model ``node``: stiffness/damping (2,2) N/m, N s/m, or
    tables (n_speed, 2, 2) over ``speeds`` (rad/s, linear interpolation, held outside)."""
    name: str
    node: int
    stiffness: np.ndarray
    damping: np.ndarray
    speeds: Sequence[float] | None = None

    @property
    def table(self) -> CoefficientTable:
        """K, C over speed (constant, or the table interpolated linearly)."""
        K, C = np.asarray(self.stiffness, float), np.asarray(self.damping, float)
        if K.ndim == 2 and C.ndim == 2:
            return CoefficientTable.constant(K, C)
        n = len(self.speeds)
        return CoefficientTable(self.speeds, K if K.ndim == 3 else np.repeat(K[None], n, 0),
                                C if C.ndim == 3 else np.repeat(C[None], n, 0), "linear")


@dataclass(frozen=True)
class FoilBearing:
    """Foil bearing at full-model ``node`` with its transient model.

    Optional ring excitation (thesis 2.3.4-2.3.6, 2.5.6-2.5.7): ``ring``
    (:class:`gfb_casadi.models.bearings.foil.ring.Ring`) deformed by the vertical load
    ``F0 (1 + sin(Omega_ex t))``, given by ``dh_over_clearance`` (the factor dh/c of
    (2.3.4)) or by ``ring_force`` F0 (N). The system's ``excitation_amplitude_factor``
    multiplies dh; the ring moves the foil base of the transient model."""
    name: str
    node: int
    model: TransientGFB
    ring: object | None = None
    dh_over_clearance: float | None = None
    ring_force: float | None = None

    def __post_init__(self):
        if self.ring is None:
            if self.dh_over_clearance is not None or self.ring_force is not None:
                raise ValueError(f"bearing {self.name}: dh_over_clearance / ring_force "
                                 f"need a ring")
        elif (self.dh_over_clearance is None) == (self.ring_force is None):
            raise ValueError(f"bearing {self.name}: give one of dh_over_clearance, "
                             f"ring_force with the ring")

    @property
    def ring_dh(self) -> float:
        """dh (m) of (2.3.4) at excitation_amplitude_factor 1 (0 without a ring)."""
        if self.ring is None:
            return 0.0
        if self.dh_over_clearance is not None:
            return float(self.dh_over_clearance) * self.model.clearance
        return float(self.ring_force) * float(self.ring.compliances()[0])


class Unbalance(NamedTuple):
    """Unbalance ``mass_eccentricity`` (kg m) at full-model ``node``, angle ``phase`` (rad)
    (a tuple, as ``modal.unbalance_response`` reads them)."""
    node: int
    mass_eccentricity: float
    phase: float = 0.0


class RotorBearingSystem:
    """rotor: object with M, K, C, G (n, n) and optionally T (ndof_full, n) and
    master_dofs; static_load (n,) N generalized (gravity, e.g. ``T^T gravity_load``);
    bearings: LinearBearing / FoilBearing list; unbalances: Unbalance list;
    scales: (length m, time 1/s, force N) or None (first foil bearing's);
    compiled: generate C through codegen (False: CasADi's virtual machine).
    """

    def __init__(self, rotor, bearings, static_load=None, unbalances=(),
                 foil_damping_frequency: float | None = None, min_foil_frequency: float = 1.0,
                 scales: tuple[float, float, float] | None = None, name: str = "rotor_gfb",
                 compiled: bool = True):
        self.rotor = rotor
        self.bearings = list(bearings)
        self.n = rotor.M.shape[0]
        self.static_load = np.zeros(self.n) if static_load is None else np.asarray(static_load, float)
        self.unbalances = list(unbalances)
        self.foil_damping_frequency = foil_damping_frequency
        self.min_foil_frequency = min_foil_frequency
        self.name = name
        self.compiled = compiled
        foils = [b for b in self.bearings if isinstance(b, FoilBearing)]
        if scales is None:
            scales = ((foils[0].model.clearance, foils[0].model.time_scale,
                       foils[0].model.force_scale) if foils else (1e-5, 1e3, 1.0))
        self.length_scale, self.time_scale, self.force_scale = map(float, scales)
        T = getattr(rotor, "T", None)
        self.T = np.eye(self.n) if T is None else np.asarray(T)
        offs, k = [], 2 * self.n
        for b in self.bearings:
            offs.append(k)
            k += b.model.n_state if isinstance(b, FoilBearing) else 0
        self.offsets = offs
        self.n_state = k
        self.excited = any(isinstance(b, FoilBearing) and b.ring is not None
                           for b in self.bearings)
        self.param_names = list(EXCITED_PARAM_NAMES if self.excited else PARAM_NAMES)
        self.n_param = len(self.param_names)

    # ---- layout -----------------------------------------------------------------------
    def coordinate_names(self) -> list[str]:
        """Names of the n rotor coordinates: master DOFs ``rotor.node3.x``, then modal
        coordinates of a component-mode reduction ``rotor.mode0``, ..."""
        if getattr(self.rotor, "T", None) is None:
            dofs = list(range(self.n))
        else:
            dofs = list(getattr(self.rotor, "master_dofs", []))
        return coordinate_names(dofs, self.n)

    @cached_property
    def state_names(self) -> list[str]:
        names = self.coordinate_names()
        names = names + [s + "_dot" for s in names]
        for b in self.bearings:
            if isinstance(b, FoilBearing):
                names += b.model.state_names(f"bearing.{b.name}")
        return names

    @cached_property
    def state_scale(self) -> np.ndarray:
        """(n_state,) SI value of one dimensionless unit of each state."""
        s = np.ones(self.n_state)
        s[:self.n] = self.length_scale
        s[self.n:2 * self.n] = self.length_scale * self.time_scale
        return s

    def bearing_rows(self, b) -> np.ndarray:
        """(2, n) rows of T giving the journal (x, y) of bearing ``b``."""
        return self.T[[N_DOF_NODE * b.node, N_DOF_NODE * b.node + 1]]

    def rest_state(self) -> np.ndarray:
        y = np.zeros(self.n_state)
        for b, o in zip(self.bearings, self.offsets):
            if isinstance(b, FoilBearing):
                y[o:o + b.model.n_state] = b.model.rest_state()
        return y

    # ---- model ------------------------------------------------------------------------
    def expressions(self, t, y, p, phase=None, external=None, folded=False,
                    unbalance_phase=None):
        """Right-hand side ``dy/dtau`` (SX/MX, n_state) and the bearing forces (SI,
        (2 * n_bearing,)) for dimensionless time ``t``, state ``y``, parameters ``p``.
        ``phase``: ``(s, c)`` of the ring excitation; default
        ``(sin, cos)(excitation_frequency_bar t)`` (excited systems only).
        ``external``: {bearing index: (state_rate, force)} symbols standing for those
        foil bearings' outputs; their input expressions (state, journal, omega_bar,
        foil_damping[, base, base_rate]) are then stored under ``external["inputs"][i]``
        (the mapped full-film path, :attr:`functions`). ``folded``: the acceleration as
        ``M^-1 F - (M^-1 K) x - (M^-1 C) v - Obar (M^-1 G) v`` with the constant products
        taken in numpy (the same to rounding; its Jacobian in v then costs O(n^2)
        operations instead of O(n^3); the flat graph keeps the former order).
        ``unbalance_phase``: the unbalance angle phi (rad, SX) in place of
        ``omega_bar t + accel_bar t^2 / 2`` (a quasi-periodic form: phi a phase symbol)."""
        c, lam, F0, n = self.length_scale, self.time_scale, self.force_scale, self.n
        M, K, C, G = (np.asarray(getattr(self.rotor, a), float) for a in ("M", "K", "C", "G"))
        Mb, Kb = M * c * lam ** 2 / F0, K * c / F0
        Cb, Gb = C * c * lam / F0, G * c * lam ** 2 / F0
        Minv = np.linalg.inv(Mb)
        x, v = y[:n], y[n:2 * n]
        ob = p[0] + p[1] * t
        speed = lam * ob                                           # rad/s
        Fbar = ca.DM(self.static_load / F0) * p[3]
        # unbalance
        phi = p[0] * t + 0.5 * p[1] * t ** 2 if unbalance_phase is None else unbalance_phase
        for u in self.unbalances:
            a = u.mass_eccentricity * lam ** 2 / F0
            ph = phi + u.phase
            fx = a * (ob ** 2 * ca.cos(ph) + p[1] * ca.sin(ph))
            fy = a * (ob ** 2 * ca.sin(ph) - p[1] * ca.cos(ph))
            rows = self.T[[N_DOF_NODE * u.node, N_DOF_NODE * u.node + 1]]
            Fbar = Fbar + p[2] * (ca.DM(rows.T) @ ca.vertcat(fx, fy))
        rates, forces = [], []
        for i, (b, off) in enumerate(zip(self.bearings, self.offsets)):
            Tb = ca.DM(self.bearing_rows(b))
            jx, jv = Tb @ x, Tb @ v                                # /c, /(c Lambda)
            if isinstance(b, LinearBearing):
                Ks, Cs = b.table.symbolic(speed, b.name)
                f_si = -(Ks @ jx) * c - (Cs @ jv) * c * lam
            else:
                m = b.model
                cr, lr = c / m.clearance, lam / m.time_scale
                s = y[off:off + m.n_state]
                nu = (ca.fmax(ca.fabs(speed), self.min_foil_frequency)
                      if self.foil_damping_frequency is None else self.foil_damping_frequency)
                cf = m.foil_damping(nu / m.time_scale) if not m.rigid_foil else 1.0
                journal = ca.vertcat(cr * jx, cr * lr * jv)
                args = (s, journal, speed / m.time_scale, cf)
                if b.ring is not None:                   # thesis 2.5.6-2.5.7
                    sn, cs = ((ca.sin(p[4] * t), ca.cos(p[4] * t)) if phase is None
                              else phase)
                    qr, dqr = b.ring.displacement_sc(m.theta, sn, cs, p[5] * b.ring_dh)
                    base = qr / m.clearance                          # q_r / c_b
                    rate = dqr * (p[4] * lr / m.clearance)           # d(q_r/c_b)/dtau_b
                    args = args + (base, rate)
                if external is not None and i in external:
                    external.setdefault("inputs", {})[i] = args
                    ds, fb = external[i]
                else:
                    ds, fb = (m.function if b.ring is None else m.function_with_base)(*args)
                rates.append(ds / lr)                    # d/dtau = (1/lr) d/dtau_b
                f_si = fb * m.force_scale
            forces.append(f_si)
            Fbar = Fbar + (Tb.T @ f_si) / F0
        if folded:                                 # the constant products taken first
            acc = (ca.DM(Minv) @ Fbar - ca.DM(Minv @ Kb) @ x - ca.DM(Minv @ Cb) @ v
                   - ob * (ca.DM(Minv @ Gb) @ v))
        else:
            acc = ca.DM(Minv) @ (Fbar - ca.DM(Kb) @ x - (ca.DM(Cb) + ob * ca.DM(Gb)) @ v)
        return ca.vertcat(v, acc, *rates), ca.vertcat(*forces)

    @cached_property
    def symbols(self):
        t = ca.SX.sym("t")
        y = ca.SX.sym("y", self.n_state)
        p = ca.SX.sym("p", self.n_param)
        rhs, forces = self.expressions(t, y, p)
        return t, y, p, rhs, forces

    # ---- the ring-excited system as a periodic problem ----------------------------------
    def forced(self) -> dict:
        """Forced form of an excited system: {t, y, p, rhs, period, state_names,
        param_names}; period ``2 pi / excitation_frequency_bar`` (dimensionless time)."""
        if not self.excited:
            raise ValueError("forced(): no foil bearing carries a ring excitation")
        t, y, p, rhs, _ = self.symbols
        return {"t": t, "y": y, "p": p, "rhs": rhs, "period": 2 * ca.pi / p[4],
                "state_names": list(self.state_names), "param_names": list(self.param_names)}

    def oscillator(self) -> dict:
        """Thesis form (2.5.2): autonomous, the ring's phase ``(s, c)`` carried by the
        last two states (``oscillator.sin``, ``oscillator.cos``) of the oscillator
        ``x_s' = x_s + w x_c - x_s r^2``, ``x_c' = x_c - w x_s - x_c r^2``,
        ``w = excitation_frequency_bar``. {y, p, rhs, state_names, param_names}."""
        from gfb_casadi.models.excitation import oscillator_rhs
        if not self.excited:
            raise ValueError("oscillator(): no foil bearing carries a ring excitation")
        n = self.n_state
        y = ca.SX.sym("y", n + 2)
        p = ca.SX.sym("p", self.n_param)
        xs, xc = y[n], y[n + 1]
        rhs, _ = self.expressions(ca.SX(0), y[:n], p, phase=(xs, xc))
        ds, dc = oscillator_rhs(xs, xc, p[4])
        return {"y": y, "p": p, "rhs": ca.vertcat(rhs, ds, dc),
                "state_names": list(self.state_names) + ["oscillator.sin", "oscillator.cos"],
                "param_names": list(self.param_names)}

    @cached_property
    def mapped(self):
        """With full-film bearings: their functions as mapped calls
        (:class:`gfb_casadi.models.mapped_system.MappedSystem`), else None (one flat SX
        graph). The flat graph of the full film made C that took minutes to compile."""
        from gfb_casadi.models.mapped_system import MappedSystem, full_film_bearings
        return MappedSystem(self) if full_film_bearings(self) else None

    @cached_property
    def functions(self) -> dict[str, ca.Function]:
        """Code-generated ``<name>_f(t, y, p) -> f``, ``<name>_jac(t, y, p) -> (f, dfdy)``
        and ``<name>_forces(t, y, p) -> forces`` (SI, N, (2 n_bearing,)); with full-film
        bearings built by :attr:`mapped` (the same values)."""
        nm = self.name
        if self.mapped is not None:
            if self.compiled:
                lib = self._mapped_library
                return {k: lib[k] for k in (f"{nm}_f", f"{nm}_jac", f"{nm}_forces")}
            f, jac, fo = self.mapped.rhs_functions()
        else:
            t, y, p, rhs, forces = self.symbols
            f = ca.Function(f"{nm}_f", [t, y, p], [rhs], ["t", "y", "p"], ["f"])
            jac = ca.Function(f"{nm}_jac", [t, y, p], [rhs, ca.jacobian(rhs, y)],
                              ["t", "y", "p"], ["f", "dfdy"])
            fo = ca.Function(f"{nm}_forces", [t, y, p], [forces], ["t", "y", "p"], ["forces"])
        if not self.compiled:
            return {fun.name(): fun for fun in (f, jac, fo)}
        return compile_functions([f, jac, fo], nm)

    @cached_property
    def dae_function(self) -> ca.Function:
        """``<name>_dae(t, x, z, p, u) -> (ode, alg, quad, zero)``, the oracle CasADi's
        integrators expect, compiled with its Jacobian (``jac_<name>_dae``, found by the
        loaded library) so that CVODES runs on generated C; VM when ``compiled=False``."""
        if self.mapped is not None:
            if self.compiled:
                return self._mapped_library[f"{self.name}_dae"]
            f, jac = self.mapped.dae_functions()
        else:
            t, y, p, rhs, _ = self.symbols
            z, u, e = ca.SX.sym("z", 0), ca.SX.sym("u", 0), ca.SX(0, 1)
            f = ca.Function(f"{self.name}_dae", [t, y, z, p, u], [rhs, e, e, e],
                            ["t", "x", "z", "p", "u"], ["ode", "alg", "quad", "zero"])
            jac = None
        if not self.compiled:
            return f
        jac = f.jacobian() if jac is None else jac
        return compile_functions([f, jac], f"{self.name}_dae")[f.name()]

    @cached_property
    def _mapped_library(self) -> dict[str, ca.Function]:
        """Full-film systems: :attr:`functions` and :attr:`dae_function` (with its
        Jacobian) in one library: they share the film and rotor functions, so a
        transient analysis (equilibrium, then CVODES) compiles once."""
        return compile_functions(self.mapped.rhs_functions() + self.mapped.dae_functions(),
                                 self.name)

    def vm_functions(self) -> dict[str, ca.Function]:
        """The same functions in CasADi's virtual machine (for benchmarks)."""
        nm = self.name
        if self.mapped is not None:
            f, jac, _ = self.mapped.rhs_functions()
            return {"f": f, "jac": jac}
        t, y, p, rhs, _ = self.symbols
        return {"f": ca.Function(f"{nm}_f", [t, y, p], [rhs], ["t", "y", "p"], ["f"]),
                "jac": ca.Function(f"{nm}_jac", [t, y, p], [rhs, ca.jacobian(rhs, y)],
                                   ["t", "y", "p"], ["f", "dfdy"])}

    def params(self, speed, acceleration=0.0, unbalance=1.0, load=1.0,
               excitation_frequency=0.0, excitation_amplitude=0.0) -> np.ndarray:
        """Parameter vector (n_param,) from SI speed (rad/s), acceleration (rad/s^2) and,
        for an excited system, excitation frequency Omega_ex (rad/s) and amplitude factor."""
        lam = self.time_scale
        p = [speed / lam, acceleration / lam ** 2, unbalance, load]
        if self.excited:
            p += [excitation_frequency / lam, excitation_amplitude]
        elif excitation_frequency or excitation_amplitude:
            raise ValueError("no foil bearing of this system carries a ring excitation")
        return np.array(p, float)

    # ---- numpy helpers ----------------------------------------------------------------
    def rhs(self, t, y, p) -> np.ndarray:
        return np.asarray(self.functions[f"{self.name}_f"](t, y, p)).ravel()

    def jacobian(self, t, y, p, sparse=True):
        """dfdy at (t, y, p): scipy CSC (sparse) or dense ndarray."""
        J = self.functions[f"{self.name}_jac"](t, y, p)[1]
        return J.sparse() if sparse else np.asarray(J.full())

    def bearing_forces(self, t, y, p) -> np.ndarray:
        """(2 n_bearing,) N, force of each bearing on the shaft (x, y)."""
        return np.asarray(self.functions[f"{self.name}_forces"](t, y, p)).ravel()

    def journals(self, y) -> np.ndarray:
        """(..., n_bearing, 2) journal displacement (m) for states y (..., n_state)."""
        y = np.asarray(y)
        q = y[..., :self.n] * self.length_scale
        return np.stack([q @ self.bearing_rows(b).T for b in self.bearings], axis=-2)

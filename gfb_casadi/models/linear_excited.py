"""Linear parametrically excited rotor-bearing model (thesis 2.5.1-2.5.5).

The (reduced) rotor ``M q'' + (C + Omega G + C_b(t)) q' + (K + K_b(t)) q = F`` carries
bearings whose 2x2 coefficients depend on the rotor speed and are modulated as

    K_ij(Omega, t) = K_ij(Omega) (1 + delta r_ij sin(Omega_ex t + phi_ij)),   likewise C_ij

(thesis (2.3.1)-(2.3.2): r_ij = 1, phi_ij = 0; separate ratios and phases per coefficient,
e.g. from ``coefficients_excited`` results, through ``CoefficientModulation`` whose
``delta_*`` are the relative ratios r_ij, scaled by the parameter ``delta``). The speed
dependence K(Omega), C(Omega) is a CasADi B-spline interpolant over a coefficient table.
F is the static load (gravity): the periodic orbit is the rotor's response to the
modulated bearings under its weight, of period 2 pi / Omega_ex.

Two forms with the same orbit and the same non-trivial Floquet multipliers:
- forced: ``(s, c) = (sin, cos)(Omega_ex t)`` from the explicit time;
- oscillator (thesis 2.5.2): ``(s, c)`` are two extra states of the autonomising
  oscillator (``excitation.oscillator_rhs``, in the model's dimensionless time).

Variables inside: displacement ``x = q / L`` (L = ``length_scale``, m), time
``tau = t / t_ref`` (t_ref = ``time_scale``, s), velocity state ``dx/dtau``.
Parameters (SI): ``speed`` Omega (rad/s), ``excitation_frequency`` Omega_ex (rad/s),
``delta`` (-). This module builds CasADi expressions only (no continuation).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from gfb_casadi.conventions import N_DOF_NODE, coordinate_names, output_node

from .bearings.coefficients import CoefficientTable
from .excitation import CoefficientModulation, harmonic, oscillator_rhs

# The SI parameters of the excited rotor problems (this model's and the ring-excited
# nonlinear one's): rotor speed (rad/s), excitation frequency (rad/s), amplitude ratio.
PARAM_NAMES = ("speed", "excitation_frequency", "delta")


@dataclass
class ExcitedBearing:
    """One bearing of the linear model: rotor node, coefficient table, modulation."""
    name: str
    node: int
    table: CoefficientTable
    modulation: CoefficientModulation = field(
        default_factory=lambda: CoefficientModulation.synchronous(1.0))


class LinearExcitedRotor:
    """The linear parametrically excited rotor (thesis (2.5.3)-(2.5.5)) as SX expressions.

    rotor: M, K, C, G (n, n) SI (kg, N/m, N s/m, gyroscopic: ``Omega G q'``), and
    optionally T (ndof_full, n) and master_dofs (a ReducedModel); bearings:
    ExcitedBearing list; static_load: (n,) N generalised (``T^T gravity``) or None;
    length_scale L (m), time_scale t_ref (s).
    """

    def __init__(self, rotor, bearings, static_load=None, length_scale=1e-5,
                 time_scale=1e-3):
        self.rotor = rotor
        self.bearings = list(bearings)
        self.n = int(np.asarray(rotor.M).shape[0])
        self.static_load = (np.zeros(self.n) if static_load is None
                            else np.asarray(static_load, float).ravel())
        self.length_scale, self.time_scale = float(length_scale), float(time_scale)
        T = getattr(rotor, "T", None)
        self.T = np.eye(self.n) if T is None else np.asarray(T, float)
        self.master_dofs = (np.arange(self.n) if T is None
                            else np.asarray(rotor.master_dofs, int))

    # ------------------------------------------------------------------ layout
    def coordinate_names(self) -> list[str]:
        """``rotor.node5.x`` for physical coordinates, ``rotor.mode0`` for modal ones."""
        return coordinate_names(self.master_dofs, self.n)

    def state_names(self, oscillator=False) -> list[str]:
        names = self.coordinate_names()
        names = names + [s + "_dot" for s in names]
        return names + (["oscillator.sin", "oscillator.cos"] if oscillator else [])

    def journal_rows(self, node) -> np.ndarray:
        """(2, n) rows of T giving the (x, y) displacement of a rotor node."""
        return self.T[[N_DOF_NODE * node, N_DOF_NODE * node + 1]]

    def output_matrix(self, names, oscillator=False):
        """(n_out, n_state) matrix mapping the state to named outputs in m.

        names: ``bearing.<name>.x``/``.y`` or ``rotor.node<k>.x``/``.y``."""
        n_state = 2 * self.n + (2 if oscillator else 0)
        out = np.zeros((len(names), n_state))
        for i, nm in enumerate(names):
            node, axis = output_node(nm, self.bearings)
            out[i, :self.n] = self.journal_rows(node)[axis]
        return out * self.length_scale

    def state_scale(self, oscillator=False) -> np.ndarray:
        """SI value of one unit of each state (m, m/s, 1)."""
        s = np.r_[np.full(self.n, self.length_scale),
                  np.full(self.n, self.length_scale / self.time_scale)]
        return np.r_[s, [1.0, 1.0]] if oscillator else s

    # ------------------------------------------------------------------ model
    def _bearing_matrices(self, speed, s, c, delta):
        """Generalised K_b(t), C_b(t) (n, n) SX in SI."""
        Kb, Cb = ca.SX(self.n, self.n), ca.SX(self.n, self.n)
        for b in self.bearings:
            K0, C0 = b.table.symbolic(speed, b.name)
            mod = b.modulation
            fk = ca.SX(2, 2)
            fc = ca.SX(2, 2)
            for i in range(2):
                for j in range(2):
                    fk[i, j] = 1 + delta * mod.delta_k[i, j] * harmonic(s, c, mod.phase_k[i, j])
                    fc[i, j] = 1 + delta * mod.delta_c[i, j] * harmonic(s, c, mod.phase_c[i, j])
            Tb = ca.DM(self.journal_rows(b.node))
            Kb += Tb.T @ (K0 * fk) @ Tb
            Cb += Tb.T @ (C0 * fc) @ Tb
        return Kb, Cb

    def _rhs(self, y, p, s, c, extra=None):
        """dy/dtau (2n,) of the rotor states for modulation phase (s, c); extra: an
        added generalised force (n,) N (SX), e.g. the unbalance."""
        n, L, tr = self.n, self.length_scale, self.time_scale
        speed, delta = p[0], p[2]
        M, K, C, G = (np.asarray(getattr(self.rotor, a), float) for a in ("M", "K", "C", "G"))
        Kb, Cb = self._bearing_matrices(speed, s, c, delta)
        x, v = y[:n], y[n:2 * n]
        force = ca.DM(self.static_load * tr ** 2 / L) \
            - (ca.DM(K) + Kb) @ x * tr ** 2 \
            - (ca.DM(C) + speed * ca.DM(G) + Cb) @ v * tr
        if extra is not None:
            force = force + extra * (tr ** 2 / L)
        return ca.vertcat(v, ca.DM(np.linalg.inv(M)) @ force)

    def forced(self) -> dict:
        """Forced form: {t, y, p, rhs, period, state_names, param_names}; t is the
        dimensionless time, period ``2 pi / (Omega_ex t_ref)`` (dimensionless)."""
        t = ca.SX.sym("t")
        y = ca.SX.sym("y", 2 * self.n)
        p = ca.SX.sym("p", 3)
        w = p[1] * self.time_scale
        rhs = self._rhs(y, p, ca.sin(w * t), ca.cos(w * t))
        return {"t": t, "y": y, "p": p, "rhs": rhs, "period": 2 * ca.pi / w,
                "state_names": self.state_names(), "param_names": list(PARAM_NAMES)}

    def oscillator(self) -> dict:
        """Oscillator form (thesis 2.5.1-2.5.2): {y, p, rhs, state_names, param_names},
        autonomous; the last two states are the oscillator's (sin, cos)."""
        y = ca.SX.sym("y", 2 * self.n + 2)
        p = ca.SX.sym("p", 3)
        xs, xc = y[2 * self.n], y[2 * self.n + 1]
        ds, dc = oscillator_rhs(xs, xc, p[1] * self.time_scale)
        rhs = ca.vertcat(self._rhs(y[:2 * self.n], p, xs, xc), ds, dc)
        return {"y": y, "p": p, "rhs": rhs, "state_names": self.state_names(True),
                "param_names": list(PARAM_NAMES)}

    def phases(self, unbalance=None) -> dict:
        """Quasi-periodic form: {theta1, theta2, y, p, rhs, state_names, param_names}.

        theta1: the unbalance phase (Omega t), theta2: the modulation phase (Omega_ex t);
        unbalance: (n,) complex generalised unbalance per unit speed squared (kg m,
        ``T^T modal.unbalance_force``), the force ``Omega^2 Re(f exp(i theta1))`` N;
        None: none. In the model's time tau the phases turn at Omega t_ref and
        Omega_ex t_ref."""
        th1, th2 = ca.SX.sym("theta1"), ca.SX.sym("theta2")
        y = ca.SX.sym("y", 2 * self.n)
        p = ca.SX.sym("p", 3)
        extra = None
        if unbalance is not None:
            f = np.asarray(unbalance, complex).ravel()
            extra = p[0] ** 2 * (ca.DM(f.real) * ca.cos(th1) - ca.DM(f.imag) * ca.sin(th1))
        rhs = self._rhs(y, p, ca.sin(th2), ca.cos(th2), extra)
        return {"theta1": th1, "theta2": th2, "y": y, "p": p, "rhs": rhs,
                "state_names": self.state_names(), "param_names": list(PARAM_NAMES)}

    def bearing_matrices(self) -> ca.Function:
        """CasADi Function (speed rad/s, s, c, delta) -> (K_b, C_b) (n, n) SI: the
        generalised bearing stiffness and damping at modulation phase (s, c) =
        (sin, cos)(Omega_ex t)."""
        sym = [ca.SX.sym(k) for k in ("speed", "s", "c", "delta")]
        Kb, Cb = self._bearing_matrices(*sym)
        return ca.Function("bearing_matrices", sym, [Kb, Cb])

    def static_state(self, speed) -> np.ndarray:
        """(2n,) state of the unexcited static deflection under the load at ``speed``."""
        Kb = np.zeros((self.n, self.n))
        for b in self.bearings:
            K0, _ = b.table.at(speed)
            Tb = self.journal_rows(b.node)
            Kb += Tb.T @ K0 @ Tb
        q = np.linalg.solve(np.asarray(self.rotor.K) + Kb, self.static_load)
        return np.r_[q / self.length_scale, np.zeros(self.n)]

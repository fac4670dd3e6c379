"""The adapter from a case to the torus engine: the ring-excited rotor with unbalance as an
``OdeProblem`` with two phases (docs/numerics.md, "The rotor's invariant tori").

theta1 is the unbalance phase, turning at the rotor speed Omega (the continuation
parameter ``speed``); theta2 the excitation phase, turning at Omega_ex (parameter
``excitation_frequency``). Both models run in a scaled time tau = t / t_ref
(``time_scale`` t_ref s per unit): the engine's frequencies are the pairs
``("speed", t_ref)`` and ``("excitation_frequency", t_ref)``, and its exponents (per unit
tau) are divided by t_ref to give 1/s.

- ``model: linear``: the rotor on the linear-approach coefficient tables modulated by
  ``1 + delta r sin(theta2 + psi)`` (models/linear_excited.py, ``phases``), plus the
  unbalance force ``m e Omega^2 (cos(theta1 + phase), sin(theta1 + phase))`` at its node
  (the convention of ``modal.unbalance_force``, thesis 2.4.37), generalised by ``T^T``.
- ``model: nonlinear``: the rotor on the transient GFB models whose foil base the rings
  move (analysis/periodic/model.py ``NonlinearExcited``), the ring phase theta2 and the
  unbalance angle theta1 (``RotorBearingSystem.expressions(unbalance_phase=)``).

Parameters (SI): ``speed`` rad/s, ``excitation_frequency`` rad/s, ``delta`` (-).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from gfb_casadi.analysis import modal
from gfb_casadi.analysis.periodic import model as periodic_model
from gfb_casadi.case import build
from gfb_casadi.continuation import OdeProblem
from gfb_casadi.models.linear_excited import PARAM_NAMES


def torus_data(ctx, spec, log=None) -> dict:
    """Picklable description of the case's excited rotor with its unbalance: the
    periodic adapter's ``model_data`` (linear) or ``nonlinear_model_data``, plus
    ``unbalances`` [(node, m e kg m, phase rad)] (full-model nodes) and ``unbalance``
    (n,) complex: ``T^T`` of ``modal.unbalance_force`` (kg m, force per Omega^2)."""
    rotor = ctx.rotor()
    unb = build.unbalances(spec, rotor)
    if not unb:
        raise ValueError(f"{spec.name}: no unbalance (give unbalances or iso_grade)")
    if spec.model == "linear":
        data = periodic_model.model_data(ctx, spec, log, earlier=ctx.results)
    else:
        data = periodic_model.nonlinear_model_data(ctx, spec, log)
    f = modal.unbalance_force(rotor.ndof, unb)
    data["unbalance"] = f if data["T"] is None else np.asarray(data["T"]).T @ f
    data["unbalances"] = [(int(u[0]), float(u[1]), float(u[2])) for u in unb]
    return data


class TorusModel:
    """The excited rotor with unbalance of a ``torus_data`` dict.

    excited: the periodic adapter's model (LinearExcitedRotor or NonlinearExcited);
    time_scale: t_ref (s per unit of model time); n_state; kind: "linear" or
    "nonlinear"."""

    def __init__(self, data: dict):
        self.data = data
        self.kind = data.get("kind", "linear")
        self.excited = periodic_model.build_model(data)
        self.time_scale = float(self.excited.time_scale)

    def frequencies(self) -> tuple:
        """The engine's frequency spec: (("speed", t_ref), ("excitation_frequency", t_ref))."""
        return (("speed", self.time_scale), ("excitation_frequency", self.time_scale))

    def problem(self, name="rotor_torus", compile=True, max_speed=2000.0) -> OdeProblem:
        """The OdeProblem with ``phases=(theta1, theta2)`` in the parameters PARAM_NAMES.

        Nonlinear model: its torus stability by fixed Radau IIA steps (the gas film is
        stiff: its eigenvalues reach -290 per unit tau on the thesis rotor, which bounds
        an explicit method's step) of at most 0.35 / (t_ref max(max_speed, 2000 rad/s))
        (a third of a radian of the unbalance phase or of a 2000 rad/s mode per step:
        on the thesis rotor the leading exponent moves by 3e-3 1/s when it is halved)."""
        if self.kind == "linear":
            e = self.excited.phases(self.data["unbalance"])
            th1, th2, y, p, rhs = (e[k] for k in ("theta1", "theta2", "y", "p", "rhs"))
            names = e["state_names"]
        else:
            sys_ = self.excited.system
            th1, th2 = ca.SX.sym("theta1"), ca.SX.sym("theta2")
            y, p = ca.SX.sym("y", sys_.n_state), ca.SX.sym("p", 3)
            lam = sys_.time_scale                          # 1/s
            psys = ca.vertcat(p[0] / lam, 0, 1, 1, p[1] / lam, p[2])
            rhs, _ = sys_.expressions(ca.SX(0), y, psys, phase=(ca.sin(th2), ca.cos(th2)),
                                      unbalance_phase=th1)
            names = list(sys_.state_names)
        units = [periodic_model.PARAM_UNITS[k] for k in PARAM_NAMES]
        prob = OdeProblem(rhs, y, p, phases=(th1, th2), param_names=list(PARAM_NAMES),
                          state_names=names, param_units=units,
                          name=f"{name}_{self.kind}", compile=compile)
        if self.kind == "nonlinear":
            prob.torus_stability_options = {
                "method": "radau",
                "max_step": 0.35 / (self.time_scale * max(float(max_speed), 2000.0))}
        return prob

    def section_points(self, harmonics):
        """theta1 points of the stability's section: the engine default (linear) or
        2 h1 + 3 (nonlinear: each costs a (2n, 2n) solve per step)."""
        return None if self.kind == "linear" else 2 * int(harmonics[0]) + 3

    @property
    def n_state(self) -> int:
        return len(self.excited.state_scale())

    def static_state(self, speed) -> np.ndarray:
        """(n_state,) the unexcited static state (gravity only) at ``speed`` rad/s."""
        return self.excited.static_state(speed)

    def output_matrix(self, names) -> np.ndarray:
        """(n_out, n_state): state -> outputs in m."""
        return self.excited.output_matrix(names)

    def state_scale(self) -> np.ndarray:
        """(n_state,) SI value of one unit of each state."""
        return np.asarray(self.excited.state_scale())

    def params(self, speed, excitation_frequency, delta) -> dict:
        return {"speed": float(speed), "excitation_frequency": float(excitation_frequency),
                "delta": float(delta)}

"""The schema of the `quasi_periodic` analysis (registered in :mod:`.analyses`)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gfb_casadi.case.checks import CaseError, join

from . import key
from .analyses import (PERIODIC_MODELS, AnalysisSpec, ModulationSource, _either, _only,
                       _SystemKeys, _UnbalanceKeys, _unbalance_rules, excited_model_rules)
from .limits import MAX_MODES, MAX_SPEEDS, cost_error
from gfb_casadi.models.bearings.foil.options import FOIL_TABLE_POINTS

MAX_HARMONICS = (20, 40)        # h1 (unbalance phase), h2 (excitation phase)
MAX_TORUS_COEFFICIENTS = 2000   # (2 h1 + 1)(2 h2 + 1) per state
MAX_TORUS_UNKNOWNS = 150_000    # n_state (2 h1 + 1)(2 h2 + 1) (checked when n is known)
MAX_TORUS_STEPS = 10_000
MAX_DELTAS = 20
DEFAULT_HARMONICS = {"linear": (1, 8), "nonlinear": (2, 2)}
DEFAULT_DELTAS = (0.0, 0.3)


def check_unknowns(path, n_state, harmonics):
    """The torus's real unknowns n_state (2 h1 + 1)(2 h2 + 1) against the cap."""
    h1, h2 = harmonics
    n = n_state * (2 * h1 + 1) * (2 * h2 + 1)
    if n > MAX_TORUS_UNKNOWNS:
        raise cost_error(join(path, "harmonics"), f"harmonics [{h1}, {h2}] on {n_state} "
                         f"states = {n} unknowns", "a sparse Newton system of that size "
                         "per step", f"{MAX_TORUS_UNKNOWNS} unknowns")


@dataclass(frozen=True)
class QuasiPeriodicSpec(_SystemKeys, _UnbalanceKeys, AnalysisSpec):
    """`quasi_periodic`: the quasi-periodic response of the unbalanced, parametrically
    excited rotor (unbalance at the rotor speed Omega, ring excitation at Omega_ex): an
    invariant 2-torus by 2-D harmonic balance, continued in rotor speed, with its
    stability (the stroboscopic map) and the modal energy exchange of the critical mode
    and the mode coupled to it whose frequency gap is nearest Omega_ex; one branch per
    delta. Give `unbalances` or
    `iso_grade` with `service_speed` and `node` (required). `model: linear`: the
    linear-approach coefficients modulated as in `continuation`; `model: nonlinear`: the
    transient GFB models whose foil base the rings move (delta: the rings' dh/c)."""
    model: str = key("choice", "linear", doc="`linear` (tabulated coefficients, "
                     "modulated) or `nonlinear` (transient GFB models with rings)",
                     choices=PERIODIC_MODELS)
    speed_range: tuple = key("range", unit="rad/s", doc="`[low, high]`: continuation "
                             "range (from low) and range of the coefficient tables")
    excitation_frequency: float = key("num", unit="rad/s", doc="ring excitation "
                                      "frequency Omega_ex", gt=0)
    deltas: tuple | None = key("nums", None, "-", "amplitude ratios, a branch each (0: "
                               "without excitation)", default_doc=str(list(DEFAULT_DELTAS)),
                               ge=0, max_items=MAX_DELTAS)
    delta: float | None = key("num", None, "-", "one amplitude ratio (instead of deltas)",
                              default_doc="none", ge=0)
    harmonics: tuple | None = key("nums", None, "-", "`[h1, h2]`: Fourier harmonics in "
                                  "the unbalance phase and in the excitation phase",
                                  default_doc="linear [1, 8], nonlinear [2, 2]", ge=0,
                                  max_items=2)
    outputs: tuple | None = key("outputs", None, "", "`bearing.<name>.x|y` or "
                                "`rotor.node<k>.x|y`: max and min over the torus and the "
                                "stroboscopic section stored per point (m)",
                                default_doc="bearing.<first>.x, .y", max_items=20)
    ds: float = key("num", 100.0, "rad/s", "first continuation step (adapts up to 10 ds)",
                    gt=0)
    max_steps: int = key("int", 200, "-", "most points per branch", ge=1,
                         le=MAX_TORUS_STEPS)
    modes: int = key("int", 8, "-", "lowest modes of the unexcited rotor searched for the "
                     "interacting pair (energy exchange, `model: linear`)", ge=2,
                     le=MAX_MODES)
    section_points: int = key("int", 64, "-", "points of the stored stroboscopic section "
                              "(theta2 = 0) per output", ge=8, le=4096)
    table_points: int = key("int", FOIL_TABLE_POINTS, "-", "`model: linear` only: speeds "
                            "of each foil bearing's coefficient table", ge=1, le=MAX_SPEEDS)
    modulation: dict | None = key(
        "modulation", None, "-, rad", "`model: linear` only: `{delta_k, delta_c, phase_k, "
        "phase_c}` as in `continuation`", default_doc="1, 0")
    modulation_from: ModulationSource | None = key(
        "block", None, doc="`model: linear` only, instead of modulation: as in "
        "`continuation`", spec=ModulationSource, default_doc="none")

    @classmethod
    def finish(cls, v, given, path, env):
        _unbalance_rules(given, path, required=True)
        _either(given, path, "deltas", "delta")
        _either(given, path, "modulation", "modulation_from")
        if v["model"] == "nonlinear":
            _only(given, path, ("modulation", "modulation_from", "table_points"),
                  "model linear")
        else:
            _only(given, path, ("bearing_model", "foil_damping_frequency"),
                  "model nonlinear")
        h = v["harmonics"]
        if h is None:
            h = DEFAULT_HARMONICS[v["model"]]
        if len(h) != 2 or any(float(x) != int(x) for x in h):
            raise CaseError(join(path, "harmonics"), f"must be two integers [h1, h2], got "
                            f"{list(h)}")
        h = tuple(int(x) for x in h)
        for i, (hi, cap) in enumerate(zip(h, MAX_HARMONICS)):
            if hi > cap or (i == 0 and hi < 1):
                raise CaseError(join(path, "harmonics"), f"h{i + 1} = {hi} outside "
                                f"[{1 - i}, {cap}]")
        if (2 * h[0] + 1) * (2 * h[1] + 1) > MAX_TORUS_COEFFICIENTS:
            raise cost_error(join(path, "harmonics"), f"harmonics {list(h)}: "
                             f"{(2 * h[0] + 1) * (2 * h[1] + 1)} coefficients per state",
                             "a dense block of their square per Jacobian entry",
                             f"{MAX_TORUS_COEFFICIENTS} coefficients per state")
        v["harmonics"] = h
        lo, hi_speed = v["speed_range"]
        if lo <= 0:
            raise CaseError(join(path, "speed_range"), "the rotor speed must be > 0 (the "
                            "unbalance phase turns at it)")
        on_rotor = [b.name for b in env.bearings if b.node is not None]
        if v["outputs"] is None and on_rotor:
            v["outputs"] = (f"bearing.{on_rotor[0]}.x", f"bearing.{on_rotor[0]}.y")
        excited_model_rules(v, env, path)
        return v

    @property
    def delta_values(self) -> np.ndarray:
        """(n_delta,) the amplitude ratios: deltas, [delta], or [0, 0.3]."""
        if self.deltas is not None:
            return np.asarray(self.deltas, float)
        return np.array(DEFAULT_DELTAS if self.delta is None else [self.delta], float)

"""Every analysis has `name` (unique; names its HDF5 group) and `type`; they run in the
order listed. The rotor analyses run on the rotor with all its bearings (linear and foil)
and use the rotor's `reduction` when it has one. A key given as `null` takes its default.
"""
# The schema of the `analyses` list, one block class per type (the docstring above is
# the README's text).
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gfb_casadi.case.checks import CaseError, join
from gfb_casadi.models.bearings.foil.options import FOIL_TABLE_POINTS

from . import key
from .limits import (MAX_MODES, MAX_NODES, MAX_NTST, MAX_PHASES, MAX_REVOLUTIONS,
                     MAX_SPEEDS, MAX_STEPS, check_branches, check_time_points)
from .whirl import WhirlKeys as _WhirlKeys
from .whirl import whirl_rules as _whirl_rules


def _either(given, path, a, b):
    if a in given and b in given:
        raise CaseError(join(path, b), f"give either {a} or {b}, not both")


def _only(given, path, keys, condition):
    for k in keys:
        if k in given:
            raise CaseError(join(path, k), f"only with {condition}")


def _need(given, path, keys, condition):
    for k in keys:
        if k not in given:
            raise CaseError(join(path, k), f"required key missing ({condition})")


def _foil_bearings(env, names=None):
    """The case's foil bearings (those named, or all on the rotor)."""
    return [b for b in env.bearings if b.type == "foil"
            and (b.name in names if names is not None else b.node is not None)]


def _linear_approach_meshes(env, path, names=None):
    """The linear approach (thesis 2.2) needs n_theta >= 12 and n_z >= 4."""
    for b in _foil_bearings(env, names):
        if b.mesh.n_theta < 12 or b.mesh.n_z < 4:
            raise CaseError(path, f"bearing '{b.name}': the linear-approach coefficients "
                            f"this analysis uses need mesh n_theta >= 12 and n_z >= 4, got "
                            f"{b.mesh.n_theta} x {b.mesh.n_z}")


def _static_loads(env, path):
    """Foil bearings on a rotor take their static reactions as load: two bearing nodes."""
    nodes = {b.node for b in env.bearings if b.node is not None}
    if _foil_bearings(env) and len(nodes) < 2:
        raise CaseError(path, "a rotor on foil bearings needs bearings at two or more "
                              "nodes (their static reactions are the foil bearings' loads)")


def _unbalance_rules(given, path, required: bool):
    """`unbalances` or `iso_grade` with `service_speed` and `node` (one form is needed
    when ``required``)."""
    _either(given, path, "unbalances", "iso_grade")
    if "iso_grade" in given:
        _need(given, path, ("service_speed", "node"), "with iso_grade")
    else:
        if required and "unbalances" not in given:
            raise CaseError(join(path, "unbalances"), "give either unbalances or iso_grade "
                                                      "with service_speed and node")
        _only(given, path, ("service_speed", "node"), "iso_grade")


# ---------------------------------------------------------------- nested blocks
@dataclass(frozen=True)
class UnbalanceMass:
    """One unbalance (`unbalances[j]`)."""
    node: int = key("node", doc="node of the unbalance")
    mass_eccentricity: float = key("num", unit="kg m", doc="mass times eccentricity", ge=0)
    phase: float = key("num", 0.0, "rad", "angular position")


@dataclass(frozen=True)
class ModulationSource:
    """`modulation_from`: the ratios and phases of a `coefficients_excited` analysis
    listed earlier in the case, at its nearest journal speed and excitation frequency."""
    analysis: str = key("analysis", doc="name of the coefficients_excited analysis",
                        ref="coefficients_excited")
    speed: float = key("num", unit="rad/s", doc="journal speed to take them at", gt=0)
    excitation_frequency: float = key("num", unit="rad/s", doc="Omega_ex to take them at",
                                      gt=0)


@dataclass(frozen=True)
class Displacement:
    """`initial_displacement`: added to the equilibrium (least squares in the rotor
    coordinates)."""
    node: int | None = key("node", None, doc="node displaced",
                           default_doc="the first output node")
    x: float = key("num", 0.0, "m", "horizontal displacement")
    y: float = key("num", 0.0, "m", "vertical displacement")


# ---------------------------------------------------------------- shared keys
@dataclass(frozen=True)
class AnalysisSpec:
    name: str = key("name", doc="unique name of the analysis; names its HDF5 group")
    type: str = key("label", doc="analysis type (the table above)")


@dataclass(frozen=True)
class _UnbalanceKeys:
    unbalances: tuple | None = key("blocks", None, doc="unbalances: `node`, "
                                   "`mass_eccentricity` (kg m), `phase` (rad)",
                                   spec=UnbalanceMass, default_doc="none", max_items=100)
    iso_grade: float | None = key("num", None, "mm/s", "ISO 1940 balance grade G at "
                                  "`node`: `U = m_rotor G / service_speed`, phase 0",
                                  default_doc="none", gt=0)
    service_speed: float | None = key("num", None, "rad/s", "maximum service speed of "
                                      "the ISO grade", gt=0)
    node: int | None = key("node", None, doc="node of the ISO-grade unbalance")


@dataclass(frozen=True)
class _SystemKeys:
    bearing_model: str = key("choice", "reduced", doc="foil bearings' transient model: "
                             "`reduced` (Galerkin in z with `axial_shape`, thesis 2.1) or "
                             "`full` (2-D film on half the bearing)",
                             choices=("reduced", "full"))
    foil_damping_frequency: float | None = key(
        "num", None, "rad/s", "fixed frequency nu of the foil loss factor's viscous "
        "equivalent `c_f = eta k_f / nu`", default_doc="synchronous (nu = Omega)", gt=0)


# ---------------------------------------------------------------- rotor analyses
@dataclass(frozen=True)
class ModalSpec(_WhirlKeys, AnalysisSpec):
    """`modal`: eigenvalues, damped natural frequencies, log decrements, whirl and mode
    shapes of the rotor on its bearings at given speeds (thesis 3.1)."""
    speeds: tuple = key("nums", unit="rad/s", doc="rotor speeds", ge=0, max_items=MAX_SPEEDS)
    modes: int = key("int", 6, "-", "modes reported per speed", ge=1, le=MAX_MODES)

    @classmethod
    def finish(cls, v, given, path, env):
        _linear_approach_meshes(env, path)
        _static_loads(env, path)
        _whirl_rules(v, given, path)
        return v


@dataclass(frozen=True)
class CampbellSpec(_WhirlKeys, AnalysisSpec):
    """`campbell`: the Campbell diagram, critical speeds and threshold speed of
    instability (thesis 3.1)."""
    speed_range: tuple = key("range", unit="rad/s", doc="`[low, high]`")
    n_speeds: int = key("int", 50, "-", "evenly spaced speeds", ge=2, le=MAX_SPEEDS)
    modes: int = key("int", 6, "-", "modes per speed", ge=1, le=MAX_MODES)

    finish = ModalSpec.finish


@dataclass(frozen=True)
class UnbalanceSpec(_UnbalanceKeys, AnalysisSpec):
    """`unbalance`: the synchronous unbalance response (thesis 2.4.38); give
    `unbalances` or `iso_grade` with `service_speed` and `node`."""
    speed_range: tuple = key("range", unit="rad/s", doc="`[low, high]`")
    n_speeds: int = key("int", 100, "-", "evenly spaced speeds", ge=2, le=MAX_SPEEDS)
    output_nodes: tuple | None = key("nodes", None, doc="nodes whose response is stored",
                                     default_doc="the unbalance nodes", max_items=MAX_NODES)

    @classmethod
    def finish(cls, v, given, path, env):
        ModalSpec.finish(v, given, path, env)
        _unbalance_rules(given, path, required=True)
        if v["output_nodes"] is None:
            nodes = {u.node for u in v["unbalances"]} if v["unbalances"] else {v["node"]}
            v["output_nodes"] = tuple(sorted(nodes))
        return v


# ---------------------------------------------------------------- bearing analyses
@dataclass(frozen=True)
class _LoadKeys:
    bearing: str = key("bearing", doc="a foil bearing")
    load: float | None = key("num", None, "-", "`W / (p0 R^2)`",
                             default_doc="the static reaction", gt=0)
    load_newton: float | None = key("num", None, "N", "the load in newtons (instead of "
                                    "load)", gt=0)
    bearing_numbers: tuple | None = key("nums", None, "-", "`Lambda = 6 mu Omega R^2 / "
                                        "(p0 c^2)`; or speeds", gt=0, max_items=MAX_SPEEDS)
    speeds: tuple | None = key("nums", None, "rad/s", "journal speeds; or bearing_numbers",
                               gt=0, max_items=MAX_SPEEDS)
    whirl_ratio: float = key("num", 1.0, "-", "whirl frequency / rotor speed, not 0 "
                             "(negative: backward whirl)")

    @classmethod
    def finish(cls, v, given, path, env):
        _either(given, path, "load", "load_newton")
        bearing = next(b for b in env.bearings if b.name == v["bearing"])
        if "load" not in given and "load_newton" not in given and (
                env.n_node is None or bearing.node is None):
            raise CaseError(join(path, "load"), "required key missing (give load or "
                            "load_newton; only a bearing on a rotor takes its static "
                            "reaction)")
        if ("bearing_numbers" in given) == ("speeds" in given):
            raise CaseError(join(path, "bearing_numbers"), "give exactly one of "
                                                           "bearing_numbers, speeds")
        if v["whirl_ratio"] == 0.0:
            raise CaseError(join(path, "whirl_ratio"), "must not be 0 (the damping is "
                                                       "the force per whirl velocity)")
        _linear_approach_meshes(env, path, [v["bearing"]])
        if bearing.node is not None and "load" not in given and "load_newton" not in given:
            _static_loads(env, path)
        return v


@dataclass(frozen=True)
class CoefficientsSpec(_LoadKeys, AnalysisSpec):
    """`coefficients`: equilibrium and the 8 dynamic coefficients of a foil bearing (linear
    approach, thesis 2.2) over bearing numbers or speeds; on a rotor the load defaults to
    the bearing's static reaction."""
    compliances: tuple | None = key("nums", None, "-", "foil compliances to sweep",
                                    default_doc="the bearing's own", ge=0, max_items=1000)


@dataclass(frozen=True)
class CoefficientsExcitedSpec(_LoadKeys, AnalysisSpec):
    """`coefficients_excited`: as `coefficients`, over one period of the ring's
    deformation (thesis 2.3), with each coefficient's mean, amplitude ratio and phase
    (the bearing needs a `ring`)."""
    excitation_frequencies: tuple = key("nums", unit="rad/s", doc="Omega_ex of the ring "
                                        "load", gt=0, max_items=1000)
    dh_over_clearance: float = key("num", unit="-", doc="ring deformation amplitude dh "
                                   "of (2.3.4) over the clearance", ge=0, lt=1)
    n_phase: int = key("int", 24, "-", "phases over one ring period", ge=2, le=MAX_PHASES)

    @classmethod
    def finish(cls, v, given, path, env):
        super().finish(v, given, path, env)
        if next(b for b in env.bearings if b.name == v["bearing"]).ring is None:
            raise CaseError(join(path, "bearing"), f"bearing '{v['bearing']}' needs a "
                                                   "'ring' block (thesis 2.3)")
        return v


# ---------------------------------------------------------------- nonlinear analyses
@dataclass(frozen=True)
class EquilibriumSpec(_SystemKeys, AnalysisSpec):
    """`equilibrium`: static equilibrium of the nonlinear rotor-GFB system and its
    linearisation (thesis 2.1, Fig 4.1.4c)."""
    speeds: tuple = key("nums", unit="rad/s", doc="Newton from the rigid-support guess, "
                        "then from the previous speed's equilibrium", ge=0,
                        max_items=MAX_SPEEDS)
    modes: int = key("int", 6, "-", "rotor modes reported per speed", ge=1, le=MAX_MODES)
    whirl_frequencies: tuple | None = key("nums", None, "rad/s", "whirl frequencies of "
                                          "the foil bearings' K, C from the linearised "
                                          "transient model", default_doc="synchronous",
                                          gt=0, max_items=1000)
    compare_linear: bool = key("bool", False, doc="also modal analysis of the full and of "
                               "the reduced rotor on the bearings' linear coefficients "
                               "(Fig 4.1.4c)")
    rotor_fraction: float = key("num", 0.4, "-", "eigenvectors with at least this share "
                                "in the rotor coordinates are rotor modes", ge=0, le=1)

    @classmethod
    def finish(cls, v, given, path, env):
        _static_loads(env, path)
        if v["compare_linear"]:
            _linear_approach_meshes(env, path)
        return v


TRANSIENT_MODES = ("run_up", "constant_speed", "initial_value")


@dataclass(frozen=True)
class TransientSpec(_SystemKeys, _UnbalanceKeys, AnalysisSpec):
    """`transient`: time integration of the nonlinear system from its static equilibrium:
    run-up, constant speed or free motion (thesis 3.2, Fig 4.1.4a,b)."""
    mode: str = key("choice", "run_up", doc="`run_up` (constant acceleration), "
                    "`constant_speed`, `initial_value` (free motion from a displaced "
                    "equilibrium, unbalance off)", choices=TRANSIENT_MODES)
    speed_range: tuple | None = key("range", None, "rad/s", "`[low, high]` of the run-up "
                                    "(run_up only)", default_doc="req for run_up")
    acceleration: float | None = key("num", None, "rad/s^2", "run-up acceleration "
                                     "(run_up only)", default_doc="req for run_up", gt=0)
    speed: float | None = key("num", None, "rad/s", "speed (constant_speed, "
                              "initial_value)", default_doc="req otherwise", gt=0)
    revolutions: int = key("int", 50, "-", "shaft revolutions simulated (constant_speed, "
                           "initial_value)", ge=1, le=MAX_REVOLUTIONS)
    initial_displacement: Displacement | None = key(
        "block", None, doc="initial_value only: `{node, x, y}` (m) added to the "
        "equilibrium", spec=Displacement, default_doc="none")
    output_nodes: tuple | None = key("nodes", None, doc="nodes whose x, y are stored",
                                     default_doc="the bearing nodes", max_items=MAX_NODES)
    samples_per_revolution: int = key("int", 32, "-", "output points per shaft "
                                      "revolution", ge=2, le=10_000)
    method: str = key("choice", "cvodes", doc="`cvodes` (CasADi's BDF on the generated C "
                      "and Jacobian, fastest), `BDF` or `Radau` (scipy, generated sparse "
                      "Jacobian)", choices=("cvodes", "BDF", "Radau"))
    rtol: float = key("num", 1e-6, "-", "relative tolerance on the dimensionless states",
                      gt=0)
    atol: float = key("num", 1e-8, "-", "absolute tolerance on the dimensionless states",
                      gt=0)
    compare_linear: bool = key("bool", False, doc="with an unbalance: also the linear "
                               "unbalance response of the full and of the reduced rotor "
                               "on the bearings' linear coefficients (Fig 4.1.4a,b)")

    @classmethod
    def finish(cls, v, given, path, env):
        mode = v["mode"]
        if mode == "run_up":
            _need(given, path, ("speed_range", "acceleration"), "with mode run_up")
            _only(given, path, ("speed", "revolutions"), "mode constant_speed or "
                                                         "initial_value")
        else:
            _need(given, path, ("speed",), f"with mode {mode}")
            _only(given, path, ("speed_range", "acceleration"), "mode run_up")
        if mode != "initial_value":
            _only(given, path, ("initial_displacement",), "mode initial_value")
        _unbalance_rules(given, path, required=False)
        _static_loads(env, path)
        if v["compare_linear"]:
            _linear_approach_meshes(env, path)
        if mode == "run_up":                       # revolutions of the run-up
            lo, hi = v["speed_range"]
            revolutions = (hi ** 2 - lo ** 2) / (4 * math.pi * v["acceleration"])
        else:
            revolutions = v["revolutions"]
        check_time_points(path, revolutions, v["samples_per_revolution"])
        return v


def excited_model_rules(v, env, path):
    """What the excited rotor's ``model`` needs of the case: static loads; ``linear``,
    the linear-approach meshes; ``nonlinear``, a foil bearing with a ring on the rotor."""
    _static_loads(env, path)
    if v["model"] == "linear":
        _linear_approach_meshes(env, path)
    elif not any(b.ring is not None for b in _foil_bearings(env)):
        raise CaseError(join(path, "model"), "model: nonlinear needs a foil bearing "
                        "with a ring block on the rotor (bearings[i].ring)")


PERIODIC_MODELS = ("linear", "nonlinear")
DEFAULT_DELTA = 0.3


@dataclass(frozen=True)
class _PeriodicKeys(AnalysisSpec):
    model: str = key("choice", "linear", doc="`linear` (the linear approach: tabulated "
                     "coefficients, modulated) or `nonlinear` (the transient GFB models "
                     "whose foil base the rings move)", choices=PERIODIC_MODELS)
    form: str = key("choice", "forced", doc="`forced` (explicit time) or `oscillator` "
                    "(the thesis's autonomising oscillator, 2.5.2)",
                    choices=("forced", "oscillator"))
    speed_range: tuple = key("range", unit="rad/s", doc="`[low, high]`: continuation "
                             "range and range of the coefficient tables")
    excitation_frequencies: tuple | None = key(
        "nums", None, "rad/s", "excitation frequencies Omega_ex; or the next two",
        default_doc="req, or the range", gt=0, max_items=1000)
    excitation_frequency_range: tuple | None = key(
        "range", None, "rad/s", "`[a, b]` (0 < a < b) of evenly spaced frequencies",
        default_doc="none", gt=0)
    n_excitation_frequencies: int = key("int", 25, "-", "their number (with "
                                        "excitation_frequency_range)", ge=1, le=1000)
    deltas: tuple | None = key("nums", None, "-", "amplitude ratios delta (`model: "
                               "nonlinear`: each ring's dh/c of (2.3.4))",
                               default_doc=f"[{DEFAULT_DELTA}]", max_items=100)
    delta: float | None = key("num", None, "-", "one amplitude ratio (instead of deltas)",
                              default_doc="none")
    modulation: dict | None = key(
        "modulation", None, "-, rad", "`model: linear` only: `{delta_k, delta_c, phase_k, "
        "phase_c}`: relative ratio r and phase psi of K and of C, each a number or a 2x2 "
        "matrix; the same mapping under a bearing's name applies to that bearing only",
        default_doc="1, 0")
    modulation_from: ModulationSource | None = key(
        "block", None, doc="`model: linear` only, instead of modulation: `{analysis, "
        "speed, excitation_frequency}` of a coefficients_excited analysis; use with "
        "`deltas: [1.0]`", spec=ModulationSource, default_doc="none")
    outputs: tuple | None = key("outputs", None, "", "`bearing.<name>.x|y` or "
                                "`rotor.node<k>.x|y`: max and min over the period stored "
                                "per point (m)", default_doc="bearing.<first>.x",
                                max_items=100)
    ds: float = key("num", 100.0, "rad/s", "first continuation step (adapts up to 4 ds)",
                    gt=0)
    max_steps: int = key("int", 400, "-", "most points per branch", ge=1, le=MAX_STEPS)
    locate_tol: float | None = key("num", None, "-", "relative precision of the located "
        "special points: locate_tol times the speed; 0: |test function| <= 1e-11",
        default_doc="1e-6 (`model: nonlinear`), 0 (linear)", ge=0, lt=1)
    ntst: object = key("ntst", "auto", "-", "collocation intervals; `auto`: `max(12, 2 "
                       "max_frequency / Omega_ex)`", ge=2, le=MAX_NTST)
    ncol: int = key("int", 6, "-", "collocation points per interval (Gauss-Legendre)", ge=1, le=7)
    max_frequency: float = key("num", 2500.0, "rad/s", "highest frequency the auto mesh "
                               "resolves over a period", gt=0)
    table_points: int = key("int", FOIL_TABLE_POINTS, "-", "`model: linear` only: speeds "
                            "of each foil bearing's coefficient table", ge=1, le=MAX_SPEEDS)
    speed: float | None = key("num", None, "rad/s", "read by gfb export only: speed of the "
                              "exported initial state", default_doc="speed_range[0]", ge=0)
    scheme: str = key("choice", "gauss", doc="read by gfb export only: collocation scheme "
                      "of the exported residual", choices=("gauss", "radau"))

    @classmethod
    def finish(cls, v, given, path, env):
        _unbalance_rules(given, path, required=False)
        _either(given, path, "excitation_frequencies", "excitation_frequency_range")
        if "excitation_frequency_range" not in given:
            _only(given, path, ("n_excitation_frequencies",), "excitation_frequency_range")
        _either(given, path, "deltas", "delta")
        _either(given, path, "modulation", "modulation_from")
        if v["model"] == "nonlinear":          # the rings excite the foil bearings
            _only(given, path, ("modulation", "modulation_from", "table_points",
                                "bearing_whirl", "whirl_band", "whirl_points"), "model linear")
        _whirl_rules(v, given, path)
        if "excitation_frequencies" not in given and "excitation_frequency_range" not in given:
            raise CaseError(join(path, "excitation_frequencies"), "required key missing "
                            "(give excitation_frequencies or excitation_frequency_range)")
        on_rotor = [b.name for b in env.bearings if b.node is not None]
        if v["outputs"] is None and on_rotor:
            v["outputs"] = (f"bearing.{on_rotor[0]}.x",)
        n_ex = (len(v["excitation_frequencies"]) if v["excitation_frequencies"] is not None
                else v["n_excitation_frequencies"])
        n_delta = len(v["deltas"]) if v["deltas"] is not None else 1
        check_branches(path, n_delta, n_ex, v["max_steps"])
        excited_model_rules(v, env, path)
        return v

    @property
    def delta_values(self) -> np.ndarray:
        """(n_delta,) the amplitude ratios: deltas, [delta], or [0.3]."""
        if self.deltas is not None:
            return np.asarray(self.deltas, float)
        return np.array([DEFAULT_DELTA if self.delta is None else self.delta])

    @property
    def excitation_frequency_values(self) -> np.ndarray:
        """(n_ex,) rad/s: excitation_frequencies, or evenly spaced on the range."""
        if self.excitation_frequencies is not None:
            return np.asarray(self.excitation_frequencies, float)
        if self.excitation_frequency_range is None:
            raise ValueError(f"{self.name}: give excitation_frequencies or "
                             "excitation_frequency_range (rad/s)")
        a, b = self.excitation_frequency_range
        return np.linspace(a, b, self.n_excitation_frequencies)


@dataclass(frozen=True)
class ContinuationSpec(_SystemKeys, _UnbalanceKeys, _WhirlKeys, _PeriodicKeys):
    """`continuation`: periodic orbits of period `2 pi / Omega_ex` of the parametrically
    excited rotor by collocation, continued in rotor speed with Floquet multipliers and
    bifurcations, one branch per (delta, Omega_ex) (thesis 3.3, Figs 4.3.1-4.3.2).
    `model: linear` is the linear approach of thesis 3.3: each bearing's 8 coefficients
    tabulated over `speed_range` (foil bearings at their static reaction), interpolated by
    cubic B-splines, modulated as `c (1 + delta r sin(Omega_ex t + psi))`. `model:
    nonlinear` is the rotor on the transient GFB models whose foil base the deformable
    rings move (thesis 2.5.6-2.5.7; needs a foil bearing with a `ring`). The unbalance
    keys and `speed`, `scheme` are read by `gfb export` only."""


@dataclass(frozen=True)
class StabilityMapSpec(ContinuationSpec):
    """`stability_map`: a branch per (delta, Omega_ex) plus the unexcited one, each up to
    its first loss of stability: the threshold speed of instability vs excitation
    frequency, the anti-resonance and `Omega_cr2 - Omega_cr1` (thesis 4.3, Fig 4.3.3).
    All the `continuation` keys, and these."""
    campbell_speed_range: tuple = key("range", (200.0, 3000.0), "rad/s", "Campbell diagram "
                                      "of the unexcited rotor on the linear-approach "
                                      "coefficients: critical speeds (thesis 3.3.1)")
    campbell_points: int = key("int", 30, "-", "its speeds", ge=2, le=MAX_SPEEDS)
    modes: int = key("int", 8, "-", "its modes", ge=1, le=MAX_MODES)
    campbell: str | None = key("analysis", None, doc="name of a campbell analysis listed "
                               "earlier: its critical_speeds are copied beside",
                               ref="campbell", default_doc="none")
    compare_with: str | None = key("analysis", None, doc="name of a stability_map listed "
                                   "earlier: the plot stability_map_compare shows both "
                                   "maps (Fig 4.3.3)", ref="stability_map",
                                   default_doc="none")
    store_branches: bool = key("bool", False, doc="also keep every branch of the map")
    boundary: bool = key("bool", False, doc="`model: linear`: also trace the stability "
                         "boundary in (Omega_ex, Omega) by two-parameter continuation from "
                         "the map's anti-resonance peak, both ways")
    boundary_ds: float = key("num", 25.0, "rad/s", "its step", gt=0)
    boundary_max_steps: int = key("int", 80, "-", "its steps per direction", ge=1,
                                  le=MAX_STEPS)


from .quasi_periodic import QuasiPeriodicSpec  # noqa: E402  (it extends the above)

ANALYSIS_SPECS = {"modal": ModalSpec, "campbell": CampbellSpec, "unbalance": UnbalanceSpec,
                  "coefficients": CoefficientsSpec,
                  "coefficients_excited": CoefficientsExcitedSpec,
                  "equilibrium": EquilibriumSpec, "transient": TransientSpec,
                  "continuation": ContinuationSpec, "stability_map": StabilityMapSpec,
                  "quasi_periodic": QuasiPeriodicSpec}
ANALYSIS_TYPES = tuple(ANALYSIS_SPECS)
BEARING_ANALYSES = ("coefficients", "coefficients_excited")
ROTOR_ANALYSES = tuple(t for t in ANALYSIS_TYPES if t not in BEARING_ANALYSES)

"""Frozen dataclasses of a validated case (built by :mod:`gfb_casadi.case`).

Attributes mirror the YAML keys exactly; units in the comments (SI throughout).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

@dataclass(frozen=True)
class Material:
    name: str
    youngs_modulus: float          # Pa
    shear_modulus: float           # Pa (given, or E / (2 (1 + poisson_ratio)))
    density: float                 # kg/m^3
    poisson_ratio: float | None = None


@dataclass(frozen=True)
class ShaftSectionSpec:
    length: float                  # m
    outer_diameter: float          # m (mass diameter)
    inner_diameter: float          # m
    elements: int
    material: Material
    stiffness_outer_diameter: float | None = None   # m; None: outer_diameter
    stiffness_inner_diameter: float | None = None   # m; None: inner_diameter
    shear_factor: float | None = None               # None: Cowper's formula


@dataclass(frozen=True)
class DiskSpec:
    node: int
    mass: float                    # kg (given, or from the geometry)
    polar_inertia: float           # kg m^2
    diametral_inertia: float       # kg m^2
    outer_diameter: float | None = None   # geometry form only
    inner_diameter: float | None = None
    width: float | None = None
    material: Material | None = None


@dataclass(frozen=True)
class Rayleigh:
    alpha: float = 0.0             # 1/s
    beta: float = 0.0              # s


@dataclass(frozen=True)
class ReductionSpec:
    method: str                    # guyan | component_modes
    masters: tuple[int, ...]       # nodes kept besides the bearing and disk nodes
    modes: int = 0                 # fixed-interface modes (component_modes)


@dataclass(frozen=True)
class RotorSpec:
    materials: Mapping[str, Material]
    shaft: tuple[ShaftSectionSpec, ...]
    disks: tuple[DiskSpec, ...]
    rayleigh: Rayleigh
    gravity: float                 # m/s^2 along -y
    reduction: ReductionSpec | None = None

    @property
    def n_node(self) -> int:
        return sum(s.elements for s in self.shaft) + 1

    @property
    def node_positions(self) -> np.ndarray:
        steps = [s.length / s.elements for s in self.shaft for _ in range(s.elements)]
        return np.concatenate([[0.0], np.cumsum(steps)])


@dataclass(frozen=True)
class LinearBearingSpec:
    name: str
    type: str
    node: int | None
    stiffness: np.ndarray          # (2,2) or (n_speed,2,2), N/m
    damping: np.ndarray            # (2,2) or (n_speed,2,2), N s/m
    speeds: tuple[float, ...] | None = None   # rad/s, for tables


@dataclass(frozen=True)
class FoilGeometry:
    radius: float                  # m
    length: float                  # m
    clearance: float               # m
    foil_start_angle: float        # rad


@dataclass(frozen=True)
class Gas:
    ambient_pressure: float        # Pa
    viscosity: float               # Pa s


@dataclass(frozen=True)
class FoilSupport:
    compliance: float | None       # alpha_f = p0 / (k_f c), -
    bump_stiffness: float | None   # k_f, N/m^3
    loss_factor: float             # eta, -


@dataclass(frozen=True)
class FoilMesh:
    n_theta: int = 43
    n_z: int = 23


@dataclass(frozen=True)
class FoilModelOptions:
    couette: str = "central"
    subambient_forces: str = "discard"
    clamp_width: float = 5.0e-4
    axial_shape: float = 1.0
    foil_model: str = "local"


@dataclass(frozen=True)
class RingSpec:
    inner_radius: float            # m
    outer_radius: float            # m
    width: float                   # m
    youngs_modulus: float          # Pa
    poisson_ratio: float = 0.3


@dataclass(frozen=True)
class FoilBearingSpec:
    name: str
    type: str
    node: int | None
    geometry: FoilGeometry
    gas: Gas
    foil: FoilSupport
    mesh: FoilMesh
    model: FoilModelOptions
    ring: RingSpec | None = None


@dataclass(frozen=True)
class ModalSpec:
    name: str
    type: str
    speeds: tuple[float, ...]      # rad/s
    modes: int = 6


@dataclass(frozen=True)
class CampbellSpec:
    name: str
    type: str
    speed_range: tuple[float, float]   # rad/s
    n_speeds: int = 50
    modes: int = 6


@dataclass(frozen=True)
class UnbalanceMass:
    node: int
    mass_eccentricity: float       # kg m
    phase: float = 0.0             # rad


@dataclass(frozen=True)
class UnbalanceSpec:
    name: str
    type: str
    speed_range: tuple[float, float]
    n_speeds: int
    unbalances: tuple[UnbalanceMass, ...] | None
    iso_grade: float | None        # G, mm/s (G 2.5 -> 2.5)
    service_speed: float | None    # rad/s
    node: int | None
    output_nodes: tuple[int, ...]


@dataclass(frozen=True)
class CoefficientsSpec:
    name: str
    type: str
    bearing: str
    load: float | None             # W_bar = W / (p0 R^2), -
    load_newton: float | None      # N
    bearing_numbers: tuple[float, ...] | None
    speeds: tuple[float, ...] | None      # rad/s
    compliances: tuple[float, ...] | None
    whirl_ratio: float = 1.0


@dataclass(frozen=True)
class CoefficientsExcitedSpec:
    name: str
    type: str
    bearing: str
    load: float | None
    load_newton: float | None
    bearing_numbers: tuple[float, ...] | None
    speeds: tuple[float, ...] | None
    excitation_frequencies: tuple[float, ...]   # rad/s
    dh_over_clearance: float
    n_phase: int = 24
    whirl_ratio: float = 1.0


# Analyses whose spec is a GenericAnalysisSpec: their runners (and ``gfb export``) read
# the keys from ``spec.options``. type -> {key: (check, arguments)}; ``case.py`` applies
# the checks (and the rules between keys: exclusive pairs, keys per mode); README.md
# gives meaning, units and defaults. Unknown keys are errors.
_SYSTEM = {                    # analysis.equilibrium.build_system
    "bearing_model": ("choice", {"choices": ("reduced", "full")}),
    "foil_damping_frequency": ("num", {"gt": 0})}              # rad/s
_UNBALANCE = {                 # analysis.transient.unbalances_of
    "unbalances": ("unbalances", {}), "iso_grade": ("num", {"gt": 0}),   # G, mm/s
    "service_speed": ("num", {"gt": 0}), "node": ("node", {})}
_PERIODIC = {                  # analysis/periodic*.py, both periodic analyses
    "model": ("choice", {"choices": ("linear", "nonlinear")}),
    "form": ("choice", {"choices": ("forced", "oscillator")}),
    "speed_range": ("range", {}),                               # rad/s
    "excitation_frequencies": ("nums", {"gt": 0}),              # rad/s
    "excitation_frequency_range": ("range", {"gt": 0}),         # rad/s
    "n_excitation_frequencies": ("int", {"ge": 1}),
    "deltas": ("nums", {}), "delta": ("num", {}),
    "modulation": ("modulation", {}), "modulation_from": ("modulation_from", {}),
    "outputs": ("outputs", {}),
    "ds": ("num", {"gt": 0}), "max_steps": ("int", {"ge": 1}),  # rad/s
    "ntst": ("ntst", {}), "ncol": ("int", {"ge": 1, "le": 7}),
    "max_frequency": ("num", {"gt": 0}),                        # rad/s
    "table_points": ("int", {"ge": 1}),
    # read by gfb export only (export.py: initial speed, unbalance, collocation scheme)
    "speed": ("num", {"ge": 0}), "scheme": ("choice", {"choices": ("gauss", "radau")}),
    **_UNBALANCE, **_SYSTEM}
ANALYSIS_OPTIONS = {
    "equilibrium": {"speeds": ("nums", {"ge": 0}), "modes": ("int", {"ge": 1}),
                    "whirl_frequencies": ("nums", {"gt": 0}),
                    "compare_linear": ("bool", {}),
                    "rotor_fraction": ("num", {"ge": 0, "le": 1}), **_SYSTEM},
    "transient": {"mode": ("choice", {"choices": ("run_up", "constant_speed",
                                                  "initial_value")}),
                  "speed_range": ("range", {}), "acceleration": ("num", {"gt": 0}),
                  "speed": ("num", {"gt": 0}), "revolutions": ("int", {"ge": 1}),
                  "initial_displacement": ("displacement", {}),
                  "output_nodes": ("nodes", {}),
                  "samples_per_revolution": ("int", {"ge": 2}),
                  "method": ("choice", {"choices": ("cvodes", "BDF", "Radau")}),
                  "rtol": ("num", {"gt": 0}), "atol": ("num", {"gt": 0}),
                  "compare_linear": ("bool", {}), **_UNBALANCE, **_SYSTEM},
    "continuation": dict(_PERIODIC),
    "stability_map": {**_PERIODIC, "campbell_speed_range": ("range", {}),
                      "campbell_points": ("int", {"ge": 2}), "modes": ("int", {"ge": 1}),
                      "campbell": ("analysis", {"type": "campbell"}),
                      "compare_with": ("analysis", {"type": "stability_map"}),
                      "store_branches": ("bool", {}), "boundary": ("bool", {}),
                      "boundary_ds": ("num", {"gt": 0}),
                      "boundary_max_steps": ("int", {"ge": 1})},
}
ANALYSIS_REQUIRED = {"equilibrium": ("speeds",)}


@dataclass(frozen=True)
class GenericAnalysisSpec:
    """An analysis of ``ANALYSIS_OPTIONS``: ``options`` holds its keys as written in the
    case (validated; runners apply the defaults), also readable as attributes."""
    name: str
    type: str
    options: Mapping[str, Any] = field(default_factory=dict)

    def __getattr__(self, key):
        options = object.__getattribute__(self, "options")
        if key in options:
            return options[key]
        raise AttributeError(key)


@dataclass(frozen=True)
class Case:
    name: str
    rotor: RotorSpec | None
    bearings: tuple
    analyses: tuple
    text: str = field(default="", repr=False, compare=False)      # the YAML text
    source: str = field(default="<string>", repr=False, compare=False)

    def bearing(self, name: str):
        for b in self.bearings:
            if b.name == name:
                return b
        raise KeyError(name)

    def analysis(self, name: str):
        for a in self.analyses:
            if a.name == name:
                return a
        raise KeyError(name)

"""Schema of the ``rotor`` block: materials, shaft sections, disks, damping, reduction."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from gfb_casadi.case.checks import CaseError, join

from . import key
from .limits import MAX_ELEMENTS, MAX_MODES, MAX_NODES, check_nodes


@dataclass(frozen=True)
class Material:
    """An isotropic material (`rotor.materials.<name>`); give `shear_modulus` or
    `poisson_ratio`."""
    name: str = ""
    youngs_modulus: float = key("num", unit="Pa", doc="Young's modulus E", gt=0)
    shear_modulus: float = key("num", None, "Pa", "shear modulus G; default "
                               "E / (2 (1 + poisson_ratio))", default_doc="from poisson_ratio",
                               gt=0)
    density: float = key("num", unit="kg/m^3", doc="density", gt=0)
    poisson_ratio: float | None = key("num", None, "-", "Poisson's ratio, "
                                      "-1 < nu < 0.5", gt=-1.0, lt=0.5)

    @classmethod
    def finish(cls, v, given, path, env):
        if v["shear_modulus"] is None:
            if v["poisson_ratio"] is None:
                raise CaseError(join(path, "shear_modulus"), "required key missing "
                                "(give shear_modulus or poisson_ratio)")
            v["shear_modulus"] = v["youngs_modulus"] / (2.0 * (1.0 + v["poisson_ratio"]))
        return v


@dataclass(frozen=True)
class ShaftSectionSpec:
    """A uniform, possibly hollow, shaft section (`rotor.shaft[i]`, from the left end),
    split into `elements` equal Timoshenko beam elements."""
    length: float = key("num", unit="m", doc="section length", gt=0)
    outer_diameter: float = key("num", unit="m", doc="outer diameter of the mass section",
                                gt=0)
    inner_diameter: float = key("num", 0.0, "m", "inner diameter of the mass section, "
                                "< outer_diameter", ge=0)
    elements: int = key("int", 1, "-", "number of equal beam elements", ge=1,
                        le=MAX_ELEMENTS)
    material: Material = key("material", None, doc="a key of `rotor.materials`; may be "
                             "left out when only one material is defined",
                             default_doc="the only material")
    stiffness_outer_diameter: float | None = key("num", None, "m", "outer diameter that "
                                                 "carries the bending (thesis Table 2.4.1)",
                                                 default_doc="outer_diameter", gt=0)
    stiffness_inner_diameter: float | None = key("num", None, "m", "inner diameter of the "
                                                 "stiffness section",
                                                 default_doc="inner_diameter", ge=0)
    shear_factor: float | None = key("num", None, "-", "Timoshenko shear factor",
                                     default_doc="Cowper's formula", gt=0)

    @classmethod
    def finish(cls, v, given, path, env):
        if v["inner_diameter"] >= v["outer_diameter"]:
            raise CaseError(join(path, "inner_diameter"), f"must be < outer_diameter "
                            f"({v['outer_diameter']:g}), got {v['inner_diameter']:g}")
        sdo = v["stiffness_outer_diameter"] or v["outer_diameter"]
        sdi = v["stiffness_inner_diameter"]
        if (sdi if sdi is not None else v["inner_diameter"]) >= sdo:
            raise CaseError(join(path, "stiffness_inner_diameter"),
                            "must be < the stiffness outer diameter")
        if v["material"] is None:
            if len(env.materials) != 1:
                raise CaseError(join(path, "material"), "required key missing (it may be "
                                "left out only when one material is defined)")
            v["material"] = next(iter(env.materials.values()))
        return v


_GEOMETRY = ("outer_diameter", "inner_diameter", "width", "material")


@dataclass(frozen=True)
class DiskSpec:
    """A rigid disk (`rotor.disks[i]`), given either by `mass`, `polar_inertia`,
    `diametral_inertia`, or by `outer_diameter`, `inner_diameter`, `width`, `material`:
    a uniform hollow cylinder, `m = rho pi (Do^2 - Di^2) w / 4`, `Ip = m (Do^2 + Di^2) /
    8`, `Id = Ip / 2 + m w^2 / 12`."""
    node: int = key("node", doc="a node of the shaft")
    mass: float = key("num", None, "kg", "mass (with polar_inertia, diametral_inertia)",
                      default_doc="from the geometry", gt=0)
    polar_inertia: float = key("num", None, "kg m^2", "polar moment of inertia",
                               default_doc="from the geometry", ge=0)
    diametral_inertia: float = key("num", None, "kg m^2", "diametral moment of inertia",
                                   default_doc="from the geometry", ge=0)
    outer_diameter: float | None = key("num", None, "m", "outer diameter (geometry form)",
                                       gt=0)
    inner_diameter: float | None = key("num", None, "m", "inner diameter (geometry form)",
                                       default_doc="0", ge=0)
    width: float | None = key("num", None, "m", "axial width (geometry form)", gt=0)
    material: Material | None = key("material", None, doc="a key of `rotor.materials` "
                                    "(geometry form)")

    @classmethod
    def finish(cls, v, given, path, env):
        if "mass" in given:
            for k in _GEOMETRY:
                if k in given:
                    raise CaseError(join(path, k), "give a disk either by mass, "
                                    "polar_inertia, diametral_inertia or by geometry, "
                                    "not both")
            for k in ("polar_inertia", "diametral_inertia"):
                if k not in given:
                    raise CaseError(join(path, k), "required key missing")
            return v
        if "outer_diameter" not in given:
            raise CaseError(join(path, "mass"), "required key missing (give mass, "
                            "polar_inertia, diametral_inertia, or outer_diameter, width, "
                            "material)")
        for k in ("width", "material"):
            if k not in given:
                raise CaseError(join(path, k), "required key missing")
        do, di = v["outer_diameter"], v["inner_diameter"] or 0.0
        if di >= do:
            raise CaseError(join(path, "inner_diameter"),
                            f"must be < outer_diameter ({do:g}), got {di:g}")
        w, mat = v["width"], v["material"]
        mass = mat.density * math.pi / 4.0 * (do ** 2 - di ** 2) * w
        polar = mass * (do ** 2 + di ** 2) / 8.0
        v.update(inner_diameter=di, mass=mass, polar_inertia=polar,
                 diametral_inertia=polar / 2.0 + mass * w ** 2 / 12.0)
        return v


@dataclass(frozen=True)
class Rayleigh:
    """Rayleigh damping of the shaft, `C = alpha M + beta K` (`rotor.rayleigh`)."""
    alpha: float = key("num", 0.0, "1/s", "mass-proportional factor", ge=0)
    beta: float = key("num", 0.0, "s", "stiffness-proportional factor", ge=0)


@dataclass(frozen=True)
class ReductionSpec:
    """Model reduction (`rotor.reduction`): the master nodes are `masters` plus every
    bearing and disk node (all four DOFs each). `guyan` is static condensation (thesis
    2.4.25-2.4.29); `component_modes` (Craig-Bampton) adds `modes` fixed-interface modes
    and is much more accurate. Modal analyses then also report the reduced-vs-full
    frequency error."""
    method: str = key("choice", doc="reduction method", choices=("guyan", "component_modes"))
    masters: tuple = key("nodes", (), doc="nodes kept besides the bearing and disk nodes",
                         max_items=MAX_NODES,
                         nonempty=False)
    modes: int = key("int", 0, "-", "fixed-interface modes (req with component_modes)",
                     le=MAX_MODES,
                     default_doc="none", ge=1)

    @classmethod
    def finish(cls, v, given, path, env):
        if v["method"] == "component_modes" and "modes" not in given:
            raise CaseError(join(path, "modes"), "required key missing for component_modes")
        return v


@dataclass(frozen=True)
class RotorSpec:
    """The rotor (`rotor`): absent for a bearing-alone case. Nodes are numbered from 0 at
    the left end of the shaft."""
    materials: Mapping = key("mapping", doc="name -> material", spec=Material,
                             max_items=100)
    shaft: tuple = key("blocks", doc="shaft sections from the left end", max_items=MAX_NODES,
                       spec=ShaftSectionSpec)
    disks: tuple = key("blocks", (), doc="rigid disks", spec=DiskSpec, nonempty=False,
                       max_items=MAX_NODES)
    rayleigh: Rayleigh = key("block", Rayleigh(), doc="Rayleigh damping", spec=Rayleigh,
                             default_doc="0, 0")
    gravity: float = key("num", 9.81, "m/s^2", "gravity along -y (y is vertical, up); 0 "
                         "switches it off", ge=0)
    reduction: ReductionSpec | None = key("block", None, doc="model reduction",
                                          spec=ReductionSpec, default_doc="none")

    @classmethod
    def on_field(cls, name, value, env):
        if name == "materials":
            env.materials = value
        elif name == "shaft":
            env.n_node = sum(s.elements for s in value) + 1
            check_nodes("rotor.shaft", env.n_node)

    @property
    def n_node(self) -> int:
        return sum(s.elements for s in self.shaft) + 1

    @property
    def node_positions(self) -> np.ndarray:
        steps = [s.length / s.elements for s in self.shaft for _ in range(s.elements)]
        return np.concatenate([[0.0], np.cumsum(steps)])


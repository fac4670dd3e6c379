"""Every bearing has `name` (unique), `type` (`linear` or `foil`) and, on a rotor, the
`node` it sits at (required there; absent for a bearing-alone case).
"""
# The schema of the `bearings` list (the docstring above is the README's text).
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gfb_casadi.case.checks import CaseError, frozen, join
from gfb_casadi.models.bearings.foil.options import (DEFAULT_CLAMP_WIDTH, DEFAULT_COUETTE,
                                                     DEFAULT_SUBAMBIENT, FOIL_MODELS,
                                                     SCHEMES, SUBAMBIENT)

from . import key
from .limits import MAX_SPEEDS, MAX_THETA, MAX_Z, check_cells

BEARING_TYPES = ("linear", "foil")


def _name():
    return key("label", doc="unique name of the bearing")


def _type():
    return key("choice", doc="bearing type", choices=BEARING_TYPES)


def _node():
    return key("node", None, doc="the shaft node it sits at (req on a rotor)",
               default_doc="none (bearing alone)")


def check_node(v, path, env):
    """A bearing on a rotor needs its node."""
    if env.n_node is not None and v["node"] is None:
        raise CaseError(join(path, "node"), "required key missing (on a rotor)")


@dataclass(frozen=True)
class LinearBearingSpec:
    """`type: linear`: the force on the shaft is `-K [x, y] - C [x', y']`, K and C
    constant or tabulated over `speeds` (interpolated linearly, held constant outside)."""
    name: str = _name()
    type: str = _type()
    node: int | None = _node()
    stiffness: np.ndarray = key("matrix", unit="N/m", doc="`[[kxx, kxy], [kyx, kyy]]`, or "
                                "a list of such matrices over `speeds`")
    damping: np.ndarray = key("matrix", None, "N s/m", "same form as stiffness",
                              default_doc="zero")
    speeds: tuple | None = key("nums", None, "rad/s", "strictly increasing speeds of the "
                               "tables", default_doc="none (constant)", ge=0,
                               max_items=MAX_SPEEDS)

    @classmethod
    def finish(cls, v, given, path, env):
        check_node(v, path, env)
        if v["damping"] is None:
            v["damping"] = frozen(np.zeros((2, 2)))
        speeds = v["speeds"]
        if speeds is not None and any(b <= a for a, b in zip(speeds, speeds[1:])):
            raise CaseError(join(path, "speeds"), "must be strictly increasing")
        for k in ("stiffness", "damping"):
            m = v[k]
            if m.ndim == 3 and (speeds is None or len(m) != len(speeds)):
                raise CaseError(join(path, k), f"a table of {len(m)} matrices needs "
                                f"'speeds' with {len(m)} entries")
        return v


@dataclass(frozen=True)
class FoilGeometry:
    """Bearing geometry (`bearings[i].geometry`); the clearance well below the radius."""
    radius: float = key("num", unit="m", doc="journal radius R", gt=0)
    length: float = key("num", unit="m", doc="bearing length L", gt=0)
    clearance: float = key("num", unit="m", doc="radial clearance c", gt=0)
    foil_start_angle: float = key("num", unit="rad", doc="angle chi of the foil's fixed "
                                  "end, from the horizontal x axis towards y")


@dataclass(frozen=True)
class Gas:
    """The lubricating gas (`bearings[i].gas`)."""
    ambient_pressure: float = key("num", unit="Pa", doc="ambient pressure p0", gt=0)
    viscosity: float = key("num", unit="Pa s", doc="dynamic viscosity mu", gt=0)


@dataclass(frozen=True)
class FoilSupport:
    """The bump foil (`bearings[i].foil`): give `compliance` or `bump_stiffness`."""
    compliance: float | None = key("num", None, "-", "`alpha_f = p0 / (k_f c)`",
                                   default_doc="from bump_stiffness", ge=0)
    bump_stiffness: float | None = key("num", None, "N/m^3", "`k_f`, pressure per "
                                       "deflection", default_doc="from compliance", gt=0)
    loss_factor: float = key("num", 0.0, "-", "`eta`: the foil's viscous damping "
                             "`c_f = eta k_f / Omega` (loss factor eta at synchronous "
                             "whirl; impedance `k_f (1 + i eta nu / Omega)` at whirl nu), "
                             "the same in both GFB models", ge=0)

    @classmethod
    def finish(cls, v, given, path, env):
        if ("compliance" in given) == ("bump_stiffness" in given):
            raise CaseError(join(path, "compliance"), "give exactly one of compliance, "
                                                      "bump_stiffness")
        return v


@dataclass(frozen=True)
class FoilMesh:
    """Finite-difference mesh of the film (`bearings[i].mesh`)."""
    n_theta: int = key("int", 43, "-", "intervals around, from the foil start (the linear "
                       "approach needs >= 12)", ge=4, le=MAX_THETA)
    n_z: int = key("int", 23, "-", "intervals along the bearing (the transient models: "
                   "(n_z + 1) // 2 on the half length; the linear approach needs >= 4)",
                   ge=2, le=MAX_Z)

    @classmethod
    def finish(cls, v, given, path, env):
        check_cells(path, v["n_theta"], v["n_z"])
        return v


@dataclass(frozen=True)
class FoilModelOptions:
    """Options of both foil-bearing models (`bearings[i].model`)."""
    couette: str = key("choice", DEFAULT_COUETTE, doc="Couette flux: `central` (2nd "
                       "order) or `upwind` (the thesis scheme, 1st order)", choices=SCHEMES)
    subambient_forces: str = key("choice", DEFAULT_SUBAMBIENT, doc="sub-ambient "
                                 "pressures: `discard` (no force, as the thesis) or "
                                 "`integrate`", choices=SUBAMBIENT)
    clamp_width: float = key("num", DEFAULT_CLAMP_WIDTH, "-", "d of the smooth max of the "
                             "foil load; halving it moves the coefficients by < 1e-3", gt=0)
    axial_shape: float = key("num", 1.0, "-", "m_a of the axial shape function (transient "
                             "model, thesis 2.1)", gt=0)
    foil_model: str = key("choice", "local", doc="linear approach: `local` (the foil of "
                          "thesis 2.2, deflecting with the local pressure) or `axial_mean` "
                          "(the foil of 2.1.7, deflecting with the axially averaged "
                          "pressure, as in the transient model)",
                          choices=FOIL_MODELS)


@dataclass(frozen=True)
class RingSpec:
    """The deformable bearing ring of thesis 2.3 (`bearings[i].ring`), whose deformation
    by `F0 (1 + sin(Omega_ex t))` excites the bearing parametrically."""
    inner_radius: float = key("num", unit="m", doc="inner radius, < outer_radius", gt=0)
    outer_radius: float = key("num", unit="m", doc="outer radius", gt=0)
    width: float = key("num", unit="m", doc="axial width", gt=0)
    youngs_modulus: float = key("num", unit="Pa", doc="Young's modulus", gt=0)
    poisson_ratio: float = key("num", 0.3, "-", "Poisson's ratio", gt=-1.0, lt=0.5)

    @classmethod
    def finish(cls, v, given, path, env):
        if v["inner_radius"] >= v["outer_radius"]:
            raise CaseError(join(path, "inner_radius"), f"must be < outer_radius "
                            f"({v['outer_radius']:g}), got {v['inner_radius']:g}")
        return v


@dataclass(frozen=True)
class FoilBearingSpec:
    """`type: foil`: a bump-type gas foil bearing, modelled by the linear approach (thesis
    2.2) for coefficients and by the transient Reynolds equation (thesis 2.1) for the
    nonlinear analyses."""
    name: str = _name()
    type: str = _type()
    node: int | None = _node()
    geometry: FoilGeometry = key("block", doc="bearing geometry", spec=FoilGeometry)
    gas: Gas = key("block", doc="the gas", spec=Gas)
    foil: FoilSupport = key("block", doc="the bump foil", spec=FoilSupport)
    mesh: FoilMesh = key("block", FoilMesh(), doc="film mesh", spec=FoilMesh,
                         default_doc="43 x 23")
    model: FoilModelOptions = key("block", FoilModelOptions(), doc="model options",
                                  spec=FoilModelOptions, default_doc="as below")
    ring: RingSpec | None = key("block", None, doc="deformable ring (thesis 2.3)",
                                spec=RingSpec, default_doc="none")

    @classmethod
    def finish(cls, v, given, path, env):
        check_node(v, path, env)
        g = v["geometry"]
        if g.clearance >= 0.1 * g.radius:          # the film is thin against the journal
            raise CaseError(join(path, "geometry.clearance"), f"must be < radius / 10, got "
                            f"{g.clearance:g} m for a radius of {g.radius:g} m")
        return v


BEARING_SPECS = {"linear": LinearBearingSpec, "foil": FoilBearingSpec}

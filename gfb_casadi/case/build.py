"""The one converter from case blocks to models: every analysis builds its rotor, bearings
and rotor-bearing system here.

- rotor: :func:`rotor_model` (the assembled finite-element rotor), :func:`master_nodes`
  and :func:`reduced_rotor` (the case's reduction), :func:`static_reactions`;
- bearings: :func:`linear_table` (a linear bearing's K, C), :func:`foil_bearing` (the
  linear approach), :func:`transient_bearing` (the nonlinear model), :func:`ring`,
  :func:`foil_table` (a foil bearing's K, C over speed under its load),
  :func:`foil_whirl_tables` (the same and over whirl frequency too), :func:`foil_twin`
  (a bearing whose tables are an earlier one's);
- unbalance: :func:`unbalances` of an analysis (``unbalances`` or an ISO 1940 grade);
- the nonlinear system: :func:`rotor_bearing_system`.

Only models are imported here; nothing runs an analysis or writes a file.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from gfb_casadi.models.bearings.coefficients import CoefficientTable
from gfb_casadi.models.rotor import (Disk, Material, ShaftSection, assemble_rotor,
                                     iso1940_unbalance, reduction)

from gfb_casadi.models.bearings.foil.options import FOIL_TABLE_POINTS  # noqa: F401


# --------------------------------------------------------------------------- rotor
def rotor_model(rotor):
    """The assembled RotorModel of a RotorSpec."""
    mats = {}
    for s in rotor.shaft:
        m = s.material
        mats.setdefault(m.name, Material(m.youngs_modulus, m.shear_modulus, m.density))
    sections = [ShaftSection(s.length, s.outer_diameter, s.inner_diameter, s.elements,
                             mats[s.material.name],
                             stiffness_outer_diameter=s.stiffness_outer_diameter,
                             stiffness_inner_diameter=s.stiffness_inner_diameter,
                             shear_factor=s.shear_factor) for s in rotor.shaft]
    disks = [Disk(d.node, d.mass, d.polar_inertia, d.diametral_inertia) for d in rotor.disks]
    return assemble_rotor(sections, disks, rayleigh_alpha=rotor.rayleigh.alpha,
                          rayleigh_beta=rotor.rayleigh.beta)


def rotor_bearings(case) -> tuple:
    """The bearings that sit on the rotor (those with a node), in case order."""
    return tuple(b for b in case.bearings if b.node is not None)


def master_nodes(case) -> tuple[int, ...]:
    """Reduction masters: the case's nodes plus every bearing and disk node."""
    rotor = case.rotor
    nodes = set(rotor.reduction.masters) if rotor.reduction else set()
    nodes |= {b.node for b in rotor_bearings(case)} | {d.node for d in rotor.disks}
    return tuple(sorted(nodes))


def reduced_rotor(case, model):
    """``model`` reduced as the case's ``rotor.reduction`` says, or None without one."""
    red = case.rotor.reduction if case.rotor is not None else None
    if red is None:
        return None
    return reduction.reduce(model, red.method, master_nodes(case), red.modes)


def static_reactions(case, model) -> np.ndarray:
    """(n_rotor_bearing,) N: upward static force of each rotor bearing under gravity, every
    rotor bearing rigid in y (thesis 2.4.21-2.4.24), in case order."""
    nodes = [b.node for b in rotor_bearings(case)]
    return np.asarray(model.static_reactions(nodes, case.rotor.gravity))


# --------------------------------------------------------------------------- bearings
def linear_bearing(spec):
    """The model of a ``type: linear`` bearing."""
    from gfb_casadi.models.system import LinearBearing
    return LinearBearing(spec.name, spec.node, spec.stiffness, spec.damping, spec.speeds)


def linear_table(spec) -> CoefficientTable:
    """K, C of a ``type: linear`` bearing: constant, or its table over ``speeds``
    (interpolated linearly)."""
    return linear_bearing(spec).table


def compliance_of(spec) -> float:
    """alpha_f = p0 / (k_f c) of a foil bearing (from ``compliance`` or ``bump_stiffness``)."""
    foil = spec.foil
    if foil.compliance is not None:
        return float(foil.compliance)
    return spec.gas.ambient_pressure / (foil.bump_stiffness * spec.geometry.clearance)


def foil_bearing(spec, compliance=None):
    """The linear-approach model (thesis 2.2) of a ``type: foil`` bearing (its compliance
    overridable)."""
    from gfb_casadi.models.bearings.foil.static import FoilBearing
    g, gas, m, opt = spec.geometry, spec.gas, spec.mesh, spec.model
    return FoilBearing(g.radius, g.length, g.clearance, g.foil_start_angle,
                       gas.ambient_pressure, gas.viscosity,
                       compliance_of(spec) if compliance is None else compliance,
                       spec.foil.loss_factor, m.n_theta, m.n_z, couette=opt.couette,
                       subambient_forces=opt.subambient_forces, clamp_width=opt.clamp_width,
                       foil_model=opt.foil_model)


def transient_bearing(spec, model: str = "reduced"):
    """The transient model (thesis 2.1) of a ``type: foil`` bearing: ``reduced`` (axial
    Galerkin) or ``full`` (2-D film on the half length, ``(n_z + 1) // 2`` intervals)."""
    from gfb_casadi.models.bearings.foil.transient import TransientGFB
    g, gas, mesh, opt = spec.geometry, spec.gas, spec.mesh, spec.model
    return TransientGFB(radius=g.radius, length=g.length, clearance=g.clearance,
                        foil_start_angle=g.foil_start_angle,
                        ambient_pressure=gas.ambient_pressure, viscosity=gas.viscosity,
                        compliance=compliance_of(spec), loss_factor=spec.foil.loss_factor,
                        n_theta=mesh.n_theta, n_z=max(1, (mesh.n_z + 1) // 2), model=model,
                        axial_shape=opt.axial_shape, couette=opt.couette,
                        subambient_forces=opt.subambient_forces, clamp_width=opt.clamp_width)


def ring(spec):
    """The deformable ring (thesis 2.3) of a foil bearing; ValueError without one."""
    from gfb_casadi.models.bearings.foil.ring import Ring
    r = spec.ring
    if r is None:
        raise ValueError(f"bearing {spec.name}: needs a 'ring' block")
    return Ring(r.inner_radius, r.outer_radius, r.width, r.youngs_modulus, r.poisson_ratio)


def foil_table(spec, load_newton: float, speeds) -> CoefficientTable:
    """K, C over speed (rad/s) of a foil bearing under ``load_newton`` (N, upwards),
    solved at ``speeds`` and B-spline interpolated (``tables.speed_table``)."""
    from gfb_casadi.models.bearings.foil.tables import speed_table
    try:
        return speed_table(foil_bearing(spec), load_newton, speeds)
    except ValueError as err:
        raise ValueError(f"bearing {spec.name}: {err}") from None


def foil_whirl_tables(spec, load_newton: float, speeds, whirl_frequencies):
    """(synchronous, frequency-dependent) K, C tables of a foil bearing under
    ``load_newton`` (N, upwards) over ``speeds`` and ``whirl_frequencies`` (rad/s)
    (``tables.whirl_table``)."""
    from gfb_casadi.models.bearings.foil.tables import whirl_table
    try:
        return whirl_table(foil_bearing(spec), load_newton, speeds, whirl_frequencies,
                           spec.name)
    except ValueError as err:
        raise ValueError(f"bearing {spec.name}: {err}") from None


# relative difference of two static loads (N) taken as the same load: the static
# reactions of a symmetric rotor differ by about 5e-14 relative (rounding of the solve)
TWIN_LOAD_RTOL = 1e-12


def foil_twin(bearings, loads, i: int) -> int | None:
    """The index of the first earlier foil bearing of ``bearings`` that is bearing i
    but for its name and node (every other key of the spec equal) under the same static
    load (``loads`` (n_bearing,) N, within ``TWIN_LOAD_RTOL``), else None: its K, C
    tables are bearing i's, so a rotor on two identical bearings tabulates one (each
    foil table is a static film solution per speed, 4-9 s)."""
    b = bearings[i]
    if b.type != "foil":
        return None
    for j in range(i):
        a = bearings[j]
        if (a.type == "foil" and _same_but_place(a, b)
                and abs(loads[j] - loads[i]) <= TWIN_LOAD_RTOL * abs(loads[i])):
            return j
    return None


def _same_but_place(a, b) -> bool:
    """Two bearing specs equal in every key but ``name`` and ``node``."""
    da, db = dataclasses.asdict(a), dataclasses.asdict(b)
    for key in ("name", "node"):
        da.pop(key, None)
        db.pop(key, None)
    try:
        return bool(da == db)
    except ValueError:                  # array-valued keys: compared as not equal
        return False


def renamed(tables, name: str):
    """A twin's tables (a CoefficientTable or a tuple of them and None) under its own
    name, for its error messages (the same values; interpolants of its own)."""
    if isinstance(tables, tuple):
        return tuple(renamed(t, name) for t in tables)
    if tables is None or not tables.name:
        return tables
    return dataclasses.replace(tables, name=name, _funs={})


# --------------------------------------------------------------------------- unbalance
def unbalances(spec, model) -> list:
    """The unbalances of an analysis as ``Unbalance(node, mass_eccentricity kg m, phase
    rad)``: its ``unbalances``, or the ISO 1940 grade ``U = m_rotor G / service_speed``
    at ``node`` (phase 0), or none."""
    from gfb_casadi.models.system import Unbalance
    if getattr(spec, "unbalances", None) is not None:     # (analyses without the keys:
        return [Unbalance(u.node, u.mass_eccentricity, u.phase) for u in spec.unbalances]
    if getattr(spec, "iso_grade", None) is None:           # no unbalance)
        return []
    me = iso1940_unbalance(spec.iso_grade, model.total_mass, spec.service_speed)
    return [Unbalance(spec.node, me, 0.0)]


# --------------------------------------------------------------------------- system
def rotor_bearing_system(case, model, reduced, spec=None, unbalances=()):
    """The case's rotor (``reduced`` if not None, else ``model``) on all its bearings with
    gravity: foil bearings on their transient model (``spec.bearing_model``), linear
    ones on their tables; foil damping frequency from ``spec``."""
    from gfb_casadi.models.system import FoilBearing, RotorBearingSystem
    rotor = reduced if reduced is not None else model
    load = model.gravity_load(case.rotor.gravity)
    if reduced is not None:
        load = reduced.T.T @ load
    kind = getattr(spec, "bearing_model", "reduced")
    bearings = []
    for b in rotor_bearings(case):
        if b.type == "foil":
            bearings.append(FoilBearing(b.name, b.node, transient_bearing(b, kind)))
        else:
            bearings.append(linear_bearing(b))
    name = "sys_" + "".join(ch if ch.isalnum() else "_" for ch in case.name)
    return RotorBearingSystem(rotor, bearings, static_load=load, unbalances=unbalances,
                              foil_damping_frequency=getattr(spec, "foil_damping_frequency",
                                                             None),
                              name=name[:40])

"""YAML case files -> frozen dataclasses (DESIGN section 10, docs/internal_api.md).

``load_case(path)`` and ``parse_case(text, source)`` return a :class:`Case`. Attributes
mirror the YAML keys exactly; nested blocks are nested frozen dataclasses, lists are
tuples, 2x2 matrices are read-only numpy arrays; absent optional blocks are ``None``.
Every problem raises :class:`CaseError` whose ``str`` is one line naming the YAML path:
``rotor.shaft[2].outer_diameter: must be > 0, got -0.01``.

All values are SI (m, kg, s, N, Pa, rad, rad/s). The full key reference with units is
the "Case file reference" section of README.md; the key sets are the ``_keys`` tuples
of the ``_parse_*`` functions below, and ``case_spec.ANALYSIS_OPTIONS`` for the analyses
whose runners read ``spec.options`` (equilibrium, transient, continuation, stability_map).

This module holds the YAML loader and the rotor, bearing and analysis blocks; the
primitive value checks and :class:`CaseError` are in :mod:`gfb_casadi.case.checks`, the
option checks of the ``spec.options`` analyses in :mod:`gfb_casadi.case.options`.
"""
from __future__ import annotations

import difflib
import math
import re
from pathlib import Path
from types import MappingProxyType

import numpy as np
import yaml

from gfb_casadi.case.specs import (  # noqa: F401  (re-exported: the Case objects)
    Material, ShaftSectionSpec, DiskSpec, Rayleigh, ReductionSpec,
    RotorSpec, LinearBearingSpec, FoilGeometry, Gas, FoilSupport,
    FoilMesh, FoilModelOptions, RingSpec, FoilBearingSpec, ModalSpec,
    CampbellSpec, UnbalanceMass, UnbalanceSpec, CoefficientsSpec, CoefficientsExcitedSpec,
    GenericAnalysisSpec, Case, ANALYSIS_OPTIONS, ANALYSIS_REQUIRED)
from gfb_casadi.case.checks import (  # noqa: F401  (CaseError re-exported)
    _NAME, CaseError, _block, _frozen, _int, _join, _list, _matrix, _node, _num, _nums,
    _opt, _range, _show, _str)
from gfb_casadi.case.options import _parse_options


# ---------------------------------------------------------------- YAML loading
class _Loader(yaml.SafeLoader):
    """SafeLoader that reads 1.0e7 as a float (YAML 1.2) and rejects duplicate keys."""


_Loader.yaml_implicit_resolvers = {k: [r for r in v if r[0] != "tag:yaml.org,2002:float"]
                                   for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                 |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                 |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                 |[-+]?\.(?:inf|Inf|INF)
                 |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _construct_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise CaseError(f"line {key_node.start_mark.line + 1}", f"duplicate key '{key}'")
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def load_case(path) -> Case:
    """Read and validate a case file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CaseError(str(path), "no such case file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise CaseError(str(path), f"cannot read case file: {err}") from None
    return parse_case(text, source=str(path))


def parse_case(text: str, source: str = "<string>") -> Case:
    """Validate the YAML ``text`` of a case; ``source`` names it in errors."""
    try:
        data = yaml.load(text, Loader=_Loader)
    except CaseError as err:
        raise CaseError(f"{source}, {err.path}", err.message) from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"{source}, line {mark.line + 1}" if mark is not None else source
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise CaseError(where, f"YAML syntax error: {problem}") from None
    if not isinstance(data, dict):
        raise CaseError(source, "a case file must be a YAML mapping with keys "
                                "name, rotor, bearings, analyses")
    try:
        return _parse_root(data, text, source)
    except CaseError as err:
        line = _line_of(text, err.path)
        if line is None:
            raise
        raise CaseError(err.path, f"{err.message} (line {line})") from None


def _line_of(text, path):
    """Line number (from 1) of the YAML node at ``path``, or of its nearest parent."""
    lines = {}

    def walk(node, p):
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                q = _join(p, key.value)
                lines[q] = key.start_mark.line + 1
                walk(value, q)
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                lines[f"{p}[{i}]"] = item.start_mark.line + 1
                walk(item, f"{p}[{i}]")
    walk(yaml.compose(text, Loader=_Loader), "")
    while path:
        if path in lines:
            return lines[path]
        parent = re.sub(r"(\.?[^.\[\]]+|\[\d+\])$", "", path)   # drop the last part
        if parent == path:
            return None
        path = parent
    return None


def _parse_root(data, text, source):
    d = _block(data, "", ("name", "rotor", "bearings", "analyses"), ("name", "analyses"))
    name = _str(d["name"], "name")
    if not _NAME.fullmatch(name):
        raise CaseError("name", f"must use only letters, digits, '_', '-', '.' (not first), "
                                 f"got {name!r}")
    rotor = _parse_rotor(d["rotor"], "rotor") if d.get("rotor") is not None else None
    bearings = _parse_bearings(d.get("bearings") or [], rotor)
    analyses = _parse_analyses(d["analyses"], rotor, bearings)
    return Case(name=name, rotor=rotor, bearings=bearings, analyses=analyses,
                text=text, source=source)


# ---------------------------------------------------------------- rotor
def _parse_material(name, d, path):
    d = _block(d, path, ("youngs_modulus", "shear_modulus", "poisson_ratio", "density"),
               ("youngs_modulus", "density"))
    e = _num(d["youngs_modulus"], _join(path, "youngs_modulus"), gt=0)
    nu = _opt(d, "poisson_ratio", path, _num, gt=-1.0, lt=0.5)
    if d.get("shear_modulus") is not None:
        g = _num(d["shear_modulus"], _join(path, "shear_modulus"), gt=0)
    elif nu is not None:
        g = e / (2.0 * (1.0 + nu))
    else:
        raise CaseError(_join(path, "shear_modulus"), "required key missing "
                        "(give shear_modulus or poisson_ratio)")
    return Material(name, e, g, _num(d["density"], _join(path, "density"), gt=0), nu)


def _material_ref(value, path, materials):
    name = _str(value, path)
    if name not in materials:
        near = difflib.get_close_matches(name, list(materials), n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise CaseError(path, f"no material '{name}' in rotor.materials "
                              f"({', '.join(materials) or 'none defined'}){hint}")
    return materials[name]


def _parse_section(d, path, materials):
    _keys = ("length", "outer_diameter", "inner_diameter", "elements", "material",
             "stiffness_outer_diameter", "stiffness_inner_diameter", "shear_factor")
    d = _block(d, path, _keys, ("length", "outer_diameter"))
    do = _num(d["outer_diameter"], _join(path, "outer_diameter"), gt=0)
    di = _opt(d, "inner_diameter", path, _num, 0.0, ge=0)
    if di >= do:
        raise CaseError(_join(path, "inner_diameter"),
                        f"must be < outer_diameter ({do:g}), got {di:g}")
    sdo = _opt(d, "stiffness_outer_diameter", path, _num, gt=0)
    sdi = _opt(d, "stiffness_inner_diameter", path, _num, ge=0)
    if (sdi if sdi is not None else di) >= (sdo if sdo is not None else do):
        raise CaseError(_join(path, "stiffness_inner_diameter"),
                        "must be < the stiffness outer diameter")
    if d.get("material") is None:
        if len(materials) != 1:
            raise CaseError(_join(path, "material"), "required key missing "
                            "(it may be left out only when one material is defined)")
        material = next(iter(materials.values()))
    else:
        material = _material_ref(d["material"], _join(path, "material"), materials)
    return ShaftSectionSpec(
        length=_num(d["length"], _join(path, "length"), gt=0), outer_diameter=do,
        inner_diameter=di, elements=_opt(d, "elements", path, _int, 1, ge=1),
        material=material, stiffness_outer_diameter=sdo, stiffness_inner_diameter=sdi,
        shear_factor=_opt(d, "shear_factor", path, _num, gt=0))


def _parse_disk(d, path, materials, n_node):
    _keys = ("node", "mass", "polar_inertia", "diametral_inertia",
             "outer_diameter", "inner_diameter", "width", "material")
    d = _block(d, path, _keys, ("node",))
    node = _node(d["node"], _join(path, "node"), n_node)
    if d.get("mass") is not None:
        for key in ("outer_diameter", "inner_diameter", "width", "material"):
            if key in d:
                raise CaseError(_join(path, key), "give a disk either by mass, polar_inertia,"
                                " diametral_inertia or by geometry, not both")
        _block(d, path, _keys, ("polar_inertia", "diametral_inertia"))
        return DiskSpec(node, _num(d["mass"], _join(path, "mass"), gt=0),
                        _num(d["polar_inertia"], _join(path, "polar_inertia"), ge=0),
                        _num(d["diametral_inertia"], _join(path, "diametral_inertia"), ge=0))
    if d.get("outer_diameter") is None:
        raise CaseError(_join(path, "mass"), "required key missing (give mass, polar_inertia,"
                        " diametral_inertia, or outer_diameter, width, material)")
    _block(d, path, _keys, ("outer_diameter", "width", "material"))
    do = _num(d["outer_diameter"], _join(path, "outer_diameter"), gt=0)
    di = _opt(d, "inner_diameter", path, _num, 0.0, ge=0)
    if di >= do:
        raise CaseError(_join(path, "inner_diameter"),
                        f"must be < outer_diameter ({do:g}), got {di:g}")
    w = _num(d["width"], _join(path, "width"), gt=0)
    mat = _material_ref(d["material"], _join(path, "material"), materials)
    mass = mat.density * math.pi / 4.0 * (do ** 2 - di ** 2) * w
    polar = mass * (do ** 2 + di ** 2) / 8.0
    return DiskSpec(node, mass, polar, polar / 2.0 + mass * w ** 2 / 12.0, do, di, w, mat)


def _parse_rotor(d, path):
    d = _block(d, path, ("materials", "shaft", "disks", "rayleigh", "gravity", "reduction"),
               ("materials", "shaft"))
    mpath = _join(path, "materials")
    mats = _block(d["materials"], mpath, tuple(str(k) for k in d["materials"])
                  if isinstance(d["materials"], dict) else ())
    if not mats:
        raise CaseError(mpath, "must define at least one material")
    materials = {str(k): _parse_material(str(k), v, f"{mpath}.{k}") for k, v in mats.items()}
    spath = _join(path, "shaft")
    shaft = tuple(_parse_section(s, f"{spath}[{i}]", materials)
                  for i, s in enumerate(_list(d["shaft"], spath)))
    n_node = sum(s.elements for s in shaft) + 1
    dpath = _join(path, "disks")
    disks = tuple(_parse_disk(x, f"{dpath}[{i}]", materials, n_node)
                  for i, x in enumerate(_list(d.get("disks") or [], dpath, nonempty=False)))
    rpath = _join(path, "rayleigh")
    r = _block(d.get("rayleigh") or {}, rpath, ("alpha", "beta"))
    rayleigh = Rayleigh(_opt(r, "alpha", rpath, _num, 0.0, ge=0),
                        _opt(r, "beta", rpath, _num, 0.0, ge=0))
    reduction = None
    if d.get("reduction") is not None:
        rp = _join(path, "reduction")
        red = _block(d["reduction"], rp, ("method", "masters", "modes"), ("method",))
        method = _str(red["method"], _join(rp, "method"), ("guyan", "component_modes"))
        mp = _join(rp, "masters")
        masters = tuple(_node(v, f"{mp}[{i}]", n_node)
                        for i, v in enumerate(_list(red.get("masters") or [], mp,
                                                    nonempty=False)))
        if method == "component_modes" and red.get("modes") is None:
            raise CaseError(_join(rp, "modes"), "required key missing for component_modes")
        reduction = ReductionSpec(method, masters, _opt(red, "modes", rp, _int, 0, ge=1))
    return RotorSpec(MappingProxyType(materials), shaft, disks, rayleigh,
                     _opt(d, "gravity", path, _num, 9.81, ge=0), reduction)


# ---------------------------------------------------------------- bearings
def _parse_linear(d, path, name, node):
    _keys = ("name", "type", "node", "stiffness", "damping", "speeds")
    d = _block(d, path, _keys, ("stiffness",))
    k = _matrix(d["stiffness"], _join(path, "stiffness"))
    c = _matrix(d["damping"], _join(path, "damping")) if d.get("damping") is not None \
        else _frozen(np.zeros((2, 2)))
    speeds = None
    if d.get("speeds") is not None:
        speeds = _nums(d["speeds"], _join(path, "speeds"), ge=0)
        if any(b <= a for a, b in zip(speeds, speeds[1:])):
            raise CaseError(_join(path, "speeds"), "must be strictly increasing")
    for key, m in (("stiffness", k), ("damping", c)):
        if m.ndim == 3 and (speeds is None or len(m) != len(speeds)):
            raise CaseError(_join(path, key), f"a table of {len(m)} matrices needs "
                            f"'speeds' with {len(m)} entries")
    return LinearBearingSpec(name, "linear", node, k, c, speeds)


def _parse_foil(d, path, name, node):
    _keys = ("name", "type", "node", "geometry", "gas", "foil", "mesh", "model", "ring")
    d = _block(d, path, _keys, ("geometry", "gas", "foil"))
    p = _join(path, "geometry")
    g = _block(d["geometry"], p, ("radius", "length", "clearance", "foil_start_angle"),
               ("radius", "length", "clearance", "foil_start_angle"))
    geometry = FoilGeometry(*(_num(g[k], _join(p, k), gt=0) for k in
                              ("radius", "length", "clearance")),
                            _num(g["foil_start_angle"], _join(p, "foil_start_angle")))
    p = _join(path, "gas")
    g = _block(d["gas"], p, ("ambient_pressure", "viscosity"), ("ambient_pressure",
                                                                 "viscosity"))
    gas = Gas(_num(g["ambient_pressure"], _join(p, "ambient_pressure"), gt=0),
              _num(g["viscosity"], _join(p, "viscosity"), gt=0))
    p = _join(path, "foil")
    f = _block(d["foil"], p, ("compliance", "bump_stiffness", "loss_factor"))
    if (f.get("compliance") is None) == (f.get("bump_stiffness") is None):
        raise CaseError(_join(p, "compliance"), "give exactly one of compliance, "
                                                "bump_stiffness")
    foil = FoilSupport(_opt(f, "compliance", p, _num, ge=0),
                       _opt(f, "bump_stiffness", p, _num, gt=0),
                       _opt(f, "loss_factor", p, _num, 0.0, ge=0))
    p = _join(path, "mesh")
    m = _block(d.get("mesh") or {}, p, ("n_theta", "n_z"))
    mesh = FoilMesh(_opt(m, "n_theta", p, _int, 43, ge=4), _opt(m, "n_z", p, _int, 23, ge=2))
    p = _join(path, "model")
    m = _block(d.get("model") or {}, p, ("couette", "subambient_forces", "clamp_width",
                                         "axial_shape", "foil_model"))
    model = FoilModelOptions(_opt(m, "couette", p, _str, "central",
                                  choices=("central", "upwind")),
                             _opt(m, "subambient_forces", p, _str, "discard",
                                  choices=("discard", "integrate")),
                             _opt(m, "clamp_width", p, _num, 5.0e-4, gt=0),
                             _opt(m, "axial_shape", p, _num, 1.0, gt=0),
                             _opt(m, "foil_model", p, _str, "local",
                                  choices=("local", "axial_mean")))
    ring = None
    if d.get("ring") is not None:
        p = _join(path, "ring")
        r = _block(d["ring"], p, ("inner_radius", "outer_radius", "width", "youngs_modulus",
                                  "poisson_ratio"),
                   ("inner_radius", "outer_radius", "width", "youngs_modulus"))
        ri, ro = (_num(r[k], _join(p, k), gt=0) for k in ("inner_radius", "outer_radius"))
        if ri >= ro:
            raise CaseError(_join(p, "inner_radius"),
                            f"must be < outer_radius ({ro:g}), got {ri:g}")
        ring = RingSpec(ri, ro, _num(r["width"], _join(p, "width"), gt=0),
                        _num(r["youngs_modulus"], _join(p, "youngs_modulus"), gt=0),
                        _opt(r, "poisson_ratio", p, _num, 0.3, gt=-1.0, lt=0.5))
    return FoilBearingSpec(name, "foil", node, geometry, gas, foil, mesh, model, ring)


def _parse_bearings(value, rotor):
    out, names = [], {}
    n_node = rotor.n_node if rotor is not None else None
    for i, d in enumerate(_list(value, "bearings", nonempty=False)):
        path = f"bearings[{i}]"
        if not isinstance(d, dict):
            raise CaseError(path, f"must be a mapping with name, type and the bearing's "
                                  f"keys, got {_show(d)}")
        _block(d, path, tuple(d), ("name", "type"))     # keys are checked per type below
        name = _str(d["name"], _join(path, "name"))
        if name in names:
            raise CaseError(_join(path, "name"), f"duplicate bearing name '{name}' "
                                                 f"(also bearings[{names[name]}])")
        names[name] = i
        kind = _str(d["type"], _join(path, "type"), ("linear", "foil"))
        node = None
        if rotor is not None:
            if d.get("node") is None:
                raise CaseError(_join(path, "node"), "required key missing (on a rotor)")
            node = _node(d["node"], _join(path, "node"), n_node)
        elif d.get("node") is not None:
            node = _int(d["node"], _join(path, "node"), ge=0)
        parse = _parse_linear if kind == "linear" else _parse_foil
        out.append(parse(d, path, name, node))
    return tuple(out)


# ---------------------------------------------------------------- analyses
ANALYSIS_TYPES = ("modal", "campbell", "unbalance", "coefficients", "coefficients_excited",
                  "equilibrium", "transient", "continuation", "stability_map")
ROTOR_ANALYSES = ("modal", "campbell", "unbalance", "equilibrium", "transient",
                  "continuation", "stability_map")


def _speed_range(d, path):
    return _range(d["speed_range"], _join(path, "speed_range"))


def _bearing_ref(value, p, bearings, foil=True):
    name = _str(value, p)
    names = [b.name for b in bearings]
    if name not in names:
        near = difflib.get_close_matches(name, names, n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise CaseError(p, f"no bearing named '{name}' (bearings: "
                           f"{', '.join(names) or 'none'}){hint}")
    if foil and bearings[names.index(name)].type != "foil":
        raise CaseError(p, f"bearing '{name}' must be of type foil")
    return name


def _load_and_speeds(d, path, bearings, rotor):
    name = _bearing_ref(d["bearing"], _join(path, "bearing"), bearings)
    if d.get("load") is not None and d.get("load_newton") is not None:
        raise CaseError(_join(path, "load_newton"), "give either load or load_newton")
    load = _opt(d, "load", path, _num, gt=0)
    load_n = _opt(d, "load_newton", path, _num, gt=0)
    on_rotor = rotor is not None and next(b for b in bearings if b.name == name).node is not None
    if load is None and load_n is None and not on_rotor:
        raise CaseError(_join(path, "load"), "required key missing (give load or "
                        "load_newton; only a bearing on a rotor takes its static reaction)")
    if (d.get("bearing_numbers") is None) == (d.get("speeds") is None):
        raise CaseError(_join(path, "bearing_numbers"), "give exactly one of "
                                                         "bearing_numbers, speeds")
    return dict(bearing=name, load=load, load_newton=load_n,
                bearing_numbers=_opt(d, "bearing_numbers", path, _nums, gt=0),
                speeds=_opt(d, "speeds", path, _nums, gt=0),
                whirl_ratio=_opt(d, "whirl_ratio", path, _num, 1.0))


def _parse_analysis(d, path, kind, name, rotor, bearings, earlier=None):
    earlier = {} if earlier is None else earlier   # name -> type, listed before
    n_node = rotor.n_node if rotor is not None else None
    base = ("name", "type")
    if kind == "modal":
        d = _block(d, path, base + ("speeds", "modes"), ("speeds",))
        return ModalSpec(name, kind, _nums(d["speeds"], _join(path, "speeds"), ge=0),
                         _opt(d, "modes", path, _int, 6, ge=1))
    if kind == "campbell":
        d = _block(d, path, base + ("speed_range", "n_speeds", "modes"), ("speed_range",))
        return CampbellSpec(name, kind, _speed_range(d, path),
                            _opt(d, "n_speeds", path, _int, 50, ge=2),
                            _opt(d, "modes", path, _int, 6, ge=1))
    if kind == "unbalance":
        d = _block(d, path, base + ("speed_range", "n_speeds", "unbalances", "iso_grade",
                                    "service_speed", "node", "output_nodes"),
                   ("speed_range",))
        masses, grade = None, d.get("iso_grade")
        if (d.get("unbalances") is None) == (grade is None):
            raise CaseError(_join(path, "unbalances"), "give either unbalances or "
                            "iso_grade with service_speed and node")
        if grade is None:
            for key in ("service_speed", "node"):
                if key in d:
                    raise CaseError(_join(path, key), "only with iso_grade")
            up = _join(path, "unbalances")
            masses = []
            for i, u in enumerate(_list(d["unbalances"], up)):
                p = f"{up}[{i}]"
                u = _block(u, p, ("node", "mass_eccentricity", "phase"),
                           ("node", "mass_eccentricity"))
                masses.append(UnbalanceMass(_node(u["node"], _join(p, "node"), n_node),
                                            _num(u["mass_eccentricity"],
                                                 _join(p, "mass_eccentricity"), ge=0),
                                            _opt(u, "phase", p, _num, 0.0)))
            masses = tuple(masses)
        else:
            _block(d, path, tuple(d), ("service_speed", "node"))
        node = _opt(d, "node", path, _node, n_node=n_node)
        op = _join(path, "output_nodes")
        if d.get("output_nodes") is None:
            outs = tuple(sorted({u.node for u in masses} if masses else {node}))
        else:
            outs = tuple(_node(v, f"{op}[{i}]", n_node)
                         for i, v in enumerate(_list(d["output_nodes"], op)))
        return UnbalanceSpec(name, kind, _speed_range(d, path),
                             _opt(d, "n_speeds", path, _int, 100, ge=2), masses,
                             _opt(d, "iso_grade", path, _num, gt=0),
                             _opt(d, "service_speed", path, _num, gt=0), node, outs)
    if kind == "coefficients":
        d = _block(d, path, base + ("bearing", "load", "load_newton", "bearing_numbers",
                                    "speeds", "compliances", "whirl_ratio"), ("bearing",))
        common = _load_and_speeds(d, path, bearings, rotor)
        return CoefficientsSpec(name, kind, compliances=_opt(d, "compliances", path, _nums,
                                                             ge=0), **common)
    if kind == "coefficients_excited":
        d = _block(d, path, base + ("bearing", "load", "load_newton", "bearing_numbers",
                                    "speeds", "excitation_frequencies", "dh_over_clearance",
                                    "n_phase", "whirl_ratio"),
                   ("bearing", "excitation_frequencies", "dh_over_clearance"))
        common = _load_and_speeds(d, path, bearings, rotor)
        return CoefficientsExcitedSpec(
            name, kind, excitation_frequencies=_nums(d["excitation_frequencies"],
                                                     _join(path, "excitation_frequencies"),
                                                     gt=0),
            dh_over_clearance=_num(d["dh_over_clearance"], _join(path, "dh_over_clearance"),
                                   ge=0, lt=1),
            n_phase=_opt(d, "n_phase", path, _int, 24, ge=2), **common)
    return _parse_options(d, path, kind, name, n_node, bearings, earlier)


def _parse_analyses(value, rotor, bearings):
    out, names = [], {}
    for i, d in enumerate(_list(value, "analyses")):
        path = f"analyses[{i}]"
        if not isinstance(d, dict):
            raise CaseError(path, f"must be a mapping with name, type and the analysis's "
                                  f"keys, got {_show(d)}")
        for key in ("name", "type"):
            if d.get(key) is None:
                raise CaseError(_join(path, key), "required key missing")
        name = _str(d["name"], _join(path, "name"))
        if not _NAME.fullmatch(name):
            raise CaseError(_join(path, "name"), f"must use only letters, digits, '_', "
                                                 f"'-', '.' (not first), got {name!r}")
        if name in names:
            raise CaseError(_join(path, "name"), f"duplicate analysis name '{name}' "
                                                 f"(also analyses[{names[name]}])")
        names[name] = i
        kind = _str(d["type"], _join(path, "type"), ANALYSIS_TYPES)
        if kind in ROTOR_ANALYSES and rotor is None:
            raise CaseError(_join(path, "type"), f"analysis type '{kind}' needs a rotor block")
        out.append(_parse_analysis(d, path, kind, name, rotor, bearings,
                                   {a.name: a.type for a in out}))
    return tuple(out)

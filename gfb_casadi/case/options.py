"""Option checks of the analyses whose runners read ``spec.options``.

``_parse_options`` builds the :class:`GenericAnalysisSpec` of an equilibrium, transient,
continuation or stability_map analysis: each key is checked against its
``case_spec.ANALYSIS_OPTIONS`` entry through ``_CHECKS`` (outputs, modulations, references
to earlier analyses, unbalances, ...), then the rules between keys (either/only/need).
"""
from __future__ import annotations

import difflib
import re
from types import MappingProxyType

from gfb_casadi.case.checks import (
    CaseError, _block, _bool, _int, _join, _list, _matrix, _node, _num, _nums, _opt,
    _range, _str)
from gfb_casadi.case.specs import ANALYSIS_OPTIONS, ANALYSIS_REQUIRED, GenericAnalysisSpec


def _outputs(value, p, env):
    """Output names ``bearing.<name>.x|y`` (a rotor bearing) or ``rotor.node<k>.x|y``."""
    names = [b.name for b in env["bearings"] if b.node is not None]
    for i, out in enumerate(_list(value, p)):
        q, parts = f"{p}[{i}]", _str(out, f"{p}[{i}]").split(".")
        ok = len(parts) == 3 and parts[2] in ("x", "y") and (
            parts[0] == "bearing" or (parts[0] == "rotor" and re.fullmatch(r"node\d+",
                                                                          parts[1])))
        if not ok:
            raise CaseError(q, f"must be bearing.<name>.x|y or rotor.node<k>.x|y, got {out!r}")
        if parts[0] == "bearing" and parts[1] not in names:
            near = difflib.get_close_matches(parts[1], names, n=1)
            hint = f"; did you mean 'bearing.{near[0]}.{parts[2]}'?" if near else ""
            raise CaseError(q, f"no rotor bearing named '{parts[1]}' (bearings: "
                               f"{', '.join(names) or 'none'}){hint}")
        if parts[0] == "rotor":
            _node(int(parts[1][4:]), q, env["n_node"])


def _coefficient_modulation(value, p):
    """{delta_k, delta_c, phase_k, phase_c}: each a number or a 2x2 matrix."""
    for key, v in _block(value, p, ("delta_k", "delta_c", "phase_k", "phase_c")).items():
        if isinstance(v, list):
            if _matrix(v, _join(p, key)).ndim != 2:
                raise CaseError(_join(p, key), "must be a number or a 2x2 matrix")
        else:
            _num(v, _join(p, key))


def _modulation(value, p, env):
    names = tuple(b.name for b in env["bearings"] if b.node is not None)
    coeffs = ("delta_k", "delta_c", "phase_k", "phase_c")
    d = _block(value, p, coeffs + names)
    _coefficient_modulation({k: v for k, v in d.items() if k in coeffs}, p)
    for name in names:
        if d.get(name) is not None:
            _coefficient_modulation(d[name], _join(p, name))


def _analysis_ref(value, p, env, type):
    name, earlier = _str(value, p), env["earlier"]
    if name not in earlier:
        near = difflib.get_close_matches(name, list(earlier), n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise CaseError(p, f"no analysis named '{name}' before this one (it is read from "
                           f"the result file, so it must run first){hint}")
    if earlier[name] != type:
        raise CaseError(p, f"analysis '{name}' must be of type {type}, "
                           f"not {earlier[name]}")


def _modulation_from(value, p, env):
    d = _block(value, p, ("analysis", "speed", "excitation_frequency"),
               ("analysis", "speed", "excitation_frequency"))
    _analysis_ref(d["analysis"], _join(p, "analysis"), env, "coefficients_excited")
    for key in ("speed", "excitation_frequency"):
        _num(d[key], _join(p, key), gt=0)


def _unbalance_list(value, p, env):
    for i, u in enumerate(_list(value, p)):
        q = f"{p}[{i}]"
        u = _block(u, q, ("node", "mass_eccentricity", "phase"), ("node", "mass_eccentricity"))
        _node(u["node"], _join(q, "node"), env["n_node"])
        _num(u["mass_eccentricity"], _join(q, "mass_eccentricity"), ge=0)
        _opt(u, "phase", q, _num)


def _displacement(value, p, env):
    d = _block(value, p, ("node", "x", "y"))
    _opt(d, "node", p, _node, n_node=env["n_node"])
    for key in ("x", "y"):
        _opt(d, key, p, _num)


def _ntst(value, p, env):
    if value != "auto":
        if isinstance(value, str):
            raise CaseError(p, f"must be auto or an integer >= 1, got {value!r}")
        _int(value, p, ge=1)


_CHECKS = {
    "num": lambda v, p, env, **kw: _num(v, p, **kw),
    "int": lambda v, p, env, **kw: _int(v, p, **kw),
    "nums": lambda v, p, env, **kw: _nums(v, p, **kw),
    "range": lambda v, p, env, **kw: _range(v, p, **kw),
    "bool": lambda v, p, env: _bool(v, p),
    "choice": lambda v, p, env, choices: _str(v, p, choices),
    "node": lambda v, p, env: _node(v, p, env["n_node"]),
    "nodes": lambda v, p, env: [_node(x, f"{p}[{i}]", env["n_node"])
                                for i, x in enumerate(_list(v, p))],
    "unbalances": _unbalance_list, "displacement": _displacement, "outputs": _outputs,
    "modulation": _modulation, "modulation_from": _modulation_from, "ntst": _ntst,
    "analysis": _analysis_ref}


def _either(opts, path, a, b):
    if a in opts and b in opts:
        raise CaseError(_join(path, b), f"give either {a} or {b}, not both")


def _only(opts, path, keys, condition):
    for key in keys:
        if key in opts:
            raise CaseError(_join(path, key), f"only with {condition}")


def _need(opts, path, keys, condition):
    for key in keys:
        if key not in opts:
            raise CaseError(_join(path, key), f"required key missing ({condition})")


def _unbalance_rules(opts, path):
    _either(opts, path, "unbalances", "iso_grade")
    if "iso_grade" in opts:
        _need(opts, path, ("service_speed", "node"), "with iso_grade")
    else:
        _only(opts, path, ("service_speed", "node"), "iso_grade")


def _parse_options(d, path, kind, name, n_node, bearings, earlier):
    """A GenericAnalysisSpec whose options are the analysis's keys, checked against
    ``ANALYSIS_OPTIONS[kind]``; null values count as absent (the runner's default)."""
    schema = ANALYSIS_OPTIONS[kind]
    d = _block(d, path, ("name", "type") + tuple(schema), ANALYSIS_REQUIRED.get(kind, ()))
    opts = {k: v for k, v in d.items() if k not in ("name", "type") and v is not None}
    env = {"n_node": n_node, "bearings": bearings, "earlier": earlier}
    for key, value in opts.items():
        check, kw = schema[key]
        _CHECKS[check](value, _join(path, key), env, **kw)
    if kind == "transient":
        mode = opts.get("mode", "run_up")
        if mode == "run_up":
            _need(opts, path, ("speed_range", "acceleration"), "with mode run_up")
            _only(opts, path, ("speed", "revolutions"), "mode constant_speed or "
                                                        "initial_value")
        else:
            _need(opts, path, ("speed",), f"with mode {mode}")
            _only(opts, path, ("speed_range", "acceleration"), "mode run_up")
        if mode != "initial_value":
            _only(opts, path, ("initial_displacement",), "mode initial_value")
    if kind in ("transient", "continuation", "stability_map"):
        _unbalance_rules(opts, path)
    if kind in ("continuation", "stability_map"):
        _either(opts, path, "excitation_frequencies", "excitation_frequency_range")
        if "excitation_frequency_range" not in opts:
            _only(opts, path, ("n_excitation_frequencies",), "excitation_frequency_range")
        _either(opts, path, "deltas", "delta")
        _either(opts, path, "modulation", "modulation_from")
        if opts.get("model") == "nonlinear":     # the rings excite the foil bearings
            _only(opts, path, ("modulation", "modulation_from", "table_points"),
                  "model linear")
    return GenericAnalysisSpec(name, kind, MappingProxyType(opts))

"""YAML case files -> frozen dataclasses, validated against the schema.

``load_case(path)`` and ``parse_case(text, source)`` return a
:class:`gfb_casadi.case.schema.case.Case`. Attributes mirror the YAML keys exactly
(defaults applied); nested blocks are nested frozen dataclasses, lists are tuples, 2x2
matrices are read-only numpy arrays; absent optional blocks are ``None``. Every problem
raises :class:`CaseError` whose ``str`` is one line naming the YAML path and line:
``rotor.shaft[2].outer_diameter: must be > 0, got -0.01 (line 9)``.

:func:`parse_block` reads any block of the schema (:mod:`gfb_casadi.case.schema`): unknown
keys are refused with the nearest valid key suggested, required keys checked, each value
checked by its kind (:func:`check_value`), then the block's own rules (``finish``).
"""
from __future__ import annotations

import difflib
import re
from pathlib import Path
from types import MappingProxyType

from .checks import (NAME, CaseError, boolean, integer, join, mapping, matrix, node,
                     number, number_range, numbers, sequence, show, string)
from .reader import line_of, read_yaml
from .schema import Env, keys_of
from .schema.analyses import ANALYSIS_SPECS, ANALYSIS_TYPES, ROTOR_ANALYSES
from .schema.bearings import BEARING_SPECS, BEARING_TYPES
from .schema.case import Case
from .schema.limits import MAX_CASE_BYTES


def load_case(path) -> Case:
    """Read and validate a case file."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_CASE_BYTES:
            raise CaseError(str(path), f"the case file has {size} bytes; at most "
                                       f"{MAX_CASE_BYTES} (1 MiB)")
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CaseError(str(path), "no such case file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise CaseError(str(path), f"cannot read case file: {err}") from None
    return parse_case(text, source=str(path))


def parse_case(text: str, source: str = "<string>") -> Case:
    """Validate the YAML ``text`` of a case; ``source`` names it in errors."""
    data = read_yaml(text, source)
    if not isinstance(data, dict):
        raise CaseError(source, "a case file must be a YAML mapping with keys "
                                "name, rotor, bearings, analyses")
    try:
        return parse_block(Case, data, "", Env(), extra={"text": text, "source": source})
    except RecursionError:
        raise CaseError(source, "nested too deeply") from None
    except CaseError as err:
        line = line_of(text, err.path)
        if line is None:
            raise
        raise CaseError(err.path, f"{err.message} (line {line})") from None


def parse_block(cls, value, path: str, env: Env, extra: dict | None = None):
    """The block ``cls`` (a schema dataclass) from the YAML mapping ``value`` at ``path``.

    extra: values of fields that are not YAML keys (a material's name)."""
    keys = keys_of(cls)
    names = tuple(n for n, _ in keys)
    d = mapping(value, path, names, tuple(n for n, k in keys if k.required))
    given = {n for n in names if d.get(n) is not None}
    values = dict(extra or {})
    for name, k in keys:
        values[name] = check_value(k, d[name], join(path, name), env) if name in given \
            else k.default
        if hasattr(cls, "on_field"):
            cls.on_field(name, values[name], env)
    if hasattr(cls, "finish"):
        values = cls.finish(values, given, path, env)
    return cls(**values)


def check_value(k, value, path: str, env: Env):
    """A YAML value checked and converted by the kind of its key ``k``."""
    b = dict(k.bounds)
    kind = k.kind
    if kind == "num":
        return number(value, path, **b)
    if kind == "int":
        return integer(value, path, **b)
    if kind == "bool":
        return boolean(value, path)
    if kind == "choice":
        return string(value, path, k.choices)
    if kind == "name":
        return _name(value, path)
    if kind == "label":
        return string(value, path)
    if kind == "nums":
        return numbers(value, path, nonempty=k.nonempty, max_items=k.max_items, **b)
    if kind == "range":
        return number_range(value, path, gt=b.get("gt"))
    if kind == "node":
        return node(value, path, env.n_node)
    if kind == "nodes":
        return tuple(node(x, f"{path}[{i}]", env.n_node) for i, x in
                     enumerate(sequence(value, path, nonempty=k.nonempty,
                                        max_items=k.max_items)))
    if kind == "matrix":
        return matrix(value, path)
    if kind == "block":
        return parse_block(k.spec, value, path, env)
    if kind == "blocks":
        return tuple(parse_block(k.spec, x, f"{path}[{i}]", env) for i, x in
                     enumerate(sequence(value, path, nonempty=k.nonempty,
                                        max_items=k.max_items)))
    return _CHECKS[kind](k, value, path, env)


def _name(value, path):
    name = string(value, path)
    if not NAME.fullmatch(name):
        raise CaseError(path, f"must use only letters, digits, '_', '-', '.' (not first), "
                              f"got {name!r}")
    return name


def _reference(name, known, path, what):
    """``name`` if it is in ``known``, else the error with the nearest suggested."""
    if name not in known:
        near = difflib.get_close_matches(name, list(known), n=1)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise CaseError(path, f"{what}{hint}")
    return name


def _materials(k, value, path, env):
    names = tuple(str(x) for x in value) if isinstance(value, dict) else ()
    d = mapping(value, path, names)
    if not d:
        raise CaseError(path, "must define at least one material")
    if len(d) > k.max_items:
        raise CaseError(path, f"must define at most {k.max_items} materials, got {len(d)}")
    return MappingProxyType({str(n): parse_block(k.spec, v, f"{path}.{n}", env,
                                                 extra={"name": str(n)})
                             for n, v in d.items()})


def _material(k, value, path, env):
    name = string(value, path)
    known = env.materials
    _reference(name, known, path, f"no material '{name}' in rotor.materials "
                                  f"({', '.join(known) or 'none defined'})")
    return known[name]


def _bearing(k, value, path, env):
    name = string(value, path)
    names = [b.name for b in env.bearings]
    _reference(name, names, path, f"no bearing named '{name}' (bearings: "
                                  f"{', '.join(names) or 'none'})")
    if env.bearings[names.index(name)].type != "foil":
        raise CaseError(path, f"bearing '{name}' must be of type foil")
    return name


def _analysis(k, value, path, env):
    name = string(value, path)
    _reference(name, env.earlier, path, f"no analysis named '{name}' before this one (it "
                                        "is read from the result file, so it must run "
                                        "first)")
    if env.earlier[name] != k.ref:
        raise CaseError(path, f"analysis '{name}' must be of type {k.ref}, "
                              f"not {env.earlier[name]}")
    return name


def _outputs(k, value, path, env):
    """Output names ``bearing.<name>.x|y`` (a rotor bearing) or ``rotor.node<k>.x|y``."""
    names = [b.name for b in env.bearings if b.node is not None]
    out = []
    for i, item in enumerate(sequence(value, path, max_items=k.max_items)):
        q, parts = f"{path}[{i}]", string(item, f"{path}[{i}]").split(".")
        ok = len(parts) == 3 and parts[2] in ("x", "y") and (
            parts[0] == "bearing" or (parts[0] == "rotor" and re.fullmatch(r"node\d+",
                                                                          parts[1])))
        if not ok:
            raise CaseError(q, f"must be bearing.<name>.x|y or rotor.node<k>.x|y, "
                               f"got {item!r}")
        if parts[0] == "bearing" and parts[1] not in names:
            near = difflib.get_close_matches(parts[1], names, n=1)
            hint = f"; did you mean 'bearing.{near[0]}.{parts[2]}'?" if near else ""
            raise CaseError(q, f"no rotor bearing named '{parts[1]}' (bearings: "
                               f"{', '.join(names) or 'none'}){hint}")
        if parts[0] == "rotor":
            node(int(parts[1][4:]), q, env.n_node)
        out.append(item)
    return tuple(out)


_MODULATED = ("delta_k", "delta_c", "phase_k", "phase_c")


def _coefficient_modulation(value, path):
    """{delta_k, delta_c, phase_k, phase_c}: each a number or a 2x2 matrix."""
    for key, v in mapping(value, path, _MODULATED).items():
        if isinstance(v, list):
            if matrix(v, join(path, key)).ndim != 2:
                raise CaseError(join(path, key), "must be a number or a 2x2 matrix")
        else:
            number(v, join(path, key))


def _modulation(k, value, path, env):
    names = tuple(b.name for b in env.bearings if b.node is not None)
    d = mapping(value, path, _MODULATED + names)
    _coefficient_modulation({key: v for key, v in d.items() if key in _MODULATED}, path)
    for name in names:
        if d.get(name) is not None:
            _coefficient_modulation(d[name], join(path, name))
    return MappingProxyType(dict(d))


def _ntst(k, value, path, env):
    if value == "auto":
        return value
    if isinstance(value, str):
        raise CaseError(path, f"must be auto or an integer >= {k.bounds['ge']}, got {value!r}")
    return integer(value, path, **dict(k.bounds))


def _named_items(value, path, what, check_name, nonempty, max_items):
    """(path, mapping, type) of each entry of a list of named, typed blocks, after the
    checks they share: a mapping with ``name`` and ``type``, names unique."""
    names = {}
    for i, d in enumerate(sequence(value, path, nonempty=nonempty, max_items=max_items)):
        p = f"{path}[{i}]"
        if not isinstance(d, dict):
            raise CaseError(p, f"must be a mapping with name, type and the {what}'s keys, "
                               f"got {show(d)}")
        for key in ("name", "type"):
            if d.get(key) is None:
                raise CaseError(join(p, key), "required key missing")
        name = check_name(d["name"], join(p, "name"))
        if name in names:
            raise CaseError(join(p, "name"), f"duplicate {what} name '{name}' "
                                             f"(also {path}[{names[name]}])")
        names[name] = i
        yield p, d


def _bearings(k, value, path, env):
    out = []
    for p, d in _named_items(value, path, "bearing", string, False, k.max_items):
        kind = string(d["type"], join(p, "type"), BEARING_TYPES)
        out.append(parse_block(BEARING_SPECS[kind], d, p, env))
    return tuple(out)


def _analyses(k, value, path, env):
    out = []
    for p, d in _named_items(value, path, "analysis", _name, True, k.max_items):
        kind = string(d["type"], join(p, "type"), ANALYSIS_TYPES)
        if kind in ROTOR_ANALYSES and env.n_node is None:
            raise CaseError(join(p, "type"), f"analysis type '{kind}' needs a rotor block")
        env.earlier = {a.name: a.type for a in out}
        out.append(parse_block(ANALYSIS_SPECS[kind], d, p, env))
    return tuple(out)


_CHECKS = {"mapping": _materials, "material": _material, "bearing": _bearing,
           "analysis": _analysis, "outputs": _outputs, "modulation": _modulation,
           "ntst": _ntst, "bearings": _bearings, "analyses": _analyses}

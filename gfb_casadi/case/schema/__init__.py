"""The case-file schema: every key of every block, with its type, default, unit, bounds
and description, in one place.

Each block of a case file is a frozen dataclass (:mod:`.rotor`, :mod:`.bearings`,
:mod:`.analyses`) whose YAML keys are the fields made with :func:`key`; the field's
metadata is a :class:`Key`. The loader (:mod:`gfb_casadi.case.load`) validates a YAML
mapping against these keys and builds the dataclass, the README's case reference and the
JSON Schema of ``gfb schema`` are generated from them (:mod:`gfb_casadi.case.reference`).
Fields without ``key`` metadata are not YAML keys (a material's name, derived values).

A block class may define

- ``finish(cls, values, given, path, env) -> dict``: the rules between keys (either/or,
  only-with) and derived values, called with every key's value (defaults applied) and
  the set of keys the file gave; it raises :class:`gfb_casadi.case.checks.CaseError`;
- ``on_field(cls, name, value, env)``: called after each key is read, to extend the
  validation environment (the rotor's node count for the keys read after its shaft).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping


class _Required:
    def __repr__(self):
        return "REQUIRED"


REQUIRED = _Required()      # the default of a key that must be given

# Kinds of values (the loader has one check per kind):
#   num, int, bool, choice, name, label, nums, range, node, nodes, matrix: plain values
#   (name: a case or analysis name, also a file name; label: any non-empty string)
#   block, blocks, mapping: a nested block (a list of them, a name -> block mapping)
#   material, bearing, analysis: the name of a material, a bearing, an earlier analysis
#   outputs, modulation, ntst: the periodic analyses' output names, modulation, mesh
#   bearings, analyses: the two lists of blocks of several types (by their `type` key)
KINDS = ("num", "int", "bool", "choice", "name", "label", "nums", "range", "node", "nodes",
         "matrix", "block", "blocks", "mapping", "material", "bearing", "analysis",
         "outputs", "modulation", "ntst", "bearings", "analyses")


@dataclass(frozen=True)
class Key:
    """One YAML key. kind: one of :data:`KINDS`; default: the value when the key is
    absent or null (:data:`REQUIRED`: must be given); unit: SI unit ("" for none, "1"
    dimensionless); doc: the description; default_doc: how the docs show a default
    that is not a plain value (e.g. "synchronous"); choices: allowed strings; spec: the
    block class of block/blocks/mapping; bounds: gt/ge/lt/le of numbers (each entry of
    a list); ref: the analysis type an ``analysis`` key names; nonempty: a list must
    not be empty."""
    kind: str
    default: Any = REQUIRED
    unit: str = ""
    doc: str = ""
    default_doc: str = ""
    choices: tuple = ()
    spec: type | None = None
    bounds: Mapping = field(default_factory=dict)
    ref: str = ""
    nonempty: bool = True
    max_items: int = 10_000

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


def key(kind: str, default=REQUIRED, unit: str = "", doc: str = "", *, default_doc="",
        choices=(), spec=None, ref="", nonempty=True, max_items=10_000, **bounds):
    """A dataclass field that is a YAML key (see :class:`Key`); ``bounds``: gt, ge, lt, le."""
    if kind not in KINDS:
        raise ValueError(f"unknown key kind {kind!r}")
    if set(bounds) - {"gt", "ge", "lt", "le"}:
        raise ValueError(f"unknown bounds {sorted(set(bounds) - {'gt', 'ge', 'lt', 'le'})}")
    meta = Key(kind, default, unit, doc, default_doc, tuple(choices), spec,
               MappingProxyType(dict(bounds)), ref, nonempty, max_items)
    return field(default=default, metadata={"key": meta})


def keys_of(cls) -> list[tuple[str, Key]]:
    """The YAML keys of a block class, in declaration order."""
    return [(f.name, f.metadata["key"]) for f in dataclasses.fields(cls)
            if "key" in f.metadata]


@dataclass
class Env:
    """What the checks of one key may need from the rest of the case: the rotor's node
    count (None without a rotor), its materials, the bearings, the analyses listed
    before (name -> type)."""
    n_node: int | None = None
    materials: Mapping = field(default_factory=dict)
    bearings: tuple = ()
    earlier: Mapping = field(default_factory=dict)

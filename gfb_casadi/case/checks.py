"""Checks of single case-file values.

:class:`CaseError` (bad input, ``str`` is one line naming the YAML path) and the validators
of one YAML value each: mappings with known keys (``mapping``), numbers with bounds,
integers, booleans, strings with choices, lists, shaft nodes, ``[low, high]`` ranges and
2x2 matrices. Each returns the checked value or raises :class:`CaseError` at the path.
"""
from __future__ import annotations

import difflib
import math
import re

import numpy as np


NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")   # case and analysis names (file names)
MAX_NAME = 100            # characters of a name (it names files and HDF5 groups)
MAX_ITEMS = 10_000        # entries of a list, unless its key says fewer


class CaseError(ValueError):
    """Bad case input. ``path`` is the YAML path (or ``file:line``), ``message`` the rest."""

    def __init__(self, path: str, message: str):
        self.path = path
        self.message = message
        super().__init__(f"{path}: {message}")


def join(path, key):
    return f"{path}.{key}" if path else key


def mapping(value, path, keys, required=()):
    """Check a mapping: known keys only (with a suggestion), required keys present."""
    if not isinstance(value, dict):
        raise CaseError(path or "<root>", f"must be a mapping with keys {', '.join(keys)}, "
                                         f"got {show(value)}")
    for key in value:
        if key not in keys:
            near = difflib.get_close_matches(str(key), keys, n=1, cutoff=0.6)
            hint = f"; did you mean '{near[0]}'?" if near else \
                f"; valid keys: {', '.join(keys)}"
            raise CaseError(join(path, key), "unknown key" + hint)
    for key in required:
        if value.get(key) is None:
            raise CaseError(join(path, key), "required key missing")
    return value


def show(value):
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if value is None:
        return "nothing"
    return repr(value)


def number(value, path, *, gt=None, ge=None, le=None, lt=None):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CaseError(path, f"must be a number, got {show(value)}")
    x = float(value)
    if not math.isfinite(x):
        raise CaseError(path, f"must be finite, got {value}")
    for bound, ok, op in ((gt, lambda: x > gt, ">"), (ge, lambda: x >= ge, ">="),
                          (lt, lambda: x < lt, "<"), (le, lambda: x <= le, "<=")):
        if bound is not None and not ok():
            raise CaseError(path, f"must be {op} {bound:g}, got {value}")
    return x


def integer(value, path, *, ge=None, le=None):
    if isinstance(value, bool) or not isinstance(value, int):
        raise CaseError(path, f"must be an integer, got {show(value)}")
    if ge is not None and value < ge:
        raise CaseError(path, f"must be >= {ge}, got {value}")
    if le is not None and value > le:
        raise CaseError(path, f"must be <= {le}, got {value}")
    return int(value)


def boolean(value, path):
    if not isinstance(value, bool):
        raise CaseError(path, f"must be true or false, got {show(value)}")
    return value


def string(value, path, choices=None):
    if not isinstance(value, str) or not value:
        raise CaseError(path, f"must be a non-empty string, got {show(value)}")
    if len(value) > MAX_NAME and choices is None:
        raise CaseError(path, f"must have at most {MAX_NAME} characters, got {len(value)}")
    if choices is not None and value not in choices:
        near = difflib.get_close_matches(value, choices, n=1, cutoff=0.5)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        raise CaseError(path, f"must be one of {', '.join(choices)}, got '{value}'{hint}")
    return value


def sequence(value, path, *, nonempty=True, max_items=MAX_ITEMS):
    if not isinstance(value, list):
        raise CaseError(path, f"must be a list, got {show(value)}")
    if nonempty and not value:
        raise CaseError(path, "must not be empty")
    if len(value) > max_items:
        raise CaseError(path, f"must have at most {max_items} entries, got {len(value)}")
    return value


def numbers(value, path, *, nonempty=True, max_items=MAX_ITEMS, **bounds):
    return tuple(number(v, f"{path}[{i}]", **bounds) for i, v in
                 enumerate(sequence(value, path, nonempty=nonempty, max_items=max_items)))


def number_range(value, p, gt=None):
    rng = numbers(value, p, ge=None if gt is not None else 0, gt=gt)
    if len(rng) != 2 or rng[1] <= rng[0]:
        low = f"{gt:g} < low" if gt is not None else "0 <= low"
        raise CaseError(p, f"must be [low, high] with {low} < high (rad/s), "
                           f"got {list(rng)}")
    return rng


def node(value, path, n_node):
    """A node of the shaft (0..n_node-1); without a rotor (n_node None) any integer >= 0."""
    n = integer(value, path, ge=0 if n_node is None else None)
    if n_node is not None and not 0 <= n < n_node:
        raise CaseError(path, f"must be a node of the shaft (0..{n_node - 1}), got {n}")
    return n


def frozen(arr):
    arr = np.array(arr, dtype=float)
    arr.setflags(write=False)
    return arr


def matrix(value, path):
    """A 2x2 matrix, or a list of 2x2 matrices (a table): returns (2,2) or (n,2,2)."""
    msg = "must be a 2x2 matrix [[xx, xy], [yx, yy]] or a list of them"
    if not isinstance(value, list) or not value:
        raise CaseError(path, f"{msg}, got {show(value)}")
    table = isinstance(value[0], list) and value[0] and isinstance(value[0][0], list)
    mats = value if table else [value]
    out = []
    for k, m in enumerate(mats):
        p = f"{path}[{k}]" if table else path
        if not (isinstance(m, list) and len(m) == 2 and
                all(isinstance(r, list) and len(r) == 2 for r in m)):
            raise CaseError(p, msg)
        out.append([[number(m[i][j], f"{p}[{i}][{j}]") for j in range(2)] for i in range(2)])
    return frozen(out if table else out[0])

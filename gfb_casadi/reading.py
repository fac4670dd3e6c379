"""Result files read back into Python objects: ``gfb_casadi.read_results(path)``.

    res = read_results("out/quickstart.h5")
    res.names                      # the analyses, in the case's order
    run_up = res["run_up"]         # a Continuation
    b = run_up.branches[0]         # a Branch: b.speed (rad/s), b.stable, b.output_max (m)
    b.plot()                       # matplotlib Axes: max/min of the outputs vs speed
    res["campbell"].critical_speeds, res["campbell"].units("damped_frequency")
    run_up.plot("figs/")           # the PNGs of ``gfb plot`` for this analysis

Every analysis is an :class:`Analysis` (its datasets as arrays, by path relative to the
group, with their units and descriptions); ``continuation``, ``stability_map`` and
``campbell`` groups get the subclasses :class:`Continuation`, :class:`StabilityMap` and
:class:`Campbell` with named fields. Datasets are read when the file is opened, except
the orbits of the branches (``Branch.orbit(i)`` reads one) and their tangents; the NeXus
plot groups (copies and links for viewers) are skipped. A file that is not a gfb result,
or whose checksums fail, raises ValueError.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from gfb_casadi.io.results import FORMAT, verify

LAZY = ("orbits/", "tangent")      # read on demand: the largest datasets of a branch


def _text(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray) and value.dtype.kind in "OS":
        return [_text(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _read(group: h5py.Group, prefix: str = "", skip=()) -> tuple[dict, dict, dict]:
    """(arrays, units, descriptions) of the datasets below ``group`` by relative path,
    NXdata groups and the paths starting with one of ``skip`` left out."""
    data, units, desc = {}, {}, {}

    def walk(g, pre):
        for key, obj in g.items():
            path = pre + key
            if any(path.startswith(s) for s in skip):
                continue
            if isinstance(obj, h5py.Dataset):
                value = obj[()]
                if obj.dtype.kind == "O" or h5py.check_string_dtype(obj.dtype):
                    value = np.array(_text(value), dtype=object) if np.ndim(value) else \
                        _text(value)
                data[path] = value
                units[path] = _text(obj.attrs.get("units", ""))
                desc[path] = _text(obj.attrs.get("description", ""))
            elif obj.attrs.get("NX_class") != "NXdata" and not key.isdigit():
                walk(obj, path + "/")
    walk(group, prefix)
    return data, units, desc


@dataclass
class Analysis:
    """One analysis group. name, type; attrs; data[path] ndarray (path relative to the
    group, e.g. ``"speed"``, ``"thresholds/delta_1"``); ``units(path)`` SI unit string
    ("1": dimensionless), ``description(path)``; source: the file."""
    name: str
    type: str
    attrs: dict
    data: dict
    _units: dict = field(repr=False)
    _descriptions: dict = field(repr=False)
    source: Path = field(repr=False)

    def __getitem__(self, path: str):
        return self.data[path]

    def __contains__(self, path: str) -> bool:
        return path in self.data

    def units(self, path: str) -> str:
        return self._units[path]

    def description(self, path: str) -> str:
        return self._descriptions[path]

    def plot(self, out_dir=None) -> list:
        """Write this analysis's PNGs (those of ``gfb plot``) to ``out_dir`` (default:
        beside the file); returns their paths."""
        from gfb_casadi import plotting
        out = Path(out_dir) if out_dir is not None else self.source.parent
        out.mkdir(parents=True, exist_ok=True)
        with h5py.File(self.source, "r") as f:
            return plotting.plot_group(f[self.name], out)


@dataclass
class SpecialPoint:
    """A located special point: kind ("neimark-sacker", "period-doubling", "fold",
    "branch-point"), index of the branch point, speed rad/s, period s, multipliers (n,)."""
    kind: str
    index: int
    speed: float
    period: float
    multipliers: np.ndarray


@dataclass
class Branch:
    """One periodic branch in rotor speed (``<analysis>/branches/<k>``, k in grid order).

    speed (n_point,) rad/s; period (n_point,) s; stable (n_point,) bool; multipliers
    (n_point, n_state) complex Floquet multipliers; max_multiplier_modulus (n_point,);
    output_names [str]; output_max, output_min (n_point, n_output) m over the period;
    special_points [SpecialPoint]; excitation_frequency rad/s; delta; threshold_speed
    rad/s (NaN: none in range); threshold_kind; stop_reason; data[path]: every eagerly
    read dataset of the group, ``units(path)`` its unit (as for an Analysis).
    """
    key: str
    speed: np.ndarray
    period: np.ndarray
    stable: np.ndarray
    multipliers: np.ndarray
    max_multiplier_modulus: np.ndarray
    output_names: list
    output_max: np.ndarray
    output_min: np.ndarray
    special_points: list
    excitation_frequency: float
    delta: float
    threshold_speed: float
    threshold_kind: str
    stop_reason: str
    data: dict = field(repr=False)
    _units: dict = field(repr=False)
    source: Path = field(repr=False)
    group_path: str = field(repr=False)

    def __len__(self) -> int:
        return len(self.speed)

    def units(self, path: str) -> str:
        return self._units[path]

    def orbit(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """(tau (n_time,) in [0, 1], state (n_time, n_state) scaled; multiply by
        ``data["state_scale"]`` for SI) of point i, read from the file."""
        with h5py.File(self.source, "r") as f:
            g = f[self.group_path]
            return g["orbits/tau"][i], g["orbits/state"][i]

    def plot(self, ax=None, output: int = 0):
        """Max and min over the period of output ``output`` (µm) vs speed, stable points
        filled, unstable open, special points marked; returns the matplotlib Axes."""
        from gfb_casadi.plotting.common import pyplot
        if ax is None:
            _, ax = pyplot().subplots(figsize=(7, 4.5))
        s = self.stable.astype(bool)
        for vals in (self.output_max[:, output] * 1e6, self.output_min[:, output] * 1e6):
            ax.plot(self.speed, vals, "-", color="0.6", lw=0.8)
            ax.plot(self.speed[s], vals[s], "o", color="k", ms=3.5)
            ax.plot(self.speed[~s], vals[~s], "o", mfc="white", mec="k", ms=3.5)
        for sp in self.special_points:
            ax.axvline(sp.speed, color="tab:red", lw=0.8, ls=":")
            ax.annotate(sp.kind, (sp.speed, ax.get_ylim()[1]), fontsize=8, color="tab:red",
                        ha="left", va="top", rotation=90)
        ax.set_xlabel("rotor speed [rad/s]")
        ax.set_ylabel(f"{self.output_names[output]} max / min [µm]")
        ax.set_title(f"delta = {self.delta:g}, Omega_ex = {self.excitation_frequency:g} rad/s")
        return ax


def _branch(g: h5py.Group, key: str, source: Path) -> Branch:
    data, units, _ = _read(g, skip=LAZY)
    n = len(data["parameter"])
    sp = [SpecialPoint(_text(r["kind"]), int(r["index"]), float(r["parameter"]),
                       float(r["period"]), np.asarray(r["multipliers"]))
          for r in g["special_points"][()]]
    names = list(data.get("output_names", []))
    empty = np.zeros((n, 0))
    a = g.attrs
    mod = data.get("max_multiplier_modulus", np.abs(data["multipliers"]).max(axis=1))
    return Branch(key, data["parameter"], data["period"], data["stable"].astype(bool),
                  data["multipliers"], mod, names, data.get("output_max", empty),
                  data.get("output_min", empty), sp,
                  float(a.get("excitation_frequency", np.nan)), float(a.get("delta", np.nan)),
                  float(a.get("threshold_speed", np.nan)),
                  _text(a.get("threshold_kind", "")), _text(a.get("stop_reason", "")),
                  data, units, source, g.name)


def _branches(group: h5py.Group, source: Path) -> list:
    if "branches" not in group:
        return []
    keys = sorted((k for k in group["branches"] if k.isdigit()), key=int)
    return [_branch(group["branches"][k], k, source) for k in keys]


@dataclass
class Continuation(Analysis):
    """A ``continuation``: branches [Branch] in the case's grid order; per grid point
    (n_job,): delta, excitation_frequency rad/s, threshold_speed rad/s, threshold_kind."""
    branches: list = field(default_factory=list)

    @property
    def delta(self):
        return self.data["delta"]

    @property
    def excitation_frequency(self):
        return self.data["excitation_frequency"]

    @property
    def threshold_speed(self):
        return self.data["threshold_speed"]

    @property
    def threshold_kind(self):
        return list(self.data["threshold_kind"])


@dataclass
class StabilityMap(Continuation):
    """A ``stability_map``: threshold_speed (n_delta, n_excitation) rad/s over delta
    (n_delta,) and excitation_frequency (n_excitation,) rad/s; unexcited_threshold_speed
    rad/s; branches (when the map stores them)."""

    @property
    def unexcited_threshold_speed(self) -> float:
        return float(self.data.get("unexcited_threshold_speed", np.nan))


@dataclass
class Campbell(Analysis):
    """A ``campbell``: speed (n_speed,) rad/s; damped_frequency (n_speed, n_mode) rad/s,
    log_decrement (n_speed, n_mode), whirl (n_speed, n_mode) +1 forward -1 backward 0
    planar, each column one mode followed by its shape; critical_speeds (n_crit,) rad/s;
    threshold_speed rad/s (NaN: stable over the range)."""

    speed = property(lambda self: self.data["speed"])
    damped_frequency = property(lambda self: self.data["damped_frequency"])
    log_decrement = property(lambda self: self.data["log_decrement"])
    whirl = property(lambda self: self.data["whirl"])
    critical_speeds = property(lambda self: self.data["critical_speeds"])
    threshold_speed = property(lambda self: float(self.data["threshold_speed"]))


KINDS = {"continuation": Continuation, "stability_map": StabilityMap, "campbell": Campbell}


@dataclass
class Results:
    """The analyses of one result file. ``results[name]`` -> Analysis (or subclass);
    names in the case's order; attrs: the file's (case name, case text, versions)."""
    path: Path
    attrs: dict
    analyses: dict

    @property
    def names(self) -> list:
        return list(self.analyses)

    def __getitem__(self, name: str) -> Analysis:
        try:
            return self.analyses[name]
        except KeyError:
            raise KeyError(f"{self.path}: no analysis {name!r}; it has "
                           f"{', '.join(self.analyses) or 'none'}") from None

    def __iter__(self):
        return iter(self.analyses.values())

    def __len__(self) -> int:
        return len(self.analyses)


def _case_order(case_yaml, names) -> list:
    """names in the order of the case's analyses (the file lists groups by name)."""
    from gfb_casadi.case.reader import read_yaml
    try:
        listed = [a.get("name") for a in read_yaml(str(case_yaml), "case_yaml")["analyses"]]
    except Exception:                     # an old or hand-made file: keep the file's order
        listed = []
    return [n for n in listed if n in names] + [n for n in names if n not in listed]


def read_results(path) -> Results:
    """Read a gfb_casadi result file (see the module docstring)."""
    path = Path(path)
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path}: not a gfb_casadi result file")
        verify(f)
        attrs = {k: _text(v) for k, v in f.attrs.items()}
        analyses = {}
        for name, g in f.items():
            if not isinstance(g, h5py.Group) or "type" not in g.attrs:
                continue
            kind = _text(g.attrs["type"])
            data, units, desc = _read(g, skip=("branches/",))
            cls = KINDS.get(kind, Analysis)
            a = cls(name, kind, {k: _text(v) for k, v in g.attrs.items()}, data, units,
                    desc, path)
            if isinstance(a, Continuation):
                a.branches = _branches(g, path)
            analyses[name] = a
    order = _case_order(attrs.get("case_yaml", ""), list(analyses))
    return Results(path, attrs, {n: analyses[n] for n in order})

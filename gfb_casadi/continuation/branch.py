"""PeriodicOrbit, SpecialPoint and Branch objects, and the HDF5 branch layout.

The layout (docs/results.md): a branch group ``/<analysis>/branches/<k>/`` holds, per point,
``parameter`` (n_point,), ``period``, ``multipliers`` (n_point, n_mult, complex),
``stable``, ``newton_iterations``, ``residual_norm``, ``step_size``,
``amplitude_max``/``amplitude_min`` (n_point, n_output: the states),
``orbits/state`` (n_point, n_time, n_state; chunked by point), ``orbits/tau``
(n_point, n_time), plus ``params`` (n_point, n_p: all parameters),
``trivial_multiplier_error`` (n_point,), ``max_multiplier_modulus`` (n_point,),
``arclength`` and ``tangent`` (n_point, n_unknown) for resuming, ``state_names``,
``param_names``, ``param_units`` and the ``special_points`` table. Points are appended
and the file flushed after each one, so a run killed even by SIGKILL leaves every
finished point readable. Attributes record the settings, ``status`` ("running",
"finished") and ``stop_reason``.

For h5 viewers (:mod:`gfb_casadi.nexus`): every axis is labelled (``parameter`` along the
points, ``multiplier``, ``state``, ``param``, ``time``, ``unknown``); ``parameter`` is the
dimension scale of the point axes and the name lists those of the ``state`` and
``param`` axes (attached by the writer, or by ``nexus.attach_scales`` in the file a branch
is copied to); the NXdata subgroup ``stability`` plots ``max_multiplier_modulus`` against
``parameter`` and is the branch's ``default``.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import h5py
import numpy as np

from .. import nexus
from .floquet import trivial_index

KINDS = ("fold", "period-doubling", "neimark-sacker", "branch-point", "hopf")


@dataclass
class PeriodicOrbit:
    """A periodic orbit and its Floquet multipliers.

    tau: (n_time,) in [0, 1], the basis points with the endpoint repeated;
    state: (n_time, n_state) at tau (time t = tau * period, s); period: s;
    multipliers: (n_state,) complex, sorted by modulus, descending;
    params: {name: value}; trivial_multiplier_error: |mu_trivial - 1| (autonomous) or nan;
    stiffness: max over the mesh of h_i T ||df/dy||_inf; stiffness_warning: Gauss
    collocation with stiffness large enough for spurious multipliers near +-1.
    """
    success: bool
    status: int
    message: str
    period: float
    tau: np.ndarray
    state: np.ndarray
    multipliers: np.ndarray
    params: dict
    stable: bool
    newton_iterations: int
    residual_norm: float
    trivial_multiplier_error: float = float("nan")
    stiffness: float = 0.0
    stiffness_warning: bool = False
    floquet_method: str = ""
    ntst: int = 0
    ncol: int = 0
    scheme: str = "gauss"
    mesh: np.ndarray | None = field(default=None, repr=False)
    z: np.ndarray | None = field(default=None, repr=False)
    tangent: np.ndarray | None = field(default=None, repr=False)

    amplitude_max = property(lambda self: self.state.max(axis=-2),
                             doc="(..., n_state) maximum over the period of each state")
    amplitude_min = property(lambda self: self.state.min(axis=-2),
                             doc="(..., n_state) minimum over the period of each state")


@dataclass
class SpecialPoint:
    """A located special point: kind in KINDS, index of the branch point at it."""
    kind: str
    index: int
    parameter: float
    period: float
    multipliers: np.ndarray


@dataclass
class Branch:
    """A continued branch, in memory or read back from HDF5 (arrays over points)."""
    free: str
    parameter: np.ndarray
    period: np.ndarray
    multipliers: np.ndarray
    stable: np.ndarray
    newton_iterations: np.ndarray
    residual_norm: np.ndarray
    step_size: np.ndarray
    params: np.ndarray
    arclength: np.ndarray
    tau: np.ndarray
    state: np.ndarray
    tangent: np.ndarray
    special_points: list
    state_names: list
    param_names: list
    settings: dict
    status: str = "running"
    stop_reason: str = ""
    trivial_multiplier_error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    param_units: list = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.status == "finished" and len(self.parameter) > 1

    @property
    def message(self) -> str:
        return self.stop_reason

    amplitude_max = PeriodicOrbit.amplitude_max          # (n_point, n_state)
    amplitude_min = PeriodicOrbit.amplitude_min

    @property
    def max_multiplier_modulus(self) -> np.ndarray:
        """(n_point,) largest |mu| of the nontrivial multipliers at each point."""
        return max_multiplier_modulus(self.multipliers,
                                      bool(self.settings.get("autonomous", False)))

    def __len__(self) -> int:
        return len(self.parameter)


_POINT_FIELDS = [  # name, units, description, axes after "point"
    ("parameter", "1", "free continuation parameter", ()),
    ("period", "s", "orbit period", ()),
    ("multipliers", "1", "Floquet multipliers sorted by modulus, descending", ("multiplier",)),
    ("stable", "1", "all nontrivial multipliers inside the unit circle (1e-9 on it counts)",
     ()),
    ("max_multiplier_modulus", "1",
     "largest modulus of the nontrivial multipliers (> 1: unstable)", ()),
    ("newton_iterations", "1", "Newton iterations of the corrector", ()),
    ("residual_norm", "1", "max-norm of the last collocation residual", ()),
    ("step_size", "1", "pseudo-arclength step that reached the point", ()),
    ("arclength", "1", "cumulative pseudo-arclength", ()),
    ("params", "1", "all parameters of the problem at the point", ("param",)),
    ("amplitude_max", "1", "maximum over the period of each state", ("state",)),
    ("amplitude_min", "1", "minimum over the period of each state", ("state",)),
    ("tangent", "1", "unit tangent of the branch in the collocation unknowns", ("unknown",)),
    ("orbits/state", "1", "orbit at the collocation basis points", ("time", "state")),
    ("orbits/tau", "1", "normalised time t / period of orbits/state", ("time",)),
    ("trivial_multiplier_error", "1",
     "|trivial multiplier - 1| (autonomous problems; NaN for forced ones)", ()),
]
_OPTIONAL = {"trivial_multiplier_error": np.nan, "max_multiplier_modulus": np.nan}


def max_multiplier_modulus(multipliers: np.ndarray, autonomous: bool) -> np.ndarray:
    """(n_point,) largest |mu| of each point's multipliers (n_point, n), the trivial one
    (closest to +1) left out for autonomous problems."""
    mu = np.atleast_2d(np.asarray(multipliers, complex))
    out = np.full(mu.shape[0], np.nan)
    for k, row in enumerate(mu):
        if autonomous and row.size:
            row = np.delete(row, trivial_index(row))
        if row.size and np.isfinite(row).all():
            out[k] = float(np.max(np.abs(row)))
    return out


def _open_group(target, mode="a"):
    """(file or None, analysis group) for a path or an h5py Group."""
    if isinstance(target, (h5py.Group, h5py.File)):
        return None, target
    fh = h5py.File(os.fspath(target), mode)
    return fh, (fh.require_group("continuation") if mode != "r" else fh)


class BranchWriter:
    """Append branch points to ``<analysis>/branches/<k>`` and flush after each.

    target: a file path (the analysis group is ``/continuation``) or an h5py Group
    (the analysis group). ``index`` selects an existing branch to append to (resume).
    scales: attach the dimension scales here (False for a branch that will be copied to
    another file, where HDF5 would not carry them over).
    """

    def __init__(self, target, settings: dict, n_time: int, n_state: int,
                 n_unknown: int, state_names, param_names, index=None, param_units=None,
                 scales: bool = True):
        self.file, analysis = _open_group(target)
        self.autonomous = bool(settings.get("autonomous", False))
        branches = analysis.require_group("branches")
        if index is None:
            # the next free number (a resumed sweep may have removed an unfinished one)
            index = 1 + max((int(k) for k in branches if k.isdigit()), default=-1)
            g = branches.create_group(str(index))
            units = list(param_units) if param_units is not None else ["1"] * len(param_names)
            self._create(g, settings, n_time, n_state, n_unknown, state_names, param_names,
                         units)
            if scales:
                nexus.attach_scales(g)
        else:
            g = branches[str(index)]
        self.group, self.index = g, index
        self.group.attrs["status"] = "running"
        self.flush()

    def _create(self, g, settings, n_time, n_state, n_unknown, state_names, param_names,
                param_units):
        n_p = len(param_names)
        free = settings.get("free", "")
        sizes = {"multiplier": n_state, "state": n_state, "param": n_p, "unknown": n_unknown,
                 "time": n_time}
        dtypes = {"multipliers": complex, "stable": bool, "newton_iterations": np.int64}
        units_of = {"parameter": param_units[param_names.index(free)]
                    if free in param_names else "1",
                    "params": _joined(param_units)}
        for name, units, desc, axes in _POINT_FIELDS:
            shape = tuple(sizes[a] for a in axes)
            ds = g.create_dataset(name, shape=(0,) + shape, maxshape=(None,) + shape,
                                  dtype=dtypes.get(name, float), chunks=(1,) + shape
                                  if shape else (256,), fletcher32=True)
            ds.attrs["units"] = units_of.get(name, units)
            ds.attrs["description"] = desc if name != "parameter" else f"{desc}: {free}"
            nexus.label_dims(ds, ("parameter",) + axes)
        g["params"].attrs["column_units"] = list(param_units)
        for key, values, desc in (
                ("state_names", state_names, "name of each state (axis 'state')"),
                ("param_names", param_names, "name of each parameter (axis 'param')"),
                ("param_units", param_units, "unit of each parameter")):
            ds = g.create_dataset(key, data=np.array(values, dtype=h5py.string_dtype()))
            ds.attrs["units"], ds.attrs["description"] = "1", desc
            nexus.label_dims(ds, ["state" if key == "state_names" else "param"])
        sp_dtype = np.dtype([("index", np.int64), ("kind", h5py.string_dtype()),
                             ("parameter", float), ("period", float),
                             ("multipliers", complex, (n_state,))])
        ds = g.create_dataset("special_points", shape=(0,), maxshape=(None,),
                              dtype=sp_dtype, chunks=(16,), fletcher32=True)
        ds.attrs["units"] = "1"
        ds.attrs["description"] = ("located special points: index of the point, kind, "
                                   f"parameter ({units_of['parameter']}), period (s), "
                                   "multipliers")
        nexus.label_dims(ds, ["special_point"])
        for key, value in settings.items():
            g.attrs[key] = value
        g.attrs["free"] = free
        g.attrs["stop_reason"] = ""
        nexus.curves(g, "stability", "parameter",
                     [("max_multiplier_modulus", "max_multiplier_modulus",
                       "largest |Floquet multiplier| (> 1: unstable)")],
                     title="largest Floquet multiplier modulus along the branch",
                     axis_long_name=f"{free or 'parameter'} ({units_of['parameter']})")
        nexus.set_default(g, "stability")

    def append(self, point: dict):
        """point: {field: value} for every field of _POINT_FIELDS."""
        self.extend({k: np.asarray(v)[None] for k, v in point.items()}, 1)

    def extend(self, points: dict, n: int):
        """Append ``n`` points at once: {field: (n, ...) values} for every field of
        _POINT_FIELDS (the optional ones may be left out)."""
        if "max_multiplier_modulus" not in points:
            points = dict(points, max_multiplier_modulus=max_multiplier_modulus(
                points["multipliers"], self.autonomous))
        for name, _, _, _ in _POINT_FIELDS:
            ds = self.group[name]
            k = ds.shape[0]
            ds.resize(k + n, axis=0)
            value = points[name] if name in points else np.full(n, _OPTIONAL[name])
            ds[k:k + n] = value
        self.flush()

    def add_special(self, sp: SpecialPoint):
        ds = self.group["special_points"]
        k = ds.shape[0]
        ds.resize(k + 1, axis=0)
        ds[k] = (sp.index, sp.kind, sp.parameter, sp.period, sp.multipliers)
        self.flush()

    def finish(self, reason: str):
        self.group.attrs["status"] = "finished"
        self.group.attrs["stop_reason"] = reason
        self.flush()

    def flush(self):
        self.group.file.flush()

    def close(self):
        if self.file is not None:
            self.file.close()
            self.file = None


def find_branch_group(analysis: h5py.Group, index=None) -> h5py.Group:
    """The branch group in ``analysis`` (or a file, searched for ``branches``)."""
    if "parameter" in analysis:
        return analysis
    if "branches" not in analysis:
        for key in analysis:
            if isinstance(analysis[key], h5py.Group) and "branches" in analysis[key]:
                analysis = analysis[key]
                break
        else:
            raise KeyError("no 'branches' group found")
    branches = analysis["branches"]
    keys = sorted(branches, key=int)
    return branches[keys[-1] if index is None else str(index)]


def branch_from_group(g: h5py.Group) -> Branch:
    """Read a branch group into a Branch."""
    def arr(name):
        return g[name][()]

    special = [SpecialPoint(str(r["kind"].decode() if isinstance(r["kind"], bytes)
                                else r["kind"]), int(r["index"]), float(r["parameter"]),
                            float(r["period"]), np.array(r["multipliers"]))
               for r in g["special_points"][()]]
    settings = {k: (v.item() if hasattr(v, "item") else v) for k, v in g.attrs.items()}
    return Branch(
        free=str(g.attrs["free"]), parameter=arr("parameter"), period=arr("period"),
        multipliers=arr("multipliers"), stable=arr("stable"),
        newton_iterations=arr("newton_iterations"), residual_norm=arr("residual_norm"),
        step_size=arr("step_size"), params=arr("params"), arclength=arr("arclength"),
        tau=arr("orbits/tau"), state=arr("orbits/state"), tangent=arr("tangent"),
        special_points=special,
        state_names=[s.decode() if isinstance(s, bytes) else s for s in arr("state_names")],
        param_names=[s.decode() if isinstance(s, bytes) else s for s in arr("param_names")],
        param_units=[s.decode() if isinstance(s, bytes) else s for s in arr("param_units")]
        if "param_units" in g else ["1"] * len(g["param_names"]),
        settings=settings, status=str(g.attrs["status"]),
        stop_reason=str(g.attrs["stop_reason"]),
        trivial_multiplier_error=arr("trivial_multiplier_error")
        if "trivial_multiplier_error" in g else np.full(len(g["parameter"]), np.nan))


def read_branch(target, index=None) -> Branch:
    """Read a branch from a file path or h5py Group (last branch unless ``index``)."""
    if isinstance(target, (h5py.Group, h5py.File)):
        return branch_from_group(find_branch_group(target, index))
    with h5py.File(os.fspath(target), "r") as fh:
        return branch_from_group(find_branch_group(fh, index))


def empty_branch(free, state_names, param_names, settings, n_time, n_state, n_unknown,
                 param_units=None):
    """A Branch with no points, shaped for appending in memory."""
    n_p = len(param_names)
    return Branch(free, np.zeros(0), np.zeros(0), np.zeros((0, n_state), complex),
                  np.zeros(0, bool), np.zeros(0, int), np.zeros(0), np.zeros(0),
                  np.zeros((0, n_p)), np.zeros(0), np.zeros((0, n_time)),
                  np.zeros((0, n_time, n_state)), np.zeros((0, n_unknown)), [],
                  list(state_names), list(param_names), dict(settings),
                  param_units=list(param_units) if param_units is not None
                  else ["1"] * n_p)


def append_point(branch: Branch, point: dict):
    """Append one point (the dict given to BranchWriter.append) to ``branch``."""
    mapping = {"orbits/state": "state", "orbits/tau": "tau"}
    for name, _, _, _ in _POINT_FIELDS:
        if name in ("amplitude_max", "amplitude_min", "max_multiplier_modulus"):
            continue
        attr = mapping.get(name, name)
        old = getattr(branch, attr)
        value = point.get(name, _OPTIONAL.get(name))
        setattr(branch, attr, np.concatenate([old, np.asarray(value)[None]]))


def _joined(units) -> str:
    """One unit, or the column units joined by commas when they differ."""
    units = [str(u) for u in units]
    return units[0] if len(set(units)) == 1 else ", ".join(units)

"""Equilibrium branches in HDF5: ``<group>/equilibria/<k>/``, k = 0, 1, ... in the order
they are written (``continue_equilibrium(..., path=...)`` writes its branch when it
ends, also when it stops by an exception).

Datasets (n_point first; the point axis labelled ``parameter``): ``parameter``
(n_point) in the free parameter's unit; ``state`` (n_point, n_state) with
``state_names``; ``params`` (n_point, n_param) with ``param_names`` and ``param_units``
(also its ``column_units`` attribute); ``eigenvalues`` (n_point, n_state) complex, of
df/dy, sorted by real part, descending, in 1 / the problem's time unit;
``max_real_part`` (n_point); ``stable`` (n_point) bool; ``special_points`` table
(``index``, ``kind`` fold | hopf, ``parameter``, ``frequency``: the Hopf pair's
imaginary part, NaN for a fold). Attributes ``free``, ``stop_reason``. A NeXus NXdata
``stability`` (largest real part vs the parameter) is the group's default plot.
"""
from __future__ import annotations

import os

import h5py
import numpy as np

from gfb_casadi import nexus

from .branch import SpecialPoint

TIME_UNITS = "1/[t]"      # the engine does not know the problem's time unit


def _strings(values):
    return np.array([str(v) for v in values], dtype=h5py.string_dtype())


def _put(g, name, data, units, description, dims):
    ds = g.create_dataset(name, data=data)
    ds.attrs["units"], ds.attrs["description"] = units, description
    nexus.label_dims(ds, dims)
    return ds


def write_equilibrium(target, branch, param_units=None, state_names=None) -> h5py.Group:
    """Write an EquilibriumBranch as ``equilibria/<k>`` of ``target`` (an h5py Group,
    or a file path: its group ``/continuation``). param_units: one per parameter
    (default "1"); state_names: one per state (default y0, y1, ...). Returns the group."""
    own = not isinstance(target, (h5py.Group, h5py.File))
    fh = h5py.File(os.fspath(target), "a") if own else None
    try:
        parent = (fh.require_group("continuation") if own else target)
        root = parent.require_group("equilibria")
        k = len([key for key in root if key.isdigit()])
        g = root.create_group(str(k))
        units = list(param_units or ["1"] * len(branch.param_names))
        fi = branch.param_names.index(branch.free)
        n_state = branch.state.shape[1]
        _put(g, "parameter", branch.parameter, units[fi],
             f"the free parameter {branch.free}", ["parameter"])
        _put(g, "state", branch.state, "1", "equilibrium state (the problem's units)",
             ["parameter", "state"])
        ds = _put(g, "params", branch.params, "see column_units",
                  "all parameters at each point", ["parameter", "param"])
        ds.attrs["column_units"] = units
        _put(g, "eigenvalues", branch.eigenvalues, TIME_UNITS,
             "eigenvalues of df/dy, sorted by real part, descending (1 / the problem's "
             "time unit)", ["parameter", "eigenvalue"])
        top = branch.eigenvalues.real.max(axis=1) if branch.eigenvalues.size else \
            np.zeros(0)
        _put(g, "max_real_part", top, TIME_UNITS, "largest real part (> 0: unstable)",
             ["parameter"])
        _put(g, "stable", branch.stable, "1", "every eigenvalue in the left half plane",
             ["parameter"])
        _put(g, "state_names", _strings(state_names if state_names is not None
                                        else [f"y{i}" for i in range(n_state)]),
             "1", "name of each state (axis 'state')", ["state"])
        _put(g, "param_names", _strings(branch.param_names), "1",
             "name of each parameter (axis 'param')", ["param"])
        _put(g, "param_units", _strings(units), "1", "unit of each parameter", ["param"])
        sp = np.array([(p.index, p.kind, p.parameter, _hopf_frequency(branch, p))
                       for p in branch.special_points],
                      dtype=[("index", np.int64), ("kind", h5py.string_dtype()),
                             ("parameter", float), ("frequency", float)])
        _put(g, "special_points", sp, "1", f"located folds and Hopf points: index, kind, "
             f"parameter ({units[fi]}), frequency of the Hopf pair ({TIME_UNITS})",
             ["special_point"])
        g.attrs["free"], g.attrs["stop_reason"] = branch.free, branch.stop_reason
        nexus.attach_scales(g)
        nexus.curves(g, "stability", "parameter",
                     [("max_real_part", "max_real_part",
                       f"largest real part of the eigenvalues ({TIME_UNITS}; > 0 unstable)")],
                     f"equilibria: stability vs {branch.free}",
                     f"{branch.free} ({units[fi]})")
        nexus.set_default(g, "stability")
        return g
    finally:
        if fh is not None:
            fh.close()


def _hopf_frequency(branch, p: SpecialPoint) -> float:
    if p.kind != "hopf" or p.index not in branch.hopf:
        return float("nan")
    return float(branch.hopf[p.index][0])


def read_equilibrium(target, index=None):
    """The EquilibriumBranch stored at ``equilibria/<index>`` (default: the last) of an
    h5py Group or a file path (its ``/continuation``). ``hopf`` holds the frequencies
    only (eigenvectors are not stored): {point index: (omega, None)}."""
    from .equilibrium import EquilibriumBranch
    own = not isinstance(target, (h5py.Group, h5py.File))
    fh = h5py.File(os.fspath(target), "r") if own else None
    try:
        parent = fh["continuation"] if own else target
        root = parent["equilibria"]
        keys = sorted((k for k in root if k.isdigit()), key=int)
        g = root[keys[-1] if index is None else str(index)]
        text = lambda v: v.decode() if isinstance(v, bytes) else str(v)  # noqa: E731
        sp_rows = g["special_points"][()]
        special, hopf = [], {}
        eig = g["eigenvalues"][()]
        for r in sp_rows:
            kind, i = text(r["kind"]), int(r["index"])
            special.append(SpecialPoint(kind, i, float(r["parameter"]), np.nan, eig[i]))
            if kind == "hopf":
                hopf[i] = (float(r["frequency"]), None)
        return EquilibriumBranch(
            text(g.attrs["free"]), g["parameter"][()], g["state"][()], g["params"][()],
            eig, g["stable"][()].astype(bool), special,
            [text(v) for v in g["param_names"][()]], hopf, text(g.attrs["stop_reason"]))
    finally:
        if fh is not None:
            fh.close()

"""Default NeXus plots of the result groups, for h5 viewers (:mod:`gfb_casadi.nexus`).

Made when a run's file is assembled (:mod:`.store`), after the dimension scales are
attached: each analysis group becomes an NXentry whose ``default`` is an NXdata group
``plot`` (for ``continuation``: its first branch in grid order, when one converged), each
periodic branch gets an NXdata ``response`` (maximum and minimum over the period of each
output against rotor speed) as its default, and the file root (NXroot) points at the
first periodic analysis with a plot, else the first analysis with one.

What each analysis type shows (signals are 1-D copies of columns; axes hard links):

- modal, campbell: damped frequency of each mode vs speed (campbell: with the
  synchronous line omega = Omega, whose crossings are the critical speeds);
- unbalance: semi-major axis of the orbit at each output node vs speed;
- coefficients: the four dimensionless stiffness coefficients vs bearing number (first
  compliance);
- coefficients_excited: the stiffness coefficients' amplitude ratios vs excitation
  frequency (first bearing number);
- equilibrium: the largest real part of the linearisation's eigenvalues vs speed;
- transient: x and y of the first output node vs time;
- continuation: the first branch, and ``thresholds``: threshold speed vs excitation
  frequency for each delta;
- stability_map: threshold speed vs excitation frequency for each delta, with the
  unexcited threshold; each ``boundary/<k>``: the boundary's speed vs excitation frequency;
- quasi_periodic: its first branch (delta order); each branch's ``response``: the outputs'
  max and min over the torus vs rotor speed.
"""
from __future__ import annotations

import h5py
import numpy as np

from gfb_casadi import nexus

PERIODIC = ("continuation", "stability_map", "quasi_periodic")
OPENS_ON_BRANCH = ("continuation", "quasi_periodic")   # the group opens on its first branch
MATRIX = (("xx", 0, 0), ("xy", 0, 1), ("yx", 1, 0), ("yy", 1, 1))


def _has(group, *names) -> bool:
    return all(n in group and isinstance(group[n], h5py.Dataset) for n in names)


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _units(ds) -> str:
    return _text(ds.attrs.get("units", ""))


def _columns(group, name, label, field="mode", axis=1):
    """(field_k, (column, units), long name) for each column of a 2-D dataset."""
    data = group[name][()]
    units = _units(group[name])
    out = []
    for k in range(data.shape[axis]):
        col = data[:, k] if axis == 1 else data[k]
        out.append((f"{field}_{k + 1}", (col, units), f"{label(k)} ({units})"))
    return out


def _modes(group, title):
    if not _has(group, "speed", "damped_frequency"):
        return None
    signals = _columns(group, "damped_frequency", lambda k: f"mode {k + 1}: damped frequency")
    if group.attrs.get("type") == "campbell":
        signals.append(("synchronous", (group["speed"][()], "rad/s"),
                        "synchronous line omega = Omega (rad/s)"))
    return nexus.curves(group, "plot", "speed", signals, title)


def _unbalance(group):
    if not _has(group, "speed", "major_axis", "output_node"):
        return None
    nodes = group["output_node"][()]
    signals = _columns(group, "major_axis",
                       lambda k: f"node {int(nodes[k])}: orbit semi-major axis", "node")
    return nexus.curves(group, "plot", "speed", signals,
                        "unbalance response: orbit semi-major axis at the output nodes")


def _matrix(group, name, axis, pick, title, what):
    """The four entries of a (..., 2, 2) dataset against ``axis``; pick(data) -> the
    (n_axis, 2, 2) slice shown."""
    data = pick(group[name][()])
    units = _units(group[name])
    signals = [(f"{what}_{ij}", (data[:, i, j], units), f"{what}_{ij} ({units})")
               for ij, i, j in MATRIX]
    return nexus.curves(group, "plot", axis, signals, title)


def _coefficients(group):
    if not _has(group, "bearing_number", "stiffness"):
        return None
    alpha = group["compliance"][()] if "compliance" in group else [np.nan]
    return _matrix(group, "stiffness", "bearing_number", lambda k: k[0],
                   f"dimensionless stiffness vs bearing number (compliance {alpha[0]:g})",
                   "K")


def _coefficients_excited(group):
    if not _has(group, "excitation_frequency", "stiffness_amplitude_ratio"):
        return None
    return _matrix(group, "stiffness_amplitude_ratio", "excitation_frequency",
                   lambda k: k[0], "stiffness modulation amplitude ratio vs excitation "
                   "frequency (first bearing number)", "delta_K")


def _equilibrium(group):
    if not _has(group, "speed", "max_real_part"):
        return None
    return nexus.curves(group, "plot", "speed",
                        [("max_real_part", "max_real_part",
                          "largest real part of the eigenvalues (1/s; > 0: unstable)")],
                        "stability of the static equilibrium")


def _transient(group):
    if not _has(group, "time", "displacement", "output_node"):
        return None
    d = group["displacement"][()]
    node = int(group["output_node"][()][0])
    signals = [(f"{a}", (d[:, 0, k], "m"), f"{a} at node {node} (m)")
               for k, a in enumerate(("x", "y"))]
    return nexus.curves(group, "plot", "time", signals,
                        f"displacement of node {node} over time")


def _thresholds(group, name, title):
    """threshold_speed vs excitation frequency per delta, from the per-job entries of a
    continuation (``delta``, ``excitation_frequency``, ``threshold_speed`` over jobs)."""
    if not _has(group, "delta", "excitation_frequency", "threshold_speed"):
        return None
    d, w = group["delta"][()], group["excitation_frequency"][()]
    thr = group["threshold_speed"][()]
    ws = np.unique(w)
    signals = []
    for k, delta in enumerate(np.unique(d)):
        row = np.full(ws.shape, np.nan)
        for j, wj in enumerate(ws):
            pick = (d == delta) & (w == wj)
            if pick.any():
                row[j] = thr[pick][0]
        signals.append((f"delta_{k + 1}", (row, "rad/s"),
                        f"threshold speed, delta {delta:g} (rad/s)"))
    return nexus.curves(group, name, ("excitation_frequency", ws, "rad/s"), signals, title,
                        "excitation frequency Omega_ex (rad/s)")


def _map(group):
    if not _has(group, "excitation_frequency", "delta", "threshold_speed"):
        return None
    thr, deltas = group["threshold_speed"][()], group["delta"][()]
    signals = [(f"delta_{k + 1}", (thr[k], "rad/s"), f"threshold speed, delta {dv:g} (rad/s)")
               for k, dv in enumerate(deltas)]
    if "unexcited_threshold_speed" in group:
        base = float(group["unexcited_threshold_speed"][()])
        signals.append(("unexcited", (np.full(thr.shape[1], base), "rad/s"),
                        "threshold speed without excitation (rad/s)"))
    for sub in (group["boundary"].values() if "boundary" in group else ()):
        if _has(sub, "excitation_frequency", "speed"):
            nexus.curves(sub, "plot", "excitation_frequency",
                         [("speed", "speed", "boundary speed (rad/s)")],
                         f"stability boundary, delta {sub.attrs.get('delta', np.nan):g}")
            nexus.set_default(sub, "plot")
    return nexus.curves(group, "plot", "excitation_frequency", signals,
                        "threshold speed of instability vs excitation frequency")


def branch_view(branch: h5py.Group) -> None:
    """``response``: the outputs' max and min over the period vs rotor speed, the
    branch's default (a branch without outputs keeps its ``stability`` plot)."""
    if not _has(branch, "parameter", "output_max", "output_min", "output_names"):
        return
    names = [_text(n) for n in branch["output_names"][()]]
    hi, lo = branch["output_max"][()], branch["output_min"][()]
    signals = []
    for k, name in enumerate(names):
        signals += [(f"output_{k + 1}_max", (hi[:, k], "m"), f"{name}: maximum (m)"),
                    (f"output_{k + 1}_min", (lo[:, k], "m"), f"{name}: minimum (m)")]
    over = "torus" if "section" in branch else "period"
    nexus.curves(branch, "response", "parameter", signals,
                 f"bifurcation diagram: output max and min over the {over} vs speed",
                 "rotor speed Omega (rad/s)")
    nexus.set_default(branch, "response")


def _branches(group):
    """Views of every branch of ``group``; the name of the first (grid order) or None."""
    if "branches" not in group:
        return None
    keys = sorted((k for k in group["branches"] if k.isdigit()), key=int)
    for k in keys:
        branch_view(group["branches"][k])
    return f"branches/{keys[0]}" if keys else None


VIEWS = {"modal": lambda g: _modes(g, "damped natural frequencies vs speed (by rank)"),
         "campbell": lambda g: _modes(g, "Campbell diagram: damped frequency of each mode "
                                         "vs speed"),
         "unbalance": _unbalance, "coefficients": _coefficients,
         "coefficients_excited": _coefficients_excited, "equilibrium": _equilibrium,
         "transient": _transient, "stability_map": _map,
         "continuation": lambda g: _thresholds(g, "thresholds", "threshold speed vs "
                                                "excitation frequency")}


def add_view(group: h5py.Group) -> str | None:
    """Make ``group`` (an analysis group) an NXentry with a default plot; returns the
    default's path in the group, or None when its datasets give none (a failed run)."""
    group.attrs["NX_class"] = "NXentry"
    kind = _text(group.attrs.get("type", ""))
    first = _branches(group) if kind in PERIODIC else None
    view = VIEWS.get(kind, lambda g: None)(group)
    default = first if kind in OPENS_ON_BRANCH and first else (
        view.name.rsplit("/", 1)[1] if view is not None else first)
    if default is not None:
        nexus.set_default(group, default)
    return default


def set_root_default(f: h5py.File, names) -> None:
    """The root is an NXroot whose default is the first periodic analysis with a plot,
    else the first analysis with one, in the order of ``names`` (the case's)."""
    f.attrs["NX_class"] = "NXroot"
    shown = [k for k in names if k in f and "default" in f[k].attrs]
    periodic = [k for k in shown if _text(f[k].attrs.get("type", "")) in PERIODIC]
    if shown:
        nexus.set_default(f, (periodic or shown)[0])

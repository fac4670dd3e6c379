"""matplotlib figures from result files: PNGs named ``<case>_<analysis>_<kind>.png``.

``plot_group(group, out_dir)`` dispatches on the group's ``type`` attribute through
``PLOTTERS`` (``module:function``, imported lazily; each plotter takes ``(group,
out_dir)`` and returns the paths it wrote; a type whose plotter is not in this version
gets no plots); ``plot_file(path, out_dir)`` does every group
of a file (``gfb plot``). The case name is the result file's stem (``<case>.h5``).
"""
from __future__ import annotations

import importlib
from pathlib import Path

import h5py

PLOTTERS = {
    "modal": "gfb_casadi.plotting.rotor:plot_modal",
    "campbell": "gfb_casadi.plotting.rotor:plot_campbell",
    "unbalance": "gfb_casadi.plotting.rotor:plot_unbalance",
    "coefficients": "gfb_casadi.plotting.bearings:plot_coefficients",
    "coefficients_excited": "gfb_casadi.plotting.bearings:plot_coefficients_excited",
    "equilibrium": "gfb_casadi.plotting.transient:plot_equilibrium",
    "transient": "gfb_casadi.plotting.transient:plot_transient",
    "continuation": "gfb_casadi.plotting.periodic:plot_continuation",
    "stability_map": "gfb_casadi.plotting.periodic:plot_stability_map",
}


def plot_group(group: h5py.Group, out_dir) -> list:
    """Write the plots of one analysis group; [] for a type without plots."""
    target = PLOTTERS.get(str(group.attrs.get("type", "")))
    if target is None:
        return []
    module_name, func_name = target.split(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        if err.name is not None and module_name.startswith(err.name):
            return []          # that plotting module is not in this version yet
        raise
    plotter = getattr(module, func_name, None)
    return [] if plotter is None else list(plotter(group, out_dir) or [])


def plot_file(path, out_dir=None) -> list:
    """Write the plots of every analysis in a result file (beside it by default)."""
    path = Path(path)
    out_dir = Path(out_dir) if out_dir is not None else path.parent
    written = []
    with h5py.File(path, "r") as f:
        for name in f:
            if isinstance(f[name], h5py.Group) and "type" in f[name].attrs:
                written += plot_group(f[name], out_dir)
    return written

"""matplotlib figures from result files: PNGs named ``<case>_<analysis>_<kind>.png``.

``plot_group(group, out_dir)`` dispatches on the group's ``type`` attribute through
``PLOTTERS`` (each plotter takes ``(group, out_dir)`` and returns the paths it wrote; a
group of another type gets no plots); ``plot_file(path, out_dir)`` does every group of a
file (``gfb plot``). The case name is the result file's stem (``<case>.h5``). pyplot is
imported only when a figure is drawn (``common.pyplot``).
"""
from __future__ import annotations

from pathlib import Path

import h5py

from . import bearings, periodic, quasi_periodic, rotor, transient

PLOTTERS = {
    "modal": rotor.plot_modal,
    "campbell": rotor.plot_campbell,
    "unbalance": rotor.plot_unbalance,
    "coefficients": bearings.plot_coefficients,
    "coefficients_excited": bearings.plot_coefficients_excited,
    "equilibrium": transient.plot_equilibrium,
    "transient": transient.plot_transient,
    "continuation": periodic.plot_continuation,
    "stability_map": periodic.plot_stability_map,
    "quasi_periodic": quasi_periodic.plot_quasi_periodic,
}


class PlotError(Exception):
    """A group that cannot be plotted (missing or malformed datasets); one line."""


def plot_group(group: h5py.Group, out_dir) -> list:
    """Write the plots of one analysis group; [] for a type without plots. A group whose
    datasets are not what its type writes raises PlotError naming the group."""
    plotter = PLOTTERS.get(str(group.attrs.get("type", "")))
    if plotter is None:
        return []
    try:
        return list(plotter(group, out_dir) or [])
    except (KeyError, ValueError, IndexError, TypeError, AttributeError) as err:
        raise PlotError(f"cannot plot {group.name} ({group.attrs.get('type')}): "
                        f"{type(err).__name__}: {err}") from None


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

"""Plots of the `quasi_periodic` analysis (registered in ``plotting.PLOTTERS``).

- ``amplitude``: the half peak-to-peak (max - min) / 2 over the torus of the first output
  vs rotor speed, one curve per branch (delta 0: without excitation), stable solid and
  unstable dashed, with the amplitude of its synchronous harmonic (thin) and the
  stability changes marked;
- ``section``: the stroboscopic section, the invariant circle at theta2 = 0, in the x-y
  plane of the first output pair (outputs 1 and 2, e.g. bearing.gfb1.x and .y), at
  three speeds of each branch (first, middle, last point), minus the mean (static)
  deflection.
"""
from __future__ import annotations

import numpy as np

from .common import finish, pyplot


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _keys(group):
    return sorted((k for k in group.get("branches", {}) if k.isdigit()), key=int)


def _runs(mask):
    """[(start, stop)] of the runs of equal values in a bool array (stop inclusive of
    the next run's first point, so that consecutive runs join)."""
    edges = np.flatnonzero(np.diff(mask.astype(int))) + 1
    bounds = np.r_[0, edges, len(mask)]
    return [(int(a), int(min(b + 1, len(mask)))) for a, b in zip(bounds[:-1], bounds[1:])]


def plot_quasi_periodic(group, out_dir) -> list:
    keys = _keys(group)
    if not keys:
        return []
    return [_amplitude(group, keys, out_dir)] + (
        [_section(group, keys, out_dir)] if group["branches"][keys[0]]["section"].shape[-1]
        >= 2 else [])


def _amplitude(group, keys, out_dir):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    name = "output"
    for i, key in enumerate(keys):
        g = group["branches"][key]
        c = colors[i % len(colors)]
        speed = g["parameter"][()]
        stable = g["stable"][()].astype(bool)
        amp = 0.5 * (g["output_max"][()][:, 0] - g["output_min"][()][:, 0]) * 1e6
        sync = g["synchronous_amplitude"][()][:, 0] * 1e6
        name = _text(g["output_names"][()][0])
        label = f"delta = {g.attrs.get('delta', np.nan):g}"
        for a, b in _runs(stable):
            st = bool(stable[a])
            ax.plot(speed[a:b], amp[a:b], "-" if st else "--", color=c, lw=1.6,
                    label=label if a == 0 else None)
        ax.plot(speed, sync, ":", color=c, lw=1.0, label=f"{label}: synchronous harmonic")
        th = g.attrs.get("threshold_speed", np.nan)
        if np.isfinite(th):
            ax.axvline(th, color=c, lw=0.8, alpha=0.6)
            ax.annotate(f"{_text(g.attrs.get('threshold_kind', ''))} {th:.5g} rad/s",
                        (th, 0.97), xycoords=ax.get_xaxis_transform(), fontsize=7,
                        color=c, rotation=90, va="top", textcoords="offset points",
                        xytext=(2, 0))
    wex = group.attrs.get("excitation_frequency", np.nan)
    return finish(fig, ax, group, out_dir, "amplitude", "rotor speed Omega (rad/s)",
                  f"{name}: (max - min) / 2 (um)",
                  f"torus amplitude, Omega_ex = {wex:g} rad/s (dashed: unstable)")


def _section(group, keys, out_dir):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.0, 5.6))
    styles = ["-", "--", "-.", ":"]
    colors = ["tab:blue", "tab:orange", "tab:green"]
    names = ["x", "y"]
    for i, key in enumerate(keys):
        g = group["branches"][key]
        names = [_text(n) for n in g["output_names"][()][:2]]
        sec, mean = g["section"][()], g["output_mean"][()]
        speed = g["parameter"][()]
        picks = sorted({0, len(speed) // 2, len(speed) - 1})
        for j, pt in enumerate(picks):
            xy = (sec[pt, :, :2] - mean[pt, :2]) * 1e6
            xy = np.vstack([xy, xy[:1]])
            ax.plot(xy[:, 0], xy[:, 1], styles[i % 4], color=colors[j % 3], lw=1.2,
                    label=f"delta {g.attrs.get('delta', np.nan):g}, "
                          f"{speed[pt]:.5g} rad/s")
    ax.set_aspect("equal", adjustable="datalim")
    return finish(fig, ax, group, out_dir, "section", f"{names[0]} - mean (um)",
                  f"{names[-1]} - mean (um)",
                  "stroboscopic section (theta2 = 0): the invariant circle")

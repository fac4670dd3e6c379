"""Plots of the periodic analyses (registered in ``plotting.PLOTTERS`` by type).

- ``continuation``: max and min over the period of the first named output vs rotor speed,
  one panel per (delta, Omega_ex), stable points filled and unstable open, special points
  marked (thesis Figs 4.3.1-4.3.2).
- ``stability_map``: threshold speed of instability vs excitation frequency per delta,
  with the unexcited threshold and Omega_cr2 - Omega_cr1 (thesis Fig 4.3.3); with the
  group attribute ``compare_with`` (another stability_map group of the file, e.g. the
  other model), also ``stability_map_compare``: both maps' threshold speeds divided by
  their unexcited thresholds, per delta, so that a linear and a nonlinear map with
  thresholds far apart are seen together (Fig 4.3.3 a, b).
"""
from __future__ import annotations

import numpy as np
from matplotlib.ticker import MaxNLocator

from .common import finish, pyplot, save

MARKERS = {"neimark-sacker": ("s", "Neimark-Sacker"), "period-doubling": ("D", "period doubling"),
           "fold": ("^", "fold"), "branch-point": ("v", "branch point")}


SHORT = {"neimark-sacker": "NS", "period-doubling": "PD", "fold": "LP",
         "branch-point": "BP", "hopf": "H"}


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _special(g):
    """(index, kind) of each located special point of a branch group."""
    return [(int(r["index"]), _text(r["kind"])) for r in g["special_points"][()]]


def _title(g) -> str:
    return (f"delta = {g.attrs.get('delta', np.nan):g}, Omega_ex = "
            f"{g.attrs.get('excitation_frequency', np.nan):g} rad/s")


def _label(ax, x, y, kind):
    m, _ = MARKERS.get(kind, ("x", kind))
    ax.plot(x, y, m, color="tab:red", ms=7, mfc="none", mew=1.5)
    ax.annotate(f"{SHORT.get(kind, kind)} {x:.5g}", (x, y), textcoords="offset points",
                xytext=(5, 5), fontsize=7, color="tab:red")


def _branch_keys(group):
    """The branch numbers in grid order (the case's (delta, Omega_ex) order)."""
    return sorted((k for k in group["branches"] if k.isdigit()), key=int)


def plot_continuation(group, out_dir) -> list:
    """``branches``: max and min of the first output over the period vs rotor speed,
    one panel per branch in grid order, stable points filled, unstable open, special
    points marked and labelled; ``multipliers``: the largest Floquet multiplier modulus
    vs speed of every branch, with the unit circle."""
    plt = pyplot()
    if "branches" not in group or not _branch_keys(group):
        return []
    keys = _branch_keys(group)
    n = len(keys)
    cols = min(n, 3)
    rows = int(np.ceil(n / cols))
    size = (7.5, 4.8) if n == 1 else (4.4 * cols, 3.4 * rows + 0.4)
    fig, axes = plt.subplots(rows, cols, figsize=size, squeeze=False)
    for ax, key in zip(axes.ravel(), keys):
        g = group["branches"][key]
        speed = g["parameter"][()]
        stable = g["stable"][()].astype(bool)
        name = "output"
        if "output_max" in g:
            hi, lo = g["output_max"][()][:, 0] * 1e6, g["output_min"][()][:, 0] * 1e6
            name = _text(g["output_names"][()][0])
        else:
            hi = lo = np.full(len(speed), np.nan)
        for vals in (hi, lo):
            ax.plot(speed, vals, "-", color="0.6", lw=0.8)
            ax.plot(speed[stable], vals[stable], "o", color="k", ms=3.5)
            ax.plot(speed[~stable], vals[~stable], "o", mfc="white", mec="k", ms=3.5)
        for i, kind in _special(g):
            _label(ax, speed[i], hi[i], kind)
            ax.plot(speed[i], lo[i], MARKERS.get(kind, ("x",))[0], color="tab:red", ms=7,
                    mfc="none", mew=1.5)
        ax.set_title(_title(g), fontsize=9)
        ax.set_xlabel("rotor speed [rad/s]")
        ax.set_ylabel(f"{name} max / min [µm]")
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    fig.suptitle(f"periodic orbits of {group.name.strip('/')}: filled stable, open unstable\n"
                 "NS Neimark-Sacker, PD period doubling, LP fold, BP branch point",
                 fontsize=9)
    fig.tight_layout()
    return [save(fig, group, out_dir, "branches"), _plot_multipliers(group, keys, out_dir)]


def _plot_multipliers(group, keys, out_dir):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, key in enumerate(keys):
        g = group["branches"][key]
        speed = g["parameter"][()]
        mod = g["max_multiplier_modulus"][()] if "max_multiplier_modulus" in g else \
            np.max(np.abs(g["multipliers"][()]), axis=1)
        ax.plot(speed, mod, ".-", color=colors[k % len(colors)], ms=3, lw=1,
                label=_title(g))
        for i, kind in _special(g):
            _label(ax, speed[i], mod[i], kind)
    ax.axhline(1.0, color="k", lw=0.8, ls="--", label="|mu| = 1 (stability limit)")
    ax.legend(fontsize=7)
    return finish(fig, ax, group, out_dir, "multipliers", "rotor speed [rad/s]",
                  "largest Floquet multiplier modulus |mu| [-]",
                  f"Floquet multipliers along the branches: {group.name.strip('/')}",
                  legend=None)


def plot_stability_map(group, out_dir) -> list:
    plt = pyplot()
    wex = group["excitation_frequency"][()]
    deltas = group["delta"][()]
    th = group["threshold_speed"][()]
    fig, axes = plt.subplots(1, len(deltas), figsize=(4.6 * len(deltas), 3.6), squeeze=False)
    base = float(group["unexcited_threshold_speed"][()])
    diff = float(group["critical_speed_difference"][()]) if \
        "critical_speed_difference" in group else np.nan
    model = str(group.attrs.get("model", "linear"))
    for i, (ax, d) in enumerate(zip(axes.ravel(), deltas)):
        ax.plot(wex, th[i], "o-", color="k", ms=3, label=f"{model} model")
        if "boundary" in group:
            for key in group["boundary"]:
                b = group["boundary"][key]
                if abs(float(b.attrs.get("delta", -1)) - d) < 1e-12:
                    ax.plot(b["excitation_frequency"][()], b["speed"][()], "-",
                            color="tab:orange", lw=1.2, label="boundary (2-parameter)")
        ax.axhline(base, color="0.5", ls=":", label="unexcited threshold")
        if "mean_ring_threshold_speed" in group:
            m = float(group["mean_ring_threshold_speed"][()][i])
            if np.isfinite(m):
                ax.axhline(m, color="tab:purple", ls="--", lw=0.8,
                           label="rings held at their mean")
        if np.isfinite(diff):
            ax.axvline(diff, color="tab:red", ls="--", lw=0.8,
                       label="Omega_cr2 - Omega_cr1")
        if "anti_resonance_frequency" in group:
            f = group["anti_resonance_frequency"][()][i]
            if np.isfinite(f):
                ax.axvline(f, color="tab:green", ls="-.", lw=0.8, label="anti-resonance")
        if np.isfinite(base) and np.any(np.isfinite(th[i])):
            gain = max(float(np.nanmax(th[i])) - base, 50.0)
            low = max(base - 4 * gain, float(np.nanmin(th[i])) - 0.1 * gain)
            ax.set_ylim(low, base + 1.2 * gain)   # the anti-resonance peak in view
        ax.set_title(f"delta = {d:g} (points below the frame: parametric resonance)"
                     if np.nanmin(th[i]) < base - 4 * max(np.nanmax(th[i]) - base, 50.0)
                     else f"delta = {d:g}", fontsize=9)
        ax.set_xlabel("excitation frequency [rad/s]")
        ax.set_ylabel("threshold speed [rad/s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    out = [save(fig, group, out_dir, "stability_map")]
    other = str(group.attrs.get("compare_with", ""))
    if other and other in group.file and "threshold_speed" in group.file[other]:
        out.append(_plot_comparison(group, group.file[other], out_dir))
    return out


def _plot_comparison(group, other, out_dir):
    """Threshold / unexcited threshold vs Omega_ex of two maps, one panel per delta of
    ``group`` (the other map's curve where it has the same delta)."""
    plt = pyplot()
    deltas = group["delta"][()]
    fig, axes = plt.subplots(1, len(deltas), figsize=(4.6 * len(deltas), 3.6), squeeze=False)
    styles = (("o-", "k"), ("s--", "tab:blue"))
    for i, (ax, d) in enumerate(zip(axes.ravel(), deltas)):
        for (mk, color), g in zip(styles, (group, other)):
            j = np.nonzero(np.isclose(g["delta"][()], d))[0]
            base = float(g["unexcited_threshold_speed"][()])
            if not len(j) or not np.isfinite(base):
                continue
            ax.plot(g["excitation_frequency"][()], g["threshold_speed"][()][j[0]] / base,
                    mk, color=color, ms=3,
                    label=f"{g.attrs.get('model', 'linear')} ({g.name.lstrip('/')}, "
                          f"{base:.0f} rad/s unexcited)")
        ax.axhline(1.0, color="0.5", ls=":")
        ax.set_title(f"delta = {d:g}", fontsize=9)
        ax.set_xlabel("excitation frequency [rad/s]")
        ax.set_ylabel("threshold speed / unexcited threshold [1]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return save(fig, group, out_dir, "stability_map_compare")

"""Figures of the rotor analyses: mode shapes, Campbell diagram, stability (log
decrement vs speed) and the unbalance Bode plot."""
from __future__ import annotations

import h5py
import numpy as np

from .common import finish, pyplot, save

WHIRL_MARKERS = {1: ("^", "forward whirl"), -1: ("v", "backward whirl"),
                 0: ("o", "planar (no whirl)")}


def _stability(group, out_dir, title):
    plt = pyplot()
    speed = group["speed"][()]
    logdec = group["log_decrement"][()]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for j in range(logdec.shape[1]):
        ax.plot(speed, logdec[:, j], "o-" if len(speed) < 8 else "-", ms=4,
                label=f"mode {j + 1}")
    ax.axhline(0.0, color="k", lw=0.8)
    threshold = group["threshold_speed"][()] if "threshold_speed" in group else np.nan
    if np.isfinite(threshold):
        ax.axvline(threshold, color="r", ls="--", label=f"threshold {threshold:.4g} rad/s")
    return finish(fig, ax, group, out_dir, "stability", "rotor speed [rad/s]",
                  "logarithmic decrement [-]", title)


def _campbell_figure(group, out_dir):
    """Each column a mode (followed by its shape): a line per mode, markers for the
    whirl direction at each speed, the synchronous line and the critical speeds."""
    plt = pyplot()
    speed = group["speed"][()]
    freq = group["damped_frequency"][()]
    whirl = group["whirl"][()]
    fig, ax = plt.subplots(figsize=(9.0, 5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for j in range(freq.shape[1]):
        c = colors[j % len(colors)]
        ax.plot(speed, freq[:, j], "-", color=c, lw=1.2, label=f"mode {j + 1}")
        for w, (marker, _) in WHIRL_MARKERS.items():
            sel = whirl[:, j] == w
            if sel.any() and len(speed) <= 60:
                ax.plot(speed[sel], freq[sel, j], marker, color=c, ms=3.5, ls="none")
    for w, (marker, label) in WHIRL_MARKERS.items():
        if (whirl == w).any():
            ax.plot([], [], marker, color="0.3", ls="none", ms=5, label=label)
    top = max(speed.max(), np.nanmax(freq) if np.isfinite(freq).any() else 0.0)
    ax.plot([0, top], [0, top], "k--", lw=1, label="synchronous (1x)")
    crit = group["critical_speeds"][()] if "critical_speeds" in group else []
    if len(crit):
        ax.plot(crit, crit, "rx", ms=10, mew=2, label="critical speeds")
        for c in crit:
            ax.annotate(f"{c:.0f} rad/s", (c, c), textcoords="offset points",
                        xytext=(6, -12), fontsize=8, color="r")
    ax.set_xlim(speed.min(), speed.max())
    ax.set_ylim(0, np.nanmax(freq) * 1.05 if np.isfinite(freq).any() else 1.0)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return finish(fig, ax, group, out_dir, "campbell", "rotor speed [rad/s]",
                  "damped natural frequency [rad/s]",
                  f"Campbell diagram (modes followed by shape): {group.name.strip('/')}",
                  legend=None)


def _marks(ax, group):
    """Bearings (triangles under the axis) and disks (bars) at their axial positions."""
    for x in (group["bearing_position"][()] if "bearing_position" in group else []):
        ax.plot(x, -1.12, "^", color="tab:brown", ms=7, clip_on=False)
    for x in (group["disk_position"][()] if "disk_position" in group else []):
        ax.axvline(x, color="0.4", lw=2.5, alpha=0.35)


def _mode_shapes(group, out_dir):
    plt = pyplot()
    from matplotlib.lines import Line2D
    z = group["node_position"][()]
    shapes = group["mode_shape"][()]            # (speed, mode, node, 2) complex
    speed = group["speed"][()]
    freq = group["damped_frequency"][()]
    n_mode = min(shapes.shape[1], 8)
    cols = min(n_mode, 4)
    rows = -(-n_mode // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 2.9 * rows + 0.8),
                             squeeze=False, sharex=True, sharey=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for j in range(n_mode):
        ax = axes[j // cols][j % cols]
        for i in range(len(speed)):
            s = shapes[i, j]
            if not np.isfinite(s).all():
                continue
            c = colors[i % len(colors)]
            ax.plot(z, s[:, 0].real, "-", color=c)
            ax.plot(z, s[:, 1].real, "--", color=c)
        _marks(ax, group)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylim(-1.2, 1.2)
        ax.set_title(f"mode {j + 1}: {freq[0, j]:.4g} rad/s at {speed[0]:.4g} rad/s",
                     fontsize=9)
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("axial position [m]")
    for row in axes:
        row[0].set_ylabel("Re(shape) [-], max |x|,|y| = 1")
    for k in range(n_mode, rows * cols):
        axes[k // cols][k % cols].axis("off")
    handles = [Line2D([], [], color=colors[i % len(colors)], label=f"{s:.4g} rad/s")
               for i, s in enumerate(speed)]
    handles += [Line2D([], [], color="k", ls="-", label="x (horizontal)"),
                Line2D([], [], color="k", ls="--", label="y (vertical)"),
                Line2D([], [], color="tab:brown", marker="^", ls="none", label="bearing"),
                Line2D([], [], color="0.4", lw=2.5, alpha=0.35, label="disk")]
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 7), fontsize=8)
    fig.suptitle(f"mode shapes: {group.name.strip('/')}", fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return save(fig, group, out_dir, "modeshapes")


def plot_modal(group: h5py.Group, out_dir) -> list:
    """Mode shapes (x and y along the shaft) and log decrement vs speed."""
    if "damped_frequency" not in group:
        return []
    return [_mode_shapes(group, out_dir),
            _stability(group, out_dir, f"stability: {group.name.strip('/')}")]


def plot_campbell(group: h5py.Group, out_dir) -> list:
    """Campbell diagram (synchronous line, critical speeds, whirl markers) and stability."""
    if "damped_frequency" not in group:
        return []
    return [_campbell_figure(group, out_dir),
            _stability(group, out_dir, f"stability: {group.name.strip('/')}")]


def plot_unbalance(group: h5py.Group, out_dir) -> list:
    """Bode plot: amplitude (um) and phase (deg) vs speed at the output nodes, x and y."""
    if "amplitude" not in group:
        return []
    plt = pyplot()
    speed = group["speed"][()]
    amp = group["amplitude"][()]                  # (speed, output, 2) m
    phase = group["phase"][()]                    # (speed, output, 2) rad
    nodes = group["output_node"][()]
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, node in enumerate(nodes):
        c = colors[k % len(colors)]
        for d, ls in ((0, "-"), (1, "--")):
            label = f"node {node} {'xy'[d]}"
            ax1.semilogy(speed, amp[:, k, d] * 1e6, ls, color=c, label=label)
            ax2.plot(speed, np.degrees(np.unwrap(phase[:, k, d])), ls, color=c)
    ax1.set_ylabel("amplitude [µm]")
    ax2.set_ylabel("phase [deg]")
    ax2.set_xlabel("rotor speed [rad/s]")
    ax1.set_title(f"unbalance response: {group.name.strip('/')}")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3, which="both")
    ax1.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return [save(fig, group, out_dir, "bode")]

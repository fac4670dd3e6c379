"""Figures of the nonlinear rotor-bearing analyses: the equilibrium's modes and onset of
instability (thesis Fig 4.1.4c) and the transient response (Fig 4.1.4a,b)."""
from __future__ import annotations

import numpy as np

from .common import case_name, pyplot, save


def plot_equilibrium(group, out_dir) -> list:
    """Fig 4.1.4c: log decrement vs damped natural frequency of the modes at each speed
    (up to 3 speeds); more speeds: log decrement vs speed with the onset of instability."""
    plt = pyplot()
    name, case = group.name.strip("/"), case_name(group)
    paths = []
    speeds = group["speed"][()]
    if len(speeds) > 3:                              # log decrement vs speed, one line a mode
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(speeds, group["log_decrement"][()], "o-", ms=3)
        ax.axhline(0.0, color="0.5", lw=0.8)
        thr = group.attrs.get("threshold_speed", np.nan)
        if np.isfinite(thr):
            ax.axvline(thr, color="r", ls="--", lw=1, label=f"onset of instability {thr:.4g} rad/s")
            ax.legend(fontsize=8)
        ax.set_xlabel("speed [rad/s]")
        ax.set_ylabel("log decrement of the rotor modes [-]")
        ax.set_title(f"{case}/{name}: linearised nonlinear model")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        return [save(fig, group, out_dir, "stability")]
    for k, w in enumerate(speeds):
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(group["damped_frequency"][k], group["log_decrement"][k], "ko",
                label="nonlinear model, linearised")
        for lab, mk in (("reduced", "bs"), ("full", "r^")):
            if f"linear_{lab}_damped_frequency" in group:
                ax.plot(group[f"linear_{lab}_damped_frequency"][k],
                        group[f"linear_{lab}_log_decrement"][k], mk, mfc="none",
                        label=f"linear coefficients, {lab} rotor")
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_xlabel("damped natural frequency [rad/s]")
        ax.set_ylabel("log decrement [-]")
        ax.set_title(f"{case}/{name}: modes at {w:g} rad/s")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        paths.append(save(fig, group, out_dir, f"modes_{w:g}"))
    return paths


def plot_transient(group, out_dir) -> list:
    """Envelope vs speed (with the linear responses when present) and the last orbits."""
    plt = pyplot()
    name = group.name.strip("/")
    case = case_name(group)
    nodes = group["output_node"][()]
    paths = []
    sp, amp = group["revolution_speed"][()], group["amplitude"][()]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for a, ax in enumerate(axes):
        ax.plot(sp, 1e6 * amp[:, 0, a], "k-", lw=1, label="nonlinear, reduced (time integration)")
        for key, style, lab in (("linear_reduced_amplitude", "b--", "linear, reduced"),
                                ("linear_full_amplitude", "r:", "linear, full")):
            if key in group:
                ax.plot(sp, 1e6 * group[key][()][:, 0, a], style, lw=1.2, label=lab)
        ax.set_xlabel("speed [rad/s]")
        ax.set_ylabel(f"{'xy'[a]} amplitude at node {nodes[0]} [µm]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{case}/{name}: unbalance response")
    fig.tight_layout()
    paths.append(save(fig, group, out_dir, "envelope"))
    d = group["displacement"][()]
    n_last = min(len(d), 4 * 32)
    fig, ax = plt.subplots(figsize=(5, 5))
    for k, n in enumerate(nodes):
        ax.plot(1e6 * d[-n_last:, k, 0], 1e6 * d[-n_last:, k, 1], lw=0.8, label=f"node {n}")
    ax.set_xlabel("x [µm]")
    ax.set_ylabel("y [µm]")
    ax.set_aspect("equal", "datalim")
    ax.legend(fontsize=8)
    ax.set_title(f"{case}/{name}: last orbits")
    paths.append(save(fig, group, out_dir, "orbits"))
    return paths

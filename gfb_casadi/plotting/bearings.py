"""Figures of the bearing-coefficient analyses (thesis Figs 4.1.1-4.1.2 and 4.2.1-4.2.4).

``plot_coefficients(group, out_dir)``: the 4 stiffness and the 4 damping coefficients vs
bearing number, one curve per compliance (PNGs ``<case>_<analysis>_stiffness.png``,
``_damping.png``, ``_equilibrium.png``). ``plot_coefficients_excited(group, out_dir)``: the
coefficients over one period of the ring deformation, one panel per coefficient, curves
for each bearing number and excitation frequency (``_stiffness.png``, ``_damping.png``).
Each returns the list of paths written.
"""
from __future__ import annotations

import numpy as np

from .common import pyplot, save

LABELS = (("xx", 0, 0), ("xy", 0, 1), ("yx", 1, 0), ("yy", 1, 1))


def plot_coefficients(group, out_dir) -> list:
    plt = pyplot()
    lam = group["bearing_number"][()]
    alpha = group["compliance"][()]
    paths = []
    for name, sym in (("stiffness", "K"), ("damping", "C")):
        data = group[name][()]
        fig, axes = plt.subplots(2, 2, figsize=(9, 7), sharex=True)
        for ax, (lab, i, j) in zip(axes.ravel(), LABELS):
            for ia, a in enumerate(alpha):
                ax.plot(lam, data[ia, :, i, j], "o-", label=rf"$\bar\alpha_f$ = {a:g}")
            ax.set_title(rf"$\bar {sym}_{{{lab}}}$")
            ax.grid(True, alpha=0.3)
        for ax in axes[1]:
            ax.set_xlabel(r"bearing number $\Lambda$")
        axes[0, 0].legend()
        norm = group[name].attrs.get("normalisation", "")
        fig.suptitle(f"{name} coefficients ({norm}), W_bar = {group.attrs.get('load_bar', np.nan):g}")
        fig.tight_layout()
        paths.append(save(fig, group, out_dir, name))
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    for ia, a in enumerate(alpha):
        axes[0].plot(lam, group["eccentricity"][ia], "o-", label=rf"$\bar\alpha_f$ = {a:g}")
        axes[1].plot(lam, np.degrees(group["attitude_angle"][ia]), "o-")
    axes[0].set_ylabel(r"eccentricity $\varepsilon$")
    axes[1].set_ylabel(r"attitude angle $\theta_0$ (deg)")
    for ax in axes:
        ax.set_xlabel(r"bearing number $\Lambda$")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    paths.append(save(fig, group, out_dir, "equilibrium"))
    return paths


def plot_coefficients_excited(group, out_dir) -> list:
    plt = pyplot()
    lam = group["bearing_number"][()]
    ratio = group["excitation_frequency_ratio"][()]
    phase = group["phase"][()]
    ph = np.append(phase, 2 * np.pi)          # close the period
    paths = []
    styles = ["-", "--", ":", "-."]
    for name, sym in (("stiffness", "K"), ("damping", "C")):
        data = group[name][()]                # (n_L, n_ex, n_phase, 2, 2)
        fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), sharex=True)
        for ax, (lab, i, j) in zip(axes.ravel(), LABELS):
            for il, l in enumerate(lam):
                for ie, r in enumerate(ratio):
                    v = data[il, ie, :, i, j]
                    ax.plot(ph, np.append(v, v[0]), styles[ie % len(styles)], color=f"C{il}",
                            label=rf"$\Lambda$ = {l:g}, $\Omega_{{ex}}/\Omega_r$ = {r:g}")
            ax.set_title(rf"$\bar {sym}_{{{lab}}}$")
            ax.grid(True, alpha=0.3)
        for ax in axes[1]:
            ax.set_xlabel(r"$\Omega_{ex} t$ (rad)")
            ax.set_xticks(np.linspace(0, 2 * np.pi, 5))
            ax.set_xticklabels(["0", r"$\pi/2$", r"$\pi$", r"$3\pi/2$", r"$2\pi$"])
        axes[0, 0].legend(fontsize=7)
        fig.suptitle(f"{name} over one ring period, dh/c = "
                     f"{group.attrs.get('dh_over_clearance', np.nan):g}")
        fig.tight_layout()
        paths.append(save(fig, group, out_dir, name))
    return paths

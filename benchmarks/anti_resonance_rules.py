"""Which rule predicts the anti-resonance? Reads finished ``stability_map`` groups and
prints, per map and delta, the anti-resonance excitation frequency and threshold gain
beside the two candidate rules (README "The thesis's question with three models"):

- ``Omega_cr2 - Omega_cr1``: the difference of the first two critical speeds of the
  unexcited rotor (thesis 3.3.1; dataset ``critical_speed_difference``);
- the mode gap at the operating speed: ``|omega_j - omega_c|`` at the unexcited
  threshold speed, omega_c the damped frequency of the mode losing stability there (the
  smallest |log decrement| of ``log_decrement_at_threshold``) and omega_j the other
  mode whose gap is nearest the anti-resonance (the pair is printed: the excitation
  couples the critical mode to it by the difference combination).

    python benchmarks/anti_resonance_rules.py RESULT.h5:GROUP [RESULT.h5:GROUP ...]

The maps come from the shipped cases, e.g. ``gfb run cases/thesis_stability_fig431.yaml
--only map --jobs 2 --out out/`` then ``out/thesis_stability_fig431.h5:map``.
"""
from __future__ import annotations

import argparse

import h5py
import numpy as np


def rules(group) -> list[dict]:
    """One row per delta of a stability_map group: delta, anti-resonance frequency and
    gain (rad/s), the unexcited threshold (rad/s), Omega_cr2 - Omega_cr1 (rad/s), the
    nearest mode gap (rad/s) and its pair (omega_c, omega_j) rad/s."""
    g = group
    wd = np.asarray(g["damped_frequency_at_threshold"][()], float)
    dec = np.asarray(g["log_decrement_at_threshold"][()], float)
    ok = np.isfinite(wd) & np.isfinite(dec)
    wd, dec = wd[ok], dec[ok]
    c = int(np.argmin(np.abs(dec)))
    gaps = np.abs(wd - wd[c])
    rows = []
    for i, d in enumerate(g["delta"][()]):
        ar = float(g["anti_resonance_frequency"][()][i])
        others = np.flatnonzero(np.arange(len(wd)) != c)
        j = int(others[np.argmin(np.abs(gaps[others] - ar))])
        rows.append({"delta": float(d), "frequency": ar,
                     "gain": float(g["anti_resonance_gain"][()][i]),
                     "threshold": float(g["unexcited_threshold_speed"][()]),
                     "cr_difference": float(g["critical_speed_difference"][()]),
                     "gap": float(gaps[j]), "pair": (float(wd[c]), float(wd[j]))})
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("maps", nargs="+", help="FILE.h5:GROUP of a stability_map")
    args = ap.parse_args()
    print("| map | delta | unexcited threshold | anti-resonance Omega_ex | gain | "
          "Omega_cr2 - Omega_cr1 | mode gap (pair) |")
    print("|---|---|---|---|---|---|---|")
    for item in args.maps:
        path, name = item.rsplit(":", 1)
        with h5py.File(path, "r") as f:
            for r in rules(f[name]):
                a, b = r["pair"]
                print(f"| {path.rsplit('/', 1)[-1]}:{name} | {r['delta']:g} | "
                      f"{r['threshold']:.0f} | {r['frequency']:.0f} | {r['gain']:.0f} | "
                      f"{r['cr_difference']:.0f} | {r['gap']:.0f} ({a:.0f}, {b:.0f}) |")


if __name__ == "__main__":
    main()

"""Which rule predicts the anti-resonance? Reads finished ``stability_map`` groups and
prints, per map and delta, the anti-resonance excitation frequency and threshold gain
beside the two candidate rules (README "The thesis's question with three models"):

- ``Omega_cr2 - Omega_cr1``: the difference of the first two critical speeds of the
  unexcited rotor (thesis 3.3.1; dataset ``critical_speed_difference``);
- the mode gap at the operating speed: ``|omega_j - omega_c|`` at the unexcited
  threshold speed, omega_c the damped frequency of the mode losing stability there (the
  smallest |log decrement| of ``log_decrement_at_threshold``) and omega_j the other
  mode whose gap is nearest the anti-resonance (the pair is printed);
- with ``CASE.yaml=`` before the map, the coupled mode gap: the same at the threshold
  speed among the modes that the case's coefficient modulation couples to the critical
  mode at first order (gfb_casadi/analysis/mode_coupling.py; the linear-approach model of
  the map, for a ``model: nonlinear`` map the own-whirl linear approach with the thesis's
  uniform modulation as its stand-in: both bearings are modulated in phase either way, so
  that modes of opposite symmetry about the rotor's middle do not couple).

    python benchmarks/anti_resonance_rules.py [CASE.yaml=]RESULT.h5:GROUP ...

The maps come from the shipped cases, e.g. ``gfb run cases/thesis_stability_fig431.yaml
--only map --jobs 2 --out out/`` then ``out/thesis_stability_fig431.h5:map``.
"""
from __future__ import annotations

import argparse
import functools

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


@functools.lru_cache(maxsize=None)
def _coupling(case_path, name, threshold, n_modes=8):
    """(lam (2n,) 1/s, Gp, Gm (2n, 2n) 1/s, modes (n_modes,) indices, critical index)
    of the map's linear model at ``threshold`` rad/s."""
    import dataclasses
    import tempfile

    from gfb_casadi.analysis.mode_coupling import modal_coupling
    from gfb_casadi.analysis.periodic.model import build_model, model_data
    from gfb_casadi.analysis.quasi_periodic.energy import (modulation_state_matrices,
                                                           state_matrix)
    from gfb_casadi.case.load import load_case
    from gfb_casadi.run import RunContext
    case = load_case(case_path)
    spec = next(a for a in case.analyses if a.name == name)
    changes = {"speed_range": (threshold - 50.0, threshold + 50.0), "table_points": 5}
    if spec.model == "nonlinear":
        changes.update(model="linear", bearing_whirl="modal", modulation=None)
    spec = dataclasses.replace(spec, **changes)
    with tempfile.TemporaryDirectory() as out:
        model = build_model(model_data(RunContext(case, out, quiet=True), spec))
    bm = model.bearing_matrices()
    Kb0, Cb0 = (np.array(m) for m in bm(threshold, 0.0, 1.0, 0.0))
    A = state_matrix(model.rotor, Kb0, Cb0, threshold)
    lam, _, Gp, Gm = modal_coupling(A, *modulation_state_matrices(model.rotor, bm,
                                                                   threshold))
    up = np.flatnonzero(lam.imag > 1e-6)
    up = up[np.argsort(lam.imag[up], kind="stable")][:n_modes]
    return lam, Gp, Gm, up, up[int(np.argmax(lam.real[up]))]


def coupled_gap(case_path, name, threshold, frequency):
    """(gap rad/s, (omega_c, omega_j) rad/s) of the coupled pair at ``threshold`` rad/s
    for the anti-resonance ``frequency`` rad/s, from the case's map ``name``."""
    from gfb_casadi.analysis.mode_coupling import coupled_partner
    lam, Gp, Gm, up, c = _coupling(case_path, name, threshold)
    j = coupled_partner(lam, Gp, Gm, c, frequency, up)
    if j is None:
        return float("nan"), (float(lam[c].imag), float("nan"))
    return (float(abs(lam[j].imag - lam[c].imag)),
            (float(lam[c].imag), float(lam[j].imag)))


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("maps", nargs="+", help="[CASE.yaml=]FILE.h5:GROUP of a stability_map")
    args = ap.parse_args()
    print("| map | delta | unexcited threshold | anti-resonance Omega_ex | gain | "
          "Omega_cr2 - Omega_cr1 | mode gap (pair) | coupled mode gap (pair) |")
    print("|---|---|---|---|---|---|---|---|")
    for item in args.maps:
        case_path, item = item.split("=", 1) if "=" in item else (None, item)
        path, name = item.rsplit(":", 1)
        with h5py.File(path, "r") as f:
            rows = rules(f[name])
        for r in rows:
            a, b = r["pair"]
            coupled = "-"
            if case_path is not None:
                gap, (c, j) = coupled_gap(case_path, name, r["threshold"], r["frequency"])
                coupled = f"{gap:.0f} ({c:.0f}, {j:.0f})"
            print(f"| {path.rsplit('/', 1)[-1]}:{name} | {r['delta']:g} | "
                  f"{r['threshold']:.0f} | {r['frequency']:.0f} | {r['gain']:.0f} | "
                  f"{r['cr_difference']:.0f} | {r['gap']:.0f} ({a:.0f}, {b:.0f}) | "
                  f"{coupled} |", flush=True)


if __name__ == "__main__":
    main()

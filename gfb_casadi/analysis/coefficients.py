"""The bearing-coefficient analyses of gas foil bearings (result layout in
docs/results.md):

- ``coefficients``: equilibrium (eccentricity, attitude) and the 4 K + 4 C (thesis
  normalisation ``K c / (p0 R^2)``, ``C c Omega / (p0 R^2)``, rotor x/y axes) over bearing
  numbers (or speeds) for a list of compliances; SI copies beside them.
- ``coefficients_excited``: the same over one period of the ring's deformation (thesis
  2.3) at ``n_phase`` phases, for each bearing number and excitation frequency, with each
  coefficient's mean, amplitude ratio and phase of its first harmonic.

The tables are computed by :func:`gfb_casadi.models.bearings.foil.tables.tabulate`; the
models come from the case by :mod:`gfb_casadi.case.build`.
"""
from __future__ import annotations

import numpy as np

from gfb_casadi.case import build
from gfb_casadi.io.results import write_dataset
from gfb_casadi.models.bearings.foil.ring import excited_coefficients
from gfb_casadi.models.bearings.foil.static import FoilBearing
from gfb_casadi.models.bearings.foil.tables import tabulate

AXES = "rotor x (horizontal), y (vertical, up); [i, j] = force i per motion j"
NORM_K = "K c / (p0 R^2)"
NORM_C = "C c Omega / (p0 R^2)"
RATED_SPEED = 1000.0      # rad/s, thesis 4.2: excitation frequencies are shown / Omega_r


def _load_bar(ctx, spec, bearing: FoilBearing) -> float:
    """W_bar = W / (p0 R^2): the analysis's load, else the rotor's static reaction."""
    if spec.load is not None:
        return float(spec.load)
    if spec.load_newton is not None:
        return float(spec.load_newton) / bearing.force_scale
    if ctx.case.rotor is not None and ctx.bearing(spec.bearing).node is not None:
        return ctx.bearing_load(spec.bearing) / bearing.force_scale
    raise ValueError(f"analysis {spec.name}: give load (W/(p0 R^2)) or load_newton (N)")


def _bearing_numbers(spec, bearing: FoilBearing) -> np.ndarray:
    if spec.bearing_numbers is not None:
        return np.asarray(spec.bearing_numbers, float)
    if spec.speeds is not None:
        return np.asarray(bearing.bearing_number(np.asarray(spec.speeds, float)))
    raise ValueError(f"analysis {spec.name}: give bearing_numbers or speeds")


def _scale_attrs(group, bearing: FoilBearing, load_bar, whirl_ratio):
    group.attrs["load_bar"] = load_bar
    group.attrs["load_newton"] = load_bar * bearing.force_scale
    group.attrs["whirl_ratio"] = whirl_ratio
    group.attrs["force_scale_p0_R2"] = bearing.force_scale
    group.attrs["clearance"] = bearing.clearance
    group.attrs["normalisation"] = f"stiffness {NORM_K}, damping {NORM_C}, load W/(p0 R^2)"
    group.attrs["axes"] = AXES
    group.attrs["couette"] = bearing.couette
    group.attrs["subambient_forces"] = bearing.subambient_forces
    group.attrs["clamp_width"] = bearing.clamp_width
    group.attrs["foil_model"] = bearing.foil_model
    group.attrs["mesh"] = [bearing.grid.n_theta, bearing.grid.n_z]


def write_table(group, t: dict):
    """Write a coefficient_table dict with the layout of docs/results.md."""
    d2 = ["compliance", "bearing_number"]
    d4 = d2 + ["force_axis", "motion_axis"]
    write_dataset(group, "compliance", t["compliance"], "1", "alpha_f = p0 / (k_f c)")
    write_dataset(group, "bearing_number", t["bearing_number"], "1",
                  "Lambda = 6 mu Omega R^2 / (p0 c^2)")
    write_dataset(group, "speed", t["speed"], "rad/s", "journal speed Omega",
                  dims=["bearing_number"])
    write_dataset(group, "eccentricity", t["eccentricity"], "1", "e / c at equilibrium", dims=d2)
    write_dataset(group, "attitude_angle", t["attitude_angle"], "rad",
                  "theta0 of (2.2.15), from the load line (down) towards +x", dims=d2)
    write_dataset(group, "converged", t["converged"], "1", "static solve converged", dims=d2)
    write_dataset(group, "stiffness", t["stiffness"], "1", "stiffness coefficients", dims=d4,
                  normalisation=NORM_K, axes=AXES)
    write_dataset(group, "damping", t["damping"], "1", "damping coefficients", dims=d4,
                  normalisation=NORM_C, axes=AXES)
    write_dataset(group, "stiffness_si", t["stiffness_si"], "N/m", "stiffness coefficients",
                  dims=d4, axes=AXES)
    write_dataset(group, "damping_si", t["damping_si"], "N s/m", "damping coefficients",
                  dims=d4, axes=AXES)
    write_dataset(group, "message", t["messages"].astype(str), "1", "static solver message",
                  dims=d2)


def run_coefficients(ctx, spec, group) -> bool:
    """Runner of ``type: coefficients`` (see module docstring)."""
    bspec = ctx.bearing(spec.bearing)
    bearing = build.foil_bearing(bspec)
    load = _load_bar(ctx, spec, bearing)
    lams = _bearing_numbers(spec, bearing)
    ctx.log(f"{spec.name}: {bspec.name}, W_bar = {load:g}, {lams.size} bearing numbers, "
            f"mesh {bearing.grid.n_theta} x {bearing.grid.n_z}")
    t = tabulate(bearing, load, lams, spec.compliances, spec.whirl_ratio, ctx.log)
    _scale_attrs(group, bearing, load, spec.whirl_ratio)
    write_table(group, t)
    for ia, il in zip(*np.nonzero(~t["converged"])):
        ctx.log(f"{spec.name}: alpha_f = {t['compliance'][ia]:g}, Lambda = "
                f"{t['bearing_number'][il]:g} failed: {t['messages'][ia, il]}")
    return bool(t["converged"].all())


def run_coefficients_excited(ctx, spec, group) -> bool:
    """Runner of ``type: coefficients_excited`` (thesis 2.3, Figs 4.2.1-4.2.4)."""
    bspec = ctx.bearing(spec.bearing)
    bearing, ring = build.foil_bearing(bspec), build.ring(bspec)
    load = _load_bar(ctx, spec, bearing)
    lams = _bearing_numbers(spec, bearing)
    wex = np.asarray(spec.excitation_frequencies, float)
    nl, ne, nph = lams.size, wex.size, int(spec.n_phase)
    K = np.full((nl, ne, nph, 2, 2), np.nan)
    C = np.full_like(K, np.nan)
    ecc, att = np.full((nl, ne, nph), np.nan), np.full((nl, ne, nph), np.nan)
    ok = np.zeros((nl, ne, nph), bool)
    harm = {k: [np.full((nl, ne, 2, 2), np.nan) for _ in range(3)] for k in ("K", "C")}
    F0 = np.nan
    for il, lam in enumerate(lams):
        for ie, w in enumerate(wex):
            ctx.log(f"{spec.name}: Lambda = {lam:g}, Omega_ex = {w:g} rad/s, {nph} phases")
            r = excited_coefficients(bearing, ring, load, lam, w, spec.dh_over_clearance,
                                     nph, spec.whirl_ratio)
            K[il, ie], C[il, ie], ok[il, ie] = r.K, r.C, r.success
            ecc[il, ie], att[il, ie], F0 = r.eccentricity, r.attitude_angle, r.force_F0
            for k in ("K", "C"):
                for n in range(3):
                    harm[k][n][il, ie] = r.harmonics[k][n]
    _scale_attrs(group, bearing, load, spec.whirl_ratio)
    group.attrs["dh_over_clearance"] = spec.dh_over_clearance
    group.attrs["rated_speed"] = RATED_SPEED
    group.attrs["compliance"] = bearing.compliance
    d = ["bearing_number", "excitation_frequency", "phase"]
    d5 = d + ["force_axis", "motion_axis"]
    dh = ["bearing_number", "excitation_frequency", "force_axis", "motion_axis"]
    write_dataset(group, "bearing_number", lams, "1", "Lambda = 6 mu Omega R^2 / (p0 c^2)")
    write_dataset(group, "speed", bearing.speed(lams), "rad/s", "journal speed",
                  dims=["bearing_number"])
    write_dataset(group, "excitation_frequency", wex, "rad/s", "Omega_ex of the ring load")
    write_dataset(group, "excitation_frequency_ratio", wex / RATED_SPEED, "1",
                  "Omega_ex / Omega_r, rated speed 1000 rad/s (thesis 4.2)",
                  dims=["excitation_frequency"])
    write_dataset(group, "phase", 2 * np.pi * np.arange(nph) / nph, "rad", "Omega_ex t")
    write_dataset(group, "ring_force", F0, "N", "F0 of (2.3.4) giving dh_over_clearance")
    write_dataset(group, "eccentricity", ecc, "1", "e / c", dims=d)
    write_dataset(group, "attitude_angle", att, "rad", "theta0 of (2.3.8)", dims=d)
    write_dataset(group, "converged", ok, "1", "static solve converged", dims=d)
    write_dataset(group, "stiffness", K, "1", "stiffness over the ring period", dims=d5,
                  normalisation=NORM_K, axes=AXES)
    write_dataset(group, "damping", C, "1", "damping over the ring period", dims=d5,
                  normalisation=NORM_C, axes=AXES)
    for k, name, norm in (("K", "stiffness", NORM_K), ("C", "damping", NORM_C)):
        mean, delta, psi = harm[k]
        write_dataset(group, f"{name}_mean", mean, "1", "mean over the period", dims=dh,
                      normalisation=norm, axes=AXES)
        write_dataset(group, f"{name}_amplitude_ratio", delta, "1",
                      "first-harmonic amplitude / |mean| (delta of (2.3.1))", dims=dh)
        write_dataset(group, f"{name}_phase", psi, "rad",
                      "psi of c(t) ~ mean + |mean| delta sin(Omega_ex t + psi)", dims=dh)
    return bool(ok.all())

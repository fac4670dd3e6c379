"""Coefficient tables of gas foil bearings and their interpolants over speed.

Analyses (DESIGN section 6 "Coefficient tables", docs/internal_api.md):

- ``coefficients``: equilibrium (eccentricity, attitude) and the 4 K + 4 C (thesis
  normalisation ``K c / (p0 R^2)``, ``C c Omega / (p0 R^2)``, rotor x/y axes) over bearing
  numbers (or speeds) for a list of compliances; SI copies beside them.
- ``coefficients_excited``: the same over one period of the ring's deformation (thesis
  2.3) at ``n_phase`` phases, for each bearing number and excitation frequency, with each
  coefficient's mean, amplitude ratio and phase of its first harmonic.

``foil_coefficient_function(bearing_spec, load_newton, speeds)`` gives a rotor analysis
``coefficients(speed) -> (K (2,2) N/m, C (2,2) N s/m)`` from B-spline interpolants of
the table over speed.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from gfb_casadi.models.bearings.foil.static import FoilBearing
from gfb_casadi.models.bearings.foil.ring import Ring, excited_coefficients
from gfb_casadi.io.results import write_dataset

AXES = "rotor x (horizontal), y (vertical, up); [i, j] = force i per motion j"
NORM_K = "K c / (p0 R^2)"
NORM_C = "C c Omega / (p0 R^2)"
RATED_SPEED = 1000.0      # rad/s, thesis 4.2: excitation frequencies are shown / Omega_r


# --- specs -> models -------------------------------------------------------------------
def compliance_of(spec) -> float:
    """alpha_f = p0 / (k_f c) of a FoilBearingSpec (from ``compliance`` or ``bump_stiffness``)."""
    foil = spec.foil
    if getattr(foil, "compliance", None) is not None:
        return float(foil.compliance)
    k_f = getattr(foil, "bump_stiffness", None)
    if k_f is None or k_f <= 0:
        raise ValueError(f"bearing {spec.name}: foil needs compliance or bump_stiffness > 0")
    return spec.gas.ambient_pressure / (k_f * spec.geometry.clearance)


def bearing_from_spec(spec, compliance=None) -> FoilBearing:
    """FoilBearing of a ``type: foil`` bearing spec (compliance overridable)."""
    g, gas, m, opt = spec.geometry, spec.gas, spec.mesh, spec.model
    return FoilBearing(g.radius, g.length, g.clearance, g.foil_start_angle,
                       gas.ambient_pressure, gas.viscosity,
                       compliance_of(spec) if compliance is None else compliance,
                       spec.foil.loss_factor, m.n_theta, m.n_z, couette=opt.couette,
                       subambient_forces=opt.subambient_forces, clamp_width=opt.clamp_width,
                       foil_model=opt.foil_model)


def ring_from_spec(spec) -> Ring:
    r = spec.ring
    if r is None:
        raise ValueError(f"bearing {spec.name}: coefficients_excited needs a 'ring' block")
    return Ring(r.inner_radius, r.outer_radius, r.width, r.youngs_modulus, r.poisson_ratio)


def _load_bar(ctx, spec, bearing: FoilBearing) -> float:
    """W_bar = W / (p0 R^2): the analysis's load, else the rotor's static reaction."""
    if getattr(spec, "load", None) is not None:
        return float(spec.load)
    if getattr(spec, "load_newton", None) is not None:
        return float(spec.load_newton) / bearing.force_scale
    if ctx.case.rotor is not None and ctx.bearing(spec.bearing).node is not None:
        return ctx.bearing_load(spec.bearing) / bearing.force_scale
    raise ValueError(f"analysis {spec.name}: give load (W/(p0 R^2)) or load_newton (N)")


def _bearing_numbers(spec, bearing: FoilBearing) -> np.ndarray:
    if getattr(spec, "bearing_numbers", None) is not None:
        return np.asarray(spec.bearing_numbers, float)
    if getattr(spec, "speeds", None) is not None:
        return np.asarray(bearing.bearing_number(np.asarray(spec.speeds, float)))
    raise ValueError(f"analysis {spec.name}: give bearing_numbers or speeds")


# --- tables ----------------------------------------------------------------------------
def coefficient_table(bearing: FoilBearing, load_bar, bearing_numbers, compliances=None,
                      whirl_ratio=1.0, log=None) -> dict:
    """Equilibria and coefficients on the grid compliances x bearing numbers.

    Returns arrays: ``compliance`` (n_a,), ``bearing_number`` (n_L,), ``speed`` (n_L,) rad/s,
    ``eccentricity``, ``attitude_angle`` (rad), ``converged`` (n_a, n_L), ``stiffness``,
    ``damping`` (n_a, n_L, 2, 2) thesis-normalised, ``stiffness_si`` (N/m), ``damping_si``
    (N s/m), ``messages`` (n_a, n_L) str. Bearing numbers are swept in increasing order,
    each static solve starting from the previous one.
    """
    lams = np.asarray(bearing_numbers, float)
    alphas = np.asarray([bearing.compliance] if compliances is None else compliances, float)
    na, nl = alphas.size, lams.size
    out = dict(compliance=alphas, bearing_number=lams, speed=np.asarray(bearing.speed(lams)),
               eccentricity=np.full((na, nl), np.nan), attitude_angle=np.full((na, nl), np.nan),
               converged=np.zeros((na, nl), bool), stiffness=np.full((na, nl, 2, 2), np.nan),
               damping=np.full((na, nl, 2, 2), np.nan), messages=np.empty((na, nl), object))
    order = np.argsort(lams)
    for ia, a in enumerate(alphas):
        b = bearing if a == bearing.compliance else bearing.with_compliance(a)
        guess = None
        for il in order:
            s = b.static(load_bar, lams[il], guess=guess)
            if not s.success and guess is not None:
                s = b.static(load_bar, lams[il])
            guess = s if s.success else guess
            co = b.coefficients(load_bar, lams[il], whirl_ratio, static=s)
            out["eccentricity"][ia, il] = s.eccentricity if s.success else np.nan
            out["attitude_angle"][ia, il] = s.attitude_angle if s.success else np.nan
            out["converged"][ia, il] = co.success
            out["stiffness"][ia, il], out["damping"][ia, il] = co.K, co.C
            out["messages"][ia, il] = s.message
            if log is not None:
                log(f"alpha_f = {a:g}, Lambda = {lams[il]:g}: {s.message}, eps = "
                    f"{s.eccentricity:.4f}")
    s = bearing.force_scale / bearing.clearance
    out["stiffness_si"] = out["stiffness"] * s
    out["damping_si"] = out["damping"] * s / out["speed"][None, :, None, None]
    return out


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
    """Write a coefficient_table dict with the layout of DESIGN section 6."""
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
    bearing = bearing_from_spec(bspec)
    load = _load_bar(ctx, spec, bearing)
    lams = _bearing_numbers(spec, bearing)
    ctx.log(f"{spec.name}: {bspec.name}, W_bar = {load:g}, {lams.size} bearing numbers, "
            f"mesh {bearing.grid.n_theta} x {bearing.grid.n_z}")
    t = coefficient_table(bearing, load, lams, spec.compliances, spec.whirl_ratio, ctx.log)
    _scale_attrs(group, bearing, load, spec.whirl_ratio)
    write_table(group, t)
    for ia, il in zip(*np.nonzero(~t["converged"])):
        ctx.log(f"{spec.name}: alpha_f = {t['compliance'][ia]:g}, Lambda = "
                f"{t['bearing_number'][il]:g} failed: {t['messages'][ia, il]}")
    return bool(t["converged"].all())


def run_coefficients_excited(ctx, spec, group) -> bool:
    """Runner of ``type: coefficients_excited`` (thesis 2.3, Figs 4.2.1-4.2.4)."""
    bspec = ctx.bearing(spec.bearing)
    bearing, ring = bearing_from_spec(bspec), ring_from_spec(bspec)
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
        write_dataset(group, f"{name}_mean", mean, "1", f"mean over the period", dims=dh,
                      normalisation=norm, axes=AXES)
        write_dataset(group, f"{name}_amplitude_ratio", delta, "1",
                      "first-harmonic amplitude / |mean| (delta of (2.3.1))", dims=dh)
        write_dataset(group, f"{name}_phase", psi, "rad",
                      "psi of c(t) ~ mean + |mean| delta sin(Omega_ex t + psi)", dims=dh)
    return bool(ok.all())


# --- interpolants over speed -----------------------------------------------------------
def coefficient_interpolant(speeds, K_si, C_si):
    """CasADi Function ``gfb_coefficients(speed) -> (K (2,2) N/m, C (2,2) N s/m)``:
    B-spline (cubic, >= 4 speeds) or linear interpolants of the 8 coefficients, with the
    speed clamped to the table's range (coefficients held constant outside)."""
    speeds = np.asarray(speeds, float)
    K_si, C_si = np.asarray(K_si, float), np.asarray(C_si, float)
    w = ca.MX.sym("speed")
    if speeds.size == 1:
        return ca.Function("gfb_coefficients", [w], [ca.DM(K_si[0]), ca.DM(C_si[0])],
                           ["speed"], ["K", "C"])
    method = "bspline" if speeds.size >= 4 else "linear"
    data = np.concatenate([K_si.reshape(-1, 4), C_si.reshape(-1, 4)], axis=1)   # (n, 8)
    # casadi.interpolant takes the values with the output index fastest
    f = ca.interpolant("gfb_table", method, [speeds], data.reshape(-1).tolist())
    ws = ca.fmin(ca.fmax(w, speeds[0]), speeds[-1])
    v = f(ws)
    K = ca.reshape(v[:4], 2, 2).T
    C = ca.reshape(v[4:], 2, 2).T
    return ca.Function("gfb_coefficients", [w], [K, C], ["speed"], ["K", "C"])


def foil_coefficient_function(bearing_spec, load_newton, speeds):
    """``coefficients(speed) -> (K (2,2) N/m, C (2,2) N s/m)`` of a foil bearing under the
    load ``load_newton`` (N, upwards on the journal), tabulated at the positive ``speeds``
    (rad/s) and interpolated (B-splines) between; held constant outside their range and
    below the lowest speed at which the bearing carries the load. The callable has
    ``.function`` (the CasADi Function), ``.speeds`` and ``.table`` (coefficient_table)."""
    bearing = bearing_from_spec(bearing_spec)
    sp = np.unique(np.asarray(speeds, float))
    sp = sp[sp > 0]
    if sp.size == 0:
        raise ValueError(f"bearing {bearing_spec.name}: foil coefficients need speeds > 0")
    load_bar = max(float(load_newton), 0.0) / bearing.force_scale
    t = coefficient_table(bearing, load_bar, bearing.bearing_number(sp))
    ok = t["converged"][0]
    if not ok.any():
        raise ValueError(f"bearing {bearing_spec.name}: no static equilibrium under "
                         f"{load_newton:g} N at any speed in [{sp[0]:g}, {sp[-1]:g}] rad/s: "
                         f"{t['messages'][0, -1]}")
    fun = coefficient_interpolant(sp[ok], t["stiffness_si"][0, ok], t["damping_si"][0, ok])

    def coefficients(speed):
        K, C = fun(float(speed))
        return np.array(K), np.array(C)

    coefficients.function, coefficients.speeds, coefficients.table = fun, sp, t
    return coefficients

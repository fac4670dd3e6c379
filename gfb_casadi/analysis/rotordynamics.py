"""Runners of the linear rotor analyses ``modal``, ``campbell``, ``unbalance`` (thesis 3.1).

Each is ``run_<type>(ctx, spec, group) -> bool`` (see gfb_casadi.run); the physics is in
gfb_casadi.analysis.modal and gfb_casadi.models.rotor.reduction, this module only loops over
speeds, reports progress and writes the result layout (README "Result files"):

modal / campbell: ``speed`` (n_speed) rad/s, ``mode`` (n_mode), ``eigenvalues``
(n_speed, n_mode) complex 1/s, ``damped_frequency`` rad/s, ``log_decrement``,
``damping_ratio``, ``whirl`` (+1 forward, -1 backward, 0 planar or no mode),
``forward_fraction``; modal sorts the modes by damped frequency at each speed and adds
``mode_shape`` (n_speed, n_mode, n_node, 2) complex (x, y; max |x|,|y| = 1) over
``node_position``, ``bearing_position`` and ``disk_position`` (m), and ``reduction/`` (reduced vs full frequencies) when the rotor has a
reduction block; campbell follows each mode by its shape (columns are modes, not
ranks) and adds ``mac``, ``critical_speeds``, ``critical_mode`` and
``threshold_speed``. Missing modes are NaN.
unbalance: ``response`` (n_speed, n_output, 2) complex m, ``amplitude``, ``phase``,
``major_axis`` at ``output_node``.
"""
from __future__ import annotations

import numpy as np

from gfb_casadi.analysis import campbell, modal, own_whirl
from gfb_casadi.analysis.modal import OVERDAMPED_RATIO as OVERDAMPED
from gfb_casadi.conventions import N_DOF_NODE
from gfb_casadi.io.results import write_dataset


def bearings_of(ctx, spec, model, speeds, n_modes):
    """The rotor bearings' coefficients for the analysis's ``bearing_whirl``: tables at
    synchronous whirl, or (``modal``, with a foil bearing) also over the whirl band
    (``whirl_band``, else ``own_whirl.default_band`` for ``n_modes`` modes) at
    ``whirl_points`` geometrically spaced frequencies. Records the rule and band in
    ``ctx``'s log; returns (bearings, band (low, high) rad/s or None)."""
    bearings = ctx.bearing_coefficients(speeds)
    foil = any(b.type == "foil" for b in ctx.rotor_bearings)
    if getattr(spec, "bearing_whirl", "synchronous") != "modal" or not foil:
        return bearings, None
    band = spec.whirl_band or own_whirl.default_band(model, bearings, speeds, n_modes)
    ctx.log(f"{spec.name}: bearings at each mode's own whirl frequency, band "
            f"[{band[0]:.4g}, {band[1]:.4g}] rad/s")
    nus = np.geomspace(band[0], band[1], spec.whirl_points)
    return ctx.bearing_coefficients(speeds, nus), band


def _whirl_attrs(group, spec, band):
    group.attrs["bearing_whirl"] = getattr(spec, "bearing_whirl", "synchronous")
    if band is not None:
        group.attrs["whirl_band"] = np.asarray(band, float)
        group.attrs["whirl_band_units"] = "rad/s"


def _modes_at(ctx, spec, speeds, bearings, model, rule="synchronous"):
    """Eigen-analysis at each speed, padded to spec.modes with NaN."""
    n, m = len(speeds), spec.modes
    out = {"eigenvalues": np.full((n, m), np.nan + 0j), "whirl": np.zeros((n, m), np.int8),
           "forward": np.zeros((n, m), bool)}
    for key in ("damped_frequency", "log_decrement", "damping_ratio", "forward_fraction"):
        out[key] = np.full((n, m), np.nan)
    shapes = np.full((n, m, model.n_node, 2), np.nan + 0j)
    out["n_overdamped"] = np.zeros(n, dtype=int)
    for i, s in enumerate(speeds):
        if rule == "modal":        # each mode's own iteration: the first modes only
            r = modal.eigen(model, bearings, float(s), m + 2, rule)
        else:
            r = modal.eigen(model, bearings, float(s), model.M.shape[0])    # all of them
        keep = np.flatnonzero(r.damping_ratio < OVERDAMPED)[:m]
        out["n_overdamped"][i] = r.n_overdamped + int(np.sum(r.damping_ratio >= OVERDAMPED))
        k = len(keep)
        out["eigenvalues"][i, :k] = r.eigenvalues[keep]
        for key in ("damped_frequency", "log_decrement", "damping_ratio",
                    "forward_fraction"):
            out[key][i, :k] = getattr(r, key)[keep]
        out["forward"][i, :k] = r.forward[keep]
        whirl = r.whirl[keep]
        out["whirl"][i, :k] = np.select([whirl == "forward", whirl == "backward"], [1, -1], 0)
        shapes[i, :k, :, 0] = r.shapes[0::N_DOF_NODE][:, keep].T
        shapes[i, :k, :, 1] = r.shapes[1::N_DOF_NODE][:, keep].T
        ctx.progress(spec.name, i + 1, n, f"{s:.4g} rad/s")
    return out, shapes


def _write_modes(group, speeds, out, n_mode,
                 mode_doc="mode number, by ascending damped natural frequency"):
    write_dataset(group, "speed", speeds, "rad/s", "rotor speed", dims=["speed"])
    write_dataset(group, "mode", np.arange(1, n_mode + 1), "1", mode_doc, dims=["mode"])
    d = ["speed", "mode"]
    write_dataset(group, "eigenvalues", out["eigenvalues"], "1/s",
                  "eigenvalue sigma + i omega_d (the one of each pair with omega_d > 0)", d)
    write_dataset(group, "damped_frequency", out["damped_frequency"], "rad/s",
                  "damped natural frequency omega_d = Im(eigenvalue)", d)
    write_dataset(group, "log_decrement", out["log_decrement"], "1",
                  "logarithmic decrement -2 pi sigma / omega_d (< 0: unstable)", d)
    write_dataset(group, "damping_ratio", out["damping_ratio"], "1",
                  "damping ratio -sigma / |eigenvalue|", d)
    write_dataset(group, "whirl", out["whirl"], "1",
                  "whirl direction: +1 forward (with the spin), -1 backward, "
                  "0 planar (no whirl) or no mode", d)
    write_dataset(group, "forward_fraction", out["forward_fraction"], "1",
                  "share of forward circles in the mode's orbits (> 0.5: forward)", d)
    if "n_overdamped" in out:
        write_dataset(group, "n_overdamped", out["n_overdamped"], "1",
                      f"modes left out as overdamped (damping ratio >= {OVERDAMPED} or a "
                      "real eigenvalue)", dims=["speed"])


def _speeds_of(spec):
    if spec.type == "modal":
        return np.asarray(spec.speeds, dtype=float)
    return np.linspace(spec.speed_range[0], spec.speed_range[1], spec.n_speeds)


def _modes(ctx, spec, group):
    """The modes of the rotor on its bearings at the analysis's speeds, written:
    (model, speeds, bearings, modes dict, shapes)."""
    model = ctx.rotor()
    speeds = _speeds_of(spec)
    bearings, band = bearings_of(ctx, spec, model, speeds, spec.modes + 4)
    whirl = "synchronous" if band is None else "modal"
    out, shapes = _modes_at(ctx, spec, speeds, bearings, model, whirl)
    _write_modes(group, speeds, out, spec.modes)
    _whirl_attrs(group, spec, band)
    return model, speeds, bearings, out, shapes


def run_modal(ctx, spec, group) -> bool:
    """Eigenvalues, damped frequencies, log decrement, whirl and mode shapes at speeds."""
    model, speeds, bearings, out, shapes = _modes(ctx, spec, group)
    write_dataset(group, "node_position", model.node_positions, "m",
                  "axial position of each node from the left end", dims=["node_position"])
    write_dataset(group, "direction", np.array(["x", "y"]), "1",
                  "lateral direction: x horizontal, y vertical (up)", dims=["direction"])
    write_dataset(group, "mode_shape", shapes, "1",
                  "mode shape: complex x, y displacement of each node, max |x|,|y| = 1",
                  ["speed", "mode", "node_position", "direction"])
    bearings_on = ctx.rotor_bearings
    write_dataset(group, "bearing_position", model.node_positions[[b.node for b in
                                                                   bearings_on]], "m",
                  "axial position of each bearing", dims=["bearing"],
                  names=[b.name for b in bearings_on])
    disks = ctx.case.rotor.disks
    write_dataset(group, "disk_position",
                  np.asarray(model.node_positions)[[d.node for d in disks]], "m",
                  "axial position of each disk", dims=["disk"])
    reduced = ctx.reduced_rotor()
    if reduced is not None:
        _write_reduction_error(ctx, spec, group.create_group("reduction"), model, reduced,
                               speeds, bearings)
    return bool(np.isfinite(out["damped_frequency"][:, 0]).all())


def _frequencies(model, bearings, speed, m):
    """The first m damped natural frequencies, overdamped modes left out."""
    r = modal.eigen(model, bearings, float(speed), model.M.shape[0])
    return r.damped_frequency[r.damping_ratio < OVERDAMPED][:m]


def _write_reduction_error(ctx, spec, sub, model, reduced, speeds, bearings):
    n, m = len(speeds), spec.modes
    full, red = np.full((n, m), np.nan), np.full((n, m), np.nan)
    for i, s in enumerate(speeds):
        wf, wr = _frequencies(model, bearings, s, m), _frequencies(reduced, bearings, s, m)
        full[i, :len(wf)], red[i, :len(wr)] = wf, wr
    method = ctx.case.rotor.reduction.method
    sub.attrs["method"] = method
    sub.attrs["master_nodes"] = np.asarray(ctx.master_nodes(), dtype=int)
    sub.attrs["n_modes"] = int(reduced.n_modes)
    sub.attrs["size"] = int(reduced.M.shape[0])
    write_dataset(sub, "speed", speeds, "rad/s", "rotor speed", dims=["speed"])
    write_dataset(sub, "mode", np.arange(1, m + 1), "1", "mode number", dims=["mode"])
    d = ["speed", "mode"]
    write_dataset(sub, "full_damped_frequency", full, "rad/s",
                  "damped natural frequency of the full model", d)
    write_dataset(sub, "reduced_damped_frequency", red, "rad/s",
                  f"damped natural frequency of the {method} reduced model", d)
    err = (red - full) / full
    write_dataset(sub, "relative_error", err, "1", "(reduced - full) / full", d)
    worst = np.nanmax(np.abs(err)) if np.isfinite(err).any() else np.nan
    ctx.log(f"{spec.name}: {method} reduction to {reduced.M.shape[0]} DOFs, largest "
            f"frequency error {100 * worst:.3g} %")


def run_campbell(ctx, spec, group) -> bool:
    """Damped natural frequencies vs speed, each column one mode followed by its shape
    (:mod:`.campbell`), critical speeds and the threshold speed."""
    model = ctx.rotor()
    speeds = _speeds_of(spec)
    bearings, band = bearings_of(ctx, spec, model, speeds, 2 * spec.modes + 4)
    c = campbell.campbell(model, bearings, speeds, spec.modes,
                          progress=lambda k, n: ctx.progress(spec.name, k, n,
                                                             f"{speeds[k - 1]:.4g} rad/s"),
                          whirl="synchronous" if band is None else "modal")
    _whirl_attrs(group, spec, band)
    out = {"eigenvalues": c.eigenvalues, "damped_frequency": c.damped_frequency,
           "log_decrement": c.log_decrement, "damping_ratio": c.damping_ratio,
           "whirl": c.whirl, "forward_fraction": c.forward_fraction}
    _write_modes(group, speeds, out, spec.modes,
                 "mode number: rank by damped frequency at the first speed, each column "
                 "followed by its shape (MAC) over speed")
    write_dataset(group, "mac", c.mac, "1", "modal assurance criterion of each mode's "
                  "match from the previous speed (worst over the refined sub-steps; 1 at "
                  "the first speed, NaN once the mode is lost)", ["speed", "mode"])
    write_dataset(group, "critical_speeds", c.critical_speeds, "rad/s",
                  "speeds where the damped frequency of a forward or planar mode equals "
                  "the speed (root of omega_d - Omega on the followed mode)",
                  dims=["critical_speed"])
    write_dataset(group, "critical_mode", c.critical_modes + 1, "1",
                  "the mode (column, from 1) of each critical speed", dims=["critical_speed"])
    write_dataset(group, "threshold_speed", c.threshold_speed, "rad/s",
                  "lowest speed where a mode's log decrement turns negative, by root "
                  "finding on the followed mode (NaN: stable over the range)")
    group.attrs["unstable_from_start"] = bool(c.unstable_from_start)
    thr = c.threshold_speed
    ctx.log(f"{spec.name}: critical speeds {np.round(c.critical_speeds, 1).tolist()} rad/s, "
            f"threshold {'none in range' if np.isnan(thr) else f'{thr:.4g} rad/s'}")
    return bool(np.isfinite(c.damped_frequency[:, 0]).all())


def run_unbalance(ctx, spec, group) -> bool:
    """Synchronous response amplitude and phase at the output nodes vs speed."""
    model = ctx.rotor()
    speeds = _speeds_of(spec)
    bearings = ctx.bearing_coefficients(speeds)
    unb = ctx.unbalances(spec)
    chunks = np.array_split(np.arange(len(speeds)), min(10, len(speeds)))
    q = np.zeros((len(speeds), model.ndof), dtype=complex)
    for k, idx in enumerate(chunks):
        q[idx] = modal.unbalance_response(model, bearings, speeds[idx], unb)
        ctx.progress(spec.name, int(idx[-1]) + 1, len(speeds), f"{speeds[idx[-1]]:.4g} rad/s")
    nodes = np.asarray(spec.output_nodes, dtype=int)
    resp = np.stack([q[:, N_DOF_NODE * nodes], q[:, N_DOF_NODE * nodes + 1]], axis=-1)
    fwd = np.abs(resp[..., 0] + 1j * resp[..., 1]) / 2
    bwd = np.abs(resp[..., 0] - 1j * resp[..., 1]) / 2
    d = ["speed", "output_node", "direction"]
    write_dataset(group, "speed", speeds, "rad/s", "rotor speed", dims=["speed"])
    write_dataset(group, "output_node", nodes, "1", "node number of each output",
                  dims=["output_node"], position=model.node_positions[nodes])
    write_dataset(group, "direction", np.array(["x", "y"]), "1",
                  "lateral direction: x horizontal, y vertical (up)", dims=["direction"])
    write_dataset(group, "response", resp, "m", "complex amplitude Q of the steady "
                  "response x(t) = Re(Q exp(i Omega t))", d)
    write_dataset(group, "amplitude", np.abs(resp), "m", "response amplitude |Q|", d)
    write_dataset(group, "phase", np.angle(resp), "rad",
                  "response phase angle(Q), lead against cos(Omega t)", d)
    write_dataset(group, "major_axis", fwd + bwd, "m",
                  "semi-major axis of the orbit ellipse", ["speed", "output_node"])
    write_dataset(group, "unbalance_node", np.array([u[0] for u in unb], dtype=int), "1",
                  "node of each unbalance", dims=["unbalance_node"])
    write_dataset(group, "unbalance_mass_eccentricity", np.array([u[1] for u in unb]),
                  "kg m", "mass times eccentricity of each unbalance", dims=["unbalance_node"])
    write_dataset(group, "unbalance_phase", np.array([u[2] for u in unb]), "rad",
                  "angular position of each unbalance", dims=["unbalance_node"])
    if spec.iso_grade is not None:
        group.attrs["iso_grade"] = spec.iso_grade
        group.attrs["service_speed"] = spec.service_speed
    peak = int(np.argmax(np.max(fwd + bwd, axis=1)))
    ctx.log(f"{spec.name}: peak orbit {1e6 * np.max(fwd + bwd):.4g} um at "
            f"{speeds[peak]:.4g} rad/s")
    return bool(np.isfinite(resp).all())

"""Post-processing of stability maps: the anti-resonance peak, and the comparison with
the critical speeds (thesis formula 3.3.1, ``Omega_f ~ Omega_cr2 - Omega_cr1``) and with
the damped natural frequencies at the unexcited threshold speed.
"""
from __future__ import annotations

import numpy as np

from gfb_casadi.analysis import campbell, modal
from gfb_casadi.models.rotor import BearingCoefficients

from . import model as pm


def _crossing(x, y, level, k, step):
    """x where y crosses ``level`` walking from index k by ``step`` (+-1); nan if never."""
    i = k
    while 0 <= i + step < len(x):
        j = i + step
        if not np.isfinite(y[j]) or y[j] <= level:
            if not np.isfinite(y[j]):
                return float("nan")
            return float(x[i] + (x[j] - x[i]) * (y[i] - level) / (y[i] - y[j]))
        i = j
    return float("nan")


def anti_resonance(wex, threshold, base) -> dict:
    """Peak of the threshold gain ``threshold(Omega_ex) - base`` over the samples.

    wex (n,) rad/s ascending, threshold (n,) rad/s (nan: failed or stable over the whole
    range, left out), base: unexcited threshold (rad/s). Returns {frequency (parabolic
    refinement through the best sample and its neighbours), gain, width (full width at
    half the peak gain, linear interpolation; nan if the peak is not bracketed),
    band_low, band_high (where the gain around the peak falls to zero)}.
    """
    wex, gain = np.asarray(wex, float), np.asarray(threshold, float) - base
    nan = {"frequency": np.nan, "gain": np.nan, "width": np.nan, "band_low": np.nan,
           "band_high": np.nan}
    if not np.any(np.isfinite(gain)):
        return nan
    k = int(np.nanargmax(gain))
    f, g = wex[k], gain[k]
    if 0 < k < len(wex) - 1 and np.all(np.isfinite(gain[k - 1:k + 2])):
        c = np.polyfit(wex[k - 1:k + 2], gain[k - 1:k + 2], 2)
        if c[0] < 0:
            f = float(-c[1] / (2 * c[0]))
            g = float(np.polyval(c, f))
    lo, hi = _crossing(wex, gain, g / 2, k, -1), _crossing(wex, gain, g / 2, k, +1)
    return {"frequency": float(f), "gain": float(g), "width": hi - lo,
            "band_low": _crossing(wex, gain, 0.0, k, -1),
            "band_high": _crossing(wex, gain, 0.0, k, +1)}


def _bearings(tables):
    return [BearingCoefficients(b["node"], b["table"].at) for b in tables]


def modes_at(data, speed, n_modes=8):
    """(damped frequencies rad/s, log decrements) of the unexcited model at ``speed``
    (rad/s): the rotor on the tabulated coefficients (linear model), or the eigenvalues
    of the nonlinear model linearised at its static equilibrium (rotor modes only,
    ``equilibrium.linearise``)."""
    if data.get("kind") != "nonlinear":
        r = modal.eigen(pm.rotor_of(data), _bearings(data["bearings"]), float(speed), n_modes)
        return np.asarray(r.damped_frequency), np.asarray(r.log_decrement)
    from gfb_casadi.analysis.equilibrium import linearise, solve_equilibrium
    system = pm.build_model(data).system
    eq = solve_equilibrium(system, float(speed))
    if not eq.success:
        return np.full(n_modes, np.nan), np.full(n_modes, np.nan)
    lin = linearise(system, eq, n_modes=n_modes)
    return np.asarray(lin.damped_frequency), np.asarray(lin.log_decrement)


def mean_ring_threshold(data, delta, speed_range, n_speeds=17) -> float:
    """Threshold speed (rad/s) of the nonlinear model with every ring held still at its
    mean deformation (the ``(1 + sin)`` of (2.3.4) at 1, no rate: a static lobing of
    the foil base, a preload): the first speed of ``speed_range`` where a rotor mode
    of the static equilibrium has a positive real part (``n_speeds`` equilibria, then
    Brent; ``equilibrium.threshold_speed``); the range's start when unstable there. It
    separates the parametric effect of the ring from its mean one. nan if stable over
    the range or no equilibrium."""
    from gfb_casadi.analysis.equilibrium import linearise, solve_equilibrium, threshold_speed
    system = pm.build_model(data).system

    def growth(speed):                 # largest real part of the rotor modes, 1/s
        eq = solve_equilibrium(system, float(speed),
                               params=system.params(speed, 0.0, 0.0, 1.0, 0.0, float(delta)))
        lam = linearise(system, eq).mode_eigenvalues if eq.success else []
        return float(np.max(lam.real)) if len(lam) else float("nan")
    speeds = np.linspace(*(float(v) for v in speed_range), n_speeds)
    values = [growth(s) for s in speeds]
    if np.isfinite(values[0]) and values[0] >= 0:
        return float(speeds[0])
    return threshold_speed(speeds, values, refine=growth)


def _campbell_tables(ctx, speeds):
    """``model.bearing_tables`` at the synchronous whirl over ``speeds`` (rad/s), kept on
    the run's context: a linear and a nonlinear map of one case compare with the same
    Campbell speeds, and the foil tables (static film solutions at every speed) took
    4-8 s each time."""
    store = getattr(ctx, "__dict__", None)
    cache = store.setdefault("_campbell_bearing_tables", {}) if store is not None else {}
    key = np.asarray(speeds, float).tobytes()
    if key not in cache:
        cache[key] = pm.bearing_tables(ctx, speeds, log=ctx.log)
    return cache[key]


def campbell_comparison(ctx, spec, data, base, earlier=None) -> dict:
    """{dataset name: (value, units, description)}: critical speeds of the unexcited
    rotor on the linear-approach coefficients of the case's bearings (for the nonlinear
    model too: the thesis's Omega_cr of 3.3.1 come from a Campbell diagram) over
    ``campbell_speed_range``, Omega_cr2 - Omega_cr1, and the damped natural frequencies
    at the map's own unexcited threshold speed (``modes_at``); plus the named
    ``campbell`` group's critical speeds when the file has them."""
    speeds = np.linspace(*spec.campbell_speed_range, spec.campbell_points)
    low = _campbell_tables(ctx, speeds)
    cb = campbell.campbell(pm.rotor_of(data), _bearings(low), speeds, spec.modes)
    crit = np.asarray(cb.critical_speeds, float)
    diff = float(crit[1] - crit[0]) if len(crit) >= 2 else float("nan")
    out = {"critical_speeds": (crit, "rad/s", "critical speeds of the unexcited rotor on "
                               "the linear-approach bearing coefficients (forward whirl "
                               "crossing Omega)"),
           "critical_speed_difference": (diff, "rad/s", "Omega_cr2 - Omega_cr1 "
                                         "(thesis 3.3.1)")}
    if np.isfinite(base):
        freq, logdec = modes_at(data, base)
        kind = "nonlinear model linearised at its equilibrium" \
            if data.get("kind") == "nonlinear" else "linear model"
        out["damped_frequency_at_threshold"] = (
            freq, "rad/s", f"damped natural frequencies at the unexcited threshold speed "
            f"({kind})")
        out["log_decrement_at_threshold"] = (logdec, "1", "their log decrements")
    name = spec.campbell
    g = earlier(name) if name and earlier is not None else None
    if g is not None and "critical_speeds" in g:
        c2 = np.asarray(g["critical_speeds"][()], float)
        out["campbell_critical_speeds"] = (c2, "rad/s",
                                           f"critical_speeds of analysis '{name}'")
    return out

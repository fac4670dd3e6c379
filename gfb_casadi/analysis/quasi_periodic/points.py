"""The rotor-level record of one torus point (SI), its file in the run's job store, and
the branch datasets written from the records (docs/results.md, `quasi_periodic`).

A point record is an HDF5 file of its own (``io.store.JobStore``, written atomically) at
index ``k STRIDE + j`` (branch k, point j); the branch's end is the record at
``k STRIDE + STRIDE - 1``. A killed run keeps every finished point, and a resumed run
restarts each branch from its last record.
"""
from __future__ import annotations

import numpy as np

from gfb_casadi.io.results import write_dataset

STRIDE = 100_000           # > MAX_TORUS_STEPS + the located special points
END = STRIDE - 1

# name, units, description, axes after "point"
FIELDS = [
    ("parameter", "rad/s", "rotor speed Omega", ()),
    ("leading_exponent", "1/s", "largest Lyapunov exponent of the torus (> 0: unstable)",
     ()),
    ("stable", "1", "leading exponent < 0", ()),
    ("output_max", "m", "maximum over the torus of each output", ("output",)),
    ("output_min", "m", "minimum over the torus of each output", ("output",)),
    ("output_mean", "m", "mean over the torus of each output (static deflection)",
     ("output",)),
    ("synchronous_amplitude", "m", "amplitude 2 |c(1, 0)| of each output's harmonic at "
     "the rotor speed (the unbalance response's |Q| at delta = 0)", ("output",)),
    ("section", "m", "stroboscopic section: each output at theta2 = 0 on the section's "
     "theta1 points", ("section_point", "output")),
    ("output_coefficients", "m", "Fourier coefficients c[k1 + h1, k2 + h2] of each "
     "output: sum c exp(i (k1 theta1 + k2 theta2))", ("k1", "k2", "output")),
    ("newton_iterations", "1", "Newton iterations of the corrector", ()),
    ("residual_norm", "1", "max-norm of the last harmonic-balance residual (model units)",
     ()),
]
ENERGY_FIELDS = [
    ("mode_frequencies", "rad/s", "damped frequencies (omega_a, omega_b) of the two "
     "interacting modes of the unexcited rotor", ("mode",)),
    ("mode_decay_rates", "1/s", "their decay rates -Re(lambda)", ("mode",)),
    ("modal_energy_mean", "J", "mean over the torus of each mode's energy", ("mode",)),
    ("modal_energy_max", "J", "maximum over the torus of each mode's energy", ("mode",)),
    ("energy_transfer", "W", "mean power of the modulated bearing coupling from mode a to "
     "mode b, and from b to a", ("direction",)),
]


def point_record(torus, model, outputs_matrix, section_points, energy=None) -> dict:
    """The SI fields of a converged torus (a TorusSolution of ``model``'s problem).

    outputs_matrix: (n_out, n_state) state -> outputs (m). Returns {field: value}
    with the FIELDS (and ENERGY_FIELDS when ``energy`` is given) plus ``coefficients``
    (2 h1 + 1, 2 h2 + 1, n_state) complex model units (to restart from)."""
    B = outputs_matrix
    c = torus.coefficients
    h1, h2 = torus.harmonics
    co = c @ B.T
    th = 2 * np.pi * np.arange(64) / 64
    u = torus.evaluate(th[:, None], th[None, :]).reshape(-1, c.shape[-1]) @ B.T
    ts = 2 * np.pi * np.arange(section_points) / section_points
    st = torus.stability
    rec = {"parameter": torus.params["speed"],
           "leading_exponent": st.leading_exponent / model.time_scale,
           "stable": bool(st.stable), "output_max": u.max(axis=0),
           "output_min": u.min(axis=0), "output_mean": co[h1, h2].real,
           "synchronous_amplitude": 2 * np.abs(co[h1 + 1, h2]),
           "section": torus.evaluate(ts, 0.0) @ B.T, "output_coefficients": co,
           "newton_iterations": torus.newton_iterations,
           "residual_norm": torus.residual_norm, "coefficients": c}
    if energy is not None:
        rec.update({"mode_frequencies": energy["mode_frequencies"],
                    "mode_decay_rates": energy["mode_decay_rates"],
                    "modal_energy_mean": energy["energy_mean"],
                    "modal_energy_max": energy["energy_max"],
                    "energy_transfer": energy["power_transfer"]})
    return rec


def finite(rec) -> bool:
    """Every numeric field finite."""
    return all(np.all(np.isfinite(np.asarray(v))) for k, v in rec.items()
               if np.asarray(v).dtype.kind in "fc")


def save_point(f, k, j, delta, rec) -> None:
    """Write a point record into an open HDF5 file."""
    f.attrs.update({"branch": k, "point": j, "delta": delta})
    for name, value in rec.items():
        f.create_dataset(name, data=np.asarray(value))


def load_point(f) -> dict:
    return {name: f[name][()] for name in f}


def save_end(f, k, delta, reason, special) -> None:
    """The branch's end: stop reason and its special points [(kind, parameter)]."""
    f.attrs.update({"branch": k, "delta": delta, "stop_reason": reason,
                    "special_kinds": [s[0] for s in special] or [""],
                    "special_speeds": [s[1] for s in special] or [np.nan]})


def write_branch(g, recs, names, attrs) -> None:
    """``branches/<k>`` (group g) from its point records (a list of dicts)."""
    fields = FIELDS + (ENERGY_FIELDS if "energy_transfer" in recs[0] else [])
    for name, units, desc, axes in fields:
        data = np.array([r[name] for r in recs])
        write_dataset(g, name, data, units, desc, ["parameter", *axes])
    write_dataset(g, "output_names", np.array(names), "1", "named outputs", ["output"])
    n = len(recs[0]["section"])
    write_dataset(g, "section_theta1", 2 * np.pi * np.arange(n) / n, "rad",
                  "unbalance phase theta1 of the section points (theta2 = 0)",
                  ["section_theta1"])
    g.attrs.update(attrs)


def threshold(recs) -> tuple[float, str]:
    """(speed rad/s, kind) of the first stability change along the branch's points: the
    first stable -> unstable ("stability-loss") or, starting unstable, the first unstable
    -> stable ("stability-gain"); (nan, "none") when there is none."""
    stable = [bool(r["stable"]) for r in recs]
    for j in range(1, len(stable)):
        if stable[j] != stable[j - 1]:
            a, b = recs[j - 1], recs[j]
            la, lb = float(a["leading_exponent"]), float(b["leading_exponent"])
            pa, pb = float(a["parameter"]), float(b["parameter"])
            s = pa if lb == la else pa + (pb - pa) * (-la) / (lb - la)
            return s, "stability-loss" if stable[j - 1] else "stability-gain"
    return np.nan, "none"

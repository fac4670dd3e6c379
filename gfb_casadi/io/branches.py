"""Writing periodic-analysis results: branches computed in workers, threshold tables.

Workers return in-memory engine Branches; only the parent writes, through the engine's
``BranchWriter`` so that the layout is the one ``read_branch`` reads (docs/results.md),
plus ``output_max``/``output_min`` (n_point, n_output, m) of the named outputs.
"""
from __future__ import annotations

import h5py
import numpy as np

from gfb_casadi.continuation.branch import BranchWriter
from gfb_casadi.io.results import write_dataset


def write_branch(group: h5py.Group, result: dict) -> h5py.Group:
    """Append the branch of a ``branch_job`` result under ``group/branches/<k>``."""
    b = result["branch"]
    n_point, n_time, n_state = b.state.shape
    settings = {k: v for k, v in b.settings.items()
                if isinstance(v, (int, float, str, bool, np.integer, np.floating))}
    w = BranchWriter(group, settings, n_time, n_state, b.tangent.shape[1],
                     b.state_names, b.param_names, param_units=b.param_units, scales=False)
    w.extend({"parameter": b.parameter, "period": b.period, "multipliers": b.multipliers,
              "stable": b.stable, "newton_iterations": b.newton_iterations,
              "residual_norm": b.residual_norm, "step_size": b.step_size,
              "arclength": b.arclength, "params": b.params,
              "amplitude_max": b.amplitude_max, "amplitude_min": b.amplitude_min,
              "tangent": b.tangent, "orbits/state": b.state, "orbits/tau": b.tau,
              "trivial_multiplier_error": b.trivial_multiplier_error}, n_point)
    for sp in b.special_points:
        w.add_special(sp)
    w.finish(b.stop_reason)
    g = w.group
    g.attrs.update({"excitation_frequency": result["excitation_frequency"],
                    "delta": result["delta"], "threshold_speed": result["threshold"],
                    "threshold_kind": result["threshold_kind"],
                    "time_scale": result["time_scale"]})
    write_dataset(g, "state_scale", result["state_scale"], "SI",
                  "SI value of one unit of each state (m, m/s, 1)", dims=["state"])
    names = result["outputs"]
    if names:
        write_dataset(g, "output_names", np.array(names), "1", "named outputs",
                      dims=["output"])
        for key in ("output_max", "output_min"):
            write_dataset(g, key, result[key], "m",
                          f"{key[7:]}imum over the period of each named output",
                          dims=["point", "output"])
    return g


def write_failure(group: h5py.Group, label: str, message: str, wex, delta) -> None:
    """Record a failed branch (no points) in ``group/failed`` as attributes."""
    g = group.require_group("failed")
    g.attrs[label] = f"excitation_frequency {wex:g} rad/s, delta {delta:g}: {message}"

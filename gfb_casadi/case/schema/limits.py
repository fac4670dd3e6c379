"""Upper bounds of every size in a case file, and what going past them would cost.

Each bound is far above what the thesis's cases use and well below what exhausts a
2-core, 24 GB machine or runs for days; an error says what the value asked for would
have cost (``cost_error``), so that a typo (``elements: 1e6``) is caught at ``gfb
validate`` and not after minutes of allocation. Lists are bounded by the keys'
``max_items`` (``checks.MAX_ITEMS`` unless a key says fewer).
"""
from __future__ import annotations

from gfb_casadi.case.checks import CaseError

MAX_CASE_BYTES = 1 << 20      # a case file (it is also copied into every result file)
MAX_ELEMENTS = 500            # beam elements of one shaft section
MAX_NODES = 1000              # rotor nodes in all
MAX_CELLS = 20_000            # film cells n_theta x n_z of one foil bearing
MAX_THETA, MAX_Z = 1000, 500  # each direction of the film mesh
MAX_MODES = 200               # modes per speed, fixed-interface modes
MAX_SPEEDS = 10_000           # speeds of a sweep (n_speeds, campbell_points, tables)
MAX_PHASES = 1000             # phases of a ring period
MAX_BRANCHES = 5000           # (delta, Omega_ex) branches of a periodic analysis
MAX_STEPS = 100_000           # continuation steps of a branch or a boundary
MAX_NTST = 1000               # collocation intervals
MAX_TIME_POINTS = 10_000_000  # output points of a time integration
MAX_REVOLUTIONS = 1_000_000


def cost_error(path: str, asked: str, cost: str, limit: str) -> CaseError:
    """``<path>: <asked>: <cost>; at most <limit>``."""
    return CaseError(path, f"{asked}: {cost}; at most {limit}")


def check_nodes(path, n_node):
    if n_node > MAX_NODES:
        ndof = 4 * n_node
        raise cost_error(path, f"{n_node} rotor nodes", f"{ndof} DOFs, dense mass, "
                         f"stiffness and gyroscopic matrices of {8e-9 * ndof ** 2:.3g} GB "
                         f"each and eigen-analyses of about {(2 * ndof) ** 3:.3g} "
                         "operations per speed", f"{MAX_NODES} nodes")


def check_cells(path, n_theta, n_z):
    cells = n_theta * n_z
    if cells > MAX_CELLS:
        raise cost_error(path, f"n_theta x n_z = {cells:.3g} cells", "a sparse Newton "
                         f"system of about {cells:.3g} pressures per static solve (the "
                         "coefficient tables solve one per speed) and a 2-D transient "
                         f"model (bearing_model: full) of about {cells / 2:.3g} film "
                         "states", f"{MAX_CELLS} cells")


def check_branches(path, n_delta, n_ex, max_steps):
    n = n_delta * n_ex
    if n > MAX_BRANCHES:
        raise cost_error(path, f"{n_delta} deltas x {n_ex} excitation frequencies = {n} "
                         "branches", f"{n} continuations of up to {max_steps} periodic "
                         "orbits each", f"{MAX_BRANCHES} branches")


def check_time_points(path, revolutions, samples):
    points = revolutions * samples
    if points > MAX_TIME_POINTS:
        raise cost_error(path, f"{revolutions:.4g} revolutions x {samples} samples = "
                         f"{points:.3g} output points", "a stored state of "
                         f"{points:.3g} x n_state values (GBs for a rotor on foil bearings)",
                         f"{MAX_TIME_POINTS:.0e} points")

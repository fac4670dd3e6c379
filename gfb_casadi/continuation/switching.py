"""Branch switching at a period doubling: the doubled-period orbit's starting guess.

At a multiplier -1 with Floquet eigenfunction phi (phi(t + T) = -phi(t)), the doubled
branch leaves the orbit y traversed twice along (phi, -phi). The returned
``PeriodicGuess`` makes ``solve_periodic`` take one pseudo-arclength step from the orbit
traversed twice (period 2T) along that direction, with the free parameter free.
"""
from __future__ import annotations

import numpy as np

from . import floquet
from .bvp import PeriodicBVP, PeriodicGuess
from .newton import SparseLU


def floquet_eigenfunction(problem, orbit, target: complex):
    """(mu, tau (N m,), phi (N m, n) complex) for the multiplier nearest ``target``."""
    bvp = PeriodicBVP(problem, problem.param_vector(orbit.params), orbit.ntst, orbit.ncol,
                      orbit.scheme, orbit.mesh)
    F = bvp.factor(orbit.z[:bvp.nY + bvp.n_extra])
    if not isinstance(F.fac, SparseLU):
        full = floquet.transfer_matrices(bvp.coll.dense_blocks(F.lin), problem.n, full=True)
    else:
        full = floquet.transfer_matrices_sparse(bvp.coll, F.lin, full=True)
    gammas = full[:, -problem.n:, :]
    mu, phi = floquet.eigenvector_at(full, gammas, target)
    return mu, bvp.coll.tau_basis, phi


def period_doubling_guess(problem, orbit, free, amplitude: float):
    """(problem for period 2T, PeriodicGuess) to switch onto the doubled branch.

    orbit: a PeriodicOrbit at (or near) the period doubling; free: the continuation
    parameter; amplitude: maximum of the eigenfunction's part of the first orbit.
    For forced problems the returned problem looks for orbits of twice the forcing
    period (``OdeProblem.with_period_multiple(2)``).
    """
    mu, tau, phi = floquet_eigenfunction(problem, orbit, -1.0)
    k = np.unravel_index(np.argmax(np.abs(phi)), phi.shape)
    phi = (phi * np.exp(-1j * np.angle(phi[k]))).real          # real for a real mu
    phi /= np.max(np.abs(phi))
    Y = orbit.state[:-1]
    tau2 = np.concatenate([tau / 2, 0.5 + tau / 2])
    state2 = np.vstack([Y, Y])
    direction = np.vstack([phi, -phi])
    prob2 = problem.with_period_multiple(2) if problem.forced else problem
    period = None if problem.forced else 2 * orbit.period
    return prob2, PeriodicGuess(state2, tau2, period, dict(orbit.params), free=free,
                                direction=direction, ds=amplitude)


def orbit_from_branch(problem, branch, index: int):
    """The PeriodicOrbit at point ``index`` of a Branch (in memory or read from a file)."""
    from .branch import PeriodicOrbit
    st = branch.settings
    m, N = int(st["ncol"]), int(st["ntst"])
    tau, state = branch.tau[index], branch.state[index]
    params = dict(zip(branch.param_names, branch.params[index]))
    bvp = PeriodicBVP(problem, branch.params[index], N, m, str(st["scheme"]), tau[::m])
    z = bvp.pack(state[:-1], branch.period[index] if not problem.forced else None)
    return PeriodicOrbit(True, 0, "from branch", float(branch.period[index]), tau, state,
                         branch.multipliers[index], params, bool(branch.stable[index]),
                         int(branch.newton_iterations[index]),
                         float(branch.residual_norm[index]), ntst=N, ncol=m,
                         scheme=str(st["scheme"]), mesh=tau[::m].copy(), z=z)

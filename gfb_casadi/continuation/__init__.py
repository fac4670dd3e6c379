"""Model-agnostic periodic-orbit engine (thesis 3.3; docs/numerics.md, docs/python_api.md).

Takes any CasADi ODE (``OdeProblem``), finds periodic orbits by orthogonal collocation
(Gauss-Legendre or Radau IIA) and Newton, computes Floquet multipliers, continues
branches by pseudo-arclength with bifurcation detection, and stores branches in HDF5.
It imports nothing from the rotor models, the case files or the CLI.

    solve_periodic(problem, guess, params, period=None, ntst=40, ncol=4, scheme="gauss")
    continue_periodic(problem, orbit, free, ds, max_steps, bounds, path=file or Group,
                      **ContinuationSettings fields)
    resume_periodic(problem, path)                  # continue a stored branch
    continue_to(problem, orbit, param, target)      # an orbit carried to param = target
    continue_to_arclength(problem, orbit, param, target, ds)   # ... around folds in param
    continue_equilibrium(problem, y0, params, free, ds, max_steps, bounds)
    eq.hopf_orbit_guess(k, amplitude)               # switch at a Hopf point
    period_doubling_guess(problem, orbit, free, amplitude)   # switch at a PD point
    read_branch(path or Group), orbit_from_branch(problem, branch, index)
    autonomise(forced_problem)                      # thesis oscillator (2.5.2)
    solve_torus(problem, params, frequencies=(w1, w2), harmonics=(h1, h2))  # 2-tori
    continue_torus(problem, torus, free, ds, max_steps, bounds, path)
"""
from .arclength import continue_periodic, resume_periodic
from .branch import Branch, PeriodicOrbit, SpecialPoint, read_branch
from .bvp import PeriodicGuess, solve_periodic
from .equilibrium import EquilibriumBranch, continue_equilibrium
from .homotopy import continue_to, continue_to_arclength
from .problem import OdeProblem, autonomise
from .settings import ContinuationSettings
from .switching import orbit_from_branch, period_doubling_guess
from .torus import TorusSolution, TorusStability, phase_locked_problem, solve_torus
from .torus_branch import TorusBranch, continue_torus, read_torus_branch

__all__ = ["OdeProblem", "autonomise", "PeriodicGuess", "solve_periodic",
           "continue_periodic", "resume_periodic", "ContinuationSettings", "continue_to",
           "continue_to_arclength",
           "continue_equilibrium",
           "EquilibriumBranch", "Branch", "PeriodicOrbit", "SpecialPoint", "read_branch",
           "orbit_from_branch", "period_doubling_guess",
           "solve_torus", "TorusSolution", "TorusStability", "phase_locked_problem",
           "continue_torus", "TorusBranch", "read_torus_branch"]

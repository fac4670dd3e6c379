"""gfb_casadi: nonlinear dynamics of flexible rotors on gas foil bearings.

Conventions (all public interfaces):
- SI units everywhere (m, kg, s, N, Pa, rad, rad/s). Dimensionless variables live
  only inside the models; their scale factors are stored in result files.
- Rotor DOFs per node are ``[x, y, phi_x, phi_y]``; the global index of DOF ``k`` of
  node ``i`` (0-based, from the left end) is ``4*i + k``. x is horizontal, y vertical (up).
- State vectors are ordered (displacements, velocities).
- Arrays on branches are ordered (point, time, state); modal results (speed, mode).

Public API: ``load_case``, ``parse_case``, ``CaseError`` (gfb_casadi.case), ``run_case``
(gfb_casadi.run), ``read_results`` (gfb_casadi.reading). They are
imported on first use, so ``import gfb_casadi.continuation`` stays light.
"""

__version__ = "0.1.0"

_API = {"load_case": "case", "parse_case": "case", "CaseError": "case",
        "run_case": "run", "read_results": "reading"}

__all__ = sorted(_API) + ["__version__"]


def __getattr__(name):
    if name in _API:
        import importlib
        return getattr(importlib.import_module(f"gfb_casadi.{_API[name]}"), name)
    raise AttributeError(f"module 'gfb_casadi' has no attribute {name!r}")

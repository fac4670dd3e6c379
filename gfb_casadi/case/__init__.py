"""Case files: YAML -> frozen, validated dataclasses.

``load_case(path)`` and ``parse_case(text, source)`` return a :class:`Case`; bad input
raises :class:`CaseError` whose ``str`` is one line naming the YAML path and line. The
keys of every block, with their types, defaults, units and bounds, are the schema
(:mod:`gfb_casadi.case.schema`); :mod:`gfb_casadi.case.build` turns the blocks into models.
"""
from .checks import CaseError
from .load import load_case, parse_case
from .schema.analyses import (ANALYSIS_SPECS, ANALYSIS_TYPES, ROTOR_ANALYSES,  # noqa: F401
                              CampbellSpec, CoefficientsExcitedSpec, CoefficientsSpec,
                              ContinuationSpec, Displacement, EquilibriumSpec, ModalSpec,
                              ModulationSource, StabilityMapSpec, TransientSpec,
                              UnbalanceMass, UnbalanceSpec)
from .schema.bearings import (FoilBearingSpec, FoilGeometry, FoilMesh,  # noqa: F401
                              FoilModelOptions, FoilSupport, Gas, LinearBearingSpec,
                              RingSpec)
from .schema.case import Case
from .schema.rotor import (DiskSpec, Material, Rayleigh, ReductionSpec,  # noqa: F401
                           RotorSpec, ShaftSectionSpec)

__all__ = ["Case", "CaseError", "load_case", "parse_case", "ANALYSIS_TYPES"]

"""Case files: YAML -> frozen, validated dataclasses.

``load_case(path)`` and ``parse_case(text, source)`` return a :class:`Case`; bad input
raises :class:`CaseError` whose ``str`` is one line naming the YAML path and line.
"""
from .checks import CaseError
from .load import ANALYSIS_TYPES, ROTOR_ANALYSES, load_case, parse_case
from .specs import *  # noqa: F401,F403  (the Case objects)

__all__ = ["CaseError", "load_case", "parse_case", "ANALYSIS_TYPES", "ROTOR_ANALYSES"]

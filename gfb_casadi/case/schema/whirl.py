"""The keys of the whirl rule of the foil bearings' coefficients (`bearing_whirl`), shared
by `modal`, `campbell` and the linear periodic analyses."""
from __future__ import annotations

from dataclasses import dataclass

from gfb_casadi.case.checks import CaseError, join
from gfb_casadi.models.bearings.foil.options import WHIRL_RULES

from . import key
from .limits import MAX_SPEEDS


@dataclass(frozen=True)
class WhirlKeys:
    bearing_whirl: str = key("choice", "synchronous", doc="whirl frequency of the foil "
                             "bearings' coefficients: `synchronous` (at the speed, the "
                             "thesis's) or `modal` (each mode's K, C at its own damped "
                             "frequency; linear bearings: the same either way)",
                             choices=WHIRL_RULES)
    whirl_band: tuple | None = key("range", None, "rad/s", "`bearing_whirl: modal`: "
                                   "`[low, high]` (low > 0) of the whirl frequencies "
                                   "tabulated; a mode outside it is an error",
                                   default_doc="0.1x the lowest to 3x the highest "
                                   "synchronous damped frequency at the ends", gt=0)
    whirl_points: int = key("int", 40, "-", "`bearing_whirl: modal`: whirl frequencies "
                            "tabulated (geometric spacing over whirl_band)", ge=4,
                            le=MAX_SPEEDS)


def whirl_rules(v, given, path):
    """`whirl_band` and `whirl_points` only with `bearing_whirl: modal`."""
    if v.get("bearing_whirl", "synchronous") != "modal":
        for k in ("whirl_band", "whirl_points"):
            if k in given:
                raise CaseError(join(path, k), "only with bearing_whirl: modal")

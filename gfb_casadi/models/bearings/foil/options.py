"""The numerical options both foil-bearing models share, and their defaults (also the
case schema's): the Couette flux scheme (second order by default; ``upwind`` is the
thesis's first-order scheme), what sub-ambient pressures do (no force by default, as in
the thesis after Heshmat), and the width d of the smooth max of the foil load (halving
5e-4 moves the linear coefficients by < 1e-3 relative). No heavy imports: the case
loader reads them."""
SCHEMES = ("upwind", "central")
SUBAMBIENT = ("discard", "integrate")
FOIL_MODELS = ("local", "axial_mean")
DEFAULT_COUETTE = "central"
DEFAULT_SUBAMBIENT = "discard"
DEFAULT_CLAMP_WIDTH = 5e-4
# speeds at which a foil bearing's coefficient table is solved (a Newton solve each): the
# rotor analyses' tables (coarsened to this many) and the periodic analyses' default
FOIL_TABLE_POINTS = 25
# whirl frequency of the coefficients the rotor analyses put on a foil bearing
# (``bearing_whirl``): at the speed (the thesis's) or at each mode's own
WHIRL_RULES = ("synchronous", "modal")

"""Test functions, detection and location of special points (docs/numerics.md).

Periodic orbits (multipliers ``mu``, the trivial one removed for autonomous problems):
- fold: the free parameter's tangent component changes sign;
- period doubling: the sign of prod(mu_r + 1) over real multipliers changes and the
  number of unstable multipliers changes (location: mu_r + 1, mu_r nearest -1);
- Neimark-Sacker: the number of complex multipliers outside the unit circle and the number
  of all unstable multipliers both change by 2 (location: |mu_c| - 1);
- branch point: the sign of prod(mu_r - 1) changes without a fold (location: mu_r - 1).
Equilibria (eigenvalues ``lam`` of df/dy): Hopf when the number of complex eigenvalues
with positive real part changes (location: Re of the eigenvalue that crossed); fold
from the tangent. Location in pseudo-arclength: inverse interpolation through the
corrected points nearest the zero for orbits (``interpolating_locate``), Brent's method
for equilibria (``secant_locate``).
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from . import floquet

REAL_TOL = 1e-7
# A multiplier within UNIT_TOL of the unit circle, an eigenvalue within NEUTRAL_TOL
# max(1, max |lambda|) of the imaginary axis, is neutral and counts as stable: located
# special points sit there to ~1e-10, and an undamped mode has Re lambda ~ +-1e-16, so a
# bare sign test would call them stable on one BLAS kernel and unstable on another.
UNIT_TOL = 1e-9
NEUTRAL_TOL = 1e-9


def unstable_multipliers(mu: np.ndarray) -> np.ndarray:
    """Mask of the multipliers outside the unit circle by more than UNIT_TOL."""
    return np.abs(np.asarray(mu, complex)) > 1.0 + UNIT_TOL


def neutral_band(lam: np.ndarray) -> float:
    """NEUTRAL_TOL max(1, max |lambda|): real parts within it of 0 are neutral."""
    return NEUTRAL_TOL * max(1.0, float(np.max(np.abs(np.asarray(lam)), initial=0.0)))


def unstable_eigenvalues(lam: np.ndarray) -> np.ndarray:
    """Mask of the eigenvalues right of the imaginary axis by more than the neutral band."""
    lam = np.asarray(lam, complex)
    return lam.real > neutral_band(lam)


def _is_real(mu):
    return np.abs(mu.imag) <= REAL_TOL * (1.0 + np.abs(mu))


def nontrivial(mu: np.ndarray, autonomous: bool) -> np.ndarray:
    """Multipliers without the trivial one (closest to +1) for autonomous problems."""
    mu = np.asarray(mu, complex)
    return np.delete(mu, floquet.trivial_index(mu)) if autonomous else mu


def orbit_signature(mu: np.ndarray, autonomous: bool) -> dict:
    """Quantities compared between consecutive points (see module docstring)."""
    mu = nontrivial(mu, autonomous)
    real = _is_real(mu)
    r = mu.real[real]
    return {"pd_sign": np.sign(np.prod(np.sign(r + 1))) if r.size else 1.0,
            "bp_sign": np.sign(np.prod(np.sign(r - 1))) if r.size else 1.0,
            "n_unstable": int(np.sum(unstable_multipliers(mu))),
            "n_complex_unstable": int(np.sum(unstable_multipliers(mu) & ~real))}


def detect_orbit(sig_a: dict, sig_b: dict, tp_a: float, tp_b: float) -> list[str]:
    """Kinds of special points between two orbits (tp: tangent's parameter component)."""
    kinds = []
    fold = tp_a * tp_b < 0
    if fold:
        kinds.append("fold")
    changed = sig_a["n_unstable"] != sig_b["n_unstable"]
    if sig_a["pd_sign"] != sig_b["pd_sign"] and changed:
        kinds.append("period-doubling")
    dc = sig_b["n_complex_unstable"] - sig_a["n_complex_unstable"]
    du = sig_b["n_unstable"] - sig_a["n_unstable"]
    if abs(dc) == 2 and dc == du:
        kinds.append("neimark-sacker")
    if sig_a["bp_sign"] != sig_b["bp_sign"] and not fold:
        kinds.append("branch-point")
    return kinds


def loss_without_kind(sig_a: dict, sig_b: dict, kinds) -> bool:
    """The orbit turned unstable in the step (no unstable multiplier at a, some at b)
    while no test function changed sign: two multipliers crossed together, e.g. a
    complex pair that met on the negative real axis and left the circle as two real
    ones below -1 within one step (prod(mu + 1) keeps its sign). Located then as a
    "stability-loss" by ``max |mu| - 1`` and named after its critical multiplier
    (``loss_kind``)."""
    return not kinds and sig_a["n_unstable"] == 0 and sig_b["n_unstable"] > 0


def loss_kind(mu: np.ndarray, autonomous: bool) -> str:
    """The kind of bifurcation a multiplier of largest modulus on the unit circle
    makes: "neimark-sacker" (complex), "period-doubling" (real, negative),
    "branch-point" (real, positive)."""
    mu = nontrivial(mu, autonomous)
    lead = mu[np.argmax(np.abs(mu))]
    if not _is_real(np.array([lead]))[0]:
        return "neimark-sacker"
    return "period-doubling" if lead.real < 0 else "branch-point"


def stable_when_located(kind: str, mu: np.ndarray, autonomous: bool,
                        reference: complex | None = None) -> bool:
    """Stability of a located special point: its crossing multiplier(s) count as on
    the unit circle (neutral, as ``UNIT_TOL`` makes them at |phi| <= 1e-11; located to
    ``locate_tol`` they sit within ~1e-6 of it, on either side), the others decide.
    The crossing ones: Neimark-Sacker, the upper complex multiplier nearest
    ``reference`` (else nearest the circle) and its conjugate; period doubling, the
    multiplier nearest -1; fold and branch point, nearest +1; a "stability-loss" the
    one(s) of largest modulus."""
    mu = nontrivial(mu, autonomous)
    if not mu.size:
        return True
    if kind == "neimark-sacker":
        upper = np.flatnonzero(~_is_real(mu) & (mu.imag > 0))
        if not upper.size:
            return not bool(np.any(unstable_multipliers(mu)))
        dist = np.abs(mu[upper] - reference) if reference is not None else \
            np.abs(np.abs(mu[upper]) - 1.0)
        lead = mu[upper[np.argmin(dist)]]
    elif kind == "period-doubling":
        lead = mu[np.argmin(np.abs(mu + 1.0))]
    elif kind in ("fold", "branch-point"):
        lead = mu[np.argmin(np.abs(mu - 1.0))]
    else:
        lead = mu[np.argmax(np.abs(mu))]
    crossing = np.zeros(mu.size, bool)
    crossing[np.argmin(np.abs(mu - lead))] = True
    if not _is_real(np.array([lead]))[0]:
        crossing[np.argmin(np.where(crossing, np.inf, np.abs(mu - np.conj(lead))))] = True
    return not bool(np.any(unstable_multipliers(mu[~crossing])))


def _scaled_product(terms: np.ndarray) -> float:
    """The real product P of ``terms`` (closed under conjugation), formed in logarithms
    and clipped to +-1e300: smooth with simple zeros, and free of overflow."""
    if terms.size == 0:
        return 1.0
    logs = np.log(np.maximum(np.abs(terms), 1e-300))
    phase = np.sum(np.angle(terms))
    sign = np.sign(np.cos(phase)) or 1.0
    return float(sign * np.exp(np.clip(np.sum(logs), -690.0, 690.0)))


def orbit_test_value(kind: str, mu: np.ndarray, autonomous: bool, tp: float) -> float:
    """Scalar test function of ``kind`` that vanishes at the special point.

    fold: the tangent's parameter component; stability loss (``loss_without_kind``):
    max |mu| - 1; period doubling: prod(mu + 1);
    branch point: prod(mu - 1); Neimark-Sacker: prod(|mu_c|^2 - 1) over the complex
    pairs (one of each conjugate pair); the products over the nontrivial multipliers,
    scaled by ``_scaled_product``.

    The Neimark-Sacker function is restricted to the complex pairs: the bialternate
    product prod_{i<j}(mu_i mu_j - 1) over all pairs (hundreds of factors on a rotor
    model) is so far from linear along the branch that the secant stopped 0.3 % short of
    a threshold (1994.5 against the exact 2000 rad/s, |mu| = 0.99988); this one is
    dominated by the crossing pair's factor and located it to 1e-10.
    """
    if kind == "fold":
        return float(tp)
    mu = nontrivial(mu, autonomous)
    if kind == "stability-loss":
        return float(np.max(np.abs(mu))) - 1.0
    if kind == "period-doubling":
        return _scaled_product(mu + 1)
    if kind == "branch-point":
        return _scaled_product(mu - 1)
    if kind == "neimark-sacker":
        upper = mu[~_is_real(mu) & (mu.imag > 0)]
        return _scaled_product(np.abs(upper) ** 2 - 1.0 + 0j)
    raise ValueError(kind)


def ns_crossing(mu_a: np.ndarray, mu_b: np.ndarray, autonomous: bool):
    """(mu_a*, mu_b*): the complex multiplier (upper half plane) that left or entered
    the unit circle between two orbits, at each end: of the upper complex multipliers
    unstable at one end whose nearest multiplier at the other end is stable, the one
    nearest the circle, with that nearest one. None if there is none."""
    best = None
    for one, other, flip in ((mu_b, mu_a, False), (mu_a, mu_b, True)):
        one = nontrivial(np.asarray(one, complex), autonomous)
        other = nontrivial(np.asarray(other, complex), autonomous)
        up = unstable_multipliers(one) & ~_is_real(one) & (one.imag > 0)
        for mu in one[up]:
            partner = other[np.argmin(np.abs(other - mu))]
            if not unstable_multipliers(partner) and (best is None or
                                                     abs(mu) < abs(best[0])):
                best = (mu, partner, flip)
    if best is None:
        return None
    mu, partner, flip = best
    return (mu, partner) if flip else (partner, mu)


def ns_tracked_value(mu: np.ndarray, reference: complex, autonomous: bool) -> float:
    """|mu_c| - 1 of the upper complex multiplier nearest ``reference`` (the crossing
    multiplier followed by continuity, ``ns_crossing``); NaN if there is none. Unlike
    the product over all complex pairs, it does not change sign when a pair far inside
    the circle turns real (as film modes' multipliers near 0 do), and it is nearly
    linear along the branch near the crossing."""
    mu = nontrivial(np.asarray(mu, complex), autonomous)
    c = mu[~_is_real(mu) & (mu.imag > 0)]
    if not c.size:
        return np.nan
    return float(abs(c[np.argmin(np.abs(c - reference))]) - 1.0)


def hopf_signature(lam: np.ndarray) -> int:
    """Number of complex eigenvalues with positive real part (``unstable_eigenvalues``)."""
    lam = np.asarray(lam, complex)
    return int(np.sum(unstable_eigenvalues(lam) & ~_is_real(lam)))


def hopf_crossing(lam_a: np.ndarray, lam_b: np.ndarray) -> float:
    """Imaginary part (> 0) of the complex eigenvalue that crossed the imaginary axis
    between two points: of the upper complex eigenvalues unstable at one end whose
    nearest eigenvalue at the other end is not, the one nearest the axis (NaN if none)."""
    best, omega = np.inf, np.nan
    for one, other in ((lam_b, lam_a), (lam_a, lam_b)):
        one, other = np.asarray(one, complex), np.asarray(other, complex)
        up = unstable_eigenvalues(one) & ~_is_real(one) & (one.imag > 0)
        for lam in one[up]:
            partner = other[np.argmin(np.abs(other - lam))]
            if partner.real <= neutral_band(other) and lam.real < best:
                best, omega = lam.real, float(lam.imag)
    return omega


def hopf_test_value(lam: np.ndarray, omega: float | None = None) -> float:
    """Real part of the complex eigenvalue nearest ``i omega`` (the crossing one,
    ``hopf_crossing``), or without ``omega`` of the one nearest the imaginary axis."""
    lam = np.asarray(lam, complex)
    c = lam[~_is_real(lam) & (lam.imag > 0)]
    if not c.size:
        return np.nan
    if omega is None or not np.isfinite(omega):
        return float(c.real[np.argmin(np.abs(c.real))])
    return float(c.real[np.argmin(np.abs(c - 1j * omega))])


class _Stop(Exception):
    """Ends the root finder: the test value is small enough, or a point failed."""


def quadratic_root(s_prev: float, phi_prev: float, s_b: float, phi_a: float,
                   phi_b: float) -> float | None:
    """The zero in (0, s_b) of the parabola through (s_prev, phi_prev), (0, phi_a) and
    (s_b, phi_b) (s_prev < 0: the point before the bracket), or None."""
    if not (s_prev < 0 < s_b and np.all(np.isfinite([phi_prev, phi_a, phi_b]))):
        return None
    c = np.polyfit([s_prev, 0.0, s_b], [phi_prev, phi_a, phi_b], 2)
    roots = np.roots(c) if c[0] != 0 else np.roots(c[1:])
    inside = [float(r.real) for r in np.atleast_1d(roots)
              if abs(r.imag) <= 1e-12 * abs(s_b) and 0 < r.real < s_b]
    return inside[0] if len(inside) == 1 else None


def _corrected(value_at, s, tol, best):
    """phi of the point corrected at arclength s, appended to ``best`` as (|phi|,
    order, s, data); _Stop when it failed, is not finite, or meets ``tol``."""
    phi, data = value_at(s)
    if data is None or not np.isfinite(phi):
        raise _Stop
    best.append((abs(phi), len(best), s, data))
    if abs(phi) <= tol:
        raise _Stop
    return phi


def _brent(f, a, b, s_b, max_iter):
    """Brent's method on the bracket (a, b) of the arclength (0, s_b), to 1e-12 s_b."""
    brentq(f, a, b, xtol=1e-12 * max(abs(s_b), 1e-300), rtol=4 * np.finfo(float).eps,
           maxiter=max_iter)


def _best(best):
    """(s, data) of the corrected point of smallest |phi| (first on ties), or None."""
    if not best:
        return None
    _, _, s, data = min(best, key=lambda item: item[:2])
    return s, data


def secant_locate(value_at, s_b: float, phi_a: float, phi_b: float,
                  tol: float = 1e-11, max_iter: int = 12, guess: float | None = None):
    """Zero of a test function along the pseudo-arclength ``s`` in (0, s_b).

    value_at(s) -> (phi, data) corrects the point at arclength s from the bracket's start
    and returns the test value and whatever describes the point (None if it failed).
    Brent's method (``scipy.optimize.brentq``: secant and inverse quadratic
    interpolation steps, bisection when they would leave the bracket), started from the
    known end values, stopped as soon as ``|phi| <= tol``. Returns (s, data) of the
    corrected point with the smallest ``|phi|``, or None -- also when phi does not
    change sign between the ends (the point was detected by the multiplier counts only):
    an interpolation would extrapolate outside the step (a Neimark-Sacker "located"
    600 rad/s beyond its bracket was seen). ``guess`` in (0, s_b) (e.g.
    ``quadratic_root`` through the point before the bracket) is corrected first and
    narrows the bracket. On a curved test function (|mu| - 1 of a crossing pair, -0.09
    and +0.006 at the ends) Brent needs 5 corrections where regula falsi (Illinois)
    needed 6, and 3 after a quadratic guess.
    """
    if not (np.isfinite(phi_a) and np.isfinite(phi_b)) or phi_a * phi_b > 0:
        return None
    if phi_a == 0 or phi_b == 0:
        return None
    best = []

    def f(s):
        if s == 0.0:
            return phi_a
        if s == s_b:
            return phi_b
        return _corrected(value_at, s, tol, best)
    lo, hi = 0.0, s_b
    try:
        if guess is not None and 0 < guess < s_b:
            phi = f(guess)
            lo, hi = (lo, guess) if phi * phi_a < 0 else (guess, hi)
            known = {lo: phi_a if lo == 0.0 else phi, hi: phi_b if hi == s_b else phi}
            g = f
            f = lambda s: known[s] if s in known else g(s)  # noqa: E731
        _brent(f, lo, hi, s_b, max_iter)
    except (_Stop, RuntimeError):
        pass
    return _best(best)


def _secant_distance(best, points, ends) -> float:
    """|s* - s_1| for the zero s* of the secant through the best corrected point
    (s_1, phi_1) (smallest |phi|, first on ties) and the point of ``points`` [(s, phi)]
    with the next smallest |phi|; inf when the secant is flat or s* lies outside the
    sign-change bracket ``ends`` (then it says nothing about the zero)."""
    _, _, s1, _ = min(best, key=lambda item: item[:2])
    phi1 = next(p for s, p in points if s == s1)
    others = [(abs(p), s, p) for s, p in points if s != s1 and np.isfinite(p)]
    if not others:
        return np.inf
    _, s2, phi2 = min(others)
    if phi1 == phi2:
        return np.inf
    step = -phi1 * (s1 - s2) / (phi1 - phi2)
    lo, hi = sorted((ends["lo"][0], ends["hi"][0]))
    return abs(step) if lo <= s1 + step <= hi else np.inf


LOCAL_TRIALS = 3           # interpolations through the nearest points before Brent


def _inverse_interpolation(points) -> float:
    """s at phi = 0 of the polynomial s(phi) through ``points`` [(s, phi)] (Lagrange
    form, 2 or 3 points with distinct phi), or nan."""
    s = np.array([p[0] for p in points])
    phi = np.array([p[1] for p in points])
    if np.unique(phi).size < phi.size:
        return float("nan")
    total = 0.0
    for j in range(len(points)):
        others = np.delete(phi, j)
        total += s[j] * float(np.prod(others / (others - phi[j])))
    return float(total)


def interpolating_locate(value_at, s_b: float, phi_a: float, phi_b: float,
                         tol: float = 1e-11, max_iter: int = 12,
                         guess: float | None = None, known=(), stall: int = 0,
                         xtol: float = 0.0):
    """Zero of a test function along the pseudo-arclength ``s`` in (0, s_b), as
    ``secant_locate`` (same arguments, result and refusals), with one trial from the
    points nearest the zero before Brent's method: Brent's first steps are anchored at
    the bracket's ends, and a step of ds 337.5 past a Neimark-Sacker point 2.24 from its
    start (phi = -1.2e-3 and +0.21 at the ends) took it 5 corrections (|phi| 6.8e-4,
    9.5e-5, 5.0e-7, 4.1e-10, 3.7e-14) where this takes 4.

    Trials: ``guess`` in (0, s_b) if given; then, up to ``LOCAL_TRIALS`` times and while
    each cuts the smallest |phi| tenfold, the inverse quadratic (else linear)
    interpolation at phi = 0 through the three (else two) points of smallest |phi| --
    the bracket's ends, the corrected points and ``known`` [(s, phi)] outside (0, s_b)
    (the point before the bracket) --, when strictly inside the tightest sign-change
    bracket and not within 1e-3 of its width from an end; then Brent's method
    (``scipy.optimize.brentq``) on that bracket, whose guarantee of convergence is
    kept (on a flat function, s^3 - 1e-3, the local trials stop at once). Stops at
    ``|phi| <= tol``, ``max_iter`` corrections in all, or (``stall`` > 0) after that
    many corrections in a row that did not halve the smallest ``|phi|`` so far (phi at
    its noise: a fold's tangent component near a sharp fold, 5e-8-1e-6), or (``xtol``
    > 0) once the secant through the best corrected point and the point of next
    smallest |phi| puts the zero within ``xtol`` of it, inside the bracket
    (``_secant_distance``: the location's precision in s; the 1e-11 in phi of a
    Neimark-Sacker point of the ring-excited rotor is 2e-8 rad/s in speed)."""
    if not (np.isfinite(phi_a) and np.isfinite(phi_b)) or phi_a * phi_b > 0:
        return None
    if phi_a == 0 or phi_b == 0:
        return None
    pts = [(0.0, float(phi_a)), (float(s_b), float(phi_b))]
    extra = [(float(s), float(p)) for s, p in known if np.isfinite(p)]
    best = []
    count = {"stall": 0}
    ends = {"lo": pts[0], "hi": pts[1]}            # phi(lo) phi(hi) < 0

    def f(x):
        for s, p in pts:
            if s == x:
                return p
        if len(best) >= max_iter:
            raise _Stop
        before = min((b[0] for b in best), default=np.inf)
        phi = _corrected(value_at, x, tol, best)
        count["stall"] = count["stall"] + 1 if abs(phi) > 0.5 * before else 0
        if stall and count["stall"] >= stall:
            raise _Stop
        pts.append((x, float(phi)))
        side = "hi" if phi * ends["lo"][1] < 0 else "lo"
        ends[side] = (x, float(phi))
        if xtol > 0 and _secant_distance(best, pts + extra, ends) <= xtol:
            raise _Stop
        return phi

    def local_trial():
        near = sorted(pts + extra, key=lambda p: abs(p[1]))
        trial = _inverse_interpolation(near[:3])
        if not np.isfinite(trial):
            trial = _inverse_interpolation(near[:2])
        a, b = sorted((ends["lo"][0], ends["hi"][0]))
        margin = 1e-3 * (b - a)
        return trial if np.isfinite(trial) and a + margin < trial < b - margin else None
    try:
        if guess is not None and 0 < guess < s_b:
            f(float(guess))
        for _ in range(LOCAL_TRIALS):           # while they converge fast
            trial, before = local_trial(), min(abs(p[1]) for p in pts)
            if trial is None or abs(f(trial)) > 0.1 * before:
                break
        a, b = sorted((ends["lo"][0], ends["hi"][0]))
        _brent(f, a, b, s_b, max_iter)
    except (_Stop, RuntimeError):
        pass
    return _best(best)

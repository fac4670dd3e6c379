"""Coefficient tables of a foil bearing (linear approach, thesis 2.2): the equilibria and
the 8 coefficients on a grid of compliances and bearing numbers (:func:`tabulate`), and
the table over rotor speed that the rotor analyses use (:func:`speed_table`, at
synchronous whirl) and the table over speed and whirl frequency (:func:`whirl_table`, for
``bearing_whirl: modal``)."""
from __future__ import annotations

import numpy as np

from gfb_casadi.models.bearings.coefficients import CoefficientTable

from .static import FoilBearing


def tabulate(bearing: FoilBearing, load_bar, bearing_numbers, compliances=None,
             whirl_ratio=1.0, log=None) -> dict:
    """Equilibria and coefficients on the grid compliances x bearing numbers.

    Returns arrays: ``compliance`` (n_a,), ``bearing_number`` (n_L,), ``speed`` (n_L,) rad/s,
    ``eccentricity``, ``attitude_angle`` (rad), ``converged`` (n_a, n_L), ``stiffness``,
    ``damping`` (n_a, n_L, 2, 2) thesis-normalised, ``stiffness_si`` (N/m), ``damping_si``
    (N s/m), ``messages`` (n_a, n_L) str. Bearing numbers are swept in increasing order,
    each static solve starting from the previous one.
    """
    lams = np.asarray(bearing_numbers, float)
    alphas = np.asarray([bearing.compliance] if compliances is None else compliances, float)
    na, nl = alphas.size, lams.size
    out = dict(compliance=alphas, bearing_number=lams, speed=np.asarray(bearing.speed(lams)),
               eccentricity=np.full((na, nl), np.nan), attitude_angle=np.full((na, nl), np.nan),
               converged=np.zeros((na, nl), bool), stiffness=np.full((na, nl, 2, 2), np.nan),
               damping=np.full((na, nl, 2, 2), np.nan), messages=np.empty((na, nl), object))
    order = np.argsort(lams)
    for ia, a in enumerate(alphas):
        b = bearing if a == bearing.compliance else bearing.with_compliance(a)
        guess = None
        for il in order:
            s = b.static(load_bar, lams[il], guess=guess)
            if not s.success and guess is not None:
                s = b.static(load_bar, lams[il])
            guess = s if s.success else guess
            co = b.coefficients(load_bar, lams[il], whirl_ratio, static=s)
            out["eccentricity"][ia, il] = s.eccentricity if s.success else np.nan
            out["attitude_angle"][ia, il] = s.attitude_angle if s.success else np.nan
            out["converged"][ia, il] = co.success
            out["stiffness"][ia, il], out["damping"][ia, il] = co.K, co.C
            out["messages"][ia, il] = s.message
            if log is not None:
                log(f"alpha_f = {a:g}, Lambda = {lams[il]:g}: {s.message}, eps = "
                    f"{s.eccentricity:.4f}")
    s = bearing.force_scale / bearing.clearance
    out["stiffness_si"] = out["stiffness"] * s
    out["damping_si"] = out["damping"] * s / out["speed"][None, :, None, None]
    return out


def speed_table(bearing: FoilBearing, load_newton: float, speeds) -> CoefficientTable:
    """K (N/m), C (N s/m) of ``bearing`` under ``load_newton`` (N, upwards on the
    journal) at the positive ``speeds`` (rad/s), B-spline interpolated between them and
    held constant outside their range and below the lowest speed at which the bearing
    carries the load. Raises ValueError when it carries the load at none of them."""
    sp = np.unique(np.asarray(speeds, float))
    sp = sp[sp > 0]
    if sp.size == 0:
        raise ValueError("foil coefficients need speeds > 0")
    load_bar = max(float(load_newton), 0.0) / bearing.force_scale
    t = tabulate(bearing, load_bar, bearing.bearing_number(sp))
    ok = t["converged"][0]
    if not ok.any():
        raise ValueError(f"no static equilibrium under {load_newton:g} N at any speed in "
                         f"[{sp[0]:g}, {sp[-1]:g}] rad/s: {t['messages'][0, -1]}")
    return CoefficientTable(sp[ok], t["stiffness_si"][0, ok], t["damping_si"][0, ok],
                            "bspline")


def whirl_table(bearing: FoilBearing, load_newton: float, speeds, whirl_frequencies,
                name: str = "") -> tuple[CoefficientTable, CoefficientTable]:
    """(synchronous table, table over whirl frequency) of ``bearing`` under
    ``load_newton`` (N, upwards): K (N/m), C (N s/m) at the positive ``speeds`` (rad/s),
    the first at whirl ratio 1 (as :func:`speed_table`), the second at each of the
    ``whirl_frequencies`` nu (rad/s, > 0; whirl ratio nu / Omega), tensor-product B-spline
    interpolated. One static equilibrium per speed (each from the previous), the
    perturbation problem once per whirl frequency on it; speeds at which the bearing does
    not carry the load are left out (the tables are held constant below the lowest that
    does). Raises ValueError when it carries the load at none."""
    sp = np.unique(np.asarray(speeds, float))
    sp = sp[sp > 0]
    nus = np.unique(np.asarray(whirl_frequencies, float))
    if sp.size == 0 or nus.size < 2 or nus[0] <= 0:
        raise ValueError("a whirl table needs speeds > 0 and two or more whirl "
                         "frequencies > 0")
    load_bar = max(float(load_newton), 0.0) / bearing.force_scale
    K = np.full((sp.size, nus.size + 1, 2, 2), np.nan)       # [:, -1]: synchronous
    C = np.full_like(K, np.nan)
    ok = np.zeros(sp.size, bool)
    guess, message = None, ""
    for i, (speed, lam) in enumerate(zip(sp, bearing.bearing_number(sp))):
        s = bearing.static(load_bar, lam, guess=guess)
        if not s.success and guess is not None:
            s = bearing.static(load_bar, lam)
        message = s.message
        if not s.success:
            continue
        guess = s
        for j, nu in enumerate([*nus, speed]):
            co = bearing.coefficients(load_bar, lam, nu / speed, static=s)
            K[i, j], C[i, j] = bearing.to_si(co.K, co.C, speed)
        ok[i] = np.isfinite(K[i]).all() and np.isfinite(C[i]).all()
    if not ok.any():
        raise ValueError(f"no static equilibrium under {load_newton:g} N at any speed in "
                         f"[{sp[0]:g}, {sp[-1]:g}] rad/s: {message}")
    K, C = K[ok], C[ok]
    return (CoefficientTable(sp[ok], K[:, -1], C[:, -1], "bspline", name=name),
            CoefficientTable(sp[ok], K[:, :-1], C[:, :-1], "bspline", nus, name))

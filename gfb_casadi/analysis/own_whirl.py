"""Modes of a rotor on frequency-dependent bearings (``bearing_whirl: modal``).

Each eigenvalue ``lambda = sigma + i omega`` solves the nonlinear eigenproblem

    (lambda^2 M + lambda (C + Omega G) + K + H(Omega, lambda)) phi = 0,

where every frequency-dependent bearing's impedance ``H`` is taken at the mode's own
frequency: from its table of K and C over the whirl frequency nu (the real impedance
``Z(nu) = K(nu) + i nu C(nu)`` of a motion ``Re(X exp(i nu t))``),

    H = K(omega) + lambda C(omega) + sigma (omega C'(omega) - i K'(omega)),

(' = d/dnu): K and C at the mode's damped frequency ``omega = Im(lambda)``, plus the
first-order continuation of Z from ``i omega`` to the mode's complex frequency
``lambda`` (``Z(lambda) = Z(i omega) + sigma dZ/ds``, ``dZ/ds = C + omega C' - i K'``),
which a decaying or growing mode's bearing sees; without it (``continued=False``) the
well-damped modes' log decrements are off by up to 9 % on the thesis rotor (docs/
numerics.md). A backward mode (whirling at -omega) takes the same values: the
coefficients of a real impedance are even in nu (gfb_casadi/models/bearings/
coefficients.py); its direction is in its shape.

Per mode, from its eigenpair on the synchronous coefficients (``modal.eigen``): Newton's
method on ``T(lambda) phi = 0``, ``v^H phi = 1`` (nonlinear inverse iteration, Ruhe 1973:
``u = T(lambda)^-1 T'(lambda) phi``, ``lambda <- lambda - v^H phi / v^H u``,
``phi <- u / v^H u``, v the start's shape; the step halved while it does not shrink,
down to 1/64: the iteration can cycle between two points), with ``T'(lambda) = 2 lambda M + C + Omega G
+ C_b + omega C_b' - i K_b'`` (the derivative of the continued impedance; the
coefficients' own change with omega is left out of it, so that convergence is fast but
not quadratic; the root is exact). It follows the start's eigenvector, so that close
modes keep their identity. Converged when the step is below ``TOL |lambda|``. A whirl
frequency outside a bearing's tabulated band is an error (ValueError naming the band),
never an extrapolation.
"""
from __future__ import annotations

import warnings

import numpy as np

from gfb_casadi.analysis import modal
from gfb_casadi.models.rotor import (BearingCoefficients, basis, bearing_matrices,
                                     system_matrices)

TOL = 1e-10         # relative Newton step |d lambda| / |lambda| at convergence
MAX_ITER = 50       # Newton iterations per mode
SAME_MODE = 1e-7    # two modes converged to eigenvalues this close (relative) are one


def frequency_dependent(bearings) -> bool:
    """Does any bearing have whirl-frequency-dependent coefficients (``at_whirl``)?"""
    return any(getattr(b, "at_whirl", None) is not None for b in bearings)


def dynamic_stiffness(model, bearings, speed, lam, continued=True):
    """(T(lambda), T'(lambda)) (n, n) complex, the rotor's dynamic stiffness with every
    bearing at the frequency of ``lam`` (1/s; module docstring), in the model's
    coordinates [N/m] and its derivative in lambda [N s/m]."""
    w = abs(lam.imag)
    m, d, k = system_matrices(model, bearings, speed, w)
    e = np.zeros(m.shape, complex)
    if continued:
        slopes = [BearingCoefficients(b.node, lambda s, b=b: b.whirl_slope(s, w))
                  for b in bearings if b.whirl_slope is not None]
        dk, dc = bearing_matrices(model, slopes, speed)
        e = w * dc - 1j * dk
    return lam ** 2 * m + lam * d + k + lam.real * e, 2 * lam * m + d + e


def _own_whirl_mode(model, bearings, speed, lam, phi, continued=True):
    """Newton's iteration of one mode from (lam 1/s, phi (n,)): (lambda, phi,
    converged?)."""
    v = phi.conj() / np.vdot(phi, phi)                   # v^H phi = 1
    alpha, last = 1.0, np.inf
    for _ in range(MAX_ITER):
        t, dt = dynamic_stiffness(model, bearings, speed, lam, continued)
        u = np.linalg.solve(t, dt @ phi)
        step = (v @ phi) / (v @ u)
        if abs(step) > 0.9 * last:          # not contracting (a 2-cycle): damp the step
            alpha = max(0.5 * alpha, 1 / 64)
        last = abs(step)
        lam, phi = lam - alpha * step, u / (v @ u)
        if not (np.isfinite(lam) and np.all(np.isfinite(phi))) or lam.imag <= 0:
            return lam, phi, False          # (Im > 0: the member of the pair followed)
        if abs(step) <= TOL * abs(lam):
            return lam, phi, True
    return lam, phi, False


def eigen(model, bearings, speed: float, n_modes: int,
          continued: bool = True) -> modal.ModalResult:
    """The first ``n_modes`` oscillating modes at ``speed`` [rad/s], each with the
    bearings at its own whirl frequency (module docstring), sorted by damped frequency;
    the layout of ``modal.eigen`` (shapes in the full model's DOFs, normalised;
    ``overdamped``: those of the synchronous start). Bearings without ``at_whirl`` keep
    their ``coefficients(speed)``. A mode whose iteration does not converge is left out
    with a RuntimeWarning."""
    start = modal.eigen(model, bearings, speed, n_modes + 2)
    t = basis(model)
    lams, phis = [], []
    for lam0, shape in zip(start.eigenvalues, start.shapes.T):
        phi = shape if t is None else np.linalg.lstsq(t, shape, rcond=None)[0]
        try:
            lam, z, ok = _own_whirl_mode(model, bearings, speed, lam0, phi, continued)
        except np.linalg.LinAlgError:       # T exactly singular: lambda is the root
            lam, z, ok = lam0, phi, False
        if not ok:
            warnings.warn(f"own-whirl iteration of the mode at {lam0.imag:.6g} rad/s did "
                          f"not converge at {speed:.6g} rad/s; mode left out", RuntimeWarning)
            continue
        if any(abs(lam - other) <= SAME_MODE * abs(lam) for other in lams):
            continue
        lams.append(lam)
        phis.append(z)
    lams = np.asarray(lams, complex)
    order = np.argsort(lams.imag, kind="stable")[:n_modes]
    lam_o = lams[order]
    shapes = np.asarray(phis, complex).T[:, order] if len(phis) else \
        np.zeros((start.shapes.shape[0] if t is None else t.shape[1], 0), complex)
    if t is not None:
        shapes = t @ shapes
    shapes = modal.normalise_shapes(shapes)
    wd = lam_o.imag
    ff = modal.whirl_fraction(shapes)
    return modal.ModalResult(
        speed=float(speed), eigenvalues=lam_o, damped_frequency=wd,
        log_decrement=-2 * np.pi * lam_o.real / wd, damping_ratio=-lam_o.real / np.abs(lam_o),
        forward=ff > 0.5 + modal.WHIRL_TOL, whirl=modal.whirl_of(ff), forward_fraction=ff,
        shapes=shapes, overdamped=start.overdamped)


def default_band(model, bearings, speeds, n_modes: int) -> tuple[float, float]:
    """Whirl band (low, high) rad/s to tabulate for ``n_modes`` modes over ``speeds``:
    0.5 times the lowest and 1.5 times the highest damped frequency of the first
    ``n_modes`` modes on the synchronous coefficients at the first and last speed."""
    wd = np.concatenate([modal.eigen(model, bearings, float(s), n_modes).damped_frequency
                         for s in (np.min(speeds), np.max(speeds))])
    wd = wd[np.isfinite(wd) & (wd > 0)]
    if wd.size == 0:
        raise ValueError("no oscillating mode to set the whirl band from: give whirl_band")
    return 0.5 * float(wd.min()), 1.5 * float(wd.max())

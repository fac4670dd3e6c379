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
``phi <- u / v^H u``, v the start's shape; after FREE_STEPS iterations the step is
halved while it does not shrink, down to 1/64: the iteration can cycle between two
points), with ``T'(lambda) = 2 lambda M + C + Omega G + C_b + omega C_b' - i K_b'`` (the
derivative of the continued impedance; the
coefficients' own change with omega is left out of it, so that convergence is fast but
not quadratic; the root is exact). It follows the start's eigenvector, so that close
modes keep their identity. Converged when the step is below ``TOL |lambda|``. A whirl
frequency outside a bearing's tabulated band is an error (ValueError naming the band),
never an extrapolation. Where Newton from the synchronous mode fails (high speed, where
the synchronous coefficients are far from the mode's own), it starts again from two
fixed-point steps of the whole spectrum with the bearings frozen at the last frequency.
"""
from __future__ import annotations

import warnings

import numpy as np

from gfb_casadi.analysis import modal
from gfb_casadi.models.rotor import (BearingCoefficients, basis, bearing_matrices,
                                     system_matrices)

TOL = 1e-10         # relative Newton step |d lambda| / |lambda| at convergence
MAX_ITER = 60       # Newton iterations per mode
FREE_STEPS = 10     # undamped iterations before steps that do not shrink are halved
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
    for it in range(MAX_ITER):
        t, dt = dynamic_stiffness(model, bearings, speed, lam, continued)
        u = np.linalg.solve(t, dt @ phi)
        step = (v @ phi) / (v @ u)
        if it >= FREE_STEPS and abs(step) > 0.9 * last:   # not contracting: damp the step
            alpha = max(0.5 * alpha, 1 / 64)
        last = abs(step)
        lam, phi = lam - alpha * step, u / (v @ u)
        if not (np.isfinite(lam) and np.all(np.isfinite(phi))) or lam.imag <= 0:
            return lam, phi, False          # (Im > 0: the member of the pair followed)
        if abs(step) <= TOL * abs(lam):
            return lam, phi, True
    return lam, phi, False


def _frozen_start(model, bearings, speed, lam, shape, n_modes, rounds=2):
    """A start for Newton where the synchronous one fails: ``rounds`` fixed-point steps
    of the whole spectrum with the bearings frozen at the last frequency, each keeping
    the eigenpair whose full-model shape matches ``shape`` (ndof_full,) best (MAC)."""
    for _ in range(rounds):
        w = abs(lam.imag)
        frozen = [b if b.at_whirl is None else
                  BearingCoefficients(b.node, lambda s, b=b, w=w: b.at_whirl(s, w))
                  for b in bearings]
        r = modal.eigen(model, frozen, speed, n_modes)
        num = np.abs(shape.conj() @ r.shapes) ** 2
        den = np.vdot(shape, shape).real * np.sum(np.abs(r.shapes) ** 2, axis=0)
        j = int(np.argmax(num / den))
        lam, shape = r.eigenvalues[j], r.shapes[:, j]
    return lam, shape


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
    def newton(lam0, shape):
        phi = shape if t is None else np.linalg.lstsq(t, shape, rcond=None)[0]
        try:
            return _own_whirl_mode(model, bearings, speed, lam0, phi, continued)
        except np.linalg.LinAlgError:       # T exactly singular to rounding
            return lam0, phi, False

    for lam0, shape in zip(start.eigenvalues, start.shapes.T):
        lam, z, ok = newton(lam0, shape)
        if not ok:                          # far from the synchronous mode: start nearer
            lam, z, ok = newton(*_frozen_start(model, bearings, speed, lam0, shape,
                                               n_modes + 2))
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
    0.1 times the lowest and 3 times the highest damped frequency of the first
    ``n_modes`` modes on the synchronous coefficients at the first and last speed (at
    high speed the least-damped mode of a gas-bearing rotor whirls well below its
    synchronous-coefficient frequency: 160 rad/s against 540 rad/s at 6 krad/s on the
    thesis rotor; the highest candidate modes of a Campbell diagram move up by more than
    1.5 times)."""
    wd = np.concatenate([modal.eigen(model, bearings, float(s), n_modes).damped_frequency
                         for s in (np.min(speeds), np.max(speeds))])
    wd = wd[np.isfinite(wd) & (wd > 0)]
    if wd.size == 0:
        raise ValueError("no oscillating mode to set the whirl band from: give whirl_band")
    return 0.1 * float(wd.min()), 3.0 * float(wd.max())

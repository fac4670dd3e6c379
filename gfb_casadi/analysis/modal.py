"""Linear harmonic analysis of a rotor on linear bearings (thesis 3.1).

Pure computation on numpy arrays: state-space eigenvalues and mode shapes with whirl
direction, synchronous unbalance response, and the ISO 1940 unbalance (the Campbell
diagram, which follows these modes over speed, is :mod:`.campbell`).

Models: a ``RotorModel`` or a ``ReducedModel`` (anything with M, K, G, C and, when
reduced, T: q_full = T q_r). Mode shapes and responses are returned in the *full*
model's DOFs ``4*node + k``, k in (x, y, phi_x, phi_y).

Free vibration ``q = Re(phi exp(lambda t))``, lambda = sigma + i omega_d; for each
conjugate pair the one with omega_d > 0 is kept. Log decrement
``delta = -2 pi sigma / omega_d``, damping ratio ``zeta = -sigma / |lambda|``. Whirl:
at each node the orbit ``x + i y = f exp(i w t) + b exp(-i w t)`` is split into its
forward (with the spin, +z) and backward circles, f = (x + i y)/2 and
b = conj(x - i y)/2; the mode is forward if sum |f|^2 > sum |b|^2 over the nodes, planar
if the two are equal to WHIRL_TOL (an unbalance excites both kinds).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg

from gfb_casadi.models.bearings.foil.options import WHIRL_RULES
from gfb_casadi.models.rotor import (N_DOF_NODE, X, Y, BearingCoefficients,  # noqa: F401
                                     basis, constant_bearing, iso1940_unbalance,
                                     system_matrices)


# --------------------------------------------------------------------------- eigen


@dataclass(frozen=True)
class ModalResult:
    """Modes at one speed, sorted by damped natural frequency (n = n_modes or fewer).

    eigenvalues (n,) complex [1/s], Im > 0; damped_frequency (n,) [rad/s];
    log_decrement (n,) [-]; damping_ratio (n,) [-]; forward (n,) bool (forward whirl);
    whirl (n,) str "forward", "backward" or "planar" (forward_fraction within
    WHIRL_TOL of 0.5); forward_fraction (n,) in [0, 1]: share of the
    forward circles in the orbit energy sum |f|^2 / (sum |f|^2 + sum |b|^2);
    shapes (ndof_full, n) complex, full-model DOFs, normalised to max |x|,|y| = 1
    (to SHAPE_TIE; ``normalise_shapes``).
    overdamped (m,) complex [1/s]: the non-oscillating eigenvalues, listed apart: real
    ones, and the Im > 0 member of pairs with damping ratio >= OVERDAMPED_RATIO (with
    Rayleigh beta > 0 the stiff element modes are overdamped, and at speed gyroscopic
    coupling turns their real pairs into pairs with zeta = 1 - 1e-8 and tiny omega_d);
    n_overdamped = m. speed [rad/s].
    """
    speed: float
    eigenvalues: np.ndarray
    damped_frequency: np.ndarray
    log_decrement: np.ndarray
    damping_ratio: np.ndarray
    forward: np.ndarray
    whirl: np.ndarray
    forward_fraction: np.ndarray
    shapes: np.ndarray
    overdamped: np.ndarray

    @property
    def n_overdamped(self) -> int:
        return len(self.overdamped)


def quadratic_eigen(m: np.ndarray, d: np.ndarray, k: np.ndarray):
    """All eigenpairs of ``(lambda^2 M + lambda D + K) phi = 0`` via the state-space
    pencil (2.4.33, without inverting M). Returns (lambda (2n,), phi (n, 2n))."""
    n = m.shape[0]
    z, i = np.zeros((n, n)), np.eye(n)
    a = np.block([[z, i], [-k, -d]])
    b = np.block([[i, z], [z, m]])
    lam, vec = scipy.linalg.eig(a, b)
    ok = np.isfinite(lam)
    return lam[ok], vec[:n, ok]


def whirl_fraction(shapes: np.ndarray) -> np.ndarray:
    """Forward-whirl fraction (n_mode,) of full-model shapes (ndof, n_mode): the share
    sum|f|^2 / (sum|f|^2 + sum|b|^2) of forward circles over all nodes' (x, y)."""
    x = shapes[X::N_DOF_NODE]
    y = shapes[Y::N_DOF_NODE]
    fwd = np.sum(np.abs(x + 1j * y) ** 2, axis=0)
    bwd = np.sum(np.abs(x - 1j * y) ** 2, axis=0)
    return fwd / np.maximum(fwd + bwd, np.finfo(float).tiny)


REAL_TOL = 1e-7   # |Im lambda| <= REAL_TOL |lambda|: a real (overdamped) eigenvalue
# Pairs damped at least this much count as overdamped: with Rayleigh beta > 0 the stiff
# high-order element modes are overdamped, and at speed the gyroscopic coupling gives
# their real eigenvalue pairs a small imaginary part (zeta = 1 - 1e-5), which would
# otherwise sort them first by damped frequency.
OVERDAMPED_RATIO = 0.999
NEUTRAL_TOL = 1e-6   # log decrements above -1e-6 count as neutral (round-off of undamped modes)
PAIR_TOL = 1e-6   # |lambda_i - lambda_j| <= PAIR_TOL |lambda_i|: a degenerate pair
SHAPE_TIE = 1e-3  # relative: translations this close to the largest tie (normalise_shapes)
WHIRL_TOL = 1e-6  # |forward_fraction - 0.5| <= WHIRL_TOL: a planar mode (no whirl); a
# mode on orthotropic supports without gyroscopic coupling has 0.5 +- 1e-14, which
# rounding would otherwise call forward or backward


def whirl_of(forward_fraction: np.ndarray) -> np.ndarray:
    """"forward", "backward" or "planar" (within WHIRL_TOL of 0.5) per mode."""
    ff = np.asarray(forward_fraction)
    return np.where(ff > 0.5 + WHIRL_TOL, "forward",
                    np.where(ff < 0.5 - WHIRL_TOL, "backward", "planar"))


def split_degenerate_pairs(lam: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    """Re-combine the shapes of (numerically) double eigenvalues into a pure backward
    and a pure forward whirl (in that order).

    An isotropic rotor has double eigenvalues whose eigenspace contains any mix of the
    two whirl directions; the combinations extremising the forward fraction (a 2x2
    generalised Hermitian eigenproblem) are the circular backward/forward orbits.
    lam (n,) sorted by frequency, shapes (ndof_full, n); returns new shapes.
    """
    shapes = shapes.copy()
    j = 0
    while j < len(lam) - 1:
        if abs(lam[j + 1] - lam[j]) > PAIR_TOL * abs(lam[j]):
            j += 1
            continue
        v = shapes[:, j:j + 2]
        fwd = v[X::N_DOF_NODE] + 1j * v[Y::N_DOF_NODE]
        bwd = v[X::N_DOF_NODE] - 1j * v[Y::N_DOF_NODE]
        a_f, a_b = fwd.conj().T @ fwd, bwd.conj().T @ bwd
        try:
            _, c = scipy.linalg.eigh(a_f, a_f + a_b)     # ascending forward fraction
            shapes[:, j:j + 2] = v @ c
        except np.linalg.LinAlgError:
            pass
        j += 2
    return shapes


def normalise_shapes(shapes: np.ndarray) -> np.ndarray:
    """Shapes (ndof_full, n_mode) scaled so that their largest translation is 1 (real).

    The reference entry is the first, in the order x_0, y_0, x_1, y_1, ..., within
    SHAPE_TIE of the largest |x|, |y|: circular whirl (|x| = |y|) and symmetric rotors
    (equal nodes) make ties, which rounding would otherwise break differently on each
    machine (a nearly circular whirl's |x| / |y| - 1 moved between -5.6e-6 and -4.5e-7
    under 1e-15 changes of K). The largest translation is therefore 1 to SHAPE_TIE.
    """
    n_node = shapes.shape[0] // N_DOF_NODE
    rows = np.ravel(np.column_stack([X + N_DOF_NODE * np.arange(n_node),
                                     Y + N_DOF_NODE * np.arange(n_node)]))
    amp = np.abs(shapes[rows])                              # (2 n_node, n_mode)
    top = amp.max(axis=0, initial=0.0)
    ref_row = rows[np.argmax(amp >= (1 - SHAPE_TIE) * top, axis=0)]
    ref = shapes[ref_row, np.arange(shapes.shape[1])]
    return shapes / np.where(top > 0, ref, 1.0)


def eigen(model, bearings: Sequence[BearingCoefficients], speed: float,
          n_modes: int, whirl: str = "synchronous") -> ModalResult:
    """Damped modes of the rotor on ``bearings`` at ``speed`` [rad/s]: the first
    ``n_modes`` oscillating modes by damped natural frequency. Real eigenvalues and
    pairs with damping ratio >= OVERDAMPED_RATIO go to ``overdamped``. Rigid-body modes
    of an unsupported rotor appear as modes at ~0 rad/s (round-off decides whether as
    oscillating or real). whirl: "synchronous" (each bearing's ``coefficients(speed)``)
    or "modal" (frequency-dependent bearings at each mode's own whirl frequency,
    :mod:`.own_whirl`; the same as synchronous when no bearing depends on frequency)."""
    if whirl not in WHIRL_RULES:
        raise ValueError(f"whirl must be one of {WHIRL_RULES}, got {whirl!r}")
    if whirl == "modal":
        from gfb_casadi.analysis import own_whirl
        if own_whirl.frequency_dependent(bearings):
            return own_whirl.eigen(model, bearings, speed, n_modes)
    m, d, k = system_matrices(model, bearings, speed)
    lam, vec = quadratic_eigen(m, d, k)
    real = np.abs(lam.imag) <= REAL_TOL * np.abs(lam)
    ratio = -lam.real / np.maximum(np.abs(lam), np.finfo(float).tiny)
    critical = (lam.imag > 0) & ~real & (ratio >= OVERDAMPED_RATIO)
    osc = (lam.imag > 0) & ~real & ~critical
    order = np.argsort(lam.imag[osc], kind="stable")
    lam_o = lam[osc][order]
    t = basis(model)
    shapes = vec[:, osc][:, order]
    if t is not None:
        shapes = t @ shapes
    # pairs split before the list is cut, so that an odd n_modes keeps a pure whirl
    shapes = split_degenerate_pairs(lam_o, shapes)[:, :n_modes]
    lam_o = lam_o[:n_modes]
    shapes = normalise_shapes(shapes)
    wd = lam_o.imag
    ff = whirl_fraction(shapes)
    return ModalResult(
        speed=float(speed), eigenvalues=lam_o, damped_frequency=wd,
        log_decrement=-2 * np.pi * lam_o.real / wd,
        damping_ratio=-lam_o.real / np.abs(lam_o),
        forward=ff > 0.5 + WHIRL_TOL, whirl=whirl_of(ff), forward_fraction=ff,
        shapes=shapes, overdamped=np.concatenate([np.sort(lam[real].real)[::-1],
                                                  np.sort_complex(lam[critical])[::-1]]))


# --------------------------------------------------------------------------- unbalance


def unbalance_force(ndof: int, unbalances) -> np.ndarray:
    """Complex force per unit speed squared (ndof,) [kg m] of unbalances
    ``(node, me [kg m], phase [rad])``: F(t) = Re(Omega^2 f exp(i Omega t)), i.e.
    F_x = me Omega^2 cos(Omega t + phase), F_y = me Omega^2 sin(Omega t + phase) (2.4.37)."""
    f = np.zeros(ndof, dtype=complex)
    for node, me, phase in unbalances:
        f[N_DOF_NODE * int(node) + X] += me * np.exp(1j * phase)
        f[N_DOF_NODE * int(node) + Y] += -1j * me * np.exp(1j * phase)
    return f


def unbalance_response(model, bearings: Sequence[BearingCoefficients],
                       speeds: Sequence[float], unbalances) -> np.ndarray:
    """Steady synchronous response (n_speed, ndof_full) complex [m, rad] (2.4.38).

    q(t) = Re(Q exp(i Omega t)), Q = (K' - Omega^2 M + i Omega (C' + Omega G))^-1 F,
    F = Omega^2 f (see unbalance_force). Equivalently Q = X_c - i X_s of (2.4.38).
    Amplitude of x at node j: |Q[:, 4 j]|, phase angle(Q) (lead w.r.t. cos Omega t).
    """
    t = basis(model)
    ndof = model.ndof
    f = unbalance_force(ndof, unbalances)
    if t is not None:
        f = t.T @ f
    out = np.zeros((len(speeds), ndof), dtype=complex)
    for i, s in enumerate(np.asarray(speeds, dtype=float)):
        m, d, k = system_matrices(model, bearings, s)
        q = scipy.linalg.solve(k - s**2 * m + 1j * s * d, s**2 * f)
        out[i] = q if t is None else t @ q
    return out

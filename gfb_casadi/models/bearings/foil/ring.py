"""Deformable bearing ring (thesis 2.3) and the excited static problem (2.3.8)-(2.3.9).

A vertical periodic load ``F = F0 (1 + sin(Omega_ex t))`` squeezes the bearing ring
(Fig 2.3.1); its horizontal and vertical radial displacements are (2.3.4), with the
constant ``4.2e11`` of the thesis read as ``2 E_ring`` (docs/models.md):

    dh(t) = F0 R_o^3 / (4 E I_r) (2 k2^2/pi - k2 + k1/2) (1 + sin(Omega_ex t))
    dv(t) = -F0 R_o^3 / (4 E I_r) (pi k1/4 - 2 k2^2/pi) (1 + sin(Omega_ex t))

``I_r = width t^3 / 12`` (``t = R_o - R_i``), and the ring's radial displacement and rate
at the angle theta (from the rotor's x axis) are (2.3.6):
``q_r = sqrt(((R_i + dh) cos)^2 + ((R_i + dv) sin)^2) - R_i``.

The shape factors ``k1, k2``. (2.3.3) as printed mixes the formulas of Roark's Table 9.2
for a ring of *hollow circular cross-section* (its ``1.33 (1 + 2 nu) R_o / (pi (R_o^2 -
R_i^2))`` has units 1/m, so the result depends on the unit system). The default here,
``kappa="roark"``, is Roark's thin-ring correction for the rectangular section of the ring:
``alpha = I/(A R^2)``, ``beta = F E I / (G A R^2)`` (``F = 6/5``, ``G = E / (2 (1 + nu))``,
``R`` the centroidal radius), ``k1 = 1 - alpha + beta``, ``k2 = 1 - alpha``; with ``k1 = k2
= 1`` the shape ratio is the classical thin-ring ``dv/dh = -(pi/4 - 2/pi)/(2/pi - 1/2)``.
``kappa="thesis"`` evaluates (2.3.3) literally in SI units, for comparison.

In the analysis the ring is given by ``dh_over_clearance``: the factor in front of
``(1 + sin)`` in dh(t), divided by the clearance (so dh(t) runs from 0 to
``2 dh_over_clearance c``); F0 follows.

Excited static problem (2.3.8): at each excitation phase ``phi = Omega_ex t`` the journal
is in equilibrium with the foil base moved by the ring, the top foil quasi-static:
``h0 = 1 + eps sin(theta - theta0) + alpha_f smooth_max(p0 - 1) + q_r/c + eta q_r_dot/(c nu)``,
where the last term is ``alpha_f c_f' gamma q_r_dot_bar`` of (2.3.8) with the foil's
equivalent viscous damping at the whirl frequency ``nu = gamma Omega`` (``gamma c_f' =
eta k_f``, the impedance ``k_f (1 + i eta)`` of the perturbation problem) and (2.3.7)'s
``q_r_dot_bar = q_r_dot / (c nu)``. The ring is not moved by the perturbation.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .static import FoilBearing


class Ring:
    """The bearing ring: radii (m), axial width (m), Young's modulus (Pa), Poisson ratio."""

    def __init__(self, inner_radius, outer_radius, width, youngs_modulus, poisson_ratio=0.3,
                 kappa="roark"):
        if not (np.isfinite(inner_radius) and inner_radius > 0):
            raise ValueError(f"ring inner_radius must be > 0, got {inner_radius}")
        if not (np.isfinite(outer_radius) and outer_radius > inner_radius):
            raise ValueError(f"ring outer_radius must be > inner_radius {inner_radius}, got {outer_radius}")
        for name, v in (("width", width), ("youngs_modulus", youngs_modulus)):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"ring {name} must be > 0, got {v}")
        if not (-1.0 < poisson_ratio < 0.5):
            raise ValueError(f"ring poisson_ratio must be in (-1, 0.5), got {poisson_ratio}")
        if kappa not in ("roark", "thesis"):
            raise ValueError(f"kappa must be 'roark' or 'thesis', got {kappa!r}")
        self.inner_radius, self.outer_radius = float(inner_radius), float(outer_radius)
        self.width, self.youngs_modulus = float(width), float(youngs_modulus)
        self.poisson_ratio, self.kappa = float(poisson_ratio), kappa

    @property
    def second_moment(self):
        """I_r = width t^3 / 12 (m^4), t = R_o - R_i."""
        return self.width * (self.outer_radius - self.inner_radius) ** 3 / 12.0

    def kappas(self):
        """(k1, k2) of (2.3.3), see the module docstring."""
        Ri, Ro, nu = self.inner_radius, self.outer_radius, self.poisson_ratio
        if self.kappa == "thesis":
            k2 = 1 - (Ro ** 4 - Ri ** 4) / (2 * Ri ** 2 * (Ro ** 2 - Ri ** 2))
            return k2 + 1.33 * (1 + 2 * nu) * Ro / (np.pi * (Ro ** 2 - Ri ** 2)), k2
        t, Rc = Ro - Ri, 0.5 * (Ro + Ri)
        alpha = t ** 2 / (12 * Rc ** 2)                 # I / (A R^2), rectangle
        beta = 1.2 * 2 * (1 + nu) * alpha               # F E I / (G A R^2), F = 6/5
        return 1 - alpha + beta, 1 - alpha

    def compliances(self):
        """(dh/F0, dv/F0) in m/N: the factors of (1 + sin) in (2.3.4) per unit F0."""
        k1, k2 = self.kappas()
        s = self.outer_radius ** 3 / (4 * self.youngs_modulus * self.second_moment)
        return s * (2 * k2 ** 2 / np.pi - k2 + k1 / 2), -s * (np.pi * k1 / 4 - 2 * k2 ** 2 / np.pi)

    def force_for(self, dh):
        """F0 (N) that gives the horizontal factor ``dh`` (m) of (2.3.4)."""
        return dh / self.compliances()[0]

    def displacement_sc(self, theta, s, c, dh):
        """q_r (m) and dq_r/dphi (m) of (2.3.6) at angles ``theta`` (n,) rad in terms of
        ``(s, c) = (sin, cos)(Omega_ex t)``: from the explicit time (forced form) or the
        states of the thesis's oscillator (2.5.2). numpy, or CasADi SX when any of ``s``,
        ``c``, ``dh`` is SX (then (n,) SX columns); see :func:`ring_displacement`."""
        ch, cv = self.compliances()
        return ring_displacement(theta, s, c, dh, dh * (cv / ch), self.inner_radius)

    def displacement(self, theta, phase, dh):
        """Radial displacement q_r (m) and its rate per unit Omega_ex, dq_r/dphi (m), (2.3.6),
        at angles ``theta`` (n,) rad and phase ``phi = Omega_ex t`` for the factor ``dh``."""
        ch, cv = self.compliances()
        dv = dh * cv / ch
        Ri, th = self.inner_radius, np.asarray(theta, float)
        a, b = (Ri + dh * (1 + np.sin(phase))) * np.cos(th), (Ri + dv * (1 + np.sin(phase))) * np.sin(th)
        rho = np.hypot(a, b)
        da, db = dh * np.cos(phase) * np.cos(th), dv * np.cos(phase) * np.sin(th)
        # rho - Ri without cancellation (q_r is ~1e-5 of Ri)
        s = 1 + np.sin(phase)
        num = (2 * Ri * dh * s + (dh * s) ** 2) * np.cos(th) ** 2 + \
              (2 * Ri * dv * s + (dv * s) ** 2) * np.sin(th) ** 2
        return num / (rho + Ri), (a * da + b * db) / rho


def ring_displacement(theta, s, c, dh, dv, inner_radius):
    """Radial ring displacement q_r (m) and its rate per unit phase dq_r/dphi (m) of
    (2.3.4)-(2.3.6) with ``dh(t) = dh (1 + s)``, ``dv(t) = dv (1 + s)``, their rates per
    unit phase ``dh c``, ``dv c``, at angles ``theta`` (n,) from the rotor's x axis, for
    ``(s, c) = (sin, cos)(Omega_ex t)``. ``rho - R_i`` is formed without cancellation.
    numpy arrays, or (n,) CasADi SX columns when ``s``, ``c``, ``dh`` or ``dv`` is SX;
    the rate in time is ``Omega_ex dq_r/dphi``."""
    symbolic = any(isinstance(v, (ca.SX, ca.MX)) for v in (s, c, dh, dv))
    th = np.asarray(theta, float).ravel()
    if symbolic:
        ct, st, sqrt = ca.DM(np.cos(th)), ca.DM(np.sin(th)), ca.sqrt
    else:
        ct, st, sqrt = np.cos(th), np.sin(th), np.sqrt
    Ri, S = float(inner_radius), 1 + s
    a, b = (Ri + dh * S) * ct, (Ri + dv * S) * st
    rho = sqrt(a * a + b * b)
    num = (2 * Ri * dh * S + (dh * S) ** 2) * ct ** 2 + (2 * Ri * dv * S + (dv * S) ** 2) * st ** 2
    rate = (a * (dh * c * ct) + b * (dv * c * st)) / rho
    return num / (rho + Ri), rate


@dataclass
class ExcitedResult:
    """Coefficients over one period of ring deformation (thesis normalisation, rotor x/y).

    phase : (n_phase,) rad, ``Omega_ex t``; K, C : (n_phase, 2, 2); eccentricity,
    attitude_angle, success : (n_phase,); mean, amplitude_ratio, harmonic_phase : (2, 2 each
    for K and C) from the first harmonic: ``c(phi) ~ mean + |mean| delta sin(phi + psi)``.
    """
    phase: np.ndarray
    K: np.ndarray
    C: np.ndarray
    eccentricity: np.ndarray
    attitude_angle: np.ndarray
    success: np.ndarray
    force_F0: float
    harmonics: dict


def first_harmonic(values, axis=0):
    """Mean, amplitude ratio delta and phase psi (rad) of samples on a uniform phase grid
    ``phi_k = 2 pi k / n`` along ``axis``: ``v(phi) ~ mean + |mean| delta sin(phi + psi)``."""
    v = np.moveaxis(np.asarray(values, float), axis, 0)
    n = v.shape[0]
    X = np.fft.fft(v, axis=0)
    mean = X[0].real / n
    amp = 2 * np.abs(X[1]) / n
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = amp / np.abs(mean)
    # (2/n) X1 e^{i phi} real part = amp cos(phi + arg X1) = amp sin(phi + arg X1 + pi/2)
    psi = np.angle(X[1]) + np.pi / 2
    return mean, delta, (psi + np.pi) % (2 * np.pi) - np.pi


def excited_coefficients(bearing: FoilBearing, ring: Ring, load_bar, bearing_number,
                         excitation_frequency, dh_over_clearance, n_phase=24,
                         whirl_ratio=1.0) -> ExcitedResult:
    """K, C at ``n_phase`` phases of the ring's deformation, (2.3.8)-(2.3.9).

    excitation_frequency Omega_ex (rad/s); dh_over_clearance: the factor dh/c of (2.3.4)
    (module docstring). Each phase starts Newton from the previous one.
    """
    if int(n_phase) < 3:
        raise ValueError(f"n_phase must be >= 3, got {n_phase}")
    if not (np.isfinite(dh_over_clearance) and dh_over_clearance >= 0):
        raise ValueError(f"dh_over_clearance must be >= 0, got {dh_over_clearance}")
    c = bearing.clearance
    nu = whirl_ratio * float(bearing.speed(bearing_number))
    phases = 2 * np.pi * np.arange(n_phase) / n_phase
    K = np.full((n_phase, 2, 2), np.nan)
    C = np.full((n_phase, 2, 2), np.nan)
    ecc, att, ok = np.full(n_phase, np.nan), np.full(n_phase, np.nan), np.zeros(n_phase, bool)
    guess = None
    dh = dh_over_clearance * c
    for k, phi in enumerate(phases):
        q, dq_dphi = ring.displacement(bearing.grid.theta, phi, dh)
        base = q / c + bearing.loss_factor * excitation_frequency * dq_dphi / (c * nu)
        s = bearing.static(load_bar, bearing_number, base=base, guess=guess)
        if s.success:
            guess = s
        co = bearing.coefficients(load_bar, bearing_number, whirl_ratio, base=base, static=s)
        K[k], C[k], ok[k] = co.K, co.C, co.success
        ecc[k], att[k] = s.eccentricity, s.attitude_angle
    harm = {}
    for name, M in (("K", K), ("C", C)):
        harm[name] = first_harmonic(M, axis=0)
    return ExcitedResult(phases, K, C, ecc, att, ok, ring.force_for(dh), harm)

"""Transient gas foil bearing model, nonlinear approach (thesis 2.1, eqs 2.1.11-2.1.30).

Two discretisations of the same film + foil equations, both as CasADi SX expressions:

* ``model="reduced"``: axial Galerkin reduction (2.1.24)-(2.1.27) with the corrected shape
  function of docs/models.md, ``p - 1 = P(theta, tau) * phi(z)`` on ``z in [0, 1/2]``,
  ``phi(z) = (1 - w)(1 - (2z)^(2i)) + w (1 - (2z)^(2i+2))``, ``i = floor(m_a)``,
  ``w = m_a - i``.  The reduced Reynolds equation (obtained by multiplying (2.1.11) with
  ``phi`` and integrating over ``z``, the axial term by parts) is::

      2 d/dtau[(F1 + F2 P) h] = d/dth[h^3 (F2 + F3 P) dP/dth] - (R/L)^2 h^3 P (G2 + G3 P)
                                - Obar d/dth[(F1 + F2 P) h]

  with the shape integrals ``F_k = int phi^k dz``, ``G_k = int phi^(k-2) phi'^2 dz``
  (:func:`axial_shape_integrals`).  The axial factor is ``(R/L)^2`` (docs/models.md).
* ``model="full"``: the 2-D finite-difference model (2.1.22)-(2.1.23) on the half bearing
  ``z in [0, 1/2]`` (symmetry at ``z = 0``, ambient at ``z = 1/2``), used to check the
  reduction.

Dimensionless variables (thesis 2.1.9-2.1.10): ``tau = Lambda t`` with
``Lambda = p0 c^2 / (6 mu R^2)`` (1/s), ``Obar = Omega / Lambda`` (the bearing number),
``p = p/p0``, ``h = h/c``, ``q = q/c``, journal ``x/c, y/c``, journal velocities
``d(x/c)/dtau``.  Forces: ``F = p0 R L * Fbar`` with (2.1.18)-(2.1.19)
``Fbar_x = -2 int int (p - 1) cos(theta) dtheta dz`` over the half bearing.

Grid: ``theta_k = chi + 2 pi k / n_theta``, ``k = 0..n_theta``; ``p = 1`` at ``k = 0`` and
``k = n_theta`` (foil clamped at ``chi``), where the foil law gives the constant
``q = alpha_f smooth_max(0) = alpha_f d / 2`` (zero to the smoothing width); the states live on the interior
nodes ``k = 1..n_theta-1``.  Full model: ``z_j = j / (2 n_z)``, ``j = 0..n_z`` (``n_z``
intervals on the half length), states at ``j = 0..n_z-1``.

Foil (2.1.12): ``pbar_m = cbar_f dq/dtau + kbar_f q`` with ``kbar_f = 1/alpha_f``
(``alpha_f = p0 / (k_f c)``) and ``pbar_m = smooth_max(2 int_0^1/2 (p - 1) dz)``: the foil is
loaded only by positive gauge pressure (docs/models.md).  The foil damping is an input:
``cbar_f = eta kbar_f / nubar`` is the viscous equivalent of the loss factor at the
frequency ``nubar`` (:meth:`TransientGFB.foil_damping`, synchronous by default).  With
``compliance = 0`` the foil is rigid and has no states.

State layout (``TransientGFB.state_names(prefix)``): pressure first then foil, node-major:
reduced ``[P_1..P_{n-1}, q_1..q_{n-1}]`` (``P`` = mid-plane gauge pressure / p0);
full ``[p_(1,0), p_(1,1), .., p_(1,nz-1), p_(2,0), .., q_1..q_{n-1}]`` (absolute ``p/p0``).

Foil base (thesis 2.5.6-2.5.7, the deformed ring): :meth:`TransientGFB.expressions` and
:attr:`TransientGFB.function_with_base` take ``q_r/c`` (positive outwards) and its rate at
the nodes; the foil states are then the total foil position ``q`` (deflection ``q - q_r``),
``p_m = c_f (q' - q_r') + k_f (q - q_r)``. Without a base the model is unchanged.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np

from gfb_casadi.models.evaluate import NumpyFunction

from .options import (DEFAULT_CLAMP_WIDTH, DEFAULT_COUETTE, DEFAULT_SUBAMBIENT, SCHEMES,
                      SUBAMBIENT)
from .reynolds import ReynoldsGrid, smooth_max, theta_flux


def axial_shape(z, m_a: float):
    """Shape function ``phi(z)`` and ``phi'(z)`` on ``z in [0, 1/2]`` (numpy arrays)."""
    i = int(math.floor(m_a))
    w = m_a - i
    z = np.asarray(z, dtype=float)
    s = 2.0 * z
    phi = (1 - w) * (1 - s ** (2 * i)) + w * (1 - s ** (2 * i + 2))
    dphi = -2.0 * ((1 - w) * 2 * i * s ** (2 * i - 1) + w * (2 * i + 2) * s ** (2 * i + 1))
    return phi, dphi


def axial_shape_integrals(m_a: float) -> dict[str, float]:
    """Exact integrals over ``z in [0, 1/2]`` of the (polynomial) shape function.

    Returns ``F1 = int phi``, ``F2 = int phi^2``, ``F3 = int phi^3``,
    ``G2 = int phi'^2``, ``G3 = int phi phi'^2`` (Gauss-Legendre, exact for the degree).
    """
    if m_a < 1.0:
        raise ValueError(f"axial_shape m_a must be >= 1, got {m_a}")
    n = 3 * int(math.floor(m_a)) + 8
    x, wq = np.polynomial.legendre.leggauss(n)
    z = 0.25 * (x + 1.0)
    wq = 0.25 * wq
    phi, dphi = axial_shape(z, m_a)
    return {"F1": float(wq @ phi), "F2": float(wq @ phi ** 2), "F3": float(wq @ phi ** 3),
            "G2": float(wq @ dphi ** 2), "G3": float(wq @ (phi * dphi ** 2))}


@dataclass(frozen=True)
class TransientGFB:
    """One bump-type foil bearing, transient model. SI inputs, dimensionless model.

    radius, length, clearance (m); foil_start_angle chi (rad); ambient_pressure (Pa);
    viscosity (Pa s); compliance alpha_f = p0/(k_f c) (-); loss_factor eta (-);
    n_theta circumferential intervals; n_z axial intervals on the half length (full
    model only); axial_shape m_a (reduced model only); couette: a scheme of reynolds.SCHEMES ("central", "upwind");
    subambient_forces "discard" | "integrate"; clamp_width d of smooth_max.
    """
    radius: float
    length: float
    clearance: float
    foil_start_angle: float
    ambient_pressure: float
    viscosity: float
    compliance: float = 1.0
    loss_factor: float = 0.1
    n_theta: int = 43
    n_z: int = 12
    model: str = "reduced"
    axial_shape: float = 1.0
    couette: str = DEFAULT_COUETTE
    subambient_forces: str = DEFAULT_SUBAMBIENT
    clamp_width: float = DEFAULT_CLAMP_WIDTH
    foil_model: str = "mean"

    def __post_init__(self):
        if self.model not in ("reduced", "full"):
            raise ValueError(f"model must be 'reduced' or 'full', got {self.model!r}")
        if self.foil_model not in ("mean", "local") or (self.foil_model == "local"
                                                        and self.model != "full"):
            raise ValueError("foil_model must be 'mean', or 'local' with model='full'")
        if self.couette not in SCHEMES:
            raise ValueError(f"couette must be one of {SCHEMES}, got {self.couette!r}")
        if self.subambient_forces not in SUBAMBIENT:
            raise ValueError(f"subambient_forces must be one of {SUBAMBIENT}")

    # ---- scales -------------------------------------------------------------------
    @property
    def time_scale(self) -> float:
        """``Lambda = p0 c^2 / (6 mu R^2)`` (1/s): ``tau = Lambda t``."""
        return self.ambient_pressure * self.clearance ** 2 / (6 * self.viscosity * self.radius ** 2)

    @property
    def force_scale(self) -> float:
        """``p0 R L`` (N): ``F = p0 R L Fbar``."""
        return self.ambient_pressure * self.radius * self.length

    @property
    def kf_bar(self) -> float:
        """Dimensionless bump stiffness ``k_f c / p0 = 1 / alpha_f`` (inf if rigid)."""
        return math.inf if self.compliance == 0 else 1.0 / self.compliance

    def foil_damping(self, frequency_bar):
        """``cbar_f = eta kbar_f / nubar``: loss factor as viscous damping at ``nubar``."""
        return self.loss_factor * self.kf_bar / frequency_bar

    @property
    def rigid_foil(self) -> bool:
        return self.compliance == 0

    # ---- layout -------------------------------------------------------------------
    @property
    def theta(self) -> np.ndarray:
        """(n_theta+1,) node angles, rad, from chi to chi + 2 pi."""
        return self.foil_start_angle + 2 * np.pi * np.arange(self.n_theta + 1) / self.n_theta

    @property
    def n_pressure(self) -> int:
        ni = self.n_theta - 1
        return ni if self.model == "reduced" else ni * self.n_z

    @property
    def n_foil(self) -> int:
        if self.rigid_foil:
            return 0
        return self.n_theta - 1 if self.foil_model == "mean" else (self.n_theta - 1) * self.n_z

    @property
    def n_state(self) -> int:
        return self.n_pressure + self.n_foil

    def state_names(self, prefix: str = "bearing") -> list[str]:
        if self.model == "reduced":
            names = [f"{prefix}.pressure[{k}]" for k in range(1, self.n_theta)]
        else:
            names = [f"{prefix}.pressure[{k},{j}]" for k in range(1, self.n_theta)
                     for j in range(self.n_z)]
        if self.foil_model == "local":
            return names + [f"{prefix}.foil[{k},{j}]" for k in range(1, self.n_theta)
                            for j in range(self.n_z)][:self.n_foil]
        return names + [f"{prefix}.foil[{k}]" for k in range(1, self.n_theta)][:self.n_foil]

    def rest_state(self) -> np.ndarray:
        """(n_state,) ambient pressure, undeflected foil."""
        s = np.zeros(self.n_state)
        if self.model == "full":
            s[:self.n_pressure] = 1.0
        return s

    # ---- model --------------------------------------------------------------------
    def expressions(self, s, journal, omega_bar, cf_bar, base=None, base_rate=None):
        """State rate and force for state ``s`` (SX, n_state), ``journal`` (SX, 4:
        x/c, y/c, d(x/c)/dtau, d(y/c)/dtau), bearing number ``omega_bar`` and foil damping
        ``cf_bar``.  Returns ``(ds/dtau (n_state,), Fbar (2,))``.

        Foil base (thesis 2.5.6-2.5.7): ``base`` (n_theta+1,) ``q_r/c`` at the nodes
        (positive outwards, e.g. the ring's deformation) and ``base_rate`` its
        ``d/dtau``; None is zero (and the expressions are those without a base). The
        foil states are then the total top-foil position ``q`` (so that
        ``h = 1 - x cos - y sin + q``), its deflection from the moved base is
        ``q - q_r`` and the foil law is ``p_m = c_f (q' - q_r') + k_f (q - q_r)``;
        at the clamped ends ``q = q_end + q_r``. A rigid foil sits on the base:
        ``q = q_r``.

        Both models use the finite-volume theta flux of :mod:`gfb_casadi.models.bearings.foil.reynolds`.
        The reduced equation is a 1-D Reynolds equation in ``U = P + F1/F2``:
        ``2 d/dtau(F2 h U) = d/dth[a dU/dth - b U] - (R/L)^2 h^3 P (G2 + G3 P)`` with
        ``a = h^3 (F2 + F3 P)``, ``b = Obar F2 h``, so every Couette scheme of reynolds.py applies.
        """
        n, dth = self.n_theta, 2 * np.pi / self.n_theta
        th = self.theta
        cos, sin = ca.DM(np.cos(th)), ca.DM(np.sin(th))
        xj, yj, vx, vy = journal[0], journal[1], journal[2], journal[3]
        d = self.clamp_width
        pres = s[:self.n_pressure]
        zero = ca.SX.zeros(1)
        # foil at the clamped ends: the foil law with p = p0 there, q = alpha smooth_max(0)
        # (= alpha d/2, i.e. 0 to the smoothing width; docs/models.md "Foil fixed end")
        q_end = 0.0 if self.rigid_foil else self.compliance * float(smooth_max(0.0, d))
        moved = base is not None or base_rate is not None
        qr = (ca.DM.zeros(n + 1) if base is None else base) if moved else None
        qrt = (ca.DM.zeros(n + 1) if base_rate is None else base_rate) if moved else None
        if self.rigid_foil or self.foil_model == "local":
            q = ca.SX.zeros(n + 1)
            if moved and self.rigid_foil:
                q = q + qr
        elif moved:
            q = ca.vertcat(q_end + qr[0], s[self.n_pressure:], q_end + qr[-1])
        else:
            q = ca.vertcat(q_end, s[self.n_pressure:], q_end)
        h = 1 - xj * cos - yj * sin + q                                  # (n+1,)
        ht_geo = -vx * cos - vy * sin                                    # journal part of dh/dtau
        la2 = (self.radius / self.length) ** 2
        if self.model == "reduced":
            I = axial_shape_integrals(self.axial_shape)
            P = ca.vertcat(zero, pres, zero)
            pm = 2 * I["F1"] * P                                         # (2.1.13)
            qt = self._foil_rate(q, pm, cf_bar, d, qr, qrt)
            a = h ** 3 * (I["F2"] + I["F3"] * P)
            flux = theta_flux(a, P + I["F1"] / I["F2"], omega_bar * I["F2"] * h, dth, self.couette)
            div = (flux[1:, :] - flux[:-1, :]) / dth                     # (n-1,)
            Pi, hi = P[1:-1], h[1:-1]
            axial = la2 * hi ** 3 * Pi * (I["G2"] + I["G3"] * Pi)
            ht = ht_geo[1:-1] + qt[1:-1]
            rate = (0.5 * (div - axial) - (I["F1"] + I["F2"] * Pi) * ht) / (I["F2"] * hi)
            clip = (lambda v: smooth_max(v, d)) if self.subambient_forces == "discard" else (lambda v: v)
            gauge = I["F1"] * clip(P)                                   # int_0^1/2 (p-1) dz
        else:
            nz = self.n_z
            grid = ReynoldsGrid(n, nz, self.foil_start_angle, z_lower="symmetry")
            p = grid.field(pres)                                         # (n+1, nz+1)
            wz = np.full(nz + 1, 0.5 / nz)
            wz[[0, -1]] *= 0.5                                           # trapezoid on [0, 1/2]
            if self.foil_model == "mean":                                # q(theta), (2.1.12)-(2.1.13)
                pm = 2 * ((p - 1) @ ca.DM(wz))
                qt = self._foil_rate(q, pm, cf_bar, d, qr, qrt)
                hf = ca.repmat(h, 1, nz + 1)
                htf = ca.repmat(ht_geo + qt, 1, nz + 1)
            else:                                # local stripes q(theta, z), as in foil_bearing.py
                qf = grid.field(s[self.n_pressure:], q_end) if not self.rigid_foil else ca.SX.zeros(n + 1, nz + 1)
                if moved:
                    QR, QRT = ca.repmat(qr, 1, nz + 1), ca.repmat(qrt, 1, nz + 1)
                    edge = ca.DM((~grid.interior_mask()).astype(float))
                    qf = qf + (QR if self.rigid_foil else edge * QR)   # states: total q
                    qt = ((smooth_max(p - 1, d) - self.kf_bar * (qf - QR)) / cf_bar + QRT
                          if not self.rigid_foil else QRT + 0 * qf)
                else:
                    qt = (smooth_max(p - 1, d) - self.kf_bar * qf) / cf_bar if not self.rigid_foil else 0 * qf
                hf = ca.repmat(1 - xj * cos - yj * sin, 1, nz + 1) + qf
                htf = ca.repmat(ht_geo, 1, nz + 1) + qt
            res = grid.reynolds(p, hf, omega_bar, la2, self.couette)    # (n-1, nz)
            pi, hi, hti = p[1:-1, :-1], hf[1:-1, :-1], htf[1:-1, :-1]
            rate = grid.interior((0.5 * res - pi * hti) / hi)
            clip = (lambda v: smooth_max(v, d)) if self.subambient_forces == "discard" else (lambda v: v)
            gauge = clip(p[:, :-1] - 1) @ ca.DM(wz[:-1])                 # ambient edge adds 0
            if self.foil_model == "local" and not self.rigid_foil:
                qt = grid.interior(qt[1:-1, :-1])
            else:
                qt = qt[1:-1] if not self.rigid_foil else qt
            foil_rate = [] if self.rigid_foil else [qt]
            fx = -2 * dth * ca.sum1(gauge[1:-1] * cos[1:-1])
            fy = -2 * dth * ca.sum1(gauge[1:-1] * sin[1:-1])
            return ca.vertcat(rate, *foil_rate), ca.vertcat(fx, fy)
        # forces (2.1.18)-(2.1.19), trapezoid in theta (gauge is ~0 at both ends)
        fx = -2 * dth * ca.sum1(gauge[1:-1] * cos[1:-1])
        fy = -2 * dth * ca.sum1(gauge[1:-1] * sin[1:-1])
        foil_rate = [] if self.rigid_foil else [qt[1:-1]]
        return ca.vertcat(rate, *foil_rate), ca.vertcat(fx, fy)

    def _foil_rate(self, q, pm, cf_bar, d, qr=None, qrt=None):
        """dq/dtau (n_theta+1,) from (2.1.12) with smooth_max loading (0 at the ends);
        with a foil base ``qr``, ``qrt`` (not None) from (2.5.7):
        ``q' = (smooth_max(p_m) - k_f (q - q_r)) / c_f + q_r'``, ``q_r'`` at the ends."""
        n = self.n_theta
        if qr is not None:
            if self.rigid_foil:
                return ca.SX.zeros(n + 1) + qrt
            inner = (smooth_max(pm[1:-1], d) - self.kf_bar * (q[1:-1] - qr[1:-1])) / cf_bar \
                + qrt[1:-1]
            return ca.vertcat(qrt[0], inner, qrt[-1])
        if self.rigid_foil:
            return ca.SX.zeros(n + 1)
        inner = (smooth_max(pm[1:-1], d) - self.kf_bar * q[1:-1]) / cf_bar
        return ca.vertcat(ca.SX.zeros(1), inner, ca.SX.zeros(1))

    @cached_property
    def function(self) -> ca.Function:
        """``bearing(state, journal, omega_bar, foil_damping) -> (state_rate, force)``."""
        s = ca.SX.sym("s", self.n_state)
        j = ca.SX.sym("j", 4)
        ob = ca.SX.sym("omega_bar")
        cf = ca.SX.sym("cf_bar")
        ds, f = self.expressions(s, j, ob, cf)
        return ca.Function("gfb_transient", [s, j, ob, cf], [ds, f],
                           ["state", "journal", "omega_bar", "foil_damping"],
                           ["state_rate", "force"])

    @cached_property
    def function_with_base(self) -> ca.Function:
        """``bearing_base(state, journal, omega_bar, foil_damping, base, base_rate) ->
        (state_rate, force)``: :attr:`function` with the foil base (n_theta+1,) ``q_r/c``
        and its rate ``d(q_r/c)/dtau`` (thesis 2.5.6-2.5.7, see :meth:`expressions`)."""
        s = ca.SX.sym("s", self.n_state)
        j = ca.SX.sym("j", 4)
        ob = ca.SX.sym("omega_bar")
        cf = ca.SX.sym("cf_bar")
        qr = ca.SX.sym("base", self.n_theta + 1)
        qrt = ca.SX.sym("base_rate", self.n_theta + 1)
        ds, f = self.expressions(s, j, ob, cf, qr, qrt)
        return ca.Function("gfb_transient_base", [s, j, ob, cf, qr, qrt], [ds, f],
                           ["state", "journal", "omega_bar", "foil_damping", "base",
                            "base_rate"], ["state_rate", "force"])

    # ---- steady state and linearisation on a prescribed journal --------------------
    @cached_property
    def _steady_function(self) -> ca.Function:
        s, xy = ca.SX.sym("s", self.n_state), ca.SX.sym("xy", 2)
        ob, cf = ca.SX.sym("omega_bar"), ca.SX.sym("cf_bar")
        rate, force = self.expressions(s, ca.vertcat(xy, 0, 0), ob, cf)
        return ca.Function("gfb_steady", [s, xy, ob, cf],
                           [rate, ca.jacobian(rate, s), force, ca.jacobian(force, s),
                            ca.jacobian(rate, xy), ca.jacobian(force, xy)],
                           ["state", "journal_xy", "omega_bar", "foil_damping"],
                           ["rate", "drate_ds", "force", "dforce_ds", "drate_dxy", "dforce_dxy"])

    @cached_property
    def _steady(self) -> NumpyFunction:
        """``_steady_function`` evaluated into numpy arrays (``models.evaluate``)."""
        return NumpyFunction(self._steady_function)

    def _cf(self, omega_bar):
        return self.foil_damping(omega_bar) if not self.rigid_foil else 1.0

    def steady_state(self, journal_xy, omega_bar, s0=None, tol=1e-11, max_iter=100):
        """Steady state on a fixed journal (x/c, y/c): Newton with analytic Jacobian and
        a backtracking line search, falling back to pseudo-transient continuation.
        Returns ``(s (n_state,), Fbar (2,), converged)``."""
        fun, cf = self._steady, self._cf(omega_bar)
        xy = np.asarray(journal_xy, float)[:2]

        def fj(v):
            out = fun.values(v, xy, omega_bar, cf)
            return fun.vector(0, out[0]), fun.dense(1, out[1])

        y = self.rest_state() if s0 is None else np.array(s0, float)
        y, ok = newton_ptc(fj, y, tol=tol, max_iter=max_iter)
        force = fun.vector(2, fun.values(y, xy, omega_bar, cf)[2])
        return y, force, ok

    def static_stiffness(self, s0, journal_xy, omega_bar):
        """dFbar/d(x, y) (2, 2) at a steady state, eliminating the states (implicit
        function theorem): ``dF/dxy - dF/ds (drate/ds)^-1 drate/dxy``."""
        fun = self._steady
        out = fun.values(s0, np.asarray(journal_xy, float)[:2], omega_bar, self._cf(omega_bar))
        A, Cs, B, D = (fun.dense(k, out[k]) for k in (1, 3, 4, 5))
        return D - Cs @ np.linalg.solve(A, B) if A.size else D

    def equilibrium_at_load(self, load_bar_xy, omega_bar, journal0=(0.0, -0.3), tol=1e-10,
                            max_iter=60):
        """Journal position where the bearing force equals ``load_bar_xy`` (Fbar units,
        ``p0 R L``; e.g. ``(0, W/(p0 R L))`` to carry a weight W): Newton on (x, y) with
        the steady state inside and the analytic static stiffness; steps limited to 0.2 c.
        Returns ``(journal_xy (2,), s (n_state,), converged)``."""
        target = np.asarray(load_bar_xy, float)
        xy = np.array(journal0, float)
        s, F, ok = self.steady_state(xy, omega_bar)
        for _ in range(max_iter):
            r = F - target
            if ok and np.max(np.abs(r)) < tol * max(1.0, np.abs(target).max()):
                return xy, s, True
            step = -np.linalg.solve(self.static_stiffness(s, xy, omega_bar), r)
            step *= min(1.0, 0.2 / max(np.linalg.norm(step), 1e-300))
            while True:
                xn = xy + step
                if np.linalg.norm(xn) < 0.98:
                    sn, Fn, okn = self.steady_state(xn, omega_bar, s)
                    if okn:
                        break
                step *= 0.5
                if np.linalg.norm(step) < 1e-12:
                    return xy, s, False
            xy, s, F, ok = xn, sn, Fn, okn
        return xy, s, False

    def linearisation(self, s0, journal, omega_bar, cf_bar):
        """Matrices ``A (n_s,n_s), B (n_s,4), C (2,n_s), D (2,4)`` of the bearing about
        ``(s0, journal)``: ``ds = A ds + B du``, ``dF = C ds + D du``, ``u = journal``."""
        s = ca.SX.sym("s", self.n_state)
        j = ca.SX.sym("j", 4)
        ds, f = self.expressions(s, j, omega_bar, cf_bar)
        fun = ca.Function("lin", [s, j], [ca.jacobian(ds, s), ca.jacobian(ds, j),
                                         ca.jacobian(f, s), ca.jacobian(f, j)])
        return tuple(np.asarray(m.full()) for m in fun(s0, journal))

    def impedance(self, s0, journal, omega_bar, cf_bar, whirl_bar):
        """Dimensionless complex impedance ``H (2,2)``: ``dFbar = H [dx, dy]/c`` for journal
        motion ``dx e^(i nubar tau)``; ``Z = C (i nubar I - A)^-1 B + D`` on ``u = (x, y, x', y')``."""
        A, B, C, D = self.linearisation(s0, journal, omega_bar, cf_bar)
        iw = 1j * whirl_bar
        Z = C @ np.linalg.solve(iw * np.eye(A.shape[0]) - A, B) + D if A.size else D.astype(complex)
        return Z[:, :2] + iw * Z[:, 2:]


def newton_ptc(fun_jac, y0, tol=1e-11, max_iter=100, dt0=1e-2):
    """Solve ``f(y) = 0``; ``fun_jac(y) -> (f, J)`` (numpy).  Newton with backtracking;
    when a step fails, pseudo-transient continuation ``(I/dt - J) dy = f`` with growing
    ``dt``.  Returns ``(y, converged)``."""
    y = np.array(y0, dtype=float)
    f, J = fun_jac(y)
    f = np.ravel(f)
    dt = dt0
    for _ in range(max_iter):
        nf = np.linalg.norm(f, np.inf)
        if nf < tol:
            return y, True
        try:
            dy = np.linalg.solve(J, -f)
            ok = np.all(np.isfinite(dy))
        except np.linalg.LinAlgError:
            ok = False
        if ok:
            for a in (1.0, 0.5, 0.25, 0.125):
                yn = y + a * dy
                fn, Jn = fun_jac(yn)
                fn = np.ravel(fn)
                if np.all(np.isfinite(fn)) and np.linalg.norm(fn, np.inf) < (1 - 1e-4 * a) * nf:
                    y, f, J = yn, fn, Jn
                    break
            else:
                ok = False
        if not ok:                                   # pseudo-transient step
            dy = np.linalg.solve(np.eye(y.size) / dt - J, f)
            yn = y + dy
            fn, Jn = fun_jac(yn)
            fn = np.ravel(fn)
            if np.all(np.isfinite(fn)):
                y, f, J = yn, fn, Jn
                dt *= 2.0
            else:
                dt *= 0.25
    return y, bool(np.linalg.norm(f, np.inf) < tol)

"""Gas foil bearing, linear approach (thesis 2.2): static equilibrium under load and the
8 dynamic coefficients from the linearisation of the same discrete residual.

Normalisations (thesis 2.2, docs/models.md): ``p = p/p0``, ``h = h/c``, ``z = z/L_b``,
bearing number ``Lambda = 6 mu Omega R^2 / (p0 c^2)``, whirl ratio ``gamma = nu / Omega``,
load ``W_bar = W / (p0 R^2)``, ``K_bar = K c / (p0 R^2)``, ``C_bar = C c Omega / (p0 R^2)``,
compliance ``alpha_f = p0 / (k_f c) = 1 / k_bar_f`` (k_f: pressure per deflection, N/m^3),
loss factor ``eta``: the foil damping is viscous, ``c_f = eta k_f / Omega`` (the loss factor
at synchronous whirl), so the foil impedance at whirl ratio ``gamma`` is
``k_f (1 + i eta gamma)``, the same foil as the transient model's (docs/models.md).

Geometry. ``theta`` is the angle from the rotor's horizontal x axis towards its vertical
y axis (up); the foil runs from ``chi`` to ``chi + 2 pi``. The thesis's bearing frame of
Fig 2.2.1 has ``X = -y`` (along the load, downwards) and ``Y = x``; the film is

    h = 1 + X sin(theta) - Y cos(theta) + q + q_base,        X0 = eps cos(theta0),
                                                               Y0 = eps sin(theta0)

so that at equilibrium ``h0 = 1 + eps sin(theta - theta0) + q0`` (thesis (2.2.15)); the
attitude angle ``theta0`` is measured from the load line (downwards) towards +x. The top
foil deflects locally, ``q = alpha_f smooth_max(p - 1, d)`` (foil loaded only by positive
gauge pressure; lifts off the bumps otherwise), which also gives ``q = 0`` (to ``d/2``) at
the fixed end where ``p = 1``. ``q_base(theta)`` is a prescribed foil-base displacement
(the deformable ring of thesis 2.3, see ``ring.py``), zero by default.

Forces on the journal (per bearing, dimensionless, bearing frame):
``F_X = (L/R) sum w f(p - 1) sin(theta)``, ``F_Y = -(L/R) sum w f(p - 1) cos(theta)``, with
``f = smooth_max`` (``subambient_forces="discard"``, thesis/Heshmat) or ``f(x) = x``
(``"integrate"``). Load equations (2.2.18)-(2.2.19): ``F_X = -W_bar``, ``F_Y = 0``.

Unknowns of the static problem: the pressure at the unknown nodes (grid interior, see
``reynolds.ReynoldsGrid``), ``eps`` and ``theta0``; ``h0`` is eliminated through the foil
law. Newton on the CasADi residual with its exact sparse Jacobian (``splu``).

Coefficients: for a journal whirl ``X = X0 + dX exp(i tau)``, ``tau = nu t``, the
linearised discrete residual gives the complex system
``(R_p + R_h S + i (R_pd + R_hd S)) p1 = -(R_h + i R_hd) g`` with ``S`` the foil response
``alpha_f smooth_max'(p0 - 1) / (1 + i eta)`` and ``g = sin(theta)`` (X) or ``-cos(theta)``
(Y); the impedance ``Z = -dF/dX = K_bar + i gamma C_bar``. Results are returned in the
rotor axes x (horizontal), y (vertical, up) by (2.2.44)-(2.2.45): ``K_rot = T K T^T``,
``T = [[0, 1], [-1, 0]]``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import scipy.sparse.linalg as spla

from gfb_casadi.models.evaluate import NumpyFunction

from .options import (DEFAULT_CLAMP_WIDTH, DEFAULT_COUETTE, DEFAULT_SUBAMBIENT, FOIL_MODELS,
                      SCHEMES, SUBAMBIENT)
from .reynolds import ReynoldsGrid, smooth_max, smooth_max_slope

T_ROT = np.array([[0.0, 1.0], [-1.0, 0.0]])   # (2.2.44): rotor (x, y) <- bearing (X, Y)


@dataclass
class StaticSolution:
    """Static equilibrium of the journal (dimensionless unless stated).

    eccentricity : eps = e / c; attitude_angle : theta0 (rad) of (2.2.15), from the load
    line (down) towards +x. pressure, film : (n_theta + 1, n_z + 1) p/p0 and h/c on the grid
    nodes ``theta`` (n_theta + 1,) rad and ``z`` (n_z + 1,) = z/L_b. forces : (2,) bearing
    force on the journal in rotor (x, y), / (p0 R^2). journal : (2,) journal centre in
    rotor (x, y), / c. iterations, residual_norm (inf-norm of the discrete residual).
    """
    success: bool
    eccentricity: float
    attitude_angle: float
    pressure: np.ndarray
    film: np.ndarray
    message: str
    load_bar: float = float("nan")
    bearing_number: float = float("nan")
    forces: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    journal: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    iterations: int = 0
    residual_norm: float = float("nan")
    theta: np.ndarray | None = None
    z: np.ndarray | None = None
    unknowns: np.ndarray | None = field(default=None, repr=False)


@dataclass
class Coefficients:
    """Dynamic coefficients, thesis normalisation, rotor x/y axes.

    K : (2, 2) ``K c / (p0 R^2)``; C : (2, 2) ``C c Omega / (p0 R^2)``; row = force
    component, column = displacement (velocity) component; the bearing force on the
    journal is ``-K [x, y] - C [x', y']``. static : the equilibrium used.
    """
    success: bool
    K: np.ndarray
    C: np.ndarray
    static: StaticSolution
    whirl_ratio: float
    message: str = ""


class FoilBearing:
    """Bump-type gas foil bearing, linear approach (thesis 2.2), in SI inputs.

    radius, length, clearance (m); foil_start_angle chi (rad); ambient_pressure (Pa);
    viscosity (Pa s); compliance alpha_f = p0/(k_f c) >= 0; loss_factor eta >= 0;
    n_theta intervals around the foil, n_z intervals over the bearing length;
    couette: "central" (2nd order, default) or "upwind" (thesis, 1st order);
    subambient_forces: "discard" (thesis) or "integrate"; clamp_width d > 0 (5e-4: halving
    it changes the coefficients by < 1e-3 relative; from 1e-3 they change by 1.2e-3);
    foil_model: "local" (thesis 2.2: each (theta, z) strip deflects under its own pressure,
    so the foil is undeflected at the axial edges where p = 1, which bounds eps < 1) or
    "axial_mean" (thesis 2.1.7, as in the transient model: the strip at theta deflects
    under the axial mean ``p_m = int (p - 1) dz``, uniform along z).
    """

    def __init__(self, radius, length, clearance, foil_start_angle, ambient_pressure,
                 viscosity, compliance, loss_factor, n_theta, n_z, couette=DEFAULT_COUETTE,
                 subambient_forces=DEFAULT_SUBAMBIENT, clamp_width=DEFAULT_CLAMP_WIDTH,
                 foil_model="local"):
        for name, val in (("radius", radius), ("length", length), ("clearance", clearance),
                          ("ambient_pressure", ambient_pressure), ("viscosity", viscosity),
                          ("clamp_width", clamp_width)):
            if not np.isfinite(val) or val <= 0:
                raise ValueError(f"{name} must be > 0, got {val}")
        if clearance >= radius:
            raise ValueError(f"clearance {clearance} m must be much smaller than the radius {radius} m")
        if not np.isfinite(compliance) or compliance < 0:
            raise ValueError(f"compliance alpha_f must be >= 0, got {compliance}")
        if not np.isfinite(loss_factor) or loss_factor < 0:
            raise ValueError(f"loss_factor must be >= 0, got {loss_factor}")
        if couette not in SCHEMES:
            raise ValueError(f"couette must be one of {SCHEMES}, got {couette!r}")
        if subambient_forces not in SUBAMBIENT:
            raise ValueError(f"subambient_forces must be 'discard' or 'integrate', got {subambient_forces!r}")
        if foil_model not in FOIL_MODELS:
            raise ValueError(f"foil_model must be 'local' or 'axial_mean', got {foil_model!r}")
        if int(n_theta) < 12 or int(n_z) < 4:
            raise ValueError(f"mesh too coarse: n_theta = {n_theta} (need >= 12), n_z = {n_z} (need >= 4)")
        self.radius, self.length, self.clearance = float(radius), float(length), float(clearance)
        self.foil_start_angle = float(foil_start_angle)
        self.ambient_pressure, self.viscosity = float(ambient_pressure), float(viscosity)
        self.compliance, self.loss_factor = float(compliance), float(loss_factor)
        self.couette, self.subambient_forces = couette, subambient_forces
        self.clamp_width, self.foil_model = float(clamp_width), foil_model
        self.grid = ReynoldsGrid(n_theta, n_z, self.foil_start_angle, "dirichlet")
        self.axial_factor = (self.radius / self.length) ** 2
        self._functions = None
        self._numeric_functions = None

    # --- scales ---------------------------------------------------------------------------
    def bearing_number(self, speed):
        """Lambda = 6 mu Omega R^2 / (p0 c^2) for the journal speed Omega (rad/s)."""
        return 6 * self.viscosity * np.asarray(speed) * self.radius ** 2 / (
            self.ambient_pressure * self.clearance ** 2)

    def speed(self, bearing_number):
        """Journal speed (rad/s) of a bearing number."""
        return np.asarray(bearing_number) * self.ambient_pressure * self.clearance ** 2 / (
            6 * self.viscosity * self.radius ** 2)

    @property
    def force_scale(self):
        """p0 R^2 (N): W = W_bar * force_scale."""
        return self.ambient_pressure * self.radius ** 2

    def to_si(self, K_bar, C_bar, speed):
        """(K N/m, C N s/m) from the thesis-normalised coefficients at ``speed`` (rad/s)."""
        s = self.force_scale / self.clearance
        return np.asarray(K_bar) * s, np.asarray(C_bar) * s / speed

    def with_compliance(self, compliance):
        """A copy of this bearing with another compliance alpha_f."""
        return FoilBearing(self.radius, self.length, self.clearance, self.foil_start_angle,
                           self.ambient_pressure, self.viscosity, compliance,
                           self.loss_factor, self.grid.n_theta, self.grid.n_z, self.couette,
                           self.subambient_forces, self.clamp_width, self.foil_model)

    # --- CasADi functions -----------------------------------------------------------------
    def _force_kernel(self, x):
        return smooth_max(x, self.clamp_width) if self.subambient_forces == "discard" else x

    def _foil(self, P, alpha):
        """Top-foil deflection q / c at the nodes (n_theta + 1, n_z + 1) for the nodal
        pressure P: ``alpha smooth_max(p - 1)`` (local) or of the axial mean (axial_mean)."""
        g = self.grid
        if self.foil_model == "local":
            return alpha * smooth_max(P - 1, self.clamp_width)
        wz = np.full(g.n_z + 1, g.dz)
        wz[[0, -1]] *= 0.5                               # trapezoid, sum = 1 (z = z / L_b)
        pm = ca.mtimes(P - 1, ca.DM(wz))                  # (n_theta + 1, 1)
        return ca.repmat(alpha * smooth_max(pm, self.clamp_width), 1, g.n_z + 1)

    def _build(self):
        """Build the CasADi residual functions once per bearing (grid and options)."""
        g = self.grid
        n = g.n_interior
        th = ca.DM(np.repeat(g.theta[:, None], g.n_z + 1, axis=1))
        sin_t, cos_t = ca.sin(th), ca.cos(th)
        pi_ = ca.SX.sym("p", n)
        eps, th0 = ca.SX.sym("eps"), ca.SX.sym("theta0")
        lam, load, alpha = ca.SX.sym("bearing_number"), ca.SX.sym("load"), ca.SX.sym("compliance")
        base = ca.SX.sym("base", g.n_theta + 1)
        P = g.field(pi_)
        Bm = ca.repmat(base, 1, g.n_z + 1)
        Q = self._foil(P, alpha)
        H = 1 + eps * ca.sin(th - th0) + Bm + Q
        res = g.interior(g.reynolds(P, H, lam, self.axial_factor, self.couette))
        # Dirichlet (ambient) nodes carry no load: leaving them out avoids integrating
        # smooth_max(0) = d/2 there (a bias of ~5e-4 in W_bar), as the transient model does.
        unknown = np.zeros(g.shape)
        unknown[1:-1, g.j_first:-1] = 1.0
        fk = self._force_kernel(P - 1) * ca.DM(unknown)
        lr = self.length / self.radius
        fx = lr * g.integrate(fk * sin_t)            # bearing frame X (down), (2.2.18)
        fy = -lr * g.integrate(fk * cos_t)           # bearing frame Y (= rotor x)
        G = ca.vertcat(res, fx + load, fy)
        u = ca.vertcat(pi_, eps, th0)
        ins = [pi_, eps, th0, lam, load, alpha, base]
        names = ["p", "eps", "theta0", "bearing_number", "load", "compliance", "base"]
        static = ca.Function("gfb_static_residual", ins, [G, H], names, ["residual", "film"])
        # the dense load rows apart from the sparse Reynolds rows: CasADi's colouring of the
        # mixed pattern is quadratic in the size, the two blocks are linear.
        J = ca.vertcat(ca.jacobian(res, u), ca.jacobian(ca.vertcat(fx, fy), u))
        jac = ca.Function("gfb_static_jacobian", ins, [J], names, ["jacobian"])
        # Reynolds residual with the film and the time derivatives as free inputs: its
        # Jacobians are the perturbation operators (2.2.26)-(2.2.33) of the same residual.
        hn = ca.SX.sym("h", (g.n_theta + 1) * (g.n_z + 1))
        pd, hd = ca.SX.sym("p_dot", n), ca.SX.sym("h_dot", hn.numel())
        sig = ca.SX.sym("sigma")
        Hf = ca.reshape(hn, g.n_z + 1, g.n_theta + 1).T
        Hdf = ca.reshape(hd, g.n_z + 1, g.n_theta + 1).T
        Pdf = g.field(pd, 0.0)
        sq = (Pdf * Hf + P * Hdf)[1:-1, g.j_first:-1]
        rr = g.interior(g.reynolds(P, Hf, lam, self.axial_factor, self.couette) - sig * sq)
        lin = ca.Function(
            "gfb_linearisation", [pi_, hn, pd, hd, lam, sig],
            [ca.jacobian(rr, pi_), ca.jacobian(rr, hn), ca.jacobian(rr, pd), ca.jacobian(rr, hd)],
            ["p", "h", "p_dot", "h_dot", "bearing_number", "sigma"], ["dr_dp", "dr_dh", "dr_dpdot", "dr_dhdot"])
        # dr/d(p_dot), dr/d(h_dot) do not depend on p_dot, h_dot (linear): evaluate at 0.
        foil = ca.Function("gfb_foil_jacobian", [pi_, alpha], [ca.jacobian(ca.vec(Q.T), pi_)],
                           ["p", "compliance"], ["dq_dp"])   # nodes row-major, like h
        self._functions = dict(static=static, jac=jac, lin=lin, foil=foil)
        return self._functions

    @property
    def functions(self):
        """dict of the CasADi Functions: ``static`` (p, eps, theta0, bearing_number, load,
        compliance, base) -> (residual, film); ``jac`` -> exact Jacobian w.r.t.
        (p, eps, theta0); ``lin`` (p, h, p_dot, h_dot, bearing_number, sigma) -> Jacobians
        of the Reynolds residual with the squeeze term ``-sigma (h p_dot + p h_dot)``."""
        return self._functions or self._build()

    # --- static problem -------------------------------------------------------------------
    def _base(self, base):
        nb = self.grid.n_theta + 1
        if base is None:
            return np.zeros(nb)
        base = np.asarray(base, float).reshape(-1)
        if base.shape != (nb,):
            raise ValueError(f"base displacement must have shape ({nb},), got {base.shape}")
        return base

    @property
    def _numeric(self) -> dict:
        """The static residual and Jacobian evaluated into numpy arrays
        (``models.evaluate``), made once with the functions."""
        if self._numeric_functions is None:
            f = self.functions
            self._numeric_functions = {k: NumpyFunction(f[k]) for k in ("static", "jac")}
        return self._numeric_functions

    def _evaluate(self, u, lam, load, base):
        f = self._numeric["static"]
        G, H = f.values(u[:-2], u[-2], u[-1], lam, load, self.compliance, base)
        return f.vector(0, G), f.dense(1, H)

    def _jacobian(self, u, lam, load, base):
        f = self._numeric["jac"]
        return f.csc(0, f.values(u[:-2], u[-2], u[-1], lam, load, self.compliance, base)[0])

    def _newton(self, u, lam, load, base, fixed_position, tol, max_iter):
        """Damped Newton; returns (u, success, iterations, residual_norm, message)."""
        n = self.grid.n_interior
        G, H = self._evaluate(u, lam, load, base)
        rows = slice(0, n) if fixed_position else slice(None)
        norm = np.max(np.abs(G[rows]))
        for it in range(1, max_iter + 1):
            J = self._jacobian(u, lam, load, base)
            if fixed_position:
                J = J[:n, :n]
            try:
                du = -spla.splu(J.tocsc(), permc_spec="COLAMD").solve(G[rows])
            except RuntimeError as err:
                return u, False, it, norm, f"singular Jacobian ({err})"
            if fixed_position:
                du = np.concatenate([du, [0.0, 0.0]])
            step = 1.0
            while step > 1e-4:
                un = u + step * du
                Gn, Hn = self._evaluate(un, lam, load, base)
                nn = np.max(np.abs(Gn[rows]))
                if self._admissible(un, Gn, Hn, base) and \
                        (nn < (1 - 1e-4 * step) * norm or nn < tol):
                    break
                step *= 0.5
            else:
                return u, False, it, norm, "line search failed (no decrease of the residual)"
            u, G, norm = un, Gn, nn
            if norm < tol and step * np.max(np.abs(du)) < 1e-6:
                return u, True, it, norm, "converged"
            if norm < tol * 1e-3:
                return u, True, it, norm, "converged"
        return u, False, max_iter, norm, f"no convergence in {max_iter} Newton iterations"

    def _admissible(self, u, G, H, base):
        """Finite residual, positive pressure and a film open everywhere: at the nodes, and
        between them for a rigid foil (min of 1 + eps sin + base is 1 - |eps| + min base)."""
        n = self.grid.n_interior
        ok = np.all(np.isfinite(G)) and np.min(H) > 0 and np.min(u[:n]) > 0
        if self.compliance == 0.0:
            ok = ok and 1 - abs(u[-2]) + np.min(base) > 0
        return bool(ok)

    def _initial_guess(self, lam, load, base):
        """Linear response around the centred journal (p = 1, eps = 0): solve for the
        journal position (X0, Y0) that carries the load with the linearised forces."""
        g = self.grid
        p1 = np.ones(g.n_interior)
        u0 = np.concatenate([p1, [0.0, 0.0]])
        _, H = self._evaluate(u0, lam, 0.0, base)
        Z, dp = self._impedance(p1, H, lam, 0.0, static=True)
        XY = np.linalg.solve(Z.real, np.array([load, 0.0]))  # -Z XY = F = (-W, 0)
        eps = float(np.hypot(*XY))
        scale = min(1.0, 0.6 / eps) if eps > 0 else 1.0
        p = 1 + scale * (dp @ XY).real
        p = np.maximum(p, 0.2)
        return np.concatenate([p, [scale * eps, np.arctan2(XY[1], XY[0])]])

    def _pack(self, u, ok, it, norm, msg, lam, load, base):
        g = self.grid
        G, H = self._evaluate(u, lam, 0.0, base)
        eps, th0 = float(u[-2]), float(u[-1])
        if eps < 0:
            eps, th0 = -eps, th0 + np.pi
        th0 = float((th0 + np.pi) % (2 * np.pi) - np.pi)
        fX, fY = G[-2], G[-1]          # load = 0 above: the forces themselves
        X0, Y0 = eps * np.cos(th0), eps * np.sin(th0)
        return StaticSolution(
            success=bool(ok), eccentricity=eps, attitude_angle=th0,
            pressure=g.field_np(u[:-2]), film=H, message=msg, load_bar=float(load),
            bearing_number=float(lam), forces=T_ROT @ np.array([fX, fY]),
            journal=T_ROT @ np.array([X0, Y0]), iterations=it, residual_norm=float(norm),
            theta=g.theta.copy(), z=g.z.copy(), unknowns=u.copy())

    def static(self, load_bar, bearing_number, base=None, guess=None, tol=1e-10,
               max_iter=40) -> StaticSolution:
        """Equilibrium under the vertical load ``load_bar = W / (p0 R^2) >= 0`` (downwards) at
        ``bearing_number``; thesis (2.2.14)-(2.2.19) (and (2.3.9) with a ring ``base``,
        (n_theta + 1,) foil-base displacement / c). ``guess``: a previous StaticSolution.
        Never raises on non-convergence: see ``success`` and ``message``."""
        lam, load = self._check_operating(bearing_number, load_bar)
        base = self._base(base)
        if load == 0.0 and not np.any(base):
            # unloaded: the centred journal with p = 1 solves (2.2.14)-(2.2.19) exactly
            u = np.concatenate([np.ones(self.grid.n_interior), [0.0, 0.0]])
            G, _ = self._evaluate(u, lam, 0.0, base)
            return self._pack(u, True, 0, np.max(np.abs(G)), "unloaded: centred journal",
                              lam, load, base)
        if guess is not None and guess.unknowns is not None:
            u0 = guess.unknowns.copy()
        else:
            u0 = self._initial_guess(lam, load, base)
        u, ok, it, norm, msg = self._newton(u0, lam, load, base, False, tol, max_iter)
        total = it
        if not ok:   # load continuation from a light load
            u = self._initial_guess(lam, 0.1 * load, base)
            frac, dfrac = 0.1, 0.15
            while frac < 1.0 and dfrac > 1e-3:
                target = min(1.0, frac + dfrac)
                un, ok_s, it, norm_s, msg_s = self._newton(u, lam, target * load, base,
                                                           False, tol, max_iter)
                total += it
                if ok_s:
                    u, frac, dfrac = un, target, dfrac * 1.5
                else:
                    dfrac *= 0.5
            if frac >= 1.0:
                ok, norm, msg = True, norm_s, "converged (load continuation)"
            else:
                ok, norm = False, norm_s
                H = self._evaluate(u, lam, load, base)[1]
                j = np.unravel_index(np.argmin(H), H.shape)[1]
                where = ""
                if self.foil_model == "local" and j in (0, self.grid.n_z):
                    where = (" at the bearing edges, where the local foil is undeflected "
                             "(p = p0), so eps cannot exceed 1; foil_model 'axial_mean' "
                             "lets it")
                msg = (f"static solve failed at W_bar = {load:g}, Lambda = {lam:g}: reached "
                       f"{frac * load:.4g} only (eps = {abs(u[-2]):.3g}, min film "
                       f"{np.min(H):.3g} c{where}); the bearing cannot carry this load "
                       f"or the mesh is too coarse ({msg_s})")
        return self._pack(u, ok, total, norm, msg, lam, load, base)

    def solve_position(self, eccentricity, attitude_angle, bearing_number, base=None,
                       tol=1e-10, max_iter=40) -> StaticSolution:
        """Pressure and forces with the journal held at (eps, theta0) of (2.2.15)
        (no load equations); ``forces`` are the bearing forces on the journal."""
        lam, _ = self._check_operating(bearing_number, 1.0)
        base = self._base(base)
        u0 = np.concatenate([np.ones(self.grid.n_interior), [eccentricity, attitude_angle]])
        u, ok, it, norm, msg = self._newton(u0, lam, 0.0, base, True, tol, max_iter)
        sol = self._pack(u, ok, it, norm, msg, lam, float("nan"), base)
        sol.eccentricity, sol.attitude_angle = float(eccentricity), float(attitude_angle)
        return sol

    def _check_operating(self, bearing_number, load_bar):
        lam, load = float(bearing_number), float(load_bar)
        if not np.isfinite(lam) or lam <= 0:
            raise ValueError(f"bearing number must be > 0, got {bearing_number}")
        if not np.isfinite(load) or load < 0:
            raise ValueError(f"load W_bar must be >= 0 (a downward load), got {load_bar}")
        return lam, load

    # --- perturbation problem -------------------------------------------------------------
    def _impedance(self, p_int, H, lam, whirl_ratio, static=False):
        """Complex impedance Z (2, 2) in the bearing frame, ``Z = -dF/d(X, Y)``, and the
        pressure perturbations dp (n_interior, 2) per unit X and Y amplitude.

        static=True: zero frequency, real foil stiffness (the static-force derivative)."""
        g = self.grid
        sigma = 2 * lam * whirl_ratio
        R_p, R_h, R_pd, R_hd = (m.sparse().tocsc() for m in
                                self.functions["lin"](p_int, H.reshape(-1), 0.0, 0.0, lam, sigma))
        P = g.field_np(p_int)
        # foil: dq = (dq/dp) dp / (1 + i eta gamma), dq/dp from the same CasADi foil law:
        # viscous foil damping c_f = eta k_f / Omega (one foil model with the transient's)
        eta = 0.0 if static else self.loss_factor
        S = self.functions["foil"](p_int, self.compliance).sparse().tocsc() / (
            1 + 1j * eta * whirl_ratio)
        A = (R_p + R_h @ S + 1j * (R_pd + R_hd @ S)).tocsc()
        th = np.repeat(g.theta[:, None], g.n_z + 1, axis=1).reshape(-1)
        gX, gY = np.sin(th), -np.cos(th)
        rhs = -np.column_stack([(R_h + 1j * R_hd) @ gX, (R_h + 1j * R_hd) @ gY])
        dp = spla.splu(A, permc_spec="COLAMD").solve(rhs.astype(complex))
        fk_slope = smooth_max_slope(g.interior_np(P) - 1, self.clamp_width) \
            if self.subambient_forces == "discard" else np.ones(g.n_interior)
        w = g.interior_np(g.weights) * fk_slope * self.length / self.radius
        ths = g.interior_np(np.repeat(g.theta[:, None], g.n_z + 1, axis=1))
        dF = np.vstack([(w * np.sin(ths)) @ dp, -(w * np.cos(ths)) @ dp])   # (force, motion)
        return -dF, dp

    def coefficients(self, load_bar, bearing_number, whirl_ratio=1.0, base=None,
                     static: StaticSolution | None = None) -> Coefficients:
        """The 4 stiffness and 4 damping coefficients (thesis (2.2.42)-(2.2.45)), rotor
        x/y axes, thesis normalisation, at whirl ratio ``gamma = nu / Omega > 0``."""
        if not np.isfinite(whirl_ratio) or whirl_ratio <= 0:
            raise ValueError(f"whirl_ratio must be > 0, got {whirl_ratio}")
        if static is None:
            static = self.static(load_bar, bearing_number, base=base)
        nan = np.full((2, 2), np.nan)
        if not static.success:
            return Coefficients(False, nan, nan, static, whirl_ratio,
                                "no static equilibrium: " + static.message)
        Z, _ = self._impedance(static.unknowns[:-2], static.film, static.bearing_number,
                               whirl_ratio)
        Zr = T_ROT @ Z @ T_ROT.T
        return Coefficients(True, Zr.real, Zr.imag / whirl_ratio, static, whirl_ratio, "ok")

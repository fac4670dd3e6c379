"""The stability boundary in (excitation frequency, rotor speed), traced directly.

Neimark-Sacker (and other) stability-loss points of the periodic orbit form a curve
``g(Omega_ex, Omega) = rho - 1 = 0`` in the plane of the two parameters, with
``rho`` the largest modulus of the non-trivial Floquet multipliers of the orbit at fixed
parameters (the engine's collocation Floquet multipliers, ``periodic_branch.growth``).
This module continues that curve by pseudo-arclength in the plane: tangent
perpendicular to grad g (central differences), predictor along it, Newton corrector on
``[g(x) = 0, t . (x - x_pred) = 0]``, step halved on failure and grown after fast
corrections. Unlike a sweep of one-parameter branches it follows the boundary through
folds (several threshold speeds at one excitation frequency). Where two different
multipliers take turns as the largest, g has a kink and the curve a corner; the
corrector still converges there with smaller steps; if it lands back on the part
already traced, tracing stops ("retraced"). Narrow instability tongues that do not touch
the traced component (other resonances) are not visited: compare with the sweep.

This is a continuation of the codimension-one test function, not a minimally augmented
collocation system: each evaluation of g is one periodic orbit and its multipliers.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gfb_casadi.continuation import solve_periodic

from .branch import growth


@dataclass
class BoundaryCurve:
    """excitation_frequency, speed: (n,) rad/s along the curve; angle: (n,) rad, the
    argument of the critical multiplier (0 < angle < pi: Neimark-Sacker; 0 or pi: real);
    stop_reason; evaluations: number of orbit solves."""
    excitation_frequency: np.ndarray
    speed: np.ndarray
    angle: np.ndarray
    stop_reason: str
    evaluations: int = 0
    residual: np.ndarray = field(default_factory=lambda: np.zeros(0))


class _G:
    """g(x) = rho - 1 at x = (Omega_ex, Omega), counting evaluations."""

    def __init__(self, prob, model, form, delta, ntst, ncol):
        self.args = (prob, model, form)
        self.delta, self.ntst, self.ncol = delta, ntst, ncol
        self.count = 0

    def __call__(self, x):
        self.count += 1
        prob, model, form = self.args
        return growth(prob, model, form, float(x[1]), float(x[0]), self.delta,
                      self.ntst, self.ncol)

    def grad(self, x, h):
        e = np.eye(2) * h
        return np.array([(self(x + e[i]) - self(x - e[i])) / (2 * h) for i in range(2)])


def critical_angle(prob, model, form, x, delta, ntst, ncol) -> float:
    """Argument of the largest non-trivial multiplier at x = (Omega_ex, Omega)."""
    from gfb_casadi.continuation.bifurcation import nontrivial
    from . import model as pm
    guess, period = pm.initial_guess(model, x[1], x[0], form)
    o = solve_periodic(prob, guess, {"speed": x[1], "excitation_frequency": x[0],
                                  "delta": delta}, period=period, ntst=ntst, ncol=ncol)
    mu = nontrivial(o.multipliers, not prob.forced)
    return float(abs(np.angle(mu[np.argmax(np.abs(mu))])))


def _correct(g, xp, t, h, tol):
    """Newton on ``[g(x) = 0, t . (x - xp) = 0]`` from the predictor ``xp``: (x, number of
    iterations), or (None, iterations) when it fails."""
    xc = xp.copy()
    for it in range(1, 8):
        gv = g(xc)
        if not np.isfinite(gv):
            return None, it
        A = np.array([g.grad(xc, h), t])
        try:
            dx = np.linalg.solve(A, -np.array([gv, t @ (xc - xp)]))
        except np.linalg.LinAlgError:
            return None, it
        xc = xc + dx
        if abs(gv) < tol and np.max(np.abs(dx)) < 1e-6 * (1 + np.max(np.abs(xc))):
            return xc, it
    return None, 7


def trace_boundary(prob, model, form, start, delta, ds=25.0, direction=1.0,
                   bounds=((0.0, np.inf), (0.0, np.inf)), max_steps=200, ntst=12,
                   ncol=6, h=0.05, tol=1e-7, ds_min=0.5, ds_max=None) -> BoundaryCurve:
    """Continue the stability boundary from ``start`` = (Omega_ex, Omega) on it.

    direction: +1 to start towards increasing Omega_ex; bounds: ((lo, hi) of Omega_ex,
    (lo, hi) of Omega) in rad/s; ds: arclength step in rad/s; h: finite-difference step
    (rad/s); tol: |g| at convergence.
    """
    g = _G(prob, model, form, delta, ntst, ncol)
    ds_max = 4 * ds if ds_max is None else ds_max
    x = np.asarray(start, float)
    pts, res = [x.copy()], [g(x)]
    grad = g.grad(x, h)
    t = np.array([grad[1], -grad[0]]) / np.linalg.norm(grad)
    if t[0] * direction < 0:
        t = -t
    reason = "max_steps reached"
    for _ in range(max_steps):
        xc, it = _correct(g, x + ds * t, t, h, tol)
        if xc is None:                       # halve the step and retry, down to ds_min
            ds = ds / 2 if ds / 2 >= ds_min else None
            if ds is None:
                reason = "step below ds_min"
                break
            continue
        gr = g.grad(xc, h)
        t_new = np.array([gr[1], -gr[0]]) / np.linalg.norm(gr)
        if t_new @ t < 0:
            t_new = -t_new
        if len(pts) > 3 and np.min(np.linalg.norm(np.array(pts[:-2]) - xc, axis=1)) < 0.5 * ds:
            reason = "curve retraced itself (closed, or turned back at a corner)"
            break
        x, t = xc, t_new
        pts.append(x.copy())
        res.append(g(x))
        if it <= 3:
            ds = min(ds * 1.5, ds_max)
        (wlo, whi), (slo, shi) = bounds
        if not (wlo <= x[0] <= whi and slo <= x[1] <= shi):
            reason = "left the parameter bounds"
            break
    P = np.array(pts)
    ang = np.array([critical_angle(prob, model, form, p, delta, ntst, ncol) for p in P])
    return BoundaryCurve(P[:, 0], P[:, 1], ang, reason, g.count, np.array(res))

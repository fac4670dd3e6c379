"""Stability of an invariant 2-torus (gfb_casadi/continuation/torus.py): the spectrum of
the linearised stroboscopic map on the invariant circle theta2 = 0 (the method and its
choice: that module's docstring)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.integrate import solve_ivp


TWO_PI = 2.0 * np.pi


@dataclass
class TorusStability:
    """Stability of a torus from the linearised stroboscopic map (period 2 pi / w2).

    multipliers: (Ns n,) complex eigenvalues of the discretised map L, sorted by
    modulus, descending; resolved: (Ns n,) bool, eigenvector resolved on the theta1
    grid; exponents: (n,) Lyapunov exponents estimated from the resolved moduli, 1/s,
    descending; leading_exponent: 1/s (log of the largest resolved modulus / T2);
    max_multiplier_modulus: exp(leading_exponent T2); stable: leading exponent < 0.
    """
    multipliers: np.ndarray
    resolved: np.ndarray
    exponents: np.ndarray
    leading_exponent: float
    max_multiplier_modulus: float
    stable: bool
    section_points: int
    method: str = "stroboscopic map on theta2 = 0, Fourier in theta1"



def section_fundamental(problem, torus, theta1, rtol=1e-11, atol=1e-13):
    """Phi (Ns, n, n): fundamental matrices of z' = df/dy z along the torus over one
    period 2 pi / w2, from the phases (theta1 (Ns,), 0). solve_ivp DOP853, all points
    in one system."""
    w1, w2 = torus.frequencies
    n, Ns = problem.n, len(theta1)
    model = problem.model(Ns)
    p = problem.param_vector(torus.params)
    theta1 = np.asarray(theta1, float)

    sp_y = model["sp_y"]
    rows, cols = (np.array(i, dtype=int) for i in sp_y.get_triplet())
    J = np.zeros((Ns, n, n))

    def rhs(t, z):
        th = np.column_stack([theta1 + w1 * t, np.full(Ns, w2 * t)])
        y = torus.evaluate(th[:, 0], th[:, 1])
        jy = model["jac"](th, y, p)[1]
        J[:, rows, cols] = jy.reshape(Ns, -1)          # scatter_dense, triplets kept
        return (J @ z.reshape(Ns, n, n)).ravel()

    z0 = np.broadcast_to(np.eye(n), (Ns, n, n)).ravel()
    sol = solve_ivp(rhs, (0.0, TWO_PI / w2), z0, method="DOP853", rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"variational equation: {sol.message}")
    return sol.y[:, -1].reshape(Ns, n, n)


# Radau IIA, two stages (order 3, L-stable): nodes, coefficients (its weights are the
# last row: stiffly accurate)
RADAU_C = np.array([1.0 / 3.0, 1.0])
RADAU_A = np.array([[5.0 / 12.0, -1.0 / 12.0], [3.0 / 4.0, 1.0 / 4.0]])


def section_fundamental_radau(problem, torus, theta1, max_step):
    """Phi (Ns, n, n) as ``section_fundamental``, by fixed steps of Radau IIA (two
    stages, order 3, L-stable) of at most ``max_step`` (the problem's time unit): for
    stiff problems (a gas film), where an explicit method's step is bounded by the
    fastest decaying mode rather than by accuracy. Each step solves the (2n, 2n) stage
    system of every section point (numpy, batched LU). Its damping of an oscillating
    mode of frequency w per step h: |R(i h w)| = 1 - (h w)^4 / 72 + O((h w)^6), i.e. an
    exponent bias of about -(h w)^4 / (72 h) (docs/numerics.md)."""
    w1, w2 = torus.frequencies
    n, Ns = problem.n, len(theta1)
    T2 = TWO_PI / w2
    steps = max(1, int(np.ceil(T2 / float(max_step))))
    h = T2 / steps
    model = problem.model(2 * Ns)
    rows, cols = (np.array(i, dtype=int) for i in model["sp_y"].get_triplet())
    p = problem.param_vector(torus.params)
    theta1 = np.asarray(theta1, float)
    Phi = np.broadcast_to(np.eye(n), (Ns, n, n)).copy()
    J = np.zeros((2 * Ns, n, n))
    eye = np.eye(n)
    for k in range(steps):
        t = k * h + h * RADAU_C                              # the two stage times
        th = np.column_stack([np.concatenate([theta1 + w1 * t[0], theta1 + w1 * t[1]]),
                              np.repeat(w2 * t, Ns)])
        y = torus.evaluate(th[:, 0], th[:, 1])
        J[:, rows, cols] = model["jac"](th, y, p)[1].reshape(2 * Ns, -1)
        J1, J2 = J[:Ns], J[Ns:]
        A = np.empty((Ns, 2 * n, 2 * n))
        A[:, :n, :n] = eye - h * RADAU_A[0, 0] * J1
        A[:, :n, n:] = -h * RADAU_A[0, 1] * J1
        A[:, n:, :n] = -h * RADAU_A[1, 0] * J2
        A[:, n:, n:] = eye - h * RADAU_A[1, 1] * J2
        K = np.linalg.solve(A, np.concatenate([J1 @ Phi, J2 @ Phi], axis=1))
        Phi = Phi + h * (RADAU_A[1, 0] * K[:, :n] + RADAU_A[1, 1] * K[:, n:])
    return Phi


def jacobian_depends_on_circle(problem) -> bool:
    """Whether df/dy depends on y or theta1 (exact, symbolic; cached on the problem).
    When it does not (a linear system whose theta1-dependence is a forcing term), the
    variational equation is the same from every point of the circle, so one fundamental
    matrix serves them all."""
    cached = getattr(problem, "_jacobian_on_circle", None)
    if cached is None:
        import casadi as ca
        jac = ca.jacobian(problem.rhs, problem.y)
        cached = bool(ca.depends_on(jac, ca.vertcat(problem.y, problem.phases[0])))
        problem._jacobian_on_circle = cached
    return cached


def shift_matrix(Ns: int, rho: float) -> np.ndarray:
    """(Ns, Ns) real: grid values of v -> grid values of v(theta - rho), trigonometric
    interpolation on Ns (odd) equispaced points of [0, 2 pi)."""
    m = np.fft.fftfreq(Ns, 1.0 / Ns)                    # symmetric modes (Ns odd)
    F = np.fft.fft(np.eye(Ns), axis=0)
    return np.fft.ifft(np.exp(-1j * m * rho)[:, None] * F, axis=0).real


def torus_stability(problem, torus, section_points=None) -> TorusStability:
    """Spectrum of the linearised stroboscopic map on the invariant circle theta2 = 0.

    The fundamental matrices come from DOP853 (``section_fundamental``; one for all
    points when df/dy is free of y and theta1, ``jacobian_depends_on_circle``), or with
    the problem's ``torus_stability_options = {"method": "radau", "max_step": h}`` from
    fixed Radau IIA steps (``section_fundamental_radau``, for stiff problems).
    section_points: Ns theta1 points (made odd; default max(9, 3 (2 h1 + 1)), so that
    the eigenvectors of the 2 h1 + 1 harmonics of the torus times the circle modes are
    resolved). See the module docstring for the operator and the resolved eigenvalues.
    The n exponents are the medians of the resolved log-moduli / T2 in n equal groups
    (each Lyapunov circle holds as many eigenvalues).
    """
    h1 = torus.harmonics[0]
    Ns = section_points or max(9, 3 * (2 * h1 + 1))
    Ns += 1 - Ns % 2                                    # odd: symmetric modes
    n = problem.n
    w1, w2 = torus.frequencies
    T2 = TWO_PI / w2
    theta1 = TWO_PI * np.arange(Ns) / Ns
    options = dict(getattr(problem, "torus_stability_options", {}) or {})
    points = theta1 if jacobian_depends_on_circle(problem) else theta1[:1]
    if options.get("method", "dop853") == "radau":
        Phi = section_fundamental_radau(problem, torus, points, options["max_step"])
    else:
        Phi = section_fundamental(problem, torus, points)
    Phi = np.broadcast_to(Phi, (Ns, n, n))
    S = shift_matrix(Ns, w1 * T2)
    L = (np.kron(S, np.eye(n)) @ sla.block_diag(*Phi))
    mu, V = sla.eig(L)
    # resolved: eigenvector energy in the lowest two thirds of the theta1 modes
    modes = np.abs(np.fft.fftfreq(Ns, 1.0 / Ns))
    energy = np.abs(np.fft.fft(V.reshape(Ns, n, -1), axis=0)) ** 2   # (Ns, n, Ns n)
    low = energy[modes <= Ns / 3].sum(axis=(0, 1)) / energy.sum(axis=(0, 1))
    resolved = low > 0.99
    order = np.argsort(-np.abs(mu), kind="stable")
    mu, resolved = mu[order], resolved[order]
    good = np.abs(mu[resolved]) if resolved.any() else np.abs(mu)
    logs = np.log(np.maximum(good, 1e-300)) / T2
    leading = float(logs.max())
    # n exponents: the resolved log-moduli in n equal groups (each circle has as many)
    # (fewer resolved than n, with few section points: the missing groups are NaN)
    exponents = np.array([np.median(g) if g.size else np.nan
                          for g in np.array_split(np.sort(logs)[::-1], n)])
    return TorusStability(mu, resolved, exponents, leading, float(np.exp(leading * T2)),
                          bool(leading < 0), Ns)

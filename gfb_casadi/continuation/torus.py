"""Invariant 2-tori of ODEs forced at two known frequencies (docs/numerics.md).

The system ``y' = f(theta1, theta2, y, p)``, ``theta_i = w_i t``, is 2 pi-periodic in
both phases (an ``OdeProblem`` built with ``phases=(theta1, theta2)``). A quasi-periodic
response is an invariant torus ``y = u(theta1, theta2)`` with

    w1 du/dtheta1 + w2 du/dtheta2 = f(theta1, theta2, u, p).            (1)

Method: 2-D harmonic balance. ``u = sum_k c_k exp(i (k1 theta1 + k2 theta2))`` over the
rectangle ``|k1| <= h1, |k2| <= h2``, ``c_-k = conj(c_k)``; (1) is projected on the same
harmonics: ``R_k = i (k . w) c_k - F_k``, ``F_k`` the Fourier coefficients of f along u.
F_k is computed by alternating frequency/time: u on an N1 x N2 grid of phases by an
inverse FFT, f and its CasADi Jacobian df/dy at every grid point (one mapped, compiled
CasADi call), FFT back (numpy.fft). The unknowns are real: Re c_k, Im c_k over the half
set K+ = {(0, 0)} + {(0, k2 > 0)} + {(k1 > 0, any k2)} (Im c_0 = 0), so
n (2 h1 + 1)(2 h2 + 1) reals, as many equations. Newton uses the exact Jacobian of
the discrete residual: dF_k/dc_j = J_hat[(k - j) mod N] (the grid DFT of df/dy, a
block-Toeplitz matrix; in real form also J_hat[k + j]), assembled sparse (an entry of
df/dy constant over the grid contributes only diagonal blocks) and solved by SuperLU.
The frequencies are known (forced), so no phase condition is needed: the torus is
isolated. With w1/w2 irrational the torus is the closure of one trajectory.

Why harmonic balance rather than 2-D collocation on the torus: the responses sought
(unbalance plus ring excitation of a rotor) are smooth, and for smooth tori the
Fourier series converges geometrically (measured below), with a handful of harmonics
per direction; the unknowns are the spectrum the analysis reports, the derivative
operator is diagonal, and stability needs the torus at any phase (evaluate is exact).
Collocation on the torus converges only algebraically (its degree) in the mesh size and
has n N1 N2 m1 m2 unknowns with a less regular Jacobian.

Grid and aliasing: the default N_i = 4 h_i + 1 (at least 2 h_i + 1 is needed to
represent the harmonics at all). A cubic nonlinearity of a series with h harmonics has
3h harmonics; the product aliases onto the kept ones unless N > (3 + 1) h, so
4 h + 1 makes the cubic (Duffing) balance alias-free, and other smooth nonlinearities
have aliasing errors that decay like their spectra. Measured on the Duffing test
(tests/engine/test_torus.py, docs/numerics.md): against long time integration 1.0e-8
at h = (10, 10) (882 unknowns, 0.3 s), 1.6e-10 at h = 12, a factor 40 per two
harmonics; the solution is the same (1e-13) on any grid >= 4h + 1, and the 2h + 1 grid
adds about half the truncation error (1.6e-8 against 1.0e-8 at h = 10).

Stability: the torus is the invariant circle ``gamma(theta1) = u(theta1, 0)`` of the
stroboscopic map at the period T2 = 2 pi / w2, which rotates theta1 by
rho = w1 T2. A perturbation v(theta1) of the circle maps to
``(L v)(theta1 + rho) = Phi(theta1) v(theta1)``, Phi the fundamental matrix of the
variational equation ``z' = df/dy z`` over one T2 from the phase (theta1, 0). Phi is
integrated (scipy solve_ivp, DOP853) from Ns points of theta1 at once and
``L = S_rho diag(Phi)``, S_rho the trigonometric-interpolation shift by rho on the
grid (exact on the Ns Fourier modes of theta1). The eigenvalues of L lie near circles
|mu| = exp(lambda_i T2), lambda_i the Lyapunov exponents of the torus (exactly so for a
reducible cocycle); the leading exponent is log(max |mu|) / T2 over the eigenvalues whose
eigenvectors are resolved (most of their energy in the lower two thirds of the
theta1 modes; the rest are truncation artefacts). Chosen over Lyapunov exponents by a
long QR average because it is a smooth function of the parameters (a sign change can
be located by secant) and needs one period only; the QR average is the test's check.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from .problem import scatter_dense
from .torus_stability import TorusStability, torus_stability

TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------- basis
class Harmonics:
    """The truncated 2-D Fourier basis and the phase grid.

    harmonics: (h1, h2); grid: (N1, N2), N_i >= 2 h_i + 1.
    k: (n_half, 2) the half set K+ (row 0 is (0, 0)); n_real = 2 n_half - 1 real
    coefficients per state, ordered Re c_0, then (Re c_k, Im c_k) for k in K+ \\ 0.
    theta: (N1 * N2, 2) grid phases (rad), theta1-major.
    """

    def __init__(self, harmonics, grid=None):
        h1, h2 = (int(h) for h in harmonics)
        if grid is None:
            grid = (4 * h1 + 1, 4 * h2 + 1)
        N1, N2 = (int(g) for g in grid)
        if N1 < 2 * h1 + 1 or N2 < 2 * h2 + 1:
            raise ValueError(f"grid {grid} too coarse for harmonics {harmonics}")
        self.h, self.grid = (h1, h2), (N1, N2)
        k = [(0, 0)] + [(0, b) for b in range(1, h2 + 1)] + [
            (a, b) for a in range(1, h1 + 1) for b in range(-h2, h2 + 1)]
        self.k = np.array(k, dtype=int)
        self.n_half = len(k)
        self.n_real = 2 * self.n_half - 1
        k1, k2 = self.k[:, 0], self.k[:, 1]
        self.at = (k1 % N1, k2 % N2)                      # FFT index of each k
        self.minus = ((k1[:, None] - k1) % N1, (k2[:, None] - k2) % N2)
        self.plus = ((k1[:, None] + k1) % N1, (k2[:, None] + k2) % N2)
        self.re = np.r_[0, np.arange(1, self.n_real, 2)]  # real index of Re c_k
        self.im = np.arange(2, self.n_real, 2)            # of Im c_k, k != 0
        g1, g2 = np.meshgrid(TWO_PI * np.arange(N1) / N1, TWO_PI * np.arange(N2) / N2,
                             indexing="ij")
        self.theta = np.column_stack([g1.ravel(), g2.ravel()])

    def complex(self, x: np.ndarray) -> np.ndarray:
        """Real coefficients x (n_real, n) -> c (n_half, n) complex."""
        c = np.empty((self.n_half,) + x.shape[1:], complex)
        c[0] = x[0]
        c[1:] = x[1::2] + 1j * x[2::2]
        return c

    def real(self, c: np.ndarray) -> np.ndarray:
        """c (n_half, ...) complex -> (n_real, ...) real (Im c_0 dropped)."""
        x = np.empty((self.n_real,) + c.shape[1:])
        x[0] = c[0].real
        x[1::2], x[2::2] = c[1:].real, c[1:].imag
        return x

    def synthesis(self, c: np.ndarray) -> np.ndarray:
        """c (n_half, n) -> u on the grid (N1, N2, n) (inverse FFT)."""
        N1, N2 = self.grid
        full = np.zeros((N1, N2) + c.shape[1:], complex)
        full[self.at] = c
        full[0, 0] = c[0] / 2                     # counted twice by 2 Re below
        return 2.0 * N1 * N2 * np.fft.ifft2(full, axes=(0, 1)).real

    def analysis(self, values: np.ndarray) -> np.ndarray:
        """Grid values (N1, N2, ...) -> their Fourier coefficients on K+ (n_half, ...)."""
        return self.spectrum(values)[self.at]

    def spectrum(self, values: np.ndarray) -> np.ndarray:
        """Grid values (N1, N2, ...) -> all N1 x N2 DFT coefficients (same shape)."""
        N1, N2 = self.grid
        return np.fft.fft2(values, axes=(0, 1)) / (N1 * N2)

    def evaluate(self, c: np.ndarray, theta1, theta2) -> np.ndarray:
        """u at any phases: theta1, theta2 broadcast to shape S; returns (*S, n)."""
        t1, t2 = np.broadcast_arrays(np.asarray(theta1, float), np.asarray(theta2, float))
        phase = np.multiply.outer(t1, self.k[:, 0]) + np.multiply.outer(t2, self.k[:, 1])
        e = np.exp(1j * phase)                    # (*S, n_half)
        return 2.0 * (e @ c).real - c[0].real

    def resample(self, c: np.ndarray, other: Harmonics) -> np.ndarray:
        """Coefficients c (other.n_half, n) of basis ``other`` on this basis (zeros added,
        harmonics beyond this truncation dropped)."""
        out = np.zeros((self.n_half,) + c.shape[1:], complex)
        where = {tuple(k): i for i, k in enumerate(other.k)}
        for i, k in enumerate(self.k):
            if tuple(k) in where:
                out[i] = c[where[tuple(k)]]
        return out


# --------------------------------------------------------------------------- system
def frequency_spec(spec):
    """One frequency as given (a number, a parameter name, or (name, factor)) -> a float
    or a (name, factor) pair."""
    if isinstance(spec, str):
        return (spec, 1.0)
    if isinstance(spec, (tuple, list)):
        if len(spec) != 2 or not isinstance(spec[0], str):
            raise ValueError(f"a frequency (name, factor) pair, got {spec!r}")
        return (spec[0], float(spec[1]))
    return float(spec)


class TorusSystem:
    """The real harmonic-balance residual and Jacobian of one problem and basis.

    frequencies: (w1, w2), each a number (rad/s), a parameter name (the frequency is
    that parameter) or a pair (parameter name, factor): the frequency is factor times
    that parameter (e.g. a problem in a scaled time tau = t / t_ref whose parameter is
    in rad/s: factor t_ref). Unknowns x: (n_real, n) real coefficients (see Harmonics).
    """

    def __init__(self, problem, basis: Harmonics, frequencies):
        if problem.phases is None:
            raise ValueError("solve_torus needs an OdeProblem built with phases=")
        self.problem, self.basis = problem, basis
        self.freq_spec = tuple(frequency_spec(f) for f in frequencies)
        if len(self.freq_spec) != 2:
            raise ValueError("frequencies: (w1, w2)")
        for spec in self.freq_spec:
            if not isinstance(spec, float):
                problem.param_index(spec[0])          # an unknown name fails here
        self.model = problem.model(basis.theta.shape[0])
        sp_y = self.model["sp_y"]
        self.rows = np.array(sp_y.get_triplet()[0], int)
        self.cols = np.array(sp_y.get_triplet()[1], int)

    def frequencies(self, p) -> tuple[np.ndarray, np.ndarray]:
        """(w (2,) rad/s, dw/dp (2, n_p))."""
        w, dw = np.zeros(2), np.zeros((2, self.problem.n_p))
        for i, spec in enumerate(self.freq_spec):
            if isinstance(spec, float):
                w[i] = spec
            else:
                j = self.problem.param_index(spec[0])
                w[i], dw[i, j] = spec[1] * p[j], spec[1]
        return w, dw


    def grid_state(self, x) -> np.ndarray:
        """u on the grid (N1 * N2, n)."""
        return self.basis.synthesis(self.basis.complex(x)).reshape(-1, self.problem.n)

    def evaluate_rhs(self, x, p):
        """f (N1, N2, n), df/dy nonzeros (N1, N2, nnz), df/dp (M, n, n_p) on the grid."""
        N1, N2 = self.basis.grid
        M, n = N1 * N2, self.problem.n
        f, jy, jp = self.model["jac"](self.basis.theta, self.grid_state(x), p)[:3]
        return (f.reshape(N1, N2, n), jy.reshape(N1, N2, -1),
                scatter_dense(jp, self.model["sp_p"], M))

    def residual(self, x, p, terms=False):
        """(n_real, n) residual R = i (k.w) c - F in real form; with ``terms`` also the
        max-norm of the terms that cancel in it (|k.w c| + |F|)."""
        b = self.basis
        w, _ = self.frequencies(p)
        c = b.complex(x)
        f = self.model["f"](b.theta, self.grid_state(x), p)[0]
        F = b.analysis(f.reshape(b.grid + (self.problem.n,)))
        kw = (b.k @ w)[:, None]
        R = b.real(1j * kw * c - F)
        if terms:
            return R, float(np.max(np.abs(kw * c)) + np.max(np.abs(F)))
        return R

    def jacobian(self, x, p, free=None):
        """Sparse (n_real n, n_real n) dR/dx in (coefficient, state) order, the residual
        (n_real, n), and dR/dp_free (n_real n,) when ``free`` (an index) is given."""
        b, n = self.basis, self.problem.n
        w, dw = self.frequencies(p)
        c = b.complex(x)
        f, jy, jp = self.evaluate_rhs(x, p)
        kw = b.k @ w
        R = b.real(1j * kw[:, None] * c - b.analysis(f))
        flat = jy.reshape(-1, jy.shape[-1])
        const = np.ptp(flat, axis=0) == 0 if flat.shape[0] else np.zeros(0, bool)
        J = -self._fourier_jacobian(jy[..., ~const])      # (n_real, n_real, n_var)
        var = np.flatnonzero(~const)
        i = np.arange(b.n_real)
        I, Jm = np.meshgrid(i, i, indexing="ij")
        rows = [(I[..., None] * n + self.rows[var]).ravel()]
        cols = [(Jm[..., None] * n + self.cols[var]).ravel()]
        vals = [J.ravel()]
        for e in np.flatnonzero(const):                   # diagonal blocks only
            rows.append(i * n + self.rows[e])
            cols.append(i * n + self.cols[e])
            vals.append(np.full(b.n_real, -flat[0, e]))
        # derivative operator: Re R_k = -(k.w) Im c_k, Im R_k = (k.w) Re c_k
        s = np.arange(n)
        for sign, r, q in ((-1.0, b.re[1:], b.im), (1.0, b.im, b.re[1:])):
            rows.append((r[:, None] * n + s).ravel())
            cols.append((q[:, None] * n + s).ravel())
            vals.append(sign * np.repeat(kw[1:], n))
        size = b.n_real * n
        A = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                  np.concatenate(cols))), (size, size))
        if free is None:
            return A, R
        dFdp = b.analysis(jp[:, :, free].reshape(b.grid + (n,)))
        dR = b.real(1j * (b.k @ dw[:, free])[:, None] * c - dFdp)
        return A, R, dR.ravel()

    def _fourier_jacobian(self, jy):
        """dF/dx for df/dy entries on the grid jy (N1, N2, m): (n_real, n_real, m) with
        [row coefficient, column coefficient, entry] (real form of J_hat[k -+ j])."""
        b = self.basis
        Jh = b.spectrum(jy)
        Gm, Gp = Jh[b.minus], Jh[b.plus]                 # (n_half, n_half, m)
        Ga = Gm + Gp                                      # d F_k / d Re c_j
        Ga[:, 0] = Gm[:, 0]                               # c_0 appears once
        Gb = 1j * (Gm[:, 1:] - Gp[:, 1:])                 # d F_k / d Im c_j
        out = np.empty((b.n_real, b.n_real, jy.shape[-1]))
        out[np.ix_(b.re, b.re)] = Ga.real
        out[np.ix_(b.im, b.re)] = Ga[1:].imag
        out[np.ix_(b.re, b.im)] = Gb.real
        out[np.ix_(b.im, b.im)] = Gb[1:].imag
        return out


# --------------------------------------------------------------------------- results
@dataclass
class TorusSolution:
    """An invariant torus ``y = u(theta1, theta2)``.

    coefficients: (2 h1 + 1, 2 h2 + 1, n) complex c[k1 + h1, k2 + h2] with
    u = sum c exp(i (k1 theta1 + k2 theta2)) (c[-k] = conj(c[k])), state units;
    frequencies: (w1, w2) rad/s; frequency_spec: numbers or (parameter name, factor);
    harmonics (h1, h2); grid (N1, N2); params {name: value}; residual_norm: max-norm of
    the last residual; relative_residual: against the terms that cancel in it.
    """
    success: bool
    message: str
    coefficients: np.ndarray
    frequencies: tuple
    harmonics: tuple
    grid: tuple
    params: dict
    newton_iterations: int
    residual_norm: float
    relative_residual: float
    stability: TorusStability | None = None
    frequency_spec: tuple = ()
    x: np.ndarray | None = field(default=None, repr=False)

    @cached_property
    def basis(self) -> Harmonics:
        return Harmonics(self.harmonics, self.grid)

    @cached_property
    def _half(self) -> np.ndarray:
        return self.basis.complex(self.x)

    def evaluate(self, theta1, theta2) -> np.ndarray:
        """u at phases (rad) theta1, theta2 (broadcast to shape S): (*S, n)."""
        return self.basis.evaluate(self._half, theta1, theta2)

    def at_time(self, t) -> np.ndarray:
        """u(w1 t, w2 t) for times t (S) s: (*S, n)."""
        t = np.asarray(t, float)
        return self.evaluate(self.frequencies[0] * t, self.frequencies[1] * t)

    def amplitude(self, n_phase=64):
        """(max (n,), min (n,)) of each state over an n_phase x n_phase phase grid."""
        th = TWO_PI * np.arange(n_phase) / n_phase
        u = self.evaluate(th[:, None], th[None, :]).reshape(-1, self.coefficients.shape[-1])
        return u.max(axis=0), u.min(axis=0)


def coefficient_array(basis: Harmonics, c: np.ndarray) -> np.ndarray:
    """c on K+ (n_half, n) -> the full (2 h1 + 1, 2 h2 + 1, n) array of TorusSolution."""
    h1, h2 = basis.h
    out = np.zeros((2 * h1 + 1, 2 * h2 + 1) + c.shape[1:], complex)
    k1, k2 = basis.k[:, 0], basis.k[:, 1]
    out[k1 + h1, k2 + h2] = c
    out[h1 - k1, h2 - k2] = np.conj(c)
    return out


# --------------------------------------------------------------------------- solve
def _initial(system: TorusSystem, guess, p) -> np.ndarray:
    """Real coefficients (n_real, n) from a guess: None (zero), a TorusSolution (any
    harmonics), real coefficients (n_real, n), or a callable u(theta1, theta2) -> (..., n)."""
    b, n = system.basis, system.problem.n
    if guess is None:
        return np.zeros((b.n_real, n))
    if isinstance(guess, TorusSolution):
        return b.real(b.resample(guess.basis.complex(guess.x), guess.basis))
    if callable(guess):
        values = np.asarray(guess(b.theta[:, 0], b.theta[:, 1]), float)
        return b.real(b.analysis(values.reshape(b.grid + (n,))))
    x = np.asarray(guess, float)
    if x.shape != (b.n_real, n):
        raise ValueError(f"guess coefficients: expected {(b.n_real, n)}, got {x.shape}")
    return x.copy()


def newton_torus(system: TorusSystem, x, p, tol=1e-10, max_iter=30):
    """Newton on R(x) = 0 with the analytic Jacobian.

    Converged when the step is below tol (1 + |x|) and the residual below 1e-8 of its
    terms (max-norms). Returns (x (n_real, n), iterations, message or "")."""
    from .newton import LINALG_ERRORS
    for it in range(1, max_iter + 1):
        A, R = system.jacobian(x, p)
        try:
            dx = splu(A).solve(R.ravel()).reshape(x.shape)
        except LINALG_ERRORS as exc:
            return x, it, f"singular harmonic-balance Jacobian: {exc}"
        if not np.all(np.isfinite(dx)):
            return x, it, "non-finite Newton step"
        x = x - dx
        if np.max(np.abs(dx)) <= tol * (1.0 + np.max(np.abs(x))):
            R, scale = system.residual(x, p, terms=True)
            if np.max(np.abs(R)) <= 1e-8 * max(scale, 1e-300):
                return x, it, ""
    return x, max_iter, f"no convergence in {max_iter} Newton iterations"


def solve_torus(problem, params, frequencies, harmonics=(5, 5), guess=None, grid=None,
                tol=1e-10, max_iter=30, stability=True, section_points=None):
    """The invariant torus of ``problem`` (built with ``phases=``) near ``guess``.

    params: {name: value} or (n_p,); frequencies: (w1, w2) rad/s, each a number or a
    parameter name or (parameter name, factor); harmonics: (h1, h2); grid: (N1, N2) phase grid (default 4 h + 1);
    guess: None (zero), a TorusSolution, real coefficients or a callable
    u(theta1, theta2) -> (..., n); tol: Newton step test (relative); stability: compute
    ``TorusStability`` (``section_points`` theta1 points, see ``torus_stability``).
    Returns a TorusSolution; success False (never an exception) when Newton fails.
    """
    p = problem.param_vector(params)
    system = TorusSystem(problem, Harmonics(harmonics, grid), frequencies)
    x0 = _initial(system, guess, p)
    x, iterations, message = newton_torus(system, x0, p, tol, max_iter)
    return _solution(system, x, p, iterations, message, stability, section_points)


def _solution(system, x, p, iterations, message, stability=True, section_points=None):
    b = system.basis
    R, scale = system.residual(x, p, terms=True)
    w, _ = system.frequencies(p)
    res_norm = float(np.max(np.abs(R)))
    torus = TorusSolution(
        success=not message, message=message or "converged",
        coefficients=coefficient_array(b, b.complex(x)), frequencies=tuple(w),
        harmonics=b.h, grid=b.grid,
        params=dict(zip(system.problem.param_names, map(float, p))),
        newton_iterations=iterations, residual_norm=res_norm,
        relative_residual=res_norm / max(scale, 1e-300), frequency_spec=system.freq_spec,
        x=x)
    if stability and torus.success:
        torus.stability = torus_stability(system.problem, torus, section_points)
    return torus


# --------------------------------------------------------------------------- helpers
def phase_locked_problem(problem, frequencies, period, name=None):
    """The forced OdeProblem ``y' = f(w1 t, w2 t, y, p)`` of period ``period`` (s):
    for w1/w2 = p/q, period 2 pi q / w2 (then the torus holds periodic orbits of it).
    frequencies: (w1, w2) numbers (rad/s)."""
    import casadi as ca

    from .problem import OdeProblem
    sym = type(problem.rhs)
    t = sym.sym("t")
    w1, w2 = (float(w) for w in frequencies)
    rhs = ca.substitute([problem.rhs], list(problem.phases), [w1 * t, w2 * t])[0]
    return OdeProblem(rhs, problem.y, problem.p, t=t, period=float(period),
                      param_names=problem.param_names, state_names=problem.state_names,
                      param_units=problem.param_units,
                      name=name or problem.name + "_locked", compile=problem.compile)

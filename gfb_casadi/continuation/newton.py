"""Linear solvers for the collocation block, bordering, and Newton / chord iterations.

The collocation block ``A = dR/dY`` (thesis 2.5.26 without its border) is factored once
per linearisation, by one of
- ``SparseLU``: SuperLU on the assembled CSC matrix with the ``MMD_AT_PLUS_A`` ordering
  (docs/numerics.md: 10-300x less time than the default ordering); best for sparse df/dy;
- ``CondensedLU``: per-interval dense LU (LAPACK) of the interior + end columns, which
  condenses each interval to ``y_{i+1} = Gamma_i y_i + g_i`` (thesis 2.5.27, 2.5.30),
  then eliminates the block-cyclic system in the mesh values with row pivoting
  (``CyclicLU``, AUTO's scheme); best for dense df/dy, and it yields the Floquet transfer
  matrices for free. LAPACK is called directly on column-major blocks factored in place
  (the scipy wrappers' validation and layout copies cost more than the arithmetic here).
The dense border (phase condition, pseudo-arclength row; period and parameter columns) is
eliminated outside the factorisation (``BorderedSolver``: block elimination, then
iterative refinement on the whole bordered system, which restores accuracy when ``A`` is
nearly singular as it is for autonomous problems through the trivial multiplier; a
correction is skipped when the residual is already at round-off).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
from scipy.linalg import blas, lapack
from scipy.sparse.linalg import splu

from .nogil_lapack import triangular_solve

SPLU_OPTS = {"permc_spec": "MMD_AT_PLUS_A", "diag_pivot_thresh": 0.1}
LINALG_ERRORS = (RuntimeError, ValueError, sla.LinAlgError, np.linalg.LinAlgError)


class SparseLU:
    """SuperLU factorisation of a CSC matrix; ``solve(r)`` for (nA,) or (nA, k)."""

    def __init__(self, A):
        self.A = A
        self.lu = splu(A, **SPLU_OPTS)

    def solve(self, r):
        return self.lu.solve(np.asarray(r, float))

    def matvec(self, x):
        return self.A @ x


_getrf, _getrs, _trtrs = lapack.dgetrf, lapack.dgetrs, lapack.dtrtrs
_trsv = blas.dtrsv


def _triangular_solve(a, bt, lower):
    """In place ``bt^T <- T^-1 bt^T`` with T the unit lower (``lower``) or the upper
    triangle of the Fortran-ordered a; bt (k, n) C-ordered. trsv per right-hand side for
    k <= 2 (OpenBLAS's trsm is 2-3x slower there)."""
    if bt.shape[0] <= 2:
        for b in bt:
            x = _trsv(a, b, overwrite_x=1, lower=int(lower), diag=int(lower))
            if not np.shares_memory(x, b):
                b[...] = x
        return
    x, info = _trtrs(a, bt.T, lower=int(lower), unitdiag=int(lower), overwrite_b=1)
    if not np.shares_memory(x, bt):
        bt.T[...] = x


def _lapack_check(info, what):
    if info < 0:
        raise ValueError(f"{what}: illegal argument {-info}")
    if info > 0:
        raise sla.LinAlgError(what)


class CondensedLU:
    """Factorisation of the periodic collocation block by condensation.

    blocks: (N, m n, (m+1) n) per-interval blocks with the columns of basis points
    1..m first and of point 0 last (``Collocation.dense_blocks(lin, start_last=True)``),
    or, with ``transposed``, their transposes (N, (m+1) n, m n)
    (``Collocation.condensation_blocks``), which are factored in place (overwritten);
    idx: (N, m+1) global basis-point indices of each interval's columns (0..m);
    matvec: callable x -> A x (default: products with ``blocks``; required with
    ``transposed``).
    One LAPACK getrf of each (m n, (m+1) n) block factors the interior + end columns
    ``P A_int = L U`` and carries the start columns along, ``Y = L^-1 P C0``; the values
    at basis points 1..m per unit start value are ``-U^-1 Y``, and their last n rows,
    the transfer matrix ``Gamma_i = -U_end^-1 Y_end``, need only U's last diagonal block.
    A solve runs the forward substitutions, the cyclic system in the mesh values x_i
    (right-hand sides ``U_end^-1 (L^-1 P r)_end``), then one back substitution
    ``U^-1 (L^-1 P r - Y x_i)`` per interval. The factors stay in LAPACK's
    (column-major) layout, so the triangular solves read them without copies.
    Attributes: gammas (N, n, n); interior (N, (m-1) n, n) (made on use). on_gammas:
    callable(gammas), called once the transfer matrices are made, before the cyclic
    elimination.
    """

    def __init__(self, blocks, idx, n, matvec=None, transposed=False, on_gammas=None):
        if transposed:
            if matvec is None:
                raise ValueError("transposed blocks need a matvec")
            store, self.blocks = blocks, None
        else:
            N, mn, cols = blocks.shape
            store = np.empty((N, cols, mn))
            store[:] = blocks.transpose(0, 2, 1)
            self.blocks = blocks
        self._matvec = matvec
        self.n = n
        self.idx = np.roll(idx, -1, axis=1)                  # column order 1..m, 0
        N, cols, mn = store.shape
        self.N, self.m = N, mn // n
        perms = np.empty((N, mn), dtype=np.intp)
        u_end = np.empty((N, n, n))                          # u_end[i].T: U's last block
        gammas = np.empty((N, n, n))
        for i in range(N):
            a = store[i].T                                   # Fortran-ordered block i
            lu, piv, info = _getrf(a, overwrite_a=1)
            if info != 0:
                raise sla.LinAlgError(f"singular collocation block in interval {i}")
            if not np.shares_memory(lu, store):
                a[...] = lu
            perms[i] = _permutation(piv, mn)
            u_end[i].T[...] = a[mn - n:, mn - n:mn]
            x, info = _trtrs(u_end[i].T, a[mn - n:, mn:])
            _lapack_check(info, f"singular collocation block in interval {i}")
            gammas[i] = -x
        self._store, self._perm, self._u_end = store, perms, u_end
        self._y_t = store[:, mn:, :]                         # (N, n, m n): Y_i^T
        self.gammas = gammas                                 # y_{i+1} = Gamma_i y_i
        if on_gammas is not None:           # before the cyclic elimination, which reads
            on_gammas(gammas)
        self.reduced = CyclicLU(gammas)

    @property
    def interior(self):
        """(N, (m-1) n, n): interior basis-point values per unit start value."""
        mn = self.m * self.n
        out = np.empty((self.N, mn, self.n))
        for i in range(self.N):
            x, info = _trtrs(self._store[i, :mn].T, self._y_t[i].T)
            out[i] = -x
        return out[:, :-self.n]

    def solve(self, r):
        r = np.asarray(r, float)
        vec = r.ndim == 1
        n, N, mn = self.n, self.N, self.m * self.n
        R = r.reshape(N, mn, -1)
        k = R.shape[2]
        W = np.empty((N, k, mn))                             # W[i].T: Fortran (mn, k)
        W[...] = R[np.arange(N)[:, None], self._perm].transpose(0, 2, 1)   # P r
        store, u_end = self._store, self._u_end
        g = np.empty((N, k, n))
        for i in range(N):                                   # W_i = L^-1 P r_i
            _triangular_solve(store[i, :mn].T, W[i], lower=True)
            g[i].T[...], info = _trtrs(u_end[i].T, W[i, :, mn - n:].T)
        x0 = self.reduced.solve(g.transpose(0, 2, 1))       # (N, n, k) mesh values
        x0t = x0.transpose(0, 2, 1)
        W -= np.matmul(x0t, self._y_t)                       # L^-1 P (r - C0 x_i)
        for i in range(N):
            _triangular_solve(store[i, :mn].T, W[i], lower=False)
        W[:, :, n:] = W[:, :, :mn - n]                       # points 0, 1..m-1
        W[:, :, :n] = x0t
        if vec:
            return W.reshape(-1)
        return W.transpose(0, 2, 1).reshape(N * mn, k)

    def matvec(self, x):
        if self._matvec is not None:
            return self._matvec(x)
        X = x.reshape(-1, self.n)[self.idx].reshape(self.N, -1)
        return np.einsum("iab,ib->ia", self.blocks, X).ravel()


def _permutation(piv: np.ndarray, size: int) -> np.ndarray:
    """Row order from LAPACK's sequence of interchanges (getrf's ipiv, 0-based):
    laswp applied to the row numbers."""
    rows = lapack.dlaswp(np.arange(size, dtype=float)[:, None], piv, overwrite_a=1)
    return rows[:, 0].astype(np.intp)


class CyclicLU:
    """Solver of the periodic block system ``x_{i+1} - Gamma_i x_i = g_i``,
    i = 0..N-1, x_N = x_0 (gammas (N, n, n)).

    Eliminates x_1 .. x_{N-1} one at a time by Gaussian elimination with row pivoting
    over the pair of equations that contain it (AUTO's scheme), keeping a relation
    ``A x_0 + B x_k = c``; no products of the Gamma_i are formed, so very large and very
    small multipliers do not spoil the solution. The elimination releases the GIL in
    every LAPACK and BLAS call (``nogil_lapack``; numpy's products), so that the Floquet
    multipliers can be computed beside it (``PeriodicBVP.factor``).
    """

    def __init__(self, gammas):
        N, n, _ = gammas.shape
        self.N, self.n = N, n
        A, B = -gammas[0], np.eye(n)
        self.perms, self.LU11, self.L21 = [], [], []        # LU11: L11 (unit) and U
        self.A1 = np.empty((max(N - 1, 0), n, n))           # x_0 columns of stage k
        self.U1 = []              # (columns, values): the nonzero x_{k+1} columns
        S = np.empty((2 * n, n), order="F")
        for k in range(1, N):
            S[:n] = B                                        # x_k columns
            np.negative(gammas[k], out=S[n:])
            lu, piv, info = _getrf(S, overwrite_a=1)
            if info < 0:
                raise sla.LinAlgError("dgetrf failed")
            perm = _permutation(piv, 2 * n)
            L11, L21 = np.asfortranarray(lu[:n]), np.asfortranarray(lu[n:])
            # rows perm of [[A, 0], [0, I]] (columns x_0, x_{k+1}), top and bottom halves.
            # The x_{k+1} columns of the top half are unit vectors where a row of the new
            # equation was pivoted up (15-26 of 200 on the rotor-gas-film model), zero
            # elsewhere: only those columns are solved and updated (a third of the
            # flops of a stage saved; the zero columns stay exactly zero).
            top, bot = perm[:n], perm[n:]
            up = np.flatnonzero(top >= n)                   # top rows from the equation
            cols = top[up] - n                              # their x_{k+1} columns
            Mt = np.zeros((n, n + up.size), order="F")
            a = top < n
            Mt[a, :n] = A[top[a]]
            Mt[up, n + np.arange(up.size)] = 1.0
            Y1, info = triangular_solve(L11, Mt, lower=True, unitdiag=True)
            _lapack_check(info, "cyclic elimination")
            Mb = np.zeros((n, n + up.size), order="F")
            b = bot < n
            Mb[b, :n] = A[bot[b]]
            Y2 = Mb - L21 @ Y1
            self.perms.append(perm)
            self.LU11.append(L11)
            self.L21.append(L21)
            self.A1[k - 1] = Y1[:, :n]
            self.U1.append((cols, np.ascontiguousarray(Y1[:, n:])))
            A = Y2[:, :n]
            B = np.zeros((n, n))
            stay = np.flatnonzero(~b)                       # bottom rows from the equation
            B[stay, bot[stay] - n] = 1.0
            B[:, cols] = Y2[:, n:]
        lu, piv = sla.lu_factor(A + B, check_finite=False)
        self.final = (lu, piv.astype(np.int32))

    def solve(self, g):
        """g (N, n, k) -> x (N, n, k), x[i] = x_i."""
        n, N = self.n, self.N
        k_rhs = g.shape[2]
        tops = np.empty((max(N - 1, 0), n, k_rhs))
        rhs = np.empty((2 * n, k_rhs), order="F")
        c = g[0]
        for k in range(1, N):
            rhs[:n], rhs[n:] = c, g[k]
            rp = rhs[self.perms[k - 1]]
            c1, info = _trtrs(self.LU11[k - 1], rp[:n], lower=1, unitdiag=1,
                              overwrite_b=1)
            tops[k - 1] = c1
            c = rp[n:] - self.L21[k - 1] @ c1
        x = np.empty((N, n, k_rhs))
        x[0], info = _getrs(self.final[0], self.final[1], c)
        if N > 1:
            tops -= self.A1 @ x[0]
        nxt = x[0]
        for k in range(N - 1, 0, -1):
            cols, U = self.U1[k - 1]
            b = tops[k - 1] - U @ nxt[cols]
            x[k], info = _trtrs(self.LU11[k - 1], b)
            nxt = x[k]
        return x


EPS = np.finfo(float).eps


def _amax(a) -> float:
    return float(np.max(np.abs(a), initial=0.0))


class BorderedSolver:
    """Solve ``[[A, B], [C, D]] [x; e] = [r; q]`` given a factorisation of A.

    fac: SparseLU or CondensedLU of A (nA, nA); B: (nA, k) (X = A^-1 B may be passed);
    C: (k, nA); D: (k, k).
    """

    def __init__(self, fac, B, C, D, X=None, refine: int = 2):
        self.fac, self.B, self.C, self.D = fac, B, C, D
        self.k, self.refine = B.shape[1], refine
        self.norm_inf = None        # ||[[A, B], [C, D]]||_inf bound, when fac gives ||A||
        a_norm = getattr(fac, "norm_inf", None)
        if self.k and a_norm is not None:
            self.norm_inf = max(a_norm + float(np.max(np.abs(B).sum(axis=1))),
                                float(np.max(np.abs(C).sum(axis=1) + np.abs(D).sum(axis=1))))
        if self.k:
            self.X = fac.solve(B) if X is None else X
            self.X = self.X.reshape(B.shape)
            self.S_lu = sla.lu_factor(D - C @ self.X, check_finite=False)
            if not np.all(np.isfinite(self.S_lu[0])) or \
                    np.min(np.abs(np.diag(self.S_lu[0]))) == 0.0:
                raise sla.LinAlgError("singular bordered system")

    def _solve_once(self, r, q):
        x0 = self.fac.solve(r) if np.any(r) else np.zeros_like(r)   # tangents: r = 0
        if not self.k:
            return x0, np.zeros(0)
        e = sla.lu_solve(self.S_lu, q - self.C @ x0, check_finite=False)
        return x0 - self.X @ e, e

    def solve(self, r, q=None):
        """(x (nA,), e (k,)) with iterative refinement on the bordered system: up to
        ``refine`` corrections, stopping once a correction is below 1e-13 relative, or
        before one when the residual is at round-off (normwise backward error below
        ``4 eps``: refinement in working precision cannot improve the solution)."""
        q = np.zeros(self.k) if q is None else np.asarray(q, float)
        x, e = self._solve_once(r, q)
        for _ in range(self.refine if self.k else 0):
            rr = r - self.fac.matvec(x) - self.B @ e
            rq = q - self.C @ x - self.D @ e
            if self.norm_inf is not None:
                res = max(_amax(rr), _amax(rq))
                scale = self.norm_inf * max(_amax(x), _amax(e)) + max(_amax(r), _amax(q))
                if res <= 4 * EPS * scale:
                    break
            dx, de = self._solve_once(rr, rq)
            x, e = x + dx, e + de
            size = max(np.max(np.abs(x), initial=0.0), np.max(np.abs(e), initial=0.0))
            if max(np.max(np.abs(dx), initial=0.0),
                   np.max(np.abs(de), initial=0.0)) <= 1e-13 * size:
                break
        return x, e


@dataclass
class NewtonResult:
    """Outcome of Newton or chord iterations; never raises on non-convergence.

    status: 0 converged, 1 iteration limit, 2 non-finite values, 3 singular system,
    4 diverging chord iteration. z: final unknowns; residual_norm: max-norm of H.
    """
    success: bool
    status: int
    message: str
    z: np.ndarray
    iterations: int
    residual_norm: float
    solver: BorderedSolver | None = field(default=None, repr=False)
    first_step: float = float("nan")    # chord: |first correction| / |z|, main unknowns
    refactored: object = field(default=None, repr=False)   # see solve_refactoring


def _converged(dz, z, n_main, tol):
    """Relative step test: the main unknowns (states, any scale, SI) against their own
    size, each extra unknown (period, parameter) against 1 + its size."""
    x, dx = z[:n_main], dz[:n_main]
    ok = float(np.max(np.abs(dx), initial=0.0)) <= tol * (
        float(np.max(np.abs(x), initial=0.0)) + 1e-12)
    return ok and bool(np.all(np.abs(dz[n_main:]) <= tol * (1.0 + np.abs(z[n_main:]))))


def newton(make_solver, residual, z0, n_main: int, tol: float = 1e-9,
           max_iter: int = 12, min_damping: float = 1.0 / 16) -> NewtonResult:
    """Damped Newton for ``H(z) = 0``, ``z = (x (n_main,), e (k,))``.

    make_solver(z) -> (H, BorderedSolver of the Jacobian at z); residual(z) -> H.
    Converged when the step is small relative to the unknowns (``_converged``). A full
    step that increases |H| is halved down to ``min_damping``.
    """
    z = np.array(z0, float)
    solver, res_norm = None, np.inf
    for it in range(1, max_iter + 1):
        try:
            H, solver = make_solver(z)
        except LINALG_ERRORS as exc:
            return NewtonResult(False, 3, f"singular Newton matrix: {exc}", z, it,
                                res_norm, solver)
        res_norm = float(np.max(np.abs(H)))
        if not np.isfinite(res_norm):
            return NewtonResult(False, 2, "non-finite residual", z, it, res_norm, solver)
        dx, de = solver.solve(-H[:n_main], -H[n_main:])
        dz = np.concatenate([dx, de])
        if not np.all(np.isfinite(dz)):
            return NewtonResult(False, 2, "non-finite Newton step", z, it, res_norm, solver)
        lam = 1.0
        while True:
            trial = z + lam * dz
            new_norm = float(np.max(np.abs(residual(trial))))
            if (np.isfinite(new_norm) and new_norm <= max(res_norm, 1e-12)) or \
                    lam <= min_damping:
                break
            lam /= 2
        z = trial
        if _converged(lam * dz, z, n_main, tol) and np.isfinite(new_norm):
            return NewtonResult(True, 0, "converged", z, it, new_norm, solver)
    return NewtonResult(False, 1, f"no convergence in {max_iter} iterations", z, max_iter,
                        res_norm, solver)


def chord(solver: BorderedSolver, residual, z0, n_main: int, tol: float = 1e-9,
          max_iter: int = 12, memory: int = 3) -> NewtonResult:
    """Chord (simplified Newton) iterations with a fixed factorised Jacobian,
    accelerated by Anderson mixing over the last ``memory`` steps.

    The chord map g(z) = z - J0^-1 H(z) converges linearly at a rate set by how much the
    Jacobian changed since J0 was factored; Anderson mixing combines the last steps
    (least squares on their differences) and needs far fewer iterations. Converged when
    a plain chord step is small (``_converged``); stops as diverging when a step is not
    at least 2x smaller than the previous one.
    """
    z = np.array(z0, float)
    prev = np.inf
    res_norm = np.inf
    solver.refine = 0               # the chord iteration refines by itself
    dZ, dF = [], []                 # differences of iterates and of chord steps
    z_old = f_old = None
    first = float("nan")            # |first correction| / |z| (the main unknowns)
    for it in range(1, max_iter + 1):
        H = residual(z)
        res_norm = float(np.max(np.abs(H)))
        if not np.isfinite(res_norm):
            return NewtonResult(False, 2, "non-finite residual", z, it, res_norm, solver)
        dx, de = solver.solve(-H[:n_main], -H[n_main:])
        f = np.concatenate([dx, de])
        step = float(np.max(np.abs(f)))
        if it == 1:
            first = _amax(dx) / (_amax(z[:n_main]) + 1e-12)
        if not np.isfinite(step) or (it > 1 and step > 0.5 * prev):
            return NewtonResult(False, 4, "chord iteration not contracting", z, it,
                                res_norm, solver, first)
        prev = step
        if _converged(f, z + f, n_main, tol):
            return NewtonResult(True, 0, "converged", z + f, it, res_norm, solver, first)
        if f_old is not None:
            dZ.append(z - z_old)
            dF.append(f - f_old)
            del dZ[:-memory], dF[:-memory]
        z_old, f_old = z, f
        if dF:
            Fm = np.array(dF).T
            gamma = np.linalg.lstsq(Fm, f, rcond=None)[0]
            z = z + f - (np.array(dZ).T + Fm) @ gamma
        else:
            z = z + f
    return NewtonResult(False, 1, f"no convergence in {max_iter} chord iterations", z,
                        max_iter, res_norm, solver, first)

"""Orthogonal collocation of the periodic BVP ``y' = T f(T tau, y, p)``, ``y(0) = y(1)``.

Thesis 2.5.9-2.5.25, AUTO's scheme: on each of ``ntst`` mesh intervals
``[tau_i, tau_i + h_i]`` the solution is the polynomial of degree ``ncol`` through its
values at ``ncol + 1`` equally spaced basis points (the last shared with the next
interval, the last interval's last with the first's first: periodicity is built in),
and the ODE holds at ``ncol`` collocation points per interval: Gauss-Legendre points
(``scheme="gauss"``, superconvergent, A-stable) or Radau IIA points (``"radau"``,
L-stable).

Unknowns ``Y`` (ntst * ncol, n): basis-point values, point ``g = i * ncol + j``
(interval i, basis point j = 0..ncol-1), state index fastest when flattened.
Residual ``R`` (ntst * ncol, n): ``sum_j D_kj / h_i Y_ij - T f(t_ik, y(z_k), p)`` at
collocation point ``k`` of interval ``i``.
The Jacobian dR/dY is scattered from the generated df/dy nonzeros into a CSC matrix
whose pattern is computed once.
"""
from __future__ import annotations

import sys

import numpy as np
import scipy.sparse as sp
from numpy.polynomial import legendre
from scipy.interpolate import CubicSpline


def collocation_points(ncol: int, scheme: str) -> np.ndarray:
    """(ncol,) collocation points in (0, 1]: Gauss-Legendre roots or Radau IIA points
    (the latter end exactly at 1). Started from numpy's and scipy's quadrature nodes and
    polished by Newton's method in extended precision, so that they are correctly
    rounded (not off by the eigenvalue solver's rounding, which varies with the BLAS)."""
    if not 1 <= ncol <= 7:
        raise ValueError(f"ncol must be in 1..7, got {ncol}")
    if scheme == "gauss":
        x = _polish(legendre.leggauss(ncol)[0], lambda t: _legendre(ncol, t))
        return ((x + 1) / 2).astype(float)
    if scheme == "radau":
        # Radau IIA: zeros of P_ncol(x) - P_{ncol-1}(x) on [-1, 1]: x = 1 and the zeros
        # of the Jacobi polynomial P^(1,0)_{ncol-1}
        from scipy.special import roots_jacobi

        def f(t):
            a, da = _legendre(ncol, t)
            b, db = _legendre(ncol - 1, t)
            return a - b, da - db
        inner = _polish(roots_jacobi(ncol - 1, 1.0, 0.0)[0], f) if ncol > 1 else np.zeros(0)
        return np.r_[np.sort(((inner + 1) / 2).astype(float)), 1.0]
    raise ValueError(f"scheme must be 'gauss' or 'radau', got {scheme!r}")


def _legendre(n: int, x):
    """(P_n(x), P_n'(x)) by the three-term recurrence, for |x| < 1."""
    p0, p1 = np.ones_like(x), x
    if n == 0:
        return p0, np.zeros_like(x)
    for k in range(2, n + 1):
        p0, p1 = p1, ((2 * k - 1) * x * p1 - (k - 1) * p0) / k
    return p1, n * (x * p1 - p0) / (x * x - 1)


def _polish(x0, f, steps: int = 4) -> np.ndarray:
    """Newton's method on f(x) -> (value, derivative) from x0, in np.longdouble."""
    x = np.asarray(x0, dtype=np.longdouble)
    for _ in range(steps):
        v, d = f(x)
        x = x - v / d
    return x


def lagrange_matrices(nodes: np.ndarray, points: np.ndarray):
    """Lagrange basis on ``nodes`` (q,) at ``points`` (r,): values (r, q), d/ds (r, q)."""
    q = nodes.size
    V = np.vander(nodes, q, increasing=True)              # (q, q) monomials
    coef = np.linalg.inv(V)                               # column l: basis l's coefficients
    P = np.vander(points, q, increasing=True)
    dP = np.zeros_like(P)
    dP[:, 1:] = P[:, :-1] * np.arange(1, q)
    return P @ coef, dP @ coef


class Basis:
    """Per-interval matrices on the reference interval s in [0, 1].

    s (m+1,): basis points j/m; z (m,): collocation points;
    L (m, m+1), D (m, m+1): basis values and d/ds at z;
    Db (m+1, m+1): d/ds at the basis points; w (m+1,): quadrature weights on s;
    dm (m+1,): coefficients of the m-th derivative (constant on an interval).
    """

    def __init__(self, ncol: int, scheme: str):
        self.m, self.scheme = ncol, scheme
        self.s = np.linspace(0.0, 1.0, ncol + 1)
        self.z = collocation_points(ncol, scheme)
        self.L, self.D = lagrange_matrices(self.s, self.z)
        _, self.Db = lagrange_matrices(self.s, self.s)
        zg, wg = legendre.leggauss(ncol + 1)
        Lg, _ = lagrange_matrices(self.s, (zg + 1) / 2)
        self.w = wg / 2 @ Lg
        coef = np.linalg.inv(np.vander(self.s, ncol + 1, increasing=True))
        self.dm = coef[ncol] * np.prod(np.arange(1, ncol + 1))

    def stability_function(self, z: complex) -> complex:
        """R(z) of the collocation Runge-Kutta method for y' = lambda y, z = lambda h."""
        A = self.butcher_a
        b = self.butcher_b
        m = self.m
        return 1 + z * b @ np.linalg.solve(np.eye(m) - z * A, np.ones(m))

    @property
    def butcher_a(self):
        """Butcher matrix A_kl = int_0^{z_k} l_l(s) ds of the collocation method."""
        V = np.vander(self.z, self.m, increasing=True)
        coef = np.linalg.inv(V)
        k = np.arange(1, self.m + 1)
        return (self.z[:, None] ** k / k) @ coef

    @property
    def butcher_b(self):
        """Butcher weights b_l = int_0^1 l_l(s) ds of the collocation method."""
        V = np.vander(self.z, self.m, increasing=True)
        return (1.0 / np.arange(1, self.m + 1)) @ np.linalg.inv(V)


class Collocation:
    """Collocation of a periodic orbit of ``problem`` on a mesh.

    problem: an OdeProblem; mesh: (ntst+1,) increasing from 0 to 1 (uniform default).
    """

    def __init__(self, problem, ntst: int, ncol: int, scheme: str = "gauss", mesh=None):
        if ntst < 2:
            raise ValueError("ntst must be >= 2")
        self.problem, self.N, self.m, self.n = problem, ntst, ncol, problem.n
        self.scheme = scheme
        self.basis = Basis(ncol, scheme)
        self.mesh = np.linspace(0, 1, ntst + 1) if mesh is None else np.asarray(mesh, float)
        self.h = np.diff(self.mesh)
        N, m = ntst, ncol
        self.n_points = N * m
        self.idx = (np.arange(N)[:, None] * m + np.arange(m + 1)[None, :]) % (N * m)
        self.tau_nodes = (self.mesh[:-1, None] + self.h[:, None] * self.basis.z).ravel()
        self.tau_basis = (self.mesh[:-1, None] + self.h[:, None] * self.basis.s[:-1]).ravel()
        wq = np.zeros(N * m)
        np.add.at(wq, self.idx, self.h[:, None] * self.basis.w[None, :])
        self.weights = wq                                   # (N m,) quadrature on tau
        self.model = problem.model(N * m)
        self._build_block_pattern()
        self.jac = None                          # CSC pattern, built on first assemble
        self._pool = {}                          # reusable large arrays, see _scratch

    def _scratch(self, key, shape) -> np.ndarray:
        """An uninitialised array for ``key``, reusing one of (at most) three earlier
        ones that nothing references any more: a fresh array of 100 MB costs more in page
        faults than filling it (a continuation step holds up to three linearisations:
        the chord matrix, the new point's, and the one of its chord result's solver)."""
        pool = self._pool.setdefault(key, [])
        for a in pool:
            # references: the pool, the loop variable, getrefcount's argument
            if a.shape == shape and sys.getrefcount(a) <= 3:
                return a
        a = np.empty(shape)
        pool.append(a)
        del pool[:-3]
        return a

    def _build_block_pattern(self):
        """Pattern S (union of df/dy's and the diagonal) of the n x n sub-blocks."""
        n = self.n
        spy = self.model["sp_y"]
        ra, ca_ = (np.array(v, dtype=int) for v in spy.get_triplet())
        pat = sp.coo_matrix((np.ones(ra.size), (ra, ca_)), shape=(n, n)) + sp.eye(n)
        pat = pat.tocsr().tocoo()
        self.S_rows, self.S_cols = pat.row, pat.col
        key = {(r, c): k for k, (r, c) in enumerate(zip(pat.row, pat.col))}
        self.posA = np.array([key[(r, c)] for r, c in zip(ra, ca_)], dtype=int)
        self.dmask = (pat.row == pat.col).astype(float)
        self.row_indicator = sp.csr_matrix(
            (np.ones(pat.nnz), (np.arange(pat.nnz), self.S_rows)), shape=(pat.nnz, n))
        self.n_unknowns = self.N * self.m * n
        # dense df/dy: CasADi's nonzeros are column-major, i.e. (df/dy)^T row-major
        self.dense_jacobian = spy.nnz() == n * n
        self._triplets = {key: tuple(np.array(v, dtype=int)
                                     for v in self.model[key].get_triplet())
                          for key in ("sp_p", "sp_t")}

    # ---------------------------------------------------------------- pattern
    def _build_pattern(self):
        """Fixed CSC pattern of dR/dY and the map from block values to its .data."""
        n, N, m = self.n, self.N, self.m
        nS = self.S_rows.size
        i, k, j, s = np.meshgrid(np.arange(N), np.arange(m), np.arange(m + 1),
                                 np.arange(nS), indexing="ij")
        rows = ((i * m + k) * n + self.S_rows[s]).ravel()
        cols = (self.idx[i, j] * n + self.S_cols[s]).ravel()
        size = N * m * n
        keys = cols.astype(np.int64) * size + rows
        uniq, inverse = np.unique(keys, return_inverse=True)
        self.n_unknowns = size
        self._dup = uniq.size != keys.size
        self._inverse = inverse
        self._order = None if self._dup else np.argsort(inverse)
        indices = (uniq % size).astype(np.int32)
        indptr = np.searchsorted(uniq // size, np.arange(size + 1)).astype(np.int32)
        self.jac = sp.csc_matrix((np.zeros(uniq.size), indices, indptr), shape=(size, size))
        self.jac.has_sorted_indices = True

    # ---------------------------------------------------------------- evaluation
    def node_values(self, Y: np.ndarray) -> np.ndarray:
        """Y (N m, n) basis values -> (N, m, n) values at the collocation points."""
        return np.einsum("kj,ijs->iks", self.basis.L, Y[self.idx])

    def derivative_basis(self, Y: np.ndarray) -> np.ndarray:
        """dY/dtau at the basis points, (N m, n), from each point's own interval."""
        Db = self.basis.Db[:-1]                              # (m, m+1)
        d = np.einsum("jl,ils->ijs", Db, Y[self.idx]) / self.h[:, None, None]
        return d.reshape(-1, self.n)

    def period_of(self, T, p):
        """(T, dT/dp) for this problem: forced T(p), or the given T when autonomous."""
        if self.problem.forced:
            return self.problem.period(p)
        return float(T), np.zeros(self.problem.n_p)

    def residual(self, Y, T, p) -> np.ndarray:
        """R (N m n,) of the collocation equations (see module docstring)."""
        T, _ = self.period_of(T, p)
        yc = self.node_values(Y).reshape(-1, self.n)
        f = self.problem_f(T * self.tau_nodes, yc, p)
        dY = np.einsum("kj,ijs->iks", self.basis.D, Y[self.idx]) / self.h[:, None, None]
        return (dY.reshape(-1, self.n) - T * f).ravel()

    def problem_f(self, t, y, p):
        """f at the N m collocation points: (N m, n)."""
        return self.model["f"](t, y, p)[0].reshape(-1, self.n).copy()

    def linearize(self, Y, T, p, assemble=True):
        """Residual and derivatives at (Y, T, p).

        Returns dict: R (N m n,); A: df/dy at the collocation points (N, m, nS) in the
        pattern (S_rows, S_cols) (for a dense df/dy made on first use from At:
        (N, m, n, n) transposes of df/dy, the model's own layout); J: CSC dR/dY
        (N m n, N m n), filled when ``assemble``;
        dT: dR/dT (N m n,) (autonomous problems); dp: dR/dp (N m n, n_p), including the
        dependence of a forced period on p; period: T (s); stiffness:
        max_i h_i T ||df/dy||_inf.
        """
        n, N, m = self.n, self.N, self.m
        Tv, dTdp = self.period_of(T, p)
        yc = self.node_values(Y).reshape(-1, n)
        f, jy, jp, jt = self.model["jac"](Tv * self.tau_nodes, yc, p)
        f = f.reshape(-1, n)
        M = N * m
        if self.dense_jacobian:
            At = self._scratch("At", (N, m, n, n))            # [i, k, b, a] = df_a/dy_b
            At[...] = jy.reshape(N, m, n, n)
            lin = Linearization(At=At, period=Tv)
            rowsum = np.abs(At).sum(axis=2).reshape(M, n)
        else:
            Aexp = np.zeros((M, self.S_rows.size))
            Aexp[:, self.posA] = jy.reshape(M, -1)
            lin = Linearization(A=Aexp.reshape(N, m, -1), period=Tv)
            rowsum = np.abs(Aexp) @ self.row_indicator
        if assemble:
            self.assemble(lin)
        dY = np.einsum("kj,ijs->iks", self.basis.D, Y[self.idx]) / self.h[:, None, None]
        lin["R"] = (dY.reshape(-1, n) - Tv * f).ravel()
        # the size of the terms that cancel in R, for a relative residual: |dY/dtau|,
        # |T f| and, for the terms that cancel inside f (a static deflection's K x
        # against its load), |T| ||df/dy||_inf max|y|
        lin["residual_scale"] = float(np.max(np.abs(dY), initial=0.0) + abs(Tv) * max(
            np.max(np.abs(f), initial=0.0),
            np.max(rowsum, initial=0.0) * np.max(np.abs(yc), initial=0.0)))
        fp = self._dense_from_nz(jp, "sp_p", M)                            # (M, n, n_p)
        ft = self._dense_from_nz(jt, "sp_t", M)[:, :, 0]                   # (M, n)
        dRdT = -(f + Tv * self.tau_nodes[:, None] * ft).ravel()
        dRdp = -Tv * fp.reshape(M * n, -1)
        if self.problem.forced:
            dRdp = dRdp + np.outer(dRdT, dTdp)
        lin["dT"], lin["dp"] = dRdT, dRdp
        lin["stiffness"] = float(np.max(np.repeat(self.h, m) * Tv * rowsum.max(axis=1)))
        lin["row_sums"] = rowsum                                          # (M, n)
        return lin

    def jacobian_norm_bound(self, lin) -> float:
        """An upper bound of ||dR/dY||_inf from the row sums of |df/dy| (no matrix)."""
        N, m, n = self.N, self.m, self.n
        Dsum = np.abs(self.basis.D).sum(axis=1)[None, :] / self.h[:, None]      # (N, m)
        Lsum = np.abs(self.basis.L).sum(axis=1)
        rows = lin["row_sums"].reshape(N, m, n).max(axis=2)
        return float(np.max(Dsum + abs(lin["period"]) * Lsum[None, :] * rows))

    def _dense_from_nz(self, nz, key, M):
        rows, cols = self._triplets[key]
        spars = self.model[key]
        out = np.zeros((M, spars.size1(), spars.size2()))
        if rows.size:
            out[:, rows, cols] = nz.reshape(M, -1)
        return out

    def assemble(self, lin) -> sp.csc_matrix:
        """Write dR/dY into the fixed CSC pattern (self.jac.data) and return it."""
        if self.jac is None:
            self._build_pattern()
        Dh = self.basis.D[None, :, :] / self.h[:, None, None]            # (N, m, m+1)
        blocks = (Dh[..., None] * self.dmask
                  - lin["period"] * self.basis.L[None, :, :, None] * lin["A"][:, :, None, :])
        flat = blocks.ravel()
        if self._dup:
            self.jac.data[:] = np.bincount(self._inverse, weights=flat,
                                           minlength=self.jac.nnz)
        else:
            self.jac.data[:] = flat[self._order]
        lin["J"] = self.jac
        return self.jac

    def _pattern_is_dense_row_major(self) -> bool:
        n = self.n
        if self.S_rows.size != n * n:
            return False
        return bool(np.array_equal(self.S_rows, np.repeat(np.arange(n), n))
                    and np.array_equal(self.S_cols, np.tile(np.arange(n), n)))

    def interval_blocks_sparse(self, lin, i: int):
        """Interval i's block of dR/dY without forming it densely.

        Returns (C0 (m n, n) dense: columns of the interval's first basis point,
        rest (m n, m n) CSC: columns of basis points 1..m). Used to condense sparse
        problems, whose dense blocks would not fit in memory.
        """
        n, m = self.n, self.m
        if not hasattr(self, "_loc"):
            nS = self.S_rows.size
            k, j, s = np.meshgrid(np.arange(m), np.arange(m + 1), np.arange(nS),
                                  indexing="ij")
            self._loc = ((k * n + self.S_rows[s]).ravel(), (j * n + self.S_cols[s]).ravel(),
                         j.ravel() == 0)
        rows, cols, first = self._loc
        Dh = self.basis.D / self.h[i]                                   # (m, m+1)
        vals = (Dh[:, :, None] * self.dmask
                - lin["period"] * self.basis.L[:, :, None] * lin["A"][i][:, None, :]).ravel()
        C0 = np.zeros((m * n, n))
        np.add.at(C0, (rows[first], cols[first]), vals[first])
        rest = sp.csc_matrix((vals[~first], (rows[~first], cols[~first] - n)),
                             shape=(m * n, m * n))
        return C0, rest

    def dense_blocks(self, lin, start_last: bool = False) -> np.ndarray:
        """Per-interval blocks (N, m n, (m+1) n) of dR/dY.

        Rows: collocation point k, state a; columns: basis point j = 0..m of the interval
        (j = m is the next interval's first point), state b; with ``start_last`` the
        columns of j = 0 come last (order 1..m, 0).
        """
        N, m, n = self.N, self.m, self.n
        if self._pattern_is_dense_row_major():
            A = lin["A"].reshape(N, m, n, n)
        else:
            A = np.zeros((N, m, n, n))
            A[:, :, self.S_rows, self.S_cols] = lin["A"]
        order = np.roll(np.arange(m + 1), -1) if start_last else np.arange(m + 1)
        L, D = self.basis.L[:, order], self.basis.D[:, order]
        out = np.empty((N, m, n, m + 1, n))
        np.multiply(-lin["period"] * L[None, :, None, :, None], A[:, :, :, None, :], out=out)
        Dh = D[None, :, :] / self.h[:, None, None]                       # (N, m, m+1)
        diag = np.arange(n)
        out[:, :, diag, :, diag] += Dh[None]
        return out.reshape(N, m * n, (m + 1) * n)

    def dense_jacobians(self, lin) -> np.ndarray:
        """df/dy at the collocation points as dense (N, m, n, n) (a view for a dense
        pattern; built once and kept in ``lin`` otherwise)."""
        N, m, n = self.N, self.m, self.n
        if "At" in lin:
            return lin["At"].transpose(0, 1, 3, 2)
        if self._pattern_is_dense_row_major():
            return lin["A"].reshape(N, m, n, n)
        if "A_dense" not in lin:
            A = np.zeros((N, m, n, n))
            A[:, :, self.S_rows, self.S_cols] = lin["A"]
            lin["A_dense"] = A
        return lin["A_dense"]

    def condensation_blocks(self, lin) -> np.ndarray:
        """The transposes (N, (m+1) n, m n) of ``dense_blocks(lin, start_last=True)``:
        each ``out[i].T`` is interval i's block in LAPACK's column-major layout, for
        ``CondensedLU(..., transposed=True)``."""
        N, m, n = self.N, self.m, self.n
        if "At" in lin:
            At = lin["At"].transpose(0, 2, 1, 3)                         # [i, b, k, a]
        else:
            At = self.dense_jacobians(lin).transpose(0, 3, 1, 2)
        order = np.roll(np.arange(m + 1), -1)
        L, D = self.basis.L[:, order], self.basis.D[:, order]           # [k, j]
        out = self._scratch("blocks", (N, m + 1, n, m, n))               # [i, j, b, k, a]
        np.multiply(-lin["period"] * L.T[None, :, None, :, None], At[:, None], out=out)
        Dh = D.T[None, :, :] / self.h[:, None, None]                     # [i, j, k]
        diag = np.arange(n)
        out[:, :, diag, :, diag] += Dh[None]
        return out.reshape(N, (m + 1) * n, m * n)

    def jacobian_vector(self, lin, x) -> np.ndarray:
        """dR/dY @ x for x (N m n,) or (N m n, k), from df/dy at the nodes (no blocks)."""
        N, m, n = self.N, self.m, self.n
        X = np.asarray(x, float).reshape(N * m, -1)[self.idx]            # (N, m+1, n k)
        nodes = np.matmul(self.basis.L, X)                               # (N, m, n k)
        out = np.matmul(self.basis.D, X)
        out /= self.h[:, None, None]
        k = nodes.shape[2] // n
        A = self.dense_jacobians(lin)
        prod = np.matmul(A, nodes.reshape(N, m, n, k))
        prod *= lin["period"]
        out -= prod.reshape(N, m, n * k)
        return out.reshape(np.shape(x))

    # ---------------------------------------------------------------- profiles
    def inner(self, U: np.ndarray, V: np.ndarray) -> float:
        """int_0^1 <u, v> dtau with basis values U, V (N m, n)."""
        return float(np.einsum("g,gs,gs->", self.weights, U, V))

    def evaluate(self, Y: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """The piecewise polynomial at ``tau`` (q,) in [0, 1] -> (q, n)."""
        tau = np.mod(np.asarray(tau, float), 1.0 + 1e-15)
        i = np.clip(np.searchsorted(self.mesh, tau, side="right") - 1, 0, self.N - 1)
        s = (tau - self.mesh[i]) / self.h[i]
        Lq, _ = lagrange_matrices(self.basis.s, s)
        return np.einsum("qj,qjs->qs", Lq, Y[self.idx[i]])

    def full_profile(self, Y: np.ndarray):
        """(tau (N m + 1,), state (N m + 1, n)): basis points with the endpoint repeated."""
        tau = np.append(self.tau_basis, 1.0)
        return tau, np.vstack([Y, Y[:1]])

    def error_monitor(self, Y: np.ndarray) -> np.ndarray:
        """(N,) estimate of |y^(m+1)| per interval from jumps of the m-th derivative."""
        dm = np.einsum("j,ijs->is", self.basis.dm, Y[self.idx]) / self.h[:, None] ** self.m
        jump = np.abs(np.roll(dm, -1, axis=0) - dm).max(axis=1)
        hmid = (self.h + np.roll(self.h, -1)) / 2
        d = jump / hmid
        return (d + np.roll(d, 1)) / 2

    def adapted_mesh(self, Y: np.ndarray) -> np.ndarray:
        """New (N+1,) mesh equidistributing h_i^(m+1) |y^(m+1)| (the local error)."""
        d = self.error_monitor(Y)
        rho = (d + 1e-12 * max(d.max(), 1e-300)) ** (1.0 / (self.m + 1))
        rho = np.maximum(rho, 0.05 * rho.mean()) if rho.mean() > 0 else np.ones(self.N)
        cum = np.concatenate([[0.0], np.cumsum(rho * self.h)])
        new = np.interp(np.linspace(0, cum[-1], self.N + 1), cum, self.mesh)
        new[0], new[-1] = 0.0, 1.0
        return new


class Linearization(dict):
    """``Collocation.linearize``'s result: a dict whose "A" (df/dy in the block
    pattern) is made from "At" on first use when the model's df/dy is dense."""

    def __missing__(self, key):
        if key == "A" and "At" in self:
            At = self["At"]
            N, m, n, _ = At.shape
            A = np.ascontiguousarray(At.transpose(0, 1, 3, 2)).reshape(N, m, n * n)
            self["A"] = A
            return A
        raise KeyError(key)


def guess_on_mesh(coll: Collocation, state, tau=None) -> np.ndarray:
    """Interpolate a guess (n_time, n) over one period onto the basis points (N m, n).

    tau: (n_time,) in [0, 1]; default uniform, with the endpoint when the first and last
    rows are equal, without it otherwise. Periodic cubic spline (linear for < 4 points).
    """
    state = np.atleast_2d(np.asarray(state, float))
    if state.shape[1] != coll.n:
        raise ValueError(f"guess has {state.shape[1]} states, problem {coll.n}")
    nt = state.shape[0]
    if tau is None:
        closed = nt > 1 and np.allclose(state[0], state[-1])
        tau = np.linspace(0, 1, nt, endpoint=closed)
    tau = np.asarray(tau, float)
    if tau[-1] < 1.0:
        tau = np.append(tau, 1.0)
        state = np.vstack([state, state[:1]])
    else:
        state = state.copy()
        state[-1] = state[0]
    if nt == 1:
        return np.repeat(state[:1], coll.n_points, axis=0)
    if tau.size < 5:
        return np.stack([np.interp(coll.tau_basis, tau, s) for s in state.T], axis=1)
    return CubicSpline(tau, state, bc_type="periodic")(coll.tau_basis)

"""The bordered periodic BVP (thesis 2.5.12): collocation + phase + pseudo-arclength.

Unknowns ``z = (Y (N m n,), [T], [p_free])``: basis-point values, the period (autonomous
problems only) and the free parameter (continuation only). Equations: the collocation
residual, the integral phase condition (2.5.10) ``int <y, y_ref'> dtau = 0`` (autonomous),
and the pseudo-arclength condition (2.5.11) ``<z - z_ref, t_ref>_w - ds = 0`` whose inner
product weights Y by the quadrature weights in tau.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from . import bifurcation as bif
from . import floquet
from .branch import PeriodicOrbit
from .collocation import Collocation, guess_on_mesh
from .newton import (LINALG_ERRORS, SPLU_OPTS, BorderedSolver, CondensedLU, NewtonResult,
                     SparseLU, chord, newton)
from .partitioned import PartitionBreakdown, PartitionedCondensedLU, find_partition
from .pool import background


@dataclass
class Factorization:
    """A linearisation at z and the factorised collocation block.

    lin: Collocation.linearize output; fac: SparseLU or CondensedLU; B: border columns
    (N m n, k) (dR/dT, dR/dp_free); X = A^-1 B.
    """
    z: np.ndarray
    lin: dict
    fac: object
    B: np.ndarray
    X: np.ndarray
    floquet: object = None      # pending floquet.multipliers (``pool.background``)

    def gammas(self, coll) -> np.ndarray:
        """Floquet transfer matrices (N, n, n) at z."""
        if not isinstance(self.fac, SparseLU):
            return self.fac.gammas
        return floquet.transfer_matrices_sparse(coll, self.lin)

    def multipliers(self, coll, floor: float) -> floquet.Multipliers:
        """``floquet.multipliers`` of the transfer matrices at z (those started with the
        factorisation, when ``PeriodicBVP.factor`` was asked for them)."""
        if self.floquet is not None:
            return self.floquet.result()
        return floquet.multipliers(self.gammas(coll), floor=floor)


@dataclass
class PeriodicGuess:
    """An initial orbit for ``solve_periodic``.

    state: (n_time, n) at tau (n_time,) in [0, 1]; period: s (autonomous); params: dict.
    With ``direction`` (n_time, n) and ``free``, ``state`` is a base orbit (a Hopf
    equilibrium, or an orbit at a period doubling traversed twice) and the orbit is found
    by one pseudo-arclength step from it along the tangent (direction, 0, 0), with the
    free parameter free, such that the direction's contribution has maximum ``ds``
    (branch switching). ``mesh``: (ntst+1,) collocation mesh to use, or None.
    """
    state: np.ndarray
    tau: np.ndarray
    period: float | None
    params: dict
    free: str | None = None
    direction: np.ndarray | None = None
    ds: float = 0.0
    mesh: np.ndarray | None = None


# A converged orbit's collocation residual, relative to the size of the terms that
# cancel in it (|dY/dtau| + |T f|), is at rounding level (1e-14 .. 1e-11 seen); Newton's
# step test alone passed a point whose residual was not small against its terms.
RELATIVE_RESIDUAL = 1e-8

# A chord pass that fails after a first correction above this fraction of the unknowns'
# size (max-norms) is not refactored: its start is outside the reach of the linear
# model. On the delta homotopies of thesis_stability_nonlinear's map (states of size
# 1.6-2.5) every failed attempt whose first correction was above 0.26 (up to 1e3) failed
# again after two refactorisations, while refactorisations rescued attempts up to 0.18.
FAR_PREDICTOR = 0.15

# choices made from df/dy's pattern alone (the linear solver, the state partition), per
# (what, sizes, pattern): the same for every problem object of that pattern
_PATTERN_CACHE: dict = {}
FILL_MESH = 8            # intervals of the mesh on which the fill is counted


def _pattern_key(coll) -> tuple:
    """(n, bytes of df/dy's pattern) of a Collocation: the key of ``_PATTERN_CACHE``."""
    return (coll.n, np.asarray(coll.S_rows, np.int64).tobytes(),
            np.asarray(coll.S_cols, np.int64).tobytes())



class PeriodicBVP:
    """Assemble and solve the bordered periodic BVP for one problem and mesh."""

    def __init__(self, problem, p, ntst, ncol, scheme="gauss", mesh=None, free=None,
                 linear_solver="auto"):
        self.problem, self.linear_solver = problem, linear_solver
        self.coll = Collocation(problem, ntst, ncol, scheme, mesh)
        self.p = np.array(p, float)
        self.free = None if free is None else problem.param_index(free)
        self.auto = not problem.forced
        self.nY = self.coll.n_unknowns
        self.n_extra = int(self.auto) + int(self.free is not None)
        self.phase_ref = None           # (N m, n) derivative of the reference orbit
        self.arc = None                 # (z_ref, tangent, ds)
        w = np.repeat(self.coll.weights, problem.n)
        self.w = np.concatenate([w, np.ones(self.n_extra)])

    # ------------------------------------------------------------------ packing
    def pack(self, Y, T=None, pf=None) -> np.ndarray:
        parts = [np.asarray(Y, float).ravel()]
        if self.auto:
            parts.append([T])
        if self.free is not None:
            parts.append([self.p[self.free] if pf is None else pf])
        return np.concatenate(parts)

    def unpack(self, z):
        """(Y (N m, n), T or None, p (n_p,))."""
        Y = z[:self.nY].reshape(-1, self.problem.n)
        T = z[self.nY] if self.auto else None
        p = self.p.copy()
        if self.free is not None:
            p[self.free] = z[-1]
        return Y, T, p

    def set_phase_reference(self, z):
        Y, _, _ = self.unpack(z)
        self.phase_ref = self.coll.derivative_basis(Y)

    def inner(self, a, b) -> float:
        return float(np.sum(self.w * a * b))

    # ------------------------------------------------------------------ system
    def _border_rows(self, z):
        rows, rhs = [], []
        if self.auto:
            row = np.zeros_like(z)
            row[:self.nY] = (self.coll.weights[:, None] * self.phase_ref).ravel()
            rows.append(row)
            rhs.append(row @ z)
        if self.arc is not None:
            z_ref, t_ref, ds = self.arc
            row = self.w * t_ref
            rows.append(row)
            rhs.append(row @ (z - z_ref) - ds)
        return np.array(rows).reshape(-1, z.size), np.array(rhs)

    def residual(self, z) -> np.ndarray:
        Y, T, p = self.unpack(z)
        R = self.coll.residual(Y, T, p)
        return np.concatenate([R, self._border_rows(z)[1]])

    def factor(self, z, multipliers: bool = False) -> "Factorization":
        """Linearise at z and factor the collocation block (solver chosen by
        ``self.linear_solver``: "condensed", "partitioned", "splu" or "auto", see
        ``_auto_solver`` and ``_factor_block``). With ``multipliers`` (a point whose
        orbit will be made), the Floquet multipliers start on a second thread as soon as
        the condensation has made the transfer matrices, beside its cyclic elimination
        (``pool.background``; at once with one thread), for ``orbit``."""
        Y, T, p = self.unpack(z)
        kind = self.linear_solver
        if kind == "partitioned":
            kind = "condensed"
        if kind == "auto":
            kind = self._auto_solver(Y, T, p)
        lin = self.coll.linearize(Y, T, p, assemble=(kind == "splu"))
        pending = []
        on_gammas = None
        if multipliers and kind != "splu":
            floor = self.floquet_floor

            def on_gammas(gammas):
                pending.append(background(floquet.multipliers, gammas, floor=floor))
        fac = self._factor_block(kind, lin, on_gammas)
        fac.norm_inf = self.coll.jacobian_norm_bound(lin)
        cols = []
        if self.auto:
            cols.append(lin["dT"])
        if self.free is not None:
            cols.append(lin["dp"][:, self.free])
        B = np.array(cols).T.reshape(self.nY, -1)
        X = fac.solve(B).reshape(B.shape) if B.shape[1] else B
        return Factorization(z.copy(), lin, fac, B, X, pending[-1] if pending else None)

    @property
    def floquet_floor(self) -> float:
        """The problem's ``floor`` of ``floquet.multipliers`` (0 unless it sets one)."""
        return getattr(self.problem, "floquet_floor", 0.0)

    def _factor_block(self, kind, lin, on_gammas=None):
        """The factorisation of the collocation block: SuperLU ("splu"), or the condensed
        LU, partitioned (``partitioned.PartitionedCondensedLU``) when the states split into
        weakly coupled groups (``self.partition()``) under "auto" or "partitioned", and
        dense otherwise or when a component block breaks down."""
        if kind == "splu":
            return SparseLU(lin["J"])
        coll = self.coll

        def matvec(x):
            return coll.jacobian_vector(lin, x)
        part = self.partition() if self.linear_solver in ("auto", "partitioned") else None
        if part is not None:
            try:
                return PartitionedCondensedLU(coll.dense_jacobians(lin), lin["period"],
                                              coll.basis.L, coll.basis.D, coll.h,
                                              coll.idx, part, matvec, on_gammas)
            except PartitionBreakdown:
                pass
        return CondensedLU(coll.condensation_blocks(lin), coll.idx, self.problem.n,
                           matvec=matvec, transposed=True, on_gammas=on_gammas)

    def partition(self):
        """The ``partitioned.StatePartition`` of the problem's df/dy pattern for this
        ncol, or None when the dense condensation is as cheap (computed once per problem
        and ncol, from the pattern alone, and kept for every problem of that pattern in
        the process: a sweep's jobs rebuild the same problem)."""
        m = self.coll.m
        key = ("partition", m) + _pattern_key(self.coll)
        if key not in _PATTERN_CACHE:
            _PATTERN_CACHE[key] = find_partition(self.coll.S_rows, self.coll.S_cols,
                                                 self.problem.n, m)
        return _PATTERN_CACHE[key]

    def _auto_solver(self, Y, T, p) -> str:
        """"splu" when the sparse LU factors of the collocation Jacobian's pattern hold
        no more entries than the condensed solver's dense interval blocks,
        ``N (m + 1) n^2``, else "condensed". The fill is that of the pattern with
        diagonally dominant values (so SuperLU's ordering and no pivoting decide it): it
        depends on the pattern alone, the same on every machine, run and worker. It is
        counted on a uniform mesh of ``min(N, FILL_MESH)`` intervals, once per pattern
        and ncol: the fill per interval grows with the mesh while the blocks' do not
        (the 200-state rotor-gas-film model, ncol 4: factors / blocks 1.2, 1.8, 2.9,
        2.9, 4.2, 5.1, 6.8 at 4, 6, 8, 12, 16, 20, 24 intervals), so a finer mesh only
        favours the condensed solver more, and the count, 0.5 s at 8 intervals, took
        1.2-8.5 s at 12-24 (each new mesh size of a map's jobs paid it again in each
        worker). That model fills its factors to 6.9e6 entries against 2.4e6 in the
        blocks at 12 intervals, and SuperLU took 2.3-8.9 s per factorisation against
        0.41 s condensed; chains of sparsely coupled modes (no fill: 6.0e4) are the
        other way round (0.009 s against 0.28 s). Judging by one point's df/dy instead,
        as before, missed the fill made by the coupling within the collocation
        intervals. Kept per pattern for the process (``_PATTERN_CACHE``)."""
        N = min(self.coll.N, FILL_MESH)
        key = ("solver", N, self.coll.m) + _pattern_key(self.coll)
        if key not in _PATTERN_CACHE:
            coll = self.coll if N == self.coll.N else \
                Collocation(self.problem, N, self.coll.m, self.coll.scheme)
            Yc = Y if coll is self.coll else np.zeros((coll.n_points, self.problem.n))
            lin = coll.linearize(Yc, T, p, assemble=True)
            blocks = N * (coll.m + 1) * self.problem.n ** 2
            _PATTERN_CACHE[key] = "splu" if lu_pattern_nnz(lin["J"]) <= blocks \
                else "condensed"
        return _PATTERN_CACHE[key]

    def bordered(self, F: "Factorization", z=None) -> BorderedSolver:
        """BorderedSolver of F with the current phase and arclength rows."""
        rows, _ = self._border_rows(F.z if z is None else z)
        C, D = rows[:, :self.nY], rows[:, self.nY:]
        if F.B.shape[1] != C.shape[0]:
            raise ValueError("border: as many extra unknowns as extra equations needed")
        return BorderedSolver(F.fac, F.B, C, D, X=F.X)

    def make_solver(self, z):
        """(H at z, BorderedSolver of the Jacobian at z) for ``newton``."""
        F = self.factor(z)
        self.last = F
        _, rhs = self._border_rows(z)
        return np.concatenate([F.lin["R"], rhs]), self.bordered(F)

    def solve(self, z0, tol=1e-9, max_iter=12):
        """Damped Newton from z0 (a new factorisation per iteration)."""
        return newton(self.make_solver, self.residual, z0, self.nY, tol=tol,
                      max_iter=max_iter)

    def solve_chord(self, F: "Factorization", z0, tol=1e-9, max_iter=12):
        """Chord iterations with the factorisation F (from a nearby point)."""
        try:
            solver = self.bordered(F)
        except LINALG_ERRORS as exc:
            return NewtonResult(False, 3, f"singular chord matrix: {exc}", z0, 0, np.inf)
        return chord(solver, self.residual, z0, self.nY, tol=tol, max_iter=max_iter)

    def solve_refactoring(self, F: "Factorization", z0, tol=1e-9, max_iter=12,
                          refactor: int = 2):
        """Chord iterations with F from z0; when they stop contracting, the Jacobian is
        factored again at the iterate with the smaller residual (the chord's last one,
        or z0) and the chord iterations go on from there, at most ``refactor`` times
        (Shamanskii's variant of Newton: the corrections made so far are kept, not
        thrown away for Newton from z0). ``iterations`` of the result: those of the last
        chord pass plus one per new factorisation (the effort the step control reads,
        as Newton's count would be); ``refactored``: the last factorisation made (at an
        iterate near the result; None without one). No refactorisation when the chord's
        first correction is above ``FAR_PREDICTOR`` of the unknowns' size: the start
        lies outside the linear model's reach (``FAR_PREDICTOR``)."""
        res = self.solve_chord(F, z0, tol=tol, max_iter=max_iter)
        if not res.success and res.first_step > FAR_PREDICTOR:
            res.message += (f" (first correction {res.first_step:.2g} of the unknowns' "
                            f"size: too far to refactor)")
            refactor = 0
        r0 = made = None
        for k in range(refactor):
            if res.success or res.status == 2:
                break
            if r0 is None:
                r0 = float(np.max(np.abs(self.residual(z0))))
            start = res.z if res.residual_norm < r0 else z0
            try:
                F = made = self.factor(start)
            except LINALG_ERRORS:
                break
            res = self.solve_chord(F, start, tol=tol, max_iter=max_iter)
            res.iterations += k + 1
        res.solver, res.refactored = None, made
        return res

    def tangent(self, solver, t_prev=None) -> np.ndarray:
        """Unit tangent (w-norm) from a BorderedSolver whose last row is ``w * t_prev``:
        solves ``[F_z; phase; w t_prev] t = [0; 0; 1]``."""
        q = np.zeros(solver.k)
        q[-1] = 1.0
        solver.refine = 1                       # a direction: 1e-10 is plenty
        tx, te = solver.solve(np.zeros(self.nY), q)
        t = np.concatenate([tx, te])
        t /= np.sqrt(self.inner(t, t))
        if t_prev is not None and self.inner(t, t_prev) < 0:
            t = -t
        return t

    def initial_tangent(self, z, direction=1.0, F=None):
        """Tangent at a solution z, oriented so that the free parameter moves by
        ``sign(direction)``: solves ``[F_z; phase; e_p] t = [0; 0; 1]``."""
        e = np.zeros_like(z)
        e[-1] = 1.0
        self.arc = (z, e, 0.0)
        self.set_phase_reference(z)
        F = self.factor(z) if F is None else F
        t = self.tangent(self.bordered(F, z))
        return t * np.sign(direction) * np.sign(t[-1] if t[-1] != 0 else 1.0)

    # ------------------------------------------------------------------ orbits
    def _orbit_without_multipliers(self, z, res, why) -> PeriodicOrbit:
        Y, T, p = self.unpack(z)
        tau, state = self.coll.full_profile(Y)
        period = self.coll.period_of(T, p)[0]
        return PeriodicOrbit(
            success=False, status=res.status or 3, message=f"{res.message}; {why}",
            period=period, tau=tau, state=state,
            multipliers=np.full(self.problem.n, np.nan + 0j),
            params=dict(zip(self.problem.param_names, p)), stable=False,
            newton_iterations=res.iterations, residual_norm=res.residual_norm,
            ntst=self.coll.N, ncol=self.coll.m, scheme=self.coll.scheme,
            mesh=self.coll.mesh.copy(), z=z.copy())

    def path_orbit(self, z, res, F: "Factorization") -> PeriodicOrbit:
        """A point of a path that needs no stability (a homotopy): the orbit at z without
        multipliers (NaN, ``stable`` False), ``success`` when res converged and the
        residual at z is at most ``RELATIVE_RESIDUAL`` of the equations' terms (their
        size from F, a factorisation at or near z)."""
        Y, T, p = self.unpack(z)
        relative = float(np.max(np.abs(self.coll.residual(Y, T, p)), initial=0.0)) / max(
            F.lin["residual_scale"], np.finfo(float).tiny)
        orb = self._orbit_without_multipliers(z, res, "a path point: no multipliers")
        if res.success and relative <= RELATIVE_RESIDUAL:
            orb.success, orb.status, orb.message = True, 0, res.message
        elif res.success:
            orb.message = f"residual {relative:.2g} relative to the equations' terms, " \
                          f"above {RELATIVE_RESIDUAL:g}"
        return orb

    def orbit(self, z, res, F: "Factorization | None" = None) -> PeriodicOrbit:
        """PeriodicOrbit with multipliers from the factorisation F at z (made if None)."""
        Y, T, p = self.unpack(z)
        try:
            F = self.factor(z, multipliers=True) if F is None else F
            mult = F.multipliers(self.coll, self.floquet_floor)
        except LINALG_ERRORS as exc:           # singular blocks: no multipliers
            return self._orbit_without_multipliers(z, res, str(exc))
        lin = F.lin
        period = lin["period"]
        mu = mult.values
        relative = float(np.max(np.abs(lin["R"]), initial=0.0)) / max(
            lin["residual_scale"], np.finfo(float).tiny)
        if res.success and not relative <= RELATIVE_RESIDUAL:
            res = NewtonResult(False, 5, f"residual {relative:.2g} relative to the "
                               f"equations' terms, above {RELATIVE_RESIDUAL:g}", z,
                               res.iterations, res.residual_norm)
        triv_err = float("nan")
        nontrivial = mu
        if self.auto:
            k = floquet.trivial_index(mu)
            triv_err = float(abs(mu[k] - 1.0))
            nontrivial = np.delete(mu, k)
        stable = not bool(np.any(bif.unstable_multipliers(nontrivial)))
        stiff = lin["stiffness"]
        risk = False
        if self.coll.scheme == "gauss" and stiff > 10.0:
            risk = abs(self.coll.basis.stability_function(-stiff)) > 1e-2
        tau, state = self.coll.full_profile(Y)
        return PeriodicOrbit(
            success=res.success, status=res.status, message=res.message, period=period,
            tau=tau, state=state, multipliers=mu,
            params=dict(zip(self.problem.param_names, p)), stable=stable,
            newton_iterations=res.iterations, residual_norm=res.residual_norm,
            trivial_multiplier_error=triv_err, stiffness=stiff, stiffness_warning=risk,
            floquet_method=mult.method, ntst=self.coll.N, ncol=self.coll.m,
            scheme=self.coll.scheme, mesh=self.coll.mesh.copy(), z=z.copy())


def solve_periodic(problem, guess, params=None, period=None, ntst=40, ncol=4,
                   scheme="gauss", tol=1e-9, max_iter=30, tau=None, mesh=None,
                   free=None, linear_solver="auto") -> PeriodicOrbit:
    """Find a periodic orbit near ``guess`` by Newton on the collocation system.

    guess: (n_time, n_state) over one period (at ``tau``, default uniform), a
    PeriodicGuess (e.g. from a Hopf point), or a PeriodicOrbit.
    params: {name: value} or (n_p,) (may be omitted with a PeriodicGuess or an orbit);
    period: initial period in s (autonomous problems).
    Returns a PeriodicOrbit; ``success`` False (never an exception) when Newton fails.
    """
    direction, ds = None, 0.0
    if isinstance(guess, PeriodicOrbit):
        guess = PeriodicGuess(guess.state, guess.tau, guess.period, guess.params,
                              mesh=guess.mesh)
    if isinstance(guess, PeriodicGuess):
        params = guess.params if params is None else params
        period = guess.period if period is None else period
        tau, mesh = guess.tau, guess.mesh if mesh is None else mesh
        if guess.direction is not None:
            free, direction, ds = guess.free, guess.direction, guess.ds
        guess = guess.state
    if direction is None:
        free = None
    p = problem.param_vector(params)
    if not problem.forced and period is None:
        raise ValueError("autonomous problem: give the initial period")
    bvp = PeriodicBVP(problem, p, ntst, ncol, scheme, mesh, free=free,
                      linear_solver=linear_solver)
    Y0 = guess_on_mesh(bvp.coll, guess, tau)
    z0 = bvp.pack(Y0, period)
    if direction is not None:
        phi = guess_on_mesh(bvp.coll, direction, tau)
        t = np.concatenate([phi.ravel(), np.zeros(bvp.n_extra)])
        norm = np.sqrt(bvp.inner(t, t))
        t /= norm
        step = ds * norm / max(np.max(np.abs(phi)), 1e-300)
        bvp.arc = (z0, t, step)
        z0 = z0 + step * t
    bvp.set_phase_reference(z0)
    res = bvp.solve(z0, tol=tol, max_iter=max_iter)
    try:
        F = bvp.factor(res.z, multipliers=True)
    except LINALG_ERRORS:
        F = None
    orbit = bvp.orbit(res.z, res, F)
    if direction is not None and orbit.success and F is not None:
        orbit.tangent = bvp.tangent(bvp.bordered(F, res.z), bvp.arc[1])
    return orbit


def lu_pattern_nnz(A) -> int:
    """Entries of the sparse LU factors of the pattern of the square sparse matrix A:
    values 1 off the diagonal and the row count + 1 on it (diagonally dominant, so no
    pivoting), ordered as SuperLU orders the collocation matrix (``newton.SPLU_OPTS``)."""
    a = sp.csc_matrix(A, copy=True)
    a.data[:] = 1.0
    n = a.shape[0]
    a = sp.csc_matrix(a + sp.diags(np.asarray(a.sum(axis=1)).ravel() + 1.0))
    lu = splu(a, permc_spec=SPLU_OPTS["permc_spec"], diag_pivot_thresh=0.0)
    return int(lu.L.nnz + lu.U.nnz - n)

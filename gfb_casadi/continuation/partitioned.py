"""Condensation of the collocation block for ODEs whose states split into weakly
coupled groups (docs/numerics.md, "Partitioned condensation").

The dense condensation (``newton.CondensedLU``) factors each interval's block of
interior + end columns, ``m n x m n``, at ``(2/3) (m n)^3`` flops whatever df/dy is. When
the states split into *components* that interact only through a small set of *border*
states (a rotor's velocities coupling two gas films that do not see each other; df/dy
with 7 % nonzeros), each interval's block, ordered component by component and the
border last, is block-arrowhead::

    [ M_11        M_1B ] [w_1]   [r_1 - C0_1 x]
    [      M_22   M_2B ] [w_2] = [r_2 - C0_2 x]
    [ M_B1  M_B2  M_BB ] [w_B]   [r_B - C0_B x]

(w: values at basis points 1..m, x: at point 0). Each ``M_cc`` is factored by LAPACK
with partial pivoting, then the border's Schur complement
``S = M_BB - sum_c M_Bc M_cc^-1 M_cB``; the transfer matrix ``Gamma_i`` (values at point
m per unit start value) follows from one solve per component with the columns of
``C0_c`` that are not zero, and the values at points 1..m-1 per unit start value
(``interior``) from the same solves, so that a solve needs one pass of interval solves,
the cyclic system in the mesh values, and a product with ``interior``. On the 200-state
rotor-gas-film model (two films of 84 states, ncol 4) this is about 5x fewer flops than
the dense condensation.

:func:`find_partition` chooses the border from df/dy's pattern alone (so the choice is
the same on every machine and run): states by decreasing degree in the symmetrised
pattern, the border the leading k of them that minimises the flop count, components
smaller than ``MIN_COMPONENT`` moved to the border. ``None`` when nothing beats the
dense condensation by 2x (a dense df/dy, a chain of modes).

A component whose states couple only to a few neighbours (a gas film's cells around the
bearing: 4 nonzeros per row of its 84 x 84 block) is banded once its states are in
reverse Cuthill-McKee order and each state's m points are kept together: the film's
336 x 336 block then has half-bandwidth 15. Such blocks are factored by LAPACK's banded
LU (``nogil_lapack``, the GIL released) where the flop count, with the banded solves
weighted by ``BAND_SOLVE_WEIGHT``, is below the dense one. On the 200-state model this
makes the two whole films the components and the 32 rotor states the border (before:
a border of 53 with one film cut), and the intervals of a factorisation 0.086 -> 0.059 s
on one thread, 0.056 -> 0.037 s on two (best of 15, back to back).

Pivoting does not cross the components: a component block that is singular or
ill-conditioned (a pivot below ``RCOND_MIN`` times its largest entry) raises
``PartitionBreakdown``, and the caller factors densely instead.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.linalg import lapack
from scipy.sparse.csgraph import connected_components, reverse_cuthill_mckee

from . import nogil_lapack
from .pool import map_intervals

MIN_COMPONENT = 8          # states; smaller components join the border
RCOND_MIN = 1e-12          # smallest pivot / largest entry; below: PartitionBreakdown
GAIN_MIN = 2.0             # the partition must need 2x fewer flops than dense
# A banded solve's flop costs about this many of a dense one: LAPACK's dgbtrs works a
# right-hand side at a time (level 2). On the 200-state rotor-gas-film model (a film's
# block 336 x 336 of half-bandwidth 15, 104 right-hand sides) it took 1.0 ms for 4.3
# Mflop, the dense getrs 0.7 ms for 23.5 Mflop.
BAND_SOLVE_WEIGHT = 8.0


class PartitionBreakdown(sla.LinAlgError):
    """A component block is singular or ill-conditioned: condense densely instead."""


@dataclass(frozen=True)
class StatePartition:
    """components: state indices of each diagonal block, in band order (reverse
    Cuthill-McKee of the block's symmetrised pattern); border: the border's state
    indices (sorted); layouts[c]: the ``_BandLayout`` of component c's block where it
    is factored banded, else None (``bands``: their half-bandwidths, 0 for dense);
    start_columns[c]: the states of point 0 that the rows of
    component c depend on (its own and border neighbours); border_columns[c]: the
    border states that c's rows depend on; border_rows[c]: the border states whose rows
    depend on c (all sorted); flops: estimated factorisation flops per interval, beside
    ``dense_flops`` of the dense condensation; pattern: (rows, cols) (nnz,) of
    df/dy's pattern."""
    components: tuple
    border: np.ndarray
    start_columns: tuple
    border_columns: tuple
    border_rows: tuple
    flops: float
    dense_flops: float
    pattern: tuple = ()        # (rows, cols) of df/dy's nonzeros
    layouts: tuple = ()        # _BandLayout or None per component

    @property
    def bands(self) -> tuple:
        """Half-bandwidth of each component's block, 0 where it is factored densely."""
        return tuple(0 if b is None else b.kl for b in self.layouts) or \
            (0,) * len(self.components)


def _block_cost(mp: int, rhs: int, kl: int) -> float:
    """Flops of the LU and solves (``rhs`` columns) of a component's block of order mp,
    banded with half-bandwidth kl (its solves weighted by ``BAND_SOLVE_WEIGHT``) or
    dense (kl = 0)."""
    if kl:
        return 6.0 * mp * kl * kl + BAND_SOLVE_WEIGHT * 2.0 * mp * (4 * kl + 1) * rhs
    return (2.0 / 3.0) * mp ** 3 + 2.0 * mp ** 2 * rhs


def _cost(comps, p_b, n, m) -> float:
    """Flops per interval of the partitioned factorisation (LU, solves, Schur update);
    comps: (p, q, b_cols, b_rows, kl) per component (states, start columns, border
    columns, border rows, half-bandwidth or 0)."""
    mb = m * p_b
    total = (2.0 / 3.0) * mb ** 3 + 2.0 * mb ** 2 * n
    for p, q, bc, br, kl in comps:
        mp, rhs = m * p, m * bc + q
        total += (_block_cost(mp, rhs, kl) + 2.0 * m * br * mp * rhs
                  + 2.0 * p * m * bc * n)
    return total


def band_order(G, states: np.ndarray, m: int, rhs: int):
    """(states in band order, half-bandwidth kl of the block or 0 for dense).

    G: (n, n) csr, the symmetrised pattern of df/dy without its diagonal; states: a
    component's states; m: points per interval; rhs: its block's right-hand sides. The
    order is reverse Cuthill-McKee's (deterministic for a pattern); with the m points of
    each state together, the block's half-bandwidth is ``m (b + 1) - 1`` for a state
    bandwidth b. Banded when that costs less than dense (``_block_cost``)."""
    sub = G[states][:, states]
    order = reverse_cuthill_mckee(sp.csr_matrix(sub), symmetric_mode=True)
    pos = np.empty(states.size, int)
    pos[order] = np.arange(states.size)
    coo = sub.tocoo()
    b = int(np.max(np.abs(pos[coo.row] - pos[coo.col]), initial=0))
    kl = m * (b + 1) - 1
    mp = m * states.size
    if 2 * kl + 1 >= mp or _block_cost(mp, rhs, kl) >= _block_cost(mp, rhs, 0):
        return np.sort(states), 0
    return states[order], kl


def find_partition(S_rows, S_cols, n: int, m: int) -> StatePartition | None:
    """The cheapest border/component split of the n states (see module docstring).

    S_rows, S_cols: (nnz,) the pattern of df/dy (row a depends on column b); m: the
    collocation points per interval. Returns None when the split does not pay.
    """
    S = sp.csr_matrix((np.ones(len(S_rows)), (S_rows, S_cols)), shape=(n, n))
    S.data[:] = 1.0
    St = sp.csr_matrix(S.T)
    G = ((S + S.T) > 0).astype(float).tolil()
    G.setdiag(0)
    G = sp.csr_matrix(G)
    G.eliminate_zeros()
    degree = np.diff(G.indptr)
    order = np.argsort(-degree, kind="stable")
    dense = (2.0 / 3.0) * (m * n) ** 3 + 2.0 * (m * n) ** 2 * n
    best = None
    for k in range(1, n // 2 + 1):
        border = np.zeros(n, bool)
        border[order[:k]] = True
        rest = np.flatnonzero(~border)
        _, labels = connected_components(G[rest][:, rest], directed=False)
        comps = [rest[labels == c] for c in range(labels.max() + 1)]
        small = [c for c in comps if c.size < MIN_COMPONENT]
        comps = [c for c in comps if c.size >= MIN_COMPONENT]
        if not comps or (len(comps) < 2 and not small):
            continue
        for c in small:
            border[c] = True
        starts, bcols, brows = [], [], []
        for c in comps:
            cols = np.unique(S[c].indices)
            rows = np.unique(St[c].indices)
            starts.append(np.union1d(c, cols))
            bcols.append(cols[border[cols]])
            brows.append(rows[border[rows]])
        banded = [band_order(G, c, m, m * bc.size + q.size)
                  for c, q, bc in zip(comps, starts, bcols)]
        cost = _cost([(c.size, q.size, bc.size, br.size, kl)
                      for c, q, bc, br, (_, kl) in zip(comps, starts, bcols, brows, banded)],
                     int(border.sum()), n, m)
        if best is None or cost < best[0]:
            best = (cost, banded, np.flatnonzero(border), starts, bcols, brows)
    if best is None or best[0] * GAIN_MIN > dense:
        return None
    cost, banded, border, starts, bcols, brows = best
    return StatePartition(tuple(c for c, _ in banded), border, tuple(starts), tuple(bcols),
                          tuple(brows), float(cost), float(dense),
                          (np.asarray(S_rows, int), np.asarray(S_cols, int)),
                          tuple(_BandLayout(c, m, kl, n) if kl else None
                                for c, kl in banded))


def _blocks(A, Dh, W, rows, cols, points):
    """Sub-block (m |rows|, |points| |cols|) of one interval's block of dR/dY.

    A: (m, n, n) df/dy at the interval's collocation points; Dh: (m, m+1) D / h_i;
    W: (m, m+1) -T L; rows, cols: state indices; points: basis points j (0..m).
    Row (k, a): collocation point k, state rows[a]; column (j, b): basis point
    points[j], state cols[b]; value ``Dh[k, j] [rows[a] == cols[b]] + W[k, j]
    A[k, rows[a], cols[b]]``.
    """
    m = A.shape[0]
    sub = np.take(np.take(A, rows, axis=1), cols, axis=2)            # (m, R, C)
    w = np.ascontiguousarray(W[:, points])                            # (m, P)
    out = sub[:, :, None, :] * w[:, None, :, None]                    # (m, R, P, C)
    ia, ib = np.nonzero(rows[:, None] == cols[None, :])
    if ia.size:
        out[:, ia, :, ib] += Dh[None][:, :, points]
    return out.reshape(m * len(rows), len(points) * len(cols))


def _getrf(a, what):
    lu, piv, info = lapack.dgetrf(a)
    if info != 0:
        raise PartitionBreakdown(f"singular {what}")
    return lu, piv


def _ill_conditioned(pivots, largest: float) -> bool:
    """A pivot (the diagonal of U) below ``RCOND_MIN`` times the block's largest |entry|
    (a cheap sign of a near-singular component block)."""
    return bool(np.min(np.abs(pivots)) < RCOND_MIN * largest)


class _BandLayout:
    """Where a banded component's block entries come from and go to.

    The block (m p x m p, point-major: row k p + a is point k, state a of the component,
    its states in band order) is taken state-major (row a m + k), where its
    half-bandwidth is kl, and gathered from df/dy straight into LAPACK's band storage:
    a (3 kl + 1, m p) array, rows kl..3kl the diagonals (``ab[2 kl + r - c, c]`` holds
    entry (r, c)), rows 0..kl-1 room for the fill of the pivoting. ``solve`` permutes
    the right-hand sides' rows (point-major) to state-major and the solution back."""

    def __init__(self, states: np.ndarray, m: int, kl: int, n: int):
        p, size = states.size, m * states.size
        self.kl = kl
        # state-major row s = a m + k is point-major row k p + a
        self.order = (np.arange(m)[None, :] * p + np.arange(p)[:, None]).ravel()
        self.back = np.argsort(self.order)
        r, col = np.meshgrid(np.arange(3 * kl + 1), np.arange(size), indexing="ij")
        row = r - 2 * kl + col                                   # state-major row
        inside = (r >= kl) & (row >= 0) & (row < size)
        self.shape = (3 * kl + 1, size)
        self.at = (col * self.shape[0] + r)[inside]      # slots, Fortran order
        k, a = np.divmod(self.order[row[inside]], p)             # point, state of row
        j, b = np.divmod(self.order[col[inside]], p)             # basis point - 1, state
        self.kj = k * (m + 1) + j + 1                    # into (m, m+1): point, basis point
        self.flat = (k * n + states[a]) * n + states[b]          # into df/dy (m, n, n)
        self.diagonal = np.flatnonzero(a == b)
        self.kj_diagonal = self.kj[self.diagonal]

    def weights(self, W):
        """W (m, m+1) = -T L of a factorisation (``_blocks``) at the band's entries."""
        return W.ravel()[self.kj]

    def factor(self, Ai, Di, weights, what):
        """(band LU, pivots, diagonal of U, largest |entry|) of the block of df/dy Ai
        (m, n, n) with Di (m, m+1) = D / h_i and ``weights(W)`` (``_blocks``' values)."""
        vals = Ai.ravel()[self.flat]
        vals *= weights
        vals[self.diagonal] += Di.ravel()[self.kj_diagonal]
        ab = np.zeros(self.shape[0] * self.shape[1])
        ab[self.at] = vals
        ab = ab.reshape(self.shape, order="F")
        lu, piv, info = nogil_lapack.band_factor(ab, self.kl, self.kl)
        if info != 0:
            raise PartitionBreakdown(f"singular {what}")
        return lu, piv, lu[2 * self.kl], float(np.max(np.abs(vals)))

    def solve(self, lu, piv, R):
        """M^-1 R for point-major R (m p, k)."""
        return nogil_lapack.band_solve(lu, piv, self.kl, self.kl, R[self.order])[self.back]


def _block_solve(band, lu, piv, R):
    """A component block's solve: dense LU factors (band None) or banded ones."""
    if band is None:
        return lapack.dgetrs(lu, piv, R)[0]
    return band.solve(lu, piv, R)


class PartitionedCondensedLU:
    """The condensed factorisation of the periodic collocation block for a
    :class:`StatePartition` (module docstring); the interface of ``CondensedLU``.

    A: (N, m, n, n) df/dy at the collocation points ([i, k, a, b] = df_a/dy_b, model
    units); period: T (model time); L, D: (m, m+1) basis values and derivatives at the
    collocation points; h: (N,) interval lengths in tau; idx: (N, m+1) global basis
    points of each interval; matvec: x -> dR/dY x.
    Attributes: gammas (N, n, n), ``y_{i+1} = Gamma_i y_i``; interior (N, (m-1) n, n),
    the values at basis points 1..m-1 per unit start value (row (j - 1) n + b: point j,
    state b); reduced (CyclicLU). on_gammas: callable(gammas), called once the transfer
    matrices are made, before the cyclic elimination (which only reads them).
    """

    def __init__(self, A, period, L, D, h, idx, part: StatePartition, matvec,
                 on_gammas=None):
        from .newton import CyclicLU
        N, m, n, _ = A.shape
        self.N, self.m, self.n, self.part, self._matvec = N, m, n, part, matvec
        self.idx = idx
        Dh = D[None, :, :] / h[:, None, None]                          # (N, m, m+1)
        W = -period * L
        bd = part.border
        pos = np.full(n, -1)
        pos[bd] = np.arange(bd.size)                 # state -> position in the border
        comps = []
        layouts = part.layouts or (None,) * len(part.components)
        for c, q, bc, br, band in zip(part.components, part.start_columns,
                                      part.border_columns, part.border_rows, layouts):
            # border columns / rows of c at points 1..m, in the border block's order
            cols = (np.arange(m)[:, None] * bd.size + pos[bc][None, :]).ravel()
            rows = (np.arange(m)[:, None] * bd.size + pos[br][None, :]).ravel()
            comps.append({"s": c, "q": q, "bc": bc, "br": br, "bcols": cols,
                          "brows": rows, "MBc": np.empty((N, rows.size, m * c.size)),
                          "band": band,
                          "weights": None if band is None else band.weights(W)})
        gammas = np.empty((N, n, n))
        self._lu_c = [[None] * N for _ in comps]
        self._Y = [np.empty((N, m * c["s"].size, c["bcols"].size)) for c in comps]
        self._lu_S = [None] * N
        flat = np.arange(m)[:, None] * n                               # point offsets
        self._rows_B = (flat + bd[None, :]).ravel()
        for c in comps:
            c["rows"] = (flat + c["s"][None, :]).ravel()
        self.interior = np.empty((N, (m - 1) * n, n))
        self._W, self._Dh = W, Dh
        map_intervals(lambda i: self._factor_interval(i, A[i], comps, gammas), N)
        self._comps = [{"rows": c["rows"], "MBc": c["MBc"], "bcols": c["bcols"],
                        "brows": c["brows"], "band": c["band"]} for c in comps]
        self.gammas = gammas
        if on_gammas is not None:
            on_gammas(gammas)
        self.reduced = CyclicLU(gammas)

    def _factor_interval(self, i, Ai, comps, gammas):
        """Interval i's component LUs, border Schur complement and LU, transfer matrix
        ``gammas[i]`` and ``interior[i]`` (each interval's own slots only, so that the
        intervals may run on threads)."""
        m, n = self.m, self.n
        W, Di = self._W, self._Dh[i]
        inner, first = np.arange(1, m + 1), np.array([0])
        bd = self.part.border
        pb = bd.size
        S = _blocks(Ai, Di, W, bd, bd, inner)                     # (m pB, m pB)
        RB = _blocks(Ai, Di, W, bd, np.arange(n), first)          # (m pB, n)
        Zs = []
        for ci, c in enumerate(comps):
            what = f"component block {ci} in interval {i}"
            if c["band"] is None:
                Mcc = _blocks(Ai, Di, W, c["s"], c["s"], inner)
                lu, piv = _getrf(Mcc, what)
                diag, largest = np.diag(lu), float(np.max(np.abs(Mcc)))
            else:
                lu, piv, diag, largest = c["band"].factor(Ai, Di, c["weights"], what)
            if _ill_conditioned(diag, largest):
                raise PartitionBreakdown(f"ill-conditioned {what}")
            self._lu_c[ci][i] = (lu, piv)
            rhs = np.hstack([_blocks(Ai, Di, W, c["s"], c["bc"], inner),
                             _blocks(Ai, Di, W, c["s"], c["q"], first)])
            MBc = c["MBc"][i]
            MBc[...] = _blocks(Ai, Di, W, c["br"], c["s"], inner)
            YZ = _block_solve(c["band"], lu, piv, rhs)
            nb = c["bcols"].size
            Y, Z = YZ[:, :nb], YZ[:, nb:]                         # (m p, .), (m p, |q|)
            self._Y[ci][i] = Y
            upd = MBc @ YZ                                # (m |br|, nb + |q|)
            S[np.ix_(c["brows"], c["bcols"])] -= upd[:, :nb]
            RB[np.ix_(c["brows"], c["q"])] -= upd[:, nb:]
            Zs.append(Z)
        luS = _getrf(S, f"border block in interval {i}")
        self._lu_S[i] = luS
        XB, _ = lapack.dgetrs(luS[0], luS[1], RB)
        XB = -XB                                                  # (m pB, n)
        gammas[i][bd] = XB[-pb:]
        for ci, c in enumerate(comps):
            p = c["s"].size
            end = -(self._Y[ci][i][-p:] @ XB[c["bcols"]])         # (p, n)
            end[:, c["q"]] -= Zs[ci][-p:]
            gammas[i][c["s"]] = end
        self._interior_of(i, XB, Zs, comps)

    def _interior_of(self, i, XB, Zs, comps):
        """Row i of ``interior``: the values at basis points 1..m-1 of interval i per
        unit start value, from the border's XB (m pB, n) and each component's
        ``-Y XB[bcols] - Z`` (Z on its start columns q)."""
        m, pb = self.m, self.part.border.size
        out = self.interior[i]
        out[self._rows_B[:(m - 1) * pb]] = XB[:(m - 1) * pb]
        for ci, c in enumerate(comps):
            k = (m - 1) * c["s"].size
            u = -(self._Y[ci][i][:k] @ XB[c["bcols"]])                # ((m-1) p, n)
            u[:, c["q"]] -= Zs[ci][:k]
            out[c["rows"][:k]] = u

    def _solve_intervals(self, R):
        """Values at basis points 1..m of every interval with start value 0.

        R: (N, m n, k) right-hand sides at the collocation points (row k n + a:
        point k, state a). Returns (N, m n, k), row (j - 1) n + b: basis point j,
        state b. Gathers and products are batched over the intervals; the LAPACK
        solves run per interval."""
        N = self.N
        out = np.empty_like(R)
        rB = np.take(R, self._rows_B, axis=1)                         # (N, m pB, k)
        us = []
        for ci, c in enumerate(self._comps):
            Rc = np.take(R, c["rows"], axis=1)
            u = np.empty_like(Rc)
            for i in range(N):
                lu, piv = self._lu_c[ci][i]
                u[i] = _block_solve(c["band"], lu, piv, Rc[i])
            rB[:, c["brows"]] -= np.matmul(c["MBc"], u)
            us.append(u)
        wB = np.empty_like(rB)
        for i in range(N):
            wB[i], _ = lapack.dgetrs(self._lu_S[i][0], self._lu_S[i][1], rB[i])
        out[:, self._rows_B] = wB
        for ci, c in enumerate(self._comps):
            us[ci] -= np.matmul(self._Y[ci], wB[:, c["bcols"]])
            out[:, c["rows"]] = us[ci]
        return out

    def solve(self, r):
        """A^-1 r for r (N m n,) or (N m n, k): one pass of interval solves with start
        value 0 (``_solve_intervals``), the cyclic system in the mesh values x_i, and
        the interior values ``w_i + interior[i] x_i`` (a second pass of interval solves
        with the start columns' products subtracted gave the same at twice the reads
        of the LU factors)."""
        r = np.asarray(r, float)
        vec = r.ndim == 1
        N, m, n = self.N, self.m, self.n
        R = r.reshape(N, m * n, -1)
        k = R.shape[2]
        W1 = self._solve_intervals(R)
        x0 = self.reduced.solve(W1[:, (m - 1) * n:])                  # (N, n, k)
        W = np.empty((N, m * n, k))
        W[:, :n] = x0
        W[:, n:] = W1[:, :(m - 1) * n] + np.matmul(self.interior, x0)
        if vec:
            return W.reshape(-1)
        return W.reshape(N * m * n, k)

    def matvec(self, x):
        return self._matvec(x)

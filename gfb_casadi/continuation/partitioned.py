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
``C0_c`` that are not zero. On the 200-state rotor-gas-film model (two films of 84
states, ncol 4) this is about 5x fewer flops than the dense condensation.

:func:`find_partition` chooses the border from df/dy's pattern alone (so the choice is
the same on every machine and run): states by decreasing degree in the symmetrised
pattern, the border the leading k of them that minimises the flop count, components
smaller than ``MIN_COMPONENT`` moved to the border. ``None`` when nothing beats the
dense condensation by 2x (a dense df/dy, a chain of modes).

Pivoting does not cross the components: a component block that is singular or
ill-conditioned (reciprocal condition below ``RCOND_MIN``) raises
``PartitionBreakdown``, and the caller factors densely instead.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.linalg import lapack
from scipy.sparse.csgraph import connected_components

MIN_COMPONENT = 8          # states; smaller components join the border
RCOND_MIN = 1e-11          # below: PartitionBreakdown (dense condensation instead)
GAIN_MIN = 2.0             # the partition must need 2x fewer flops than dense


class PartitionBreakdown(sla.LinAlgError):
    """A component block is singular or ill-conditioned: condense densely instead."""


@dataclass(frozen=True)
class StatePartition:
    """components: state indices (sorted) of each diagonal block; border: the border's
    state indices (sorted); start_columns[c]: the states of point 0 that the rows of
    component c depend on (its own and border neighbours); border_columns[c]: the
    border states that c's rows depend on; border_rows[c]: the border states whose rows
    depend on c (all sorted); flops: estimated factorisation flops per interval, beside
    ``dense_flops`` of the dense condensation."""
    components: tuple
    border: np.ndarray
    start_columns: tuple
    border_columns: tuple
    border_rows: tuple
    flops: float
    dense_flops: float


def _cost(comps, p_b, n, m) -> float:
    """Flops per interval of the partitioned factorisation (LU, solves, Schur update);
    comps: (p, q, b_cols, b_rows) per component (states, start columns, border columns,
    border rows)."""
    mb = m * p_b
    total = (2.0 / 3.0) * mb ** 3 + 2.0 * mb ** 2 * n
    for p, q, bc, br in comps:
        mp, rhs = m * p, m * bc + q
        total += ((2.0 / 3.0) * mp ** 3 + 2.0 * mp ** 2 * rhs + 2.0 * m * br * mp * rhs
                  + 2.0 * p * m * bc * n)
    return total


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
        cost = _cost([(c.size, q.size, bc.size, br.size)
                      for c, q, bc, br in zip(comps, starts, bcols, brows)],
                     int(border.sum()), n, m)
        if best is None or cost < best[0]:
            best = (cost, comps, np.flatnonzero(border), starts, bcols, brows)
    if best is None or best[0] * GAIN_MIN > dense:
        return None
    cost, comps, border, starts, bcols, brows = best
    return StatePartition(tuple(comps), border, tuple(starts), tuple(bcols), tuple(brows),
                          float(cost), float(dense))


def _blocks(A, Dh, TL, rows, cols, points):
    """Sub-blocks (N, m |rows|, |points| |cols|) of the interval blocks of dR/dY.

    A: (N, m, n, n) df/dy at the collocation points; Dh: (N, m, m+1) D / h_i;
    TL: (m, m+1) T L; rows, cols: state indices; points: basis points j (0..m).
    Row (k, a): collocation point k, state rows[a]; column (j, b): basis point
    points[j], state cols[b]; value ``Dh[i, k, j] [rows[a] == cols[b]] - TL[k, j]
    A[i, k, rows[a], cols[b]]``.
    """
    N, m = A.shape[:2]
    sub = A[:, :, rows][:, :, :, cols]                               # (N, m, R, C)
    out = -TL[None, :, None, points, None] * sub[:, :, :, None, :]   # (N, m, R, P, C)
    ia, ib = np.nonzero(rows[:, None] == cols[None, :])
    if ia.size:
        out[:, :, ia, :, ib] += Dh[None][:, :, :, points]
    return out.reshape(N, m * len(rows), len(points) * len(cols))


def _getrf(a, what):
    lu, piv, info = lapack.dgetrf(a)
    if info != 0:
        raise PartitionBreakdown(f"singular {what}")
    return lu, piv


def _rcond(lu, anorm) -> float:
    rcond, info = lapack.dgecon(lu, anorm, norm="1")
    return float(rcond) if info == 0 else 0.0


class PartitionedCondensedLU:
    """The condensed factorisation of the periodic collocation block for a
    :class:`StatePartition` (module docstring); the interface of ``CondensedLU``.

    A: (N, m, n, n) df/dy at the collocation points ([i, k, a, b] = df_a/dy_b, model
    units); period: T (model time); L, D: (m, m+1) basis values and derivatives at the
    collocation points; h: (N,) interval lengths in tau; idx: (N, m+1) global basis
    points of each interval; matvec: x -> dR/dY x.
    Attributes: gammas (N, n, n), ``y_{i+1} = Gamma_i y_i``; reduced (CyclicLU).
    """

    def __init__(self, A, period, L, D, h, idx, part: StatePartition, matvec):
        from .newton import CyclicLU
        N, m, n, _ = A.shape
        self.N, self.m, self.n, self.part, self._matvec = N, m, n, part, matvec
        self.idx = idx
        Dh = D[None, :, :] / h[:, None, None]                          # (N, m, m+1)
        TL = period * L
        inner = np.arange(1, m + 1)
        bd = part.border
        self._A, self._Dh, self._TL = A, Dh, TL
        M_BB = _blocks(A, Dh, TL, bd, bd, inner)
        C0_B = _blocks(A, Dh, TL, bd, np.arange(n), np.array([0]))
        pos = np.full(n, -1)
        pos[bd] = np.arange(bd.size)                 # state -> position in the border
        comps = []
        for c, q, bc, br in zip(part.components, part.start_columns,
                                part.border_columns, part.border_rows):
            # border columns / rows of c at points 1..m, in the border block's order
            cols = (np.arange(m)[:, None] * bd.size + pos[bc][None, :]).ravel()
            rows = (np.arange(m)[:, None] * bd.size + pos[br][None, :]).ravel()
            comps.append({"s": c, "q": q, "bcols": cols, "brows": rows,
                          "Mcc": _blocks(A, Dh, TL, c, c, inner),
                          "McB": _blocks(A, Dh, TL, c, bc, inner),
                          "MBc": _blocks(A, Dh, TL, br, c, inner),
                          "C0": _blocks(A, Dh, TL, c, q, np.array([0]))})
        pb = bd.size
        gammas = np.empty((N, n, n))
        self._lu_c = [[None] * N for _ in comps]
        self._Y = [np.empty((N, m * c["s"].size, c["bcols"].size)) for c in comps]
        self._lu_S = [None] * N
        for i in range(N):
            S = M_BB[i].copy()                                        # (m pB, m pB)
            RB = C0_B[i].copy()                                       # (m pB, n)
            Zs = []
            for ci, c in enumerate(comps):
                Mcc = c["Mcc"][i]
                lu, piv = _getrf(Mcc, f"component block {ci} in interval {i}")
                if _rcond(lu, np.abs(Mcc).sum(axis=0).max()) < RCOND_MIN:
                    raise PartitionBreakdown(f"ill-conditioned component block {ci} "
                                             f"in interval {i}")
                self._lu_c[ci][i] = (lu, piv)
                rhs = np.hstack([c["McB"][i], c["C0"][i]])
                YZ, _ = lapack.dgetrs(lu, piv, rhs)
                nb = c["bcols"].size
                Y, Z = YZ[:, :nb], YZ[:, nb:]                         # (m p, .), (m p, |q|)
                self._Y[ci][i] = Y
                upd = c["MBc"][i] @ YZ                                # (m |br|, nb + |q|)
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
        self._comps = [{"s": c["s"], "MBc": c["MBc"], "bcols": c["bcols"],
                        "brows": c["brows"]} for c in comps]
        self.gammas = gammas
        self.reduced = CyclicLU(gammas)

    def _interval_solve(self, i, R):
        """Values at basis points 1..m (m, n, k) of interval i with start value 0:
        R (m, n, k) the right-hand side at the collocation points."""
        m, k = self.m, R.shape[2]
        bd = self.part.border
        out = np.empty_like(R)
        rB = R[:, bd].reshape(-1, k).copy()
        us = []
        for ci, c in enumerate(self._comps):
            lu, piv = self._lu_c[ci][i]
            u, _ = lapack.dgetrs(lu, piv, R[:, c["s"]].reshape(-1, k))
            rB[c["brows"]] -= c["MBc"][i] @ u
            us.append(u)
        wB, _ = lapack.dgetrs(self._lu_S[i][0], self._lu_S[i][1], rB)
        out[:, bd] = wB.reshape(m, -1, k)
        for ci, c in enumerate(self._comps):
            w = us[ci] - self._Y[ci][i] @ wB[c["bcols"]]
            out[:, c["s"]] = w.reshape(m, -1, k)
        return out

    def _start_product(self, x):
        """C0_i x_i (N, m, n, k) for start values x (N, n, k): the point-0 columns."""
        Ax = np.matmul(self._A, x[:, None])                           # (N, m, n, k)
        return (self._Dh[:, :, 0, None, None] * x[:, None]
                - self._TL[None, :, 0, None, None] * Ax)

    def solve(self, r):
        r = np.asarray(r, float)
        vec = r.ndim == 1
        N, m, n = self.N, self.m, self.n
        R = r.reshape(N, m, n, -1)
        g = np.stack([self._interval_solve(i, R[i])[-1] for i in range(N)])  # (N, n, k)
        x0 = self.reduced.solve(g)                                    # (N, n, k)
        R2 = R - self._start_product(x0)
        W = np.empty((N, m, n, R.shape[3]))
        W[:, 0] = x0
        for i in range(N):
            W[i, 1:] = self._interval_solve(i, R2[i])[:-1]
        if vec:
            return W.reshape(-1)
        return W.reshape(N * m * n, -1)

    def matvec(self, x):
        return self._matvec(x)

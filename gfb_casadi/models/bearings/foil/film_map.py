"""The full (2-D) transient film model as one column function mapped over the mesh.

:meth:`TransientGFB.expressions` builds the full model as one flat SX graph; its exact
Jacobian has ~10^5 operations per bearing and the generated C takes minutes to compile.
Here the same equations are written for one circumferential column: the interior node
``i`` (``i = 1..n_theta-1``) with its neighbours ``i-1``, ``i+1`` (the theta fluxes) and
all axial nodes ``j = 0..n_z`` (the axial flux, the foil's axial mean). The column
function and its dense local Jacobian (small SX) are mapped over the ``n_theta - 1``
columns with ``Function.map(.., "serial")`` (a C loop), and the global sparse Jacobian's
nonzeros are a constant selection (or 0/1 scatter-add) of the local ones. Values and sparsity equal those of the flat graph (to rounding:
only the order of the force sum differs; tests/models/test_film_map.py).

Global input vector ``v`` (n_var,) of one bearing, the variables the model depends on:
``[state (n_state), journal (4: x/c, y/c, d(x/c)/dtau, d(y/c)/dtau), omega_bar, cf_bar]``
and, with a foil base, ``[base (n_theta+1) q_r/c, base_rate (n_theta+1)]``.
Outputs ``[state_rate (n_state), Fbar (2)]``; Jacobian ``(n_state + 2, n_var)``.

Column stencil ``w`` (n_w,) of column ``c = i - 1``, gathered from ``v`` and constants:
``P`` (n_z+1, 3) pressures p/p0 at nodes ``i-1, i, i+1`` (column-major, ambient 1 at
the clamped ends and at ``j = n_z``); foil (mean: 3 values q/c; local: (n_z+1, 3);
rigid: none; ``q_end`` at the clamped ends, see transient.py); journal (4), omega_bar,
cf_bar; with a base ``q_r`` (3) and its rate (3) and, for a flexible foil,
``qr_edge`` (the foil's shape) ``q_r`` on the clamped nodes, 0 elsewhere (the flat model
adds the base there only). Column data (not differentiated): ``cos theta``,
``sin theta`` at the 3 nodes (d (6,)).
Column outputs (n_out,): rates at ``j = 0..n_z-1`` (n_z), foil rates (mean 1, local n_z,
rigid 0), then ``-2 dtheta gauge (cos theta_i, sin theta_i)`` with
``gauge = int_0^1/2 clip(p - 1) dz`` (trapezoid), whose sum over the columns is Fbar.
"""
from __future__ import annotations

import hashlib
from functools import lru_cache

import casadi as ca
import numpy as np
import scipy.sparse

from .reynolds import ReynoldsGrid, smooth_max

# constant entries appended to v for the gathers: ambient pressure, foil at the ends, zero
_ONE, _QEND, _ZERO = 0, 1, 2


class MappedFilm:
    """Mapped column form of one full-model :class:`TransientGFB` (``model="full"``).

    model: the TransientGFB; moved: with a foil base (inputs base, base_rate).
    Attributes: ``n_state``, ``n_var`` (see the module docstring), ``function``
    (MX ``(state, journal, omega_bar, foil_damping[, base, base_rate]) -> (state_rate,
    force)``), ``jacobian`` (the same inputs -> ``(state_rate, force, d(state_rate,
    force)/dv`` (n_state + 2, n_var) sparse)).
    """

    def __init__(self, model, moved: bool = False):
        if model.model != "full":
            raise ValueError("MappedFilm needs model='full'")
        self.m, self.moved = model, bool(moved)
        self.n, self.nz = model.n_theta, model.n_z
        self.n_cols = self.n - 1
        self.n_state = model.n_state
        self.n_var = self.n_state + 6 + (2 * (self.n + 1) if self.moved else 0)
        self.n_foil_out = (0 if model.rigid_foil else
                           1 if model.foil_model == "mean" else self.nz)
        self.n_out = self.nz + self.n_foil_out + 2
        tag = hashlib.sha256(repr((model, self.moved)).encode()).hexdigest()[:10]
        self.tag = f"gfb_film_{tag}"
        self._column, self._n_w = self._column_functions()
        self._idx = self._gather_index()
        self._rows, self._sp, self._select = self._jacobian_scatter()
        self.function, self.jacobian = self._mapped_functions()

    # ---- the column ------------------------------------------------------------------
    def _column_functions(self):
        """(g, g_jac), n_w: SX Functions of one column ``(w (n_w,), d (6,))``: g ->
        outputs (n_out,); g_jac -> (outputs, the nonzeros of dg/dw (nnz_loc,) in the CCS
        order of ``self.local_sparsity``)."""
        m, nz, d = self.m, self.nz, self.m.clamp_width
        P = ca.SX.sym("P", nz + 1, 3)
        parts = [ca.vec(P)]
        if m.rigid_foil:
            Q = None
        elif m.foil_model == "mean":
            Q = ca.SX.sym("Q", 1, 3)
        else:
            Q = ca.SX.sym("Q", nz + 1, 3)
        if Q is not None:
            parts.append(ca.vec(Q))
        jn, ob, cf = ca.SX.sym("journal", 4), ca.SX.sym("omega_bar"), ca.SX.sym("cf_bar")
        parts += [jn, ob, cf]
        qr = qrt = qre = None
        if self.moved:
            qr, qrt = ca.SX.sym("qr", 1, 3), ca.SX.sym("qrt", 1, 3)
            parts += [qr.T, qrt.T]
            if Q is not None:                        # the base where the foil is clamped
                qre = ca.SX.sym("qr_edge", *Q.shape)
                parts.append(ca.vec(qre))
        w = ca.vertcat(*parts)
        dat = ca.SX.sym("d", 6)
        cos, sin = dat[:3].T, dat[3:].T                                   # (1, 3)
        out = ca.vertcat(*self._column_expressions(P, Q, jn, ob, cf, qr, qrt, qre, cos,
                                                             sin, d))
        jac = ca.jacobian(out, w)
        self.local_sparsity = jac.sparsity()
        g = ca.Function(f"{self.tag}_col", [w, dat], [out], ["w", "d"], ["out"])
        gj = ca.Function(f"{self.tag}_col_jac", [w, dat], [out, ca.vertcat(*jac.nonzeros())],
                         ["w", "d"], ["out", "jac_nz"])
        return (g, gj), w.numel()

    def _column_expressions(self, P, Q, jn, ob, cf, qr, qrt, qre, cos, sin, d):
        """Outputs of one column, as in :meth:`TransientGFB.expressions` (full model).

        P (nz+1, 3) pressures; Q foil (1, 3) mean / (nz+1, 3) local / None rigid, q_end
        at clamped ends; jn (4,); ob, cf scalars; qr, qrt (1, 3) base or None; qre (shape
        of Q) the base on the clamped nodes, 0 elsewhere; cos, sin (1, 3) at nodes i-1,
        i, i+1. Returns [rate (nz,), foil rate, gauge cos, gauge sin].
        """
        m, nz = self.m, self.nz
        grid = ReynoldsGrid(m.n_theta, nz, m.foil_start_angle, z_lower="symmetry")
        xj, yj, vx, vy = jn[0], jn[1], jn[2], jn[3]
        wz = np.full(nz + 1, 0.5 / nz)
        wz[[0, -1]] *= 0.5
        p = P.T                                                         # (3, nz+1) nodes x z
        ht_geo = -vx * cos - vy * sin                                   # (1, 3)
        la2 = (m.radius / m.length) ** 2
        if m.foil_model == "mean":
            if m.rigid_foil:
                q = qr if qr is not None else ca.SX.zeros(1, 3)
            else:
                q = Q + qre if qre is not None else Q
            h = 1 - xj * cos - yj * sin + q                             # (1, 3)
            pm = 2 * ((p[1, :] - 1) @ ca.DM(wz))
            if m.rigid_foil:
                qt = qrt[1] if qrt is not None else ca.SX(0)
            elif qr is not None:
                qt = (smooth_max(pm, d) - m.kf_bar * (q[1] - qr[1])) / cf + qrt[1]
            else:
                qt = (smooth_max(pm, d) - m.kf_bar * q[1]) / cf
            hf = ca.repmat(h.T, 1, nz + 1)                              # (3, nz+1)
            hti = ca.repmat(ht_geo[1] + qt, 1, nz + 1)                  # (1, nz+1)
            foil = [] if m.rigid_foil else [qt]
        else:
            qf = ca.SX.zeros(3, nz + 1) if m.rigid_foil else Q.T
            if qr is not None:
                qf = qf + (ca.repmat(qr.T, 1, nz + 1) if m.rigid_foil else qre.T)
            pc, qc = p[1, :], qf[1, :]
            if m.rigid_foil:
                qt = (qrt[1] + 0 * qc) if qrt is not None else 0 * qc
            elif qr is not None:
                qt = (smooth_max(pc - 1, d) - m.kf_bar * (qc - qr[1])) / cf + qrt[1]
            else:
                qt = (smooth_max(pc - 1, d) - m.kf_bar * qc) / cf
            hf = ca.repmat((1 - xj * cos - yj * sin).T, 1, nz + 1) + qf
            hti = ht_geo[1] + qt
            foil = [] if m.rigid_foil else [qt[:, :-1].T]
        a = p * hf ** 3
        flux = grid.theta_flux(a, p, ob * hf, m.couette)               # (2, nz+1)
        res = grid.theta_divergence(flux)[:, :-1]
        res = res + la2 * grid.z_diffusion(a, p)[1:2, :]                # (1, nz)
        pi, hi = p[1:2, :-1], hf[1:2, :-1]
        rate = ((0.5 * res - pi * hti[:, :-1]) / hi).T
        clip = (lambda v: smooth_max(v, d)) if m.subambient_forces == "discard" else (lambda v: v)
        gauge = clip(p[1:2, :-1] - 1) @ ca.DM(wz[:-1])
        fac = -2 * grid.dtheta                          # Fbar = -2 dtheta sum gauge (cos, sin)
        return [rate, *foil, fac * (gauge * cos[1]), fac * (gauge * sin[1])]

    # ---- gathers and scatters -----------------------------------------------------------
    def _gather_index(self) -> np.ndarray:
        """(n_w, n_cols) int: the entry of ``[v; constants]`` each stencil input takes."""
        m, n, nz, ns = self.m, self.n, self.nz, self.n_state
        const = self.n_var + np.array([_ONE, _QEND, _ZERO])
        cols = []
        for c in range(self.n_cols):
            nodes = (c, c + 1, c + 2)                                   # theta indices
            idx = []
            for k in nodes:                                             # P, column-major
                for j in range(nz + 1):
                    inner = 0 < k < n and j < nz
                    idx.append((k - 1) * nz + j if inner else const[_ONE])
            if not m.rigid_foil:
                npres = m.n_pressure
                if m.foil_model == "mean":
                    for k in nodes:
                        idx.append(npres + k - 1 if 0 < k < n else const[_QEND])
                else:
                    for k in nodes:
                        for j in range(nz + 1):
                            inner = 0 < k < n and j < nz
                            idx.append(npres + (k - 1) * nz + j if inner else const[_QEND])
            idx += list(range(ns, ns + 6))                              # journal, ob, cf
            if self.moved:
                base = ns + 6
                idx += [base + k for k in nodes] + [base + n + 1 + k for k in nodes]
                if not m.rigid_foil:                 # qr_edge
                    zero = const[_ZERO]
                    if m.foil_model == "mean":
                        idx += [base + k if k in (0, n) else zero for k in nodes]
                    else:
                        idx += [base + k if k in (0, n) or j == nz else zero
                                for k in nodes for j in range(nz + 1)]
            cols.append(idx)
        out = np.array(cols, dtype=np.int64).T
        assert out.shape[0] == self._n_w
        return out

    def _output_rows(self) -> np.ndarray:
        """(n_out, n_cols) int: global output row of each column output (n_state: Fx)."""
        nz, npres, ns = self.nz, self.m.n_pressure, self.n_state
        rows = np.empty((self.n_out, self.n_cols), dtype=np.int64)
        for c in range(self.n_cols):
            rows[:nz, c] = c * nz + np.arange(nz)
            if self.n_foil_out == 1:
                rows[nz, c] = npres + c
            elif self.n_foil_out:
                rows[nz:2 * nz, c] = npres + c * nz + np.arange(nz)
            rows[-2:, c] = [ns, ns + 1]
        return rows

    def _jacobian_scatter(self):
        """Global rows (n_out, n_cols) of the outputs, the Jacobian's sparsity
        (n_state + 2, n_var) and either the index (nnz,) of each Jacobian nonzero in
        vec(local nonzeros (nnz_loc, n_cols)) or, when two local entries fall on one
        global entry, the 0/1 scatter-add matrix (nnz, nnz_loc * n_cols)."""
        rows = self._output_rows()
        loc_r, loc_c = self.local_sparsity.get_triplet()
        loc_r, loc_c = np.asarray(loc_r), np.asarray(loc_c)
        nloc = loc_r.size
        R = rows[loc_r, :]                                             # (nloc, n_cols)
        C = self._idx[loc_c, :]
        pos = np.arange(nloc)[:, None] + nloc * np.arange(self.n_cols)[None, :]
        keep = C < self.n_var                                          # constants: no entry
        R, C, pos = R[keep], C[keep], pos[keep]
        nrow = self.n_state + 2
        key, where = np.unique(C * nrow + R, return_inverse=True)     # CCS order
        sp = ca.Sparsity.triplet(nrow, self.n_var, (key % nrow).tolist(), (key // nrow).tolist())
        if key.size == pos.size:            # one local entry per global one: a selection
            select = np.empty(key.size, dtype=np.int64)
            select[where] = pos
            return rows, sp, select
        # with a foil base, qr and qr_edge both read the base at the clamped ends
        S = scipy.sparse.csc_matrix((np.ones(pos.size), (where, pos)),
                                    shape=(key.size, nloc * self.n_cols))
        return rows, sp, ca.DM(S)

    # ---- mapped functions ---------------------------------------------------------------
    def _mapped_functions(self):
        """(function, jacobian) MX Functions (see the class docstring): the stencils W
        (n_w, n_cols) gathered from [inputs; 1, q_end, 0], the column functions mapped."""
        m, ns = self.m, self.n_state
        g, gj = self._column
        s, jn = ca.MX.sym("state", ns), ca.MX.sym("journal", 4)
        ob, cf = ca.MX.sym("omega_bar"), ca.MX.sym("foil_damping")
        ins = [s, jn, ob, cf]
        names = ["state", "journal", "omega_bar", "foil_damping"]
        if self.moved:
            ins += [ca.MX.sym("base", self.n + 1), ca.MX.sym("base_rate", self.n + 1)]
            names += ["base", "base_rate"]
        q_end = 0.0 if m.rigid_foil else m.compliance * float(smooth_max(0.0, m.clamp_width))
        v = ca.vertcat(*ins, ca.DM([1.0, q_end, 0.0]))
        W = ca.reshape(v[self._idx.T.ravel().tolist()], self._n_w, self.n_cols)
        th = m.theta
        D = ca.DM(np.vstack([np.cos(th[np.arange(3)[:, None] + np.arange(self.n_cols)]),
                             np.sin(th[np.arange(3)[:, None] + np.arange(self.n_cols)])]))
        out = g.map(f"{self.tag}_map", "serial", self.n_cols, [], [])(W, D)
        fun = ca.Function(f"{self.tag}", ins, list(self._outputs(out)), names,
                          ["state_rate", "force"])
        out, jl = gj.map(f"{self.tag}_jac_map", "serial", self.n_cols, [], [])(W, D)
        if isinstance(self._select, np.ndarray):
            nz = ca.vec(jl)[self._select.tolist()]
        else:
            nz = ca.mtimes(self._select, ca.vec(jl))
        jac = ca.Function(f"{self.tag}_jac", ins, [*self._outputs(out), ca.MX(self._sp, nz)],
                          names, ["state_rate", "force", "jacobian"])
        return fun, jac

    def _outputs(self, out):
        """(state_rate (n_state,), Fbar (2,)) from the mapped column outputs (n_out, n_cols)."""
        nr = self.nz + self.n_foil_out
        order = np.argsort(self._rows[:nr, :].T.ravel())               # column-major -> state
        rate = ca.vec(out[:nr, :])[order.tolist()]
        force = ca.sum2(out[nr:, :])
        return rate, force


@lru_cache(maxsize=16)
def mapped_film(model, moved: bool = False) -> MappedFilm:
    """The (shared) :class:`MappedFilm` of a full-model TransientGFB: equal bearings share
    one set of Functions, so generated C holds them once."""
    return MappedFilm(model, moved)

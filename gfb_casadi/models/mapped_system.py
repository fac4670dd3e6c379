"""Rotor-bearing system functions with full-film bearings as calls of their mapped film.

A system with full (2-D) film bearings (``TransientGFB(model="full")``) is split into
an outer SX part, small and flat: the rotor, linear and reduced bearings and the
coupling, ``rhs = R(t, y, p, B_1, .., B_k)``; the inputs of each full bearing
``V_k = I_k(t, y, p)`` (n_var_k,) = ``[state, journal, omega_bar, cf_bar[, base,
base_rate]]`` (see :mod:`gfb_casadi.models.bearings.foil.film_map`); and the bearings'
outputs ``B_k = [state_rate_k; Fbar_k]`` (n_state_k + 2,) from their mapped film
functions (MX calls, generated once per distinct bearing). The Jacobian is the chain
rule with the films' assembled sparse Jacobians ``dB_k/dV_k``:

    d rhs/d x = dR/dx + sum_k dR/dB_k (dB_k/dV_k dV_k/dx),   x in (t, y, p),

every factor exact (SX Jacobians of the small parts), so values and sparsity equal
those of the flat graph's ``jacobian(rhs, y)`` (to rounding).
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse

from gfb_casadi.models.bearings.foil.film_map import mapped_film

IN_NAMES = ["t", "y", "p"]


def full_film_bearings(system) -> list[int]:
    """Indices (in ``system.bearings``) of the foil bearings on the full film model."""
    return [i for i, b in enumerate(system.bearings)
            if getattr(b, "model", None) is not None and getattr(b.model, "model", "") == "full"]


class MappedSystem:
    """The functions of a RotorBearingSystem whose full-film bearings are mapped calls.

    system: the RotorBearingSystem (its ``expressions`` with ``external``). Methods give
    MX Functions of ``(t (1,), y (n_state,), p (n_param,))``: :meth:`rhs_functions`
    (``f``, ``jac`` with dfdy, ``forces``) and :meth:`dae_functions` (CasADi's
    integrator oracle and the Jacobian function it loads, ``jac_<name>``).
    """

    def __init__(self, system):
        self.system = system
        self.full = full_film_bearings(system)
        t = ca.SX.sym("t")
        y = ca.SX.sym("y", system.n_state)
        p = ca.SX.sym("p", system.n_param)
        self.films = {i: mapped_film(system.bearings[i].model, system.bearings[i].ring is not None)
                      for i in self.full}
        ext = {i: (ca.SX.sym(f"rate_{i}", self.films[i].n_state), ca.SX.sym(f"force_{i}", 2))
               for i in self.full}
        rhs, forces = system.expressions(t, y, p, external=ext, folded=True)
        B = [ca.vertcat(*ext[i]) for i in self.full]
        V = [ca.vertcat(*ext["inputs"][i]) for i in self.full]
        tp = [t, y, p]
        nm = system.name
        b_names = [f"bearing_{i}" for i in self.full]
        self.outer = ca.Function(f"{nm}_outer", tp + B, [rhs, forces], IN_NAMES + b_names,
                                 ["f", "forces"])
        self.outer_jac = ca.Function(
            f"{nm}_outer_jac", tp + B,
            [ca.jacobian(rhs, x) for x in tp] + [ca.jacobian(rhs, b) for b in B],
            IN_NAMES + b_names, ["dfdt", "dfdy", "dfdp"] + [f"dfd{b}" for b in b_names])
        self.inner = ca.Function(f"{nm}_inner", tp, V, IN_NAMES, [f"v_{i}" for i in self.full])
        self.inner_jac = ca.Function(
            f"{nm}_inner_jac", tp, [ca.jacobian(v, x) for v in V for x in tp], IN_NAMES,
            [f"dv_{i}d{x}" for i in self.full for x in IN_NAMES])
        self._chain = self._constant_chain(rhs, y, B, V)
        self._dfdy_map = None

    @staticmethod
    def _constant_chain(rhs, y, B, V):
        """``(dR/dB_k, dV_k/dy)`` as DM when all are constant (rotor coupled linearly to the
        bearings, journals linear in y: every system without a ring phase in y), else None."""
        mats = [ca.jacobian(rhs, b) for b in B] + [ca.jacobian(v, y) for v in V]
        if not all(m.is_constant() for m in mats):
            return None
        mats = [ca.evalf(m) for m in mats]
        return mats[:len(B)], mats[len(B):]

    def _dfdy_linear_map(self, sp_y, sp_jacs, sp_out):
        """Constant sparse L with ``nz(dfdy) = L @ [nz(dR/dy); nz(J_1); ..]`` (CCS orders):
        dR/dy placed, and ``vec(C1 J C2) = (C2^T kron C1) vec(J)`` with the constant
        ``C1 = dR/dB_k``, ``C2 = dV_k/dy`` restricted to the nonzeros of J_k and of dfdy."""
        nrow = sp_out.size1()
        out_lin = _linear_index(sp_out)                  # ascending (column-major)
        blocks = [_placement(out_lin, _linear_index(sp_y))]
        for C1, C2, sp in zip(*self._chain, sp_jacs):
            K = scipy.sparse.kron(C2.sparse().T, C1.sparse(), format="csr")
            assert K.shape[0] == nrow * sp_out.size2()
            blocks.append(K[out_lin, :].tocsc()[:, _linear_index(sp)])
        return ca.DM(scipy.sparse.hstack(blocks, format="csc"))

    def _split(self, i, v):
        """The film inputs (state, journal, omega_bar, cf_bar[, base, base_rate]) of V_i."""
        film = self.films[i]
        ns, n1 = film.n_state, film.n + 1
        offs = [0, ns, ns + 4, ns + 5, ns + 6] + ([ns + 6 + n1, ns + 6 + 2 * n1]
                                                  if film.moved else [])
        return ca.vertsplit(v, offs)

    def _symbols(self):
        t = ca.MX.sym("t")
        y = ca.MX.sym("y", self.system.n_state)
        p = ca.MX.sym("p", self.system.n_param)
        return t, y, p

    def _evaluate(self, t, y, p, derivatives=()):
        """rhs, forces and ``{x: d rhs/dx}`` for x in ``derivatives`` (of "t", "y", "p")."""
        V = self.inner(t, y, p)
        V = [V] if isinstance(V, ca.MX) else list(V)
        B, J = [], []
        for i, v in zip(self.full, V):
            args = self._split(i, v)
            if derivatives:
                rate, force, jac = self.films[i].jacobian(*args)
                J.append(jac)
            else:
                rate, force = self.films[i].function(*args)
            B.append(ca.vertcat(rate, force))
        rhs, forces = self.outer(t, y, p, *B)
        if not derivatives:
            return rhs, forces, {}
        dR = self.outer_jac(t, y, p, *B)
        dV = self.inner_jac(t, y, p)
        dV = [dV] if isinstance(dV, ca.MX) else list(dV)
        out = {}
        for k, x in enumerate(IN_NAMES):
            if x not in derivatives:
                continue
            d = dR[k]
            for n, jac in enumerate(J):
                d = d + ca.mtimes(dR[3 + n], ca.mtimes(jac, dV[3 * n + k]))
            if x == "y" and self._chain is not None:     # the same, as one sparse product
                if self._dfdy_map is None:
                    self._dfdy_map = self._dfdy_linear_map(
                        dR[1].sparsity(), [j.sparsity() for j in J], d.sparsity())
                nz = ca.vertcat(*(_nonzeros(m) for m in [dR[1], *J]))
                d = ca.MX(d.sparsity(), ca.mtimes(self._dfdy_map, nz))
            out[x] = d
        return rhs, forces, out

    def rhs_functions(self) -> list[ca.Function]:
        """``<name>_f(t, y, p) -> f``, ``<name>_jac -> (f, dfdy)``, ``<name>_forces ->
        forces`` (as :attr:`RotorBearingSystem.functions`)."""
        nm = self.system.name
        t, y, p = self._symbols()
        rhs, forces, _ = self._evaluate(t, y, p)
        rhs_j, _, d = self._evaluate(t, y, p, ("y",))
        return [ca.Function(f"{nm}_f", [t, y, p], [rhs], IN_NAMES, ["f"]),
                ca.Function(f"{nm}_jac", [t, y, p], [rhs_j, d["y"]], IN_NAMES, ["f", "dfdy"]),
                ca.Function(f"{nm}_forces", [t, y, p], [forces], IN_NAMES, ["forces"])]

    def dae_functions(self) -> list[ca.Function]:
        """The integrator oracle ``<name>_dae(t, x, z, p, u) -> (ode, alg, quad, zero)``
        and ``jac_<name>_dae`` with the inputs and outputs of ``Function.jacobian()``
        (the blocks of ode by t, x, p; the empty z, u, alg, quad and zero blocks)."""
        name = f"{self.system.name}_dae"
        t, y, p = self._symbols()
        z, u, e = ca.MX.sym("z", 0), ca.MX.sym("u", 0), ca.MX(0, 1)
        ins, in_names = [t, y, z, p, u], ["t", "x", "z", "p", "u"]
        rhs, _, _ = self._evaluate(t, y, p)
        f = ca.Function(name, ins, [rhs, e, e, e], in_names, ["ode", "alg", "quad", "zero"])
        rhs_j, _, d = self._evaluate(t, y, p, ("t", "y", "p"))
        outs = {"ode": rhs_j, "alg": e, "quad": e, "zero": e}
        nominal = [ca.MX.sym(f"out_{k}", v.sparsity()) for k, v in outs.items()]
        wrt = {"t": "t", "x": "y", "p": "p"}
        blocks, names = [], []
        for k, v in outs.items():
            for x, s in zip(in_names, ins):
                if k == "ode" and x in wrt:
                    blk = d[wrt[x]]
                else:
                    blk = ca.MX(v.numel(), s.numel())
                blocks.append(blk)
                names.append(f"jac_{k}_{x}")
        jac = ca.Function(f"jac_{name}", ins + nominal, blocks,
                          in_names + [f"out_{k}" for k in outs], names)
        return [f, jac]


def _nonzeros(m: ca.MX) -> ca.MX:
    """The nonzeros of ``m`` as a column (CCS order), without a copy."""
    return ca.sparsity_cast(m, ca.Sparsity.dense(m.nnz(), 1))


def _linear_index(sp: ca.Sparsity) -> np.ndarray:
    """Column-major linear index ``col * n_row + row`` of each nonzero (CCS order)."""
    rows, cols = sp.get_triplet()
    return np.asarray(cols, dtype=np.int64) * sp.size1() + np.asarray(rows, dtype=np.int64)


def _placement(out_lin: np.ndarray, lin: np.ndarray) -> scipy.sparse.csc_matrix:
    """0/1 matrix (len(out_lin), len(lin)) putting each entry at its place in out_lin."""
    pos = np.searchsorted(out_lin, lin)
    assert np.array_equal(out_lin[pos], lin)
    return scipy.sparse.csc_matrix((np.ones(lin.size), (pos, np.arange(lin.size))),
                                   shape=(out_lin.size, lin.size))

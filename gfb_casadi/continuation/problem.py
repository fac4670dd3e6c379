"""OdeProblem: any CasADi ODE ``y' = f(t, y, p)``, autonomous or periodically forced.

Autonomous: ``f`` does not depend on ``t``; the period ``T`` is an unknown, fixed by the
integral phase condition (thesis 2.5.10). Forced: ``f`` depends on ``t`` explicitly with
known period ``T(p)`` (a number or a CasADi expression of ``p``); no phase condition.
Quasi-periodically forced: ``f(theta1, theta2, y, p)`` depends on two phase symbols
(``phases=(theta1, theta2)``, no ``t``), for invariant tori (``torus.solve_torus``).
``autonomise`` turns a forced problem into an autonomous one with the thesis's
oscillator (2.5.2) as two extra states.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .. import codegen


class _Evaluator:
    """Evaluate a mapped model Function writing straight into numpy arrays.

    Holds the CasADi buffer object (it must outlive its callable). ``__call__(t, y, p)``
    with t (M,), y (M, n), p (n_p,) returns the list of output nonzero arrays.
    """

    def __init__(self, fun: ca.Function):
        self.fun = fun
        self.buf, self.run = fun.buffer()
        self.outs = [np.zeros(fun.sparsity_out(i).nnz()) for i in range(fun.n_out())]
        for i, out in enumerate(self.outs):
            self.buf.set_res(i, memoryview(out))

    def __call__(self, t, y, p):
        args = [np.ascontiguousarray(t, dtype=float).ravel(),
                np.ascontiguousarray(y, dtype=float).ravel(),
                np.ascontiguousarray(p, dtype=float).ravel()]
        for i, arg in enumerate(args):
            self.buf.set_arg(i, memoryview(arg))
        self._args = args                       # keep alive during the call
        self.run()
        return self.outs


class OdeProblem:
    """A CasADi ODE for periodic-orbit computation.

    rhs: (n, 1) SX expression in y (n, 1), p (n_p, 1) and, when forced, t (scalar SX).
    period: forced problems only; a number or an SX expression of p (s).
    param_names: n_p names; state_names: n names (default ``y[i]``); param_units: n_p
    unit strings (default "1"), written with the branches.
    compile: generate C and compile (cached) rather than use CasADi's virtual machine.
    phases: (theta1, theta2) scalar symbols (rad) the rhs depends on instead of t: a
    system forced at two frequencies, for ``solve_torus``; ``model`` then evaluates at
    phases (M, 2) in place of times. Not for the periodic-orbit solvers.
    """

    def __init__(self, rhs, y, p, t=None, period=None, param_names=None,
                 state_names=None, name="ode", compile=True, param_units=None,
                 phases=None):
        self.y, self.p = y, p
        self.rhs = rhs if isinstance(rhs, ca.MX) else ca.SX(rhs)
        self.n, self.n_p = int(y.numel()), int(p.numel())
        if phases is not None and (t is not None or period is not None):
            raise ValueError("a problem forced through phases has no t or period")
        self.phases = tuple(phases) if phases is not None else None
        self.forced = t is not None
        if self.forced and period is None:
            raise ValueError("a forced problem (t given) needs its period")
        if not self.forced and period is not None:
            raise ValueError("an autonomous problem has a free period; give t to force it")
        self.t = t if t is not None else type(self.rhs).sym("t")
        if period is not None and not isinstance(period, (ca.SX, ca.MX)):
            period = type(self.rhs)(period)
        self.period_expr = period
        self.param_names = list(param_names) if param_names is not None else [
            f"p[{i}]" for i in range(self.n_p)]
        if len(self.param_names) != self.n_p:
            raise ValueError(f"{self.n_p} parameters but {len(self.param_names)} names")
        self.state_names = list(state_names) if state_names is not None else [
            f"y[{i}]" for i in range(self.n)]
        self.param_units = [str(u) for u in param_units] if param_units is not None \
            else ["1"] * self.n_p
        if len(self.param_units) != self.n_p:
            raise ValueError(f"{self.n_p} parameters but {len(self.param_units)} units")
        self.name, self.compile = name, compile
        self.period_multiple = 1            # orbits of k * T(p) (period-doubled branches)
        # Floquet multipliers are computed to 1e-8 relative above this modulus (0: all;
        # floquet.multipliers); a problem with strongly damped modes may set e.g. 1e-6
        self.floquet_floor = 0.0
        # torus stability (torus_stability): {} (DOP853) or {"method": "radau",
        # "max_step": h} (fixed L-stable implicit steps of at most h, for stiff problems)
        self.torus_stability_options: dict = {}
        self._models: dict[int, dict] = {}
        self._point = None
        if self.forced:
            self._period_fun = ca.Function(
                f"{name}_period", [p], [self.period_expr, ca.jacobian(self.period_expr, p)],
                ["p"], ["T", "dTdp"])

    # ----------------------------------------------------------------- parameters
    def param_index(self, name) -> int:
        """Index of parameter ``name`` (a name or an int)."""
        if isinstance(name, (int, np.integer)):
            return int(name)
        return self.param_names.index(name)

    def param_vector(self, params) -> np.ndarray:
        """(n_p,) array from a dict {name: value} (all names) or a sequence."""
        if isinstance(params, dict):
            missing = set(self.param_names) - set(params)
            if missing:
                raise ValueError(f"missing parameters: {sorted(missing)}")
            return np.array([float(params[k]) for k in self.param_names])
        vec = np.asarray(params, dtype=float).ravel()
        if vec.size != self.n_p:
            raise ValueError(f"expected {self.n_p} parameters, got {vec.size}")
        return vec

    def period(self, p) -> tuple[float, np.ndarray]:
        """Forced problems: (T(p) in s, dT/dp (n_p,))."""
        T, dT = self._period_fun(p)
        k = self.period_multiple
        return k * float(T), k * np.array(dT).ravel()

    def with_period_multiple(self, k: int) -> "OdeProblem":
        """Forced problems: the same ODE, looking for orbits of period k T(p)."""
        import copy
        other = copy.copy(self)
        other.period_multiple = self.period_multiple * int(k)
        return other

    # ----------------------------------------------------------------- functions
    def _functions(self, n_nodes: int) -> list[ca.Function]:
        if self.phases is not None:         # "t" input: the phases (2,); no df/dt
            theta = type(self.rhs).sym("theta", 2)      # MX inputs must be one symbol
            rhs = ca.substitute([self.rhs], list(self.phases), [theta[0], theta[1]])[0]
            return codegen.ode_functions(theta, self.y, self.p, rhs, n_nodes,
                                         prefix=self.name, forced=False)
        return codegen.ode_functions(self.t, self.y, self.p, self.rhs, n_nodes,
                                     prefix=self.name, forced=True)

    def model(self, n_nodes: int) -> dict:
        """Mapped evaluators over ``n_nodes`` time points (cached per n_nodes).

        Returns {"jac": evaluator -> [f (M*n), dfdy nz (M*nnz), dfdp nz, dfdt nz],
        "f": evaluator -> [f (M*n)], "sp_y": df/dy sparsity of one point,
        "sp_p", "sp_t"}. With ``phases`` the evaluators take phases (M, 2) rad in
        place of t, "jac" has no dfdt and "sp_t" is None.
        """
        if n_nodes not in self._models:
            funs = self._functions(n_nodes)
            if self.compile:
                loaded = codegen.compile_functions(funs, f"{self.name}_n{n_nodes}")
                funs = [loaded[f.name()] for f in funs]
            f, jac, f_map, jac_map = funs
            self._models[n_nodes] = {
                "jac": _Evaluator(jac_map), "f": _Evaluator(f_map),
                "sp_y": jac.sparsity_out(1), "sp_p": jac.sparsity_out(2),
                "sp_t": jac.sparsity_out(3) if jac.n_out() > 3 else None}
        return self._models[n_nodes]

    def evaluate(self, t, y, p):
        """f and its derivatives at M points, as dense numpy arrays.

        t: (M,) s; y: (M, n); p: (n_p,). Returns f (M, n), dfdy (M, n, n),
        dfdp (M, n, n_p), dfdt (M, n). Dense: for checks and small problems.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        m = self.model(t.size)
        f, jy, jp, jt = m["jac"](t, y, p)
        return (f.reshape(t.size, self.n).copy(),
                scatter_dense(jy, m["sp_y"], t.size),
                scatter_dense(jp, m["sp_p"], t.size),
                scatter_dense(jt, m["sp_t"], t.size)[:, :, 0])


def scatter_dense(nz: np.ndarray, sp: ca.Sparsity, n_points: int) -> np.ndarray:
    """Nonzeros of a mapped Jacobian -> dense (n_points, rows, cols) array.

    nz: (n_points * sp.nnz(),) values, point-major, CCS order of ``sp`` within a point.
    """
    rows = np.array(sp.get_triplet()[0], dtype=int)
    cols = np.array(sp.get_triplet()[1], dtype=int)
    out = np.zeros((n_points, sp.size1(), sp.size2()))
    out[:, rows, cols] = nz.reshape(n_points, sp.nnz())
    return out


@dataclass
class AutonomisedLayout:
    """Where the oscillator states sit in an autonomised problem."""
    n_original: int      # states 0..n_original-1 are the forced problem's
    sin_index: int       # x_s = sin(Omega t + phase)
    cos_index: int       # x_c = cos(Omega t + phase)


def autonomise(problem: OdeProblem, name=None) -> OdeProblem:
    """The thesis's autonomising oscillator (2.5.2) added to a forced problem.

    New states (x_s, x_c) obey x_s' = x_s + Omega x_c - x_s r^2,
    x_c' = x_c - Omega x_s - x_c r^2, r^2 = x_s^2 + x_c^2, Omega = 2 pi / T(p), whose
    stable limit cycle is (sin, cos)(Omega t + phase). The forced right-hand side is
    evaluated at the oscillator's phase time ``t = atan2(x_s, x_c) / Omega``, which is
    smooth in (x_s, x_c) because f is T-periodic in t. The result is autonomous with
    n + 2 states; its multipliers are the forced problem's plus the oscillator's own
    (1 and exp(-2 T)).
    """
    if not problem.forced:
        raise ValueError("autonomise needs a forced problem")
    sym = type(problem.rhs)
    n = problem.n
    w = sym.sym("y", n + 2)
    xs, xc = w[n], w[n + 1]
    omega = 2 * ca.pi / problem.period_expr
    phase_time = ca.atan2(xs, xc) / omega
    f_sub = ca.substitute([problem.rhs], [problem.y, problem.t],
                          [w[:n], phase_time])[0]
    r2 = xs ** 2 + xc ** 2
    rhs = ca.vertcat(f_sub, xs + omega * xc - xs * r2, xc - omega * xs - xc * r2)
    auto = OdeProblem(rhs, w, problem.p,
                      param_names=problem.param_names, param_units=problem.param_units,
                      state_names=problem.state_names + ["oscillator.sin",
                                                         "oscillator.cos"],
                      name=name or problem.name + "_auto", compile=problem.compile)
    auto.layout = AutonomisedLayout(problem.n, problem.n, problem.n + 1)
    return auto

"""Speed figures of the nonlinear rotor-GFB model (issue 5).

    python benchmarks/transient.py [--revolutions N] [--speed W] [--case CASE.yaml]

Prints, for the thesis rotor on two GFBs (cases/thesis_rotor_gfb_nonlinear.yaml, reduced
bearing model): the state count; the time of one right-hand side and one sparse Jacobian
evaluation, compiled C (codegen) vs CasADi's virtual machine; and the wall-clock seconds
per simulated shaft revolution at constant speed with the case's G1 unbalance, for
CVODES on the generated C (rhs and Jacobian), scipy BDF and Radau with the generated
sparse Jacobian, and scipy BDF with its own
finite-difference Jacobian (the reference the ratio is taken against).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_WAIT_POLICY", "passive")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gfb_casadi.analysis.equilibrium import solve_equilibrium  # noqa: E402
from gfb_casadi.analysis.transient import integrate, revolution_times  # noqa: E402
from gfb_casadi.case import load_case  # noqa: E402
from gfb_casadi.run import RunContext  # noqa: E402


def best_time(fun, repeat=5, number=None):
    """Best-of-``repeat`` seconds per call of ``fun()``."""
    if number is None:
        t0 = time.perf_counter()
        fun()
        one = max(time.perf_counter() - t0, 1e-7)
        number = max(1, int(0.2 / one))
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fun()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "thesis_rotor_gfb_nonlinear.yaml"))
    ap.add_argument("--analysis", default="runup_g1")
    ap.add_argument("--speed", type=float, default=1000.0, help="rad/s")
    ap.add_argument("--revolutions", type=int, default=20)
    ap.add_argument("--skip-fd", action="store_true", help="skip the slow FD-Jacobian run")
    args = ap.parse_args(argv)

    case = load_case(args.case)
    ctx = RunContext(case, ".", quiet=True)
    spec = case.analysis(args.analysis)
    t0 = time.perf_counter()
    system = ctx.system(spec, unbalances=ctx.unbalances(spec))
    fc = system.functions
    system.dae_function                              # CVODES oracle + Jacobian, compiled
    t_build = time.perf_counter() - t0
    vm = system.vm_functions()
    nm = system.name
    eq = solve_equilibrium(system, args.speed)
    y, p = eq.state, system.params(args.speed)
    J = fc[f"{nm}_jac"](0.0, y, p)[1]
    print(f"case {case.name}: {system.n_state} states = {2 * system.n} rotor "
          f"({system.n} coordinates) + " + " + ".join(
              f"{b.model.n_state} ({b.name})" for b in system.bearings if hasattr(b, "model")))
    print(f"Jacobian: {J.nnz()} non-zeros ({J.nnz() / system.n_state ** 2:.1%}); "
          f"build + compile (or cache hit) {t_build:.1f} s; equilibrium at {args.speed:g} rad/s: "
          f"{eq.message} in {eq.iterations} iterations")
    rows = []
    n_map = 200                      # evaluations per call: Python call overhead amortised
    Y = np.repeat(y[:, None], n_map, axis=1)
    for label, f, jac in (("compiled C", fc[f"{nm}_f"], fc[f"{nm}_jac"]),
                          ("CasADi VM", vm["f"], vm["jac"])):
        fm, jm = f.map(n_map, "serial"), jac.map(n_map, "serial")
        tf = best_time(lambda: fm(np.zeros((1, n_map)), Y, p)) / n_map
        tj = best_time(lambda: jm(np.zeros((1, n_map)), Y, p)) / n_map
        rows.append((label, tf, tj))
    print(f"per evaluation (mapped over {n_map} points, best of 5):")
    print(f"{'':12s} {'rhs [us]':>10s} {'rhs+Jacobian [us]':>18s}")
    for label, tf, tj in rows:
        print(f"{label:12s} {1e6 * tf:10.1f} {1e6 * tj:18.1f}")
    print(f"speed-up of C: rhs x{rows[1][1] / rows[0][1]:.1f}, Jacobian x{rows[1][2] / rows[0][2]:.1f}")

    n_rev = args.revolutions
    t = revolution_times(args.speed, 0.0, n_rev, 32)
    runs = [("CVODES, generated C rhs + Jacobian", dict(method="cvodes")),
            ("scipy BDF, generated sparse Jacobian", dict(method="BDF")),
            ("scipy Radau, generated sparse Jacobian", dict(method="Radau"))]
    if not args.skip_fd:
        runs.append(("scipy BDF, finite-difference Jacobian", dict(method="BDF", jacobian="fd")))
    print(f"\n{n_rev} revolutions at {args.speed:g} rad/s with unbalance, rtol 1e-6, atol 1e-8:")
    print(f"{'integrator':42s} {'s/rev':>8s} {'f evals':>8s} {'Jacobians':>9s}")
    res = {}
    ref = None
    for label, kw in runs:
        r = integrate(system, y, t, p, rtol=1e-6, atol=1e-8, **kw)
        res[label] = r
        if ref is None:
            ref = r
        err = np.nanmax(np.abs(r.y[-1, :system.n] - ref.y[-1, :system.n])) * system.length_scale
        print(f"{label:42s} {r.wall / n_rev:8.3f} {r.nfev:8d} {r.njev:9d}   "
              f"{'ok' if r.success else r.message}  |dq| vs CVODES {err:.2e} m")
    if not args.skip_fd:
        fd = res["scipy BDF, finite-difference Jacobian"].wall
        for label in list(res)[:-1]:
            print(f"ratio FD-Jacobian BDF / {label}: {fd / res[label].wall:.1f}")


if __name__ == "__main__":
    main()

"""Cold code generation + compilation of the rotor system on full-film bearings (issue 14).

    python benchmarks/codegen_full.py [--case CASE.yaml] [--flat] [--dae] [--no-eval]

Builds the system of the case (default cases/thesis_rotor_gfb_nonlinear.yaml) with every
foil bearing on the full 2-D film model and prints the seconds of each phase: the
expression graph, the CasADi Functions (with the Jacobian), the C generation and the C
compiler (of f, jac, forces); then, with an empty cache (a fresh ``GFB_CASADI_CACHE``),
the end-to-end time of ``system.functions`` (generated, compiled and loaded; for
full-film systems the library also holds the CVODES oracle and its Jacobian, so that
``--dae``, ``system.dae_function`` after it, is a load). Then the time of one rhs and one
rhs + sparse Jacobian evaluation (mapped over 100 points, the outputs summed inside
CasADi so that the figure is the generated code's).
``--flat`` measures the phases of the former single flat SX graph instead (minutes).
Timings are wall-clock on a possibly shared machine. Last line: ``RESULT codegen_full_s=..``.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import types
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.transient import best_time  # noqa: E402  (best-of timing, shared)
from gfb_casadi import codegen  # noqa: E402
from gfb_casadi.case import load_case  # noqa: E402
from gfb_casadi.run import RunContext  # noqa: E402

SPEC = types.SimpleNamespace(bearing_model="full", foil_damping_frequency=None)


class Clock:
    """Named phase timer: ``with clock("phase"): ...``; ``rows`` keeps (name, s)."""

    def __init__(self):
        self.rows = []

    def __call__(self, name):
        clock = self

        class _Phase:
            def __enter__(self):
                self.t0 = time.perf_counter()

            def __exit__(self, *exc):
                clock.rows.append((name, time.perf_counter() - self.t0))
                print(f"  {name:34s} {clock.rows[-1][1]:8.2f} s", flush=True)
        return _Phase()


def build_system(case_path):
    ctx = RunContext(load_case(case_path), ".", quiet=True)
    return ctx.system(SPEC)


def flat_functions(system, clock):
    """The former construction: one flat SX graph and its SX Jacobian."""
    with clock("expression graph (SX)"):
        t, y, p, rhs, forces = system.symbols
    nm, names = system.name, ["t", "y", "p"]
    with clock("ca.Function f, forces"):
        f = ca.Function(f"{nm}_f", [t, y, p], [rhs], names, ["f"])
        fo = ca.Function(f"{nm}_forces", [t, y, p], [forces], names, ["forces"])
    with clock("Jacobian expression"):
        J = ca.jacobian(rhs, y)
    with clock("ca.Function jac"):
        jac = ca.Function(f"{nm}_jac", [t, y, p], [rhs, J], names, ["f", "dfdy"])
    return [f, jac, fo]


def mapped_functions(system, clock):
    """The mapped construction (models/mapped_system.py)."""
    with clock("expression graphs (column, rotor)"):
        mapped = system.mapped
    with clock("ca.Function f, jac, forces"):
        return mapped.rhs_functions()


def phases(system, funs, clock, directory):
    """C generation and compilation of ``funs`` into ``directory``; the loaded Functions."""
    with clock("C generation"):
        source = codegen.generate_c(funs, system.name)
    print(f"  C source: {len(source) / 1e6:.2f} MB, {source.count(chr(10))} lines")
    lib = Path(directory) / "lib.so"
    with clock(f"C compiler ({' '.join(codegen.compiler() + list(codegen.CFLAGS))})"):
        ok = codegen._compile(source, lib, codegen.compiler())
    if not ok:
        raise SystemExit("compilation failed")
    return {f.name(): ca.external(f.name(), str(lib)) for f in funs}


def summed(fun, n_map):
    """``fun(t, y, p)`` mapped over ``n_map`` points with every output summed inside
    CasADi: the time is the generated code's, not the conversion of the outputs."""
    t, y, p = (ca.MX.sym(fun.name_in(i), fun.sparsity_in(i)) for i in range(3))
    outs = fun.call([t, y, p])
    total = sum(ca.sum1(ca.sum2(o)) for o in outs)
    return ca.Function("summed", [t, y, p], [total]).map("summed_map", "serial", n_map,
                                                         [2], [0])


def evaluation(system, functions, n_map=100):
    """(rhs s, rhs + Jacobian s) per point, best of 25, at a perturbed rest state."""
    nm = system.name
    rng = np.random.default_rng(0)
    y = system.rest_state()
    y[:2 * system.n] += 1e-3 * rng.standard_normal(2 * system.n)
    y[2 * system.n:] += 1e-2 * rng.standard_normal(system.n_state - 2 * system.n)
    p = system.params(1000.0)
    Y = np.repeat(y[:, None], n_map, axis=1)
    t = np.zeros((1, n_map))
    fm, jm = summed(functions[f"{nm}_f"], n_map), summed(functions[f"{nm}_jac"], n_map)
    return (best_time(lambda: fm(t, Y, p), 25, 3) / n_map,
            best_time(lambda: jm(t, Y, p), 25, 3) / n_map)


def report_evaluation(system, functions):
    tf, tj = evaluation(system, functions)
    nnz = functions[f"{system.name}_jac"].sparsity_out(1).nnz()
    print(f"per evaluation (outputs summed in CasADi): rhs {1e6 * tf:.1f} us, rhs + sparse "
          f"Jacobian {1e6 * tj:.1f} us (nnz {nnz})")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "thesis_rotor_gfb_nonlinear.yaml"))
    ap.add_argument("--flat", action="store_true", help="the former flat graph's phases")
    ap.add_argument("--dae", action="store_true", help="also the cold dae_function")
    ap.add_argument("--no-eval", action="store_true", help="skip the evaluation times")
    args = ap.parse_args(argv)

    system = build_system(args.case)
    print(f"{system.n_state} states ({2 * system.n} rotor + "
          + " + ".join(f"{b.model.n_state} ({b.name})" for b in system.bearings
                       if hasattr(b, "model")) + f"), CasADi {ca.__version__}")
    clock = Clock()
    print("phases (flat SX graph):" if args.flat else "phases (mapped film):")
    if args.flat:
        system.__dict__["mapped"] = None                 # the former construction
        funs = flat_functions(system, clock)
    else:
        funs = mapped_functions(system, clock)
    with tempfile.TemporaryDirectory() as tmp:
        loaded = phases(system, funs, clock, tmp)
        if args.flat:
            total = sum(s for _, s in clock.rows)
            print(f"sum of phases {total:.1f} s")
            if not args.no_eval:
                report_evaluation(system, loaded)
            print(f"RESULT codegen_full_s={total:.1f}")
            return

    with tempfile.TemporaryDirectory() as cache:
        os.environ["GFB_CASADI_CACHE"] = cache
        cold = build_system(args.case)
        t0 = time.perf_counter()
        functions = cold.functions
        total = time.perf_counter() - t0
        print(f"cold system.functions (empty cache): {total:.1f} s")
        t0 = time.perf_counter()
        build_system(args.case).functions
        print(f"warm system.functions (cache hit): {time.perf_counter() - t0:.2f} s")
        if args.dae:
            t0 = time.perf_counter()
            cold.dae_function
            print(f"system.dae_function after it: {time.perf_counter() - t0:.2f} s")
        if not args.no_eval:
            report_evaluation(cold, functions)
    print(f"RESULT codegen_full_s={total:.1f}")


if __name__ == "__main__":
    main()

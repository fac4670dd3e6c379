"""Seconds per continuation step of the thesis rotor's invariant torus (quasi_periodic).

Problem: cases/thesis_rotor_gfb_unbalance_excited.yaml (the thesis reference rotor,
Guyan-reduced to 16 DOFs, two GFBs, ISO G1 unbalance at node 11): ``qp_linear`` (32
states, harmonics [1, 8]: 1632 real unknowns, Omega_ex 445 rad/s, delta 0.3, from 9000
rad/s) and ``qp_nonlinear`` (200 states, harmonics [2, 2]: 5000 unknowns, Omega_ex 339
rad/s, delta 0.2, from 2000 rad/s). A step: the pseudo-arclength predictor and Newton
corrector (sparse Jacobian, SuperLU), the tangent, the torus's stability (the linearised
stroboscopic map on its invariant circle) and, linear model, the energy exchange.
Usage: python benchmarks/torus_continuation.py [--steps 4] [--nonlinear-steps 2]
       [--profile]   (adds where the time goes)
The first solve (code generation and compilation, cached; the foil bearings'
coefficient tables and the static equilibrium) is not timed.

Measured on the project's 2-core machine, shared (another engineer's runs and this
branch's test suite: load average 2.8 at the start, 4.9 at the end),
OPENBLAS_NUM_THREADS=1, --profile, s/step:
    linear     6.8 wall, 3.5 CPU   (4 steps)
    nonlinear 19.8 wall, 12.1 CPU  (2 steps)
    RESULT linear_step_s=6.842 nonlinear_step_s=19.823
After the stability shortcut (one fundamental matrix for the whole circle when df/dy is
free of y and theta1, as for the linear rotor; idle machine, load average 0.3-0.8):
    linear     1.9 wall, 1.9 CPU; nonlinear 9.2 wall, 9.2 CPU
    RESULT linear_step_s=1.939 nonlinear_step_s=9.239
Where the time goes (--profile, cumulative over the steps; before the shortcut):
linear, 26.2 of 27.4 s (96 %) in the stability, the DOP853 integration of the
variational equation (9 section points x 32 x 32, now one, over one excitation period, 14 units of model time, about
600 steps a point: the Guyan rotor's fast modes set the step; per right-hand side the
compiled Jacobian at 9 phases 0.3 ms and the torus's evaluation 0.15 ms); the harmonic
balance (1632 unknowns, a linear problem: one Newton iteration) and the energy exchange
take hundredths of a second. Nonlinear: 26.0 of 39.6 s (66 %) in the Radau IIA steps
of the stability (7 section points, about 140 steps of a batched (400, 400) solve with
200 right-hand sides: numpy.linalg.solve 19.6 s), 4.7 s (12 %) in the eigenvalues of
the 1400 x 1400 stroboscopic map, 6.1 s in the Newton corrector and 1.3 s in the tangent
(5000 unknowns, 2.7e5 Jacobian nonzeros; SuperLU 0.37 s per factorisation, fill 1.2e6,
12 factorisations 4.4 s). SuperLU is not the bottleneck at these sizes, so no
matrix-free Newton-Krylov solver was added; the stability is.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from gfb_casadi.analysis.quasi_periodic.model import TorusModel, torus_data  # noqa: E402
from gfb_casadi.case import load_case  # noqa: E402
from gfb_casadi.continuation import continue_torus, solve_torus  # noqa: E402
from gfb_casadi.run import RunContext  # noqa: E402

CASE = Path(__file__).resolve().parents[1] / "cases" / "thesis_rotor_gfb_unbalance_excited.yaml"


def setup(name, delta):
    case = load_case(CASE)
    spec = case.analysis(name)
    ctx = RunContext(case, Path.cwd(), quiet=True)
    tm = TorusModel(torus_data(ctx, spec))
    prob = tm.problem(f"bench_{name}", max_speed=spec.speed_range[1])
    speed = spec.speed_range[0]
    y0 = tm.static_state(speed)
    guess = lambda a, b: np.broadcast_to(y0, np.shape(a) + y0.shape)  # noqa: E731
    sp = tm.section_points(spec.harmonics)
    tor = None
    for d in np.linspace(0.0, delta, 5 if tm.kind == "nonlinear" else 1)[-5:]:
        tor = solve_torus(prob, tm.params(speed, spec.excitation_frequency, d),
                          tm.frequencies(), spec.harmonics,
                          guess=guess if tor is None else tor, section_points=sp)
        assert tor.success, tor.message
    return spec, tm, prob, tor, sp


def time_steps(name, delta, steps, profile):
    spec, tm, prob, tor, sp = setup(name, delta)
    from gfb_casadi.analysis.quasi_periodic.energy import energy_exchange
    calls = []

    def on_point(i, t, pt):
        if tm.kind == "linear":
            energy_exchange(tm, t, spec.modes)
        calls.append(i)

    def run():
        continue_torus(prob, tor, "speed", ds=spec.ds, max_steps=steps, locate=False,
                       section_points=sp, on_point=on_point)
    prof = cProfile.Profile() if profile else None
    t0, c0 = time.perf_counter(), time.process_time()
    if prof is not None:
        prof.runcall(run)
    else:
        run()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = len(calls) - 1
    print(f"{name}: {n} steps, {wall / n:.3f} s/step wall, {cpu / n:.3f} s/step CPU "
          f"({prob.n} states, harmonics {list(spec.harmonics)})", flush=True)
    if prof is not None:
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("cumulative").print_stats(18)
        print(s.getvalue())
    return wall / n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--nonlinear-steps", type=int, default=2)
    ap.add_argument("--profile", action="store_true")
    a = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}")
    lin = time_steps("qp_linear", 0.3, a.steps, a.profile)
    nl = time_steps("qp_nonlinear", 0.2, a.nonlinear_steps, a.profile)
    print(f"load average {os.getloadavg()[0]:.2f}")
    print(f"RESULT linear_step_s={lin:.3f} nonlinear_step_s={nl:.3f}")


if __name__ == "__main__":
    main()

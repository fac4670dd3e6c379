"""Wall time of the thesis Fig 4.3.1 stability map with --jobs 1 and --jobs 2, the
anti-resonance table it gives, and seconds per continuation step of the linear excited
model; with ``--nonlinear`` the figures of the ring-excited nonlinear model instead.

    python benchmarks/stability_map.py [--case cases/thesis_stability_fig431.yaml]
                                       [--only map] [--jobs 1 2]
    python benchmarks/stability_map.py --nonlinear [--skip-map] [--skip-codegen]
                                       [--nonlinear-case cases/thesis_stability_fig433.yaml]
                                       [--bifurcation-case cases/thesis_stability_nonlinear.yaml]
                                       [--map-case cases/thesis_stability_nonlinear.yaml]

``--nonlinear`` prints, as its last line,
``RESULT step_plain_s=.. step_bifurcation_s=.. first_orbit_s=.. map_s=.. codegen_full_s=..``:
seconds per plain continuation step (200 states, ntst 12, ncol 4, Floquet included), of
the step through the first located special point of the branch at Omega_ex 345 rad/s
(a Neimark-Sacker point, location included), of the first orbit from the static
equilibrium (fresh process: includes the one-off choice of the linear solver), of
``gfb run <map-case> --jobs 2``, and of the cold code generation + compilation of the
rotor on the full 2-D film models into an empty cache (``--skip-map`` /
``--skip-codegen`` print ``skipped``). Each run writes to a temporary directory.

Measured on the project's 2-core machine (OPENBLAS_NUM_THREADS=1):
  Fig 4.3.1 map (88 branches, linear, 32 states): --jobs 1 84.9 s, --jobs 2 49.0 s
    (423 s and 199 s before branches stopped at their first loss of stability)
  linear excited model: 0.021 s per continuation step
  nonlinear ring-excited model (issue 14), shared with two other sessions (load average
  1.3-4.5: times inflated, before/after run back to back): plain step 0.73-0.74 s ->
  0.30-0.32 s; step through the Neimark-Sacker point 3.4-5.5 s (not located: recorded
  at the step's end) -> 2.1-2.3 s (located at 2814.74 rad/s); first orbit 30.8-40.0 s
  -> 2.3-2.8 s.
  Where a plain step goes now: the factorisation at the converged point 0.12 s
  (partitioned condensation: two film components and a border of 53 states, 17 % of the
  dense condensation's flops; cyclic elimination 0.03 s of it), 7-9 chord iterations of
  0.01 s (interval solves bound by reading the LU factors), Floquet 0.03 s, tangent
  0.01-0.02 s. Before: the dense condensed LU, 0.27-0.35 s per factorisation.
  The first orbit: the homotopy in delta from the equilibrium takes one step (2-3
  factorisations); 1.4 s of it is the one-off fill count of the collocation pattern.
  The bifurcation step: 4-5 corrected trial points (Brent from a quadratic guess), each a
  factorisation, multipliers and tangent.
  cases/thesis_stability_nonlinear.yaml --jobs 2: about 35 min -> 1001 s (16.7 min; load
  1.3-3.3): branches_nonlinear 419 s (its 175 rad/s branch, stop_on_loss off, takes the
  400 steps of max_steps past a sharp fold at 2698.03 rad/s and back), map_linear 102 s,
  map_nonlinear 417 s (40 branches; 5 fail at the first orbit, as before: no orbit from
  the equilibrium at dh/c 0.2 / 570 rad/s and 0.4 / 450-750 rad/s). The cold full-film
  code generation had not finished after 6 min of gcc (being reworked elsewhere).
  After the merge with the mapped full-film model (one run, other sessions mostly idle):
  RESULT step_plain_s=0.258 step_bifurcation_s=1.676 first_orbit_s=1.95 map_s=911.1
  codegen_full_s=8.4 against the targets 0.15, 0.5, 5, 300 and 60 s: the first orbit and
  the code generation are met, the step, the bifurcation step and the map are not (see
  above for where their time goes; benchmarks/codegen_full.py gives the code
  generation's phases).
  Speed pass of issue 14 (branch speed14; before/after back to back, two runs each,
  load average 1.0-1.1 from another session; --skip-map --skip-codegen): plain step
  0.376, 0.417 s -> 0.349, 0.313 s; bifurcation step 2.00, 2.44 s -> 2.00, 1.89 s; first
  orbit unchanged. Components (best of 15-40): the partitioned solve 0.0085-0.0098 s ->
  0.0057-0.0061 s (one pass of interval solves instead of two: the values at points
  1..m-1 per unit start value are kept from the factorisation), the factorisation
  0.123-0.132 s -> 0.119-0.126 s; the located Neimark-Sacker point takes 4 corrections
  instead of 5 (interpolation through the points nearest the zero before Brent), at
  2814.7377995539 rad/s (Brent: ...554578); a map's branch jobs no longer each pay
  0.8-1 s for the fill count and the partition. The 175 rad/s branch of
  branches_nonlinear alone: 385 s -> 372 s (load 1-2.5), the same 370 points and 14
  special points. The map (commit 768c421, one run while another session ran at load
  average 2-5): 1548 s, not comparable with the 911 s above (idle); the final state, one
  run at load 0.7-2.1: RESULT step_plain_s=0.326 step_bifurcation_s=1.974
  first_orbit_s=2.71 map_s=962.7.
  Where a plain step goes now (idle estimate from the components): factorisation 0.12 s
  (component LUs 0.03, blocks 0.02, solves and Schur updates 0.03, cyclic elimination
  0.03), 7-9 chord iterations of 0.007 s, Floquet 0.025 s, tangent 0.002 s; the
  bifurcation step adds 4 corrected trial points of about 0.19 s each (factorisation,
  multipliers, 2-4 chord iterations). The 175 rad/s branch of branches_nonlinear (about
  400 s on one worker, a floor of the whole map with --jobs 2) does not stall: it leaves
  the speed range after 370 points with 14 special points (12 folds, of small S-shaped
  loops between 2649 and 2914 rad/s, and two Neimark-Sacker points); near each fold the
  branch turns within ~1e-4 of arclength (the states are O(1), the speed in rad/s), so
  the steps must shrink to that; 198 of its 568 corrector attempts fail (each after two
  refactorisations; 83 others are rescued by one or two). Weighting the states by 100 in
  the arclength norm took it through in 52 points (78 s) but found only 4 folds (one not
  among the 12); by 10 it jumped onto the other sheet of the first fold, as a quadratic
  predictor did. None of them is used.
  Third pass (idle machine; docs/numerics.md "Performance of the nonlinear
  continuation"): RESULT step_plain_s=0.219 step_bifurcation_s=1.153 first_orbit_s=1.66
  map_s=462.8 codegen_full_s=9.0 (factorisation threads 2; the map's workers 1 each).
  The map's analyses share the workers (gfb_casadi/schedule.py); the step doubles after
  fast corrections and stays after a halving; one refactorisation per stalled chord;
  folds stop at their tangent's noise; losses without a sign change located in the
  step; located thresholds not solved again; the ring homotopy counts successful steps;
  the intervals of a factorisation on 2 threads (0.105 -> 0.074 s) and the cyclic
  elimination on the nonzero columns only (0.03 -> 0.018 s). The map is the same: its
  thresholds within 0.015 rad/s, the same anti-resonance figures.
  Fourth pass (docs/numerics.md; the machine slower than before, a factorisation
  0.09-0.10 s instead of 0.066-0.070 s, so commit 2c4d87d and this one back to back):
  bifurcation step 1.07-1.20 s -> 0.85-0.88 s (its location in 2 corrections instead of
  4: ``locate_tol``), plain step 0.18 s either way (timed from the starting point's
  record now: the branch's set-up is not a step), first orbit 1.7 s, the map 512 s ->
  520 s with three more orbits found (570 rad/s at dh/c 0.2 and 0.4, 450 rad/s at 0.4:
  the ring homotopy by pseudo-arclength in delta) and their branches. One whole run
  after it: RESULT step_plain_s=0.268 step_bifurcation_s=1.215 first_orbit_s=2.05
  map_s=520.9 codegen_full_s=10.5 (the steps at a slow moment: 0.170-0.192 and
  0.81-0.96 s in the two runs right after).
  Fifth pass (docs/numerics.md; commit 27f17d9 and this one back to back): the films'
  interval blocks factored banded (``continuation/nogil_lapack.py``), a factorisation
  0.086 -> 0.065 s on two threads; plain step 0.182-0.205 -> 0.167-0.194 s, bifurcation
  step 0.965-1.016 -> 0.791-0.877 s, the map 507 s / 978 s of CPU -> 417 s / 803 s of
  CPU, the same thresholds within 3e-9 rad/s. One whole run after it (its steps at a
  slow moment of the machine): RESULT step_plain_s=0.243 step_bifurcation_s=0.853
  first_orbit_s=2.70 map_s=409.9 codegen_full_s=10.0.
  Sixth pass (docs/numerics.md; commit bf91a2e and this one back to back): the
  bifurcation step timed without the plain step before it (the start's record calls
  on_point too), the multipliers beside the cyclic elimination (GIL released), the
  first orbits' homotopies with 1176 instead of 1927 factorisations: the map's 40
  nonlinear jobs 458 -> 369 s of CPU (side by side), the same thresholds within 2.6e-9
  rad/s; the steps (six alternating runs) plain median 0.158 s either way, the
  bifurcation step median 0.514 -> 0.489 s; the map (new then old) 324.8 s / 616 s of
  CPU against 355.3 s / 686 s. One whole run (a slow moment): RESULT
  step_plain_s=0.202 step_bifurcation_s=0.439 first_orbit_s=2.15 map_s=358.5
  codegen_full_s=8.5.
  Seventh pass (docs/numerics.md): the second GFB's foil table is the first's (the
  same bearing under the same load), the mean-ring thresholds on the shared workers,
  model_hash cached: the map new, old (9287113), new back to back 366.8 s, 409.1 s /
  773 s of CPU, 364.4 s / 699 s of CPU at a slow stretch of the machine (the old code
  took 295.7 s / 558 s at a fast one). One whole run at that slow stretch: RESULT
  step_plain_s=0.213 step_bifurcation_s=0.733 first_orbit_s=2.83 map_s=366.8
  codegen_full_s=14.2; the steps over the session: plain 0.133-0.215 s, bifurcation
  0.394-0.733 s.
  Eighth pass (docs/numerics.md): the map's jobs chained in delta (each ring homotopy
  from the first orbit of the job at the delta before): old (f1bd987) and new side by
  side 775 -> 718 s of CPU (the branch jobs 711.5 -> 652.0 s); alone, at the same
  machine speed, 369.8 s / 710 s of CPU -> 328.0 s / 625 s. One whole run at a slow
  stretch: RESULT step_plain_s=0.226 step_bifurcation_s=0.578 first_orbit_s=32.09
  (the fig433 model compiled cold in it) map_s=362.4 codegen_full_s=13.5; the steps
  at a fast moment: step_plain_s=0.139 step_bifurcation_s=0.419 first_orbit_s=1.60.
  With the foil films' CasADi functions evaluated into numpy arrays (models/evaluate.py):
  the map 276.6 s / 518 s of CPU, and one whole run RESULT step_plain_s=0.122
  step_bifurcation_s=0.378 first_orbit_s=1.55 map_s=288.1 codegen_full_s=8.1 (every
  target met).
"""
from __future__ import annotations

import argparse
import dataclasses
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

from gfb_casadi.case import load_case
from gfb_casadi.run import run_case

ROOT = Path(__file__).resolve().parents[1]


def run_map(case, only, jobs):
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        report = run_case(case, tmp, only=only, quiet=True, jobs=jobs, plots=False)
        wall = time.perf_counter() - t0
        with h5py.File(report.path, "r") as f:
            g = f[only]
            table = {k: g[k][()] for k in g if isinstance(g[k], h5py.Dataset)}
    return wall, report.success, table


def step_time(case_path):
    """Seconds per continuation step (mean over one branch) of the linear model."""
    from gfb_casadi.analysis.periodic import model as pm
    from gfb_casadi.analysis.periodic.branch import branch_job
    from gfb_casadi.run import RunContext
    case = load_case(case_path)
    ctx = RunContext(case, tempfile.gettempdir(), quiet=True)
    spec = next(a for a in case.analyses if a.type == "continuation")
    data = pm.model_data(ctx, dataclasses.replace(spec, speed_range=(6000.0, 16000.0)))
    args = {"model": data, "excitation_frequency": 450.0, "delta": 0.3,
            "speed_range": [6000.0, 16000.0], "ds": 100.0, "ntst": 12, "ncol": 6,
            "outputs": []}
    branch_job(args)                                   # compile / load the library
    t0 = time.perf_counter()
    r = branch_job(args)
    dt = time.perf_counter() - t0
    n_state = r["branch"].state.shape[2]
    return dt / max(len(r["branch"]) - 1, 1), n_state, len(r["branch"])


def _nonlinear_problem(case_path):
    """(model, problem) of the case's first nonlinear periodic analysis."""
    from gfb_casadi.analysis.periodic import model as pm
    from gfb_casadi.run import RunContext
    case = load_case(case_path)
    ctx = RunContext(case, tempfile.gettempdir(), quiet=True)
    spec = next(a for a in case.analyses if a.type in ("continuation", "stability_map")
                and a.model == "nonlinear")
    data = pm.nonlinear_model_data(ctx, spec)
    model = pm.build_model(data)
    return model, pm.problem(model, "forced", data["name"])


def nonlinear_step_time(case_path, speed=2000.0, wex=345.0, delta=0.2, steps=4):
    """Seconds per continuation step of the ring-excited nonlinear model (thesis
    2.5.6-2.5.8: transient Galerkin-reduced GFBs with the foil base moved by the rings,
    period 2 pi / Omega_ex), ntst 12, ncol 4, Floquet multipliers included, after the
    first orbit (whose time, from the static equilibrium, is returned apart; it includes
    the one-off choice of the linear solver from the collocation pattern). Returns
    (s/step, n_state, Floquet method, first-orbit s, points)."""
    from gfb_casadi.analysis.periodic import model as pm
    from gfb_casadi.analysis.periodic.branch import first_orbit
    from gfb_casadi.continuation import continue_periodic
    model, prob = _nonlinear_problem(case_path)
    guess, period = pm.initial_guess(model, speed, wex)
    prob.model(12 * 4)                                 # load the compiled library
    t0 = time.perf_counter()
    orbit = first_orbit(prob, model, guess, {"speed": speed, "excitation_frequency": wex,
                                             "delta": delta}, period, 12, 4)
    t_first = time.perf_counter() - t0
    stamps = []
    b = continue_periodic(prob, orbit, free="speed", ds=100.0, ds_max=400.0,
                          max_steps=steps, bounds={"speed": (speed, 4 * speed)}, tol=1e-9,
                          on_point=lambda i, v: stamps.append(time.perf_counter()))
    # from the starting point's record (after its factorisation and tangent, the
    # branch's set-up) to the last point's
    spt = (stamps[-1] - stamps[0]) / max(len(b) - 1, 1)
    return spt, prob.n, orbit.floquet_method, t_first, len(b)


def bifurcation_step_time(case_path, speed=2000.0, wex=345.0, delta=0.2,
                          hi=4500.0):
    """Seconds of the continuation step that crosses the first Neimark-Sacker (or other
    special) point of the nonlinear branch at Omega_ex = ``wex``, from the point before
    it to the point after it, the location included (ntst 12, ncol 4, ds 100 up to 400
    rad/s, as ``cases/thesis_stability_nonlinear.yaml``). Returns (s, kind, speed of
    the point in rad/s, plain s per step before it)."""
    from gfb_casadi.analysis.periodic import model as pm
    from gfb_casadi.analysis.periodic.branch import first_orbit
    from gfb_casadi.continuation import continue_periodic
    model, prob = _nonlinear_problem(case_path)
    guess, period = pm.initial_guess(model, speed, wex)
    orbit = first_orbit(prob, model, guess, {"speed": speed, "excitation_frequency": wex,
                                             "delta": delta}, period, 12, 4)
    stamps = [time.perf_counter()]
    b = continue_periodic(prob, orbit, free="speed", ds=100.0, ds_max=400.0,
                          max_steps=60, bounds={"speed": (speed, hi)}, tol=1e-9,
                          stop_on_loss=True,
                          on_point=lambda i, v: stamps.append(time.perf_counter()))
    if not b.special_points:
        return float("nan"), "none", float("nan"), float("nan")
    sp = b.special_points[0]
    # points: 0 (the start) .. sp.index - 1, the special point sp.index, then the point
    # after it; stamps[0] is the call, stamps[k + 1] the record of point k (the start's
    # record calls on_point too)
    before, after = sp.index - 1, sp.index + 1
    dt = stamps[after + 1] - stamps[before + 1]
    plain = (stamps[before + 1] - stamps[1]) / max(before, 1)
    return dt, sp.kind, sp.parameter, plain


_CODEGEN_SNIPPET = """
import os, sys, time, types
from gfb_casadi.case import load_case
from gfb_casadi.case.build import rotor_bearing_system
from gfb_casadi.run import RunContext
case = load_case(sys.argv[1])
ctx = RunContext(case, os.environ["GFB_CASADI_CACHE"], quiet=True)
spec = types.SimpleNamespace(bearing_model="full", foil_damping_frequency=next(
    a.foil_damping_frequency for a in case.analyses if getattr(a, "model", "") == "nonlinear"))
system = rotor_bearing_system(case, ctx.rotor(), ctx.reduced_rotor(), spec)
t0 = time.perf_counter()
system.functions
print(time.perf_counter() - t0, system.n_state)
"""


def codegen_full_time(case_path):
    """Seconds of the cold generation and compilation of the rotor on the full 2-D film
    transient GFB models (``bearing_model: full``, the case's film mesh; what
    ``RotorBearingSystem.functions`` builds: f, df/dy, forces) into an empty
    code-generation cache (``GFB_CASADI_CACHE`` set to a fresh temporary directory), in
    a fresh process so that nothing is cached in memory either. Returns (s, n_state)."""
    import os
    import subprocess
    import sys
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, GFB_CASADI_CACHE=cache)
        out = subprocess.run([sys.executable, "-c", _CODEGEN_SNIPPET, str(case_path)],
                             env=env, capture_output=True, text=True, check=True)
    secs, n = out.stdout.split()[-2:]
    return float(secs), int(n)


def nonlinear_map_time(case_path, jobs=2, keep=None):
    """Wall seconds of ``gfb run <case> --out <tmp> --jobs <jobs> --quiet`` (the CLI, in
    a fresh process; code-generation cache as it is); ``keep``: write into that
    directory instead of a temporary one (to read the map afterwards)."""
    import subprocess
    import sys
    with tempfile.TemporaryDirectory() as tmp:
        out = keep or tmp
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "gfb_casadi", "run", str(case_path),
                               "--out", out, "--jobs", str(jobs), "--quiet"],
                              capture_output=True, text=True)
        wall = time.perf_counter() - t0
    return wall, proc.returncode == 0


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--case", default=str(ROOT / "cases" / "thesis_stability_fig431.yaml"))
    ap.add_argument("--only", default="map")
    ap.add_argument("--jobs", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--nonlinear", action="store_true",
                    help="time the nonlinear model instead (steps, first orbit, a located "
                         "bifurcation, the full-film code generation, the nonlinear map); "
                         "the last line is RESULT ...")
    ap.add_argument("--nonlinear-case",
                    default=str(ROOT / "cases" / "thesis_stability_fig433.yaml"))
    ap.add_argument("--bifurcation-case",
                    default=str(ROOT / "cases" / "thesis_stability_nonlinear.yaml"))
    ap.add_argument("--map-case",
                    default=str(ROOT / "cases" / "thesis_stability_nonlinear.yaml"))
    ap.add_argument("--skip-map", action="store_true",
                    help="with --nonlinear: leave out the nonlinear map (5+ minutes)")
    ap.add_argument("--map-out", default=None,
                    help="with --nonlinear: keep the map's result file in this directory")
    ap.add_argument("--skip-codegen", action="store_true",
                    help="with --nonlinear: leave out the full-film code generation")
    args = ap.parse_args()
    if args.nonlinear:
        return nonlinear_main(args)
    case = load_case(args.case)
    spt, n_state, n_point = step_time(args.case)
    print(f"linear excited model: {n_state} states, {spt:.3f} s per continuation step "
          f"(incl. Floquet and threshold refinement; {n_point} points, Omega_ex 450 rad/s)")
    table = None
    for jobs in args.jobs:
        wall, ok, table = run_map(case, args.only, jobs)
        print(f"--jobs {jobs}: {wall:.1f} s wall ({'ok' if ok else 'FAILED'})")
    if table is None:
        return
    print(f"\nunexcited threshold {float(table['unexcited_threshold_speed']):.1f} rad/s; "
          f"critical speeds {np.round(table['critical_speeds'], 1).tolist()} rad/s; "
          f"Omega_cr2 - Omega_cr1 = {float(table['critical_speed_difference']):.1f} rad/s")
    if "damped_frequency_at_threshold" in table:
        print("damped natural frequencies at the threshold: "
              f"{np.round(table['damped_frequency_at_threshold'], 1).tolist()} rad/s")
    print("\n| delta | anti-resonance Omega_ex [rad/s] | width (FWHM) [rad/s] | band "
          "[rad/s] | threshold gain [rad/s] |")
    print("|---|---|---|---|---|")
    for i, d in enumerate(table["delta"]):
        print(f"| {d:g} | {table['anti_resonance_frequency'][i]:.1f} | "
              f"{table['anti_resonance_width'][i]:.1f} | "
              f"{table['anti_resonance_band_low'][i]:.1f}-"
              f"{table['anti_resonance_band_high'][i]:.1f} | "
              f"{table['anti_resonance_gain'][i]:.1f} |")


def nonlinear_main(args):
    """The nonlinear figures, then ``RESULT step_plain_s=.. step_bifurcation_s=..
    first_orbit_s=.. map_s=.. codegen_full_s=..`` as the last line (``skipped`` for a
    figure left out)."""
    from gfb_casadi.continuation.pool import threads
    print(f"factorisation threads: {threads()} (GFB_CASADI_THREADS; the map's workers "
          "use 1 each)", flush=True)
    spt, n, how, first, npt = nonlinear_step_time(args.nonlinear_case)
    print(f"nonlinear ring-excited model: {n} states, {spt:.3f} s per continuation "
          f"step (ntst 12, ncol 4, Floquet {how}, {npt} points); first orbit "
          f"{first:.2f} s", flush=True)
    bif_s, kind, where, plain = bifurcation_step_time(args.bifurcation_case)
    print(f"step through the located {kind} point at {where:.6g} rad/s: {bif_s:.3f} s "
          f"(plain steps before it {plain:.3f} s)", flush=True)
    cg = "skipped"
    if not args.skip_codegen:
        secs, n_full = codegen_full_time(args.map_case)
        cg = f"{secs:.1f}"
        print(f"full-film model ({n_full} states): cold code generation + compilation "
              f"{secs:.1f} s", flush=True)
    map_s = "skipped"
    if not args.skip_map:
        wall, ok = nonlinear_map_time(args.map_case, keep=args.map_out)
        map_s = f"{wall:.1f}"
        print(f"{Path(args.map_case).name} --jobs 2: {wall:.1f} s wall "
              f"({'ok' if ok else 'FAILED'})", flush=True)
    print(f"RESULT step_plain_s={spt:.3f} step_bifurcation_s={bif_s:.3f} "
          f"first_orbit_s={first:.2f} map_s={map_s} codegen_full_s={cg}")


if __name__ == "__main__":
    main()

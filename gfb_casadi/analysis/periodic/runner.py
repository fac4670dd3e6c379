"""The periodic analyses of the parametrically excited rotor: ``continuation`` and
``stability_map`` (thesis 3.3, 4.3; Figs 4.3.1-4.3.3; their keys:
:class:`gfb_casadi.case.schema.analyses.ContinuationSpec` and ``StabilityMapSpec``).

The models come from :mod:`.model`, each branch is a picklable job (:mod:`.branch`) run
through :mod:`gfb_casadi.analysis.sweep` (local processes with ``--jobs N``, a Dask
cluster with ``--scheduler``), the map's post-processing is :mod:`.map`, the
two-parameter boundary :mod:`.boundary`; branches are written by
:mod:`gfb_casadi.io.branches`.
"""
from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from gfb_casadi.analysis import AnalysisFailed
from gfb_casadi.analysis.sweep import make_executor, run_sweep
from gfb_casadi.io.results import write_dataset
from gfb_casadi.io.store import analysis_jobs

from . import model as pm
from .branch import branch_job, mesh_size as pm_mesh
from gfb_casadi.io.branches import write_branch, write_failure
from .map import anti_resonance, campbell_comparison, mean_ring_threshold


def _job(data, spec, wex, delta, stop_on_loss=False) -> dict:
    """The picklable arguments of one ``branch.branch_job``."""
    nonlinear = data.get("kind") == "nonlinear"
    return {"model": data, "form": spec.form,
            "excitation_frequency": float(wex), "delta": float(delta),
            "speed_range": [float(v) for v in spec.speed_range],
            "ds": spec.ds, "max_steps": spec.max_steps, "ntst": spec.ntst,
            "locate_tol": spec.locate_tol,
            "ncol": spec.ncol, "max_frequency": spec.max_frequency,
            "outputs": list(spec.outputs or []), "stop_on_loss": stop_on_loss,
            "name": data["name"] if nonlinear else "linear_excited"}


def _earlier(ctx, group):
    """name -> the group of an analysis that ran before this one, or None (from the
    run's records; from the same file when the runner is called outside a run)."""
    def lookup(name):
        g = ctx.results(name) if hasattr(ctx, "results") else None
        if g is None and name in group.file:
            g = group.file[name]
        return g
    return lookup


def _model_data(ctx, spec, group):
    """The model data of the analysis; writes the ``bearing_whirl`` attribute and, at each
    mode's own whirl (``model: linear``), the whirl frequency its bearings were taken at
    (``bearing_whirl_frequency`` over ``bearing_whirl_speed``)."""
    if spec.model == "nonlinear":
        return pm.nonlinear_model_data(ctx, spec, log=ctx.log)
    data = pm.model_data(ctx, spec, log=ctx.log, earlier=_earlier(ctx, group))
    group.attrs["bearing_whirl"] = spec.bearing_whirl
    whirl = [b for b in data["bearings"] if "whirl_frequency" in b]
    if whirl:
        speeds = np.linspace(*spec.speed_range, spec.table_points)
        write_dataset(group, "bearing_whirl_speed", speeds, "rad/s", "rotor speeds of the "
                      "bearing coefficient tables", dims=["bearing_whirl_speed"])
        write_dataset(group, "bearing_whirl_frequency", whirl[0]["whirl_frequency"],
                      "rad/s", "whirl frequency the foil bearings' K and C are taken at: "
                      "the unexcited rotor's critical mode (the first to turn unstable, "
                      "each mode at its own whirl)", dims=["bearing_whirl_speed"])
    return data


def _failed(value) -> str | None:
    """Why a branch job that returned normally did not give its branch (or None)."""
    return None if value.get("success") else value.get("message", "failed")


def _with_progress(ctx, name, jobs, labels) -> list:
    """The jobs with a ``progress`` prefix for the lines of their steps (none with
    --quiet); the prefix is not part of what a job computes."""
    if not getattr(ctx, "shows_progress", False):
        return list(jobs)
    case = getattr(getattr(ctx, "case", None), "name", "gfb")
    return [dict(j, progress=f"[{case}] {name} {label}") for j, label in zip(jobs, labels)]


def _sweep(ctx, name, jobs, labels, on_done=None, func=None, verdict=_failed,
           after=None):
    """Run the jobs (of ``func``, default :func:`branch_job`) through
    :func:`run_sweep` with a progress over them, on the run's shared executor when
    there is one (``ctx.executor``; the run lock released while waiting for the jobs,
    ``ctx.released``), else on an executor of its own. after: per job, the job whose
    first orbit it starts from (``_delta_parents``), or None."""
    func = func if func is not None else branch_job
    progress = ctx.sweep_progress(f"{name} sweep", len(jobs)) \
        if hasattr(ctx, "sweep_progress") else None

    def sweep(ex):
        return run_sweep(func, _with_progress(ctx, name, jobs, labels), labels,
                         executor=ex, progress=progress, on_done=on_done,
                         verdict=verdict, wait=getattr(ctx, "released", None),
                         after=after, chain=_start_from)
    shared = getattr(ctx, "executor", None)
    if shared is not None:
        return sweep(shared)
    with make_executor(jobs=getattr(ctx, "jobs", 1) or 1,
                       scheduler=getattr(ctx, "scheduler", None)) as ex:
        return sweep(ex)


def _delta_parents(grid, nonlinear: bool) -> list:
    """Per grid point (delta, Omega_ex), the index of the grid point whose first orbit
    its ring homotopy goes on from (``branch.first_orbit``'s start): the same Omega_ex
    at the next smaller delta > 0, for the nonlinear model; None elsewhere (the linear
    model's first orbit is one Newton solve)."""
    parents = [None] * len(grid)
    if not nonlinear:
        return parents
    for i, (d, w) in enumerate(grid):
        below = [(dj, j) for j, (dj, wj) in enumerate(grid) if wj == w and 0 < dj < d]
        if below:
            parents[i] = max(below)[1]
    return parents


def _start_from(args, outcome):
    """A job's arguments with the first orbit of the job it follows (its outcome) as
    ``start``; unchanged when that job gave none (it failed, or found no first orbit)."""
    value = outcome.value if outcome.success else None
    start = value.get("first_orbit") if isinstance(value, dict) else None
    return dict(args, start=start) if start is not None else args


# ------------------------------------------------------------------ per-job records
# Every finished branch job is recorded at once in a file of its own
# (``io.store.JobStore``, written atomically): its grid point, success, threshold and,
# when the analysis stores branches, its branch. ``gfb run --resume`` reruns only the
# jobs an interrupted run did not finish. The group's ``jobs/<i>`` and ``branches/<k>``
# are written from the records in grid order, so ``k`` follows the grid, whatever the
# order in which the jobs ended.
@dataclass
class _Record:
    """delta, excitation_frequency (rad/s), threshold (rad/s), kind, success, message,
    branch (the record's h5py group of the branch, or None)."""
    delta: float
    excitation_frequency: float
    threshold: float = np.nan
    kind: str = "failed"
    success: bool = False
    message: str = ""
    has_branch: bool = False
    complete: bool = False


def _save_record(f, d, w, outcome, store_branch) -> _Record:
    v = outcome.value
    good = outcome.success and v["success"]
    rec = _Record(d, w, message=outcome.error if not outcome.success else v["message"])
    if good:
        rec = _Record(d, w, v["threshold"], v["threshold_kind"], True, v["message"],
                      store_branch, bool(v["complete"]))
        if store_branch:
            write_branch(f, v)
    start = v.get("first_orbit") if outcome.success else None
    if start is not None:
        _save_start(f.create_group("first_orbit"), start)
    f.attrs.update({"delta": d, "excitation_frequency": w, "success": rec.success,
                    "threshold": rec.threshold, "threshold_kind": rec.kind,
                    "message": rec.message, "has_branch": rec.has_branch,
                    "complete": rec.complete})
    return rec


def _save_start(g, start):
    """A job's first orbit (``branch.first_orbit_data``) in its record, for the job at
    the next delta when a run is resumed."""
    write_dataset(g, "state", start["state"], "1", "first orbit, model's scaled units "
                  "(time, state)", dims=["time", "state"])
    write_dataset(g, "tau", start["tau"], "1", "normalised time t / T", dims=["time"])
    if start["mesh"] is not None:
        write_dataset(g, "mesh", start["mesh"], "1", "collocation mesh in tau")
    g.attrs.update({"period": start["period"], "ntst": start["ntst"],
                    "ncol": start["ncol"], "params": json.dumps(start["params"])})


def _load_start(f) -> dict | None:
    """The first orbit saved by ``_save_start`` in a record; None without one or when it
    cannot be read as one (the job's homotopy then starts from delta 0: the record is
    only a start, and ``branch._chained_start`` checks that it fits the model)."""
    if "first_orbit" not in f:
        return None
    g = f["first_orbit"]
    try:
        params = json.loads(g.attrs["params"])
        if not isinstance(params, dict):
            return None
        return {"state": np.asarray(g["state"][()], float),
                "tau": np.asarray(g["tau"][()], float),
                "mesh": np.asarray(g["mesh"][()], float) if "mesh" in g else None,
                "period": float(g.attrs["period"]), "ntst": int(g.attrs["ntst"]),
                "ncol": int(g.attrs["ncol"]), "params": params}
    except (KeyError, TypeError, ValueError, AttributeError):
        return None


def _load_record(f) -> _Record:
    a = f.attrs
    return _Record(float(a["delta"]), float(a["excitation_frequency"]),
                   float(a["threshold"]), str(a["threshold_kind"]), bool(a["success"]),
                   str(a["message"]), bool(a["has_branch"]), bool(a["complete"]))


def _write_records(group, records, jobstore, labels) -> list:
    """``jobs/<i>`` (attributes) of every finished job and ``branches/<k>`` of the stored
    branches, in grid order; failures under ``failed/``. Returns the branch index of each
    grid point (-1: none)."""
    index, k = [], 0
    jg = group.require_group("jobs")
    for i, rec in enumerate(records):
        if rec is None:
            index.append(-1)
            continue
        if rec.has_branch:
            with jobstore.open(i) as f:
                f.copy(f["branches/0"], group.require_group("branches"), name=str(k))
        index.append(k if rec.has_branch else -1)
        k += rec.has_branch
        jg.create_group(str(i)).attrs.update({
            "delta": rec.delta, "excitation_frequency": rec.excitation_frequency,
            "success": rec.success, "threshold": rec.threshold,
            "threshold_kind": rec.kind, "branch_index": index[-1], "message": rec.message,
            "complete": rec.complete})
        if not rec.success:
            write_failure(group, labels[i], rec.message, rec.excitation_frequency, rec.delta)
    return index


def _run_jobs(ctx, spec, group, grid, jobs, labels, store_branches) -> tuple[list, list]:
    """Run the grid's branch jobs not already recorded and record each as it ends.

    grid [(delta, Omega_ex)], jobs (branch_job args), labels (str); store_branches:
    keep each successful branch. Returns (one _Record per grid entry, the branch index
    of each)."""
    with analysis_jobs(ctx, spec.name) as js:
        if not getattr(ctx, "resume", False):
            js.clear()
        records = [None] * len(grid)
        for i in js.finished():
            with js.open(i) as f:
                rec = _load_record(f)
            same = i < len(grid) and np.isclose(grid[i][0], rec.delta) and \
                np.isclose(grid[i][1], rec.excitation_frequency)
            if same and rec.success and rec.has_branch == store_branches:
                records[i] = rec
        todo = [i for i, r in enumerate(records) if r is None]
        if len(todo) < len(grid):
            ctx.log(f"{spec.name}: {len(grid) - len(todo)} of {len(grid)} branches kept "
                    "from the earlier run (--resume)")
        # each job after the one it starts from: in this sweep, or from its record
        parents = _delta_parents(grid, spec.model == "nonlinear")
        where = {i: k for k, i in enumerate(todo)}
        args, after = [jobs[i] for i in todo], [None] * len(todo)
        for k, i in enumerate(todo):
            j = parents[i]
            if j in where:
                after[k] = where[j]
            elif j is not None:
                with js.open(j) as f:
                    start = _load_start(f)
                args[k] = dict(args[k], start=start) if start is not None else args[k]

        def record(outcome):
            i = todo[outcome.index]
            d, w = grid[i]

            def write(f):
                records[i] = _save_record(f, d, w, outcome, store_branches)
            js.save(i, write)
            if getattr(ctx, "store", None) is not None:
                ctx.store.publish_partial(running=(
                    spec.name, lambda g: _write_records(g, records, js, labels), spec.type))

        _sweep(ctx, spec.name, args, [labels[i] for i in todo], on_done=record,
               after=after)
        return records, _write_records(group, records, js, labels)


def run_continuation(ctx, spec, group) -> bool:
    """Periodic branches in rotor speed, one per (delta, Omega_ex) (Figs 4.3.1-4.3.2)."""
    data = _model_data(ctx, spec, group)
    grid = [(d, w) for d in spec.delta_values for w in spec.excitation_frequency_values]
    jobs = [_job(data, spec, w, d) for d, w in grid]
    labels = [f"delta {d:g}, Omega_ex {w:g} rad/s" for d, w in grid]
    records, index = _run_jobs(ctx, spec, group, grid, jobs, labels, store_branches=True)
    th = [r.threshold for r in records]
    kind = [r.kind for r in records]
    dims = ["branch"]
    write_dataset(group, "delta", [d for d, _ in grid], "1", "amplitude ratio", dims)
    write_dataset(group, "excitation_frequency", [w for _, w in grid], "rad/s",
                  "excitation frequency Omega_ex", dims)
    write_dataset(group, "branch_index", index, "1", "branches/<k> (-1: failed)", dims)
    write_dataset(group, "threshold_speed", th, "rad/s",
                  "first loss of stability along the branch (nan: stable throughout)", dims)
    write_dataset(group, "threshold_kind", kind, "1", "kind of the first loss", dims)
    group.attrs.update({"model": spec.model, "form": spec.form,
                        "outputs": list(spec.outputs)})
    bad = [f"{labels[i]}: {r.message}" for i, r in enumerate(records)
           if not (r.success and r.complete)]
    if bad:
        raise AnalysisFailed(f"{len(bad)} of {len(grid)} branches failed or stopped short "
                             f"of the speed range; {bad[0]}")
    return True


def run_stability_map(ctx, spec, group) -> bool:
    """Threshold speed of instability vs excitation frequency per delta (Fig 4.3.3), the
    unexcited threshold, the anti-resonance and Omega_cr2 - Omega_cr1."""
    data = _model_data(ctx, spec, group)
    model = spec.model
    wex, dl = spec.excitation_frequency_values, spec.delta_values
    grid = [(0.0, float(wex[0]))] + [(d, w) for d in dl for w in wex]
    stop = not spec.store_branches               # only the first loss is needed
    jobs = [_job(data, spec, w, d, stop_on_loss=stop) for d, w in grid]
    labels = ["unexcited"] + [f"delta {d:g}, Omega_ex {w:g} rad/s" for d, w in grid[1:]]
    mean = _submit_mean_ring(ctx, spec, data, dl) if model == "nonlinear" else None
    records, _ = _run_jobs(ctx, spec, group, grid, jobs, labels,
                           store_branches=spec.store_branches)
    th = np.array([r.threshold for r in records], float)
    kinds = [r.kind for r in records]
    ok = [r.success for r in records]
    base = th[0]
    T = th[1:].reshape(len(dl), len(wex))
    K = np.array(kinds[1:]).reshape(len(dl), len(wex))
    write_dataset(group, "excitation_frequency", wex, "rad/s", "excitation frequency",
                  ["excitation_frequency"])
    write_dataset(group, "delta", dl, "1", "amplitude ratio", ["delta"])
    write_dataset(group, "threshold_speed", T, "rad/s", "threshold speed of instability "
                  "(nan: stable over speed_range)", ["delta", "excitation_frequency"],
                  model=model)
    write_dataset(group, "threshold_kind", K, "1", "bifurcation at the threshold",
                  ["delta", "excitation_frequency"])
    write_dataset(group, "unexcited_threshold_speed", base, "rad/s",
                  "threshold speed without excitation (delta = 0)")
    group.attrs["unexcited_threshold_kind"] = kinds[0]
    ar = [anti_resonance(wex, T[i], base) for i in range(len(dl))]
    for key, units, desc in (("frequency", "rad/s", "excitation frequency of the largest "
                              "threshold gain (parabola through the best 3 samples)"),
                             ("gain", "rad/s", "largest threshold speed minus the "
                              "unexcited threshold"),
                             ("width", "rad/s", "full width of the gain peak at half its "
                              "height"),
                             ("band_low", "rad/s", "lowest Omega_ex of the peak's band "
                              "with positive gain"),
                             ("band_high", "rad/s", "highest Omega_ex of that band")):
        write_dataset(group, f"anti_resonance_{key}", [a[key] for a in ar], units, desc,
                      ["delta"])
    if model == "nonlinear":
        _mean_ring(ctx, spec, data, wex, dl, T, group, mean)
    try:
        cmp = campbell_comparison(ctx, spec, data, base, _earlier(ctx, group))
    except (ValueError, RuntimeError, ArithmeticError) as err:   # the map stands alone
        ctx.log(f"{spec.name}: no Campbell comparison ({type(err).__name__}: {err})")
        group.attrs["campbell_comparison_error"] = f"{type(err).__name__}: {err}"
        cmp = {}
    for key, (value, units, desc) in cmp.items():
        write_dataset(group, key, value, units, desc)
    group.attrs.update({"model": model, "form": spec.form,
                        "compare_with": spec.compare_with or ""})
    if spec.boundary and model == "nonlinear":
        ctx.log(f"{spec.name}: boundary tracing is available for model: linear only")
    elif spec.boundary:
        _boundary(ctx, spec, data, wex, dl, T, group)
    for i, d in enumerate(dl):
        ctx.log(f"{spec.name}: delta {d:g}: anti-resonance at {ar[i]['frequency']:.1f} "
                f"rad/s, gain {ar[i]['gain']:.1f} rad/s, width {ar[i]['width']:.1f} rad/s "
                f"(unexcited threshold {base:.1f} rad/s)")
    return _map_success(ctx, spec, ok, len(dl), group)


def _map_success(ctx, spec, ok, n_delta, group) -> bool:
    """A map stands when the unexcited branch and at least one branch per delta did:
    the failed points stay NaN (kind "failed", reasons in ``failed/``) and are counted
    in the attribute ``failed_branches``. ok: [unexcited, delta-major grid] bools."""
    n_failed = int(len(ok) - np.sum(ok))
    group.attrs["failed_branches"] = n_failed
    per_delta = np.array(ok[1:], bool).reshape(n_delta, -1)
    if n_failed:
        ctx.log(f"{spec.name}: {n_failed} of {len(ok)} branches failed (NaN in the map, "
                "reasons in failed/)")
    return bool(ok[0]) and bool(np.all(per_delta.any(axis=1)))


def _submit_mean_ring(ctx, spec, data, dl):
    """The futures of ``map.mean_ring_threshold`` per delta of ``dl`` on the run's shared
    executor, submitted ahead of the map's branch jobs (they took 9 s in this process
    after the sweep, the workers idle); None without a shared executor (a sequential
    run computes them in :func:`_mean_ring`). A stop cancels them with the branch jobs."""
    shared = getattr(ctx, "executor", None)
    if shared is None:
        return None
    return [shared.submit(mean_ring_threshold, data, float(d), list(spec.speed_range))
            for d in dl]


def _mean_ring(ctx, spec, data, wex, dl, T, group, futures=None):
    """Nonlinear model: per delta, the threshold with the rings held at their mean
    deformation (``map.mean_ring_threshold``; from ``futures`` of
    :func:`_submit_mean_ring` when given) and the threshold gain over it."""
    if futures is None:
        mean = np.array([mean_ring_threshold(data, d, spec.speed_range) for d in dl])
    else:
        with ctx.released():                    # the run lock, while they end
            mean = np.array([f.result() for f in futures], float)
    write_dataset(group, "mean_ring_threshold_speed", mean, "rad/s", "threshold speed "
                  "with the rings held still at their mean deformation (static foil-base "
                  "lobing: the ring's mean effect without the parametric one)", ["delta"])
    gain = [anti_resonance(wex, T[i], mean[i])["gain"] for i in range(len(dl))]
    write_dataset(group, "anti_resonance_gain_over_mean_ring", gain, "rad/s",
                  "largest threshold speed minus mean_ring_threshold_speed", ["delta"])
    for d, m, g in zip(dl, mean, gain):
        ctx.log(f"{spec.name}: delta {d:g}: rings held at their mean: threshold {m:.1f} "
                f"rad/s; the excitation adds up to {g:.1f} rad/s to it")


run_continuation.supports_resume = True
run_stability_map.supports_resume = True


def boundary_job(args: dict) -> dict:
    """Trace the stability boundary both ways from args["start"] = (Omega_ex, Omega)."""
    from .boundary import trace_boundary
    model = pm.build_model(args["model"])
    prob = pm.problem(model, args["form"], "linear_excited")
    lo, hi = args["speed_range"]
    bounds = (tuple(args["excitation_range"]), (lo, hi))
    parts = [trace_boundary(prob, model, args["form"], args["start"], args["delta"],
                            ds=args["ds"], direction=sgn, bounds=bounds,
                            max_steps=args["max_steps"], ntst=args["ntst"],
                            ncol=args["ncol"]) for sgn in (-1.0, 1.0)]
    a, b = parts
    cat = lambda k: np.r_[getattr(a, k)[::-1], getattr(b, k)[1:]]  # noqa: E731
    return {"excitation_frequency": cat("excitation_frequency"), "speed": cat("speed"),
            "angle": cat("angle"), "stop_reason": f"{a.stop_reason}; {b.stop_reason}",
            "evaluations": a.evaluations + b.evaluations}


def _boundary(ctx, spec, data, wex, dl, T, group):
    """Two-parameter boundary per delta from the map's largest finite threshold."""
    jobs, labels = [], []
    for i, d in enumerate(dl):
        if not np.any(np.isfinite(T[i])):
            continue
        k = int(np.nanargmax(T[i]))
        base = _job(data, spec, wex[k], d)
        base["ntst"] = pm_mesh(base, wex[k])
        jobs.append(dict(base, start=(float(wex[k]), float(T[i, k])),
                         excitation_range=(float(wex[0]), float(wex[-1])),
                         ds=spec.boundary_ds, max_steps=spec.boundary_max_steps))
        labels.append(f"boundary delta {d:g}")
    outcomes = _sweep(ctx, spec.name, jobs, labels, func=boundary_job, verdict=None)
    root = group.require_group("boundary")
    for job, label, o in zip(jobs, labels, outcomes):
        if not o.success:
            root.attrs[label] = f"failed: {o.error}"
            continue
        g = root.create_group(str(len(root)))
        g.attrs.update({"delta": job["delta"], "stop_reason": o.value["stop_reason"],
                        "evaluations": o.value["evaluations"],
                        "method": "pseudo-arclength continuation of max|mu| - 1 = 0 in "
                                  "(excitation_frequency, speed)"})
        write_dataset(g, "excitation_frequency", o.value["excitation_frequency"], "rad/s",
                      "excitation frequency along the boundary", ["point"])
        write_dataset(g, "speed", o.value["speed"], "rad/s",
                      "rotor speed along the boundary", ["point"])
        write_dataset(g, "angle", o.value["angle"], "rad", "argument of the critical "
                      "multiplier (0 < angle < pi: Neimark-Sacker)", ["point"])

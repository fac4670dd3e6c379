"""Run a validated case: build the models, run each analysis, write results and plots.

``run_case(case, out_dir)`` writes ``<out_dir>/<case.name>.h5`` (docs/architecture.md) and
the PNG plots beside it. Each analysis ``type`` maps to a runner ``module:function``
(``RUNNERS``), imported only when a case uses it, with the signature

    run_<type>(ctx: RunContext, spec, group: h5py.Group) -> bool   # True = success

Runners write datasets with :func:`gfb_casadi.io.results.write_dataset` and report
non-convergence by returning False; an exception in a runner marks that analysis failed
and the run goes on with the next one.

With ``jobs > 1`` (or a Dask ``scheduler``) the analyses run side by side in threads that
take turns on one run lock and share one executor (:mod:`gfb_casadi.schedule`); with
``jobs=1`` one after another. Either way the result file is the same.
"""
from __future__ import annotations

import contextlib
import difflib
import importlib
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from gfb_casadi.analysis import AnalysisFailed
from gfb_casadi.case import Case, CaseError, build
from gfb_casadi.progress import LOGGER, Progress, shown as progress_shown

RUNNERS = {
    "modal": "gfb_casadi.analysis.rotordynamics:run_modal",
    "campbell": "gfb_casadi.analysis.rotordynamics:run_campbell",
    "unbalance": "gfb_casadi.analysis.rotordynamics:run_unbalance",
    "coefficients": "gfb_casadi.analysis.coefficients:run_coefficients",
    "coefficients_excited": "gfb_casadi.analysis.coefficients:run_coefficients_excited",
    "equilibrium": "gfb_casadi.analysis.equilibrium:run_equilibrium",
    "transient": "gfb_casadi.analysis.transient:run_transient",
    "continuation": "gfb_casadi.analysis.periodic.runner:run_continuation",
    "stability_map": "gfb_casadi.analysis.periodic.runner:run_stability_map",
    "quasi_periodic": "gfb_casadi.analysis.quasi_periodic.runner:run_quasi_periodic",
}


# the analysis types whose runners map jobs over the executor (analysis.sweep)
SWEEPS = ("continuation", "stability_map")


def runner_of(type_: str):
    """The runner function of an analysis type (its module imported on first use, so
    that a case imports only the analyses it runs)."""
    module_name, func_name = RUNNERS[type_].split(":")
    return getattr(importlib.import_module(module_name), func_name)


class RunContext:
    """What a runner gets besides its spec: the case, messages, and the case's models
    (built by :mod:`gfb_casadi.case.build`, each once)."""

    def __init__(self, case: Case, out_dir, quiet: bool = False, jobs: int = 1,
                 scheduler: str | None = None, resume: bool = False, debug: bool = False):
        self.case = case
        self.out_dir = Path(out_dir)
        self.quiet = quiet
        self.jobs = jobs
        self.scheduler = scheduler
        self.resume = resume
        self.debug = debug
        self.store = None              # the run's records (io.store.RunStore)
        self.schedule = None           # how the analyses run (schedule.Schedule)
        self._rotor = None
        self._reduced = None
        self._coefficients = {}
        self._progress = {}            # analysis name -> Progress of its points

    # -- messages
    def log(self, msg: str) -> None:
        """``[case] msg`` at INFO on the ``gfb_casadi`` logger (none with --quiet)."""
        if not self.quiet:
            LOGGER.info("[%s] %s", self.case.name, msg)

    @property
    def shows_progress(self) -> bool:
        """Not --quiet, and the ``gfb_casadi`` logger shows INFO (``progress.configure``)."""
        return not self.quiet and progress_shown()

    def progress(self, name: str, k: int, n: int, detail: str = "") -> None:
        """Point k (from 1) of n of analysis ``name`` done: ``name: point k of n
        (detail); 12 s elapsed, about 40 s left`` (a bar on a terminal, else a line
        at most every 10 s and at the end; :class:`gfb_casadi.progress.Progress`)."""
        if not self.shows_progress:
            return
        p = self._progress.get(name)
        if p is None or k == 1:
            p = self._progress[name] = Progress(
                f"[{self.case.name}] {name}", n, "point",
                emit=lambda line: LOGGER.info("%s", line))
        p.update(k, f"point {k} of {n}" + (f" ({detail})" if detail else ""))

    def sweep_progress(self, label: str, n: int) -> Progress | None:
        """A Progress over the ``n`` jobs of a sweep (None with --quiet)."""
        if not self.shows_progress:
            return None
        return Progress(f"[{self.case.name}] {label}", n, "job", every=0.0,
                        emit=lambda line: LOGGER.info("%s", line))

    # -- the run's records and its shared executor
    def results(self, name: str):
        """The group of an analysis that finished earlier in this run, read-only, or
        None (cases refer to earlier analyses: modulation_from, campbell). In a
        concurrent run, an earlier analysis still running is waited for (the run lock
        released meanwhile, ``Schedule.await_finished``)."""
        if self.store is None:
            return None
        if self.schedule is not None:
            self.schedule.await_finished(name)
        return self.store.group(name)

    @property
    def executor(self):
        """The executor all the sweeps of a concurrent run share (None otherwise: each
        sweep opens its own)."""
        return None if self.schedule is None else self.schedule.executor()

    def released(self):
        """A context manager that releases the run lock while its block waits (for the
        jobs of a sweep, ``run_sweep(wait=ctx.released)``); nothing in a sequential run."""
        return contextlib.nullcontext() if self.schedule is None else \
            self.schedule.released()

    @property
    def concurrent(self) -> bool:
        """The analyses run side by side (``--jobs N > 1`` or ``--scheduler``)."""
        return self.schedule is not None and self.schedule.concurrent

    # -- case look-ups
    def bearing(self, name: str):
        return self.case.bearing(name)

    @property
    def rotor_bearings(self) -> tuple:
        """The bearings that sit on the rotor (those with a node), in case order."""
        return build.rotor_bearings(self.case)

    def master_nodes(self) -> tuple[int, ...]:
        """Reduction masters: the case's nodes plus every bearing and disk node."""
        return build.master_nodes(self.case)

    # -- models
    def rotor(self):
        """The assembled RotorModel (cached), or None for a case without a rotor."""
        if self._rotor is None and self.case.rotor is not None:
            self._rotor = build.rotor_model(self.case.rotor)
        return self._rotor

    def reduced_rotor(self):
        """The rotor reduced per ``rotor.reduction`` (cached), or None without one."""
        if self._reduced is None and self.case.rotor is not None:
            self._reduced = build.reduced_rotor(self.case, self.rotor())
        return self._reduced

    def static_reactions(self) -> np.ndarray:
        """Upward static force (N) of each rotor bearing under gravity, in case order."""
        return build.static_reactions(self.case, self.rotor())

    def bearing_load(self, name: str) -> float:
        """Static load (N, upward) of the named rotor bearing: its reaction under gravity
        with every rotor bearing rigid in y (thesis 2.4.21-2.4.24)."""
        names = [b.name for b in self.rotor_bearings]
        return float(self.static_reactions()[names.index(name)])

    def unbalances(self, spec) -> list:
        """The unbalances of an analysis (``build.unbalances``)."""
        return build.unbalances(spec, self.rotor())

    def system(self, spec=None, unbalances=()):
        """The case's (reduced, if it says so) rotor on all its bearings with gravity, the
        foil bearings on their transient model (``build.rotor_bearing_system``)."""
        return build.rotor_bearing_system(self.case, self.rotor(), self.reduced_rotor(),
                                          spec, unbalances)

    def bearing_tables(self, speeds=None) -> list:
        """A CoefficientTable per rotor bearing, in case order (cached).

        Linear bearings: their constant matrices or tables. Foil bearings: tabulated
        under their static reaction as load over ``speeds`` (rad/s, needed then; more
        than ``build.FOIL_TABLE_POINTS`` speeds are replaced by that many evenly spaced
        over their range, and the table is interpolated between).
        """
        foil = any(b.type == "foil" for b in self.rotor_bearings)
        if speeds is not None and len(speeds) > build.FOIL_TABLE_POINTS and foil:
            speeds = np.linspace(np.min(speeds), np.max(speeds), build.FOIL_TABLE_POINTS)
        key = None if speeds is None else tuple(np.round(np.asarray(speeds, float), 12))
        if key not in self._coefficients:
            if foil and speeds is None:
                raise ValueError("foil bearings need the analysis speeds")
            loads = self.static_reactions() if foil else None
            tables = []
            for i, b in enumerate(self.rotor_bearings):
                if b.type == "linear":
                    tables.append(build.linear_table(b))
                    continue
                if self._twin_table(tables, loads, i):
                    continue
                self.log(f"bearing {b.name}: coefficient table over {len(key)} speeds, "
                         f"load {loads[i]:.4g} N")
                tables.append(build.foil_table(b, float(loads[i]), np.asarray(key)))
            self._coefficients[key] = tables
        return self._coefficients[key]

    def bearing_coefficients(self, speeds=None, whirl_frequencies=None) -> list:
        """``BearingCoefficients(node, coefficients)`` of every rotor bearing (the tables
        of :meth:`bearing_tables`), as the modal analyses take them; with
        ``whirl_frequencies`` (rad/s) the foil bearings also at any whirl frequency in
        their range (``at_whirl``, :meth:`whirl_tables`), for ``bearing_whirl: modal``."""
        from gfb_casadi.models.rotor import BearingCoefficients
        if whirl_frequencies is None:
            return [BearingCoefficients(b.node, t.at)
                    for b, t in zip(self.rotor_bearings, self.bearing_tables(speeds))]
        return [BearingCoefficients(b.node, sync.at, *((None, None) if whirl is None else
                                                       (whirl.at, whirl.whirl_slope)))
                for b, (sync, whirl) in zip(self.rotor_bearings,
                                            self.whirl_tables(speeds, whirl_frequencies))]

    def _twin_table(self, tables, loads, i) -> bool:
        """Append to ``tables`` (those of bearings 0..i-1) bearing i's as an earlier
        twin's (``build.foil_twin``) and say so; False when it has none."""
        bearings = self.rotor_bearings
        j = build.foil_twin(bearings, loads, i)
        if j is None:
            return False
        self.log(f"bearing {bearings[i].name}: the coefficient table of {bearings[j].name} "
                 f"(the same bearing under the same load)")
        tables.append(build.renamed(tables[j], bearings[i].name))
        return True

    def whirl_tables(self, speeds, whirl_frequencies) -> list:
        """(synchronous, over-whirl) CoefficientTable pair per rotor bearing, in case
        order (cached); a linear bearing's pair is (its table, None): no frequency
        dependence. Speeds coarsened as in :meth:`bearing_tables`."""
        if len(speeds) > build.FOIL_TABLE_POINTS:
            speeds = np.linspace(np.min(speeds), np.max(speeds), build.FOIL_TABLE_POINTS)
        key = ("whirl", tuple(np.round(np.asarray(speeds, float), 12)),
               tuple(np.round(np.asarray(whirl_frequencies, float), 12)))
        if key not in self._coefficients:
            loads = self.static_reactions()
            tables = []
            for i, b in enumerate(self.rotor_bearings):
                if b.type == "linear":
                    tables.append((build.linear_table(b), None))
                    continue
                if self._twin_table(tables, loads, i):
                    continue
                self.log(f"bearing {b.name}: coefficient table over {len(key[1])} speeds "
                         f"x {len(key[2])} whirl frequencies [{key[2][0]:.4g}, "
                         f"{key[2][-1]:.4g}] rad/s, load {loads[i]:.4g} N")
                tables.append(build.foil_whirl_tables(b, float(loads[i]),
                                                      np.asarray(key[1]),
                                                      np.asarray(key[2])))
            self._coefficients[key] = tables
        return self._coefficients[key]


def infinite_datasets(group) -> list[str]:
    """``name: k of n entries infinite`` for every dataset of ``group`` holding +-inf
    (NaN marks a missing value in the results; infinity is an overflow, never a result)."""
    out = []

    def check(name, obj):
        if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "fc":
            values = np.asarray(obj[()])
            n_inf = int(np.count_nonzero(np.isinf(values)))
            if n_inf:
                out.append(f"{name}: {n_inf} of {values.size} entries infinite")
    group.visititems(check)
    return out


@dataclass
class AnalysisOutcome:
    name: str
    type: str
    success: bool
    elapsed: float
    message: str = ""
    plots: list = field(default_factory=list)


@dataclass
class RunReport:
    path: Path
    outcomes: list = field(default_factory=list)

    @property
    def success(self) -> bool:
        return all(o.success for o in self.outcomes)

    @property
    def plots(self) -> list:
        return [p for o in self.outcomes for p in o.plots]


def select_analyses(case: Case, only=None) -> list:
    """The analyses to run: all, or those named in ``only`` (a name or a list)."""
    if only is None:
        return list(case.analyses)
    names = [only] if isinstance(only, str) else list(only)
    known = [a.name for a in case.analyses]
    for n in names:
        if n not in known:
            near = difflib.get_close_matches(n, known, n=1)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise CaseError("--only", f"no analysis named '{n}' in the case "
                                      f"({', '.join(known)}){hint}")
    return [a for a in case.analyses if a.name in names]


def run_case(case: Case, out_dir, only=None, quiet: bool = False, jobs: int = 1,
             scheduler: str | None = None, resume: bool = False,
             plots: bool = True, force: bool = False, debug: bool = False) -> RunReport:
    """Run the case's analyses (or ``only`` those) and write ``<out_dir>/<name>.h5``.

    The run's records live in ``<out_dir>/.<name>.run/`` until it ends (``io.store``):
    a killed run loses at most the analysis or branch job in progress, ``resume``
    continues it, and ``<name>.h5`` is replaced only when the run ends. With ``jobs > 1``
    or a ``scheduler`` the analyses run concurrently on one shared executor
    (:mod:`gfb_casadi.schedule`; the outcomes still in case order). force: replace
    a file at the result path that is not a gfb result. Raises CaseError (before any
    file is written) for an unknown ``--only`` name or an unusable output directory.
    """
    from gfb_casadi.io.store import RunStore, StoreError
    from gfb_casadi.schedule import Schedule
    selected = select_analyses(case, only)
    runners = {a.name: runner_of(a.type) for a in selected}
    ctx = RunContext(case, out_dir, quiet=quiet, jobs=jobs, scheduler=scheduler,
                     resume=resume, debug=debug)
    try:
        store = RunStore(out_dir, case, resume=resume, force=force, log=ctx.log)
    except StoreError as err:
        raise CaseError(err.path, err.message) from None
    ctx.store = store
    ctx.schedule = Schedule([a.name for a in selected], jobs=jobs, scheduler=scheduler,
                            pool=any(a.type in SWEEPS for a in selected))
    specs = {a.name: a for a in selected}
    report = RunReport(store.final)
    try:
        with ctx.schedule:
            report.outcomes = ctx.schedule.run(
                lambda name: _run_one(ctx, store, specs[name], runners[name], plots))
        store.publish_final()
    finally:
        store.close()
    return report


def _run_one(ctx: RunContext, store, spec, runner, plots: bool) -> AnalysisOutcome:
    """Run one analysis into its record, with success, elapsed time and message; plot."""
    if store.done(spec.name):
        ctx.log(f"{spec.name}: already done, skipped (--resume)")
        return AnalysisOutcome(spec.name, spec.type, True, 0.0, "already done")
    ctx.log(f"{spec.name}: {spec.type} ...")
    t0 = time.perf_counter()
    with store.analysis(spec) as group:
        try:
            ok = bool(runner(ctx, spec, group))
            message = "" if ok else "did not converge (see the group's datasets)"
            bad = infinite_datasets(group) if ok else []
            if bad:
                ok, message = False, f"results not finite: {'; '.join(bad)}"
        except AnalysisFailed as err:             # a runner's own verdict, named
            ok, message = False, str(err)
        except Exception as err:  # a failed analysis must not stop the others
            ok, message = False, f"{type(err).__name__}: {err}"
            ctx.log(f"{spec.name}: FAILED: {message}")
            if ctx.debug:
                traceback.print_exc(file=sys.stderr)
        elapsed = time.perf_counter() - t0
        group.attrs.update({"success": ok, "elapsed": elapsed, "message": message})
    outcome = AnalysisOutcome(spec.name, spec.type, ok, elapsed, message)
    partial = store.publish_partial()
    if plots and ok:
        from gfb_casadi import plotting
        try:
            with h5py.File(partial, "r") as f:
                outcome.plots = plotting.plot_group(f[spec.name], ctx.out_dir)
        except Exception as err:
            outcome.success = False
            outcome.message = f"plotting failed: {type(err).__name__}: {err}"
            ctx.log(f"{spec.name}: {outcome.message}")
    ctx.log(f"{spec.name}: {'done' if outcome.success else 'FAILED'} in {elapsed:.2f} s"
            + (" (wall time, alongside the other analyses)" if ctx.concurrent else "")
            + (f", {len(outcome.plots)} plot(s)" if outcome.plots else ""))
    return outcome

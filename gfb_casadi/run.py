"""Run a validated case: build the models, run each analysis, write results and plots.

``run_case(case, out_dir)`` writes ``<out_dir>/<case.name>.h5`` (DESIGN section 6) and
the PNG plots beside it. Each analysis ``type`` maps to a runner ``module:function``
(``RUNNERS``), imported only when a case uses it, with the signature

    run_<type>(ctx: RunContext, spec, group: h5py.Group) -> bool   # True = success

Runners write datasets with :func:`gfb_casadi.io.results.write_dataset` and report
non-convergence by returning False; an exception in a runner marks that analysis failed
and the run goes on with the next one.
"""
from __future__ import annotations

import difflib
import importlib
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gfb_casadi.case import Case, CaseError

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
}


FOIL_TABLE_POINTS = 25     # most speeds at which a foil bearing's coefficients are solved


class NotImplementedAnalysis(CaseError):
    """The case asks for an analysis type whose runner is not in this version."""


def resolve_runner(type_: str, path: str = "type"):
    """Import the runner of an analysis type; a missing module or function is reported
    as ``analysis type X is not implemented in this version``."""
    module_name, func_name = RUNNERS[type_].split(":")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        if err.name is not None and module_name.startswith(err.name):
            raise NotImplementedAnalysis(
                path, f"analysis type '{type_}' is not implemented in this version") from None
        raise
    func = getattr(module, func_name, None)
    if func is None:
        raise NotImplementedAnalysis(
            path, f"analysis type '{type_}' is not implemented in this version")
    return func


def _linear_coefficients(spec):
    """coefficients(speed) -> (K, C) of a linear bearing: constant or interpolated in speed
    (linearly, held constant outside the table)."""
    speeds = np.asarray(spec.speeds, dtype=float) if spec.speeds is not None else None

    def at(table, speed):
        if table.ndim == 2:
            return np.array(table)
        flat = table.reshape(len(table), 4)
        return np.array([np.interp(speed, speeds, flat[:, j]) for j in range(4)]).reshape(2, 2)

    def coefficients(speed):
        return at(spec.stiffness, speed), at(spec.damping, speed)
    return coefficients


class RunContext:
    """What a runner gets besides its spec: the case, logging, and the built models."""

    def __init__(self, case: Case, out_dir, quiet: bool = False, jobs: int = 1,
                 scheduler: str | None = None, resume: bool = False):
        self.case = case
        self.out_dir = Path(out_dir)
        self.quiet = quiet
        self.jobs = jobs
        self.scheduler = scheduler
        self.resume = resume
        self._rotor = None
        self._reduced = None
        self._coefficients = {}

    # -- messages
    def log(self, msg: str) -> None:
        """A progress line on stderr (silenced by --quiet)."""
        if not self.quiet:
            print(f"[{self.case.name}] {msg}", file=sys.stderr, flush=True)

    def progress(self, name: str, k: int, n: int, detail: str = "") -> None:
        """``name: point k of n`` (k from 1), at most about 10 lines per analysis."""
        if k == 1 or k == n or k % max(1, n // 10) == 0:
            self.log(f"{name}: point {k} of {n}" + (f" ({detail})" if detail else ""))

    # -- case look-ups
    def bearing(self, name: str):
        return self.case.bearing(name)

    @property
    def rotor_bearings(self) -> tuple:
        """The bearings that sit on the rotor (those with a node), in case order."""
        return tuple(b for b in self.case.bearings if b.node is not None)

    def master_nodes(self) -> tuple[int, ...]:
        """Reduction masters: the case's nodes plus every bearing and disk node."""
        rotor = self.case.rotor
        nodes = set(rotor.reduction.masters) if rotor.reduction else set()
        nodes |= {b.node for b in self.rotor_bearings} | {d.node for d in rotor.disks}
        return tuple(sorted(nodes))

    # -- models
    def rotor(self):
        """The assembled RotorModel (cached), or None for a case without a rotor."""
        if self._rotor is None and self.case.rotor is not None:
            from gfb_casadi.models.rotor import Disk, Material, ShaftSection, assemble_rotor
            r = self.case.rotor
            mats = {}
            for s in r.shaft:
                m = s.material
                mats.setdefault(m.name, Material(m.youngs_modulus, m.shear_modulus,
                                                 m.density))
            sections = [ShaftSection(s.length, s.outer_diameter, s.inner_diameter,
                                     s.elements, mats[s.material.name],
                                     stiffness_outer_diameter=s.stiffness_outer_diameter,
                                     stiffness_inner_diameter=s.stiffness_inner_diameter,
                                     shear_factor=s.shear_factor) for s in r.shaft]
            disks = [Disk(d.node, d.mass, d.polar_inertia, d.diametral_inertia)
                     for d in r.disks]
            self._rotor = assemble_rotor(sections, disks, rayleigh_alpha=r.rayleigh.alpha,
                                         rayleigh_beta=r.rayleigh.beta)
        return self._rotor

    def static_reactions(self) -> np.ndarray:
        """Upward static force (N) of each rotor bearing under gravity, in case order."""
        nodes = [b.node for b in self.rotor_bearings]
        return np.asarray(self.rotor().static_reactions(nodes, self.case.rotor.gravity))

    def bearing_load(self, name: str) -> float:
        """Static load (N, upward) of the named rotor bearing: its reaction under gravity
        with every rotor bearing rigid in y (thesis 2.4.21-2.4.24)."""
        names = [b.name for b in self.rotor_bearings]
        return float(self.static_reactions()[names.index(name)])

    def bearing_coefficients(self, speeds=None) -> list:
        """``BearingCoefficients(node, coefficients)`` for every bearing on the rotor.

        Linear bearings: their constant matrices or tables. Foil bearings: tabulated
        under their static reaction as load over ``speeds`` (rad/s, needed then; more
        than FOIL_TABLE_POINTS speeds are replaced by that many evenly spaced over their
        range, and the table is interpolated between).
        """
        from gfb_casadi.models.rotor import BearingCoefficients
        if speeds is not None and len(speeds) > FOIL_TABLE_POINTS and any(
                b.type == "foil" for b in self.rotor_bearings):
            speeds = np.linspace(np.min(speeds), np.max(speeds), FOIL_TABLE_POINTS)
        key = None if speeds is None else tuple(np.round(np.asarray(speeds, float), 12))
        if key in self._coefficients:
            return self._coefficients[key]
        out, loads = [], None
        for i, b in enumerate(self.rotor_bearings):
            if b.type == "linear":
                out.append(BearingCoefficients(b.node, _linear_coefficients(b)))
                continue
            if speeds is None:
                raise ValueError(f"foil bearing '{b.name}' needs the analysis speeds")
            from gfb_casadi.analysis.coefficients import foil_coefficient_function
            if loads is None:
                loads = self.static_reactions()
            self.log(f"bearing {b.name}: coefficient table over {len(key)} speeds, "
                     f"load {loads[i]:.4g} N")
            out.append(BearingCoefficients(
                b.node, foil_coefficient_function(b, float(loads[i]), np.asarray(key))))
        self._coefficients[key] = out
        return out

    def reduced_rotor(self):
        """The rotor reduced per ``rotor.reduction`` (cached), or None without one."""
        red = self.case.rotor.reduction if self.case.rotor is not None else None
        if red is None:
            return None
        if self._reduced is None:
            from gfb_casadi.models.rotor import reduction
            self._reduced = reduction.reduce(self.rotor(), red.method, self.master_nodes(),
                                             red.modes)
        return self._reduced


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
             plots: bool = True) -> RunReport:
    """Run the case's analyses (or ``only`` those) and write ``<out_dir>/<name>.h5``.

    Raises CaseError (before any file is written) for an unknown ``--only`` name or an
    analysis type this version does not implement.
    """
    from gfb_casadi.io import results
    selected = select_analyses(case, only)
    index = {a.name: i for i, a in enumerate(case.analyses)}
    runners = {a.name: resolve_runner(a.type, f"analyses[{index[a.name]}].type")
               for a in selected}
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise CaseError("--out", f"cannot create the output directory: {err}") from None
    path = out_dir / f"{case.name}.h5"
    mode = "a" if resume and path.exists() else "w"
    if mode == "a":
        _check_resumable(path, case)
    ctx = RunContext(case, out_dir, quiet=quiet, jobs=jobs, scheduler=scheduler,
                     resume=resume)
    report = RunReport(path)
    with results.open_results(path, case.text, mode=mode) as f:
        for spec in selected:
            report.outcomes.append(_run_one(ctx, f, spec, runners[spec.name], plots))
    return report


def _check_resumable(path: Path, case: Case) -> None:
    import h5py

    from gfb_casadi.io import results
    try:
        with h5py.File(path, "r") as f:
            same = f.attrs.get("model_hash") == results.model_hash(case.text)
    except OSError as err:
        raise CaseError("--resume", f"cannot read {path}: {err}") from None
    if not same:
        raise CaseError("--resume", f"{path} was written for a different case "
                                    f"(model_hash differs); run without --resume")


def _run_one(ctx: RunContext, f, spec, runner, plots: bool) -> AnalysisOutcome:
    """Run one analysis into its group, record success, elapsed time, message; plot."""
    from gfb_casadi.io import results
    if ctx.resume and spec.name in f and bool(f[spec.name].attrs.get("success", False)):
        ctx.log(f"{spec.name}: already done, skipped (--resume)")
        return AnalysisOutcome(spec.name, spec.type, True, 0.0, "already done")
    keep = ctx.resume and getattr(runner, "supports_resume", False)
    group = results.analysis_group(f, spec.name, spec.type, replace=not keep)
    if "success" in group.attrs:
        del group.attrs["success"]
    ctx.log(f"{spec.name}: {spec.type} ...")
    t0 = time.perf_counter()
    try:
        ok = bool(runner(ctx, spec, group))
        message = "" if ok else "did not converge (see the group's datasets)"
    except Exception as err:  # a failed analysis must not stop the others
        ok = False
        message = f"{type(err).__name__}: {err}"
        ctx.log(f"{spec.name}: FAILED: {message}")
        if not ctx.quiet:
            traceback.print_exc(file=sys.stderr)
    elapsed = time.perf_counter() - t0
    group.attrs.update({"success": ok, "elapsed": elapsed, "message": message})
    f.flush()
    outcome = AnalysisOutcome(spec.name, spec.type, ok, elapsed, message)
    if plots and ok:
        from gfb_casadi import plotting
        try:
            outcome.plots = plotting.plot_group(group, ctx.out_dir)
        except Exception as err:
            outcome.success = False
            outcome.message = f"plotting failed: {type(err).__name__}: {err}"
            ctx.log(f"{spec.name}: {outcome.message}")
    ctx.log(f"{spec.name}: {'done' if outcome.success else 'FAILED'} in {elapsed:.2f} s"
            + (f", {len(outcome.plots)} plot(s)" if outcome.plots else ""))
    return outcome

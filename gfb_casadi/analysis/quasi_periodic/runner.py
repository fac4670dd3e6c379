"""`quasi_periodic`: invariant tori of the unbalanced, ring-excited rotor continued in
rotor speed, one branch per delta (docs/user_guide.md, docs/results.md).

Each branch starts at ``speed_range[0]`` from the static state (the unexcited
equilibrium, a constant torus), converges the torus there (``solve_torus``) and
continues it in ``speed`` (``continue_torus``) until the speed leaves the range or
``max_steps``. Every point is recorded at once in the run's job store
(:mod:`.points`), so a killed run loses only the point in progress; ``gfb run
--resume`` restarts each unfinished branch from its last record (the torus there
converged again from its stored coefficients). Only converged, finite points are
recorded.
"""
from __future__ import annotations


import numpy as np

from gfb_casadi.analysis import AnalysisFailed
from gfb_casadi.case.schema.quasi_periodic import check_unknowns
from gfb_casadi.continuation import continue_torus, solve_torus
from gfb_casadi.continuation.torus import Harmonics
from gfb_casadi.io.results import write_dataset
from gfb_casadi.io.store import analysis_jobs
from gfb_casadi.progress import LOGGER, Progress

from . import points
from .energy import energy_exchange
from .model import TorusModel, torus_data


def _stored(js, k) -> tuple[list, dict | None]:
    """(point records of branch k, contiguous from 0; its end record's attrs or None)."""
    have = set(js.finished())
    recs, j = [], 0
    while k * points.STRIDE + j in have and j < points.END:
        with js.open(k * points.STRIDE + j) as f:
            recs.append(points.load_point(f))
        j += 1
    end = None
    if k * points.STRIDE + points.END in have:
        with js.open(k * points.STRIDE + points.END) as f:
            end = dict(f.attrs)
    return recs, end


def _restart_guess(coefficients, harmonics) -> np.ndarray:
    """Real torus unknowns (n_real, n) from a full coefficient array (2h1+1, 2h2+1, n)."""
    b = Harmonics(harmonics)
    h1, h2 = b.h
    return b.real(coefficients[b.k[:, 0] + h1, b.k[:, 1] + h2])


class _Branch:
    """One branch's continuation, recording each point in the job store."""

    def __init__(self, ctx, spec, tm, problem, B, js, k, delta, progress):
        self.ctx, self.spec, self.tm, self.problem, self.B = ctx, spec, tm, problem, B
        self.js, self.k, self.delta, self.progress = js, k, float(delta), progress

    def record(self, torus) -> dict:
        energy = None
        if self.tm.kind == "linear":
            energy = energy_exchange(self.tm, torus, self.spec.modes)
        rec = points.point_record(torus, self.tm, self.B, self.spec.section_points, energy)
        if not points.finite(rec):
            raise AnalysisFailed(f"delta {self.delta:g}: a torus at "
                                 f"{rec['parameter']:.6g} rad/s has non-finite fields")
        return rec

    def save(self, j, rec):
        self.js.save(self.k * points.STRIDE + j,
                     lambda f: points.save_point(f, self.k, j, self.delta, rec))

    def start(self, recs):
        """The first torus: from the last stored point, or from the static state."""
        spec, tm = self.spec, self.tm
        if recs:
            last = recs[-1]
            speed = float(last["parameter"])
            guess = _restart_guess(last["coefficients"], spec.harmonics)
        else:
            speed = float(spec.speed_range[0])
            y0 = tm.static_state(speed)
            guess = lambda t1, t2: np.broadcast_to(y0, np.shape(t1) + y0.shape)  # noqa: E731
        torus = self.solve(speed, self.delta, guess)
        if not torus.success and not recs and self.delta > 0:
            torus = self.ramp(speed, guess)
        if not torus.success:
            raise AnalysisFailed(f"delta {self.delta:g}: no torus at {speed:.6g} rad/s: "
                                 f"{torus.message}")
        return torus

    def solve(self, speed, delta, guess, stability=True):
        p = self.tm.params(speed, self.spec.excitation_frequency, delta)
        return solve_torus(self.problem, p, self.tm.frequencies(), self.spec.harmonics,
                           guess=guess, stability=stability,
                           section_points=self.tm.section_points(self.spec.harmonics))

    def ramp(self, speed, guess, min_step=1e-3):
        """The torus at delta from the unexcited one (delta 0, a small perturbation of
        the static state), raising delta in steps halved on failure (a full Newton step
        from the static state overshoots the strongly excited film)."""
        tor = self.solve(speed, 0.0, guess, stability=False)
        d, step = 0.0, self.delta / 4
        while tor.success and d < self.delta and step >= min_step * self.delta:
            nxt = self.solve(speed, min(d + step, self.delta), tor, stability=False)
            if nxt.success:
                d, tor = min(d + step, self.delta), nxt
                step *= 1.5
            else:
                step /= 2
        self.ctx.log(f"{self.spec.name}: delta {self.delta:g}: the first torus by raising "
                     f"delta from 0 (reached {d:g})")
        if not tor.success or d < self.delta:
            return tor if not tor.success else self.solve(speed, self.delta, tor)
        return self.solve(speed, self.delta, tor)

    def run(self) -> list:
        """The branch's records (stored ones kept), continued to the end."""
        spec = self.spec
        recs, end = _stored(self.js, self.k)
        if end is not None and recs:
            return recs
        torus = self.start(recs)
        resumed = bool(recs)
        if not resumed:
            recs.append(self.record(torus))
            self.save(0, recs[0])
        offset = len(recs) - 1
        lo, hi = spec.speed_range

        def on_point(index, tor, pt):
            if index == 0:
                return                      # the start, recorded already
            rec = self.record(tor)
            recs.append(rec)
            self.save(offset + index, rec)
            if self.progress is not None:
                self.progress.update(self.k * (hi - lo) + min(rec["parameter"], hi) - lo,
                                     f"delta {self.delta:g}, {rec['parameter']:.6g} rad/s")

        steps = max(spec.max_steps - offset, 0)
        branch = continue_torus(self.problem, torus, "speed", ds=spec.ds, max_steps=steps,
                                bounds={"speed": (lo, hi)}, on_point=on_point,
                                section_points=self.tm.section_points(spec.harmonics),
                                progress=lambda m: LOGGER.debug("%s", m))
        special = [(s.kind, s.parameter) for s in branch.special_points]
        self.js.save(self.k * points.STRIDE + points.END,
                     lambda f: points.save_end(f, self.k, self.delta, branch.stop_reason,
                                               special))
        self.ctx.log(f"{spec.name}: delta {self.delta:g}: {len(recs)} points, "
                     f"{branch.stop_reason}")
        return recs


def run_quasi_periodic(ctx, spec, group) -> bool:
    """Torus branches in rotor speed, one per delta, with stability and energy exchange."""
    data = torus_data(ctx, spec, ctx.log)
    tm = TorusModel(data)
    check_unknowns(spec.name, tm.n_state, spec.harmonics)
    problem = tm.problem("qp_" + "".join(ch if ch.isalnum() else "_"
                                         for ch in ctx.case.name)[:30],
                         max_speed=spec.speed_range[1])
    B = tm.output_matrix(spec.outputs)
    deltas = spec.delta_values
    lo, hi = spec.speed_range
    progress = None
    if ctx.shows_progress:
        progress = Progress(f"[{ctx.case.name}] {spec.name}", len(deltas) * (hi - lo),
                            "rad/s", emit=lambda line: LOGGER.info("%s", line))
    branches = []
    with analysis_jobs(ctx, spec.name) as js:
        if not getattr(ctx, "resume", False):
            js.clear()
        for k, d in enumerate(deltas):
            recs = _Branch(ctx, spec, tm, problem, B, js, k, d, progress).run()
            _, end = _stored(js, k)
            branches.append((recs, end))
    if progress is not None:
        progress.close()
    _write(group, spec, tm, branches, deltas)
    short = [f"delta {d:g} ({(end or {}).get('stop_reason', '')})"
             for d, (recs, end) in zip(deltas, branches)
             if recs[-1]["parameter"] < hi and len(recs) < spec.max_steps + 1]
    if short:
        raise AnalysisFailed(f"branches stopped short of the speed range: {', '.join(short)}")
    return True


def _write(group, spec, tm, branches, deltas):
    th, kinds = [], []
    for k, (recs, end) in enumerate(branches):
        s, kind = points.threshold(recs)
        th.append(s)
        kinds.append(kind)
        attrs = {"delta": float(deltas[k]), "excitation_frequency": spec.excitation_frequency,
                 "harmonics": list(spec.harmonics), "model": spec.model,
                 "threshold_speed": s, "threshold_kind": kind,
                 "time_scale": tm.time_scale,
                 "stop_reason": str(end.get("stop_reason", "")) if end else ""}
        points.write_branch(group.require_group("branches").create_group(str(k)), recs,
                            list(spec.outputs), attrs)
    dims = ["branch"]
    write_dataset(group, "delta", deltas, "1", "amplitude ratio of each branch", dims)
    write_dataset(group, "branch_index", np.arange(len(deltas)), "1", "branches/<k>", dims)
    write_dataset(group, "threshold_speed", th, "rad/s", "first change of the torus's "
                  "stability along the branch (nan: none over speed_range)", dims)
    write_dataset(group, "threshold_kind", kinds, "1", "stability-loss, stability-gain or "
                  "none", dims)
    peak = [float(np.max(np.max(np.array([r["output_max"] - r["output_mean"]
                                          for r in recs]), axis=1)))
            for recs, _ in branches]
    write_dataset(group, "peak_amplitude", peak, "m", "largest (max - mean) of the "
                  "outputs over the branch", dims)
    group.attrs.update({"model": spec.model, "excitation_frequency":
                        spec.excitation_frequency, "outputs": list(spec.outputs),
                        "harmonics": list(spec.harmonics),
                        "energy_exchange": tm.kind == "linear"})


run_quasi_periodic.supports_resume = True

"""The settings of a pseudo-arclength continuation of periodic orbits, in one frozen,
documented dataclass (what ``continue_periodic`` takes as keyword arguments)."""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields

import numpy as np

LINEAR_SOLVERS = ("auto", "condensed", "partitioned", "splu")
# the step grows by 1.5 after at most this many corrector iterations: chord (Anderson-
# accelerated, contracting ~10x per iteration on a stiff gas-film model, which then needs
# 7-9 for a step of 100 rad/s; with 5 its step never grew) or Newton
CHORD_FAST, NEWTON_FAST = 8, 3


@dataclass(frozen=True)
class ContinuationSettings:
    """free: name of the continuation parameter.
    ds_min: the branch stops when a failed step is halved below this (units of the
        free parameter, like every step);
    ds_max: largest step (None: 10 times the first step);
    tol: Newton tolerance on the relative step of the unknowns;
    max_iter: Newton iterations of the corrector (chord iterations get three times as
        many);
    adapt_every: redistribute the collocation mesh every so many points (0: never);
    max_period: stop when the orbit's period exceeds it (s; 0: never);
    locate: locate special points (folds, period doublings, Neimark-Sacker and branch
        points) by secant in arclength;
    locate_tol: their precision, relative: the location stops when the zero of the
        test function is estimated within ``locate_tol max(|p|, 1)`` in arclength (the
        free parameter's units) of the best corrected point, or at |phi| <= 1e-11
        (``bifurcation.interpolating_locate``); 1e-6 is 3e-3 rad/s at 3000 rad/s, where
        a threshold speed is refined to 1e-5 of the speed range's start when it is not
        located (``analysis/periodic/branch.py``);
    linear_solver: "auto", "condensed", "partitioned" or "splu" (see
        ``bvp.PeriodicBVP.factor``);
    stop_on_loss: end the branch at its first unstable point after a stable one (once
        the loss is located);
    chord: correct with chord iterations on the previous point's factorisation first
        (the step grows after at most ``CHORD_FAST`` corrector iterations, else
        ``NEWTON_FAST``)."""
    free: str
    ds_min: float = 1e-6
    ds_max: float | None = None
    tol: float = 1e-9
    max_iter: int = 8
    adapt_every: int = 0
    max_period: float = 0.0
    locate: bool = True
    locate_tol: float = 1e-6
    linear_solver: str = "auto"
    stop_on_loss: bool = False
    chord: bool = True

    def __post_init__(self):
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(f"linear_solver must be one of {LINEAR_SOLVERS}, "
                             f"got {self.linear_solver!r}")
        if not (self.tol > 0 and self.ds_min > 0 and self.max_iter >= 1):
            raise ValueError("tol and ds_min must be > 0, max_iter >= 1")
        if not 0 <= self.locate_tol < 1:
            raise ValueError(f"locate_tol must be in [0, 1), got {self.locate_tol!r}")

    @property
    def fast_iterations(self) -> int:
        """The step grows by 1.5 after at most this many corrector iterations."""
        return CHORD_FAST if self.chord else NEWTON_FAST

    def next_step(self, ds: float, iterations: int, failures: int) -> float:
        """The step after a point reached with step ``ds`` in ``iterations`` corrector
        iterations after ``failures`` failed (halved) attempts: unchanged right after a
        failure (growing again at once failed again on the way into sharp folds, each
        failure a wasted corrector); else 2x after at most half the fast-iteration
        count (the iteration count grows only with the log of the predictor error, and
        after each of the 12 sharp folds of the thesis rotor's 175 rad/s branch the
        step regrew from 1e-4 in some 20 steps of 1.5x at 4-5 chord iterations each),
        1.5x after at most ``fast_iterations``; at most ``ds_max``."""
        fast = self.fast_iterations
        grow = 1.0 if failures else 2.0 if iterations <= fast // 2 else \
            1.5 if iterations <= fast else 1.0
        return float(np.sign(ds) * min(abs(ds) * grow, self.ds_max))

    def attributes(self, orbit, problem, bounds: dict) -> dict:
        """The HDF5 attributes of a branch: these settings (``ds_max`` resolved) plus the
        orbit's mesh (ntst, ncol, scheme), the problem's name, form, period multiple and
        Floquet floor, the fast-iteration count and the bounds (JSON)."""
        out = {k: v for k, v in asdict(self).items() if k != "chord"}
        out.update(ntst=orbit.ntst, ncol=orbit.ncol, scheme=orbit.scheme,
                   autonomous=not problem.forced, problem=problem.name,
                   fast_iterations=self.fast_iterations,
                   period_multiple=getattr(problem, "period_multiple", 1),
                   floquet_floor=getattr(problem, "floquet_floor", 0.0),
                   bounds=json.dumps({k: [float(v[0]), float(v[1])]
                                      for k, v in bounds.items()}))
        return out

    @classmethod
    def from_attributes(cls, attrs) -> "ContinuationSettings":
        """The settings stored by :meth:`attributes` (a resumed branch)."""
        names = {f.name for f in fields(cls)}
        kw = {k: (v.item() if hasattr(v, "item") else v) for k, v in attrs.items()
              if k in names}
        kw = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in kw.items()}
        kw["chord"] = int(attrs.get("fast_iterations", CHORD_FAST)) != NEWTON_FAST
        kw["stop_on_loss"] = bool(kw.get("stop_on_loss", False))
        kw["locate"] = bool(kw.get("locate", True))
        return cls(**kw)

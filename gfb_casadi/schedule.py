"""The analyses of one run side by side on one shared executor (``gfb run --jobs N``).

A sweep-based analysis (a stability map, a continuation) spends most of its time waiting
for its branch jobs; while its last long branch runs, the other workers would idle,
although the later analyses' jobs do not depend on it. So with ``--jobs N > 1`` (or a
Dask ``--scheduler``) :class:`Schedule` runs each analysis in a thread of its own and
all their sweeps on ONE executor, opened on first use and closed when the run ends.

The threads cooperate: one run lock is held by an analysis's thread whenever it runs,
and released ONLY while it waits, for the next job of its sweep to end
(:meth:`Schedule.released`, taken by ``sweep.run_sweep``) or for an earlier analysis
whose results it reads (:meth:`Schedule.await_finished`, from ``RunContext.results``).
So main-process code (CasADi model building, which is not thread-safe, h5py, the
RunStore and the context's caches) never runs in two threads at once, and the threads
add no locking anywhere else.

Start order: the threads start in case order, and analysis k+1 takes the lock only once
analysis k has finished or released it for the first time (after it has submitted its
jobs), so the jobs reach the executor's FIFO queue in case order: the first analyses'
long branches start first, the later analyses' jobs fill the idle workers.

With ``--jobs 1`` and no scheduler nothing of this happens: the analyses run one after
another in the calling thread, exactly as before (simplest to debug and profile).

A stop (KeyboardInterrupt in the main thread, or any exception leaving the run) sets
:attr:`Schedule.stopped`, takes the run lock (waiting at most ``STOP_WAIT`` s for the
analysis holding it) and keeps it, cancels the queued jobs and ends the pool's workers:
no analysis writes anything after it (a thread that gets the lock back raises
:class:`RunStopped`), so the records left are those of a killed sequential run: every
job and analysis that finished, nothing of those in progress (``--resume`` reruns
them).
"""
from __future__ import annotations

import contextlib
import os
import threading
from typing import Callable, Sequence

from gfb_casadi.analysis.sweep import make_executor

STOP_WAIT = 5.0          # s a stop waits for the analysis holding the run lock


class RunStopped(BaseException):
    """Raised in an analysis's thread that gets the run lock back after a stop; a
    BaseException, so that no runner's ``except Exception`` records it as a failure."""


class Schedule:
    """How the analyses ``names`` (in case order) of one run are run.

    concurrent: jobs > 1 or a scheduler (each analysis in its own thread, one shared
    executor); else sequential in the calling thread, no shared executor.
    """

    def __init__(self, names: Sequence[str], jobs: int = 1, scheduler: str | None = None,
                 pool: bool = True):
        self.names = list(names)
        self.pool = pool               # some analysis sweeps: open the executor at start
        self.jobs, self.scheduler = jobs, scheduler
        self.concurrent = jobs > 1 or bool(scheduler)
        self.stopped = False
        self._order = {name: k for k, name in enumerate(self.names)}
        self._cond = threading.Condition(threading.Lock())   # the run lock
        self._gate = 0                 # analyses 0 .. _gate-1 may hold the lock
        self._finished: set[str] = set()
        self._local = threading.local()   # .k: the position of this thread's analysis
        self._stack = contextlib.ExitStack()
        self._executor = None

    # ------------------------------------------------------------------ executor
    def executor(self):
        """The run's shared executor (``sweep.make_executor``), opened by ``run`` in the
        main thread when some analysis sweeps (``pool``; its workers must not be started
        by an analysis thread: ``sweep.start_workers``), else on first use; None when the
        run is sequential (each sweep then opens its own, as always)."""
        if not self.concurrent:
            return None
        if self._executor is None:
            self._executor = self._stack.enter_context(
                make_executor(jobs=self.jobs, scheduler=self.scheduler))
        return self._executor

    def __enter__(self):
        """Concurrent: the main process's factorisations on one thread for the run
        (``GFB_CASADI_THREADS``, unless set: the workers have the cores)."""
        self._threads_env = os.environ.get("GFB_CASADI_THREADS")
        if self.concurrent and self._threads_env is None:
            os.environ["GFB_CASADI_THREADS"] = "1"
        return self

    def __exit__(self, *exc):
        """Close the executor; after an exception (an interrupt) stop first, so that the
        pool is shut down at once (queued jobs cancelled, workers ended)."""
        if self.concurrent and self._threads_env is None:
            os.environ.pop("GFB_CASADI_THREADS", None)
        if exc[0] is not None:
            self.stop()
        return self._stack.__exit__(*exc)

    # ------------------------------------------------------------------ the run lock
    def _open_gate(self) -> None:
        """This thread's analysis has released the lock once (or finished): the next
        analysis may start. Called with the lock held."""
        k = getattr(self._local, "k", None)
        if k is not None and self._gate <= k:
            self._gate = k + 1
        self._cond.notify_all()

    def _check(self) -> None:
        if self.stopped:
            raise RunStopped

    @contextlib.contextmanager
    def released(self):
        """Release the run lock while the block waits (for jobs in the workers), take it
        back afterwards; nothing in a sequential run or outside an analysis thread."""
        if not self.concurrent or getattr(self._local, "k", None) is None:
            yield
            return
        self._open_gate()
        self._cond.release()
        try:
            yield
        finally:
            self._cond.acquire()
            self._check()

    def await_finished(self, name: str) -> None:
        """Wait (the lock released) until analysis ``name`` of this run has committed its
        record, when it runs before the calling analysis and has not yet; at once for
        any other name (a later or unselected one: the cases refer to earlier analyses
        only, and waiting for a later one would deadlock)."""
        k = getattr(self._local, "k", None)
        j = self._order.get(name)
        if not self.concurrent or k is None or j is None or j >= k:
            return
        if name not in self._finished:
            self._open_gate()
            self._cond.wait_for(lambda: name in self._finished or self.stopped)
            self._check()

    def stop(self) -> None:
        """Stop the run (module docstring): no analysis runs main-process code after.
        Called in the main thread, which never holds the run lock."""
        was, self.stopped = self.stopped, True
        if self.concurrent and not was:
            self._cond.acquire(timeout=STOP_WAIT)   # kept: the run is over

    # ------------------------------------------------------------------ running
    def run(self, work: Callable[[str], object]) -> list:
        """``work(name)`` for every analysis, their results in case order.

        Sequential: one after another in this thread. Concurrent: one daemon thread per
        analysis, started in case order and joined here (a KeyboardInterrupt reaches
        this thread and leaves the run through ``__exit__``); an exception raised by
        ``work`` (not a failed analysis, which ``work`` reports) is re-raised here once
        all the analyses ended, the first in case order.
        """
        if not self.concurrent:
            return [work(name) for name in self.names]
        if self.pool:       # opened, and its workers started, by this (main) thread
            self.executor()
        results: list = [None] * len(self.names)
        errors: list = [None] * len(self.names)

        def body(k):
            self._local.k = k
            with self._cond:
                try:
                    self._cond.wait_for(lambda: self._gate >= k or self.stopped)
                    self._check()
                    results[k] = work(self.names[k])
                except RunStopped:
                    return
                except BaseException as err:  # noqa: BLE001 - handed to the main thread
                    errors[k] = err
                finally:
                    self._finished.add(self.names[k])
                    self._open_gate()

        threads = [threading.Thread(target=body, args=(k,), daemon=True,
                                    name=f"gfb analysis {name}")
                   for k, name in enumerate(self.names)]
        for t in threads:
            t.start()
        for t in threads:
            while t.is_alive():       # in steps, to see a Ctrl-C whatever thread got it
                t.join(0.1)
        for err in errors:
            if err is not None:
                raise err
        return results

"""Parameter sweeps: independent jobs mapped over a ``concurrent.futures`` executor.

A stability map is many independent branches (one per excitation frequency, say).
:func:`run_sweep` maps a picklable job function over a list of job arguments on

- the calling process (``jobs=1``, no pool: simplest to debug and profile),
- a local process pool (``jobs=N``), or
- a Dask distributed cluster (``scheduler="tcp://host:8786"``), through
  ``distributed.Client.get_executor()``; Dask is an optional extra (``[distributed]``).

The same code runs on a laptop and a cluster. A job that raises is reported as a failed
:class:`JobOutcome` (with its traceback) and the other jobs are kept. Results come back in
the order of the job list whatever the completion order; only the caller writes files.
A job may start from another's outcome (``after``, ``chain``: a continuation from the
solution of a neighbouring job); it is submitted once that job has ended, so its
argument, and what it computes, do not depend on the executor or the timing.

This module imports nothing heavy at import time, so that worker processes can set
``OPENBLAS_NUM_THREADS=1`` and ``OMP_WAIT_POLICY=passive`` before numpy is loaded
(on a shared 2-core machine their defaults were 25-150x slower, docs/numerics.md).
"""
from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import traceback
from dataclasses import dataclass
from typing import Any, Callable, ContextManager, Iterator, Sequence

from gfb_casadi.progress import Progress

# GFB_CASADI_THREADS: the workers share the cores already, so each factors the
# collocation intervals on one thread (continuation.pool.threads)
WORKER_ENV = {"GFB_CASADI_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
              "MKL_NUM_THREADS": "1", "OMP_WAIT_POLICY": "passive"}


@dataclass(frozen=True)
class JobOutcome:
    """What one job gave back.

    index: position of the job in the list given to :func:`run_sweep`.
    label: the job's label (for progress lines and reports).
    success: False when the job raised.
    value: the job function's return value (None on failure).
    error: one-line error message ("" on success); traceback: the full traceback text.
    """
    index: int
    label: str
    success: bool
    value: Any = None
    error: str = ""
    traceback: str = ""


def _die_with_parent() -> None:
    """Linux: the kernel kills this process when its parent dies (PR_SET_PDEATHSIG), so
    that a killed run leaves no workers behind; elsewhere nothing."""
    try:
        import ctypes
        import signal
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() == 1:              # the parent died before the call
            os._exit(1)
    except (OSError, AttributeError):
        pass


def _set_worker_env() -> None:
    """Process-pool initializer: single-threaded BLAS, passive OpenMP waits, and death
    with the parent."""
    os.environ.update(WORKER_ENV)
    _die_with_parent()


def _call_job(func: Callable, index: int, label: str, args: Any) -> JobOutcome:
    """Run one job and wrap its result or its exception (runs in the worker)."""
    try:
        return JobOutcome(index, label, True, value=func(args))
    except Exception as exc:  # a failed branch must not take the sweep down
        return JobOutcome(index, label, False, error=f"{type(exc).__name__}: {exc}",
                          traceback=traceback.format_exc())


class _SerialExecutor(cf.Executor):
    """Runs each submitted call at once in the calling process (``jobs=1``);
    ``run_sweep`` calls it job by job, so each outcome is handed on as it ends."""

    def submit(self, fn, /, *args, **kwargs):
        future: cf.Future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - handed to the future
            future.set_exception(exc)
        return future


@contextlib.contextmanager
def make_executor(jobs: int = 1, scheduler: str | None = None) -> Iterator[cf.Executor]:
    """Open the executor for a sweep and close it afterwards.

    jobs: number of local worker processes (1: run in this process). Ignored with
        ``scheduler``.
    scheduler: address of a Dask distributed scheduler (``tcp://host:8786``); needs the
        ``[distributed]`` extra.
    """
    if scheduler:
        try:
            from distributed import Client
        except ImportError as exc:
            raise RuntimeError("--scheduler needs Dask: pip install 'gfb_casadi[distributed]'") from exc
        client = Client(scheduler)
        try:
            client.run(_set_worker_env)
            yield client.get_executor()
        finally:
            client.close()
        return
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    if jobs == 1:
        yield _SerialExecutor()
        return
    context = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=context,
                                initializer=_set_worker_env) as pool:
        start_workers(pool, jobs)
        try:
            yield pool
        except BaseException:           # an interrupt: do not wait for the running jobs
            _abandon(pool)
            raise


def _worker_pid() -> int:
    return os.getpid()


def start_workers(executor: cf.Executor, jobs: int) -> None:
    """Start the ``jobs`` worker processes of a local pool now, from the calling thread
    (a pool spawns them lazily, in the thread that submits; ``make_executor`` calls
    this). A worker dies with the thread that started it (PR_SET_PDEATHSIG follows the
    parent *thread*), so a pool shared by the analysis threads of a run must have its
    workers started by the thread that opens it, the main one: workers started by the
    first analysis's thread were killed when that analysis ended, and every job still
    queued was lost. Submitted together, the no-op jobs find no idle worker and each
    starts one."""
    if isinstance(executor, cf.ProcessPoolExecutor):
        for f in [executor.submit(_worker_pid) for _ in range(jobs)]:
            f.result()


def _abandon(pool: cf.ProcessPoolExecutor) -> None:
    """Cancel the pool's queued jobs and end its workers, so that the pool's shutdown
    returns at once instead of waiting for the jobs in progress (their futures fail)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # shutdown drops it
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()


def run_sweep(func: Callable[[Any], Any], job_args: Sequence[Any],
              labels: Sequence[str] | None = None, executor: cf.Executor | None = None,
              progress=None,
              on_done: Callable[[JobOutcome], None] | None = None,
              verdict: Callable[[Any], str | None] | None = None,
              wait: Callable[[], ContextManager] | None = None,
              after: Sequence[int | None] | None = None,
              chain: Callable[[Any, JobOutcome], Any] | None = None) -> list[JobOutcome]:
    """Map ``func`` over ``job_args`` on ``executor`` and gather the outcomes.

    func: a picklable (module-level) function of one argument.
    job_args: one argument per job.
    labels: one short label per job (default ``job 0``, ``job 1``, ...).
    executor: from :func:`make_executor` (default: serial, in this process).
    progress: after each job ends, a :class:`gfb_casadi.progress.Progress` over the
    jobs is updated, or a callable(str) called with one line (``sweep: 3/10 <label>
    done; 12 s elapsed, about 28 s left``).
    on_done: called in this process with each JobOutcome as it ends, in completion
    order (for example to write it to a file at once, so an interrupted sweep keeps it).
    verdict: value -> None for a job that did its work, or why not (a job that returned
    normally with a result saying it failed is reported FAILED too).
    wait: a context manager factory entered around each wait for the next job to end
    (``RunContext.released``: the run lock is released there, so that the other
    analyses of a run proceed meanwhile; ``on_done`` and the progress run outside it).
    after: per job, the index of the job it starts from, or None (no cycles); such a
    job is submitted only when that one has ended, with the argument
    ``chain(job_args[k], outcome)`` (called in this process, also when that job
    failed), so that it computes the same on every executor.

    Returns the outcomes in the order of ``job_args``.
    """
    labels = list(labels) if labels is not None else [f"job {k}" for k in range(len(job_args))]
    if len(labels) != len(job_args):
        raise ValueError(f"{len(labels)} labels for {len(job_args)} jobs")
    after = _check_after(after, len(job_args), chain)
    executor = executor if executor is not None else _SerialExecutor()
    outcomes: list[JobOutcome | None] = [None] * len(job_args)
    n_failed = 0
    if progress is not None and not hasattr(progress, "update"):
        progress = Progress("sweep", len(job_args), "job", emit=progress, bar=False,
                            every=0.0)
    ended = _completed(executor, func, list(job_args), labels, wait, after, chain)
    for done, (k, outcome) in enumerate(ended, 1):
        outcomes[k] = outcome
        why = outcome.error if not outcome.success else (
            verdict(outcome.value) if verdict is not None else None)
        n_failed += why is not None
        if on_done is not None:
            on_done(outcome)
        if progress is not None:
            state = "done" if why is None else f"FAILED ({why})"
            tail = f", {n_failed} failed so far" if n_failed else ""
            progress.update(done, f"{done}/{len(job_args)} {outcome.label} {state}{tail}",
                            line=why is not None)
    return outcomes  # type: ignore[return-value]


def _check_after(after, n: int, chain) -> list:
    """``after`` as a list of n parents (None: a job that starts at once), each another
    job's index; ValueError for a bad index, a cycle, or dependencies without ``chain``."""
    if after is None:
        return [None] * n
    after = [None if a is None else int(a) for a in after]
    if len(after) != n:
        raise ValueError(f"after has {len(after)} entries for {n} jobs")
    if any(a is not None for a in after) and chain is None:
        raise ValueError("after needs chain (the argument of a job from its parent's outcome)")
    for k, a in enumerate(after):
        if a is not None and not (0 <= a < n and a != k):
            raise ValueError(f"after[{k}] = {a} is not another job's index")
    for k in range(n):
        seen, a = {k}, after[k]
        while a is not None:
            if a in seen:
                raise ValueError(f"after has a cycle through job {k}")
            seen.add(a)
            a = after[a]
    return after


def _completed(executor, func, job_args, labels, wait=None, after=None,
               chain=None) -> Iterator[tuple[int, JobOutcome]]:
    """(job index, outcome) as each job ends: one at a time in this process for the
    serial executor (a job after the one it starts from: by index among those ready),
    else in completion order (jobs ending together: in job order). Every job whose
    parent (``after``) is None is submitted before the first wait, each other one as
    soon as its parent has ended; each wait inside ``wait()``."""
    n = len(job_args)
    after = after if after is not None else [None] * n
    children = {k: [] for k in range(n)}
    for c, a in enumerate(after):
        if a is not None:
            children[a].append(c)

    def args_of(k, outcomes):
        return job_args[k] if after[k] is None else chain(job_args[k], outcomes[after[k]])

    outcomes = {}
    if isinstance(executor, _SerialExecutor):
        ready = [k for k in range(n) if after[k] is None]
        while ready:
            k = ready.pop(0)
            outcomes[k] = _call_job(func, k, labels[k], args_of(k, outcomes))
            yield k, outcomes[k]
            ready = sorted(ready + children[k])
        return
    wait = wait if wait is not None else contextlib.nullcontext
    futures, pending = {}, set()

    def submit(k):
        future = executor.submit(_call_job, func, k, labels[k], args_of(k, outcomes))
        futures[future] = k
        pending.add(future)

    for k in range(n):
        if after[k] is None:
            submit(k)
    while pending:
        with wait():
            done, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
        for future in sorted(done, key=futures.get):
            k = futures[future]
            try:
                outcomes[k] = future.result()
            except Exception as exc:  # the worker died (e.g. killed, out of memory)
                outcomes[k] = JobOutcome(k, labels[k], False, error=f"worker lost: {exc}")
            for c in children[k]:
                submit(c)
            yield k, outcomes[k]

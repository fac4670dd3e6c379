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
              wait: Callable[[], ContextManager] | None = None) -> list[JobOutcome]:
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

    Returns the outcomes in the order of ``job_args``.
    """
    labels = list(labels) if labels is not None else [f"job {k}" for k in range(len(job_args))]
    if len(labels) != len(job_args):
        raise ValueError(f"{len(labels)} labels for {len(job_args)} jobs")
    executor = executor if executor is not None else _SerialExecutor()
    outcomes: list[JobOutcome | None] = [None] * len(job_args)
    n_failed = 0
    if progress is not None and not hasattr(progress, "update"):
        progress = Progress("sweep", len(job_args), "job", emit=progress, bar=False,
                            every=0.0)
    ended = _completed(executor, func, job_args, labels, wait)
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


def _completed(executor, func, job_args, labels,
               wait=None) -> Iterator[tuple[int, JobOutcome]]:
    """(job index, outcome) as each job ends: one at a time in this process for the
    serial executor, else in completion order (jobs ending together: in job order).
    All jobs are submitted before the first wait, each wait inside ``wait()``."""
    if isinstance(executor, _SerialExecutor):
        for k, a in enumerate(job_args):
            yield k, _call_job(func, k, labels[k], a)
        return
    wait = wait if wait is not None else contextlib.nullcontext
    futures = {executor.submit(_call_job, func, k, labels[k], a): k
               for k, a in enumerate(job_args)}
    pending = set(futures)
    while pending:
        with wait():
            done, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
        for future in sorted(done, key=futures.get):
            k = futures[future]
            try:
                yield k, future.result()
            except Exception as exc:  # the worker died (e.g. killed, out of memory)
                yield k, JobOutcome(k, labels[k], False, error=f"worker lost: {exc}")

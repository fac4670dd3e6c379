"""Messages and progress of long runs.

The library logs to the ``gfb_casadi`` logger: progress lines at INFO, problems at
WARNING. :func:`configure` (called by the ``gfb`` command; call it from Python to see
the lines) sends them to stderr, one line each, and turns Python warnings into one-line
log messages too (numpy's floating-point RuntimeWarnings at DEBUG); ``quiet`` keeps only
warnings and errors.

:class:`Progress` follows one long task, ``done`` of ``total`` units (analysis points,
sweep jobs, rad/s of a branch's speed range), and estimates the time left from the rate
so far, ``elapsed * (total - done) / done``. On a terminal it draws a tqdm bar; otherwise
(a log file, a batch job, a worker process) it writes a line at the first update, then
at most every ``every`` seconds, and at the end.
"""
from __future__ import annotations

import logging
import multiprocessing
import sys
import time
import warnings
from typing import Callable

LOGGER = logging.getLogger("gfb_casadi")


def duration(seconds: float) -> str:
    """'0.4 s', '35 s', '2 min 05 s', '1 h 02 min'."""
    s = max(0.0, float(seconds))
    if s < 10:
        return f"{s:.1f} s"
    if s < 60:
        return f"{s:.0f} s"
    if s < 3600:
        return f"{int(s // 60)} min {int(s % 60):02d} s"
    return f"{int(s // 3600)} h {int(s % 3600 // 60):02d} min"


def time_left(elapsed: float, done: float, total: float) -> float | None:
    """Estimated seconds left at the rate so far (None before any progress)."""
    if done <= 0 or total <= 0:
        return None
    return max(0.0, elapsed * (total - done) / done)


class _Stderr(logging.Handler):
    """One line per record on the current ``sys.stderr`` (looked up at each record, so
    a redirected stderr is followed), written around any tqdm bar on the terminal."""

    def emit(self, record):
        try:
            msg = self.format(record)
            stream = sys.stderr
            if _bars_active():
                from tqdm import tqdm
                tqdm.write(msg, file=stream)
            else:
                stream.write(msg + "\n")
                stream.flush()
        except Exception:                 # a logging handler must never raise
            self.handleError(record)


def _bars_active() -> bool:
    tqdm = sys.modules.get("tqdm")
    return tqdm is not None and bool(getattr(tqdm.tqdm, "_instances", None))


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    """A Python warning as one log line. Floating-point RuntimeWarnings (overflow,
    invalid value in numpy) go to DEBUG: the analyses check their results and report
    a non-finite one as a failure naming the quantity."""
    level = logging.DEBUG if issubclass(category, RuntimeWarning) else logging.WARNING
    LOGGER.log(level, "warning: %s", " ".join(str(message).split()))


def configure(quiet: bool = False) -> None:
    """Send the library's messages to stderr (INFO and up; WARNING and up when
    ``quiet``), Python warnings as one-line messages. Idempotent."""
    for h in list(LOGGER.handlers):
        if isinstance(h, _Stderr):
            LOGGER.removeHandler(h)
    handler = _Stderr()
    handler.setFormatter(logging.Formatter("%(message)s"))
    LOGGER.addHandler(handler)
    LOGGER.setLevel(logging.WARNING if quiet else logging.INFO)
    LOGGER.propagate = False
    warnings.showwarning = _one_line_warning


def shown() -> bool:
    """True when progress lines would be shown (the ``gfb_casadi`` logger passes INFO)."""
    return LOGGER.isEnabledFor(logging.INFO)


def in_worker() -> bool:
    """True in a sweep's worker process (a child of the run's process)."""
    return multiprocessing.parent_process() is not None


def stderr_lines(prefix: str) -> Callable[[str], None]:
    """An emit function for a worker process (where the run's logging is not set up):
    ``prefix msg`` straight to stderr."""
    def emit(msg: str) -> None:
        print(f"{prefix}{msg}", file=sys.stderr, flush=True)
    return emit


class Progress:
    """done of total units of one task, with the elapsed time and the time left.

    label: what is running ("campbell", "sweep", "branch delta 0.2, Omega_ex 450 rad/s");
    total: the units of the whole task (> 0); unit: their name in the bar ("point",
    "job", "rad/s"); emit: callable(str) for the lines (default: INFO on the
    ``gfb_casadi`` logger); bar: draw a tqdm bar (default: stderr is a terminal, this
    is not a worker process and the logger shows INFO); every: seconds between lines;
    clock: seconds, monotonic (for tests).
    """

    def __init__(self, label: str, total: float, unit: str = "", emit=None, bar=None,
                 every: float = 10.0, clock: Callable[[], float] = time.monotonic):
        self.label, self.total, self.unit = label, float(total), unit
        self.emit = emit if emit is not None else LOGGER.info
        self.every, self.clock = float(every), clock
        self.start = clock()
        self.last_line = None
        self.done = 0.0
        self.finished = False
        if bar is None:
            bar = (sys.stderr.isatty() and not in_worker()
                   and LOGGER.isEnabledFor(logging.INFO))
        self._bar = None
        if bar:
            from tqdm import tqdm
            self._bar = tqdm(total=self.total, desc=label, unit=unit or "it",
                             file=sys.stderr, leave=False, dynamic_ncols=True,
                             bar_format="{desc}: {percentage:3.0f}%|{bar}| "
                                        "[{elapsed}<{remaining}]{postfix}")

    def line(self, detail: str = "") -> str:
        """'label: detail; 12 s elapsed, about 40 s left' at the current state."""
        elapsed = self.clock() - self.start
        left = time_left(elapsed, self.done, self.total)
        if self.done >= self.total:
            timing = f"done in {duration(elapsed)}"
        elif left is None:
            timing = f"{duration(elapsed)} elapsed"
        else:
            timing = f"{duration(elapsed)} elapsed, about {duration(left)} left"
        return f"{self.label}: {detail}; {timing}" if detail else f"{self.label}: {timing}"

    def update(self, done: float, detail: str = "", line: bool = False) -> None:
        """Progress is now ``done`` units (absolute, clipped to [0, total]); ``line``:
        write this one as a line also under a bar (a failed job)."""
        self.done = min(max(float(done), 0.0), self.total)
        now = self.clock()
        if self._bar is not None:
            self._bar.n = self.done
            self._bar.set_postfix_str(detail, refresh=False)
            self._bar.refresh()
            if line and self.done < self.total:
                self.emit(self.line(detail))
            if self.done < self.total:
                return
            self.close()                  # and the final line below, kept in the log
        if self.finished:                 # a branch may step past the end of its range
            return
        self.finished = self.done >= self.total
        due = self.last_line is None or now - self.last_line >= self.every
        if due or self.finished or line:
            self.last_line = now
            self.emit(self.line(detail))

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

"""The threads a factorisation may use: the collocation intervals, and the Floquet
multipliers beside the cyclic elimination (``background``).

LAPACK and numpy's BLAS release the GIL, so two threads use two cores. Where processes
already share the cores (the sweep workers), ``GFB_CASADI_THREADS=1`` makes every call
here run in the calling thread, in the same order.
"""

from __future__ import annotations

import concurrent.futures as cf
import os

_POOL = {}


def threads() -> int:
    """Threads for the intervals of a factorisation: ``GFB_CASADI_THREADS`` if set, else
    up to 2 of the machine's cores (LAPACK releases the GIL: 1.6x on 2 cores for the
    interval blocks). Set it to 1 where processes already share the cores (the sweep
    workers do)."""
    value = os.environ.get("GFB_CASADI_THREADS", "")
    if value.strip().isdigit() and int(value) >= 1:
        return int(value)
    return max(1, min(2, os.cpu_count() or 1))


def _pool(k: int) -> cf.ThreadPoolExecutor:
    if k not in _POOL:
        _POOL[k] = cf.ThreadPoolExecutor(max_workers=k, thread_name_prefix="gfb-lu")
    return _POOL[k]


def map_intervals(func, N) -> None:
    """func(i) for i = 0..N-1, on ``threads()`` threads (a pool kept for the process);
    each call writes only its interval's slots, so the result does not depend on the
    order in which the threads run. Exceptions are raised here."""
    k = min(threads(), N)
    if k <= 1:
        for i in range(N):
            func(i)
        return
    for f in [_pool(k).submit(func, i) for i in range(N)]:
        f.result()


class _Done:
    """The result (or exception) of a call made at once, with a future's ``result()``."""

    def __init__(self, func, args, kwargs):
        self._value, self._exc = None, None
        try:
            self._value = func(*args, **kwargs)
        except Exception as exc:            # re-raised by result(), as a future does
            self._exc = exc

    def result(self):
        if self._exc is not None:
            raise self._exc
        return self._value


def background(func, *args, **kwargs):
    """func(*args, **kwargs) on a pool thread while the caller goes on (with
    ``threads()`` >= 2), else at once; returns an object whose ``result()`` gives the
    value or raises the call's exception. func must only read data that the caller does
    not change."""
    if threads() <= 1:
        return _Done(func, args, kwargs)
    return _pool(threads()).submit(func, *args, **kwargs)

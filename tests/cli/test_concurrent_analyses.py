"""``gfb run --jobs N``: the analyses of a run share one executor and run side by side
(``gfb_casadi.schedule``). The file is the sequential run's; the jobs reach the shared
executor in case order and those of a later analysis start before an earlier one's
last job ends; ``ctx.results`` of an earlier analysis still running waits for its
record; an analysis that raises (or an interrupt) leaves the others' work as a
sequential run would."""
import _thread
import concurrent.futures as cf
import contextlib
import threading
import time
from types import SimpleNamespace

import h5py
import numpy as np
import pytest

from gfb_casadi import run as run_module, schedule
from gfb_casadi.case import parse_case
from gfb_casadi.io.results import write_dataset
from gfb_casadi.run import run_case

from test_kill import CASE as KILL_CASE, same_results

# the rotor on two linear bearings of tests/cli/test_kill.py
ROTOR = KILL_CASE[KILL_CASE.index("rotor:"):KILL_CASE.index("analyses:")]
# two sweeps (3 and 4 branch jobs) around an in-process analysis the map refers to
CASE = "name: conc\n" + ROTOR + """\
analyses:
  - {name: cont, type: continuation, speed_range: [200.0, 1200.0],
     excitation_frequencies: [300.0, 500.0, 700.0],
     deltas: [0.3], ds: 150.0, ntst: 10, ncol: 3}
  - {name: campbell, type: campbell, speed_range: [0.0, 1200.0], n_speeds: 5, modes: 4}
  - {name: map, type: stability_map, speed_range: [200.0, 1200.0],
     excitation_frequency_range: [300.0, 700.0], n_excitation_frequencies: 3, delta: 0.3,
     campbell: campbell, ds: 150.0, ntst: 10, ncol: 3}
"""
# three cheap analyses whose runners the tests replace
FAKE = "name: fake\n" + ROTOR + """\
analyses:
  - {name: a, type: modal, speeds: [0.0, 100.0], modes: 2}
  - {name: b, type: modal, speeds: [0.0, 100.0], modes: 2}
  - {name: c, type: modal, speeds: [0.0, 100.0], modes: 2}
"""


class Recording(cf.Executor):
    """The real executor, recording (analysis thread, submit time) per job and the time
    each job ended."""

    def __init__(self, inner):
        self.inner, self.submitted, self.ended = inner, [], []

    def submit(self, fn, /, *args, **kwargs):
        future = self.inner.submit(fn, *args, **kwargs)
        self.submitted.append((threading.current_thread().name, time.monotonic()))
        owner = threading.current_thread().name
        future.add_done_callback(lambda f: self.ended.append((owner, time.monotonic())))
        return future


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The case run with jobs=1 and with jobs=2 (its shared executor recorded)."""
    root = tmp_path_factory.mktemp("conc")
    case = parse_case(CASE)
    seq = run_case(case, root / "j1", quiet=True, jobs=1, plots=False)
    real, recorders = schedule.make_executor, []

    @contextlib.contextmanager
    def recorded(**kw):
        with real(**kw) as ex:
            recorders.append(Recording(ex))
            yield recorders[-1]
    mp = pytest.MonkeyPatch()
    mp.setattr(schedule, "make_executor", recorded)
    try:
        par = run_case(case, root / "j2", quiet=True, jobs=2, plots=False)
    finally:
        mp.undo()
    return root, seq, par, recorders


def test_jobs_2_writes_the_file_of_jobs_1(runs):
    root, seq, par, _ = runs
    assert [o.name for o in par.outcomes] == ["cont", "campbell", "map"]      # case order
    assert [o.success for o in par.outcomes] == [o.success for o in seq.outcomes] == \
        [True] * 3
    same_results(root / "j1" / "conc.h5", root / "j2" / "conc.h5")
    assert not (root / "j2" / "conc.partial.h5").exists()
    assert not (root / "j2" / ".conc.run").exists()


def test_the_analyses_share_one_executor_in_case_order_and_overlap(runs):
    _, _, _, recorders = runs
    assert len(recorders) == 1                                  # one for the whole run
    rec = recorders[0]
    owners = [name.split()[-1] for name, _ in rec.submitted]
    assert owners == ["cont"] * 3 + ["map"] * 4                 # FIFO in case order
    first_map = min(t for name, t in rec.submitted if name.endswith("map"))
    last_cont = max(t for name, t in rec.ended if name.endswith("cont"))
    assert first_map < last_cont      # the map's jobs queued while cont's still ran


def test_the_analyses_start_in_case_order_even_if_a_thread_is_late(monkeypatch):
    class LateFirst(threading.Thread):
        def run(self):
            if self.name.endswith(" a"):
                time.sleep(0.2)             # the first thread reaches the lock last
            super().run()
    monkeypatch.setattr(schedule, "threading", SimpleNamespace(
        Thread=LateFirst, Condition=threading.Condition, Lock=threading.Lock,
        local=threading.local))
    sched, order = schedule.Schedule(["a", "b", "c"], jobs=2), []

    def work(name):
        order.append(name)
        with sched.released():
            time.sleep(0.01)
        return name.upper()
    with sched:
        assert sched.run(work) == ["A", "B", "C"]
    assert order == ["a", "b", "c"]


def _fake_runners(monkeypatch, runners):
    """Each analysis of FAKE runs ``runners[name](ctx, spec, group)``."""
    monkeypatch.setattr(run_module, "runner_of",
                        lambda type_: lambda ctx, spec, g: runners[spec.name](ctx, spec, g))


def test_results_of_a_running_earlier_analysis_waits_for_its_record(tmp_path, monkeypatch):
    events, seen = [], {}

    def a(ctx, spec, group):
        events.append("a start")
        seen["later"] = ctx.results("b")            # a later analysis: None, no wait
        write_dataset(group, "first", [1.0], "1", "before the wait")
        with ctx.released():                        # as while waiting for its jobs
            time.sleep(0.3)
        write_dataset(group, "second", [2.0], "1", "after the wait")
        events.append("a end")
        return True

    def b(ctx, spec, group):
        events.append("b start")
        g = ctx.results("a")
        events.append("b has a")
        seen["a"] = sorted(g), bool(g.attrs["success"])
        write_dataset(group, "x", [3.0], "1", "x")
        return True
    _fake_runners(monkeypatch, {"a": a, "b": b, "c": b})
    report = run_case(parse_case(FAKE), tmp_path, quiet=True, jobs=2, plots=False)
    assert report.success
    assert events.index("b start") < events.index("a end") < events.index("b has a")
    assert events.index("a start") < events.index("b start")       # start order
    assert seen["a"] == (["first", "second"], True) and seen["later"] is None
    with h5py.File(tmp_path / "fake.h5", "r") as f:
        assert list(f) == ["a", "b", "c"] and f["a/second"][0] == 2.0


def test_a_raising_analysis_does_not_stop_the_others(tmp_path, monkeypatch):
    def ok(ctx, spec, group):
        with ctx.released():
            time.sleep(0.05)
        write_dataset(group, "x", [1.0], "1", "x")
        return True

    def boom(ctx, spec, group):
        with ctx.released():
            time.sleep(0.1)
        raise ValueError("boom")

    def reader(ctx, spec, group):
        g = ctx.results("b")                        # the failed record, as in sequence
        write_dataset(group, "x", [float(g.attrs["success"])], "1", "x")
        return True
    _fake_runners(monkeypatch, {"a": ok, "b": boom, "c": reader})
    report = {}
    for jobs in (1, 2):
        report[jobs] = run_case(parse_case(FAKE), tmp_path / str(jobs), quiet=True,
                                jobs=jobs, plots=False)
    for r in report.values():
        assert [(o.name, o.success) for o in r.outcomes] == \
            [("a", True), ("b", False), ("c", True)]
        assert "ValueError: boom" in r.outcomes[1].message
    same_results(tmp_path / "1" / "fake.h5", tmp_path / "2" / "fake.h5")


def test_an_interrupt_keeps_what_a_killed_sequential_run_keeps(tmp_path, monkeypatch):
    waiting = threading.Event()

    def done_first(ctx, spec, group):
        write_dataset(group, "x", [1.0], "1", "x")
        return True

    def waits(ctx, spec, group):                    # in progress when interrupted
        write_dataset(group, "x", [1.0], "1", "x")
        with ctx.released():
            waiting.set()
            time.sleep(2.0)
        return True

    def interrupts(ctx, spec, group):
        waiting.wait(5)
        _thread.interrupt_main()                    # Ctrl-C in the main thread
        with ctx.released():
            time.sleep(2.0)
        return True
    _fake_runners(monkeypatch, {"a": done_first, "b": waits, "c": interrupts})
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        run_case(parse_case(FAKE), tmp_path, quiet=True, jobs=2, plots=False)
    assert time.monotonic() - t0 < 1.5                          # at once, not after b
    records = tmp_path / ".fake.run"
    assert sorted(p.name for p in records.glob("*.h5")) == ["0.h5"]     # a only
    assert not (tmp_path / "fake.h5").exists()
    time.sleep(2.5)                     # the stopped threads wake and write nothing
    assert sorted(p.name for p in records.glob("*.h5")) == ["0.h5"]
    _fake_runners(monkeypatch, {"a": done_first, "b": done_first, "c": done_first})
    report = run_case(parse_case(FAKE), tmp_path, quiet=True, jobs=2, plots=False,
                      resume=True)
    assert [o.message for o in report.outcomes] == ["already done", "", ""]
    with h5py.File(tmp_path / "fake.h5", "r") as f:
        assert list(f) == ["a", "b", "c"] and np.all([f[n]["x"][0] == 1.0 for n in f])


def test_the_partial_file_shows_every_running_analysis(tmp_path, monkeypatch):
    shown = []

    def running(ctx, spec, group):
        def so_far(g):
            write_dataset(g, "so_far", [1.0], "1", f"{spec.name}'s records so far")
        partial = ctx.store.publish_partial(running=(spec.name, so_far, spec.type))
        with h5py.File(partial, "r") as f:
            shown.append((spec.name, sorted(n for n in f if "so_far" in f[n])))
        with ctx.released():
            time.sleep(0.3)                         # the later ones start meanwhile
        write_dataset(group, "x", [1.0], "1", "x")
        return True
    _fake_runners(monkeypatch, {"a": running, "b": running, "c": running})
    run_case(parse_case(FAKE), tmp_path, quiet=True, jobs=2, plots=False)
    assert shown == [("a", ["a"]), ("b", ["a", "b"]), ("c", ["a", "b", "c"])]


def test_a_finished_analysis_does_not_take_the_shared_workers_with_it(tmp_path,
                                                                      monkeypatch):
    """A worker dies with the thread that started it (PR_SET_PDEATHSIG), so the shared
    pool's workers must be started by the main thread: started by the first analysis's
    thread, they were killed when it ended and the later analysis's queued jobs were
    lost ("worker lost"). Here a's one short job ends long before b's four."""
    from gfb_casadi.analysis.sweep import run_sweep
    outcomes = {}

    def sweep(durations):
        def runner(ctx, spec, group):
            out = run_sweep(time.sleep, durations, executor=ctx.executor,
                            wait=ctx.released)
            outcomes[spec.name] = [(o.success, o.error) for o in out]
            write_dataset(group, "x", [1.0], "1", "x")
            return True
        return runner
    monkeypatch.setattr(run_module, "SWEEPS", ("modal",))
    _fake_runners(monkeypatch, {"a": sweep([0.05]), "b": sweep([0.6] * 4),
                                "c": sweep([0.05])})
    report = run_case(parse_case(FAKE), tmp_path, quiet=True, jobs=2, plots=False)
    assert outcomes["b"] == [(True, "")] * 4, outcomes["b"]
    assert report.success

"""Progress lines with the time left, --quiet, library messages through logging and
warnings as one-line messages."""
import logging
import warnings
from pathlib import Path

import pytest
import yaml

from gfb_casadi import cli, progress
from gfb_casadi.analysis.sweep import run_sweep

ROOT = Path(__file__).resolve().parents[2]


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_time_left_from_the_rate_so_far():
    clock, lines = Clock(), []
    p = progress.Progress("task", 10, emit=lines.append, bar=False, every=5.0, clock=clock)
    for k in range(1, 11):
        clock.t += 2.0                      # 2 s per unit: after k units, 2 (10 - k) s left
        p.update(k, f"unit {k}")
    # a line at the first update, then once 5 s have passed (every third unit: 6 s),
    # and at the end
    assert lines == ["task: unit 1; 2.0 s elapsed, about 18 s left",
                     "task: unit 4; 8.0 s elapsed, about 12 s left",
                     "task: unit 7; 14 s elapsed, about 6.0 s left",
                     "task: unit 10; done in 20 s"]
    p.update(11, "unit 11")                  # past the end (a branch's last step): no line
    assert len(lines) == 4
    # a line that must be seen (a failed job) is written whatever the time since the last
    p = progress.Progress("jobs", 10, emit=lines.append, bar=False, every=60.0, clock=clock)
    p.update(1, "job 1 done")
    p.update(2, "job 2 FAILED (no orbit)", line=True)
    p.update(3, "job 3 done")
    assert [ln.split(";")[0] for ln in lines[4:]] == ["jobs: job 1 done",
                                                      "jobs: job 2 FAILED (no orbit)"]
    assert progress.time_left(30.0, 0.25, 1.0) == pytest.approx(90.0)
    assert progress.time_left(30.0, 0.0, 1.0) is None


def test_durations_read_as_people_write_them():
    assert [progress.duration(s) for s in (0.42, 35.2, 125.0, 3720.0)] == [
        "0.4 s", "35 s", "2 min 05 s", "1 h 02 min"]


def test_sweep_reports_a_job_that_returned_a_failure_as_failed():
    lines = []
    out = run_sweep(dict, [{"success": True}, {"success": False, "message": "no orbit"}],
                    labels=["a", "b"], progress=lines.append,
                    verdict=lambda v: None if v["success"] else v["message"])
    assert [o.success for o in out] == [True, True]         # both returned normally
    assert "a done" in lines[0] and "about" in lines[0]
    assert "b FAILED (no orbit), 1 failed so far" in lines[1] and "done in" in lines[1]


def test_warnings_become_one_line_log_messages(capsys):
    progress.configure()
    try:
        warnings.warn("the cache directory is\n   shared; building in memory")
        warnings.warn("overflow encountered in multiply", RuntimeWarning)   # DEBUG only
        logging.getLogger("gfb_casadi.codegen").info("compiled x")
    finally:
        progress.configure(quiet=True)
    err = capsys.readouterr().err
    assert err.splitlines() == ["warning: the cache directory is shared; building in memory",
                                "compiled x"]


def small_continuation(tmp_path):
    d = yaml.safe_load((ROOT / "cases" / "rotor_linear_bearings.yaml").read_text())
    d["rotor"]["reduction"] = {"method": "guyan", "masters": [0, 3, 7, 10]}
    d["analyses"] = [{"name": "cont", "type": "continuation", "model": "linear",
                      "speed_range": [100.0, 400.0], "excitation_frequencies": [80.0, 50.0],
                      "deltas": [0.2], "outputs": ["bearing.left.x"], "ds": 40.0,
                      "ntst": 8, "ncol": 4},
                     {"name": "tr", "type": "transient", "mode": "run_up",
                      "speed_range": [100.0, 300.0], "acceleration": 400.0,
                      "iso_grade": 2.5, "service_speed": 1000.0, "node": 7,
                      "output_nodes": [0, 10], "samples_per_revolution": 8}]
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(d))
    return path


def test_run_prints_progress_with_time_left_and_quiet_prints_nothing(tmp_path, capsys):
    case = small_continuation(tmp_path)
    assert cli.main(["run", str(case), "--out", str(tmp_path / "a"), "--no-plots"]) == 0
    err = capsys.readouterr().err.splitlines()
    sweep = [line for line in err if "cont sweep:" in line]
    assert len(sweep) == 2 and "about" in sweep[0] and "left" in sweep[0]
    assert "2/2" in sweep[1] and "done in" in sweep[1]
    # the steps within each branch: the share of the speed range with the time left
    steps = [line for line in err if "cont delta 0.2, Omega_ex 80 rad/s: point" in line]
    assert steps and steps[-1].endswith("s") and "rad/s" in steps[0]
    # the time integration: output intervals done, up to which time
    tr = [line for line in err if "] tr: point" in line]
    assert tr and " s); done in " in tr[-1]
    assert cli.main(["run", str(case), "--out", str(tmp_path / "b"), "--no-plots",
                     "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""


def test_library_runs_are_silent_unless_configured(tmp_path, capfd):
    """From Python, progress lines (also those of the sweep's worker processes, which
    write to the stderr file descriptor) appear only after progress.configure()."""
    from gfb_casadi.case import load_case
    from gfb_casadi.run import run_case
    progress.configure(quiet=True)
    case = load_case(small_continuation(tmp_path))
    assert run_case(case, tmp_path / "o", plots=False, jobs=2).success
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out == ""

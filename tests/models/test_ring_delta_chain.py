"""The ring homotopy of the nonlinear model's first orbits goes on from the job at the
delta before (``analysis/periodic/runner.py``: ``_delta_parents``, ``_start_from``;
``branch.first_orbit``'s ``start``): the orbit it reaches equals the one the homotopy
from delta 0 reaches (an independent path to it), in a run, on two workers and in a
resumed run, whose start comes from the record of the finished job."""
import h5py
import numpy as np
import pytest

from gfb_casadi.analysis.periodic import branch as periodic_branch, runner as periodic
from gfb_casadi.case import parse_case
from gfb_casadi.run import run_case

from test_gfb_transient_ring import TINY_CASE

CASE = TINY_CASE.replace("deltas: [0.02]", "deltas: [0.02, 0.01]").replace(
    "max_steps: 4", "max_steps: 1")


def _run(out, monkeypatch, resume=False, stop_at=None, jobs=1):
    """``gfb run`` of CASE into ``out``; returns (the args each branch_job got in this
    process, by delta; the first point's state (n_time, n) of each branch, by delta;
    the thresholds)."""
    calls = {}
    real = periodic_branch.branch_job

    def recorded(args):
        if args["delta"] == stop_at:
            raise KeyboardInterrupt                       # the run is stopped here
        calls[args["delta"]] = args
        return real(args)
    monkeypatch.setattr(periodic, "branch_job", recorded if jobs == 1 else real)
    run_case(parse_case(CASE), out, quiet=True, resume=resume, plots=False, jobs=jobs)
    with h5py.File(out / "tiny_ring.h5", "r") as f:
        g = f["cont"]
        first = {float(g[f"branches/{k}"].attrs["delta"]): g[f"branches/{k}/orbits/state"][0]
                 for k in g["branch_index"][()]}
        return calls, first, g["threshold_speed"][()]


def test_the_next_delta_starts_from_the_first_orbit_before_it(tmp_path, monkeypatch):
    calls, first, _ = _run(tmp_path / "chain", monkeypatch)
    assert "start" not in calls[0.01]                     # its homotopy starts at 0
    start = calls[0.02]["start"]
    assert start["params"]["delta"] == 0.01 and start["params"]["speed"] == 2000.0
    # the start is the 0.01 branch's first orbit (both in the model's scaled units);
    # the 0.02 orbit reached from it is the homotopy's from delta 0
    np.testing.assert_array_equal(start["state"], first[0.01])
    starts = []                       # the delta each homotopy in delta starts from
    real = periodic_branch.continue_to
    monkeypatch.setattr(periodic_branch, "continue_to",
                        lambda prob, orbit, *a, **k: starts.append(orbit.params["delta"])
                        or real(prob, orbit, *a, **k))
    direct = periodic_branch.branch_job(dict(calls[0.02], start=None, max_steps=1))
    chained = periodic_branch.branch_job(dict(calls[0.02], max_steps=1))
    assert starts == [0.0, 0.01]
    a, b = direct["first_orbit"]["state"], chained["first_orbit"]["state"]
    assert np.max(np.abs(a - b)) <= 1e-8 * np.max(np.abs(a))
    assert np.max(np.abs(a - start["state"])) > 1e-3 * np.max(np.abs(a))   # it moved
    # a start that does not fit (another speed) is not used: the homotopy from 0
    other = dict(start, params=dict(start["params"], speed=2100.0))
    params = {"speed": 2000.0, "excitation_frequency": 700.0, "delta": 0.02}
    assert periodic_branch._chained_start(None, other, params, 10, 3) is None
    assert periodic_branch._chained_start(None, start, dict(params, delta=0.01), 10, 3) \
        is None                                           # not below the target delta
    _, prob = periodic_branch.model_and_problem(calls[0.02]["model"], "forced",
                                                calls[0.02]["name"])
    assert periodic_branch._chained_start(prob, start, params, 10, 3).success
    for bad in (start["state"][:, :-1], np.full_like(start["state"], np.nan)):
        assert periodic_branch._chained_start(prob, dict(start, state=bad), params, 10,
                                              3) is None  # another model, or not finite


def test_chained_runs_agree_on_two_workers_and_after_a_resume(tmp_path, monkeypatch):
    _, first, th = _run(tmp_path / "ref", monkeypatch)
    _, first2, th2 = _run(tmp_path / "pool", monkeypatch, jobs=2)
    for d in (0.01, 0.02):
        np.testing.assert_array_equal(first2[d], first[d])
    np.testing.assert_array_equal(th2, th)
    with pytest.raises(KeyboardInterrupt):
        _run(tmp_path / "resumed", monkeypatch, stop_at=0.02)
    calls, first3, th3 = _run(tmp_path / "resumed", monkeypatch, resume=True)
    assert list(calls) == [0.02]                          # only the unfinished job
    assert calls[0.02]["start"]["params"]["delta"] == 0.01  # from the record
    for d in (0.01, 0.02):
        np.testing.assert_array_equal(first3[d], first[d])
    np.testing.assert_array_equal(th3, th)


def test_a_damaged_start_in_a_record_is_not_used(tmp_path):
    """A record's first orbit that cannot be read as one (a dataset missing, attributes
    that are not what was written) gives no start instead of a traceback, so the job's
    homotopy starts from delta 0; the one written reads back as written."""
    start = {"state": np.arange(6.0).reshape(3, 2), "tau": np.array([0.0, 0.5, 1.0]),
             "mesh": None, "period": 2.0, "ntst": 1, "ncol": 2,
             "params": {"speed": 2000.0, "excitation_frequency": 700.0, "delta": 0.01}}
    with h5py.File(tmp_path / "r.h5", "w") as f:
        periodic._save_start(f.create_group("first_orbit"), start)
        back = periodic._load_start(f)
        np.testing.assert_array_equal(back["state"], start["state"])
        assert back["params"] == start["params"] and back["mesh"] is None
        del f["first_orbit/tau"]
        assert periodic._load_start(f) is None
        del f["first_orbit"]
        periodic._save_start(f.create_group("first_orbit"), start)
        f["first_orbit"].attrs["params"] = "[1, 2]"
        assert periodic._load_start(f) is None
        f["first_orbit"].attrs["params"] = "{not json"
        assert periodic._load_start(f) is None

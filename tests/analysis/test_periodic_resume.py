"""``gfb run --resume`` for the periodic sweeps: each finished branch job is recorded at
once (a file of its own, written atomically), and a resumed run reruns only the jobs an
interrupted run did not finish, giving the same tables as the uninterrupted run; the
branches are numbered in grid order whatever the order in which the jobs ended."""
import h5py
import numpy as np
import pytest

from gfb_casadi.analysis.periodic import branch as periodic_branch, runner as periodic
from gfb_casadi.case import parse_case
from gfb_casadi.run import run_case

from test_periodic_linear_excited import point_mass_data

CASE = """
name: pm
rotor:
  materials: {steel: {youngs_modulus: 2.0e11, shear_modulus: 8.0e10, density: 7800}}
  shaft: [{length: 0.2, outer_diameter: 0.02, elements: 1}]
bearings:
  - {name: b, node: 0, type: linear, stiffness: [[1.0e4, 0], [0, 1.0e4]]}
analyses:
  - {name: cont, type: continuation, speed_range: [1000.0, 3000.0],
     excitation_frequencies: [120.0, 150.0, 190.0], deltas: [0.3], ds: 200.0, ntst: 12,
     ncol: 4, outputs: [bearing.b.x]}
"""


def _run(out, monkeypatch, resume, calls, stop_at=None):
    monkeypatch.setattr(periodic, "_model_data", lambda ctx, spec, group: point_mass_data())
    real = periodic_branch.branch_job

    def counted(args):
        if args["excitation_frequency"] == stop_at:
            raise KeyboardInterrupt                       # the run is stopped here
        calls.append(args["excitation_frequency"])
        return real(args)
    monkeypatch.setattr(periodic, "branch_job", counted)
    run_case(parse_case(CASE), out, quiet=True, resume=resume, plots=False)
    with h5py.File(out / "pm.h5", "r") as f:
        g = f["cont"]
        return (g["threshold_speed"][()], g["branch_index"][()],
                [g[f"branches/{k}"].attrs["excitation_frequency"] for k in g["branch_index"][()]])


def test_resume_reruns_only_the_unfinished_branches(tmp_path, monkeypatch):
    calls = []
    th, index, wex = _run(tmp_path / "ref", monkeypatch, False, calls)
    assert calls == [120.0, 150.0, 190.0] and np.all(np.isfinite(th))
    assert list(index) == [0, 1, 2] and wex == [120.0, 150.0, 190.0]    # grid order
    out = tmp_path / "run"
    calls.clear()
    with pytest.raises(KeyboardInterrupt):
        _run(out, monkeypatch, False, calls, stop_at=150.0)
    assert calls == [120.0] and not (out / "pm.h5").exists()
    with h5py.File(out / "pm.partial.h5", "r") as f:           # what finished so far
        assert list(f["cont/jobs"]) == ["0"] and list(f["cont/branches"]) == ["0"]
    calls.clear()
    th2, index2, wex2 = _run(out, monkeypatch, True, calls)
    assert calls == [150.0, 190.0]
    np.testing.assert_array_equal(th2, th)
    assert list(index2) == [0, 1, 2] and wex2 == wex
    assert not (out / "pm.partial.h5").exists() and not (out / ".pm.run").exists()
    calls.clear()                                       # without --resume: all rerun
    _run(out, monkeypatch, False, calls)
    assert calls == [120.0, 150.0, 190.0]

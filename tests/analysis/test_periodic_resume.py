"""``gfb run --resume`` for the periodic sweeps: each finished branch job is recorded in
``<group>/jobs/<i>`` at once, and a resumed run reruns only the jobs an interrupted run
did not finish, giving the same tables as the uninterrupted run."""
import types

import h5py
import numpy as np

from gfb_casadi.analysis.periodic import branch as periodic_branch, runner as periodic
from gfb_casadi.case import ContinuationSpec

from test_periodic_linear_excited import point_mass_data

SPEC = ContinuationSpec(name="cont", type="continuation", speed_range=(1000.0, 3000.0),
                        excitation_frequencies=(120.0, 150.0, 190.0), deltas=(0.3,),
                        ds=200.0, ntst=12, ncol=4, outputs=("bearing.b.x",))


def _run(path, monkeypatch, resume, calls):
    data = point_mass_data()
    monkeypatch.setattr(periodic, "_model_data", lambda ctx, opts, group: data)
    real = periodic_branch.branch_job

    def counted(args):
        calls.append(args["excitation_frequency"])
        return real(args)
    monkeypatch.setattr(periodic, "branch_job", counted)
    ctx = types.SimpleNamespace(log=lambda line: None, jobs=1, scheduler=None,
                                resume=resume, rotor_bearings=[types.SimpleNamespace(name="b")])
    spec = SPEC
    with h5py.File(path, "a") as f:
        g = f.require_group("cont")
        ok = periodic.run_continuation(ctx, spec, g)
        return ok, g["threshold_speed"][()], g["branch_index"][()], \
            [g[f"branches/{k}"].attrs["excitation_frequency"] for k in g["branch_index"][()]]


def test_resume_reruns_only_the_unfinished_branch(tmp_path, monkeypatch):
    path = tmp_path / "r.h5"
    calls = []
    ok, th, index, wex = _run(path, monkeypatch, False, calls)
    assert ok and calls == [120.0, 150.0, 190.0] and np.all(np.isfinite(th))
    assert wex == [120.0, 150.0, 190.0]
    with h5py.File(path, "a") as f:                     # as if killed during job 1
        g = f["cont"]
        del g["jobs/1"], g[f"branches/{index[1]}"]
    calls.clear()
    ok2, th2, index2, wex2 = _run(path, monkeypatch, True, calls)
    assert ok2 and calls == [150.0]
    np.testing.assert_allclose(th2, th, rtol=1e-12)
    assert wex2 == [120.0, 150.0, 190.0]                # each index points at its branch
    assert index2[0] == index[0] and index2[2] == index[2]
    calls.clear()                                       # without --resume: all rerun
    with h5py.File(path, "a") as f:
        del f["cont"]
    _run(path, monkeypatch, False, calls)
    assert calls == [120.0, 150.0, 190.0]

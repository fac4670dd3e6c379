"""HDF5 branches: layout, read back, SIGKILL safety, resume, step control records."""
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from gfb_casadi.continuation import (continue_periodic, read_branch, resume_periodic,
                                     solve_periodic)
from gfb_casadi.continuation.examples import hopf_normal_form, hopf_orbit

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("GFB_CASADI_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))


def _start(name="h5hopf", mu=0.1):
    prob = hopf_normal_form([0.6], mixed=True, name=name)
    guess, T = hopf_orbit(prob, mu, 1.0)
    orbit = solve_periodic(prob, guess, {"mu": mu, "omega": 1.0}, period=T, ntst=10,
                           ncol=4)
    assert orbit.success
    return prob, orbit


def _check_orbits(prob, br):
    """Every stored orbit is the exact one: radius sqrt(mu) in normal-form coordinates
    (to the h^(ncol+1) collocation error between mesh points, ntst = 10)."""
    for k in range(len(br)):
        u = br.state[k] @ prob.mixing.T
        np.testing.assert_allclose(np.hypot(u[:, 0], u[:, 1]), np.sqrt(br.parameter[k]),
                                   rtol=1e-6)


def test_branch_layout_and_read_back(tmp_path):
    prob, orbit = _start()
    path = tmp_path / "out.h5"
    br = continue_periodic(prob, orbit, "mu", ds=0.05, max_steps=6,
                           bounds={"mu": (0.0, 2.0)}, path=str(path))
    back = read_branch(str(path))
    for name in ("parameter", "period", "multipliers", "stable", "newton_iterations",
                 "residual_norm", "step_size", "state", "tau", "params",
                 "trivial_multiplier_error"):
        np.testing.assert_array_equal(getattr(back, name), getattr(br, name))
    assert back.stop_reason == br.stop_reason == "max_steps reached"
    assert np.all(back.trivial_multiplier_error < 1e-9)
    with h5py.File(path, "r") as fh:
        g = fh["continuation/branches/0"]
        assert g["orbits/state"].shape == (7, 41, 3) and g["multipliers"].dtype.kind == "c"
        assert g["orbits/state"].chunks[0] == 1
        for name in ("parameter", "period", "multipliers", "amplitude_max", "orbits/state"):
            assert "units" in g[name].attrs and "description" in g[name].attrs
        assert g.attrs["status"] == "finished" and g.attrs["free"] == "mu"
        assert list(g["state_names"].asstr()[()]) == prob.state_names
        np.testing.assert_allclose(g["amplitude_max"][()], br.state.max(axis=1))
    # an h5py Group (the analysis group of a result file) works the same
    with h5py.File(tmp_path / "res.h5", "w") as fh:
        grp = fh.create_group("my_analysis")
        continue_periodic(prob, orbit, "mu", ds=0.05, max_steps=2, path=grp)
        assert "my_analysis/branches/0/parameter" in fh
        assert len(read_branch(grp).parameter) == 3
    _check_orbits(prob, back)


def test_resume_continues_exactly_as_an_uninterrupted_run(tmp_path):
    prob, orbit = _start("h5resume")
    full = continue_periodic(prob, orbit, "mu", ds=0.03, max_steps=8,
                             bounds={"mu": (0.0, 5.0)})
    path = str(tmp_path / "part.h5")
    continue_periodic(prob, orbit, "mu", ds=0.03, max_steps=4, bounds={"mu": (0.0, 5.0)},
                      path=path)
    resumed = resume_periodic(prob, path, max_steps=4)
    assert len(resumed) == len(full) == 9
    np.testing.assert_allclose(resumed.parameter, full.parameter, rtol=1e-9)
    np.testing.assert_allclose(read_branch(path).parameter, full.parameter, rtol=1e-9)
    assert read_branch(path).status == "finished"


SCRIPT = """
import sys
from gfb_casadi.continuation import continue_periodic, solve_periodic
from gfb_casadi.continuation.examples import hopf_normal_form, hopf_orbit
prob = hopf_normal_form([0.6], mixed=True, name="h5kill")
guess, T = hopf_orbit(prob, 0.1, 1.0)
orbit = solve_periodic(prob, guess, {"mu": 0.1, "omega": 1.0}, period=T, ntst=10, ncol=4)
continue_periodic(prob, orbit, "mu", ds=1e-4, ds_max=1e-4, max_steps=100000,
                  path=sys.argv[1], progress=lambda s: print(s, flush=True))
"""


def test_sigkill_leaves_every_finished_point_and_resume_continues(tmp_path):
    path = tmp_path / "killed.h5"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-c", textwrap.dedent(SCRIPT), str(path)],
                            stdout=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    reported = -1
    deadline = time.time() + 60
    try:
        for line in proc.stdout:
            if line.startswith("point "):
                reported = int(line.split()[1].rstrip(":"))
            if reported >= 5 or time.time() > deadline:
                break
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL and reported >= 5
    br = read_branch(str(path))
    assert len(br) >= reported + 1                # every reported point is in the file
    assert br.status == "running"                 # it did not finish
    prob = hopf_normal_form([0.6], mixed=True, name="h5kill")
    _check_orbits(prob, br)
    n0 = len(br)
    resumed = resume_periodic(prob, str(path), max_steps=3)
    assert len(resumed) == n0 + 3 and np.all(np.diff(resumed.parameter) > 0)
    _check_orbits(prob, read_branch(str(path)))
    assert read_branch(str(path)).status == "finished"


def test_failed_steps_halve_the_step_and_the_stop_reason_is_stored(tmp_path):
    prob, orbit = _start("h5fail")
    path = str(tmp_path / "fail.h5")
    # a tolerance below rounding can never be met: every corrector fails
    lines = []
    br = continue_periodic(prob, orbit, "mu", ds=0.1, ds_min=0.01, max_steps=5,
                           tol=1e-18, path=path, progress=lines.append)
    halvings = [s for s in lines if "halving" in s]
    assert len(halvings) == 4                     # 0.1 -> 0.05 -> 0.025 -> 0.0125 -> stop
    assert len(br) == 1 and br.stop_reason.startswith("step size below ds_min")
    assert read_branch(path).stop_reason == br.stop_reason
    with h5py.File(path, "r") as fh:
        assert fh["continuation/branches/0"].attrs["status"] == "finished"


def test_non_convergence_is_reported_not_raised(tmp_path):
    prob, orbit = _start("h5noconv")
    guess, T = hopf_orbit(prob, 0.1, 1.0)
    bad = solve_periodic(prob, guess, {"mu": 0.1, "omega": 1.0}, period=T, ntst=10,
                         ncol=4, max_iter=1)
    assert not bad.success and bad.status == 1 and "iterations" in bad.message
    br = continue_periodic(prob, bad, "mu", ds=0.05, max_steps=3, path=str(tmp_path / "b.h5"))
    assert len(br) == 1 and br.stop_reason.startswith("starting orbit not converged")
    assert read_branch(str(tmp_path / "b.h5")).stop_reason == br.stop_reason

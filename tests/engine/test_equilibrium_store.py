"""Equilibrium branches written to HDF5 by continue_equilibrium(path=...) and read back,
on the Hopf normal form x' = mu x - w y - x r^2, y' = w x + mu y - y r^2, whose origin
has the eigenvalues mu +- i w exactly: a Hopf point at mu = 0 with frequency w."""
import casadi as ca
import h5py
import numpy as np
import pytest
from silx.io import nxdata

from gfb_casadi.continuation import OdeProblem, continue_equilibrium
from gfb_casadi.continuation.equilibrium_store import read_equilibrium

W = 3.0


def hopf_problem():
    y, p = ca.SX.sym("y", 2), ca.SX.sym("p", 2)
    r2 = y[0] ** 2 + y[1] ** 2
    rhs = ca.vertcat(p[0] * y[0] - p[1] * y[1] - y[0] * r2,
                     p[1] * y[0] + p[0] * y[1] - y[1] * r2)
    return OdeProblem(rhs=rhs, y=y, p=p, param_names=["mu", "w"], param_units=["1/s", "rad/s"],
                      state_names=["x", "y"])


def test_branch_written_and_read_back(tmp_path):
    path = tmp_path / "eq.h5"
    br = continue_equilibrium(hopf_problem(), [0.0, 0.0], {"mu": -1.0, "w": W}, "mu",
                              ds=0.1, max_steps=40, bounds={"mu": (-1.0, 1.0)}, path=path)
    back = read_equilibrium(path)
    np.testing.assert_array_equal(back.parameter, br.parameter)
    np.testing.assert_array_equal(back.eigenvalues, br.eigenvalues)
    assert back.stop_reason == br.stop_reason == "parameter left its bounds"
    # exact eigenvalues mu +- i w at every point, Hopf at mu = 0 with frequency w
    mu = back.parameter
    np.testing.assert_allclose(np.sort_complex(back.eigenvalues),
                               np.sort_complex(np.c_[mu - 1j * W, mu + 1j * W]), atol=1e-9)
    np.testing.assert_array_equal(back.stable, mu < 1e-8)       # the Hopf point: neutral
    hopf = [sp for sp in back.special_points if sp.kind == "hopf"]
    assert len(hopf) == 1 and hopf[0].parameter == pytest.approx(0.0, abs=1e-9)
    assert back.hopf[hopf[0].index][0] == pytest.approx(W, rel=1e-9)
    with h5py.File(path, "r") as f:
        g = f["continuation/equilibria/0"]
        assert g["parameter"].attrs["units"] == "1/s"
        assert list(g["params"].attrs["column_units"]) == ["1/s", "rad/s"]
        np.testing.assert_allclose(g["max_real_part"][()], mu, atol=1e-9)
        assert g["state"].dims[1][0] == g["state_names"]
        assert g["eigenvalues"].dims[0][0] == g["parameter"]
        view = nxdata.get_default(g)
        assert view is not None and view.is_valid
        np.testing.assert_array_equal(view.axes[0][()], mu)


def test_a_stopped_continuation_keeps_its_points(tmp_path):
    path = tmp_path / "eq.h5"
    seen = []

    def progress(msg):
        seen.append(msg)
        if len([m for m in seen if m.startswith("equilibrium")]) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        continue_equilibrium(hopf_problem(), [0.0, 0.0], {"mu": -1.0, "w": W}, "mu",
                             ds=0.1, max_steps=40, progress=progress, path=path)
    back = read_equilibrium(path)
    assert len(back.parameter) == 6 + len(back.special_points)  # start, 5 steps, Hopf
    assert back.stop_reason.startswith("stopped by an exception")
    # a second branch goes beside the first
    continue_equilibrium(hopf_problem(), [0.0, 0.0], {"mu": 0.5, "w": W}, "mu", ds=-0.1,
                         max_steps=3, path=path)
    assert read_equilibrium(path, 0).stop_reason.startswith("stopped by an exception")
    assert read_equilibrium(path).parameter[0] == pytest.approx(0.5)

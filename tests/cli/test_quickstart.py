"""The README's first command: ``gfb run cases/quickstart.yaml --out out/``.

Its continuation (the thesis rotor on two gas foil bearings, bearing coefficients
modulated by 1 + delta sin(Omega_ex t), periodic orbit continued in rotor speed) must
lose stability at a Neimark-Sacker point; the speed of that point is checked against
an independent method: the spectral radius of the monodromy matrix of the same linear
time-periodic equations, integrated over one excitation period with scipy's DOP853
(no collocation, no Floquet code of the engine), and Brent's method on radius = 1.
Then the plots the run writes and what they show.
"""
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from gfb_casadi import cli, plotting
from gfb_casadi.analysis.periodic import model as pm
from gfb_casadi.case import load_case
from gfb_casadi.plotting import common, periodic
from gfb_casadi.run import RunContext

QUICKSTART = Path(__file__).resolve().parents[2] / "cases" / "quickstart.yaml"


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("quickstart")
    assert cli.main(["run", str(QUICKSTART), "--out", str(out), "--quiet"]) == 0
    return out / "quickstart.h5"


def monodromy_radius(data, speed, wex, delta):
    """Largest |eigenvalue| of the monodromy matrix of
    M q'' + (C + Omega G + f Cb) q' + (K + f Kb) q = 0, f = 1 + delta sin(Omega_ex t),
    over one period 2 pi / Omega_ex (the quickstart modulates every coefficient alike)."""
    model = pm.build_model(data)
    n = model.n
    Kb, Cb = np.zeros((n, n)), np.zeros((n, n))
    for b in model.bearings:
        K0, C0 = b.table.at(speed)
        Tb = model.journal_rows(b.node)
        Kb += Tb.T @ K0 @ Tb
        Cb += Tb.T @ C0 @ Tb
    Minv = np.linalg.inv(data["M"])
    K, C = data["K"], data["C"] + speed * data["G"]

    def rhs(t, z):
        Z = z.reshape(2 * n, 2 * n, order="F")
        f = 1.0 + delta * np.sin(wex * t)
        acc = -Minv @ ((K + f * Kb) @ Z[:n] + (C + f * Cb) @ Z[n:])
        return np.vstack([Z[n:], acc]).ravel(order="F")
    sol = solve_ivp(rhs, (0.0, 2 * np.pi / wex), np.eye(2 * n).ravel(order="F"),
                    method="DOP853", rtol=1e-10, atol=1e-12)
    Phi = sol.y[:, -1].reshape(2 * n, 2 * n, order="F")
    return np.max(np.abs(np.linalg.eigvals(Phi)))


def test_continuation_loses_stability_where_the_monodromy_radius_reaches_one(result, tmp_path):
    with h5py.File(result, "r") as f:
        b = f["run_up/branches/0"]
        stable = b["stable"][()].astype(bool)
        special = b["special_points"][()]
        threshold = float(f["run_up/threshold_speed"][0])
        assert f["run_up/threshold_kind"][0].decode() == "neimark-sacker"
        wex = float(b.attrs["excitation_frequency"])
        delta = float(b.attrs["delta"])
    # stable, then unstable from one point on: one stability change, located
    change = np.nonzero(stable[:-1] != stable[1:])[0]
    assert stable[0] and len(change) == 1
    ns = [s for s in special if s["kind"].decode() == "neimark-sacker"]
    assert len(ns) == 1 and 8000.0 < threshold < 14000.0
    case = load_case(QUICKSTART)
    spec = case.analysis("run_up")
    data = pm.model_data(RunContext(case, tmp_path, quiet=True), spec)
    radius = lambda s: monodromy_radius(data, s, wex, delta) - 1.0  # noqa: E731
    lo, hi = threshold - 100.0, threshold + 100.0
    assert radius(lo) < 0.0 < radius(hi)
    direct = brentq(radius, lo, hi, xtol=1e-6)
    assert threshold == pytest.approx(direct, rel=2e-6)
    assert ns[0]["parameter"] == pytest.approx(direct, rel=1e-3)


def test_the_run_writes_the_modal_and_bifurcation_plots(result):
    names = sorted(p.name for p in result.parent.glob("*.png"))
    assert names == sorted(f"quickstart_{k}.png" for k in (
        "modes_modeshapes", "modes_stability", "campbell_campbell", "campbell_stability",
        "run_up_branches", "run_up_multipliers"))
    for name in names:
        assert (result.parent / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bifurcation_plot_shows_the_branch_and_its_neimark_sacker_point(result, tmp_path,
                                                                        monkeypatch):
    figs = {}
    monkeypatch.setattr(periodic, "save", lambda fig, group, out_dir, kind:
                        figs.setdefault(kind, fig) and common.plot_path(group, out_dir, kind))
    monkeypatch.setattr(periodic, "finish", lambda fig, ax, group, out_dir, kind, *a, **k:
                        figs.setdefault(kind, fig) and common.plot_path(group, out_dir, kind))
    with h5py.File(result, "r") as f:
        plotting.plot_group(f["run_up"], tmp_path)
        b = f["run_up/branches/0"]
        speed, stable = b["parameter"][()], b["stable"][()].astype(bool)
        top = b["output_max"][:, 0] * 1e6
        mod = b["max_multiplier_modulus"][()]
        threshold = float(b.attrs["threshold_speed"])
    ax = figs["branches"].axes[0]
    filled = [ln for ln in ax.get_lines() if ln.get_marker() == "o"
              and ln.get_markerfacecolor() not in ("white", (1.0, 1.0, 1.0, 1.0))]
    np.testing.assert_allclose(filled[0].get_xdata(), speed[stable])
    np.testing.assert_allclose(filled[0].get_ydata(), top[stable])
    assert any(t.get_text().startswith("NS") for t in ax.texts)
    assert ax.get_xlabel() == "rotor speed [rad/s]"
    ax = figs["multipliers"].axes[0]
    curve = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == len(speed)][0]
    np.testing.assert_allclose(curve.get_ydata(), mod)
    # the largest multiplier crosses the unit circle at the threshold
    assert np.all(mod[speed < threshold - 1.0] < 1.0)
    assert np.all(mod[speed > threshold + 1.0] > 1.0)


def test_campbell_threshold_of_the_unexcited_rotor_is_near_the_branch_threshold(result):
    """Without excitation the threshold is where a mode's log decrement turns negative;
    the excitation (delta = 0.2 at Omega_ex = 450 rad/s) moves it by under 2 %."""
    with h5py.File(result, "r") as f:
        campbell = float(f["campbell/threshold_speed"][()])
        branch = float(f["run_up/threshold_speed"][0])
        dec = f["campbell/log_decrement"][()]
        speed = f["campbell/speed"][()]
    assert 0.0 < abs(branch - campbell) / campbell < 0.02
    j = np.nanargmin(dec[-1])                    # the mode unstable at the top speed
    assert dec[-1, j] < 0.0 < dec[0, j]
    k = np.searchsorted(speed, campbell)
    assert dec[k - 1, j] > 0.0 > dec[k, j]


def test_read_results_gives_the_analyses_as_objects(result, tmp_path):
    from gfb_casadi import read_results
    res = read_results(result)
    assert res.names == ["modes", "campbell", "run_up"]           # the case's order
    run_up, camp = res["run_up"], res["campbell"]
    assert type(run_up).__name__ == "Continuation" and type(camp).__name__ == "Campbell"
    with h5py.File(result, "r") as f:
        g = f["run_up/branches/0"]
        b = run_up.branches[0]
        np.testing.assert_array_equal(b.speed, g["parameter"][()])
        np.testing.assert_array_equal(b.stable, g["stable"][()].astype(bool))
        np.testing.assert_array_equal(b.output_max, g["output_max"][()])
        np.testing.assert_array_equal(b.multipliers, g["multipliers"][()])
        assert b.units("parameter") == "rad/s" and b.units("output_max") == "m"
        assert [sp.kind for sp in b.special_points] == ["neimark-sacker"]
        assert b.special_points[0].speed == g["special_points"][0]["parameter"]
        assert b.threshold_speed == float(f["run_up/threshold_speed"][0])
        tau, state = b.orbit(3)
        np.testing.assert_array_equal(state, g["orbits/state"][3])
        np.testing.assert_array_equal(camp.damped_frequency, f["campbell/damped_frequency"][()])
        np.testing.assert_array_equal(camp.critical_speeds, f["campbell/critical_speeds"][()])
        assert camp.units("damped_frequency") == "rad/s"
        assert camp.description("critical_speeds").startswith("speeds where")
    ax = b.plot()
    assert ax.get_xlabel() == "rotor speed [rad/s]"
    paths = run_up.plot(tmp_path)
    assert sorted(p.name for p in paths) == ["quickstart_run_up_branches.png",
                                             "quickstart_run_up_multipliers.png"]
    with pytest.raises(KeyError, match="no analysis 'nope'; it has modes, campbell, run_up"):
        res["nope"]
    bad = tmp_path / "bad.h5"
    with h5py.File(bad, "w") as f:
        f.attrs["format"] = "something else"
    with pytest.raises(ValueError, match="not a gfb_casadi result file"):
        read_results(bad)

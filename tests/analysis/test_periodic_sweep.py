"""Stability-map sweeps: a local Dask cluster gives the same branches as local processes
and as the serial run; the anti-resonance peak finder against a closed-form peak."""
import numpy as np
import pytest

from gfb_casadi.analysis.periodic.branch import branch_job
from gfb_casadi.analysis.periodic.map import anti_resonance
from gfb_casadi.analysis.sweep import make_executor, run_sweep

from test_periodic_linear_excited import point_mass_data


def jobs():
    data = point_mass_data()
    return [{"model": data, "form": "forced", "excitation_frequency": w, "delta": 0.3,
             "speed_range": [1000.0, 3000.0], "ds": 200.0, "ntst": 12, "ncol": 4,
             "outputs": ["bearing.b.x"], "name": "test_pm_sweep"}
            for w in (120.0, 150.0, 190.0)]


def summary(outcomes):
    assert all(o.success for o in outcomes), [o.error for o in outcomes]
    return np.array([[o.value["threshold"], o.value["branch"].parameter[-1],
                      len(o.value["branch"])] for o in outcomes])


def test_dask_equals_processes_equals_serial():
    distributed = pytest.importorskip("distributed")
    serial = summary(run_sweep(branch_job, jobs()))
    with make_executor(jobs=2) as ex:
        procs = summary(run_sweep(branch_job, jobs(), executor=ex))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with make_executor(scheduler=cluster.scheduler_address) as ex:
            dask = summary(run_sweep(branch_job, jobs(), executor=ex))
    assert np.all(np.isfinite(serial[:, 0]))
    np.testing.assert_allclose(procs, serial, rtol=1e-12)
    np.testing.assert_allclose(dask, serial, rtol=1e-12)


def test_failed_branch_is_reported_and_others_kept():
    bad = jobs()
    bad[1] = dict(bad[1], speed_range=[3000.0])        # malformed: raises in the job
    out = run_sweep(branch_job, bad)
    assert out[0].success and out[2].success and not out[1].success
    assert "speed_range" in out[1].traceback or "unpack" in out[1].error


def test_anti_resonance_of_a_parabolic_peak():
    # gain = g0 - a (w - w0)^2 on a grid not containing w0: vertex, height and the
    # half-height width 2 sqrt(g0 / (2 a)) are exact for samples on the parabola
    # (width by linear interpolation: exact only at the samples, so compare loosely).
    w0, g0, a, base = 437.0, 120.0, 0.004, 10000.0
    w = np.linspace(100.0, 1000.0, 91)
    th = base + np.maximum(g0 - a * (w - w0) ** 2, -50.0)
    r = anti_resonance(w, th, base)
    assert r["frequency"] == pytest.approx(w0, rel=1e-12)
    assert r["gain"] == pytest.approx(g0, rel=1e-12)
    assert r["width"] == pytest.approx(2 * np.sqrt(g0 / (2 * a)), rel=2e-3)
    assert r["band_low"] == pytest.approx(w0 - np.sqrt(g0 / a), abs=0.5)
    assert r["band_high"] == pytest.approx(w0 + np.sqrt(g0 / a), abs=0.5)


def test_a_map_with_gaps_stands_but_not_without_its_unexcited_branch_or_a_delta():
    import types
    from gfb_casadi.analysis.periodic.runner import _map_success
    ctx, spec = types.SimpleNamespace(log=lambda s: None), types.SimpleNamespace(name="m")
    attrs = {}
    group = types.SimpleNamespace(attrs=attrs)
    T, F = True, False
    assert _map_success(ctx, spec, [T, T, F, T, T, T, F], 2, group)     # gaps only
    assert attrs["failed_branches"] == 2
    assert not _map_success(ctx, spec, [F, T, T, T, T, T, T], 2, group)  # no unexcited
    assert not _map_success(ctx, spec, [T, T, T, T, F, F, F], 2, group)  # a delta empty

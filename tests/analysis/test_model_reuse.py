"""A process builds a map's model once (analysis/periodic/branch.py,
``model_and_problem``): the jobs after the first reuse it, and their results must be
those of a freshly built model, bit for bit; other data build another model."""
import numpy as np

from gfb_casadi.analysis.periodic import branch

from test_periodic_linear_excited import job, point_mass_data


def _arrays(result):
    b = result["branch"]
    return [b.parameter, b.multipliers, b.state, np.array([result["threshold"]])]


def test_a_reused_model_gives_the_fresh_models_results():
    data = point_mass_data()
    branch._BUILT.clear()
    first = job(data, "forced", 150.0, 0.3, 1000.0, 3000.0, 100.0)
    built = dict(branch._BUILT)
    again = job(data, "forced", 150.0, 0.3, 1000.0, 3000.0, 100.0)
    assert branch._BUILT == built and len(built) == 1          # reused, not rebuilt
    branch._BUILT.clear()
    fresh = job(data, "forced", 150.0, 0.3, 1000.0, 3000.0, 100.0)
    for a, b, c in zip(_arrays(first), _arrays(again), _arrays(fresh)):
        assert np.array_equal(a, b) and np.array_equal(a, c)
    other = point_mass_data()
    other["M"] = other["M"] * 1.01                              # another rotor
    m1, _ = branch.model_and_problem(data, "forced", "test_pm")
    m2, _ = branch.model_and_problem(other, "forced", "test_pm")
    assert m1 is not m2 and m1 is branch.model_and_problem(data, "forced", "test_pm")[0]


def test_the_case_location_precision_reaches_the_engine():
    """``locate_tol`` from the case (job args) sets the branch's; without it the linear
    model's default is 0 (|phi| <= 1e-11). The Neimark-Sacker threshold of the point-mass
    rotor, 1e-4 relative, stays within that of the exact one (within 1e-8 relative:
    test_periodic_linear_excited)."""
    from test_periodic_linear_excited import OMEGA_TH
    data = point_mass_data()
    exact = job(data, "forced", 150.0, 0.0, 1000.0, 3000.0, 100.0)
    args = {"model": data, "form": "forced", "excitation_frequency": 150.0, "delta": 0.0,
            "speed_range": [1000.0, 3000.0], "ds": 100.0, "ntst": 20, "ncol": 4,
            "outputs": ["bearing.b.x"], "name": "test_pm", "locate_tol": 1e-4}
    loose = branch.branch_job(args)
    assert exact["branch"].settings["locate_tol"] == 0.0
    assert loose["branch"].settings["locate_tol"] == 1e-4
    assert abs(exact["threshold"] - OMEGA_TH) < 1e-8 * OMEGA_TH
    assert abs(loose["threshold"] - OMEGA_TH) < 1e-4 * OMEGA_TH

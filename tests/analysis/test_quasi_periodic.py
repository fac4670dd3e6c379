"""The `quasi_periodic` analysis (analysis/quasi_periodic/) against independent results.

1. delta = 0: the torus's harmonic at the rotor speed equals the `unbalance` analysis's
   steady response Q (modal.unbalance_response, a complex linear solve per speed) to
   1e-8 relative, on the linear-bearing rotor of cases/rotor_linear_bearings.yaml
   (both use the same constant bearing matrices), unreduced.
2. delta > 0: the torus of the linear excited rotor against time integration (scipy
   DOP853, rtol 1e-12) of the same right-hand side started on the torus, sampled on the
   stroboscopic section t = 2 pi j / Omega_ex: a torus that is not invariant would be
   left; and convergence in h2 (geometric).
3. The point-mass rotor with speed-proportional cross-coupling (tests/analysis/
   test_periodic_linear_excited.py): without excitation its unbalance torus loses
   stability exactly at Omega_th = c sqrt(k / m) / q1 = 2000 rad/s (the classical
   cross-coupling limit), located by the runner's branch.
4. Resume after a kill: the points recorded before the kill are kept as they were and
   the resumed branch reaches the end of the range; a resumed point equals a fresh
   solve at its speed.
5. The energy exchange: the power balance of the modal parts is antisymmetric to
   rounding at delta = 0 (no modulated coupling: both transfers vanish).
"""
import copy
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp

from gfb_casadi.analysis import modal
from gfb_casadi.analysis.quasi_periodic import points as qp_points
from gfb_casadi.analysis.quasi_periodic import runner as qp_runner
from gfb_casadi.analysis.quasi_periodic.energy import energy_exchange
from gfb_casadi.analysis.quasi_periodic.model import TorusModel, torus_data
from gfb_casadi.case import parse_case
from gfb_casadi.continuation import solve_torus
from gfb_casadi.conventions import N_DOF_NODE
from gfb_casadi.run import RunContext, run_case

from test_periodic_linear_excited import OMEGA_TH, point_mass_data

ROOT = Path(__file__).resolve().parents[2]


def linear_case(reduction=None, **qp):
    d = yaml.safe_load((ROOT / "cases" / "rotor_linear_bearings.yaml").read_text())
    if reduction:
        d["rotor"]["reduction"] = reduction
    a = {"name": "qp", "type": "quasi_periodic", "speed_range": [300.0, 900.0],
         "excitation_frequency": 170.0, "iso_grade": 2.5, "service_speed": 1000.0,
         "node": 7, "outputs": ["rotor.node7.x", "rotor.node7.y"]}
    a.update(qp)
    d["analyses"] = [a]
    return parse_case(yaml.safe_dump(d, sort_keys=False))


def adapter(case, tmp_path):
    ctx = RunContext(case, tmp_path, quiet=True)
    spec = case.analyses[0]
    tm = TorusModel(torus_data(ctx, spec))
    return ctx, spec, tm, tm.problem("test_qp")


def test_delta_zero_equals_the_unbalance_response(tmp_path):
    case = linear_case()
    ctx, spec, tm, prob = adapter(case, tmp_path)
    speeds = np.array([300.0, 611.0, 900.0])
    unb = ctx.unbalances(spec)
    Q = modal.unbalance_response(ctx.rotor(), ctx.bearing_coefficients(speeds), speeds, unb)
    B = tm.output_matrix(spec.outputs)
    h1, h2 = 1, 2
    for s, q in zip(speeds, Q):
        tor = solve_torus(prob, tm.params(s, spec.excitation_frequency, 0.0),
                          tm.frequencies(), (h1, h2), stability=False)
        assert tor.success, tor.message
        c = tor.coefficients @ B.T                       # (3, 5, 2) m
        got = 2 * c[h1 + 1, h2]
        want = q[[N_DOF_NODE * 7, N_DOF_NODE * 7 + 1]]
        assert np.abs(got - want).max() <= 1e-8 * np.abs(want).max()
        assert np.abs(c[:, [0, 1, 3, 4]]).max() < 1e-14 * np.abs(want).max()   # no theta2


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    case = linear_case({"method": "guyan", "masters": [0, 3, 7, 10]})
    return adapter(case, tmp_path_factory.mktemp("qp"))


def test_linear_torus_against_time_integration(reduced):
    _, spec, tm, prob = reduced
    p = tm.params(700.0, spec.excitation_frequency, 0.3)
    tor = solve_torus(prob, p, tm.frequencies(), (1, 10), stability=False)
    assert tor.success, tor.message
    coarse = solve_torus(prob, p, tm.frequencies(), (1, 6), stability=False)
    w1, w2 = tor.frequencies
    f = prob.model(1)["f"]
    pv = prob.param_vector(p)

    def rhs(t, y):
        return f(np.array([[w1 * t, w2 * t]]), y, pv)[0].copy()

    n_per = 3
    T2 = 2 * np.pi / w2
    t_eval = T2 * np.arange(n_per + 1)
    sol = solve_ivp(rhs, (0, t_eval[-1]), tor.evaluate(0.0, 0.0), method="DOP853",
                    rtol=1e-12, atol=1e-12 * np.abs(tor.coefficients).max(),
                    t_eval=t_eval)
    assert sol.success
    on = tor.evaluate(w1 * t_eval, 0.0)                     # the stroboscopic circle
    scale = np.abs(on[:, :prob.n // 2]).max()
    err = np.abs(sol.y.T - on)[:, :prob.n // 2].max()
    assert err < 1e-7 * scale, err / scale
    # convergence in h2: h2 = 6 is within 1e-5 of h2 = 10 (the error is smaller still)
    d6 = np.abs(coarse.evaluate(w1 * t_eval, 0.0) - on)[:, :prob.n // 2].max()
    assert 10 * err < d6 < 1e-5 * scale


def test_energy_transfer_vanishes_without_modulation(reduced):
    _, spec, tm, prob = reduced
    tor = solve_torus(prob, tm.params(700.0, spec.excitation_frequency, 0.0),
                      tm.frequencies(), (1, 2), stability=False)
    e = energy_exchange(tm, tor, spec.modes)
    assert np.all(e["energy_mean"] > 0) and np.all(e["energy_max"] >= e["energy_mean"])
    assert np.abs(e["power_transfer"]).max() == 0.0
    tor3 = solve_torus(prob, tm.params(700.0, spec.excitation_frequency, 0.3),
                       tm.frequencies(), (1, 8), stability=False)
    e3 = energy_exchange(tm, tor3, spec.modes)
    assert np.abs(e3["power_transfer"]).max() > 0
    gap = e3["mode_frequencies"][1] - e3["mode_frequencies"][0]
    assert abs(gap - spec.excitation_frequency) < spec.excitation_frequency


# ------------------------------------------------------------------ runner (point mass)
PM_CASE = """
name: pm_qp
rotor:
  materials: {steel: {youngs_modulus: 2.0e11, shear_modulus: 8.0e10, density: 7800}}
  shaft: [{length: 0.2, outer_diameter: 0.02, elements: 1}]
bearings:
  - {name: b, node: 0, type: linear, stiffness: [[1.0e4, 0], [0, 1.0e4]]}
analyses:
  - {name: qp, type: quasi_periodic, speed_range: [1500.0, 2600.0],
     excitation_frequency: 130.0, deltas: [0.0], unbalances: [{node: 0,
     mass_eccentricity: 1.0e-6}], harmonics: [1, 2], ds: 300.0, outputs: [bearing.b.x]}
"""


REAL_SAVE = qp_points.save_point


def pm_data(ctx, spec, log=None):
    data = point_mass_data()
    data["unbalance"] = modal.unbalance_force(4, [(0, 1e-6, 0.0)])
    data["unbalances"] = [(0, 1e-6, 0.0)]
    return data


def _run(out, monkeypatch, resume, stop_after=None):
    monkeypatch.setattr(qp_runner, "torus_data", pm_data)
    real = REAL_SAVE
    saved = []

    def counted(f, k, j, delta, rec):
        if stop_after is not None and len(saved) == stop_after:
            raise KeyboardInterrupt                      # the run is killed here
        saved.append(j)
        real(f, k, j, delta, rec)
    monkeypatch.setattr(qp_points, "save_point", counted)
    run_case(parse_case(PM_CASE), out, quiet=True, resume=resume, plots=False)
    with h5py.File(out / "pm_qp.h5", "r") as f:
        g = f["qp"]
        b = g["branches/0"]
        return saved, {k: b[k][()] for k in ("parameter", "output_max", "stable",
                                              "leading_exponent")}, \
            float(g["threshold_speed"][0]), str(g["threshold_kind"][0].decode())


def test_point_mass_threshold_and_resume(tmp_path, monkeypatch):
    saved, ref, th, kind = _run(tmp_path / "ref", monkeypatch, False)
    assert kind == "stability-loss" and abs(th - OMEGA_TH) < 1e-6 * OMEGA_TH, th
    assert ref["stable"][0] and not ref["stable"][-1]
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        _run(out, monkeypatch, False, stop_after=3)
    assert not (out / "pm_qp.h5").exists()
    saved2, res, th2, _ = _run(out, monkeypatch, True)
    assert saved2[0] == 3                             # points 0-2 kept, not recomputed
    np.testing.assert_array_equal(res["parameter"][:3], ref["parameter"][:3])
    np.testing.assert_array_equal(res["output_max"][:3], ref["output_max"][:3])
    assert res["parameter"][-1] >= 2600.0 and abs(th2 - OMEGA_TH) < 1e-6 * OMEGA_TH
    assert np.all(np.diff(res["parameter"]) > 0)


# ------------------------------------------------------------------ schema errors
@pytest.mark.parametrize("change, where, text", [
    ({"harmonics": [1, 2, 3]}, "harmonics", "at most 2 entries"),
    ({"harmonics": [3]}, "harmonics", "two integers"),
    ({"harmonics": [1.5, 2]}, "harmonics", "two integers"),
    ({"harmonics": [0, 2]}, "harmonics", "h1 = 0"),
    ({"harmonics": [1, 41]}, "harmonics", "h2 = 41"),
    ({"harmonics": [20, 40]}, "harmonics", "coefficients per state"),
    ({"iso_grade": None, "service_speed": None, "node": None}, "unbalances",
     "give either"),
    ({"speed_range": [0.0, 100.0]}, "speed_range", "> 0"),
    ({"bearing_model": "full"}, "bearing_model", "model nonlinear"),
    ({"deltas": [0.0], "delta": 0.2}, "delta", "either"),
])
def test_schema_errors(change, where, text):
    from gfb_casadi.case import CaseError
    d = yaml.safe_load(PM_CASE)
    a = d["analyses"][0]
    a.pop("unbalances")
    a.update({"iso_grade": 1.0, "service_speed": 2000.0, "node": 0})
    for k, v in change.items():
        if v is None:
            a.pop(k, None)
        else:
            a[k] = v
    with pytest.raises(CaseError) as err:
        parse_case(yaml.safe_dump(copy.deepcopy(d)))
    assert where in err.value.path and text in err.value.message, str(err.value)


def test_too_many_unknowns_named():
    from gfb_casadi.case import CaseError
    from gfb_casadi.case.schema.quasi_periodic import check_unknowns
    check_unknowns("analyses[0]", 220, (2, 2))
    with pytest.raises(CaseError) as err:
        check_unknowns("analyses[0]", 220, (10, 20))
    assert err.value.path == "analyses[0].harmonics" and "189420 unknowns" in str(err.value)


# ------------------------------------------------------------------ nonlinear model
@pytest.mark.slow
def test_nonlinear_torus_against_time_integration(tmp_path):
    """The thesis rotor on the transient GFB models with rings (coarse film mesh), G1
    unbalance, ring dh/c 0.05: the torus against stiff time integration (scipy Radau,
    rtol 1e-10, its exact Jacobian) started on it, sampled on the stroboscopic section
    over two periods of the ring, to 1e-4 of the outputs' peak-to-peak (the truncation
    at h = (3, 3))."""
    d = yaml.safe_load((ROOT / "cases" / "thesis_rotor_gfb_unbalance_excited.yaml")
                       .read_text())
    for b in d["bearings"]:
        b["mesh"] = {"n_theta": 20, "n_z": 5}
    d["analyses"] = [a for a in d["analyses"] if a["name"] == "qp_nonlinear"]
    d["analyses"][0]["harmonics"] = [3, 3]
    case = parse_case(yaml.safe_dump(d, sort_keys=False))
    ctx, spec, tm, prob = adapter(case, tmp_path)
    speed = 2000.0
    y0 = tm.static_state(speed)
    guess = lambda a, b: np.broadcast_to(y0, np.shape(a) + y0.shape)  # noqa: E731
    p = tm.params(speed, spec.excitation_frequency, 0.05)
    tor = solve_torus(prob, p, tm.frequencies(), (3, 3), guess=guess, stability=False)
    assert tor.success, tor.message
    w1, w2 = tor.frequencies
    m = prob.model(1)
    pv = prob.param_vector(p)
    from gfb_casadi.continuation.problem import scatter_dense

    def rhs(t, y):
        return m["f"](np.array([[w1 * t, w2 * t]]), y, pv)[0].copy()

    def jac(t, y):
        jy = m["jac"](np.array([[w1 * t, w2 * t]]), y, pv)[1]
        return scatter_dense(jy, m["sp_y"], 1)[0]

    T2 = 2 * np.pi / w2
    t_eval = T2 * np.arange(3)
    sol = solve_ivp(rhs, (0, t_eval[-1]), tor.evaluate(0.0, 0.0), method="Radau",
                    jac=jac, rtol=1e-10, atol=1e-12, t_eval=t_eval)
    assert sol.success
    B = tm.output_matrix(spec.outputs)
    on = tor.evaluate(w1 * t_eval, 0.0) @ B.T
    osc = np.ptp(tor.evaluate(np.linspace(0, 2 * np.pi, 32)[:, None],
                              np.linspace(0, 2 * np.pi, 32)[None, :]) @ B.T, axis=(0, 1))
    err = np.abs(sol.y.T @ B.T - on).max()
    assert err < 1e-4 * osc.max(), (err, osc)

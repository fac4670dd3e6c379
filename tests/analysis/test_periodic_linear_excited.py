"""Linear parametrically excited rotor (thesis 2.5.1-2.5.5): forced vs oscillator form,
engine thresholds vs exact and independent results.

1. A point-mass rotor on an isotropic bearing with speed-proportional cross-coupled
   stiffness q = q1 Omega and damping c (no excitation): the forward mode
   m lam^2 + c lam + k - i q = 0 reaches the imaginary axis at lam = i sqrt(k/m) when
   q = c sqrt(k/m), so the threshold is exactly Omega_th = c sqrt(k/m) / q1
   (the classical cross-coupling stability limit, e.g. Vance, Zeidan, Murphy,
   "Machinery Vibration and Rotordynamics", Wiley 2010, sec. 5.3).
2. The same rotor with all coefficients modulated by (1 + delta sin(Omega_ex t)): the
   threshold from the forced form, from the oscillator form (2.5.2), and from the
   monodromy matrix by direct high-accuracy integration (scipy DOP853) agree.
3. The thesis rotor (Guyan, two GFBs, coefficient B-splines): forced and oscillator forms
   give the same threshold with excitation, and without it the threshold equals the
   speed where the linear system's eigenvalues cross the imaginary axis.
"""
import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from gfb_casadi.analysis.periodic import model as pm
from gfb_casadi.analysis.periodic.branch import branch_job
from gfb_casadi.models.bearings.coefficients import CoefficientTable

MASS, K_B, C_B, Q1 = 1.0, 1.0e4, 2.0, 0.1        # kg, N/m, N s/m, N/m per rad/s
OMEGA_TH = C_B * np.sqrt(K_B / MASS) / Q1         # 2000 rad/s


def point_mass_data():
    """model_data-style dict: node 0 with (x, y, phi_x, phi_y); bearing at node 0 with
    K = [[k, q], [-q, k]], q = Q1 Omega (a 2-speed table: linear interpolation, exact)."""
    speeds = np.array([0.0, 5000.0])
    K = np.array([[[K_B, Q1 * s], [-Q1 * s, K_B]] for s in speeds])
    C = np.array([C_B * np.eye(2)] * 2)
    M = np.diag([MASS, MASS, 1e-3, 1e-3])
    Kr = np.diag([0.0, 0.0, 10.0, 10.0])
    Cr = np.diag([0.0, 0.0, 1e-2, 1e-2])
    mod = {"delta_k": np.ones((2, 2)), "delta_c": np.ones((2, 2)),
           "phase_k": np.zeros((2, 2)), "phase_c": np.zeros((2, 2))}
    return {"M": M, "K": Kr, "C": Cr, "G": np.zeros((4, 4)), "T": None, "master_dofs": None,
            "static_load": np.array([0.0, -9.81 * MASS, 0.0, 0.0]),
            "bearings": [{"name": "b", "node": 0, "table": CoefficientTable(speeds, K, C),
                          "modulation": mod}],
            "length_scale": 1e-5, "time_scale": 1e-2}


def job(data, form, wex, delta, lo, hi, ds, output="bearing.b.x"):
    return branch_job({"model": data, "form": form, "excitation_frequency": wex,
                       "delta": delta, "speed_range": [lo, hi], "ds": ds, "ntst": 20,
                       "ncol": 4, "outputs": [output], "name": "test_pm"})


def direct_radius(speed, wex, delta):
    """Spectral radius of the monodromy matrix of the homogeneous (x, y) equations."""
    def rhs(t, z):
        Z = z.reshape(4, 4, order="F")
        f = 1 + delta * np.sin(wex * t)
        K = np.array([[K_B, Q1 * speed], [-Q1 * speed, K_B]]) * f
        acc = -(K @ Z[:2] + C_B * f * Z[2:]) / MASS
        return np.vstack([Z[2:], acc]).ravel(order="F")
    sol = solve_ivp(rhs, (0, 2 * np.pi / wex), np.eye(4).ravel(order="F"),
                    method="DOP853", rtol=1e-11, atol=1e-13)
    return np.max(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(4, 4, order="F"))))


def test_unexcited_threshold_exact():
    r = job(point_mass_data(), "forced", 150.0, 0.0, 1000.0, 3000.0, 100.0)
    assert r["success"] and r["threshold_kind"] == "neimark-sacker"
    assert r["threshold"] == pytest.approx(OMEGA_TH, rel=1e-6)


def test_excited_threshold_forced_oscillator_direct():
    wex, delta = 150.0, 0.3
    data = point_mass_data()
    forced = job(data, "forced", wex, delta, 1000.0, 3000.0, 100.0)
    osc = job(data, "oscillator", wex, delta, 1000.0, 3000.0, 100.0)
    direct = brentq(lambda s: direct_radius(s, wex, delta) - 1.0, 1000.0, 3000.0,
                    xtol=1e-8)
    # the modulation moves the threshold measurably (so the check is not trivial) ...
    assert abs(direct - OMEGA_TH) > 5.0
    assert forced["threshold_kind"] == osc["threshold_kind"] == "neimark-sacker"
    assert forced["threshold"] == pytest.approx(direct, rel=1e-6)
    assert osc["threshold"] == pytest.approx(forced["threshold"], rel=1e-7)
    # ... and the orbits agree: max/min of x at matching speeds (both forms sample
    # the branch at their own points; compare at the common first point)
    assert osc["output_max"][0] == pytest.approx(forced["output_max"][0], rel=1e-7)
    assert osc["output_min"][0] == pytest.approx(forced["output_min"][0], rel=1e-7)


@pytest.fixture(scope="module")
def thesis_data(tmp_path_factory):
    from gfb_casadi.case import load_case
    from gfb_casadi.run import RunContext
    from pathlib import Path
    case = load_case(Path(__file__).parents[2] / "cases" / "thesis_stability_fig431.yaml")
    ctx = RunContext(case, tmp_path_factory.mktemp("pm"), quiet=True)
    spec = dataclasses.replace(case.analysis("branches_d02"), speed_range=(9500.0, 12000.0),
                               table_points=6)
    return pm.model_data(ctx, spec)


def eigen_threshold(data):
    """Speed where the unexcited linear system's rightmost eigenvalue crosses zero."""
    model = pm.build_model(data)
    n = model.n
    Minv = np.linalg.inv(data["M"])

    def growth(speed):
        Kb, Cb = np.zeros((n, n)), np.zeros((n, n))
        for b in model.bearings:
            K0, C0 = b.table.at(speed)
            Tb = model.journal_rows(b.node)
            Kb += Tb.T @ K0 @ Tb
            Cb += Tb.T @ C0 @ Tb
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-Minv @ (data["K"] + Kb), -Minv @ (data["C"] + speed * data["G"] + Cb)]])
        return np.max(np.linalg.eigvals(A).real)
    return brentq(growth, 9500.0, 12000.0, xtol=1e-9)


def test_thesis_rotor_forms_agree(thesis_data):
    run = lambda form, delta: job(thesis_data, form, 450.0, delta, 9500.0, 12000.0,  # noqa
                                  200.0, "bearing.gfb1.x")
    base = run("forced", 0.0)
    assert base["threshold"] == pytest.approx(eigen_threshold(thesis_data), rel=1e-6)
    forced, osc = run("forced", 0.3), run("oscillator", 0.3)
    assert forced["threshold_kind"] == osc["threshold_kind"] == "neimark-sacker"
    assert osc["threshold"] == pytest.approx(forced["threshold"], rel=1e-6)
    # excitation near the difference of natural frequencies raises the threshold
    assert forced["threshold"] > base["threshold"] + 50.0

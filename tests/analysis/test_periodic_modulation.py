"""Per-coefficient modulation from ``coefficients_excited`` results: the model's bearing
matrices over the excitation period reproduce ``mean + |mean| delta sin(Omega_ex t + psi)``
of that layout exactly, negative coefficients included."""
import casadi as ca
import h5py
import numpy as np

from gfb_casadi.analysis.periodic import model as pm
from gfb_casadi.models.excitation import CoefficientModulation
from gfb_casadi.case import ModulationSource
from gfb_casadi.models.bearings.coefficients import CoefficientTable
from gfb_casadi.models.linear_excited import ExcitedBearing, LinearExcitedRotor


def test_modulation_from_results_layout(tmp_path):
    rng = np.random.default_rng(3)
    mean_k = np.array([[5.0e5, -2.5e5], [-2.6e5, 1.2e6]])
    mean_c = np.array([[150.0, -40.0], [90.0, 350.0]])
    ratio = rng.uniform(0.1, 0.4, (2, 2, 2))
    phase = rng.uniform(-np.pi, np.pi, (2, 2, 2))
    with h5py.File(tmp_path / "r.h5", "w") as f:
        g = f.create_group("exc")
        g["speed"] = [5000.0, 10000.0]
        g["excitation_frequency"] = [300.0, 450.0, 600.0]
        for name, mean, r, ph in (("stiffness", mean_k, ratio[0], phase[0]),
                                  ("damping", mean_c, ratio[1], phase[1])):
            shape = (2, 3, 2, 2)
            g[f"{name}_mean"] = np.broadcast_to(mean, shape)
            g[f"{name}_amplitude_ratio"] = np.broadcast_to(r, shape)
            g[f"{name}_phase"] = np.broadcast_to(ph, shape)
        mod = pm.modulation_from_results(f["exc"], ModulationSource("exc", 9000.0, 460.0))
    table = CoefficientTable([0.0], mean_k, mean_c)
    rotor = type("R", (), {"M": np.eye(4), "K": np.zeros((4, 4)), "C": np.zeros((4, 4)),
                           "G": np.zeros((4, 4))})()
    model = LinearExcitedRotor(rotor, [ExcitedBearing("b", 0, table,
                                                      CoefficientModulation(**mod))])
    s, c = ca.SX.sym("s"), ca.SX.sym("c")
    Kb, Cb = model._bearing_matrices(ca.SX(1000.0), s, c, 1.0)
    fun = ca.Function("kb", [s, c], [Kb[:2, :2], Cb[:2, :2]])
    for wt in np.linspace(0, 2 * np.pi, 7):
        k, cc = (np.array(v) for v in fun(np.sin(wt), np.cos(wt)))
        np.testing.assert_allclose(
            k, mean_k + np.abs(mean_k) * ratio[0] * np.sin(wt + phase[0]), rtol=1e-13)
        np.testing.assert_allclose(
            cc, mean_c + np.abs(mean_c) * ratio[1] * np.sin(wt + phase[1]), rtol=1e-13)

"""Two-parameter continuation of the stability boundary in (Omega_ex, Omega) against the
monodromy matrix by direct high-accuracy integration (independent of collocation), on
the point-mass rotor with cross-coupled, parametrically excited bearing coefficients."""
import numpy as np
import pytest

from gfb_casadi.analysis.periodic import model as pm
from gfb_casadi.analysis.periodic.boundary import trace_boundary

from test_periodic_linear_excited import direct_radius, job, point_mass_data


def test_boundary_points_have_unit_spectral_radius():
    data = point_mass_data()
    model = pm.build_model(data)
    prob = pm.problem(model, "forced", "test_pm")
    start = job(data, "forced", 150.0, 0.3, 1000.0, 3000.0, 100.0)["threshold"]
    curve = trace_boundary(prob, model, "forced", (150.0, start), 0.3, ds=10.0,
                           max_steps=6, ntst=20, ncol=4)
    assert len(curve.speed) == 7 and curve.excitation_frequency[-1] > 165.0
    # the boundary bends down towards the principal parametric resonance (2 omega_n = 200)
    assert np.all(np.diff(curve.speed) < 0)
    assert np.all((curve.angle > 0.1) & (curve.angle < np.pi - 0.1))   # Neimark-Sacker
    for k in (0, 3, 6):
        rho = direct_radius(curve.speed[k], curve.excitation_frequency[k], 0.3)
        assert rho == pytest.approx(1.0, abs=1e-9)

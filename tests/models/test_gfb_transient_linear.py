"""Transient model (nonlinear approach) against the linear approach's static solution and
perturbation coefficients (models/foil_bearing.py) on the same mesh and model choices:
full 2-D model, half grid with symmetry (n_z = 6) = whole-length grid (n_z = 12), the same
foil model (local stripes, thesis 2.2, or the axial mean of thesis 2.1.7), Couette scheme
and clamp width."""
import numpy as np
import casadi as ca
import pytest
from scipy.integrate import solve_ivp

from gfb_casadi.models.bearings.foil.static import FoilBearing
from gfb_casadi.models.bearings.foil.transient import TransientGFB

GEOM = dict(radius=0.015, length=0.03, clearance=31.06e-6, foil_start_angle=np.pi / 2,
            ambient_pressure=1e5, viscosity=1.8e-5, loss_factor=0.1)
N_THETA, N_Z = 24, 12


def pair(compliance, couette="central", foil="local"):
    lin = FoilBearing(**GEOM, compliance=compliance, n_theta=N_THETA, n_z=N_Z, couette=couette,
                      clamp_width=1e-3, foil_model={"local": "local", "mean": "axial_mean"}[foil])
    tr = TransientGFB(**GEOM, compliance=compliance, n_theta=N_THETA, n_z=N_Z // 2,
                      model="full", foil_model=foil, couette=couette, clamp_width=1e-3)
    return lin, tr


def upper_half(tr, s):
    """(n_theta+1, n_z/2+1) pressure field of the transient state on z in [0, 1/2]."""
    p = np.ones((N_THETA + 1, N_Z // 2 + 1))
    p[1:-1, :-1] = s[:tr.n_pressure].reshape(N_THETA - 1, N_Z // 2)
    return p


@pytest.mark.parametrize("compliance,couette,foil", [(0.0, "central", "local"),
                                                     (1.0, "central", "local"),
                                                     (1.0, "upwind", "local"),
                                                     (1.0, "central", "mean")])
def test_transient_model_settles_on_linear_approach_static_solution(compliance, couette, foil):
    """Fixed journal at the linear approach's equilibrium (W_bar = 0.5, Lambda = 1);
    integrate the transient model from ambient pressure with BDF."""
    lin, tr = pair(compliance, couette, foil)
    st = lin.static(0.5, 1.0)
    assert st.success
    jv = [*st.journal, 0.0, 0.0]
    cf = tr.foil_damping(1.0) if compliance else 1.0
    s = ca.SX.sym("s", tr.n_state)
    rate, _ = tr.function(s, jv, 1.0, cf)
    f = ca.Function("f", [s], [rate])
    jac = ca.Function("J", [s], [ca.jacobian(rate, s)])
    sol = solve_ivp(lambda t, y: f(y).full().ravel(), (0, 300.0), tr.rest_state(), method="BDF",
                    jac=lambda t, y: jac(y).sparse(), rtol=1e-8, atol=1e-10)
    assert sol.success
    sT = sol.y[:, -1]
    assert np.max(np.abs(upper_half(tr, sT) - st.pressure[:, N_Z // 2:])) < 1e-6
    # load: both models leave the ambient boundary nodes out of the force integrand
    F = tr.function(sT, jv, 1.0, cf)[1].full().ravel() * tr.length / tr.radius
    assert F == pytest.approx(st.forces, abs=1e-6)


@pytest.mark.parametrize("compliance,foil", [(0.0, "local"), (1.0, "local"), (1.0, "mean")])
def test_coefficients_from_linearised_transient_model_equal_perturbation_coefficients(compliance, foil):
    """Z(i nu) = C (i nu I - A)^-1 B + D at nu = gamma Omega against the linear approach's
    complex perturbation solution (thesis 2.2.26-2.2.43), whirl ratios 0.25 to 2: one
    foil model in both, the viscous c_f = eta k_f / Omega of the transient model (its
    default, synchronous), impedance k_f (1 + i eta gamma) in the perturbation."""
    lin, tr = pair(compliance, foil=foil)
    for gamma in (0.25, 0.5, 1.0, 2.0):
        co = lin.coefficients(0.5, 1.0, whirl_ratio=gamma)
        s0, _, ok = tr.steady_state(co.static.journal, 1.0)
        assert ok and co.success
        nu = gamma * 1.0
        cf = tr.foil_damping(1.0) if compliance else 1.0           # at Omega_bar = 1
        H = tr.impedance(s0, [*co.static.journal, 0, 0], 1.0, cf, nu)
        K = -H.real * tr.length / tr.radius                          # K c / (p0 R^2)
        C = -H.imag / gamma * tr.length / tr.radius                  # C c Omega / (p0 R^2)
        assert np.allclose(K, co.K, rtol=1e-6, atol=1e-8)
        assert np.allclose(C, co.C, rtol=1e-6, atol=1e-8)

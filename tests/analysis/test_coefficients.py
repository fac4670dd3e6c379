"""Coefficient tables: the one K, C type over speed (models/bearings/coefficients.py), a
foil bearing's table from the case (case/build.py), and the HDF5 layout of the
coefficient analyses (analysis/coefficients.py)."""
from types import SimpleNamespace as NS

import casadi as ca
import h5py

from gfb_casadi import nexus
import numpy as np
import pytest

from gfb_casadi.analysis import coefficients as co
from gfb_casadi.case import FoilModelOptions, build
from gfb_casadi.models.bearings.coefficients import CoefficientTable
from gfb_casadi.models.bearings.foil.static import FoilBearing

R, L, C, CHI, P0 = 0.015, 0.03, 31.06e-6, np.pi / 2, 1e5


def spec(n_theta=24, n_z=8, ring=True, **foil):
    foil = foil or dict(compliance=1.0, bump_stiffness=None, loss_factor=0.1)
    return NS(name="gfb1", type="foil", node=None,
              geometry=NS(radius=R, length=L, clearance=C, foil_start_angle=CHI),
              gas=NS(ambient_pressure=P0, viscosity=1.8e-5), foil=NS(**foil),
              mesh=NS(n_theta=n_theta, n_z=n_z),
              model=FoilModelOptions(),     # the case schema's defaults
              ring=NS(inner_radius=0.02, outer_radius=0.025, width=0.03,
                      youngs_modulus=2.1e11, poisson_ratio=0.3) if ring else None)


class Ctx:
    def __init__(self, b):
        self._b, self.lines = b, []

    def bearing(self, name):
        return self._b

    def log(self, msg):
        self.lines.append(msg)


def test_bump_stiffness_gives_the_same_compliance():
    """alpha_f = p0 / (k_f c): k_f = p0 / c is alpha_f = 1."""
    s = spec(compliance=None, bump_stiffness=P0 / C, loss_factor=0.1)
    assert abs(build.compliance_of(s) - 1.0) < 1e-12


def test_interpolant_reproduces_nodes_cubics_and_holds_outside():
    """A cubic B-spline interpolant reproduces its nodes and (away from the ends) a cubic
    polynomial; outside the range the coefficients are held at the end values."""
    sp = np.linspace(100.0, 1000.0, 10)
    f = lambda w: 1e5 * (1 + (w / 1000) ** 3)
    K = np.stack([np.array([[1.0, -2.0], [3.0, 4.0]]) * f(w) for w in sp])
    Cm = np.stack([np.array([[5.0, 6.0], [-7.0, 8.0]]) * f(w) / 1e3 for w in sp])
    table = CoefficientTable(sp, K, Cm, "bspline")
    for i in (0, 4, 9):
        Ki, Ci = table.at(sp[i])
        assert np.allclose(Ki, K[i], rtol=1e-12)
        assert np.allclose(Ci, Cm[i], rtol=1e-12)
    Km, _ = table.at(550.0)
    assert np.allclose(Km, np.array([[1.0, -2.0], [3.0, 4.0]]) * f(550.0), rtol=1e-3)
    Klo, _ = table.at(10.0)
    assert np.allclose(Klo, K[0])
    s = ca.SX.sym("s")                  # the CasADi form is the same
    fun = ca.Function("f", [s], list(table.symbolic(s)))
    assert np.allclose(np.array(fun(550.0)[0]), Km, rtol=1e-14)


def test_linear_table_interpolates_linearly_and_holds_outside():
    K = np.array([[[1.0e6, 0], [0, 2.0e6]], [[3.0e6, 1.0e5], [0, 4.0e6]]])
    table = CoefficientTable([100.0, 300.0], K, np.zeros((2, 2, 2)), "linear")
    np.testing.assert_allclose(table.at(200.0)[0], [[2.0e6, 0.5e5], [0, 3.0e6]])
    np.testing.assert_allclose(table.at(0.0)[0], K[0])
    np.testing.assert_allclose(table.at(1e4)[0], K[1])
    s = ca.SX.sym("s")
    fun = ca.Function("f", [s], list(table.symbolic(s)))
    for w in (0.0, 150.0, 260.0, 1e4):
        np.testing.assert_allclose(np.array(fun(w)[0]), table.at(w)[0], rtol=1e-15)
    with pytest.raises(ValueError, match="ascending"):
        CoefficientTable([300.0, 100.0], K, K)
    with pytest.raises(ValueError, match="non-finite"):
        CoefficientTable([100.0, 300.0], K * np.nan, K)


def test_foil_table_matches_the_model_in_si():
    """At a tabulated speed the interpolant equals the model's coefficients converted by
    K = K_bar p0 R^2 / c and C = C_bar p0 R^2 / (c Omega) (2.2.42)-(2.2.43)."""
    s = spec()
    b = build.foil_bearing(s)
    W = 0.5 * P0 * R ** 2                     # W_bar = 0.5, 11.25 N
    speeds = np.array([0.0, 4000.0, 6000.0, 8000.0, 12000.0])
    table = build.foil_table(s, W, speeds)
    w = 6000.0
    ref = b.coefficients(0.5, b.bearing_number(w))
    K, Cd = table.at(w)
    assert np.allclose(K, ref.K * P0 * R ** 2 / C, rtol=1e-8)
    assert np.allclose(Cd, ref.C * P0 * R ** 2 / (C * w), rtol=1e-8)
    K0, _ = table.at(0.0)                     # below the table: held at the lowest speed
    assert np.allclose(K0, table.at(4000.0)[0])


def test_run_coefficients_writes_the_table_layout():
    """The documented layout; the stored values are the model's own."""
    s = spec()
    a = NS(name="coeffs", type="coefficients", bearing="gfb1", load=0.5, load_newton=None,
           bearing_numbers=(1.0, 2.0), speeds=None, compliances=(0.0, 1.0), whirl_ratio=1.0)
    with h5py.File("mem.h5", "w", driver="core", backing_store=False) as h5:
        g = h5.create_group("coeffs")
        assert co.run_coefficients(Ctx(s), a, g)
        assert g["stiffness"].shape == (2, 2, 2, 2) and g["eccentricity"].shape == (2, 2)
        assert nexus.dims_of(g["stiffness"])[:2] == ["compliance", "bearing_number"]
        for name in ("compliance", "bearing_number", "speed", "attitude_angle", "converged",
                     "damping", "stiffness_si", "damping_si"):
            assert "units" in g[name].attrs and "description" in g[name].attrs
        b = FoilBearing(R, L, C, CHI, P0, 1.8e-5, 0.0, 0.1, 24, 8, clamp_width=5e-4)
        ref = b.coefficients(0.5, 2.0)
        assert np.allclose(g["stiffness"][0, 1], ref.K, rtol=1e-7)
        assert np.allclose(g["damping"][0, 1], ref.C, rtol=1e-7)
        assert abs(g["eccentricity"][0, 1] - ref.static.eccentricity) < 1e-8
        assert np.allclose(g["damping_si"][0, 1],
                           ref.C * P0 * R ** 2 / (C * g["speed"][1]), rtol=1e-7)


def test_run_coefficients_excited_layout_and_harmonics():
    """Stored mean / amplitude ratio / phase equal a direct first-harmonic fit of the stored
    samples (least squares on 1, sin, cos, exact for a uniform phase grid)."""
    s = spec()
    a = NS(name="exc", type="coefficients_excited", bearing="gfb1", load=0.5, load_newton=None,
           bearing_numbers=(1.0,), speeds=None, excitation_frequencies=(1000.0,),
           dh_over_clearance=0.05, n_phase=6, whirl_ratio=1.0)
    with h5py.File("mem2.h5", "w", driver="core", backing_store=False) as h5:
        g = h5.create_group("exc")
        assert co.run_coefficients_excited(Ctx(s), a, g)
        K = g["stiffness"][0, 0]                      # (n_phase, 2, 2)
        phi = g["phase"][:]
        A = np.column_stack([np.ones_like(phi), np.sin(phi), np.cos(phi)])
        coef = np.linalg.lstsq(A, K.reshape(6, 4), rcond=None)[0]
        mean, amp = coef[0], np.hypot(coef[1], coef[2])
        psi = np.arctan2(coef[2], coef[1])
        assert np.allclose(g["stiffness_mean"][0, 0].ravel(), mean, rtol=1e-9)
        assert np.allclose(g["stiffness_amplitude_ratio"][0, 0].ravel(), amp / np.abs(mean),
                           rtol=1e-6)
        dpsi = np.angle(np.exp(1j * (g["stiffness_phase"][0, 0].ravel() - psi)))
        assert np.all(np.abs(dpsi) < 1e-6)
        assert g["stiffness_amplitude_ratio"][0, 0].max() > 1e-4     # the ring does act


def test_excited_needs_a_ring():
    a = NS(name="exc", type="coefficients_excited", bearing="gfb1", load=0.5, load_newton=None,
           bearing_numbers=(1.0,), speeds=None, excitation_frequencies=(1000.0,),
           dh_over_clearance=0.005, n_phase=6, whirl_ratio=1.0)
    with h5py.File("mem3.h5", "w", driver="core", backing_store=False) as h5:
        with pytest.raises(ValueError, match="ring"):
            co.run_coefficients_excited(Ctx(spec(ring=False)), a, h5.create_group("exc"))

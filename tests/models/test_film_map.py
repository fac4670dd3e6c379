"""The full film model mapped over its columns (film_map.py) and the rotor-bearing system
built on it (mapped_system.py) against the flat SX graph of the same equations: values
to rounding, identical Jacobian sparsity, and the Jacobian against finite differences."""
import itertools

import casadi as ca
import numpy as np
import pytest

from gfb_casadi.models.bearings.foil.film_map import MappedFilm, mapped_film
from gfb_casadi.models.bearings.foil.ring import Ring
from gfb_casadi.models.bearings.foil.transient import TransientGFB
from gfb_casadi.models.rotor import Disk, Material, ShaftSection, assemble_rotor
from gfb_casadi.models.system import FoilBearing, LinearBearing, RotorBearingSystem, Unbalance

VARIANTS = list(itertools.product(["mean", "local"], [1.0, 0.0], [False, True],
                                  ["central", "upwind"], ["discard", "integrate"]))


def bearing(**kw):
    args = dict(radius=0.015, length=0.03, clearance=30e-6, foil_start_angle=1.5,
                ambient_pressure=1e5, viscosity=1.8e-5, n_theta=7, n_z=3, model="full")
    args.update(kw)
    return TransientGFB(**args)


def inputs(m, moved, rng):
    """Numeric inputs (state, journal, omega_bar, cf_bar[, base, base_rate])."""
    vals = [m.rest_state() + 0.3 * rng.standard_normal(m.n_state), [0.2, -0.3, 0.05, -0.02],
            3.0, 0.7]
    if moved:
        vals += [0.05 * rng.standard_normal(m.n_theta + 1), 0.1 * rng.standard_normal(m.n_theta + 1)]
    return vals


def flat_reference(m, moved):
    """The flat graph's (rate, force, d(rate, force)/d(all inputs))."""
    ref = m.function_with_base if moved else m.function
    ins = [ca.SX.sym(ref.name_in(i), ref.sparsity_in(i)) for i in range(ref.n_in())]
    rate, force = ref(*ins)
    out = ca.vertcat(rate, force)
    return ca.Function("ref", ins, [rate, force, ca.jacobian(out, ca.vertcat(*ins))])


def relative(a, b):
    a, b = np.asarray(ca.DM(a).full()), np.asarray(ca.DM(b).full())
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


@pytest.mark.parametrize("foil,compliance,moved,couette,subambient", VARIANTS)
def test_mapped_film_equals_the_flat_graph(foil, compliance, moved, couette, subambient):
    m = bearing(foil_model=foil, compliance=compliance, couette=couette,
                subambient_forces=subambient)
    film = MappedFilm(m, moved)
    vals = inputs(m, moved, np.random.default_rng(3))
    ref = flat_reference(m, moved)(*vals)
    rate, force = film.function(*vals)
    rate_j, force_j, jac = film.jacobian(*vals)
    assert film.n_var == ref[2].size2()
    for got in (rate, rate_j):
        assert relative(got, ref[0]) < 1e-14
    for got in (force, force_j):
        assert relative(got, ref[1]) < 1e-13
    assert jac.sparsity() == ref[2].sparsity()
    assert relative(jac, ref[2]) < 1e-13


def test_mapped_film_jacobian_against_finite_differences():
    m = bearing(n_theta=8, n_z=4)
    film = MappedFilm(m, True)
    vals = inputs(m, True, np.random.default_rng(4))
    v0 = np.concatenate([np.atleast_1d(np.asarray(v, float)) for v in vals])
    cuts = np.cumsum([np.size(v) for v in vals])[:-1]

    def out(v):
        rate, force = film.function(*np.split(v, cuts))
        return np.concatenate([rate.full().ravel(), force.full().ravel()])

    J = np.asarray(film.jacobian(*vals)[2].full())
    h = 1e-6
    for k in range(v0.size):
        e = np.zeros(v0.size)
        e[k] = h
        fd = (out(v0 + e) - out(v0 - e)) / (2 * h)
        np.testing.assert_allclose(J[:, k], fd, rtol=1e-6, atol=1e-6 * np.abs(J).max())


def test_equal_bearings_share_their_functions():
    assert mapped_film(bearing()) is mapped_film(bearing())
    assert mapped_film(bearing()).tag != mapped_film(bearing(n_z=4)).tag


# ---------------------------------------------------------------------------- system
STEEL = Material(211e9, 81.2e9, 7810.0)


class PointMass:
    """A 1 kg point mass (x, y)."""
    M = np.eye(2)
    K = np.zeros((2, 2))
    C = np.zeros((2, 2))
    G = np.zeros((2, 2))


def shaft_system(name):
    """A shaft on two full-film foil bearings and a linear one, with an unbalance."""
    rotor = assemble_rotor([ShaftSection(0.3, 0.03, 0.0, 3, STEEL)], [Disk(2, 2.0, 0.01, 0.006)],
                           0.0, 2e-5)
    kb, cb = np.diag([1e5, 2e5]), np.diag([10.0, 20.0])
    bearings = [FoilBearing("a", 0, bearing(n_theta=9)), FoilBearing("b", 3, bearing(n_theta=9)),
                LinearBearing("l", 2, kb, cb)]
    return RotorBearingSystem(rotor, bearings, static_load=rotor.gravity_load(9.81),
                              unbalances=[Unbalance(2, 1e-5, 0.3)], name=name, compiled=False)


def ring_system(name):
    fb = FoilBearing("gfb", 0, bearing(n_theta=8, compliance=1.0),
                     ring=Ring(0.016, 0.02, 0.03, 2.0e11), dh_over_clearance=0.1)
    return RotorBearingSystem(PointMass(), [fb], static_load=np.array([0.0, -9.81]),
                              name=name, compiled=False)


def flat_system(system):
    t, y, p, rhs, forces = system.symbols
    return ca.Function("flat", [t, y, p], [rhs, ca.jacobian(rhs, y), forces,
                                           ca.jacobian(rhs, t), ca.jacobian(rhs, p)])


def state_and_params(system, rng):
    y = system.rest_state()
    y[:2 * system.n] += 1e-2 * rng.standard_normal(2 * system.n)
    y[2 * system.n:] += 0.05 * rng.standard_normal(system.n_state - 2 * system.n)
    p = system.params(900.0, 50.0, excitation_frequency=700.0,
                      excitation_amplitude=1.0) if system.excited else system.params(900.0, 50.0)
    return y, p


@pytest.mark.parametrize("make", [shaft_system, ring_system])
def test_mapped_system_equals_the_flat_graph(make):
    system = make(f"t_map_{make.__name__}")
    assert system.mapped is not None
    y, p = state_and_params(system, np.random.default_rng(6))
    ref = flat_system(system)(0.4, y, p)
    fn = {k.replace(system.name, ""): f for k, f in system.functions.items()}
    f = fn["_f"](0.4, y, p)
    rhs, dfdy = fn["_jac"](0.4, y, p)
    assert relative(f, ref[0]) < 1e-14 and relative(rhs, ref[0]) < 1e-14
    assert dfdy.sparsity() == ref[1].sparsity()
    assert relative(dfdy, ref[1]) < 1e-13
    assert relative(fn["_forces"](0.4, y, p), ref[2]) < 1e-13
    _, jac = system.mapped.dae_functions()
    blocks = jac(0.4, y, [], p, [], 0, 0, 0, 0)
    names = [jac.name_out(i) for i in range(jac.n_out())]
    for key, k in (("jac_ode_t", 3), ("jac_ode_x", 1), ("jac_ode_p", 4)):
        assert relative(blocks[names.index(key)], ref[k]) < 1e-13


def test_mapped_system_compiles_and_its_dae_loads(tmp_path, monkeypatch):
    monkeypatch.setenv("GFB_CASADI_CACHE", str(tmp_path))
    system = ring_system("t_map_compiled")
    system.compiled = True
    y, p = state_and_params(system, np.random.default_rng(7))
    ref = flat_system(system)(0.2, y, p)
    rhs, dfdy = system.functions["t_map_compiled_jac"](0.2, y, p)
    assert relative(rhs, ref[0]) < 1e-14 and relative(dfdy, ref[1]) < 1e-13
    dae = system.dae_function
    jac = dae.jacobian()
    blocks = jac(0.2, y, [], p, [], 0, 0, 0, 0)
    assert relative(blocks[1], ref[1]) < 1e-13

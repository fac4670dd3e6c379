"""Engine decisions that must not depend on rounding (BLAS kernels differ at 1e-16):
neutral eigenvalues and multipliers, the linear solver's choice, collocation points."""
import casadi as ca
import numpy as np
import pytest

from gfb_casadi.continuation import (OdeProblem, continue_equilibrium, continue_periodic,
                                     solve_periodic)
from gfb_casadi.continuation import bifurcation as bif
from gfb_casadi.continuation.bvp import PeriodicBVP, lu_pattern_nnz
from gfb_casadi.continuation.collocation import collocation_points
from gfb_casadi.continuation.examples import bautin_normal_form, hopf_normal_form


def hopf_with_undamped_mode(seed):
    """The Hopf normal form (mu, omega 1) beside an undamped oscillator of frequency 2,
    the four states mixed by a random orthogonal matrix: the oscillator's pair sits on
    the imaginary axis (Re ~ 1e-16, either sign, by rounding) at every mu."""
    y, p = ca.SX.sym("y", 4), ca.SX.sym("p", 1)
    q = np.linalg.qr(np.random.default_rng(seed).standard_normal((4, 4)))[0]
    u = ca.mtimes(ca.DM(q.T), y)
    r2 = u[0] ** 2 + u[1] ** 2
    f = ca.vertcat(p[0] * u[0] - u[1] - u[0] * r2, u[0] + p[0] * u[1] - u[1] * r2,
                   -2 * u[3], 2 * u[2])
    return OdeProblem(ca.mtimes(ca.DM(q), f), y, p, param_names=["mu"],
                      name=f"hopf_undamped{seed}")


@pytest.mark.parametrize("seed", range(5))
def test_an_undamped_mode_is_neither_a_hopf_point_nor_an_instability(seed):
    eq = continue_equilibrium(hopf_with_undamped_mode(seed), np.zeros(4), {"mu": -0.5},
                              "mu", ds=0.07, max_steps=40, bounds={"mu": (-1.0, 0.5)})
    hopfs = [sp for sp in eq.special_points if sp.kind == "hopf"]
    assert len(hopfs) == 1 and abs(hopfs[0].parameter) < 1e-8   # exact: mu = 0
    omega, v = eq.hopf[hopfs[0].index]
    assert omega == pytest.approx(1.0, rel=1e-8)               # not the oscillator's 2
    # stable (the neutral pair counts as stable) up to the Hopf point, unstable after
    np.testing.assert_array_equal(eq.stable, eq.parameter <= hopfs[0].parameter)


def test_a_located_fold_of_cycles_is_neutral_and_counted_stable():
    """Bautin normal form, beta = 0.6: the stable cycle r^2 = (beta + sqrt(beta^2 +
    4 mu)) / 2 meets the unstable one at the fold mu = -beta^2 / 4, where the
    nontrivial multiplier is 1. The located fold's multiplier is within UNIT_TOL of the
    circle, so it is counted stable on any machine, the small cycles after it unstable."""
    beta = 0.6
    mu0 = -0.1 * beta ** 2
    r0 = np.sqrt((beta + np.sqrt(beta ** 2 + 4 * mu0)) / 2)
    th = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    prob = bautin_normal_form(name="bautin_neutral")
    orbit = solve_periodic(prob, np.c_[r0 * np.cos(th), r0 * np.sin(th)],
                           {"mu": mu0, "beta": beta}, period=6.0, ntst=16, ncol=4)
    br = continue_periodic(prob, orbit, "mu", ds=-0.02, max_steps=12,
                           bounds={"mu": (-beta ** 2, 0.0)}, locate_tol=0)   # |phi| 1e-11
    folds = [sp for sp in br.special_points if sp.kind == "fold"]
    assert folds and folds[0].parameter == pytest.approx(-beta ** 2 / 4, abs=1e-7)
    k = folds[0].index
    mu = bif.nontrivial(br.multipliers[k], True)
    assert abs(abs(mu[0]) - 1.0) < bif.UNIT_TOL
    assert br.stable[:k + 1].all() and not br.stable[k + 1]


def test_the_linear_solver_follows_the_pattern_not_the_clock():
    """A chain of 2x2 oscillators (block diagonal df/dy): the collocation Jacobian's LU
    has almost no fill, SuperLU. Dense df/dy (mixed modes, as a rotor on a gas film):
    its factors outgrow the condensed solver's dense blocks, condensed. The count reads
    the pattern only: the same for other values."""
    n, N, m = 60, 8, 3
    rng = np.random.default_rng(0)
    Y = rng.standard_normal((N * m + 1, n))
    chain = PeriodicBVP(hopf_normal_form(np.linspace(0.2, 1.0, n - 2), mixed=False,
                                         name="fill_chain"), [0.25, 1.0], N, m)
    J = chain.coll.linearize(Y, 6.0, np.array([0.25, 1.0]))["J"]
    assert lu_pattern_nnz(J) < 1.3 * J.nnz < N * (m + 1) * n ** 2
    assert chain._auto_solver(Y, 6.0, np.array([0.25, 1.0])) == "splu"
    other = J.copy()
    other.data = rng.standard_normal(other.nnz)
    assert lu_pattern_nnz(other) == lu_pattern_nnz(J)
    mixed = PeriodicBVP(hopf_normal_form(np.linspace(0.2, 1.0, n - 2), mixed=True,
                                         name="fill_mixed"), [0.25, 1.0], N, m)
    Jm = mixed.coll.linearize(Y, 6.0, np.array([0.25, 1.0]))["J"]
    assert lu_pattern_nnz(Jm) > N * (m + 1) * n ** 2
    assert mixed._auto_solver(Y, 6.0, np.array([0.25, 1.0])) == "condensed"


def test_the_fill_is_counted_on_the_reference_mesh_and_holds_on_finer_ones():
    """On a mesh finer than ``FILL_MESH`` the solver is chosen from the fill on
    ``FILL_MESH`` intervals (a fine mesh's count cost seconds); the choice must be the
    one the fine mesh's own count makes: for the mixed modes (dense df/dy) the factors
    of 20 intervals outgrow the blocks as well, for the chain they stay below."""
    from gfb_casadi.continuation import bvp as bvp_module
    n, N, m = 40, 20, 3
    assert N > bvp_module.FILL_MESH
    p = np.array([0.25, 1.0])
    for mixed, kind in ((True, "condensed"), (False, "splu")):
        prob = hopf_normal_form(np.linspace(0.2, 1.0, n - 2), mixed=mixed,
                                name=f"fill_ref_{mixed}")
        fine = PeriodicBVP(prob, p, N, m)
        Y = np.random.default_rng(1).standard_normal((N * m, n))
        J = fine.coll.linearize(Y, 6.0, p)["J"]
        own = "splu" if lu_pattern_nnz(J) <= N * (m + 1) * n ** 2 else "condensed"
        assert own == kind
        assert fine._auto_solver(Y, 6.0, p) == kind
        key = ("solver", bvp_module.FILL_MESH, m) + bvp_module._pattern_key(fine.coll)
        assert bvp_module._PATTERN_CACHE[key] == kind


@pytest.mark.parametrize("ncol, exact", [
    (2, [0.5 - np.sqrt(3) / 6, 0.5 + np.sqrt(3) / 6]),
    (3, [0.5 - np.sqrt(15) / 10, 0.5, 0.5 + np.sqrt(15) / 10])])
def test_gauss_points_are_correctly_rounded(ncol, exact):
    np.testing.assert_allclose(collocation_points(ncol, "gauss"), exact, rtol=0, atol=2e-16)


@pytest.mark.parametrize("ncol, exact", [
    (2, [1 / 3, 1.0]),
    (3, [(4 - np.sqrt(6)) / 10, (4 + np.sqrt(6)) / 10, 1.0])])
def test_radau_points_are_correctly_rounded_and_end_at_one(ncol, exact):
    c = collocation_points(ncol, "radau")
    np.testing.assert_allclose(c, exact, rtol=0, atol=2e-16)
    assert c[-1] == 1.0
    for m in range(1, 8):
        c = collocation_points(m, "radau")
        assert c[-1] == 1.0 and np.all(np.diff(c) > 0) and c[0] > 0

"""The partitioned condensation (continuation/partitioned.py) against a dense solve of the
assembled collocation matrix and against the dense condensation, on a forced ODE whose
states split into two groups coupled only through two border states (as two gas films
through a rotor), and the homotopy (continuation/homotopy.py) against a direct solve."""
import casadi as ca
import numpy as np
import pytest

from gfb_casadi.continuation import OdeProblem, continue_to, floquet, solve_periodic
from gfb_casadi.continuation.bvp import PeriodicBVP
from gfb_casadi.continuation.newton import CondensedLU
from gfb_casadi.continuation.partitioned import PartitionedCondensedLU


def groups_and_border(name, matrices, load_gain):
    """y = (group a, group b, border (2)); group g: z' = K_g z - z^3 + 0.5 u + amp sin(w t)
    (matrices: [K_a, K_b], p_group x p_group); the border (u, v) a damped oscillator
    loaded by ``load_gain`` times the groups' sums (a's minus half of b's). Parameters
    (amp, w): forcing amplitude, frequency (rad/s); period 2 pi / w. Returns (problem, n)."""
    p_group = matrices[0].shape[0]
    n = 2 * p_group + 2
    y, p, t = ca.SX.sym("y", n), ca.SX.sym("p", 2), ca.SX.sym("t")
    rhs = []
    for g, K in enumerate(matrices):
        z = y[g * p_group:(g + 1) * p_group]
        rhs.append(ca.mtimes(ca.DM(K), z) - z ** 3 + 0.5 * y[-2] + p[0] * ca.sin(p[1] * t))
    u, v = y[-2], y[-1]
    load = ca.sum1(y[:p_group]) - 0.5 * ca.sum1(y[p_group:2 * p_group])
    rhs.append(ca.vertcat(v, -4.0 * u - 0.4 * v + load_gain * load))
    prob = OdeProblem(ca.vertcat(*rhs), y, p, t=t, period=2 * ca.pi / p[1],
                      param_names=["amp", "w"], name=name)
    return prob, n


def two_groups(name, p_group=10, seed=4):
    """``groups_and_border`` with each group a damped, densely coupled linear system."""
    rng = np.random.default_rng(seed)
    matrices = [-np.eye(p_group) * 2.0 + 0.3 * rng.standard_normal((p_group, p_group))
                for _ in range(2)]
    return groups_and_border(name, matrices, 0.2)


def test_partition_of_two_groups_and_a_border():
    prob, n = two_groups("part_pattern")
    bvp = PeriodicBVP(prob, [0.5, 1.3], 6, 3)
    part = bvp.partition()
    assert part is not None
    assert sorted(c.size for c in part.components) == [10, 10]
    assert set(part.border) == {n - 2, n - 1}
    assert part.flops * 2 <= part.dense_flops


def test_partitioned_condensation_solves_and_condenses_as_the_dense_ones():
    prob, n = two_groups("part_solve")
    bvp = PeriodicBVP(prob, [0.5, 1.3], 6, 3)
    rng = np.random.default_rng(0)
    Y = 0.3 * rng.standard_normal((bvp.coll.n_points, n))
    p = np.array([0.5, 1.3])
    lin = bvp.coll.linearize(Y, None, p)
    coll = bvp.coll
    fac = PartitionedCondensedLU(coll.dense_jacobians(lin), lin["period"], coll.basis.L,
                                 coll.basis.D, coll.h, coll.idx, bvp.partition(),
                                 lambda x: coll.jacobian_vector(lin, x))
    dense = CondensedLU(coll.dense_blocks(lin, start_last=True), coll.idx, n)
    J = lin["J"].toarray()
    rhs = rng.standard_normal((J.shape[0], 3))
    ref = np.linalg.solve(J, rhs)
    assert np.max(np.abs(fac.solve(rhs) - ref)) < 1e-10 * np.max(np.abs(ref))
    assert np.max(np.abs(fac.solve(rhs[:, 0]) - ref[:, 0])) < 1e-10 * np.max(np.abs(ref))
    np.testing.assert_allclose(fac.gammas, dense.gammas, rtol=0,
                               atol=1e-11 * np.max(np.abs(dense.gammas)))
    mu_p = floquet.multipliers(fac.gammas).values
    mu_d = floquet.multipliers(dense.gammas).values
    np.testing.assert_allclose(mu_p, mu_d, atol=1e-11)


def test_orbits_with_the_partitioned_and_the_dense_condensation_agree():
    prob, n = two_groups("part_orbit")
    params = {"amp": 0.5, "w": 1.3}
    a = solve_periodic(prob, np.zeros((8, n)), params, ntst=8, ncol=4,
                       linear_solver="partitioned")
    b = solve_periodic(prob, np.zeros((8, n)), params, ntst=8, ncol=4,
                       linear_solver="condensed")
    assert a.success and b.success
    np.testing.assert_allclose(a.state, b.state, atol=1e-10)
    np.testing.assert_allclose(a.multipliers, b.multipliers, atol=1e-10)


def test_homotopy_reaches_the_orbit_newton_finds_directly():
    prob, n = two_groups("part_homotopy")
    base = solve_periodic(prob, np.zeros((8, n)), {"amp": 0.0, "w": 1.3}, ntst=8, ncol=4)
    assert base.success and np.max(np.abs(base.state)) < 1e-12
    moved = continue_to(prob, base, "amp", 0.8)
    direct = solve_periodic(prob, np.zeros((8, n)), {"amp": 0.8, "w": 1.3}, ntst=8,
                            ncol=4)
    assert moved.success and direct.success
    assert moved.params["amp"] == 0.8
    np.testing.assert_allclose(moved.state, direct.state, atol=1e-9)
    np.testing.assert_allclose(moved.multipliers, direct.multipliers, atol=1e-9)


def test_intervals_on_two_threads_give_bitwise_the_factorisation_of_one(monkeypatch):
    """The intervals of a factorisation run on threads (``GFB_CASADI_THREADS``); each
    writes only its own slots, so the transfer matrices and solves must be bitwise
    those of one thread, whatever order the threads ran in."""
    prob, n = two_groups("part_threads")
    bvp = PeriodicBVP(prob, [0.5, 1.3], 6, 3)
    rng = np.random.default_rng(1)
    Y = 0.3 * rng.standard_normal((bvp.coll.n_points, n))
    lin = bvp.coll.linearize(Y, None, np.array([0.5, 1.3]))
    coll = bvp.coll
    rhs = rng.standard_normal((bvp.nY, 2))
    out = {}
    for k in ("1", "2", "3"):
        monkeypatch.setenv("GFB_CASADI_THREADS", k)
        fac = PartitionedCondensedLU(coll.dense_jacobians(lin), lin["period"],
                                     coll.basis.L, coll.basis.D, coll.h, coll.idx,
                                     bvp.partition(), lambda x: coll.jacobian_vector(lin, x))
        out[k] = (fac.gammas.copy(), fac.interior.copy(), fac.solve(rhs))
    for k in ("2", "3"):
        for a, b in zip(out["1"], out[k]):
            assert np.array_equal(a, b)


def ring_groups(name, p_group=60, seed=5):
    """``groups_and_border`` with each group a ring (state k coupled to k - 1 and k + 1
    mod p_group, as a gas film's cells around the bearing): their blocks are banded
    after reverse Cuthill-McKee ordering, and the partition factors them banded."""
    rng = np.random.default_rng(seed)
    matrices = []
    for _ in range(2):
        K = -2.0 * np.eye(p_group)
        for k in range(p_group):
            K[k, (k + 1) % p_group] = 0.6 + 0.2 * rng.standard_normal()
            K[k, (k - 1) % p_group] = -0.4 + 0.2 * rng.standard_normal()
        matrices.append(K)
    return groups_and_border(name, matrices, 0.05)


def test_ring_components_are_factored_banded_and_solve_as_the_dense_system(monkeypatch):
    """Two rings of 60 states, ncol 4. The cheapest partition keeps one ring whole and
    cuts the other into a chain (the ring states of lowest index join the border): a
    ring's block has half-bandwidth 4 (2 + 1) - 1 = 11 in band order (reverse
    Cuthill-McKee: state bandwidth 2), a chain's 4 (1 + 1) - 1 = 7, and both are
    factored banded. Solves against a dense solve of the assembled collocation matrix,
    transfer matrices and multipliers against the dense condensation, and bitwise the
    same on 1 and 2 threads."""
    prob, n = ring_groups("part_ring")
    bvp = PeriodicBVP(prob, [0.5, 1.3], 6, 4)
    part = bvp.partition()
    assert part is not None and {n - 2, n - 1} <= set(part.border)
    assert sorted(zip((c.size for c in part.components), part.bands)) == \
        [(60 - (part.border.size - 2), 7), (60, 11)]
    rng = np.random.default_rng(2)
    Y = 0.3 * rng.standard_normal((bvp.coll.n_points, n))
    lin = bvp.coll.linearize(Y, None, np.array([0.5, 1.3]))
    coll = bvp.coll
    out = {}
    rhs = rng.standard_normal((bvp.nY, 3))
    for k in ("1", "2"):
        monkeypatch.setenv("GFB_CASADI_THREADS", k)
        fac = PartitionedCondensedLU(coll.dense_jacobians(lin), lin["period"],
                                     coll.basis.L, coll.basis.D, coll.h, coll.idx, part,
                                     lambda x: coll.jacobian_vector(lin, x))
        out[k] = (fac.gammas.copy(), fac.interior.copy(), fac.solve(rhs))
    for a, b in zip(out["1"], out["2"]):
        assert np.array_equal(a, b)
    gammas, _, x = out["1"]
    ref = np.linalg.solve(lin["J"].toarray(), rhs)
    assert np.max(np.abs(x - ref)) < 1e-10 * np.max(np.abs(ref))
    dense = CondensedLU(coll.dense_blocks(lin, start_last=True), coll.idx, n)
    np.testing.assert_allclose(gammas, dense.gammas, rtol=0,
                               atol=1e-11 * np.max(np.abs(dense.gammas)))
    np.testing.assert_allclose(floquet.multipliers(gammas).values,
                               floquet.multipliers(dense.gammas).values, atol=1e-11)


def test_nogil_band_lapack_equals_scipys_wrappers_bitwise():
    """``nogil_lapack`` (cython_lapack's dgbtrf/dgbtrs through ctypes, the GIL released)
    gives bitwise the LU and the solution of scipy's f2py wrappers of the same routines,
    on a random band matrix that needs pivoting (a small diagonal)."""
    from scipy.linalg import lapack
    from gfb_casadi.continuation import nogil_lapack
    rng = np.random.default_rng(3)
    n, kl, ku = 50, 4, 3
    ab = np.zeros((2 * kl + ku + 1, n))
    ab[kl:] = rng.standard_normal((kl + ku + 1, n))
    ab[kl + ku] *= 1e-3                               # the diagonal: pivoting needed
    b = rng.standard_normal((n, 5))
    lu, piv, info = nogil_lapack.band_factor(ab.copy(order="F"), kl, ku)
    lu_ref, piv_ref, info_ref = lapack.dgbtrf(ab, kl, ku)
    assert info == info_ref == 0
    assert np.array_equal(lu, lu_ref)
    assert np.any(piv_ref != np.arange(n))            # rows were interchanged
    x = nogil_lapack.band_solve(lu, piv, kl, ku, b)
    assert np.array_equal(x, lapack.dgbtrs(lu_ref, kl, ku, b, piv_ref)[0])
    # the solution solves the dense matrix
    A = np.zeros((n, n))
    for j in range(n):
        for i in range(max(0, j - ku), min(n, j + kl + 1)):
            A[i, j] = ab[kl + ku + i - j, j]
    assert np.max(np.abs(A @ x - b)) < 1e-9 * np.max(np.abs(b))


def test_nogil_triangular_solve_equals_scipys_wrapper_bitwise():
    """``nogil_lapack.triangular_solve`` (cython_lapack's dtrtrs through ctypes) gives
    bitwise scipy's f2py dtrtrs for the four triangles used (unit lower, upper; both
    diagonals), reads only the triangle, leaves b unchanged, and solves T x = b."""
    from scipy.linalg import lapack
    from gfb_casadi.continuation import nogil_lapack
    rng = np.random.default_rng(5)
    n = 40
    a = np.asfortranarray(rng.standard_normal((n, n)) + 8.0 * np.eye(n))
    b = np.asfortranarray(rng.standard_normal((n, 7)))
    b0 = b.copy()
    for lower in (True, False):
        for unit in (True, False):
            x, info = nogil_lapack.triangular_solve(a, b, lower=lower, unitdiag=unit)
            ref, info_ref = lapack.dtrtrs(a, b, lower=int(lower), unitdiag=int(unit))
            assert info == info_ref == 0
            assert np.array_equal(x, ref)
            T = np.tril(a) if lower else np.triu(a)
            if unit:
                T[np.diag_indices(n)] = 1.0
            assert np.max(np.abs(T @ x - b)) < 1e-12 * np.max(np.abs(b)) * n
    assert np.array_equal(b, b0)
    # the C routines would read past the arrays: mismatched sizes are refused
    with pytest.raises(ValueError, match="do not match"):
        nogil_lapack.triangular_solve(a, b[:-1], lower=True)
    ab = np.zeros((7, n), order="F")
    ab[4] = 1.0                                         # the identity in band storage
    lu, piv, info = nogil_lapack.band_factor(ab.copy(order="F"), 2, 2)
    assert info == 0
    with pytest.raises(ValueError, match="do not match"):
        nogil_lapack.band_solve(lu, piv, 2, 2, b[:-1])
    with pytest.raises(ValueError, match="rows"):
        nogil_lapack.band_factor(ab, 3, 2)

"""Linear solvers of the engine against dense LAPACK solves (independent method)."""
import numpy as np
import pytest
import scipy.sparse as sp

from gfb_casadi.continuation.bvp import PeriodicBVP, guess_on_mesh
from gfb_casadi.continuation.examples import hopf_normal_form, hopf_orbit
from gfb_casadi.continuation.newton import (BorderedSolver, CondensedLU, CyclicLU,
                                            SparseLU)


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("GFB_CASADI_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))


def _cyclic_dense(G):
    N, n, _ = G.shape
    E = np.zeros((N * n, N * n))
    for i in range(N):
        E[i * n:(i + 1) * n, i * n:(i + 1) * n] = -G[i]
        j = (i + 1) % N
        E[i * n:(i + 1) * n, j * n:(j + 1) * n] += np.eye(n)
    return E


@pytest.mark.parametrize("spread", [False, True])
def test_cyclic_lu_against_dense_solve(spread):
    rng = np.random.default_rng(5)
    N, n = 15, 6
    G = np.eye(n) + 0.2 * rng.standard_normal((N, n, n))
    if spread:                  # per-interval growth 1e12^(1/N) and decay 1e-30^(1/N)
        G[:, 0, :] *= 1e12 ** (1 / N)
        G[:, -1, :] *= 1e-30 ** (1 / N)
    g = rng.standard_normal((N, n, 2))
    x = CyclicLU(G).solve(g)
    ref = np.linalg.solve(_cyclic_dense(G), g.reshape(N * n, 2)).reshape(N, n, 2)
    assert np.max(np.abs(x - ref)) <= 1e-11 * np.max(np.abs(ref))


def test_condensed_and_sparse_lu_solve_the_collocation_block():
    prob = hopf_normal_form([0.4, 0.9], mixed=True, name="linsolve")
    bvp = PeriodicBVP(prob, [0.3, 1.0], 8, 4)
    guess, T = hopf_orbit(prob, 0.3, 1.0)
    Y = guess_on_mesh(bvp.coll, guess) + 0.01
    lin = bvp.coll.linearize(Y, 1.1 * T, np.array([0.3, 1.0]))
    J = lin["J"].toarray()
    rhs = np.random.default_rng(0).standard_normal((J.shape[0], 3))
    ref = np.linalg.solve(J, rhs)
    cond = CondensedLU(bvp.coll.dense_blocks(lin, start_last=True), bvp.coll.idx, prob.n)
    for fac in (SparseLU(lin["J"]), cond):
        assert np.max(np.abs(fac.solve(rhs) - ref)) < 1e-9 * np.max(np.abs(ref))
    x = np.random.default_rng(1).standard_normal(J.shape[0])
    np.testing.assert_allclose(cond.matvec(x), J @ x, atol=1e-12)


def test_bordered_solver_with_a_nearly_singular_block():
    """Block elimination + refinement vs a dense solve of the whole bordered matrix, with
    A singular to 1e-10 .. 1e-13 (as the trivial multiplier makes it)."""
    rng = np.random.default_rng(3)
    n, k = 40, 2
    U, _ = np.linalg.qr(rng.standard_normal((n, n)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    for smallest in (1e-10, 1e-13):
        s = np.linspace(1, 3, n)
        s[0] = smallest
        A = (U * s) @ V.T
        B, C = rng.standard_normal((n, k)), rng.standard_normal((k, n))
        D = np.zeros((k, k))
        full = np.block([[A, B], [C, D]])
        r, q = rng.standard_normal(n), rng.standard_normal(k)
        ref = np.linalg.solve(full, np.r_[r, q])
        x, e = BorderedSolver(SparseLU(sp.csc_matrix(A)), B, C, D, refine=8).solve(r, q)
        assert np.max(np.abs(np.r_[x, e] - ref)) < 1e-12 * np.max(np.abs(ref))


def test_sparse_and_dense_condensation_agree():
    from gfb_casadi.continuation import floquet
    prob = hopf_normal_form([0.4, 0.9, 1.3], name="condense")     # sparse df/dy
    bvp = PeriodicBVP(prob, [0.3, 1.0], 6, 3)
    guess, T = hopf_orbit(prob, 0.3, 1.0)
    Y = guess_on_mesh(bvp.coll, guess) + 0.02
    lin = bvp.coll.linearize(Y, T, np.array([0.3, 1.0]), assemble=False)
    dense = floquet.transfer_matrices(bvp.coll.dense_blocks(lin), prob.n, full=True)
    sparse = floquet.transfer_matrices_sparse(bvp.coll, lin, full=True)
    np.testing.assert_allclose(sparse, dense, rtol=1e-12, atol=1e-14)
    cond = CondensedLU(bvp.coll.dense_blocks(lin, start_last=True), bvp.coll.idx, prob.n)
    np.testing.assert_allclose(cond.gammas, dense[:, -prob.n:], rtol=1e-12, atol=1e-14)

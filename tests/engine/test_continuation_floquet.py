"""Floquet multipliers: wide spreads, periodic products, stiff modes."""
import numpy as np
import pytest

from gfb_casadi.continuation import floquet, solve_periodic
from gfb_casadi.continuation.collocation import Basis
from gfb_casadi.continuation.examples import hopf_normal_form, hopf_orbit


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("GFB_CASADI_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))


def test_multipliers_from_1e_minus30_to_1e12():
    """Hopf normal form among modes with multipliers 1e-30 .. 1e12, states mixed by an
    orthogonal matrix: every multiplier above 1e-10 to 1e-8 relative (exact values
    exp(-lambda T)), the trivial one included; the explicit product cannot do this."""
    T = 2 * np.pi
    target = np.array([1e-30, 1e-20, 1e-10, 1e-3, 1e6, 1e12])
    prob = hopf_normal_form(-np.log(target) / T, mixed=True, name="spread", symbolic="SX")
    guess, _ = hopf_orbit(prob, 0.3, 1.0)
    orbit = solve_periodic(prob, guess, {"mu": 0.3, "omega": 1.0}, period=T, ntst=40,
                           ncol=7)
    assert orbit.success
    exact = np.sort(np.r_[1.0, np.exp(-0.6 * T), target])[::-1]
    rel = np.abs(orbit.multipliers - exact) / exact
    print(orbit.floquet_method, rel)
    assert np.all(rel[exact >= 1e-10] < 1e-8)
    assert rel[-1] < 1e-6                             # even 1e-30 comes out well
    assert orbit.trivial_multiplier_error < 1e-8
    assert not orbit.stable
    # the explicit product on the same transfer matrices loses the small ones
    from gfb_casadi.continuation.bvp import PeriodicBVP
    bvp = PeriodicBVP(prob, [0.3, 1.0], 40, 7, mesh=orbit.mesh)
    F = bvp.factor(orbit.z)
    naive = np.sort(np.abs(np.linalg.eigvals(floquet.product(F.gammas(bvp.coll)))))[::-1]
    assert np.abs(naive[-1] - 1e-30) / 1e-30 > 1.0


def _periodic_factors(N, n, spectra, seed=3, coupling=0.3):
    """Gamma_i = S_{i+1} U_i S_i^-1 with S_N = S_0, U_i block upper triangular with the
    given per-interval diagonal blocks; the product's eigenvalues are known."""
    rng = np.random.default_rng(seed)
    S = [np.eye(n) + coupling * rng.standard_normal((n, n)) for _ in range(N)]
    S.append(S[0])
    gam = []
    for i in range(N):
        U = np.triu(coupling * rng.standard_normal((n, n)))
        U[np.tril_indices(n, -1)] = 0.0
        for blk in spectra:                 # (index, 1x1 or 2x2 block for one interval)
            k, B = blk
            B = np.atleast_2d(B)
            U[k:k + B.shape[0], k:k + B.shape[0]] = B
        gam.append(S[i + 1] @ U @ np.linalg.inv(S[i]))
    return np.array(gam)


def test_floor_keeps_the_product_for_strongly_damped_modes():
    """A gas film's modes give multipliers far below 1e-10: with floor 0 they force the
    lifted problem; with floor 1e-3 the product is used and every multiplier above the
    floor still matches the construction (and the lifted values) to 1e-8."""
    N, n = 12, 8
    theta = 0.21
    rot = 0.97 * np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    spectra = [(0, rot), (2, 0.999), (3, -0.9), (4, 10.0 ** (-40 / N)),
               (5, 10.0 ** (-60 / N)), (6, 10.0 ** (-25 / N)), (7, 10.0 ** (-80 / N))]
    gam = _periodic_factors(N, n, spectra, seed=7, coupling=0.05)
    exact = np.array([0.97 ** N * np.exp(1j * theta * N), 0.97 ** N * np.exp(-1j * theta * N),
                      0.999 ** N, 0.9 ** N])
    full = floquet.multipliers(gam)
    floored = floquet.multipliers(gam, floor=1e-3)
    assert full.method.startswith("lifted") and floored.method == "product"
    for mu in exact:
        for m in (full, floored):
            assert np.min(np.abs(m.values - mu)) / abs(mu) < 1e-8
    assert np.all(np.abs(floored.values[4:]) < 1e-10)   # the damped ones stay tiny
    # the sharper bound is far below n eps prod ||Gamma_k|| for scaled transfer matrices
    D = np.diag(10.0 ** np.arange(n))                   # states in very different units
    scaled = np.array([D @ G @ np.linalg.inv(D) for G in gam])
    _, err, log_bound = floquet.product_error_bound(scaled)
    assert err < 1e-6 * n * floquet.EPS * 10.0 ** log_bound


def test_periodic_product_eigenvalues_against_construction():
    N, n = 25, 6
    theta = 0.13
    rot = 0.9 * np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    spectra = [(0, 10.0 ** (12 / N)), (1, -10.0 ** (-30 / N)), (2, rot),
               (4, -(1.0 + 1e-3) ** (1 / N)), (5, 10.0 ** (-8 / N))]
    gam = _periodic_factors(N, n, spectra)
    exact = np.array([1e12, -1e-30, 0.9 ** N * np.exp(1j * theta * N),
                      0.9 ** N * np.exp(-1j * theta * N), (-1) ** N * (1 + 1e-3), 1e-8])
    mult = floquet.multipliers(gam)
    assert mult.method.startswith("lifted")
    for mu in exact:
        err = np.min(np.abs(mult.values - mu)) / abs(mu)
        assert err < 1e-8, (mu, err)
    # moderate spread and weak non-normality: the product is used and agrees
    spectra = [(0, 1.01), (1, -0.99), (2, rot), (4, 0.95), (5, 0.9)]
    gam = _periodic_factors(N, n, spectra, seed=4, coupling=0.01)
    mult = floquet.multipliers(gam)
    assert mult.method == "product"
    exact = np.array([1.01 ** N, (-0.99) ** N, 0.9 ** N * np.exp(1j * theta * N),
                      0.9 ** N * np.exp(-1j * theta * N), 0.95 ** N, 0.9 ** N])
    for mu in exact:
        assert np.min(np.abs(mult.values - mu)) / abs(mu) < 1e-10
    lifted = floquet.lifted_eigenvalues(floquet.group_products(gam, 5))
    for mu in exact:
        assert np.min(np.abs(lifted - mu)) / abs(mu) < 1e-10
    # sorted by modulus, descending; equal moduli (here 0.9^N three times) to 1e-12
    # are ordered by imaginary part, so their moduli may rise by rounding
    mod = np.abs(mult.values)
    assert np.all(np.diff(mod) <= 1e-12 * mod[:-1])


@pytest.mark.parametrize("mixed", [False, True])
def test_stiff_mode_radau_near_zero_gauss_flags(mixed):
    """A mode with lambda T = 1e4: Radau IIA gives its multiplier near 0; Gauss gives the
    spurious R(-lambda h)^ntst of modulus near 1 (its exact discrete value) and flags it."""
    T = 2 * np.pi
    lam = 1e4 / T
    prob = hopf_normal_form([lam], mixed=mixed, name=f"stiff{int(mixed)}")
    guess, _ = hopf_orbit(prob, 0.25, 1.0)
    ntst, ncol = 20, 3
    res = {}
    for scheme in ("gauss", "radau"):
        orbit = solve_periodic(prob, guess, {"mu": 0.25, "omega": 1.0}, period=T,
                               ntst=ntst, ncol=ncol, scheme=scheme)
        assert orbit.success
        res[scheme] = orbit
    R = Basis(ncol, "gauss").stability_function(-lam * T / ntst).real
    spurious = R ** ntst
    g = res["gauss"].multipliers
    k = np.argmin(np.abs(g - spurious))
    assert abs(g[k] - spurious) < 1e-8 and abs(spurious) > 0.3     # exact: exp(-1e4)
    assert res["gauss"].stiffness_warning
    r = res["radau"].multipliers
    np.testing.assert_allclose(np.sort(np.abs(r))[::-1][:2], [1.0, np.exp(-0.5 * T)],
                               rtol=1e-4)                   # Radau, ncol 3: h^5 error
    assert np.sort(np.abs(r))[0] < 1e-10
    assert not res["radau"].stiffness_warning


def test_diverged_transfer_matrices_do_not_raise():
    """A diverged Newton iterate (NaN in a Gamma_i) gives NaN multipliers marked failed;
    multipliers beyond the float range (1e20^20) overflow to inf instead of raising
    (the error bound 10**log_bound used to raise OverflowError)."""
    from gfb_casadi.continuation import floquet
    g = np.stack([np.diag([1e20, 1e-3])] * 20)
    with np.errstate(all="ignore"):
        big = floquet.multipliers(g)
    assert np.isinf(np.abs(big.values[0])) and abs(big.values[1]) == pytest.approx(1e-60, rel=1e-8)
    g[3, 0, 0] = np.nan
    bad = floquet.multipliers(g)
    assert bad.method == "failed" and np.isnan(bad.values).all()


SEEDS = range(200)


def _damped_pair_case(seed, perturb=0.0):
    """The spectra of the floor test (a complex pair, two real multipliers, four at
    1e-25..1e-80) on random similarity transforms; factors perturbed by ``perturb``
    relative (uniform noise)."""
    N, n, theta = 12, 8, 0.21
    rot = 0.97 * np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    spectra = [(0, rot), (2, 0.999), (3, -0.9), (4, 10.0 ** (-40 / N)),
               (5, 10.0 ** (-60 / N)), (6, 10.0 ** (-25 / N)), (7, 10.0 ** (-80 / N))]
    gam = _periodic_factors(N, n, spectra, seed=seed, coupling=0.05)
    if perturb:
        rng = np.random.default_rng(1000 + seed)
        gam = gam * (1 + perturb * rng.uniform(-1, 1, gam.shape))
    exact = np.array([0.97 ** N * np.exp(1j * theta * N), 0.97 ** N * np.exp(-1j * theta * N),
                      0.999 ** N, (-0.9) ** N])
    return gam, exact


@pytest.mark.parametrize("perturb", [0.0, 1e-15])
def test_lifted_multipliers_do_not_depend_on_rounding(perturb):
    """The lifted selection over 200 random similarity transforms and, again, with 1e-15
    relative noise on every factor (what another BLAS kernel does to them): every
    multiplier of the construction is found to 1e-8, a complex pair as a conjugate pair,
    and exactly n values come back, for every number of groups L."""
    for seed in SEEDS:
        gam, exact = _damped_pair_case(seed, perturb)
        for L in (2, 3, 5):
            mu = floquet.lifted_eigenvalues(floquet.group_products(gam, L))
            assert mu.size == 8
            for m in exact:
                assert np.min(np.abs(mu - m)) / abs(m) < 1e-8, (seed, L, m, mu)
            small = np.sort(np.abs(mu))[:4]
            assert np.all(small < 1e-20), (seed, L, mu)
        full = floquet.multipliers(gam)
        assert full.method.startswith("lifted")
        for m in exact:
            assert np.min(np.abs(full.values - m)) / abs(m) < 1e-8, (seed, m, full.values)


def test_roots_at_the_sector_edge_are_grouped_by_their_powers():
    """Roots whose arguments sit exactly on the old sector boundary pi / L, and noise
    roots of modulus 1e-17 spread over all angles: the multipliers come back whole."""
    L = 3
    mus = np.array([-0.5 + 0.0j, 0.6 * np.exp(1j * 2.5), 0.6 * np.exp(-1j * 2.5), 1e-50])
    roots = [abs(m) ** (1 / L) * np.exp(1j * (np.angle(m) + 2 * np.pi * k) / L)
             for m in mus[:3] for k in range(L)]
    rng = np.random.default_rng(0)
    roots += list(1e-17 * np.exp(1j * rng.uniform(-np.pi, np.pi, L)))   # 1e-50's roots
    mu = floquet.roots_to_multipliers(np.array(roots)[rng.permutation(4 * L)], L, 4)
    for m in mus[:3]:
        assert np.min(np.abs(mu - m)) < 1e-14
    assert np.sort(np.abs(mu))[0] < 1e-40


def test_sorting_is_deterministic_for_a_conjugate_pair():
    a = np.array([0.3 - 0.4j, 0.3 + 0.4j, -0.5, 0.1])
    b = np.array([0.1, 0.3 + 0.4j, -0.5, 0.3 - 0.4j])
    np.testing.assert_array_equal(floquet._sort(a), floquet._sort(b))
    assert floquet._sort(a)[0].imag > 0


def test_suffix_norm_estimates_bracket_the_exact_norms():
    """``suffix_norm_estimates`` (one power step on probe blocks) against the 2-norms of
    the suffix products formed explicitly: below 1.1 ||S_k|| (a lower estimate, x 1.1)
    and, for products whose norms come from a few growing or decaying directions (as a
    damped system's do), above 0.5 ||S_k||; ||S_{N-1}|| = 1; the same on every call."""
    rng = np.random.default_rng(11)
    N, n = 12, 60
    D = np.diag(np.exp(-np.arange(n) / 4.0))
    gam = np.array([D @ rng.standard_normal((n, n)) / np.sqrt(n) @ D.T * 3.0
                    for _ in range(N)])
    suffix = [np.eye(n)]
    for G in gam[:0:-1]:
        suffix.append(suffix[-1] @ G)
    exact = np.array([np.linalg.norm(S, 2) for S in suffix[::-1]])
    est = floquet.suffix_norm_estimates(gam)
    assert np.all(est <= 1.1 * exact * (1 + 1e-12)) and np.all(est >= 0.5 * exact)
    assert est[-1] == pytest.approx(1.1)
    assert np.array_equal(est, floquet.suffix_norm_estimates(gam))


def test_multipliers_started_with_the_factorisation_equal_those_made_after(monkeypatch):
    """``PeriodicBVP.factor(multipliers=True)`` computes the multipliers beside the
    cyclic elimination (on a pool thread with two threads, at once with one); they are
    bitwise those of ``floquet.multipliers`` on the same transfer matrices afterwards."""
    from gfb_casadi.continuation.bvp import PeriodicBVP
    prob = hopf_normal_form([0.5, 2.0], mixed=True, name="bg_mult", symbolic="SX")
    guess, _ = hopf_orbit(prob, 0.3, 1.0)
    orbit = solve_periodic(prob, guess, {"mu": 0.3, "omega": 1.0}, period=2 * np.pi,
                           ntst=20, ncol=4)
    assert orbit.success
    for k in ("1", "2"):
        monkeypatch.setenv("GFB_CASADI_THREADS", k)
        bvp = PeriodicBVP(prob, [0.3, 1.0], 20, 4, mesh=orbit.mesh)
        bvp.set_phase_reference(orbit.z)
        F = bvp.factor(orbit.z, multipliers=True)
        assert F.floquet is not None
        early = F.multipliers(bvp.coll, 0.0)
        late = floquet.multipliers(F.gammas(bvp.coll))
        assert np.array_equal(early.values, late.values) and early.method == late.method

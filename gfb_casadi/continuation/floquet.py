"""Floquet multipliers from the condensed collocation Jacobian (thesis 2.5.27).

Each interval's block ``[C0 | Cint | C1]`` of dR/dY (columns: first basis point,
interior points, last point) is condensed to the transfer matrix ``Gamma_i`` with
``y_{i+1} = Gamma_i y_i``; the multipliers are the eigenvalues of the periodic product
``Gamma_{N-1} ... Gamma_0`` (the discrete monodromy matrix).

Accuracy with a wide spread of multipliers (docs/numerics.md): the explicit product loses
every multiplier below about ``eps * prod ||Gamma_i||``. When the computed spectrum says
this happened, the product is instead split into ``L`` groups, each formed explicitly
with a moderate spread, and the multipliers are taken from the lifted block-cyclic
eigenproblem: the eigenvalues ``z`` of the cyclic matrix with blocks ``P_1 .. P_L``
satisfy ``z^L = mu``. Each ``z`` is computed to a small error relative to
``prod ||P_l||^(1/L)``, so ``mu`` keeps a small relative error down to a spread of about
``(1e-16)^(-L)``. (A periodic Schur decomposition, as in SLICOT, would do the same
without forming the lifted matrix; slycot is GPL and is not used.)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

EPS = np.finfo(float).eps


def transfer_matrices(blocks: np.ndarray, n: int, full: bool = False,
                      sparse: bool = False) -> np.ndarray:
    """Condense per-interval blocks to transfer matrices.

    blocks: (N, m n, (m+1) n) from ``Collocation.dense_blocks``.
    Returns Gamma (N, n, n) with y_{i+1} = Gamma_i y_i, or with ``full`` the values at
    all basis points j = 1..m of each interval, (N, m n, n). ``sparse``: factor the
    block-diagonal of the interior + end columns with SuperLU at once (for sparse df/dy)
    instead of dense LAPACK per interval.
    """
    C0, rest = blocks[:, :, :n], blocks[:, :, n:]
    if sparse:
        from scipy.sparse import block_diag
        from scipy.sparse.linalg import splu
        lu = splu(block_diag([sp_csc(r) for r in rest], format="csc"),
                  permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1)
        X = -lu.solve(C0.reshape(-1, n)).reshape(C0.shape[0], -1, n)
    else:
        X = -np.linalg.solve(rest, C0)
    return X if full else X[:, -n:, :]


def transfer_matrices_sparse(coll, lin, full: bool = False) -> np.ndarray:
    """``transfer_matrices`` interval by interval from sparse blocks (SuperLU), for
    sparse df/dy: memory O(m n^2) per interval instead of the dense blocks'
    O(N m^2 n^2). Returns (N, n, n), or (N, m n, n) with ``full``."""
    from scipy.sparse.linalg import splu
    n = coll.n
    out = []
    for i in range(coll.N):
        C0, rest = coll.interval_blocks_sparse(lin, i)
        X = -splu(rest, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.1).solve(C0)
        out.append(X if full else X[-n:])
    return np.array(out)


def sp_csc(a):
    from scipy.sparse import csc_matrix
    return csc_matrix(a)


@dataclass
class Multipliers:
    """values: (n,) complex, sorted by modulus, descending; method: "product" or
    "lifted(L)"; error_bound: estimated absolute error of the explicit product."""
    values: np.ndarray
    method: str
    error_bound: float


def multipliers(gammas: np.ndarray, rel_tol: float = 1e-8, floor: float = 0.0) -> Multipliers:
    """Eigenvalues of ``Gamma_{N-1} ... Gamma_0`` (gammas: (N, n, n)), sorted.

    The explicit product is used when its error bound (``product_error_bound``) is
    below ``rel_tol * max(min(1, smallest |mu|), floor)``, else the lifted eigenproblem.
    ``floor`` = 0 asks for every multiplier to ``rel_tol`` relative; a floor > 0 only
    for those above it (stability and bifurcations only need the multipliers near the
    unit circle; strongly damped modes, such as a gas film's, give multipliers far below
    any floor and would otherwise force the lifted problem of size L n at every point).
    Non-finite transfer matrices (a diverged Newton iterate) give NaN multipliers with
    method "failed" instead of an exception."""
    N, n, _ = gammas.shape
    if not np.all(np.isfinite(gammas)):
        return Multipliers(np.full(n, np.nan + 0j), "failed", np.inf)
    gammas = balanced(gammas)
    P, err, log_bound = product_error_bound(gammas)
    if not np.all(np.isfinite(P)):      # the product overflowed: only the lifted form
        P = np.zeros_like(P)
    mu = np.linalg.eigvals(P)
    smallest = float(np.min(np.abs(mu)))
    if err <= rel_tol * max(min(1.0, smallest), floor):
        return Multipliers(_sort(mu), "product", err)
    # groups with spread about 1e5 each, enough for multipliers down to 1e-10 * ||P||
    spread = max(log_bound, 0.0) + 10.0
    L = int(min(N, max(2, np.ceil(spread / 5.0))))
    mu_l = lifted_eigenvalues(group_products(gammas, L))
    return Multipliers(_sort(mu_l), f"lifted({L})", err)


def balanced(gammas: np.ndarray) -> np.ndarray:
    """``D^-1 Gamma_i D`` (N, n, n) with one diagonal D of powers of 2 for all intervals
    (LAPACK's balancing of mean |Gamma_i|): the product becomes ``D^-1 P D``, with the
    same eigenvalues and no rounding, while states in very different units (a film's
    pressures beside a rotor's velocities) no longer inflate the transfer matrices'
    norms, the error bound and the number of lifted groups (measured on a 220-state
    rotor-gas-film orbit: norms 220 -> 6.9, prod ||Gamma_i|| 1e28 -> 1e10)."""
    A = np.mean(np.abs(gammas), axis=0)
    _, (scale, _) = sla.matrix_balance(A, permute=False, separate=True)
    return gammas * (1.0 / scale)[None, :, None] * scale[None, None, :]


def product_error_bound(gammas: np.ndarray):
    """(P, err, log_bound): the product ``Gamma_{N-1} ... Gamma_0`` (n, n), a bound of the
    absolute error of its computed entries (first order in eps),
    ``n eps sum_k ||S_k|| ||Gamma_k|| ||P_k||`` with the prefix ``P_k = Gamma_{k-1} ..
    Gamma_0`` and suffix ``S_k = Gamma_{N-1} .. Gamma_{k+1}`` products (each rounding
    error is carried by the exact factors around it; far below ``n eps prod ||Gamma_k||``
    when the transfer matrices' norms come from scaling rather than growth), and
    log10 of ``prod ||Gamma_k||`` (the spread the lifted groups must absorb). The
    prefix products are the product's own partial products; the suffix norms come from
    ``suffix_norm_estimates``, without forming the suffix products."""
    N, n, _ = gammas.shape
    prefix = [np.eye(n)]
    for G in gammas:
        prefix.append(G @ prefix[-1])
    with np.errstate(over="ignore", invalid="ignore"):
        pn = norm2_estimate(np.array(prefix[:-1]))
        sn = suffix_norm_estimates(gammas)
        gn = norm2_estimate(gammas)
        err = float(n * EPS * np.sum(sn * gn * pn))
    log_bound = float(np.sum(np.log10(np.maximum(gn, 1e-300))))
    if not np.isfinite(err):
        err = np.inf
    return prefix[-1], err, log_bound


def suffix_norm_estimates(gammas: np.ndarray, probes: int = 8) -> np.ndarray:
    """(N,) estimates of ``||S_k||_2``, ``S_k = Gamma_{N-1} .. Gamma_{k+1}`` (S_{N-1} = I),
    by one power step on ``S_k S_k^T`` from the same fixed probe block V (n, probes):
    ``||S_k U_k||_F / ||U_k||_F`` with ``U_k = S_k^T V`` (x 1.1, as ``norm2_estimate``).
    The U_k come from one backward pass of transposed products (``U_k = Gamma_{k+1}^T
    U_{k+1}``), the ``S_k U_k`` from one forward pass in which the blocks of all k
    travel side by side: 2 N products with ``probes`` to ``(N - 1) probes`` columns
    instead of N - 1 products of n x n matrices. Each estimate lies below ``||S_k||_2``
    and above ``||U_k||_F / ||V||_F``; a suffix product dominated by its largest
    singular values (the growth or decay of the modes) is met closely. V is drawn from
    a fixed seed: the same estimates on every run."""
    N, n, _ = gammas.shape
    V = np.random.default_rng(0).standard_normal((n, min(probes, n)))
    U = [V]
    for G in gammas[:0:-1]:                     # U_k = Gamma_{k+1}^T U_{k+1}
        U.append(G.T @ U[-1])
    U = U[::-1]                                 # U[k] = S_k^T V
    p = V.shape[1]
    acc = np.empty((n, 0))
    for j in range(1, N):                       # chain k starts at Gamma_{k+1}
        acc = gammas[j] @ np.hstack([acc, U[j - 1]])
    out = np.ones(N)
    for k in range(N - 1):
        top = np.linalg.norm(acc[:, k * p:(k + 1) * p])
        out[k] = top / max(float(np.linalg.norm(U[k])), 1e-300)
    return 1.1 * out


def norm2_estimate(gammas: np.ndarray, iterations: int = 6) -> np.ndarray:
    """(N,) estimates of ||Gamma_i||_2 by power iteration on Gamma^T Gamma (x 1.1)."""
    N, n, _ = gammas.shape
    v = np.ones((N, n, 1)) / np.sqrt(n)
    v[:, ::2] *= -0.7
    for _ in range(iterations):
        w = np.transpose(gammas, (0, 2, 1)) @ (gammas @ v)
        nw = np.linalg.norm(w, axis=1, keepdims=True)
        v = w / np.maximum(nw, 1e-300)
    return 1.1 * np.linalg.norm(gammas @ v, axis=(1, 2))


def product(gammas: np.ndarray) -> np.ndarray:
    """Gamma_{N-1} ... Gamma_0 (n, n)."""
    P = gammas[0].copy()
    for G in gammas[1:]:
        P = G @ P
    return P


def group_products(gammas: np.ndarray, L: int) -> list[np.ndarray]:
    """Split the N transfer matrices into L consecutive groups and multiply each."""
    edges = np.linspace(0, gammas.shape[0], L + 1).round().astype(int)
    return [product(gammas[a:b]) for a, b in zip(edges[:-1], edges[1:])]


def lifted_eigenvalues(factors: list[np.ndarray]) -> np.ndarray:
    """Eigenvalues (n,) complex of P_{L-1} ... P_0 from the block-cyclic matrix with
    P_l in block (l+1, l) and P_{L-1} in block (0, L-1), whose L n eigenvalues are the
    L-th roots of the multipliers (:func:`roots_to_multipliers`)."""
    L, n = len(factors), factors[0].shape[0]
    if L == 1:
        return np.linalg.eigvals(factors[0])
    C = np.zeros((L * n, L * n))
    for l, P in enumerate(factors):
        r = ((l + 1) % L) * n
        C[r:r + n, l * n:(l + 1) * n] = P
    return roots_to_multipliers(sla.eigvals(C, check_finite=False), L, n)


def _wrap(x):
    """Angles in (-pi, pi]."""
    return -np.angle(np.exp(-1j * np.asarray(x)))


def roots_to_multipliers(z: np.ndarray, L: int, n: int) -> np.ndarray:
    """The n multipliers from the L n eigenvalues ``z`` of a block-cyclic matrix.

    The L roots of one multiplier mu have the same L-th power, so the powers
    ``w = z^L`` fall into n groups of L nearly equal values. They are compared in
    logarithms, ``ln w = L ln z`` (relative distances, no overflow:
    ``|ln|w_j| - ln|w_a|| + |arg w_j - arg w_a|``, the angle wrapped), and grouped
    greedily: the largest ungrouped w (ties by the angle of w, then position) takes the
    L ungrouped values nearest to it (ties by position), and the group's mean in
    logarithms is its multiplier. No sector of ``arg z`` is used: at rounding level the
    roots' arguments are noise, and a sector rule then kept one root too many of one
    multiplier and none of another (a missing member of a complex pair, seen with one
    BLAS kernel and not another); grouping by the powers only mixes roots whose powers
    are within rounding of each other."""
    z = np.asarray(z, complex)
    ln_mod = L * np.log(np.maximum(np.abs(z), np.finfo(float).tiny))
    arg = _wrap(L * np.angle(z))
    free = np.ones(z.size, bool)
    index = np.arange(z.size)
    out = []
    for a in np.lexsort((index, -arg, -ln_mod)):
        if not free[a]:
            continue
        cand = np.flatnonzero(free)
        dist = np.abs(ln_mod[cand] - ln_mod[a]) + np.abs(_wrap(arg[cand] - arg[a]))
        group = cand[np.lexsort((cand, dist))[:L]]
        free[group] = False
        phase = arg[a] + np.mean(_wrap(arg[group] - arg[a]))
        with np.errstate(over="ignore"):
            r = np.exp(np.mean(ln_mod[group]))
        im = r * np.sin(phase) if np.sin(phase) != 0.0 else 0.0
        out.append(complex(r * np.cos(phase), im))
        if len(out) == n:
            break
    return np.array(out)


def _sort(mu: np.ndarray) -> np.ndarray:
    """Multipliers by modulus, descending; of moduli equal to 1e-12 relative (a complex
    pair, or a repeated multiplier whose copies rounding makes differ in the last bits)
    by imaginary part, then real part, descending; imaginary parts below 1e-12 relative
    dropped."""
    mu = np.asarray(mu, complex)
    small = np.abs(mu.imag) <= 1e-12 * np.maximum(np.abs(mu), 1e-300)
    mu = np.where(small, mu.real + 0j, mu)
    mod = np.abs(mu)
    by_mod = np.argsort(-mod, kind="stable")
    gap = np.diff(mod[by_mod]) < -1e-12 * np.maximum(mod[by_mod][:-1], 1e-300)
    group = np.empty(mu.size, dtype=int)
    group[by_mod] = np.concatenate([[0], np.cumsum(gap)]) if mu.size else []
    return mu[np.lexsort((-mu.real, -mu.imag, group))]


def trivial_index(mu: np.ndarray) -> int:
    """Index of the multiplier closest to +1 (the trivial one of autonomous problems)."""
    return int(np.argmin(np.abs(mu - 1.0)))


def eigenvector_at(gammas_full: np.ndarray, gammas: np.ndarray, target: complex):
    """Floquet eigenfunction for the multiplier closest to ``target``.

    Returns (mu, V) with V (N m, n) complex: values at the basis points (point 0 first),
    V_{g+...} from propagating the monodromy eigenvector through the intervals.
    """
    P = product(gammas)
    vals, vecs = np.linalg.eig(P)
    k = int(np.argmin(np.abs(vals - target)))
    v = vecs[:, k]
    N, mn, n = gammas_full.shape
    m = mn // n
    out = np.zeros((N * m, n), complex)
    y = v
    for i in range(N):
        out[i * m] = y
        X = gammas_full[i] @ y
        out[i * m + 1:(i + 1) * m] = X[:-n].reshape(m - 1, n) if m > 1 else out[:0]
        y = X[-n:]
    return vals[k], out

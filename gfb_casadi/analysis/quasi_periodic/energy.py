"""Modal energy exchange over an invariant torus of the linear excited rotor (the
thesis's energy-flow question at anti-resonance; docs/numerics.md).

Definitions (SI; q (n,) m the rotor coordinates, z = (q, q') the state):

- The two interacting modes: the eigenvalues lambda_j = sigma_j + i omega_j (1/s) of
  the unexcited rotor's state matrix A = [[0, I], [-M^-1 K0, -M^-1 D0]] at the point's
  speed (K0 = K + K_b, D0 = C + Omega G + C_b, the bearings at delta = 0); among the
  lowest ``n_modes`` with omega_j > 0, the critical mode c (the least damped: largest
  sigma) and, of the modes the modulation couples to it at first order
  (gfb_casadi/analysis/mode_coupling.py), the mode j whose frequency gap
  |omega_j - omega_c| is nearest Omega_ex (the parametric difference resonance that
  lends the critical mode damping); (a, b) is that pair ordered by frequency,
  omega_a < omega_b.
- Modal parts of the response: the fluctuating state z~ = z - <z> (the mean, the static
  deflection, removed) in the eigenbasis V of A: eta = V^-1 z~, and mode j's part
  z_j = 2 Re(V[:, j] eta_j) (mode and complex conjugate).
- Modal energy E_j = q_j'^T M q_j' / 2 + q_j^T K_s q_j / 2 (J), K_s the symmetric part of
  K0; its mean and maximum over the torus.
- Power transferred by the modulated bearing coupling from mode a to mode b:
  P_ab = < -q_b'^T (dK(theta2) q_a + dC(theta2) q_a') > (W), dK = K_b(delta, theta2) -
  K_b(0), dC likewise: the mean rate of work that the modulation's share of the bearing
  forces caused by mode a's motion does along mode b's velocity; P_ba likewise.
  <.> is the mean over the torus (theta1, theta2) in [0, 2 pi)^2, equal to the time mean
  for incommensurate Omega and Omega_ex; a uniform grid of 2 h + 3 points or more per
  phase makes it exact for the truncated series.
"""
from __future__ import annotations

import numpy as np

from gfb_casadi.analysis.mode_coupling import coupled_partner, modal_coupling

TWO_PI = 2.0 * np.pi


def state_matrix(rotor, Kb0, Cb0, speed) -> np.ndarray:
    """(2n, 2n) SI state matrix of the unexcited rotor (1/s, 1/s^2)."""
    M, K, C, G = (np.asarray(getattr(rotor, a), float) for a in ("M", "K", "C", "G"))
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    return np.block([[np.zeros((n, n)), np.eye(n)],
                     [-Minv @ (K + Kb0), -Minv @ (C + speed * G + Cb0)]])


def interacting_pair(lam, excitation_frequency, n_modes=8, coupling=None):
    """(a, b) indices into lam (2n,) complex eigenvalues (1/s), omega_a < omega_b: the
    least-damped of the lowest n_modes with Im > 0 and the one of them that the
    modulation couples to it (``coupling``: (Gp, Gm) of
    :func:`gfb_casadi.analysis.mode_coupling.modal_coupling`; None: every mode counts)
    whose frequency gap to it is nearest Omega_ex (rad/s); when it couples none (a
    modulation that cannot exchange energy between modes), the nearest gap overall."""
    up = np.flatnonzero(lam.imag > 1e-9 * max(1.0, np.abs(lam).max()))
    up = up[np.argsort(lam.imag[up], kind="stable")][:n_modes]
    if up.size < 2:
        raise ValueError("fewer than two oscillating modes: no interacting pair")
    c = up[int(np.argmax(lam.real[up]))]
    others = up[up != c]
    j = (None if coupling is None
         else coupled_partner(lam, *coupling, c, excitation_frequency, others))
    if j is None:
        gap = np.abs(np.abs(lam.imag[others] - lam.imag[c]) - excitation_frequency)
        j = others[int(np.argmin(gap))]
    return (int(c), int(j)) if lam[c].imag < lam[j].imag else (int(j), int(c))


def modulation_state_matrices(rotor, bm, speed):
    """(Bc, Bs) (2n, 2n) SI: the state-matrix amplitudes of the bearings' modulation at
    delta = 1, ``A(t) = A0 + delta (Bc cos theta2 + Bs sin theta2)``; bm the excited
    model's bearing_matrices(speed, sin, cos, delta) -> (K (n, n) N/m, C (n, n) N s/m)."""
    M = np.asarray(rotor.M, float)
    n = M.shape[0]
    K0, C0 = (np.array(m) for m in bm(speed, 0.0, 1.0, 0.0))
    out = []
    for s, c in ((0.0, 1.0), (1.0, 0.0)):
        K, C = (np.array(m) for m in bm(speed, s, c, 1.0))
        B = np.zeros((2 * n, 2 * n))
        B[n:, :n] = -np.linalg.solve(M, K - K0)
        B[n:, n:] = -np.linalg.solve(M, C - C0)
        out.append(B)
    return tuple(out)


def energy_exchange(model, torus, n_modes=8, grid=None) -> dict:
    """Modal energies and power exchange of the two interacting modes over ``torus``.

    model: a linear TorusModel; torus: its TorusSolution (params speed rad/s,
    excitation_frequency rad/s, delta). Returns {"mode_frequencies" (2,) rad/s,
    "mode_decay_rates" (2,) 1/s (-Re lambda), "energy_mean" (2,) J, "energy_max" (2,) J,
    "power_transfer" (2,) W: (P_ab, P_ba)}; modes ordered (a, b), omega_a < omega_b.
    """
    ex = model.excited
    p = torus.params
    speed, wex, delta = p["speed"], p["excitation_frequency"], p["delta"]
    bm = ex.bearing_matrices()
    Kb0, Cb0 = (np.array(m) for m in bm(speed, 0.0, 1.0, 0.0))
    A = state_matrix(ex.rotor, Kb0, Cb0, speed)
    lam, V, Gp, Gm = modal_coupling(A, *modulation_state_matrices(ex.rotor, bm, speed))
    a, b = interacting_pair(lam, wex, n_modes, (Gp, Gm))
    h1, h2 = torus.harmonics
    N1, N2 = grid or (max(16, 2 * h1 + 3), max(16, 2 * h2 + 3))
    t1 = TWO_PI * np.arange(N1) / N1
    t2 = TWO_PI * np.arange(N2) / N2
    z = torus.evaluate(t1[:, None], t2[None, :]) * model.state_scale()   # (N1, N2, 2n)
    z = z - z.mean(axis=(0, 1))
    eta = np.linalg.solve(V, z.reshape(-1, z.shape[-1]).T)              # (2n, N1 N2)
    n = ex.n
    parts = [2.0 * (V[:, [j]] * eta[j]).real for j in (a, b)]           # (2n, N1 N2)
    M = np.asarray(ex.rotor.M, float)
    Ks = 0.5 * (np.asarray(ex.rotor.K, float) + Kb0)
    Ks = 0.5 * (Ks + Ks.T)
    energy = [0.5 * np.einsum("im,ij,jm->m", zj[n:], M, zj[n:])
              + 0.5 * np.einsum("im,ij,jm->m", zj[:n], Ks, zj[:n]) for zj in parts]
    dK = np.empty((N2, n, n))
    dC = np.empty((N2, n, n))
    for k, th in enumerate(t2):
        Kt, Ct = (np.array(m) for m in bm(speed, np.sin(th), np.cos(th), delta))
        dK[k], dC[k] = Kt - Kb0, Ct - Cb0
    k2 = np.tile(np.arange(N2), N1)                                      # grid -> theta2

    def power(src, dst):
        force = (np.einsum("mij,jm->im", dK[k2], src[:n])
                 + np.einsum("mij,jm->im", dC[k2], src[n:]))
        return float(np.mean(-np.einsum("im,im->m", dst[n:], force)))

    return {"mode_frequencies": np.array([lam[a].imag, lam[b].imag]),
            "mode_decay_rates": -np.array([lam[a].real, lam[b].real]),
            "energy_mean": np.array([e.mean() for e in energy]),
            "energy_max": np.array([e.max() for e in energy]),
            "power_transfer": np.array([power(parts[0], parts[1]),
                                        power(parts[1], parts[0])])}

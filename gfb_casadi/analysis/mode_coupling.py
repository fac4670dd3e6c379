"""First-order coupling of the modes of a linear system by a harmonic modulation: which
mode pairs a parametric excitation can couple at a combination resonance
(docs/numerics.md, "Which modes the excitation couples").

The state equation ``z' = (A + Bc cos(w t) + Bs sin(w t)) z`` has, at order one in the
modulation, the modal equations (``z = sum_k V[:, k] a_k``, ``U^H V = I``)

    a_j' = lam_j a_j + sum_k (Gp[j, k] e^{i w t} + Gm[j, k] e^{-i w t}) a_k,

``Gp = U^H B+ V``, ``Gm = U^H B- V``, ``B+- = (Bc -+ i Bs) / 2``. Near the difference
combination resonance ``w ~ omega_j - omega_c`` (``Im lam_j > Im lam_c``), averaging keeps
``Gp[j, c]`` and ``Gm[c, j]`` only: the slow pair has the exponents

    mu = (lam_c + lam_j - i w) / 2 +- sqrt(((lam_j - i w - lam_c) / 2)^2 + Gp[j, c] Gm[c, j]),

so the excitation moves damping between modes c and j by an amount set by the product
``Gp[j, c] Gm[c, j]`` (1/s^2); where it is zero (e.g. modes of opposite symmetry of a
symmetric rotor whose bearings are modulated in phase) the pair does not interact at
first order, whatever its frequency gap.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

# A pair whose coupling product is below this fraction of the largest product of the
# critical mode with any other mode counts as uncoupled (symmetry zeros are 1e-20 of it).
UNCOUPLED_RATIO = 1e-8


def modal_coupling(A, Bc, Bs):
    """Eigenvalues and coupling matrices of ``A + Bc cos(w t) + Bs sin(w t)``.

    A, Bc, Bs: (m, m) real state matrix and modulation amplitudes (1/s, in any
    consistent time unit). Returns lam (m,) complex eigenvalues of A, V (m, m) its right
    eigenvectors (columns), Gp and Gm (m, m) complex: ``Gp[j, k] = u_j^H B+ v_k`` with the left eigenvectors scaled to
    ``u_j^H v_j = 1`` (B+ = (Bc - i Bs)/2, the e^{+i w t} part), Gm with B-."""
    A = np.asarray(A, float)
    lam, U, V = scipy.linalg.eig(A, left=True, right=True)
    U = U / np.conj(np.einsum("ij,ij->j", U.conj(), V))[None, :]
    Bc, Bs = np.asarray(Bc, float), np.asarray(Bs, float)
    Bp, Bm = 0.5 * (Bc - 1j * Bs), 0.5 * (Bc + 1j * Bs)
    return lam, V, U.conj().T @ Bp @ V, U.conj().T @ Bm @ V


def difference_coupling(lam, Gp, Gm, c, j) -> complex:
    """The coupling product (1/s^2) of modes c and j at their difference combination
    resonance ``w = |omega_j - omega_c|``: ``Gp[hi, lo] Gm[lo, hi]``, hi the mode of the
    higher frequency."""
    hi, lo = (j, c) if lam[j].imag > lam[c].imag else (c, j)
    return complex(Gp[hi, lo] * Gm[lo, hi])


def coupled_partner(lam, Gp, Gm, c, frequency, candidates):
    """The mode of ``candidates`` (indices into lam, Im > 0) coupled to mode c whose
    frequency gap ``|omega_j - omega_c|`` is nearest ``frequency`` (rad/s), or None when
    none is coupled. Coupled: ``|difference_coupling|`` above UNCOUPLED_RATIO of the
    largest over the candidates."""
    others = [int(k) for k in candidates if int(k) != int(c)]
    if not others:
        return None
    strength = np.array([abs(difference_coupling(lam, Gp, Gm, c, k)) for k in others])
    coupled = strength > UNCOUPLED_RATIO * max(strength.max(), np.finfo(float).tiny)
    if not coupled.any():
        return None
    gaps = np.abs(np.abs(lam[others].imag - lam[c].imag) - frequency)
    gaps[~coupled] = np.inf
    return others[int(np.argmin(gaps))]

"""Model reduction of the rotor: Guyan (static) and Craig-Bampton (component modes).

Both build a transformation ``q_full = T q_r`` (T: (ndof_full, n_r)) and project the
matrices, ``M_r = T^T M T`` etc. (thesis 2.4.26-2.4.29). Guyan keeps the master DOFs and
condenses the rest statically; Craig-Bampton keeps the boundary DOFs (static constraint
modes) plus the lowest fixed-interface modes of the interior, and is much more accurate
for the same boundary set. The reduced model has the same interface as a RotorModel
(M, K, G, C) plus T, so modal analysis and the bearing coupling work on it unchanged.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg


from .assembly import BearingCoefficients, NodeLayout, dofs, system_matrices


CLUSTER_TOL = 1e-8   # relative gap below which fixed-interface eigenvalues are equal


@dataclass
class ReducedModel(NodeLayout):
    """Reduced rotor. M, K, G, C: (n_r, n_r); T: (ndof_full, n_r), q_full = T q_r.

    master_dofs: (n_master,) full-model DOF indices kept as physical coordinates (the
    first n_master reduced coordinates, in this order). n_modes: number of extra modal
    coordinates (0 for Guyan). node_positions (n_node,) m, as in the full model.
    """
    M: np.ndarray
    K: np.ndarray
    G: np.ndarray
    C: np.ndarray
    T: np.ndarray
    master_dofs: np.ndarray
    n_modes: int
    node_positions: np.ndarray
    method: str

    def expand(self, q_r: np.ndarray) -> np.ndarray:
        """Full-model vector(s) from reduced ones: (n_r, ...) -> (ndof_full, ...)."""
        return self.T @ q_r


def _split(model, master_dofs) -> tuple[np.ndarray, np.ndarray]:
    masters = np.asarray(master_dofs, dtype=int).ravel()
    if len(np.unique(masters)) != len(masters):
        raise ValueError("master DOFs must be distinct")
    if masters.min() < 0 or masters.max() >= model.ndof:
        raise ValueError("master DOF outside the model")
    slaves = np.setdiff1d(np.arange(model.ndof), masters)
    return masters, slaves


def _project(model, t: np.ndarray, masters: np.ndarray, n_modes: int, method: str) -> ReducedModel:
    def proj(a):
        return t.T @ a @ t
    m, k, c, g = proj(model.M), proj(model.K), proj(model.C), proj(model.G)
    # symmetric (skew for G) to the last bit, whatever the BLAS kernel's rounding
    return ReducedModel((m + m.T) / 2, (k + k.T) / 2, (g - g.T) / 2, (c + c.T) / 2, t,
                        masters, n_modes, np.asarray(model.node_positions), method)


def guyan(model, master_dofs: Sequence[int]) -> ReducedModel:
    """Guyan reduction to ``master_dofs`` (full-model DOF indices, 2.4.28):
    T = [I; -K_ss^-1 K_sm] (rows re-ordered to the full DOF order).

    K_ss must be non-singular: the masters have to restrain the rigid-body motion of the
    slaves (e.g. any two nodes' x and y of a free rotor).
    """
    masters, slaves = _split(model, master_dofs)
    t = np.zeros((model.ndof, len(masters)))
    t[masters, np.arange(len(masters))] = 1.0
    if len(slaves):
        k_ss = model.K[np.ix_(slaves, slaves)]
        k_sm = model.K[np.ix_(slaves, masters)]
        t[slaves] = -scipy.linalg.solve(k_ss, k_sm, assume_a="sym")
    return _project(model, t, masters, 0, "guyan")


def component_modes(model, boundary_dofs: Sequence[int], n_modes: int) -> ReducedModel:
    """Craig-Bampton reduction: boundary DOFs plus ``n_modes`` fixed-interface modes.

    T = [[I, 0], [Psi, Phi]] with constraint modes Psi = -K_ii^-1 K_ib and Phi the lowest
    mass-normalised eigenvectors of (K_ii, M_ii) (the interior with the boundary DOFs
    clamped). Reduced coordinates: the boundary DOFs (in the given order), then the modal
    amplitudes. ``n_modes`` is rounded up to the end of a cluster of equal eigenvalues
    (x/y pairs, symmetric substructures) so that the basis does not depend on the
    arbitrary choice of eigenvectors inside a degenerate eigenspace; ``n_modes`` of the
    result says how many were kept.
    """
    masters, interior = _split(model, boundary_dofs)
    n_modes = int(min(max(n_modes, 0), len(interior)))
    phi = np.zeros((len(interior), 0))
    psi = np.zeros((len(interior), len(masters)))
    if len(interior):
        k_ii = model.K[np.ix_(interior, interior)]
        psi = -scipy.linalg.solve(k_ii, model.K[np.ix_(interior, masters)], assume_a="sym")
        if n_modes:
            w2, vec = scipy.linalg.eigh(k_ii, model.M[np.ix_(interior, interior)])
            while n_modes < len(w2) and w2[n_modes] - w2[n_modes - 1] <= CLUSTER_TOL * w2[n_modes]:
                n_modes += 1
            phi = vec[:, :n_modes]
    t = np.zeros((model.ndof, len(masters) + n_modes))
    t[masters, np.arange(len(masters))] = 1.0
    t[interior, :len(masters)] = psi
    t[interior, len(masters):] = phi
    return _project(model, t, masters, n_modes, "component_modes")


def reduce(model, method: str, master_nodes: Sequence[int], n_modes: int = 0) -> ReducedModel:
    """Reduce to all four DOFs of ``master_nodes`` by ``method`` in {"guyan",
    "component_modes"} (n_modes fixed-interface modes for the latter)."""
    masters = dofs(sorted(set(int(n) for n in master_nodes)))
    if method == "guyan":
        return guyan(model, masters)
    if method == "component_modes":
        return component_modes(model, masters, n_modes)
    raise ValueError(f"unknown reduction method {method!r}")


def damped_frequencies(model, bearings: Sequence[BearingCoefficients], speed: float,
                       n_modes: int) -> np.ndarray:
    """The lowest ``n_modes`` damped natural frequencies [rad/s] of a full or reduced
    model on its bearings at ``speed`` [rad/s]: the imaginary parts > 0 of the
    state-space eigenvalues of the oscillating modes, ascending (a light-weight version
    of analysis.modal.eigen, with the same rule for overdamped modes)."""
    m, d, k = system_matrices(model, bearings, speed)
    n = m.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-k, -d]])
    b = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), m]])
    lam = scipy.linalg.eigvals(a, b)
    lam = lam[np.isfinite(lam)]
    # as analysis.modal.eigen: real eigenvalues and pairs with damping ratio >= 0.999
    # (overdamped element modes turned complex by gyroscopic coupling) left out
    osc = (lam.imag > 1e-7 * np.abs(lam)) & (-lam.real < 0.999 * np.abs(lam))
    w = np.sort(lam.imag[osc])
    return w[:n_modes]


@dataclass(frozen=True)
class FrequencyError:
    """Reduced vs full damped natural frequencies (n_mode,) [rad/s] and relative error
    (reduced - full) / full [-] at one speed."""
    speed: float
    full: np.ndarray
    reduced: np.ndarray
    relative_error: np.ndarray


def frequency_error(model, reduced: ReducedModel, bearings: Sequence[BearingCoefficients],
                    speed: float, n_modes: int) -> FrequencyError:
    """Compare the first ``n_modes`` damped natural frequencies of the reduced model
    with the full model, both on ``bearings`` at ``speed`` [rad/s]."""
    full = damped_frequencies(model, bearings, speed, n_modes)
    red = damped_frequencies(reduced, bearings, speed, n_modes)
    n = min(len(full), len(red))
    full, red = full[:n], red[:n]
    return FrequencyError(float(speed), full, red, (red - full) / full)

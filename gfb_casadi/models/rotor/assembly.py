"""Rotor assembly (thesis 2.4): disks, the global matrices, static loads, and the
rotor on linear bearings (``system_matrices``).

DOFs and axes: :mod:`gfb_casadi.conventions`; element matrices: :mod:`.element`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.linalg

from gfb_casadi.conventions import N_DOF_NODE, PHI_X, PHI_Y, X, Y

from .element import ShaftSection, element_matrices, element_properties


@dataclass(frozen=True)
class Disk:
    """Rigid disk at a node: mass [kg], polar and diametral inertia [kg m^2]."""
    node: int
    mass: float
    polar_inertia: float
    diametral_inertia: float


@dataclass(frozen=True)
class BearingCoefficients:
    """Linear bearing at ``node``: ``coefficients(speed) -> (K (2,2) N/m, C (2,2) N s/m)``.

    Rows/columns are the node's (x, y); the force on the shaft is ``-K @ [x, y] - C @ [x', y']``.
    A frequency-dependent bearing also has ``at_whirl(speed, nu)``: K, C for a motion
    whirling at nu (rad/s), and ``whirl_slope(speed, nu)``: their derivatives in nu;
    ``coefficients`` is then its synchronous value (nu = speed).
    """
    node: int
    coefficients: Callable[[float], tuple[np.ndarray, np.ndarray]]
    at_whirl: Callable[[float, float], tuple[np.ndarray, np.ndarray]] | None = None
    whirl_slope: Callable[[float, float], tuple[np.ndarray, np.ndarray]] | None = None


def constant_bearing(node: int, stiffness, damping) -> BearingCoefficients:
    """A speed-independent bearing from (2,2) stiffness [N/m] and damping [N s/m] arrays."""
    k = np.array(stiffness, dtype=float).reshape(2, 2)
    c = np.array(damping, dtype=float).reshape(2, 2)
    return BearingCoefficients(int(node), lambda speed: (k, c))


def disk_from_geometry(node: int, outer_diameter: float, inner_diameter: float,
                       width: float, density: float) -> Disk:
    """Disk of a uniform hollow cylinder (diameters and width in m, density kg/m^3).

    m = rho pi (Do^2 - Di^2) w / 4, Ip = m (Do^2 + Di^2) / 8, Id = Ip / 2 + m w^2 / 12.
    """
    do, di = float(outer_diameter), float(inner_diameter)
    if not (do > di >= 0.0 and width > 0.0 and density > 0.0):
        raise ValueError("disk needs outer_diameter > inner_diameter >= 0, width > 0, density > 0")
    mass = density * np.pi * (do**2 - di**2) * width / 4.0
    polar = mass * (do**2 + di**2) / 8.0
    diametral = polar / 2.0 + mass * width**2 / 12.0
    return Disk(int(node), mass, polar, diametral)



# --------------------------------------------------------------------------- assembly


def dofs(nodes: Sequence[int] | int, kinds: Sequence[int] = (X, Y, PHI_X, PHI_Y)) -> np.ndarray:
    """Global DOF indices ``4*node + k`` of the given nodes and kinds, sorted (int array)."""
    nodes = np.atleast_1d(np.asarray(nodes, dtype=int))
    return np.sort((N_DOF_NODE * nodes[:, None] + np.asarray(kinds, dtype=int)[None, :]).ravel())


class NodeLayout:
    """Node count and full-model DOF count of a rotor (``node_positions`` (n_node,) m)."""

    @property
    def n_node(self) -> int:
        return len(self.node_positions)

    @property
    def ndof(self) -> int:
        """DOFs of the full model, ``4 n_node`` (a reduced model's size is ``M.shape[0]``)."""
        return N_DOF_NODE * self.n_node


@dataclass
class RotorModel(NodeLayout):
    """Assembled rotor. Matrices (ndof, ndof) in SI; ndof = 4 * n_node.

    M mass, K stiffness, G gyroscopic (skew; force ``speed * G @ qdot`` on the left),
    C = alpha M + beta K Rayleigh damping. node_positions (n_node,) m from the left end.
    """
    M: np.ndarray
    K: np.ndarray
    G: np.ndarray
    C: np.ndarray
    node_positions: np.ndarray
    disks: tuple = field(default_factory=tuple)
    rayleigh_alpha: float = 0.0
    rayleigh_beta: float = 0.0

    @property
    def total_mass(self) -> float:
        """Rotor mass [kg] (shaft and disks), from the rigid translation of M."""
        r = np.zeros(self.ndof)
        r[X::N_DOF_NODE] = 1.0
        return float(r @ self.M @ r)

    def gravity_load(self, g: float = 9.81) -> np.ndarray:
        """Consistent gravity load (ndof,) [N, N m] for gravity g [m/s^2] along -y:
        ``-g M r_y`` with r_y the rigid unit translation in y."""
        r = np.zeros(self.ndof)
        r[Y::N_DOF_NODE] = 1.0
        return -g * (self.M @ r)

    def static_deflection(self, bearing_nodes: Sequence[int], g: float = 9.81):
        """Static sag under gravity with the bearing nodes' y pinned (rigid supports).

        Returns (q (ndof,) m/rad, reactions (n_bearing,) N upward). Solves the y-z plane
        only (2.4.21-2.4.23); works for any number >= 2 of distinct bearing nodes, so
        statically indeterminate supports are handled exactly.
        """
        nodes = [int(n) for n in bearing_nodes]
        if len(set(nodes)) < 2:
            raise ValueError("static reactions need at least two distinct bearing nodes")
        plane = dofs(range(self.n_node), (Y, PHI_X))
        pinned = N_DOF_NODE * np.asarray(sorted(set(nodes))) + Y
        free = np.setdiff1d(plane, pinned)
        f = self.gravity_load(g)
        q = np.zeros(self.ndof)
        q[free] = scipy.linalg.solve(self.K[np.ix_(free, free)], f[free], assume_a="sym")
        reaction_by_node = self.K[pinned][:, free] @ q[free] - f[pinned]
        lookup = dict(zip(sorted(set(nodes)), reaction_by_node))
        return q, np.array([lookup[n] for n in nodes])

    def static_reactions(self, bearing_nodes: Sequence[int], g: float = 9.81) -> np.ndarray:
        """Upward bearing forces (n_bearing,) [N] holding the rotor against gravity g
        [m/s^2], bearings rigid in y at their nodes (thesis 2.4.21-2.4.24). A node listed
        twice gets its reaction twice (list each bearing once)."""
        return self.static_deflection(bearing_nodes, g)[1]

    def unbalance_force_amplitudes(self, node: int, me: float, phase: float = 0.0) -> np.ndarray:
        """Complex synchronous force per unit speed squared, (ndof,) [kg m].

        The unbalance force at speed Omega is ``F(t) = Re(Omega**2 * f * exp(1j Omega t))``,
        i.e. F_x = me Omega^2 cos(Omega t + phase), F_y = me Omega^2 sin(Omega t + phase)
        (thesis 2.4.37; rotating with the spin). me = mass * eccentricity [kg m].
        """
        f = np.zeros(self.ndof, dtype=complex)
        f[N_DOF_NODE * node + X] = me * np.exp(1j * phase)
        f[N_DOF_NODE * node + Y] = -1j * me * np.exp(1j * phase)
        return f


def assemble_rotor(sections: Sequence[ShaftSection], disks: Sequence[Disk] = (),
                   rayleigh_alpha: float = 0.0, rayleigh_beta: float = 0.0) -> RotorModel:
    """Assemble shaft sections (left to right, each split into equal elements) and disks.

    Nodes are numbered from 0 at the left end; section k ends at the node after its last
    element. C = alpha M + beta K (2.4.18), alpha [1/s], beta [s].
    """
    props = []
    for s in sections:
        if s.elements < 1 or s.length <= 0:
            raise ValueError("each section needs length > 0 and elements >= 1")
        le = s.length / s.elements
        props += [element_properties(s, le)] * s.elements
    n_node = len(props) + 1
    ndof = N_DOF_NODE * n_node
    m = np.zeros((ndof, ndof))
    k = np.zeros((ndof, ndof))
    g = np.zeros((ndof, ndof))
    for e, p in enumerate(props):
        me, ke, ge = element_matrices(p)
        sl = slice(N_DOF_NODE * e, N_DOF_NODE * e + 8)
        m[sl, sl] += me
        k[sl, sl] += ke
        g[sl, sl] += ge
    for d in disks:
        if not 0 <= d.node < n_node:
            raise ValueError(f"disk node {d.node} outside 0..{n_node - 1}")
        i = N_DOF_NODE * d.node
        m[i + X, i + X] += d.mass
        m[i + Y, i + Y] += d.mass
        m[i + PHI_X, i + PHI_X] += d.diametral_inertia
        m[i + PHI_Y, i + PHI_Y] += d.diametral_inertia
        g[i + PHI_X, i + PHI_Y] += d.polar_inertia
        g[i + PHI_Y, i + PHI_X] -= d.polar_inertia
    positions = np.concatenate([[0.0], np.cumsum([p.length for p in props])])
    c = rayleigh_alpha * m + rayleigh_beta * k
    return RotorModel(m, k, g, c, positions, tuple(disks), rayleigh_alpha, rayleigh_beta)


# --------------------------------------------------------------------------- bearings


def basis(model) -> np.ndarray | None:
    """The (ndof_full, n_reduced) transformation of a reduced model, None for a full one."""
    return getattr(model, "T", None)


def bearing_matrices(model, bearings: Sequence[BearingCoefficients], speed: float,
                     whirl: float | None = None):
    """Bearing stiffness and damping (n, n) in the model's coordinates at ``speed`` [rad/s]
    (frequency-dependent bearings at the whirl frequency ``whirl`` [rad/s] if given).

    For a reduced model (``model.T``, (ndof_full, n)) they are projected: T_b^T K T_b with
    T_b the (2, n) rows of T at the bearing node's (x, y).
    """
    t = basis(model)
    n = model.M.shape[0]
    kb = np.zeros((n, n))
    cb = np.zeros((n, n))
    for b in bearings:
        if whirl is not None and b.at_whirl is not None:
            kxy, cxy = b.at_whirl(speed, whirl)
        else:
            kxy, cxy = b.coefficients(speed)
        rows = N_DOF_NODE * b.node + np.array([X, Y])
        if t is None:
            kb[np.ix_(rows, rows)] += kxy
            cb[np.ix_(rows, rows)] += cxy
        else:
            tb = t[rows]
            kb += tb.T @ np.asarray(kxy) @ tb
            cb += tb.T @ np.asarray(cxy) @ tb
    return kb, cb


def system_matrices(model, bearings: Sequence[BearingCoefficients], speed: float,
                    whirl: float | None = None):
    """(M, D, K) of ``M q'' + D q' + K q = F`` at ``speed``: D = C + speed G + C_b,
    K = K + K_b (bearings at the whirl frequency ``whirl``, see bearing_matrices). Works
    for a RotorModel and for a reduced model alike."""
    kb, cb = bearing_matrices(model, bearings, speed, whirl)
    return model.M, model.C + speed * model.G + cb, model.K + kb


def iso1940_unbalance(grade_mm_per_s: float, rotor_mass: float, service_speed: float) -> float:
    """Permissible residual unbalance m*e [kg m] of ISO 1940-1 balance grade G
    [mm/s] for a rotor of mass [kg] at its maximum service speed [rad/s]:
    e_per = G / Omega (G in m/s), U = m e_per."""
    if service_speed <= 0:
        raise ValueError("service_speed must be > 0 rad/s")
    return rotor_mass * grade_mm_per_s * 1e-3 / service_speed

"""Finite-difference operators of the compressible isothermal Reynolds equation.

The dimensionless Reynolds equation of a gas bearing (thesis (2.1.11) and (2.2.3), with
the axial factor ``(R/L_b)**2`` (docs/models.md), not the printed ``R/L_b``) reads, in
conservative form,

    d/dtheta( p h^3 dp/dtheta ) + (R/L)^2 d/dz( p h^3 dp/dz ) - Lambda d/dtheta(p h)
        - sigma d/dtau(p h) = 0                                                   (*)

with ``p = p/p0``, ``h = h/c_r``, ``z = z/L_b``, ``theta`` the angle from the rotor's
horizontal x axis (counter-clockwise towards y), and ``Lambda`` the bearing number
``6 mu Omega R^2 / (p0 c^2)`` (linear model) or ``Omega_bar`` (transient model, thesis
(2.1.11) with ``tau = Lambda t``). ``sigma`` is 2 (transient model, (2.1.11)) or
``2 Lambda gamma`` (perturbation model, (2.2.3)); the operators here leave it to the caller.

Grid. The foil runs from ``theta_start = chi`` to ``chi + 2 pi``; ``n_theta`` intervals,
nodes ``theta_i = chi + i dtheta``, ``i = 0..n_theta``. Axially ``n_z`` intervals,
either over the whole bearing ``z in [-1/2, 1/2]`` (``z_lower="dirichlet"``: p = 1 on
both edges) or over the half ``z in [0, 1/2]`` with symmetry ``dp/dz = 0`` at ``z = 0``
(``z_lower="symmetry"``, node ``j = 0`` is the mid-plane). A nodal field is an array of
shape ``(n_theta + 1, n_z + 1)``, index ``[i, j]``; an axially reduced (1-D) model uses
shape ``(n_theta + 1, 1)`` and only the theta operators.

Everything is written for CasADi matrices (SX or MX, elementwise ``*``), so residuals and
their exact sparse Jacobians come from CasADi; the same code accepts ``casadi.DM``.

Discretisation (finite volumes on the nodes, i.e. the conservative form of (2.1.20)):
the theta flux through the face ``i + 1/2`` of ``a du/dtheta - b u`` is

- ``"upwind"`` (the thesis's backward difference (2.1.21), first order):
  ``a_f (u[i+1] - u[i]) / dtheta - (b u)[i]`` (for ``b >= 0``; mirrored for ``b < 0``);
- ``"central"`` (second order): ``a_f (u[i+1] - u[i]) / dtheta - ((b u)[i] + (b u)[i+1]) / 2``;
(Exponential fitting of ``p`` with the face film, ``B(Pe) = Pe / (exp(Pe) - 1)``, was
tried and dropped: at large ``Lambda`` it conserves ``h_face p`` instead of ``p h`` and is
first order, worse than both schemes here in the limit ``p h -> const``.)

``a_f`` is the arithmetic mean of the nodal coefficient at the face. For the
Reynolds equation ``a = p h^3``, ``b = Lambda h``, ``u = p``.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .options import SCHEMES



class ReynoldsGrid:
    """The (theta, z) grid of the foil.

    Attributes
    ----------
    theta : (n_theta + 1,) rad, ``chi + i * dtheta``.
    z : (n_z + 1,) dimensionless ``z / L_b``.
    dtheta, dz : mesh sizes (rad, dimensionless).
    weights : (n_theta + 1, n_z + 1) trapezoidal weights of ``integral dtheta dz`` over the
        *whole* bearing (``z`` from -1/2 to 1/2; doubled when ``z_lower == "symmetry"``).
    interior_shape : shape of the block of unknown nodes, ``(n_theta - 1, n_z - 1)``
        (Dirichlet) or ``(n_theta - 1, n_z)`` (symmetry: rows i = 1..n_theta-1, columns
        j = 0..n_z-1). Unknown vectors are that block flattened row-major (j fastest).
    """

    def __init__(self, n_theta: int, n_z: int, theta_start: float = 0.0,
                 z_lower: str = "dirichlet"):
        n_theta, n_z = int(n_theta), int(n_z)
        if n_theta < 4:
            raise ValueError(f"mesh too coarse: n_theta = {n_theta}, need >= 4")
        if z_lower not in ("dirichlet", "symmetry"):
            raise ValueError(f"z_lower must be 'dirichlet' or 'symmetry', got {z_lower!r}")
        if n_z < (2 if z_lower == "dirichlet" else 1):
            raise ValueError(f"mesh too coarse: n_z = {n_z}")
        self.n_theta, self.n_z, self.z_lower = n_theta, n_z, z_lower
        self.theta_start = float(theta_start)
        self.dtheta = 2.0 * np.pi / n_theta
        self.theta = self.theta_start + self.dtheta * np.arange(n_theta + 1)
        z0 = -0.5 if z_lower == "dirichlet" else 0.0
        self.dz = (0.5 - z0) / n_z
        self.z = z0 + self.dz * np.arange(n_z + 1)
        wt = np.full(n_theta + 1, self.dtheta)
        wt[[0, -1]] *= 0.5
        wz = np.full(n_z + 1, self.dz)
        wz[[0, -1]] *= 0.5
        if z_lower == "symmetry":
            wz *= 2.0
        self.weights = np.outer(wt, wz)
        self.j_first = 1 if z_lower == "dirichlet" else 0
        self.interior_shape = (n_theta - 1, n_z - self.j_first)
        self.n_interior = self.interior_shape[0] * self.interior_shape[1]

    @property
    def shape(self):
        """Shape of a nodal field, ``(n_theta + 1, n_z + 1)``."""
        return (self.n_theta + 1, self.n_z + 1)

    # --- unknown vector <-> nodal field ------------------------------------------------
    def interior_mask(self) -> np.ndarray:
        """(n_theta + 1, n_z + 1) bool, True on the unknown nodes."""
        m = np.zeros(self.shape, bool)
        m[1:-1, self.j_first:-1] = True
        return m

    def field(self, interior, boundary=1.0):
        """Nodal CasADi field from the unknown vector ``interior`` (n_interior,), with the
        Dirichlet value ``boundary`` on the foil ends and axial edge(s)."""
        ni, nj = self.interior_shape
        block = ca.reshape(interior, nj, ni).T          # row-major unknowns
        f = boundary * ca.DM.ones(*self.shape)
        if isinstance(interior, (ca.SX, ca.MX)):
            f = type(interior)(f)
        f[1:-1, self.j_first:-1] = block
        return f

    def field_np(self, interior, boundary=1.0) -> np.ndarray:
        """numpy version of :meth:`field`."""
        f = np.full(self.shape, float(boundary)) if np.isrealobj(interior) else \
            np.full(self.shape, complex(boundary))
        f[1:-1, self.j_first:-1] = np.asarray(interior).reshape(self.interior_shape)
        return f

    def interior(self, block):
        """Row-major vector of a CasADi interior block (shape ``interior_shape``)."""
        return ca.vec(block.T)

    def interior_np(self, f: np.ndarray) -> np.ndarray:
        """Unknown-node values (n_interior,) of a numpy nodal field."""
        return np.asarray(f)[1:-1, self.j_first:-1].reshape(-1)

    # --- operators -----------------------------------------------------------------------
    def theta_flux(self, a, u, b, scheme: str = "central"):
        """Face flux of ``a du/dtheta - b u`` through faces ``i + 1/2``, i = 0..n_theta-1.

        a, u, b : nodal (n_theta + 1, m); returns (n_theta, m). See the module docstring
        for the two schemes; ``b`` may have either sign.
        """
        return theta_flux(a, u, b, self.dtheta, scheme)

    def theta_divergence(self, flux):
        """(flux[i+1/2] - flux[i-1/2]) / dtheta at nodes i = 1..n_theta-1: (n_theta-1, m)."""
        return (flux[1:, :] - flux[:-1, :]) / self.dtheta

    def z_diffusion(self, a, u):
        """``d/dz(a du/dz)`` at the unknown columns: (n_theta + 1, n_z - j_first).

        Dirichlet: columns j = 1..n_z-1; symmetry: j = 0..n_z-1, the mirror node
        ``u[-1] = u[1]`` (``du/dz = 0`` at z = 0) gives ``2 a_f (u[1] - u[0]) / dz^2`` at j = 0.
        """
        af = 0.5 * (a[:, 1:] + a[:, :-1])
        flux = af * (u[:, 1:] - u[:, :-1]) / self.dz       # faces j + 1/2, (.., n_z)
        div = (flux[:, 1:] - flux[:, :-1]) / self.dz       # nodes j = 1..n_z-1
        if self.z_lower == "symmetry":
            div = ca.horzcat(2.0 * flux[:, 0] / self.dz, div)
        return div

    def reynolds(self, p, h, bearing_number, axial_factor, scheme="central"):
        """Steady part of (*) at the unknown nodes, shape ``interior_shape``:

        ``d/dtheta(p h^3 dp/dtheta) + axial_factor d/dz(p h^3 dp/dz) - Lambda d/dtheta(p h)``

        p, h : nodal (n_theta + 1, n_z + 1) CasADi; ``axial_factor = (R / L_b)**2``.
        The time-derivative term ``- sigma (h dp/dtau + p dh/dtau)`` is left to the caller
        (evaluate it at the unknown nodes, ``f[1:-1, j_first:-1]``).
        """
        a = p * h ** 3
        ft = self.theta_flux(a, p, bearing_number * h, scheme)
        res = self.theta_divergence(ft)[:, self.j_first:-1]
        if self.n_z > 0:
            res = res + axial_factor * self.z_diffusion(a, p)[1:-1, :]
        return res

    def integrate(self, f):
        """``integral integral f dtheta dz`` over the whole bearing (trapezoid), for numpy
        or CasADi nodal fields."""
        if isinstance(f, np.ndarray):
            return float(np.sum(self.weights * f)) if np.isrealobj(f) else \
                complex(np.sum(self.weights * f))
        return ca.sum1(ca.sum2(ca.DM(self.weights) * f))


def theta_flux(a, u, b, dtheta, scheme="central"):
    """Face flux of ``a du/dtheta - b u`` on a 1-D nodal direction (axis 0).

    a, u, b : (n + 1, m) nodal CasADi matrices; returns (n, m) at faces i + 1/2.
    """
    af = 0.5 * (a[1:, :] + a[:-1, :])
    du = (u[1:, :] - u[:-1, :]) / dtheta
    c = b * u
    if scheme == "central":
        conv = 0.5 * (c[1:, :] + c[:-1, :])
    elif scheme == "upwind":
        # upstream node for b >= 0 (the thesis's backward difference), downstream otherwise
        pos = 0.5 * (1 + ca.sign(b[:-1, :]))
        conv = pos * c[:-1, :] + (1 - pos) * c[1:, :]
    else:
        raise ValueError(f"couette scheme must be one of {SCHEMES}, got {scheme!r}")
    return af * du - conv


def smooth_max(x, width):
    """``(x + sqrt(x^2 + d^2)) / 2``: smooth ``max(x, 0)`` with width ``d``
    (error <= d/2, at x = 0). Works on CasADi and numpy inputs."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return 0.5 * (x + ca.sqrt(x ** 2 + width ** 2))
    x = np.asarray(x)
    return 0.5 * (x + np.sqrt(x ** 2 + width ** 2))


def smooth_max_slope(x, width):
    """Derivative of :func:`smooth_max` (numpy)."""
    x = np.asarray(x)
    return 0.5 * (1.0 + x / np.sqrt(x ** 2 + width ** 2))

"""Timoshenko rotating beam element (thesis 2.4): materials, sections, element matrices.

Thesis section 2.4 (after Nelson 1980, "A finite rotating shaft element using Timoshenko
beam theory", J. Mech. Design 102). The element matrices are *derived here from the
energies* by Gauss quadrature of the interdependent (shear-deformable) shape functions,
not copied from the printed matrices (2.4.7), (2.4.13), (2.4.15), whose signs are
partly garbled; tests compare the result with the closed forms.

Conventions
-----------
- z is the shaft axis (from the left end), x horizontal, y vertical (up); spin about +z.
- DOFs per node ``[x, y, phi_x, phi_y]``, global index ``4*node + k``. ``phi_x`` and
  ``phi_y`` are right-handed rotations of the cross-section about the x and y axes, so in
  the Euler-Bernoulli limit ``phi_y = dx/dz`` and ``phi_x = -dy/dz``.
- Equations of motion ``M q'' + (C + Omega G + C_b) q' + (K + K_b) q = F``, with G
  skew-symmetric; a disk of polar inertia Ip contributes ``G[phi_x, phi_y] = +Ip``.
- Mass diameters give mass and rotary (diametral, polar) inertia; stiffness diameters
  give the bending stiffness E I, the shear area and the shear factor (Table 2.4.1).
  (The thesis text ties the rotary inertia to the stiffness diameters; physically the
  rotary inertia is that of the mass section, which is what is used here.)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Material:
    """Isotropic material: Young's modulus [Pa], shear modulus [Pa], density [kg/m^3]."""
    youngs_modulus: float
    shear_modulus: float
    density: float


@dataclass(frozen=True)
class ShaftSection:
    """A uniform, possibly hollow, shaft section split into ``elements`` equal elements.

    Diameters in m. ``stiffness_*_diameter`` default to the mass diameters.
    ``shear_factor`` defaults to Cowper's value for the hollow circular stiffness section.
    """
    length: float
    outer_diameter: float
    inner_diameter: float
    elements: int
    material: Material
    stiffness_outer_diameter: float | None = None
    stiffness_inner_diameter: float | None = None
    shear_factor: float | None = None



def cowper_shear_factor(outer_diameter: float, inner_diameter: float,
                        poisson_ratio: float) -> float:
    """Cowper's (1966) shear coefficient of a hollow circular section, m = Di/Do:

    kappa = 6 (1 + nu)(1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2).
    """
    m2 = (inner_diameter / outer_diameter) ** 2
    nu = poisson_ratio
    return 6 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)


# --------------------------------------------------------------------------- element

_GAUSS_Z, _GAUSS_W = np.polynomial.legendre.leggauss(6)   # exact for degree <= 11
_GAUSS_Z = 0.5 * (_GAUSS_Z + 1.0)                          # on zeta in [0, 1]
_GAUSS_W = 0.5 * _GAUSS_W

# Element DOF order [x1, y1, phx1, phy1, x2, y2, phx2, phy2]. Each bending plane uses the
# standard planar vector [w1, theta1, w2, theta2] with theta = dw/dz (EB limit):
#   x-z plane: w = x, theta = phi_y             -> element DOFs (0, 3, 4, 7), signs +
#   y-z plane: w = y, theta = dy/dz = -phi_x     -> element DOFs (1, 2, 5, 6), signs (+,-,+,-)
_PLANE_X = (np.array([0, 3, 4, 7]), np.array([1.0, 1.0, 1.0, 1.0]))
_PLANE_Y = (np.array([1, 2, 5, 6]), np.array([1.0, -1.0, 1.0, -1.0]))


def timoshenko_shape_functions(zeta: np.ndarray, length: float, phi: float):
    """Interdependent Timoshenko shape functions (Nelson 1980) of one bending plane.

    zeta: (n,) dimensionless position z/l. phi = 12 E I / (kappa G A l^2).
    Returns (Nw, dNw, Nt, dNt): (n, 4) translation w, its slope dw/dz, section rotation
    theta and d theta/dz (1/m), acting on the planar vector [w1, theta1, w2, theta2]
    (m, rad, m, rad).
    The shear strain dw/dz - theta is constant along the element.
    """
    z = np.asarray(zeta, dtype=float)[:, None]
    l, d = length, 1.0 + phi
    one = np.ones_like(z)
    nw = np.hstack([1 - 3 * z**2 + 2 * z**3 + phi * (1 - z),
                    l * (z - 2 * z**2 + z**3 + phi / 2 * (z - z**2)),
                    3 * z**2 - 2 * z**3 + phi * z,
                    l * (-z**2 + z**3 - phi / 2 * (z - z**2))]) / d
    nt = np.hstack([6 * (z**2 - z) / l,
                    1 - 4 * z + 3 * z**2 + phi * (1 - z),
                    6 * (z - z**2) / l,
                    -2 * z + 3 * z**2 + phi * z]) / d
    dnw = np.hstack([(-6 * z + 6 * z**2 - phi) / l,
                     1 - 4 * z + 3 * z**2 + phi / 2 * (1 - 2 * z),
                     (6 * z - 6 * z**2 + phi) / l,
                     -2 * z + 3 * z**2 - phi / 2 * (1 - 2 * z)]) / d
    dnt = np.hstack([6 * (2 * z - 1) / l**2 * one,
                     (-4 + 6 * z - phi) / l,
                     6 * (1 - 2 * z) / l**2 * one,
                     (-2 + 6 * z + phi) / l]) / d
    return nw, dnw, nt, dnt


@dataclass(frozen=True)
class ElementProperties:
    """Section properties of one element (SI): length, rho A, rho I (diametral, per unit
    length), rho J (polar, = 2 rho I), E I, kappa G A."""
    length: float
    rho_area: float
    rho_inertia: float
    rho_polar: float
    ei: float
    kga: float

    @property
    def shear_parameter(self) -> float:
        """phi = 12 E I / (kappa G A l^2) (the thesis's e of 2.4.8)."""
        return 12.0 * self.ei / (self.kga * self.length**2)


def element_properties(section: ShaftSection, length: float) -> ElementProperties:
    """Element properties of a section for an element of the given length [m]."""
    mat = section.material
    do_m, di_m = section.outer_diameter, section.inner_diameter
    do_s, di_s = section.stiffness_outer_diameter, section.stiffness_inner_diameter
    do_s = do_m if do_s is None else do_s
    di_s = di_m if di_s is None else di_s
    if not (do_m > di_m >= 0 and do_s > di_s >= 0):
        raise ValueError("section diameters must satisfy outer > inner >= 0")
    area_m = np.pi * (do_m**2 - di_m**2) / 4
    inertia_m = np.pi * (do_m**4 - di_m**4) / 64
    area_s = np.pi * (do_s**2 - di_s**2) / 4
    inertia_s = np.pi * (do_s**4 - di_s**4) / 64
    kappa = section.shear_factor
    if kappa is None:
        nu = mat.youngs_modulus / (2 * mat.shear_modulus) - 1
        kappa = cowper_shear_factor(do_s, di_s, nu)
    rho = mat.density
    return ElementProperties(length, rho * area_m, rho * inertia_m, 2 * rho * inertia_m,
                             mat.youngs_modulus * inertia_s, kappa * mat.shear_modulus * area_s)


def _plane_operators(p: ElementProperties):
    """Planar (4,4) matrices from the energies by quadrature on the planar vector.

    Returns (K, M_translation, M_rotation, R) where R = int rho J Nt^T Nt dz is the
    kernel of the gyroscopic matrix.
    """
    l, phi = p.length, p.shear_parameter
    nw, dnw, nt, dnt = timoshenko_shape_functions(_GAUSS_Z, l, phi)
    w = _GAUSS_W * l                                        # dz = l dzeta
    gamma = dnw - nt                                        # shear strain operator
    k = p.ei * (dnt.T * w) @ dnt + p.kga * (gamma.T * w) @ gamma
    mt = p.rho_area * (nw.T * w) @ nw
    mr = p.rho_inertia * (nt.T * w) @ nt
    r = p.rho_polar * (nt.T * w) @ nt
    return k, mt, mr, r


def _embed(plane, mat4: np.ndarray) -> np.ndarray:
    idx, s = plane
    out = np.zeros((8, 8))
    out[np.ix_(idx, idx)] = s[:, None] * mat4 * s[None, :]
    return out


def element_matrices(p: ElementProperties):
    """Element matrices (8, 8) in DOF order [x1, y1, phx1, phy1, x2, y2, phx2, phy2].

    Returns (M, K, G): consistent mass with rotary inertia [kg, kg m, kg m^2],
    stiffness with shear deformation [N/m, N, N m], gyroscopic (skew) [kg m^2 ...] with
    the gyroscopic force ``Omega G q'`` on the left-hand side.

    G follows from the spin term of the kinetic energy, rho J Omega phi_x' phi_y per unit
    length (Lagrangian), giving ``G = A - A^T`` with ``A = int rho J a^T b dz``, where
    phi_x = a q and phi_y = b q.
    """
    k4, mt4, mr4, r4 = _plane_operators(p)
    k = _embed(_PLANE_X, k4) + _embed(_PLANE_Y, k4)
    m = _embed(_PLANE_X, mt4 + mr4) + _embed(_PLANE_Y, mt4 + mr4)
    # phi_y = theta_x-plane = Nt @ q[0,3,4,7]; phi_x = -theta_y-plane = -Nt @ (s * q[1,2,5,6])
    ix, _ = _PLANE_X
    iy, sy = _PLANE_Y
    a = np.zeros((4, 8))                 # phi_x coefficient rows mapped through the planar basis
    b = np.zeros((4, 8))
    a[np.arange(4), iy] = -sy            # phi_x = Nt @ (a q)
    b[np.arange(4), ix] = 1.0            # phi_y = Nt @ (b q)
    amat = a.T @ r4 @ b
    g = amat - amat.T
    return m, k, g

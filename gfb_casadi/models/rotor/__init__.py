"""The finite-element rotor (thesis 2.4): Timoshenko elements (:mod:`.element`), assembly
with disks and the coupling to linear bearings (:mod:`.assembly`), and Guyan and
Craig-Bampton reduction (:mod:`.reduction`)."""
from gfb_casadi.conventions import N_DOF_NODE, PHI_X, PHI_Y, X, Y

from .assembly import (BearingCoefficients, Disk, RotorModel, assemble_rotor, basis,
                       bearing_matrices, constant_bearing, disk_from_geometry, dofs,
                       iso1940_unbalance, system_matrices)
from .element import Material, ShaftSection, cowper_shear_factor, element_matrices

__all__ = ["N_DOF_NODE", "X", "Y", "PHI_X", "PHI_Y", "Material", "ShaftSection", "Disk",
           "RotorModel", "assemble_rotor", "BearingCoefficients", "constant_bearing",
           "system_matrices", "bearing_matrices", "basis", "dofs", "disk_from_geometry",
           "cowper_shear_factor", "element_matrices", "iso1940_unbalance"]

"""Conventions shared by every layer: rotor degrees of freedom and their names.

- SI units at every interface (m, kg, s, N, Pa, rad, rad/s).
- Rotor DOFs per node ``[x, y, phi_x, phi_y]`` (:data:`DOF_NAMES`); the global index of
  DOF ``k`` of node ``i`` (0-based from the left end) is ``N_DOF_NODE * i + k``.
  x is horizontal, y vertical (up), the spin about +z.
- State vectors are ordered (displacements, velocities); a rotor coordinate is named
  ``rotor.node<i>.<dof>`` (:func:`coordinate_names`), its velocity ``..._dot``.
"""
from __future__ import annotations

N_DOF_NODE = 4
X, Y, PHI_X, PHI_Y = 0, 1, 2, 3
DOF_NAMES = ("x", "y", "phi_x", "phi_y")


def coordinate_names(master_dofs, n_coordinates: int) -> list[str]:
    """Names of ``n_coordinates`` rotor coordinates: the physical ones of
    ``master_dofs`` (full-model DOF indices) as ``rotor.node3.x``, then the modal ones of
    a component-mode reduction as ``rotor.mode0``, ``rotor.mode1``, ..."""
    names = [f"rotor.node{d // N_DOF_NODE}.{DOF_NAMES[d % N_DOF_NODE]}" for d in master_dofs]
    return names + [f"rotor.mode{k}" for k in range(n_coordinates - len(names))]


def output_node(name: str, bearings) -> tuple[int, int]:
    """(full-model node, axis 0 = x / 1 = y) of an output name ``bearing.<name>.x|y`` or
    ``rotor.node<k>.x|y``; bearings: objects with ``name`` and ``node``."""
    parts = name.split(".")
    if len(parts) != 3 or parts[2] not in ("x", "y"):
        raise ValueError(f"output {name!r}: expected bearing.<name>.x|y or rotor.node<k>.x|y")
    if parts[0] == "bearing":
        match = [b for b in bearings if b.name == parts[1]]
        if not match:
            raise ValueError(f"output {name!r}: no bearing {parts[1]!r}")
        node = match[0].node
    elif parts[0] == "rotor" and parts[1].startswith("node"):
        node = int(parts[1][4:])
    else:
        raise ValueError(f"output {name!r}: unknown kind {parts[0]!r}")
    return node, 0 if parts[2] == "x" else 1

"""cases/thesis_rotor_linear.yaml reproduces the key figures of thesis Table 4.1.2:
slenderness 20, bearing span 0.37 m, E = 70 GPa, rotor mass 2.51 kg, shaft mass 1.11 kg,
rigidly supported Jeffcott frequency 1000 rad/s."""
import pathlib

import numpy as np
import pytest

from gfb_casadi.case import load_case
from gfb_casadi.models.rotor import reduction
from gfb_casadi.models.rotor import (Disk, Material, ShaftSection, assemble_rotor,
                                     constant_bearing)

CASE = pathlib.Path(__file__).resolve().parents[2] / "cases" / "thesis_rotor_linear.yaml"


@pytest.fixture(scope="module")
def thesis():
    case = load_case(CASE)
    r = case.rotor
    sections = [ShaftSection(s.length, s.outer_diameter, s.inner_diameter, s.elements,
                             Material(s.material.youngs_modulus, s.material.shear_modulus,
                                      s.material.density)) for s in r.shaft]
    disks = [Disk(d.node, d.mass, d.polar_inertia, d.diametral_inertia) for d in r.disks]
    model = assemble_rotor(sections, disks)
    bearings = [constant_bearing(b.node, b.stiffness, b.damping) for b in case.bearings]
    return case, model, bearings


def test_geometry_matches_table_4_1_2(thesis):
    case, model, _ = thesis
    shaft = case.rotor.shaft
    length = sum(s.length for s in shaft)
    d = shaft[0].outer_diameter
    assert all(s.outer_diameter == d and s.inner_diameter == 0 for s in shaft)
    assert length / d == pytest.approx(20.0, rel=1e-9)                 # slenderness
    z = model.node_positions
    nodes = [b.node for b in case.bearings]
    assert z[nodes[1]] - z[nodes[0]] == pytest.approx(0.37, rel=1e-9)  # bearing span
    e = shaft[0].material.youngs_modulus
    assert e == 70e9
    shaft_mass = sum(s.material.density * np.pi * d**2 / 4 * s.length for s in shaft)
    assert shaft_mass == pytest.approx(1.11, rel=3e-3)
    assert model.total_mass == pytest.approx(2.51, rel=1e-3)
    k = 48 * e * np.pi * d**4 / 64 / 0.37**3
    assert np.sqrt(k / model.total_mass) == pytest.approx(1000.0, rel=3e-3)
    # element length / stiffness diameter within the thesis's 0.05 - 0.8 (sec. 2.4)
    ratios = np.diff(z) / d
    assert ratios.min() > 0.05 and ratios.max() < 0.8
    # the bearings carry the weight equally (symmetric rotor)
    r = model.static_reactions(nodes, case.rotor.gravity)
    assert r == pytest.approx([model.total_mass * 9.81 / 2] * 2, rel=1e-9)


def test_component_modes_beat_guyan_on_the_thesis_rotor(thesis):
    """Bearing + disk nodes as masters (benchmarks/reduction_table.py, set A)."""
    _, model, bearings = thesis
    nodes = [5, 11, 17, 23]
    for speed in (0.0, 1000.0):
        g = reduction.frequency_error(model, reduction.reduce(model, "guyan", nodes),
                                      bearings, speed, 8)
        cb = reduction.frequency_error(
            model, reduction.reduce(model, "component_modes", nodes, 8), bearings, speed, 8)
        assert np.all(g.relative_error > 0) and np.all(cb.relative_error > -1e-9)
        assert np.all(np.abs(cb.relative_error) < np.abs(g.relative_error))
        assert np.max(np.abs(cb.relative_error)) < 1e-3

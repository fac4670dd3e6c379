"""Valid cases parse into dataclasses whose attributes mirror the YAML keys."""
import math
from pathlib import Path

import numpy as np
import pytest

from gfb_casadi.case import CaseError, load_case, parse_case

LINEAR_CASE = Path(__file__).resolve().parents[2] / "cases" / "rotor_linear_bearings.yaml"

BEARING_ALONE = """
name: thesis_bearing
bearings:
  - name: gfb1
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 43, n_z: 23}
    ring: {inner_radius: 0.02, outer_radius: 0.025, width: 0.03, youngs_modulus: 2.1e11}
analyses:
  - {name: coeffs, type: coefficients, bearing: gfb1, load: 0.5,
     bearing_numbers: [0.5, 1.0, 2.0, 5.0], compliances: [0.0, 1.0, 5.0]}
  - {name: exc, type: coefficients_excited, bearing: gfb1, load_newton: 11.25,
     speeds: [1000.0, 2000.0], excitation_frequencies: [100.0, 500.0],
     dh_over_clearance: 0.005}
"""


def test_linear_bearing_case_mirrors_yaml():
    case = load_case(LINEAR_CASE)
    r = case.rotor
    assert case.name == "rotor_linear_bearings"
    assert r.shaft[0].length == 0.5 and r.shaft[0].elements == 5
    assert r.shaft[0].material.youngs_modulus == 211.0e9     # resolved, 1.0e9 is a float
    assert r.shaft[0].stiffness_outer_diameter is None and r.shaft[0].shear_factor is None
    assert r.n_node == 11
    np.testing.assert_allclose(r.node_positions, np.linspace(0.0, 1.0, 11), atol=1e-15)
    assert case.bearings[1].node == 10 and case.bearings[1].type == "linear"
    assert case.bearings[0].stiffness.shape == (2, 2)
    assert case.bearings[0].stiffness[1, 1] == 1.2e7
    assert not case.bearings[0].stiffness.flags.writeable
    assert case.analyses[0].speeds == (0.0, 500.0, 1000.0)
    assert case.analyses[1].speed_range == (0.0, 2000.0)
    assert case.analyses[2].iso_grade == 2.5 and case.analyses[2].output_nodes == (0, 3, 7, 10)
    assert case.text == LINEAR_CASE.read_text()
    with pytest.raises(Exception):
        case.name = "other"                                   # frozen


def test_disk_from_geometry_mass_and_inertia():
    d = load_case(LINEAR_CASE).rotor.disks[1]        # do 0.25, di 0.05, w 0.04, steel
    volume = math.pi * (0.125 ** 2 - 0.025 ** 2) * 0.04
    mass = 7810.0 * volume
    assert d.mass == pytest.approx(mass, rel=1e-12)
    # polar inertia of a thick ring: m (ro^2 + ri^2) / 2
    assert d.polar_inertia == pytest.approx(mass * (0.125 ** 2 + 0.025 ** 2) / 2, rel=1e-12)
    assert d.diametral_inertia == pytest.approx(
        mass * (3 * (0.125 ** 2 + 0.025 ** 2) + 0.04 ** 2) / 12, rel=1e-12)
    assert d.material.name == "steel" and d.width == 0.04


def test_defaults_and_poisson_ratio():
    case = parse_case("""
name: t
rotor:
  materials: {al: {youngs_modulus: 70.0e9, poisson_ratio: 0.25, density: 2700}}
  shaft: [{length: 0.6, outer_diameter: 0.03}]
analyses: [{name: m, type: modal, speeds: [0]}]
""")
    r = case.rotor
    assert r.materials["al"].shear_modulus == pytest.approx(70e9 / 2.5)
    assert r.shaft[0].material is r.materials["al"]       # the only material: default
    assert r.shaft[0].elements == 1 and r.shaft[0].inner_diameter == 0.0
    assert r.gravity == 9.81 and r.rayleigh.alpha == 0.0 and r.reduction is None
    assert r.disks == () and case.bearings == ()
    assert case.analyses[0].modes == 6


def test_foil_bearing_block_and_bearing_analyses():
    case = parse_case(BEARING_ALONE)
    b = case.bearing("gfb1")
    assert case.rotor is None and b.node is None
    assert b.geometry.clearance == 31.06e-6 and b.gas.viscosity == 1.8e-5
    assert b.foil.compliance == 1.0 and b.foil.bump_stiffness is None
    assert (b.mesh.n_theta, b.mesh.n_z) == (43, 23)
    assert b.model.couette == "central" and b.model.subambient_forces == "discard"
    assert b.model.clamp_width == 5e-4 and b.model.axial_shape == 1.0
    assert b.model.foil_model == "local"
    assert b.ring.youngs_modulus == 2.1e11 and b.ring.poisson_ratio == 0.3
    co, ex = case.analyses
    assert co.bearing == "gfb1" and co.load == 0.5 and co.load_newton is None
    assert co.bearing_numbers == (0.5, 1.0, 2.0, 5.0) and co.speeds is None
    assert co.compliances == (0.0, 1.0, 5.0) and co.whirl_ratio == 1.0
    assert ex.load_newton == 11.25 and ex.speeds == (1000.0, 2000.0)
    assert ex.n_phase == 24 and ex.dh_over_clearance == 0.005


@pytest.mark.parametrize("old, new, path", [
    ("load: 0.5,", "", "analyses[0].load: required key missing"),
    ("foil: {compliance: 1.0, loss_factor: 0.1}", "foil: {loss_factor: 0.1}",
     "bearings[0].foil.compliance: give exactly one of compliance, bump_stiffness"),
    ("couette", "couette", None),
    ("mesh: {n_theta: 43, n_z: 23}", "mesh: {n_theta: 43, nz: 23}",
     "bearings[0].mesh.nz: unknown key; did you mean 'n_z'?"),
    ("inner_radius: 0.02", "inner_radius: 0.03",
     "bearings[0].ring.inner_radius: must be < outer_radius"),
    ("bearing: gfb1, load: 0.5", "bearing: gfb2, load: 0.5",
     "analyses[0].bearing: no bearing named 'gfb2' (bearings: gfb1); did you mean 'gfb1'?"),
])
def test_foil_errors(old, new, path):
    text = BEARING_ALONE.replace(old, new, 1)
    if path is None:
        parse_case(text)
        return
    with pytest.raises(CaseError) as err:
        parse_case(text)
    assert str(err.value).startswith(path), str(err.value)


def test_linear_bearing_tables_and_foil_model_options():
    case = parse_case("""
name: t
rotor:
  materials: {steel: {youngs_modulus: 2.0e11, shear_modulus: 8.0e10, density: 7800}}
  shaft: [{length: 1.0, outer_diameter: 0.05, elements: 4}]
  reduction: {method: component_modes, masters: [2], modes: 4}
bearings:
  - {name: a, node: 0, type: linear, speeds: [0, 1000],
     stiffness: [[[1.0e6, 0], [0, 1.0e6]], [[3.0e6, 0], [0, 3.0e6]]]}
  - {name: b, node: 4, type: foil,
     geometry: {radius: 0.015, length: 0.03, clearance: 3.0e-5, foil_start_angle: 0},
     gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}, foil: {bump_stiffness: 3.2e9},
     model: {couette: upwind, subambient_forces: integrate}}
analyses: [{name: m, type: modal, speeds: [0]}]
""")
    a, b = case.bearings
    assert a.stiffness.shape == (2, 2, 2) and a.speeds == (0.0, 1000.0)
    np.testing.assert_array_equal(a.damping, np.zeros((2, 2)))
    assert b.foil.bump_stiffness == 3.2e9 and b.foil.loss_factor == 0.0
    assert b.model.couette == "upwind" and b.mesh.n_theta == 43
    red = case.rotor.reduction
    assert (red.method, red.masters, red.modes) == ("component_modes", (2,), 4)
    bad = case.text.replace("speeds: [0, 1000]", "speeds: [0, 500, 1000]")
    with pytest.raises(CaseError, match=r"^bearings\[0\]\.stiffness: a table of 2 "):
        parse_case(bad)
    bad = case.text.replace("couette: upwind", "couette: upwnd")
    with pytest.raises(CaseError, match=r"did you mean 'upwind'\? \(line 13\)$"):
        parse_case(bad)


def test_periodic_analysis_keys_and_defaults():
    text = LINEAR_CASE.read_text() + (
        "  - {name: cont, type: continuation, speed_range: [10.0, 100.0], ds: 10.0,\n"
        "     excitation_frequencies: [50.0], outputs: [bearing.left.x, rotor.node3.y],\n"
        "     modulation: {delta_k: 0.5, right: {phase_c: [[0, 1], [1, 0]]}},\n"
        "     foil_damping_frequency: null}\n")
    a = parse_case(text).analysis("cont")
    assert (a.type, a.speed_range, a.ds, a.outputs) == (
        "continuation", (10.0, 100.0), 10.0, ("bearing.left.x", "rotor.node3.y"))
    assert a.foil_damping_frequency is None               # null: the default
    assert a.modulation["right"] == {"phase_c": [[0, 1], [1, 0]]}
    assert (a.ncol, a.ntst, a.max_steps, a.form) == (6, "auto", 400, "forced")
    assert list(a.delta_values) == [0.3] and list(a.excitation_frequency_values) == [50.0]
    with pytest.raises(CaseError, match=r"^analyses\[3\]\.outputs\[0\]: no rotor bearing "
                                        r"named 'lft'.*did you mean 'bearing\.left\.x'\?"):
        parse_case(text.replace("bearing.left.x", "bearing.lft.x"))
    with pytest.raises(CaseError, match=r"^analyses\[3\]\.modulation\.rigth: unknown key; "
                                        r"did you mean 'right'\?"):
        parse_case(text.replace("right: {", "rigth: {"))
    with pytest.raises(CaseError, match=r"^analyses\[0\]\.type: analysis type 'modal' "
                                        r"needs a rotor block"):
        parse_case("name: x\nanalyses: [{name: m, type: modal, speeds: [0]}]\n")

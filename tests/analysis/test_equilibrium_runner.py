"""The equilibrium and transient runners through run_case on a small YAML case: the
result file carries the documented datasets, and they satisfy exact balances."""
import h5py
import numpy as np
import pytest

from gfb_casadi.case import parse_case
from gfb_casadi.run import run_case

CASE = """
name: small_gfb_rotor
rotor:
  materials:
    aluminium: {youngs_modulus: 70.0e9, poisson_ratio: 0.33, density: 2720.0}
  shaft:
    - {length: 0.1, outer_diameter: 0.03, elements: 2, material: aluminium}
    - {length: 0.2, outer_diameter: 0.03, elements: 2, material: aluminium}
    - {length: 0.2, outer_diameter: 0.03, elements: 2, material: aluminium}
    - {length: 0.1, outer_diameter: 0.03, elements: 2, material: aluminium}
  disks:
    - {node: 4, mass: 1.0, polar_inertia: 1.2e-3, diametral_inertia: 0.8e-3}
  rayleigh: {alpha: 0.0, beta: 1.0e-5}
  gravity: 9.81
  reduction: {method: guyan, masters: [0, 8]}
bearings:
  - name: gfb1
    node: 2
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 14, n_z: 4}
  - {name: lin, node: 6, type: linear, stiffness: [[1.0e6, 0.0], [0.0, 1.0e6]],
     damping: [[50.0, 0.0], [0.0, 50.0]]}
analyses:
  - {name: eq, type: equilibrium, speeds: [2000.0], modes: 4}
  - {name: spin, type: transient, mode: constant_speed, speed: 2000.0, revolutions: 4,
     unbalances: [{node: 4, mass_eccentricity: 1.0e-6}], samples_per_revolution: 16}
"""


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    case = parse_case(CASE)
    report = run_case(case, out, quiet=True, plots=False)
    assert report.success, [o.message for o in report.outcomes]
    return case, h5py.File(out / "small_gfb_rotor.h5", "r")


def test_equilibrium_group_balances_the_weight(result):
    case, f = result
    g = f["eq"]
    assert g["converged"][0]
    from gfb_casadi.run import RunContext
    weight = RunContext(case, ".").rotor().total_mass * 9.81
    forces = g["bearing_force"][0]                       # (bearing, axis) N
    assert forces[:, 1].sum() == pytest.approx(weight, rel=1e-8)
    # the linear bearing's force is -K x at its journal
    assert forces[1] == pytest.approx(-1.0e6 * g["journal_position"][0, 1], rel=1e-8)
    assert g["stiffness_si"].shape == (1, 1, 1, 2, 2)
    assert np.all(np.isfinite(g["damped_frequency"][0]))
    for name in ("speed", "eigenvalues", "log_decrement", "state", "state_names"):
        assert "units" in g[name].attrs and "description" in g[name].attrs


def test_transient_group_starts_at_the_equilibrium_of_the_equilibrium_group(result):
    case, f = result
    g, e = f["spin"], f["eq"]
    d = g["displacement"][()]                            # (time, node, axis) m, nodes 2 and 6
    assert list(g["output_node"][()]) == [2, 6]
    assert np.allclose(d[0], e["journal_position"][0], rtol=1e-9, atol=1e-15)
    assert g["amplitude"].shape == (4, 2, 2)
    assert np.all(g["amplitude"][()] > 0)

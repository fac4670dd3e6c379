"""RunContext wiring and run_case control flow: bearing tables, reduction error, --only,
--resume, a failing runner, the foil-bearing load from the static reactions."""
import sys
import types
from pathlib import Path

import h5py
import numpy as np
import pytest

from gfb_casadi import cli, run
from gfb_casadi.case import build, load_case, parse_case
from gfb_casadi.models.bearings.coefficients import CoefficientTable
from gfb_casadi.analysis import modal
from gfb_casadi.analysis.campbell import campbell
from gfb_casadi.models.rotor import reduction

LINEAR_CASE = Path(__file__).resolve().parents[2] / "cases" / "rotor_linear_bearings.yaml"

TABLE_CASE = """
name: tables
rotor:
  materials: {steel: {youngs_modulus: 2.0e11, shear_modulus: 8.0e10, density: 7800}}
  shaft: [{length: 1.0, outer_diameter: 0.05, elements: 6}]
  disks: [{node: 3, mass: 10.0, polar_inertia: 0.05, diametral_inertia: 0.03}]
  reduction: {method: guyan, masters: [1, 5]}
bearings:
  - {name: a, node: 0, type: linear, speeds: [100.0, 300.0],
     stiffness: [[[1.0e6, 0], [0, 2.0e6]], [[3.0e6, 1.0e5], [0, 4.0e6]]],
     damping: [[10.0, 0], [0, 10.0]]}
  - {name: b, node: 6, type: linear, stiffness: [[5.0e6, 0], [0, 5.0e6]]}
analyses:
  - {name: m, type: modal, speeds: [0.0, 200.0], modes: 4}
"""


def test_linear_table_interpolated_and_held(tmp_path):
    ctx = run.RunContext(parse_case(TABLE_CASE), tmp_path, quiet=True)
    a, b = ctx.bearing_coefficients()
    assert (a.node, b.node) == (0, 6)
    k, c = a.coefficients(200.0)                      # half way
    np.testing.assert_allclose(k, [[2.0e6, 0.5e5], [0, 3.0e6]])
    np.testing.assert_allclose(c, [[10.0, 0], [0, 10.0]])
    np.testing.assert_allclose(a.coefficients(0.0)[0], [[1.0e6, 0], [0, 2.0e6]])
    np.testing.assert_allclose(a.coefficients(1e4)[0], [[3.0e6, 1.0e5], [0, 4.0e6]])
    np.testing.assert_allclose(b.coefficients(123.0)[1], np.zeros((2, 2)))


def test_reduction_masters_and_error_written(tmp_path):
    case = parse_case(TABLE_CASE)
    path = tmp_path / "tables.yaml"
    path.write_text(TABLE_CASE)
    report = run.run_case(load_case(path), tmp_path, quiet=True, plots=False)
    assert report.success
    ctx = run.RunContext(case, tmp_path, quiet=True)
    assert ctx.master_nodes() == (0, 1, 3, 5, 6)       # case masters + bearings + disk
    reduced = reduction.reduce(ctx.rotor(), "guyan", [0, 1, 3, 5, 6])
    bearings = ctx.bearing_coefficients()
    with h5py.File(tmp_path / "tables.h5", "r") as f:
        g = f["m/reduction"]
        assert g.attrs["method"] == "guyan" and list(g.attrs["master_nodes"]) == [0, 1, 3, 5, 6]
        assert g.attrs["size"] == 20
        for i, s in enumerate((0.0, 200.0)):
            e = reduction.frequency_error(ctx.rotor(), reduced, bearings, s, 4)
            np.testing.assert_allclose(g["relative_error"][i], e.relative_error, rtol=1e-9)
        # the full-model frequencies are the modal group's own
        np.testing.assert_allclose(g["full_damped_frequency"][()],
                                   f["m/damped_frequency"][()], rtol=1e-9)
        # Guyan over-estimates, never under-estimates, the frequencies (Rayleigh quotient)
        assert (g["relative_error"][()] > -1e-9).all()


def test_only_and_resume(tmp_path):
    case = load_case(LINEAR_CASE)
    run.run_case(case, tmp_path, only=["modes"], quiet=True, plots=False)
    with h5py.File(tmp_path / "rotor_linear_bearings.h5", "r") as f:
        assert list(f) == ["modes"]
        created, elapsed = f.attrs["created"], f["modes"].attrs["elapsed"]
    report = run.run_case(case, tmp_path, quiet=True, resume=True, plots=False)
    assert [o.message for o in report.outcomes][0] == "already done"
    with h5py.File(tmp_path / "rotor_linear_bearings.h5", "r") as f:
        assert sorted(f) == ["campbell", "modes", "unbalance"]
        assert f.attrs["created"] == created                   # same file, appended
        assert f["modes"].attrs["elapsed"] == elapsed          # not rerun


def test_failing_runner_exit_1_others_still_run(tmp_path, monkeypatch, capsys):
    def boom(ctx, spec, group):
        group.create_dataset("partial", data=[1.0])
        raise RuntimeError("solver exploded")

    def no_converge(ctx, spec, group):
        return False

    fake = types.ModuleType("fake_runners")
    fake.boom, fake.no_converge = boom, no_converge
    monkeypatch.setitem(sys.modules, "fake_runners", fake)
    monkeypatch.setitem(run.RUNNERS, "modal", "fake_runners:boom")
    monkeypatch.setitem(run.RUNNERS, "campbell", "fake_runners:no_converge")
    code = cli.main(["run", str(LINEAR_CASE), "--out", str(tmp_path), "--quiet", "--no-plots"])
    err = capsys.readouterr().err
    assert code == 1
    assert "analysis modes (modal) failed: RuntimeError: solver exploded" in err
    assert "analysis campbell (campbell) failed: did not converge" in err
    with h5py.File(tmp_path / "rotor_linear_bearings.h5", "r") as f:
        assert f["modes"].attrs["success"] == False   # noqa: E712 (numpy bool)
        assert "solver exploded" in f["modes"].attrs["message"]
        assert f["modes/partial"][0] == 1.0                     # partial results kept
        assert f["unbalance"].attrs["success"] == True          # noqa: E712


FOIL_ROTOR = """
name: foilrotor
rotor:
  materials: {al: {youngs_modulus: 70.0e9, shear_modulus: 26.0e9, density: 2700}}
  shaft: [{length: 0.6, outer_diameter: 0.03, elements: 6}]
  disks: [{node: 2, mass: 0.7, polar_inertia: 0.0005, diametral_inertia: 0.0003}]
bearings:
  - name: gfb1
    type: foil
    node: 1
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
  - {name: lin, node: 5, type: linear, stiffness: [[1.0e6, 0], [0, 1.0e6]]}
analyses:
  - {name: m, type: modal, speeds: [1000.0, 2000.0], modes: 2}
"""


def test_foil_bearing_gets_static_reaction_as_load(tmp_path, monkeypatch):
    """The wiring only: the foil table (case/build.py) is replaced by a recorder, so this
    checks which load and speeds run.py hands over."""
    calls = []

    def foil_table(spec, load_newton, speeds):
        calls.append((spec.name, load_newton, tuple(speeds)))
        return CoefficientTable(speeds, [np.eye(2) * 1e6 * (1 + s / 1000.0) for s in speeds],
                                [np.eye(2) * 10.0] * len(speeds), "linear")

    monkeypatch.setattr(build, "foil_table", foil_table)
    ctx = run.RunContext(parse_case(FOIL_ROTOR), tmp_path, quiet=True)
    model = ctx.rotor()
    # statics by hand: rigid-body moment balance of the pinned-pinned rotor (a beam on
    # two supports is statically determinate), weight at the centre of mass
    weight = 9.81 * model.total_mass
    z_cg = (2700 * np.pi * 0.015 ** 2 * 0.6 * 0.3 + 0.7 * 0.2) / model.total_mass
    z1, z5 = 0.1, 0.5
    r1 = weight * (z5 - z_cg) / (z5 - z1)
    foil, lin = ctx.bearing_coefficients([1000.0, 2000.0])
    assert calls == [("gfb1", pytest.approx(r1, rel=1e-9), (1000.0, 2000.0))]
    np.testing.assert_allclose(foil.coefficients(1000.0)[0], 2e6 * np.eye(2))
    assert (foil.node, lin.node) == (1, 5)
    ctx.bearing_coefficients([1000.0, 2000.0])               # cached: no second table
    assert len(calls) == 1



def test_overdamped_modes_left_out(tmp_path):
    """With Rayleigh beta > 0 the stiff element modes are overdamped; at speed the
    gyroscopic coupling gives them a tiny imaginary part. They must not be reported as
    the lowest modes: the file holds the lightly damped ones, checked against the raw
    quadratic eigenvalue problem solved here with scipy."""
    import scipy.linalg
    from gfb_casadi.models.rotor import system_matrices
    text = LINEAR_CASE.read_text().replace("beta: 0.0}", "beta: 2.0e-5}")
    text = text.replace("speeds: [0.0, 500.0, 1000.0]", "speeds: [500.0]")
    path = tmp_path / "beta.yaml"
    path.write_text(text)
    case = load_case(path)
    run.run_case(case, tmp_path, only="modes", quiet=True, plots=False)
    ctx = run.RunContext(case, tmp_path, quiet=True)
    m, d, k = system_matrices(ctx.rotor(), ctx.bearing_coefficients(), 500.0)
    n = len(m)
    lam = scipy.linalg.eigvals(np.block([[np.zeros((n, n)), np.eye(n)], [-k, -d]]),
                               np.block([[np.eye(n), np.zeros((n, n))],
                                         [np.zeros((n, n)), m]]))
    lam = lam[np.isfinite(lam) & (lam.imag > 1e-7 * np.abs(lam))]
    zeta = -lam.real / np.abs(lam)
    assert (zeta > 0.999).sum() >= 2                         # the spurious ones exist
    assert np.sort(lam.imag)[0] < 100.0                      # ... and sort first
    light = np.sort(lam.imag[zeta < 0.999])[:6]
    with h5py.File(tmp_path / "rotor_linear_bearings.h5", "r") as f:
        g = f["modes"]
        np.testing.assert_allclose(g["damped_frequency"][0], light, rtol=1e-8)
        assert (g["damping_ratio"][()] < 0.5).all()
        assert g["n_overdamped"][0] >= (zeta > 0.999).sum()
        first = g["damped_frequency"][0, 0]
    # the same rotor without beta: the first mode moves by less than 1 %
    ref = modal.eigen(run.RunContext(load_case(LINEAR_CASE), tmp_path).rotor(),
                      ctx.bearing_coefficients(), 500.0, 1)
    assert abs(first / ref.damped_frequency[0] - 1) < 0.01


def test_foil_table_on_a_coarse_grid_for_long_sweeps(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(build, "foil_table", lambda spec, load, speeds: calls.append(
        np.array(speeds)) or CoefficientTable.constant(np.eye(2), np.eye(2)))
    ctx = run.RunContext(parse_case(FOIL_ROTOR), tmp_path, quiet=True)
    ctx.bearing_coefficients(np.linspace(100.0, 2000.0, 200))
    np.testing.assert_allclose(calls[0], np.linspace(100.0, 2000.0, build.FOIL_TABLE_POINTS))
    # the two reactions carry the whole weight
    total = ctx.bearing_load("gfb1") + ctx.bearing_load("lin")
    assert total == pytest.approx(9.81 * ctx.rotor().total_mass, rel=1e-10)


def test_resume_refuses_a_different_case(tmp_path, capsys):
    run.run_case(load_case(LINEAR_CASE), tmp_path, only="modes", quiet=True, plots=False)
    changed = tmp_path / "rotor_linear_bearings.yaml"
    changed.write_text(LINEAR_CASE.read_text().replace("gravity: 9.81", "gravity: 0.0"))
    before = (tmp_path / "rotor_linear_bearings.h5").read_bytes()
    assert cli.main(["run", str(changed), "--out", str(tmp_path), "--resume"]) == 2
    assert "error: --resume: " in capsys.readouterr().err
    assert (tmp_path / "rotor_linear_bearings.h5").read_bytes() == before


def test_campbell_on_real_foil_bearings_matches_direct_assembly(tmp_path):
    """Rotor on the real foil-bearing coefficient tables (coarse mesh, few speeds): the
    runner's result equals modal.campbell on the same tables built by hand."""
    from gfb_casadi.models.rotor import BearingCoefficients
    text = FOIL_ROTOR.replace("    foil: {compliance: 1.0, loss_factor: 0.1}\n",
                              "    foil: {compliance: 1.0, loss_factor: 0.1}\n"
                              "    mesh: {n_theta: 16, n_z: 6}\n")
    text = text.replace("  - {name: m, type: modal, speeds: [1000.0, 2000.0], modes: 2}",
                        "  - {name: c, type: campbell, speed_range: [1500.0, 3000.0], "
                        "n_speeds: 4, modes: 4}")
    case = parse_case(text)
    report = run.run_case(case, tmp_path, quiet=True, plots=False)
    assert report.success
    ctx = run.RunContext(case, tmp_path, quiet=True)
    speeds = np.linspace(1500.0, 3000.0, 4)
    load = ctx.static_reactions()[0]
    foil = BearingCoefficients(1, build.foil_table(case.bearing("gfb1"), load, speeds).at)
    lin = BearingCoefficients(5, lambda s: (np.eye(2) * 1e6, np.zeros((2, 2))))
    ref = campbell(ctx.rotor(), [foil, lin], speeds, 4)
    with h5py.File(tmp_path / "foilrotor.h5", "r") as f:
        np.testing.assert_allclose(f["c/damped_frequency"][()], ref.damped_frequency,
                                   rtol=1e-9)
        np.testing.assert_allclose(f["c/log_decrement"][()], ref.log_decrement, rtol=1e-7)
    # the film damps the rotor: every mode has a positive log decrement
    assert (ref.log_decrement > 0).all()


# FOIL_ROTOR on two of its foil bearings (coarse film mesh), at nodes 1 and 5 of the
# 6-element shaft: with the disk at node 3 the rotor is symmetric
_GFB = FOIL_ROTOR[FOIL_ROTOR.index("  - name: gfb1"):FOIL_ROTOR.index("  - {name: lin")] \
    + "    mesh: {n_theta: 16, n_z: 6}\n"
TWIN_ROTOR = (FOIL_ROTOR[:FOIL_ROTOR.index("  - name: gfb1")]
              .replace("name: foilrotor", "name: twins").replace("node: 2,", "node: DISK,")
              + _GFB + _GFB.replace("gfb1", "gfb2").replace("node: 1\n", "node: 5\n")
              .replace("compliance: 1.0", "compliance: COMPLIANCE")
              + FOIL_ROTOR[FOIL_ROTOR.index("analyses:"):])


def _twin_case(disk=3, compliance=1.0):
    return parse_case(TWIN_ROTOR.replace("DISK", str(disk))
                      .replace("COMPLIANCE", str(compliance)))


def test_identical_bearings_under_one_load_share_their_table(tmp_path):
    """A symmetric rotor on two identical foil bearings: the second bearing's table is
    the first's, and equals the table solved for it directly (an independent static film
    solution at its own load, which differs from the first's by rounding only)."""
    ctx = run.RunContext(_twin_case(), tmp_path, quiet=True)
    loads = ctx.static_reactions()
    assert loads[0] == pytest.approx(loads[1], rel=1e-12)
    assert build.foil_twin(ctx.rotor_bearings, loads, 1) == 0
    assert build.foil_twin(ctx.rotor_bearings, loads, 0) is None
    speeds = np.array([1000.0, 2000.0, 3000.0])
    first, second = ctx.bearing_tables(speeds)
    assert np.array_equal(second.K, first.K) and np.array_equal(second.C, first.C)
    own = build.foil_table(ctx.case.bearing("gfb2"), float(loads[1]), speeds)
    np.testing.assert_allclose(second.K, own.K, rtol=1e-9)
    np.testing.assert_allclose(second.C, own.C, rtol=1e-9)


def test_bearings_differing_in_a_key_or_load_are_not_twins(tmp_path):
    """Another compliance, or the disk off the middle (other static loads): each bearing
    has a table of its own."""
    for case in (_twin_case(compliance=0.5), _twin_case(disk=2)):
        ctx = run.RunContext(case, tmp_path, quiet=True)
        assert build.foil_twin(ctx.rotor_bearings, ctx.static_reactions(), 1) is None
    calls = []

    def foil_table(spec, load, speeds):
        calls.append(spec.name)
        return CoefficientTable.constant(np.eye(2), np.eye(2))

    for case, expected in ((_twin_case(), ["gfb1"]), (_twin_case(disk=2), ["gfb1", "gfb2"])):
        calls.clear()
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(build, "foil_table", foil_table)
            run.RunContext(case, tmp_path, quiet=True).bearing_tables([1000.0, 2000.0])
        assert calls == expected

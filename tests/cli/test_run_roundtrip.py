"""Run the linear-bearing rotor case (cases/rotor_linear_bearings.yaml) in-process, read
it back, compare with direct calls of the rotor modules built independently of
case.py/run.py, and exercise info/plot."""
import math
import subprocess
import sys
from datetime import datetime
from pathlib import Path

import casadi
import h5py

from gfb_casadi import nexus
import numpy as np
import pytest

import gfb_casadi
from gfb_casadi import cli
from gfb_casadi.analysis import modal
from gfb_casadi.analysis.campbell import campbell
from gfb_casadi.models.rotor import (Disk, Material, ShaftSection, assemble_rotor,
                                     constant_bearing, disk_from_geometry)

ROOT = Path(__file__).resolve().parents[2]
LINEAR_CASE = ROOT / "cases" / "rotor_linear_bearings.yaml"
PLOTS = ["modes_modeshapes", "modes_stability", "campbell_campbell", "campbell_stability",
         "unbalance_bode"]


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("linear_case")
    assert cli.main(["run", str(LINEAR_CASE), "--out", str(out), "--quiet"]) == 0
    return out / "rotor_linear_bearings.h5"


def direct_model():
    """That rotor, written out by hand (not through case.py)."""
    steel = Material(211.0e9, 81.2e9, 7810.0)
    sections = [ShaftSection(0.5, 0.05, 0.0, 5, steel), ShaftSection(0.5, 0.05, 0.0, 5, steel)]
    disks = [Disk(3, 20.0, 0.20, 0.11), disk_from_geometry(7, 0.25, 0.05, 0.04, 7810.0)]
    model = assemble_rotor(sections, disks)
    k = np.diag([1.0e7, 1.2e7])
    c = np.diag([1.0e3, 1.0e3])
    return model, [constant_bearing(0, k, c), constant_bearing(10, k, c)]


def test_root_attributes(result):
    with h5py.File(result, "r") as f:
        a = f.attrs
        assert a["format"] == "gfb_casadi.results" and a["format_version"] == "1.0"
        assert a["gfb_casadi_version"] == gfb_casadi.__version__
        assert a["casadi_version"] == casadi.__version__
        assert datetime.fromisoformat(a["created"]).tzinfo is not None
        assert a["case_yaml"] == LINEAR_CASE.read_text()
        assert len(a["model_hash"]) == 64
        assert {f[g].attrs["type"] for g in f} == {"modal", "campbell", "unbalance"}
        assert all(f[g].attrs["success"] for g in f)


def test_every_dataset_has_units_description_dims(result):
    """Units and a description on every dataset (units and a label on the viewers'
    NXdata copies), a label on every axis, and each label that names a 1-D coordinate
    (or a list of names) of the axis's length in the same group attached to it as the
    HDF5 dimension scale."""
    checked, attached = [], []

    def visit(name, obj):
        if not isinstance(obj, h5py.Dataset):
            return
        assert obj.attrs["units"] != "" or obj.dtype.kind in "OSU", name
        if obj.parent.attrs.get("NX_class") == "NXdata":
            assert obj.attrs["long_name"], name
            return
        assert obj.attrs["description"], name
        if obj.ndim:
            dims = nexus.dims_of(obj)
            assert len(dims) == obj.ndim and all(dims), (name, dims)
            for axis, d in enumerate(dims):
                coord = obj.parent.get(d, obj.parent.get(f"{d}_names"))
                if coord is None or coord == obj or obj.is_scale:
                    continue
                assert coord.ndim == 1 and coord.shape[0] == obj.shape[axis], (name, d)
                scales = obj.dims[axis].values()
                assert len(scales) == 1 and scales[0] == coord, (name, d)
                attached.append((name, d))
        checked.append(name)

    with h5py.File(result, "r") as f:
        f.visititems(visit)
        assert f["modes/damped_frequency"].attrs["units"] == "rad/s"
        assert f["modes/eigenvalues"].attrs["units"] == "1/s"
        assert f["unbalance/amplitude"].attrs["units"] == "m"
    assert len(checked) > 25 and len(attached) > 20


def test_modal_equals_direct_call(result):
    model, bearings = direct_model()
    with h5py.File(result, "r") as f:
        g = f["modes"]
        np.testing.assert_array_equal(g["speed"][()], [0.0, 500.0, 1000.0])
        for i, s in enumerate(g["speed"][()]):
            r = modal.eigen(model, bearings, s, 6)
            np.testing.assert_allclose(g["eigenvalues"][i], r.eigenvalues, rtol=1e-9)
            np.testing.assert_allclose(g["damped_frequency"][i], r.damped_frequency,
                                       rtol=1e-9)
            np.testing.assert_allclose(g["log_decrement"][i], r.log_decrement, rtol=1e-7)
            np.testing.assert_allclose(g["mode_shape"][i, :, :, 0], r.shapes[0::4].T,
                                       atol=1e-9)
            np.testing.assert_allclose(g["mode_shape"][i, :, :, 1], r.shapes[1::4].T,
                                       atol=1e-9)
            assert ((g["whirl"][i] == 1) == (r.forward_fraction > 0.5 + 1e-6)).all()
        # log decrement and damping ratio are two views of the same eigenvalue
        zeta = g["damping_ratio"][()]
        np.testing.assert_allclose(g["log_decrement"][()],
                                   2 * np.pi * zeta / np.sqrt(1 - zeta ** 2), rtol=1e-9)
        np.testing.assert_allclose(g["node_position"][()], np.linspace(0, 1, 11), atol=1e-14)


def test_campbell_equals_direct_call(result):
    model, bearings = direct_model()
    ref = campbell(model, bearings, np.linspace(0.0, 2000.0, 41), 6)
    with h5py.File(result, "r") as f:
        g = f["campbell"]
        np.testing.assert_allclose(g["damped_frequency"][()], ref.damped_frequency, rtol=1e-9)
        np.testing.assert_allclose(g["critical_speeds"][()], ref.critical_speeds, rtol=1e-9)
        assert len(ref.critical_speeds) == 2
        assert math.isnan(ref.threshold_speed) and math.isnan(g["threshold_speed"][()])


def test_unbalance_equals_direct_call_and_peaks_at_critical_speed(result):
    model, bearings = direct_model()
    me = model.total_mass * 2.5e-3 / 1000.0      # ISO 1940 G 2.5 at 1000 rad/s
    speeds = np.linspace(10.0, 2000.0, 200)
    q = modal.unbalance_response(model, bearings, speeds, [(7, me, 0.0)])
    with h5py.File(result, "r") as f:
        g = f["unbalance"]
        assert g["unbalance_mass_eccentricity"][0] == pytest.approx(me, rel=1e-12)
        np.testing.assert_array_equal(g["output_node"][()], [0, 3, 7, 10])
        np.testing.assert_allclose(g["response"][:, 2, 0], q[:, 28], rtol=1e-9)
        np.testing.assert_allclose(g["response"][:, 3, 1], q[:, 41], rtol=1e-9)
        np.testing.assert_allclose(g["amplitude"][()], np.abs(g["response"][()]))
        # the semi-major axis of the orbit ellipse is never shorter than |x|
        major = g["major_axis"][()]
        assert (major >= g["amplitude"][:, :, 0] - 1e-15).all()
        # the largest response sits next to the first critical speed of the Campbell run
        first_critical = f["campbell/critical_speeds"][0]
        peak = speeds[np.argmax(major[:, 2])]
        assert abs(peak - first_critical) < 2 * (speeds[1] - speeds[0])


def test_info_lists_groups(result, capsys):
    assert cli.main(["info", str(result)]) == 0
    out = capsys.readouterr().out
    for line in ("/modes  (type modal, ok", "/campbell  (type campbell, ok",
                 "/unbalance  (type unbalance, ok"):
        assert line in out
    assert "damped_frequency" in out and "rad/s" in out and "[speed, mode]" in out


def test_plot_regenerates_pngs(result, tmp_path, capsys):
    for kind in PLOTS:
        png = result.parent / f"rotor_linear_bearings_{kind}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"      # written by gfb run
    assert cli.main(["plot", str(result), "--out", str(tmp_path)]) == 0
    written = sorted(Path(p).name for p in capsys.readouterr().out.split())
    assert written == sorted(f"rotor_linear_bearings_{k}.png" for k in PLOTS)
    for kind in PLOTS:
        data = (tmp_path / f"rotor_linear_bearings_{kind}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_info_and_plot_bad_file(tmp_path, capsys):
    bogus = tmp_path / "x.h5"
    bogus.write_text("not hdf5")
    assert cli.main(["info", str(bogus)]) == 2
    assert cli.main(["plot", str(tmp_path / "missing.h5")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("error: ") for e in err)


def test_export_writes_files_then_refuses_a_full_directory(capsys, tmp_path):
    out = tmp_path / "c"
    assert cli.main(["export", str(LINEAR_CASE), "--out", str(out), "--quiet"]) == 0
    listed = capsys.readouterr().out.split()
    assert {Path(p).name for p in listed} >= {"gfb_model.c", "gfb_model.h", "Makefile"}
    assert all(Path(p).is_file() for p in listed)
    # 11 nodes x 4 DOFs, displacements and velocities
    assert '"n_state": 88' in (out / "gfb_model.json").read_text()
    before = sorted(p.name for p in out.iterdir())
    assert cli.main(["export", str(LINEAR_CASE), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "--force" in err[0]
    assert sorted(p.name for p in out.iterdir()) == before


def test_end_to_end_subprocess(tmp_path):
    """`python -m gfb_casadi run` in a fresh interpreter: exit 0, a readable file."""
    proc = subprocess.run([sys.executable, "-m", "gfb_casadi", "run", str(LINEAR_CASE),
                           "--out", str(tmp_path), "--no-plots"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "[rotor_linear_bearings] campbell: point 41 of 41" in proc.stderr
    with h5py.File(tmp_path / "rotor_linear_bearings.h5", "r") as f:
        assert list(f) == ["campbell", "modes", "unbalance"]
        assert f["modes/damped_frequency"].shape == (3, 6)

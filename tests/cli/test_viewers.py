"""Result files as h5 viewers read them: NeXus default plots (read with silx's NXdata
parser, the one silx view uses, not with our own code), HDF5 dimension scales, units of
the branch datasets and a group layout that does not depend on --jobs.

One small run holds an analysis of every type of the shipped cases: the linear-bearing
rotor of cases/rotor_linear_bearings.yaml with its modal, campbell and unbalance analyses
plus the equilibrium, transient, continuation and stability_map of
tests/case/test_case_late_analyses.py, and the ring-excited foil bearing of
cases/thesis_bearing_excited.yaml on a coarse mesh for coefficients and coefficients_excited.
"""
import copy
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml
from silx.io import nxdata

from gfb_casadi.case import parse_case
from gfb_casadi.run import RUNNERS, run_case

ROOT = Path(__file__).resolve().parents[2]
LATE = {
    "equilibrium": {"name": "eq", "type": "equilibrium", "speeds": [100.0, 200.0],
                    "modes": 4},
    "transient": {"name": "tr", "type": "transient", "mode": "run_up",
                  "speed_range": [100.0, 300.0], "acceleration": 400.0, "iso_grade": 2.5,
                  "service_speed": 1000.0, "node": 7, "output_nodes": [0, 10],
                  "samples_per_revolution": 8},
    "continuation": {"name": "cont", "type": "continuation", "model": "linear",
                     "speed_range": [100.0, 400.0], "excitation_frequencies": [80.0, 50.0],
                     "deltas": [0.2], "outputs": ["bearing.left.x"], "ds": 40.0,
                     "ntst": 8, "ncol": 4},
    "stability_map": {"name": "map", "type": "stability_map", "model": "linear",
                      "speed_range": [100.0, 400.0],
                      "excitation_frequency_range": [10.0, 90.0],
                      "n_excitation_frequencies": 3, "delta": 0.3, "campbell": "campbell",
                      "ntst": 8, "ncol": 4},
    "quasi_periodic": {"name": "qp", "type": "quasi_periodic", "model": "linear",
                       "speed_range": [100.0, 300.0], "excitation_frequency": 60.0,
                       "deltas": [0.0, 0.2], "iso_grade": 2.5, "service_speed": 1000.0,
                       "node": 7, "harmonics": [1, 3], "ds": 100.0,
                       "outputs": ["bearing.left.x", "bearing.left.y"]},
}


def rotor_case(analyses=None):
    d = yaml.safe_load((ROOT / "cases" / "rotor_linear_bearings.yaml").read_text())
    d["analyses"] += [copy.deepcopy(a) for a in (analyses or LATE).values()]
    # Guyan reduction to the bearing and disk nodes keeps the periodic problems small
    d["rotor"]["reduction"] = {"method": "guyan", "masters": [0, 3, 7, 10]}
    for a in d["analyses"]:
        if a["type"] == "unbalance":
            a["n_speeds"] = 40
    return parse_case(yaml.safe_dump(d, sort_keys=False))


def bearing_case():
    d = yaml.safe_load((ROOT / "cases" / "thesis_bearing_excited.yaml").read_text())
    d["bearings"][0]["mesh"] = {"n_theta": 24, "n_z": 8}
    d["analyses"] = [
        {"name": "coeffs", "type": "coefficients", "bearing": "gfb1", "load": 0.5,
         "bearing_numbers": [1.0, 2.0], "compliances": [1.0], "whirl_ratio": 1.0},
        {"name": "exc", "type": "coefficients_excited", "bearing": "gfb1", "load": 0.5,
         "bearing_numbers": [1.0], "excitation_frequencies": [100.0, 500.0],
         "dh_over_clearance": 0.005, "n_phase": 8, "whirl_ratio": 1.0}]
    return parse_case(yaml.safe_dump(d, sort_keys=False))


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    out = tmp_path_factory.mktemp("viewers")
    paths = []
    for case in (rotor_case(), bearing_case()):
        report = run_case(case, out, quiet=True, plots=False)
        assert all(o.success for o in report.outcomes), [o.message for o in report.outcomes]
        paths.append(out / f"{case.name}.h5")
    return paths


def groups_of(paths):
    for p in paths:
        with h5py.File(p, "r") as f:
            for name in f:
                yield p, name, str(f[name].attrs["type"])


def test_every_analysis_type_is_covered(files):
    assert {t for _, _, t in groups_of(files)} == set(RUNNERS)


def _check_nxdata(nxd, where, finite=True):
    assert nxd is not None and nxd.is_valid, where
    assert nxd.signal.ndim == 1, where              # every default plot is a set of curves
    n = nxd.signal.shape[0]
    assert len(nxd.axes) == 1 and nxd.axes[0].shape == (n,), where
    assert all(s.shape == (n,) for s in nxd.auxiliary_signals), where
    # units in the label (long_name) of signal and axis, e.g. "speed (rad/s)"
    assert "(" in nxd.signal_name and "(" in nxd.axes_names[0], where
    assert np.isfinite(nxd.signal[()]).any() or not finite, where
    return n


def test_root_and_every_analysis_group_open_on_a_default_plot(files):
    expected_axis = {"modal": "speed", "campbell": "speed", "unbalance": "speed",
                     "coefficients": "bearing_number",
                     "coefficients_excited": "excitation_frequency",
                     "equilibrium": "speed", "transient": "time",
                     "continuation": "rotor speed", "stability_map": "excitation_frequency",
                     "quasi_periodic": "rotor speed"}
    for path in files:
        with h5py.File(path, "r") as f:
            assert f.attrs["NX_class"] == "NXroot"
            root = nxdata.get_default(f)
            _check_nxdata(root, path.name, finite=False)
            for name in f:
                g = f[name]
                kind = str(g.attrs["type"])
                assert g.attrs["NX_class"] == "NXentry", name
                nxd = nxdata.get_default(g)
                # the linear-bearing rotor is stable over the map's range: NaN thresholds
                n = _check_nxdata(nxd, name, finite=kind != "stability_map")
                assert nxd.axes_names[0].startswith(expected_axis[kind]), (name, nxd.axes_names)
                if kind in ("modal", "campbell"):
                    # one curve per mode (plus the synchronous line) over the speeds
                    modes = g["damped_frequency"].shape[1]
                    assert 1 + len(nxd.auxiliary_signals) == modes + (kind == "campbell")
                    np.testing.assert_array_equal(nxd.axes[0][()], g["speed"][()])
                    np.testing.assert_array_equal(nxd.signal[()], g["damped_frequency"][:, 0])
                if kind == "stability_map":
                    np.testing.assert_array_equal(nxd.signal[()], g["threshold_speed"][0])
                    assert n == len(g["excitation_frequency"])
                    for sub in g.get("boundary", {}).values():
                        _check_nxdata(nxdata.get_default(sub), sub.name)


def test_every_branch_opens_on_its_bifurcation_diagram(files):
    branches = []
    with h5py.File(files[0], "r") as f:
        for name in ("cont", "map", "qp"):
            for key, b in f[name].get("branches", {}).items():
                nxd = nxdata.get_default(b)
                _check_nxdata(nxd, b.name)
                if "output_max" in b:
                    np.testing.assert_array_equal(nxd.axes[0][()], b["parameter"][()])
                    np.testing.assert_array_equal(nxd.signal[()], b["output_max"][:, 0])
                    assert nxd.axes_names[0] == "rotor speed Omega (rad/s)"
                else:
                    assert "max_multiplier_modulus" in nxd.signal.name
                branches.append(f"{name}/branches/{key}")
    assert "cont/branches/0" in branches and "cont/branches/1" in branches


def test_dimension_scales_attached_with_matching_lengths(files):
    """Every dataset has units and a description (a long_name in the NXdata copies).
    Each labelled axis whose label names a 1-D dataset (or a name list) of the axis's
    length in the same group has it attached as its HDF5 dimension scale."""
    attached = []

    def visit(name, obj):
        if not isinstance(obj, h5py.Dataset):
            return
        if obj.parent.attrs.get("NX_class") == "NXdata":
            assert obj.attrs.get("long_name"), name         # the viewers' axis label
            return
        # a unit and a description on every dataset of every analysis type
        assert obj.attrs.get("units", "") != "" or obj.dtype.kind in "OSU", name
        assert obj.attrs.get("description", ""), name
        if not obj.ndim or obj.is_scale:
            return
        for axis, dim in enumerate(obj.dims):
            label = dim.label
            assert label, (name, axis)
            coord = obj.parent.get(label)
            if not isinstance(coord, h5py.Dataset) or coord.ndim != 1:
                coord = obj.parent.get(f"{label}_names")        # 'state' -> state_names
            if coord is None or not isinstance(coord, h5py.Dataset) or coord == obj:
                assert len(dim) == 0, (name, label)
                continue
            if coord.ndim == 1 and coord.shape[0] == obj.shape[axis]:
                assert len(dim) == 1 and dim[0] == coord, (name, label)
                attached.append((name, label))
    for path in files:
        with h5py.File(path, "r") as f:
            f.visititems(visit)
    labels = {label for _, label in attached}
    assert {"speed", "mode", "time", "excitation_frequency", "bearing_number",
            "parameter", "state"} <= labels, labels


def _s(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def test_units_of_the_branch_datasets(files):
    with h5py.File(files[0], "r") as f:
        b = f["cont/branches/0"]
        units = {k: str(b[k].attrs["units"]) for k in b if isinstance(b[k], h5py.Dataset)}
        assert units["parameter"] == "rad/s" and units["period"] == "s"
        assert units["multipliers"] == units["max_multiplier_modulus"] == "1"
        assert units["output_max"] == units["output_min"] == "m"
        assert units["arclength"] == "1" and units["newton_iterations"] == "1"
        # params mixes quantities: one unit per column, named like the columns
        names = [_s(n) for n in b["param_names"][()]]
        col_units = [_s(u) for u in b["param_units"][()]]
        per_param = dict(zip(names, col_units))
        assert per_param == {"speed": "rad/s", "excitation_frequency": "rad/s", "delta": "1"}
        assert [_s(u) for u in b["params"].attrs["column_units"]] == col_units
        for lst in ("param_names", "state_names", "param_units", "output_names"):
            assert b[lst].attrs["description"], lst
        # the stored speed column is the branch parameter in rad/s
        k = names.index("speed")
        np.testing.assert_array_equal(b["params"][:, k], b["parameter"][()])


def _layout(path):
    """Every object's name with its shape and the attributes that say which grid point
    it is, in the order h5py lists them."""
    out = []
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            shape = obj.shape if isinstance(obj, h5py.Dataset) else None
            grid = tuple(float(obj.attrs[a]) for a in ("delta", "excitation_frequency")
                         if a in obj.attrs)
            out.append((name, shape, grid))
        f["cont"].visititems(visit)
    return out


def test_group_layout_does_not_depend_on_jobs(files, tmp_path):
    """--jobs 2 finishes the branch jobs in its own order; branches/<k> still follow the
    grid (excitation frequencies as the case lists them: 80 then 50 rad/s)."""
    case = rotor_case({"continuation": LATE["continuation"]})
    report = run_case(case, tmp_path, only="cont", quiet=True, plots=False, jobs=2)
    assert report.outcomes[0].success
    two = _layout(tmp_path / f"{case.name}.h5")
    assert two == _layout(files[0])
    with h5py.File(tmp_path / f"{case.name}.h5", "r") as f:
        wex = [float(f[f"cont/branches/{k}"].attrs["excitation_frequency"]) for k in (0, 1)]
    assert wex == [80.0, 50.0]

"""Result-file layer: root attributes, append mode, dims checks, reading and summary."""
import h5py
import numpy as np
import pytest

from gfb_casadi.io import results


class _Case:
    name, text = "x", "name: x  # comment\nanalyses: []\n"


def test_root_attributes_and_layout_read_back(tmp_path):
    path = tmp_path / "r.h5"
    with h5py.File(path, "w") as f:
        results.write_root(f, _Case(), created="2026-01-02T03:04:05+00:00")
        g = results.analysis_group(f, "a", "modal")
        results.write_dataset(g, "speed", [0.0, 1.0], "rad/s", "rotor speed", dims=["speed"])
    with h5py.File(path, "r") as f:
        assert f.attrs["case_yaml"] == _Case.text and f.attrs["case_name"] == "x"
        assert f.attrs["created"] == "2026-01-02T03:04:05+00:00"
        assert f["a/speed"].fletcher32                      # checksummed
    assert results.is_result_file(path)
    info = results.contents(path)
    assert info["attrs"]["format"] == "gfb_casadi.results"
    assert info["groups"]["a"]["attrs"]["type"] == "modal"
    assert info["groups"]["a"]["datasets"]["speed"] == {
        "shape": (2,), "dtype": "float64", "units": "rad/s", "description": "rotor speed",
        "dims": ["speed"]}


def test_analysis_group_replaces_unless_told(tmp_path):
    with h5py.File(tmp_path / "r.h5", "w") as f:
        g = results.analysis_group(f, "a", "modal")
        g["x"] = 1.0
        assert "x" in results.analysis_group(f, "a", "modal", replace=False)
        assert "x" not in results.analysis_group(f, "a", "modal")


def test_write_dataset_checks_dims_and_stores_strings(tmp_path):
    with h5py.File(tmp_path / "r.h5", "w") as f:
        with pytest.raises(ValueError, match="2-D data but dims"):
            results.write_dataset(f, "k", np.zeros((2, 3)), "N/m", "stiffness", dims=["a"])
        ds = results.write_dataset(f, "d", np.array(["x", "y"]), "1", "direction",
                                   dims=["d"], note="extra")
        assert [s.decode() for s in ds[()]] == ["x", "y"] and ds.attrs["note"] == "extra"


def test_model_hash_ignores_comments_not_values():
    a = results.model_hash("name: x\nrotor: {gravity: 9.81}\n")
    assert a == results.model_hash("# a comment\nname:   x\nrotor: {gravity: 9.81}  # g\n")
    assert a != results.model_hash("name: x\nrotor: {gravity: 9.80}\n")


def test_read_rejects_foreign_file_and_summary_marks_incomplete(tmp_path):
    with h5py.File(tmp_path / "foreign.h5", "w") as f:
        f["x"] = 1
    with pytest.raises(ValueError, match="not a gfb_casadi result file"):
        results.contents(tmp_path / "foreign.h5")
    assert not results.is_result_file(tmp_path / "foreign.h5")
    path = tmp_path / "r.h5"
    with h5py.File(path, "w") as f:
        results.write_root(f, _Case())
        results.analysis_group(f, "done", "campbell").attrs["success"] = True
        results.analysis_group(f, "broken", "transient").attrs["success"] = False
        results.analysis_group(f, "cut", "continuation")          # interrupted: no flag
    text = results.summary(path)
    assert "/done  (type campbell, ok)" in text
    assert "/broken  (type transient, FAILED)" in text
    assert "/cut  (type continuation, incomplete)" in text

"""Hostile but realistic input: every failure is one ``error:`` line with exit 2 (input,
environment) or 1 (an analysis failed), nothing is written outside ``--out`` or through
a symbolic link, damaged files and cached libraries are detected, sizes are bounded."""
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import h5py
import numpy as np
import pytest

from gfb_casadi import cli, codegen

ROOT = Path(__file__).resolve().parents[2]
LINEAR_CASE = ROOT / "cases" / "rotor_linear_bearings.yaml"
BEARING = ROOT / "cases" / "thesis_bearing.yaml"


def one_error(capsys, code, argv):
    got = cli.main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert got == code and len(err) == 1 and err[0].startswith("error: "), (got, err)
    assert "Traceback" not in err[0]
    return err[0]


def case_file(tmp_path, text, name="case.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


# ---------------------------------------------------------------- finding 3: the cache
@pytest.fixture
def cache(tmp_path, monkeypatch):
    path = tmp_path / "cache"
    monkeypatch.setenv("GFB_CASADI_CACHE", str(path))
    return path


def _functions(tag):
    x = ca.SX.sym("x", 2)
    return [ca.Function(f"f_{tag}", [x], [ca.vertcat(x[0] * x[1], ca.sin(x[0]))])]


def _call(loaded, tag):
    return np.array(loaded[f"f_{tag}"]([0.5, 3.0])).ravel()


@pytest.mark.parametrize("damage", ["truncate", "zero", "garbage", "writable"])
def test_a_damaged_or_exposed_library_is_rebuilt_not_loaded(cache, damage):
    exact = np.array([1.5, np.sin(0.5)])
    np.testing.assert_allclose(_call(codegen.compile_functions(_functions(damage),
                                                               "probe"), damage), exact)
    lib = next(cache.glob("probe_*.so"))
    good = lib.read_bytes()
    if damage == "truncate":
        lib.write_bytes(good[:len(good) // 3])           # used to give SIGBUS
    elif damage == "zero":
        lib.write_bytes(b"")
    elif damage == "garbage":
        lib.write_bytes(os.urandom(len(good)))
    else:
        lib.chmod(0o666)                                 # others could swap its code
    script = (f"import numpy as np, casadi as ca; from gfb_casadi import codegen\n"
              f"x = ca.SX.sym('x', 2)\n"
              f"f = [ca.Function('f_{damage}', [x], [ca.vertcat(x[0] * x[1], ca.sin(x[0]))])]\n"
              f"print(np.array(codegen.compile_functions(f, 'probe')['f_{damage}']([0.5, 3.0]))"
              f".ravel().tolist())\n")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          env=dict(os.environ, GFB_CASADI_CACHE=str(cache)), timeout=120)
    assert proc.returncode == 0, proc.stderr                # no crash, no load error
    np.testing.assert_allclose(eval(proc.stdout), exact)
    assert codegen.verified(lib) and lib.stat().st_mode & 0o077 == 0


def test_a_cache_directory_others_can_write_is_not_used(tmp_path, monkeypatch):
    shared = tmp_path / "shared"
    shared.mkdir(mode=0o777)
    shared.chmod(0o777)
    monkeypatch.setenv("GFB_CASADI_CACHE", str(shared))
    monkeypatch.setattr(codegen, "_private_dir", None)
    with pytest.warns(RuntimeWarning, match="writable by others"):
        loaded = codegen.compile_functions(_functions("shared"), "probe_shared")
    np.testing.assert_allclose(_call(loaded, "shared"), [1.5, np.sin(0.5)])
    assert not list(shared.iterdir())


# ---------------------------------------------------------------- finding 4: limits
def _quick(**changes):
    import yaml
    d = yaml.safe_load(LINEAR_CASE.read_text().replace("1.0e7", "10000000.0")
                       .replace("1.2e7", "12000000.0").replace("1.0e3", "1000.0")
                       .replace("211.0e9", "211000000000.0").replace("81.2e9", "81200000000.0"))
    for path, value in changes.items():
        node = d
        keys = path.split(".")
        for k in keys[:-1]:
            node = node[int(k)] if isinstance(node, list) else node[k]
        node[int(keys[-1]) if isinstance(node, list) else keys[-1]] = value
    return yaml.safe_dump(d, sort_keys=False)


@pytest.mark.parametrize("change,expected", [
    ({"rotor.shaft.0.elements": 1000000}, "rotor.shaft[0].elements: must be <= 500"),
    ({"analyses.0.modes": 100000000000}, "analyses[0].modes: must be <= 200"),
    ({"analyses.1.n_speeds": 1000000000}, "analyses[1].n_speeds: must be <= 10000"),
    ({"rotor.shaft.0.elements": 500, "rotor.shaft.1.elements": 500},
     "rotor.shaft: 1001 rotor nodes: 4004 DOFs, dense mass, stiffness and gyroscopic "
     "matrices of 0.128 GB each"),
    ({"name": "x" * 300}, "name: must have at most 100 characters"),
])
def test_sizes_are_bounded_at_validate(tmp_path, capsys, change, expected):
    line = one_error(capsys, 2, ["validate", case_file(tmp_path, _quick(**change))])
    assert expected in line, line


def test_mesh_cells_say_what_they_would_cost(tmp_path, capsys):
    text = BEARING.read_text().replace("mesh: {n_theta: 43, n_z: 23}",
                                       "mesh: {n_theta: 1000, n_z: 500}")
    line = one_error(capsys, 2, ["validate", case_file(tmp_path, text)])
    assert "n_theta x n_z = 5e+05 cells" in line and "at most 20000 cells" in line


def test_ntst_below_two_is_refused(tmp_path, capsys):
    text = LINEAR_CASE.read_text() + (
        "  - {name: c, type: continuation, speed_range: [10.0, 100.0], ntst: 1,\n"
        "     excitation_frequencies: [50.0]}\n")
    assert "ntst: must be >= 2" in one_error(capsys, 2, ["validate", case_file(tmp_path, text)])


def _bounded_run(argv, seconds=60, memory=1 << 30):
    """A CLI run in a child with its address space capped (1 GiB) and a time limit."""
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (memory * 4, memory * 4))
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "gfb_casadi", *argv], capture_output=True,
                          text=True, timeout=seconds, preexec_fn=limit)
    return proc, time.perf_counter() - t0


@pytest.mark.parametrize("text,expected", [
    ("name: x\n" + "".join(f"l{i}: &l{i} [" + ",".join([f"*l{i - 1}"] * 9) + "]\n"
                           for i in range(1, 12)).replace("*l0", "lol"),
     "YAML aliases (*name) are not allowed"),
    ("name: x\nanalyses: [{<<: {name: m}, type: modal, speeds: [0]}]\n",
     "YAML merge keys (<<) are not allowed"),
    ("name: " + "[" * 100000, "nested too deeply"),
])
def test_yaml_bombs_are_refused_quickly(tmp_path, text, expected):
    proc, seconds = _bounded_run(["validate", case_file(tmp_path, text)])
    err = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(err) == 1 and expected in err[0], proc.stderr
    assert seconds < 20


def test_a_huge_case_file_is_refused_before_it_is_read(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_text(LINEAR_CASE.read_text() + "#" * (50 << 20))
    proc, seconds = _bounded_run(["validate", str(path)])
    assert proc.returncode == 2 and "at most 1048576" in proc.stderr and seconds < 20


# ---------------------------------------------------------------- finding 5: wrong answers
def test_infinite_coefficients_fail_naming_the_quantity(tmp_path, capsys):
    text = BEARING.read_text().replace("ambient_pressure: 1.0e5", "ambient_pressure: 1.0e308")
    line = one_error(capsys, 1, ["run", case_file(tmp_path, text), "--out",
                                 str(tmp_path / "o"), "--quiet", "--no-plots", "--only",
                                 "coeffs"])
    assert "failed: results not finite: " in line and "stiffness_si: 32 of 32" in line, line
    with h5py.File(tmp_path / "o" / "thesis_bearing.h5", "r") as f:
        assert not f["coeffs"].attrs["success"]


def test_a_branch_short_of_its_speed_range_is_a_failure(tmp_path, capsys):
    text = LINEAR_CASE.read_text() + (
        "  - {name: c, type: continuation, speed_range: [100.0, 2000.0], max_steps: 2,\n"
        "     excitation_frequencies: [300.0], ntst: 10, ncol: 3}\n")
    line = one_error(capsys, 1, ["run", case_file(tmp_path, text), "--out",
                                 str(tmp_path / "o"), "--quiet", "--no-plots", "--only", "c"])
    assert "short of the speed range" in line and "max_steps reached" in line, line


# ---------------------------------------------------------------- findings 6-7: paths
def test_an_output_directory_that_cannot_be_made(capsys):
    line = one_error(capsys, 2, ["run", str(LINEAR_CASE), "--out", "/proc/no/such/dir"])
    assert line.startswith("error: --out: cannot create the output directory")


def test_a_directory_at_the_result_path(tmp_path, capsys):
    (tmp_path / "rotor_linear_bearings.h5").mkdir()
    assert "is a directory" in one_error(capsys, 2, ["run", str(LINEAR_CASE), "--out",
                                                     str(tmp_path)])


def test_a_symlink_at_the_result_path_is_not_written_through(tmp_path, capsys):
    outside = tmp_path / "precious.h5"
    outside.write_bytes(b"not yours")
    out = tmp_path / "out"
    out.mkdir()
    (out / "rotor_linear_bearings.h5").symlink_to(outside)
    assert "symbolic link" in one_error(capsys, 2, ["run", str(LINEAR_CASE), "--out",
                                                    str(out), "--only", "modes"])
    assert cli.main(["run", str(LINEAR_CASE), "--out", str(out), "--only", "modes",
                     "--quiet", "--no-plots", "--force"]) == 0
    assert outside.read_bytes() == b"not yours"
    assert not (out / "rotor_linear_bearings.h5").is_symlink()


def test_a_foreign_file_at_the_result_path_needs_force(tmp_path, capsys):
    (tmp_path / "rotor_linear_bearings.h5").write_text("my notes")
    assert "not a gfb_casadi result file" in one_error(
        capsys, 2, ["run", str(LINEAR_CASE), "--out", str(tmp_path), "--only", "modes"])
    assert (tmp_path / "rotor_linear_bearings.h5").read_text() == "my notes"


def test_export_force_replaces_a_symlink_and_spares_its_target(tmp_path, capsys):
    outside = tmp_path / "Makefile.mine"
    outside.write_text("all:\n\techo mine\n")
    out = tmp_path / "model"
    out.mkdir()
    (out / "Makefile").symlink_to(outside)
    assert cli.main(["export", str(ROOT / "cases" / "thesis_rotor_gfb_nonlinear.yaml"),
                     "--out", str(out), "--force", "--quiet"]) == 0
    capsys.readouterr()
    assert outside.read_text() == "all:\n\techo mine\n"
    assert not (out / "Makefile").is_symlink() and "libgfb_model.so" in \
        (out / "Makefile").read_text()


# ---------------------------------------------------------------- findings 6, 8: files
@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("res")
    assert cli.main(["run", str(LINEAR_CASE), "--out", str(out), "--quiet", "--no-plots"]) == 0
    return out / "rotor_linear_bearings.h5"


def test_damaged_data_is_reported_not_plotted(result, tmp_path, capsys):
    bad = tmp_path / "rotor_linear_bearings.h5"
    bad.write_bytes(result.read_bytes())
    with h5py.File(bad, "r") as f:
        offset = f["campbell/damped_frequency"].id.get_chunk_info(0).byte_offset
    with open(bad, "r+b") as fh:                       # random bytes inside the data
        fh.seek(offset)
        fh.write(np.random.default_rng(0).bytes(64))
    for command in ("info", "plot"):
        line = one_error(capsys, 2, [command, str(bad)])
        assert "damaged" in line and "campbell/damped_frequency" in line, line
    assert not list(tmp_path.glob("*.png"))


def test_a_crafted_result_file_is_one_error(tmp_path, capsys):
    from gfb_casadi.io import results
    path = tmp_path / "crafted.h5"
    with h5py.File(path, "w") as f:
        f.attrs["format"] = results.FORMAT
        g = results.analysis_group(f, "camp", "campbell")
        g["speed"] = np.arange(3.0)
        g["damped_frequency"] = np.arange(3.0)         # 1-D, and no whirl
    line = one_error(capsys, 2, ["plot", str(path), "--out", str(tmp_path)])
    assert "cannot plot /camp (campbell)" in line, line
    path.write_bytes(b"\x89HDF\r\n" + os.urandom(4000))
    assert "not a gfb_casadi result file" in one_error(capsys, 2, ["info", str(path)])

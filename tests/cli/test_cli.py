"""Command-line surface: validate, version/help, argument errors, --only, progress."""
from pathlib import Path

import h5py

import gfb_casadi
from gfb_casadi import cli

LINEAR_CASE = Path(__file__).resolve().parents[2] / "cases" / "rotor_linear_bearings.yaml"


def test_validate_ok_summary(capsys):
    assert cli.main(["validate", str(LINEAR_CASE)]) == 0
    out = capsys.readouterr().out
    assert out.strip() == (f"{LINEAR_CASE}: ok: case 'rotor_linear_bearings', 11 rotor nodes, "
                           "2 bearing(s), analyses: modes (modal), campbell (campbell), "
                           "unbalance (unbalance)")


def test_version_and_help_exit_0(capsys):
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"gfb_casadi {gfb_casadi.__version__}"
    assert cli.main(["run", "--help"]) == 0
    assert "--resume" in capsys.readouterr().out


def test_jobs_must_be_positive(tmp_path, capsys):
    code = cli.main(["run", str(LINEAR_CASE), "--out", str(tmp_path / "o"), "--jobs", "0"])
    assert code == 2
    assert capsys.readouterr().err.strip() == "error: --jobs: must be >= 1, got 0"
    assert not (tmp_path / "o").exists()


def test_only_runs_named_analyses_with_progress(tmp_path, capsys):
    code = cli.main(["run", str(LINEAR_CASE), "--out", str(tmp_path), "--only", "modes",
                     "--only", "unbalance", "--no-plots"])
    assert code == 0
    captured = capsys.readouterr()
    assert "[rotor_linear_bearings] modes: point 3 of 3 (1000 rad/s)" in captured.err
    assert "campbell" not in captured.err
    assert captured.out.strip() == f"wrote {tmp_path / 'rotor_linear_bearings.h5'}"
    with h5py.File(tmp_path / "rotor_linear_bearings.h5", "r") as f:
        assert sorted(f) == ["modes", "unbalance"]
    assert not list(tmp_path.glob("*.png"))


def test_quiet_silences_progress(tmp_path, capsys):
    assert cli.main(["run", str(LINEAR_CASE), "--out", str(tmp_path), "--only", "modes",
                     "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""
    assert sorted(p.name for p in tmp_path.glob("*.png")) == [
        "rotor_linear_bearings_modes_modeshapes.png", "rotor_linear_bearings_modes_stability.png"]


def test_out_that_is_a_file(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert cli.main(["run", str(LINEAR_CASE), "--out", str(blocker / "sub")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --out: cannot create the output")


def test_single_threaded_blas_unless_user_set(monkeypatch, capsys):
    import os
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    monkeypatch.setenv("OMP_WAIT_POLICY", "active")
    assert cli.main(["validate", str(LINEAR_CASE)]) == 0
    assert os.environ["OPENBLAS_NUM_THREADS"] == "1"
    assert os.environ["OMP_WAIT_POLICY"] == "active"          # the user's choice stays

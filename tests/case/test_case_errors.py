"""Malformed cases: `gfb run` prints one line naming the YAML path, exits 2, writes nothing."""
import copy
from pathlib import Path

import pytest
import yaml

from gfb_casadi import cli

LINEAR_CASE = Path(__file__).resolve().parents[2] / "cases" / "rotor_linear_bearings.yaml"


def base():
    return yaml.safe_load(LINEAR_CASE.read_text())


def edit(fn):
    def make():
        d = copy.deepcopy(base())
        fn(d)
        return yaml.safe_dump(d, sort_keys=False)
    return make


def setter(path, value):
    """edit that sets d[k0][k1]... = value (path: list of keys/indices)."""
    def fn(d):
        node = d
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return edit(fn)


def rename_key(path, old, new):
    def fn(d):
        node = d
        for k in path:
            node = node[k]
        node[new] = node.pop(old)
    return edit(fn)


def add_analysis(spec):
    return edit(lambda d: d["analyses"].append(spec))


SYNTAX_ERROR = LINEAR_CASE.read_text().replace("  shaft:", "  shaft: [unclosed", 1)

CASES = {
    "unknown key": (rename_key(["rotor", "shaft", 0], "length", "lenght"),
                    "rotor.shaft[0].lenght: unknown key; did you mean 'length'?"),
    "unknown top-level key": (edit(lambda d: d.update(analysis=[])),
                              "analysis: unknown key; did you mean 'analyses'?"),
    "wrong type": (setter(["rotor", "shaft", 1, "elements"], "five"),
                   "rotor.shaft[1].elements: must be an integer, got 'five'"),
    "negative length": (setter(["rotor", "shaft", 0, "length"], -0.5),
                        "rotor.shaft[0].length: must be > 0, got -0.5"),
    "zero length": (setter(["rotor", "shaft", 1, "length"], 0.0),
                    "rotor.shaft[1].length: must be > 0, got 0.0"),
    "negative diameter": (setter(["rotor", "shaft", 1, "outer_diameter"], -0.01),
                          "rotor.shaft[1].outer_diameter: must be > 0, got -0.01"),
    "disk at missing node": (setter(["rotor", "disks", 0, "node"], 42),
                             "rotor.disks[0].node: must be a node of the shaft (0..10), got 42"),
    "bearing outside shaft": (setter(["bearings", 1, "node"], 11),
                              "bearings[1].node: must be a node of the shaft (0..10), got 11"),
    "non-numeric value": (setter(["rotor", "materials", "steel", "youngs_modulus"], "stiff"),
                          "rotor.materials.steel.youngs_modulus: must be a number, got 'stiff'"),
    "non-numeric matrix entry": (setter(["bearings", 0, "stiffness"], [[1e7, 0], [0, "x"]]),
                                 "bearings[0].stiffness[1][1]: must be a number, got 'x'"),
    "empty shaft": (setter(["rotor", "shaft"], []), "rotor.shaft: must not be empty"),
    "duplicate bearing names": (setter(["bearings", 1, "name"], "left"),
                                "bearings[1].name: duplicate bearing name 'left'"),
    "duplicate analysis names": (setter(["analyses", 2, "name"], "modes"),
                                 "analyses[2].name: duplicate analysis name 'modes'"),
    "inner >= outer diameter": (setter(["rotor", "shaft", 0, "inner_diameter"], 0.05),
                                "rotor.shaft[0].inner_diameter: must be < outer_diameter"),
    "unknown analysis type": (setter(["analyses", 0, "type"], "modall"),
                              "analyses[0].type: must be one of"),
    "analysis output names missing bearing": (
        add_analysis({"name": "cont", "type": "continuation", "speed_range": [10.0, 100.0],
                      "excitation_frequencies": [50.0], "outputs": ["bearing.middle.x"]}),
        "analyses[3].outputs[0]: no rotor bearing named 'middle'"),
    "location precision of 1 or more": (
        add_analysis({"name": "cont", "type": "continuation", "speed_range": [10.0, 100.0],
                      "excitation_frequencies": [50.0], "locate_tol": 1.0}),
        "analyses[3].locate_tol: must be < 1, got 1.0"),
    "negative location precision": (
        add_analysis({"name": "cont", "type": "continuation", "speed_range": [10.0, 100.0],
                      "excitation_frequencies": [50.0], "locate_tol": -1e-6}),
        "analyses[3].locate_tol: must be >= 0, got -1e-06"),
    "transient unbalance outside shaft": (
        add_analysis({"name": "tr", "type": "transient", "mode": "constant_speed",
                      "speed": 100.0, "unbalances": [{"node": 11, "mass_eccentricity": 1e-6}]}),
        "analyses[3].unbalances[0].node: must be a node of the shaft (0..10), got 11"),
    "unknown material": (setter(["rotor", "shaft", 0, "material"], "steal"),
                         "rotor.shaft[0].material: no material 'steal'"),
    "campbell range reversed": (setter(["analyses", 1, "speed_range"], [2000.0, 0.0]),
                                "analyses[1].speed_range: must be [low, high]"),
    "iso grade without service speed": (
        edit(lambda d: d["analyses"][2].pop("service_speed")),
        "analyses[2].service_speed: required key missing"),
    "disk by mass and geometry": (setter(["rotor", "disks", 0, "width"], 0.02),
                                  "rotor.disks[0].width: give a disk either by mass"),
    "YAML syntax error": (lambda: SYNTAX_ERROR, ".yaml, line "),
    "duplicate YAML key": (lambda: LINEAR_CASE.read_text().replace(
        "  gravity: 9.81", "  gravity: 9.81\n  gravity: 0.0"), "duplicate key 'gravity'"),
}


def run_bad(tmp_path, capsys, text):
    case = tmp_path / "case.yaml"
    case.write_text(text)
    out = tmp_path / "out"
    code = cli.main(["run", str(case), "--out", str(out)])
    err = capsys.readouterr().err
    return code, err, out


@pytest.mark.parametrize("label", list(CASES))
def test_bad_case_one_line_exit_2_no_file(label, tmp_path, capsys):
    make, expected = CASES[label]
    code, err, out = run_bad(tmp_path, capsys, make())
    lines = err.strip().splitlines()
    assert code == 2
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    assert expected in lines[0], lines[0]
    assert not out.exists()


def test_unknown_analysis_type_suggests_nearest(tmp_path, capsys):
    _, err, _ = run_bad(tmp_path, capsys, CASES["unknown analysis type"][0]())
    assert "did you mean 'modal'?" in err


def test_yaml_syntax_error_gives_line_number(tmp_path, capsys):
    _, err, _ = run_bad(tmp_path, capsys, SYNTAX_ERROR)
    line = next(i for i, t in enumerate(SYNTAX_ERROR.splitlines(), 1) if "[unclosed" in t)
    # PyYAML reports the problem where the flow sequence is found to be unterminated:
    # at or after the opening line
    reported = int(err.split(", line ")[1].split(":")[0])
    assert reported >= line


def test_missing_file(tmp_path, capsys):
    missing = tmp_path / "nope.yaml"
    code = cli.main(["run", str(missing), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0] == f"error: {missing}: no such case file"
    assert not (tmp_path / "out").exists()


def test_validate_reports_the_same_error(tmp_path, capsys):
    case = tmp_path / "case.yaml"
    case.write_text(CASES["negative length"][0]())
    assert cli.main(["validate", str(case)]) == 2
    line = next(i for i, t in enumerate(case.read_text().splitlines(), 1)
                if "length: -0.5" in t)
    assert capsys.readouterr().err.strip() == \
        f"error: rotor.shaft[0].length: must be > 0, got -0.5 (line {line})"


def test_only_unknown_name(tmp_path, capsys):
    code = cli.main(["run", str(LINEAR_CASE), "--out", str(tmp_path / "o"), "--only", "mode"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("error: --only: no analysis named 'mode'")
    assert "did you mean 'modes'?" in err[0]
    assert not (tmp_path / "o").exists()


def test_bad_command_line_exit_2(capsys):
    assert cli.main(["run"]) == 2
    assert "error: " in capsys.readouterr().err
    assert cli.main(["frobnicate"]) == 2

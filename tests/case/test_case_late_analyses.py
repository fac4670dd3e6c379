"""Strict keys for equilibrium, transient, continuation and stability_map: every key is
checked against its analysis's schema (``gfb_casadi/case/schema/analyses.py``); a typo is
one line on stderr naming the YAML path, with the nearest key suggested, exit 2."""
import ast
import copy
from pathlib import Path

import pytest
import yaml

from gfb_casadi import cli
from gfb_casadi.case import CaseError, load_case, parse_case
from gfb_casadi.case.schema import keys_of
from gfb_casadi.case.schema.analyses import ANALYSIS_SPECS

ROOT = Path(__file__).resolve().parents[2]
CASES = sorted((ROOT / "cases").glob("*.yaml"))
LINEAR_CASE = ROOT / "cases" / "rotor_linear_bearings.yaml"

# One valid analysis of each type on the linear-bearing rotor of cases/rotor_linear_bearings.yaml (bearings left, right; nodes 0..10)
VALID = {
    "equilibrium": {"name": "eq", "type": "equilibrium", "speeds": [100.0, 200.0],
                    "modes": 4, "bearing_model": "reduced", "whirl_frequencies": [100.0],
                    "compare_linear": True, "rotor_fraction": 0.4},
    "transient": {"name": "tr", "type": "transient", "mode": "run_up",
                  "speed_range": [100.0, 500.0], "acceleration": 200.0, "iso_grade": 2.5,
                  "service_speed": 1000.0, "node": 7, "output_nodes": [0, 10],
                  "samples_per_revolution": 16, "method": "cvodes", "rtol": 1e-6,
                  "atol": 1e-8, "compare_linear": True},
    "continuation": {"name": "cont", "type": "continuation", "model": "linear",
                     "speed_range": [100.0, 500.0], "excitation_frequencies": [50.0, 80.0],
                     "deltas": [0.2], "outputs": ["bearing.left.x"], "ds": 10.0,
                     "ntst": "auto", "ncol": 6},
    "stability_map": {"name": "map", "type": "stability_map", "model": "linear",
                      "speed_range": [100.0, 500.0], "excitation_frequency_range": [10.0, 90.0],
                      "n_excitation_frequencies": 5, "delta": 0.3, "campbell": "campbell",
                      "boundary": True, "boundary_ds": 5.0, "boundary_max_steps": 10},
}

# (type, key to misspell, the misspelling)
TYPOS = [("equilibrium", "speeds", "sepeds"), ("equilibrium", "compare_linear", "compare_lienar"),
         ("transient", "acceleration", "acceleraton"),
         ("transient", "samples_per_revolution", "samples_per_revolutions"),
         ("continuation", "excitation_frequencies", "excitation_frequences"),
         ("continuation", "outputs", "output"),
         ("stability_map", "boundary_max_steps", "boundary_maxsteps"),
         ("stability_map", "n_excitation_frequencies", "n_excitation_frequency")]


def case_text(analysis):
    d = yaml.safe_load(LINEAR_CASE.read_text())
    d["analyses"].append(analysis)
    return yaml.safe_dump(d, sort_keys=False)


def with_changes(kind, drop=(), **changes):
    a = copy.deepcopy(VALID[kind])
    for key in drop:
        a.pop(key)
    a.update(changes)
    return case_text(a)


def cli_error(tmp_path, capsys, text, command="run"):
    path = tmp_path / "case.yaml"
    path.write_text(text)
    args = [command, str(path)] + (["--out", str(tmp_path / "out")] if command == "run" else [])
    code = cli.main(args)
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1, lines
    assert not (tmp_path / "out").exists()
    return lines[0]


def _as_read(value):
    """A YAML value as the case object holds it (lists as tuples)."""
    return tuple(_as_read(v) for v in value) if isinstance(value, list) else value


@pytest.mark.parametrize("kind", list(VALID))
def test_valid_analysis_mirrors_its_keys_and_takes_the_defaults(kind):
    a = parse_case(case_text(VALID[kind])).analyses[-1]
    assert (a.name, a.type) == (VALID[kind]["name"], kind)
    given = {k: v for k, v in VALID[kind].items() if k not in ("name", "type")}
    for key, value in given.items():
        assert getattr(a, key) == _as_read(value), key
    for key, k in keys_of(type(a)):
        if key not in given and not k.required and k.default_doc == "":
            assert getattr(a, key) == k.default, key


@pytest.mark.parametrize("kind,key,typo", TYPOS)
def test_typo_is_one_line_with_path_and_suggestion(kind, key, typo, tmp_path, capsys):
    a = copy.deepcopy(VALID[kind])
    a[typo] = a.pop(key) if key in a else 1
    text = case_text(a)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if t.strip().startswith(f"{typo}:"))
    for command in ("run", "validate"):
        err = cli_error(tmp_path, capsys, text, command)
        assert err == (f"error: analyses[3].{typo}: unknown key; did you mean '{key}'? "
                       f"(line {line})"), err


BAD = {
    "equilibrium speeds missing": (with_changes("equilibrium", drop=["speeds"]),
                                   "analyses[3].speeds: required key missing"),
    "equilibrium negative speed": (with_changes("equilibrium", speeds=[100.0, -1.0]),
                                   "analyses[3].speeds[1]: must be >= 0, got -1.0"),
    "equilibrium modes not integer": (with_changes("equilibrium", modes=4.5),
                                      "analyses[3].modes: must be an integer, got 4.5"),
    "equilibrium bool": (with_changes("equilibrium", compare_linear="yes"),
                         "analyses[3].compare_linear: must be true or false, got 'yes'"),
    "equilibrium bearing model": (with_changes("equilibrium", bearing_model="ful"),
                                  "analyses[3].bearing_model: must be one of reduced, full, "
                                  "got 'ful'; did you mean 'full'?"),
    "equilibrium rotor fraction": (with_changes("equilibrium", rotor_fraction=1.5),
                                   "analyses[3].rotor_fraction: must be <= 1, got 1.5"),
    "equilibrium whirl zero": (with_changes("equilibrium", whirl_frequencies=[0.0]),
                               "analyses[3].whirl_frequencies[0]: must be > 0"),
    "transient method": (with_changes("transient", method="cvode"),
                         "analyses[3].method: must be one of cvodes, BDF, Radau, got "
                         "'cvode'; did you mean 'cvodes'?"),
    "transient mode": (with_changes("transient", mode="runup"),
                       "analyses[3].mode: must be one of run_up, constant_speed, "
                       "initial_value, got 'runup'; did you mean 'run_up'?"),
    "transient rtol not positive": (with_changes("transient", rtol=0.0),
                                    "analyses[3].rtol: must be > 0, got 0.0"),
    "transient rtol string": (with_changes("transient", rtol="small"),
                              "analyses[3].rtol: must be a number, got 'small'"),
    "transient run-up needs acceleration": (
        with_changes("transient", drop=["acceleration"]),
        "analyses[3].acceleration: required key missing (with mode run_up)"),
    "transient negative acceleration": (with_changes("transient", acceleration=-5.0),
                                        "analyses[3].acceleration: must be > 0"),
    "transient range reversed": (with_changes("transient", speed_range=[500.0, 100.0]),
                                 "analyses[3].speed_range: must be [low, high]"),
    "transient speed with run-up": (
        with_changes("transient", speed=300.0),
        "analyses[3].speed: only with mode constant_speed or initial_value"),
    "transient constant speed needs speed": (
        with_changes("transient", drop=["speed_range", "acceleration"],
                     mode="constant_speed"),
        "analyses[3].speed: required key missing (with mode constant_speed)"),
    "transient range with constant speed": (
        with_changes("transient", mode="constant_speed", speed=300.0, drop=["acceleration"]),
        "analyses[3].speed_range: only with mode run_up"),
    "transient displacement needs initial_value": (
        with_changes("transient", initial_displacement={"node": 5, "x": 1e-6}),
        "analyses[3].initial_displacement: only with mode initial_value"),
    "transient displacement key": (
        with_changes("transient", drop=["speed_range", "acceleration"], mode="initial_value",
                     speed=300.0, initial_displacement={"node": 5, "dx": 1e-6}),
        "analyses[3].initial_displacement.dx: unknown key"),
    "transient output node": (with_changes("transient", output_nodes=[0, 12]),
                              "analyses[3].output_nodes[1]: must be a node of the shaft "
                              "(0..10), got 12"),
    "transient unbalance node": (with_changes("transient", node=11),
                                 "analyses[3].node: must be a node of the shaft"),
    "transient grade without service speed": (
        with_changes("transient", drop=["service_speed"]),
        "analyses[3].service_speed: required key missing (with iso_grade)"),
    "transient both unbalance forms": (
        with_changes("transient", unbalances=[{"node": 3, "mass_eccentricity": 1e-5}]),
        "analyses[3].iso_grade: give either unbalances or iso_grade, not both"),
    "transient unbalance entry": (
        with_changes("transient", drop=["iso_grade", "service_speed", "node"],
                     unbalances=[{"node": 3, "mass_eccentricty": 1e-5}]),
        "analyses[3].unbalances[0].mass_eccentricty: unknown key; did you mean "
        "'mass_eccentricity'?"),
    "continuation form": (with_changes("continuation", form="oscilator"),
                          "analyses[3].form: must be one of forced, oscillator, got "
                          "'oscilator'; did you mean 'oscillator'?"),
    "continuation ncol": (with_changes("continuation", ncol=9),
                          "analyses[3].ncol: must be <= 7, got 9"),
    "continuation ntst": (with_changes("continuation", ntst="automatic"),
                          "analyses[3].ntst: must be auto or an integer >= 2"),
    "continuation zero excitation": (with_changes("continuation",
                                                  excitation_frequencies=[0.0]),
                                     "analyses[3].excitation_frequencies[0]: must be > 0"),
    "continuation output form": (with_changes("continuation", outputs=["gfb1.x"]),
                                 "analyses[3].outputs[0]: must be bearing.<name>.x|y or "
                                 "rotor.node<k>.x|y"),
    "continuation output node": (with_changes("continuation", outputs=["rotor.node40.y"]),
                                 "analyses[3].outputs[0]: must be a node of the shaft"),
    "continuation both frequency forms": (
        with_changes("continuation", excitation_frequency_range=[10.0, 20.0]),
        "analyses[3].excitation_frequency_range: give either excitation_frequencies or "
        "excitation_frequency_range, not both"),
    "continuation count without range": (
        with_changes("continuation", n_excitation_frequencies=5),
        "analyses[3].n_excitation_frequencies: only with excitation_frequency_range"),
    "continuation modulation key": (
        with_changes("continuation", modulation={"delta_kk": 0.5}),
        "analyses[3].modulation.delta_kk: unknown key; did you mean 'delta_k'?"),
    "continuation modulation matrix": (
        with_changes("continuation", modulation={"left": {"phase_k": [[0, 1], [1]]}}),
        "analyses[3].modulation.left.phase_k: must be a 2x2 matrix"),
    "continuation modulation source missing": (
        with_changes("continuation", modulation_from={"analysis": "exc", "speed": 100.0,
                                                      "excitation_frequency": 50.0}),
        "analyses[3].modulation_from.analysis: no analysis named 'exc' before this one"),
    "continuation modulation source type": (
        with_changes("continuation", modulation_from={"analysis": "modes", "speed": 100.0,
                                                      "excitation_frequency": 50.0}),
        "analyses[3].modulation_from.analysis: analysis 'modes' must be of type "
        "coefficients_excited, not modal"),
    "continuation modulation source speed": (
        with_changes("continuation", modulation_from={"analysis": "modes",
                                                      "excitation_frequency": 50.0}),
        "analyses[3].modulation_from.speed: required key missing"),
    "stability_map campbell name": (with_changes("stability_map", campbell="campbel"),
                                    "analyses[3].campbell: no analysis named 'campbel' "
                                    "before this one"),
    "stability_map campbell type": (with_changes("stability_map", campbell="modes"),
                                    "analyses[3].campbell: analysis 'modes' must be of type "
                                    "campbell, not modal"),
    "stability_map range": (with_changes("stability_map",
                                         excitation_frequency_range=[0.0, 90.0]),
                            "analyses[3].excitation_frequency_range[0]: must be > 0, got 0.0"),
    "stability_map both delta forms": (with_changes("stability_map", deltas=[0.2]),
                                       "analyses[3].delta: give either deltas or delta"),
    "stability_map bool": (with_changes("stability_map", store_branches=1),
                           "analyses[3].store_branches: must be true or false, got 1"),
    "nonlinear has no modulation": (
        with_changes("stability_map", model="nonlinear", modulation={"delta_k": 0.5}),
        "analyses[3].modulation: only with model linear"),
    "continuation has no map keys": (with_changes("continuation", boundary=True),
                                     "analyses[3].boundary: unknown key"),
}


@pytest.mark.parametrize("label", list(BAD))
def test_bad_value_one_line_error(label, tmp_path, capsys):
    text, expected = BAD[label]
    err = cli_error(tmp_path, capsys, text)
    assert err.startswith("error: analyses[3].") and expected in err, err
    assert err.endswith(")") and "(line " in err, err


def test_referenced_analysis_must_come_first():
    d = yaml.safe_load(LINEAR_CASE.read_text())
    d["analyses"].insert(0, copy.deepcopy(VALID["stability_map"]))
    with pytest.raises(CaseError, match=r"^analyses\[0\]\.campbell: no analysis named "
                                        r"'campbell' before this one"):
        parse_case(yaml.safe_dump(d, sort_keys=False))


@pytest.mark.parametrize("path", CASES, ids=[p.name for p in CASES])
def test_every_shipped_case_validates(path, capsys):
    case = load_case(path)
    assert case.analyses
    assert cli.main(["validate", str(path)]) == 0
    assert "ok: case" in capsys.readouterr().out


# ---------------------------------------------------------------- schema vs readers
SRC = ROOT / "gfb_casadi"
RUNNERS = ["analysis/equilibrium.py", "analysis/transient.py", "analysis/rotordynamics.py",
           "analysis/coefficients.py", "analysis/periodic/runner.py",
           "analysis/periodic/model.py", "analysis/periodic/map.py", "case/build.py",
           "io/export/__init__.py"]


def _spec_attributes(path):
    """Attribute names read from a variable called ``spec`` in a module."""
    tree = ast.parse(path.read_text())
    return {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)
            and isinstance(n.value, ast.Name) and n.value.id == "spec"}


@pytest.mark.parametrize("rel", RUNNERS)
def test_every_spec_attribute_a_runner_reads_exists(rel):
    """A runner reading ``spec.<name>`` that no spec has would fail only at run time."""
    known = set()
    for cls in ANALYSIS_SPECS.values():
        known |= {n for n, _ in keys_of(cls)} | {n for n in dir(cls) if not n.startswith("_")}
    read = _spec_attributes(SRC / rel)
    bearing_keys = {"geometry", "gas", "foil", "mesh", "model", "ring", "stiffness",
                    "damping", "speeds", "node", "name", "type"}    # bearing specs
    missing = read - known - bearing_keys
    assert not missing, f"{rel} reads spec.{sorted(missing)}, which no analysis has"


RINGED = """\
name: ringed
rotor:
  materials:
    steel: {youngs_modulus: 211.0e9, shear_modulus: 81.2e9, density: 7810.0}
  shaft:
    - {length: 0.4, outer_diameter: 0.03, elements: 2}
bearings:
  - name: gfb1
    node: 0
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    ring: {inner_radius: 0.02, outer_radius: 0.025, width: 0.03, youngs_modulus: 2.1e11}
  - {name: lin, node: 2, type: linear, stiffness: [[1.0e6, 0.0], [0.0, 1.0e6]]}
analyses:
  - {name: nl, type: continuation, model: nonlinear, speed_range: [1000.0, 2000.0],
     excitation_frequencies: [300.0], deltas: [0.01], bearing_model: full,
     foil_damping_frequency: 500.0, outputs: [bearing.gfb1.x]}
"""


def test_nonlinear_periodic_model_with_a_ring():
    a = parse_case(RINGED).analysis("nl")
    assert (a.model, a.bearing_model, a.foil_damping_frequency) == ("nonlinear", "full", 500.0)
    with pytest.raises(CaseError, match=r"^analyses\[0\]\.table_points: only with model "
                                        r"linear \(line 18\)$"):
        parse_case(RINGED.replace("deltas: [0.01],", "deltas: [0.01], table_points: 9,"))

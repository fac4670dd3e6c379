"""The case reference in the README and the JSON Schema are the schema's, and agree with
what the loader accepts; the README's test command is the one CI runs."""
import copy
import dataclasses
import json
from pathlib import Path

import jsonschema
import pytest

from gfb_casadi import cli
from gfb_casadi.case import CaseError, parse_case, reference
from gfb_casadi.case.reader import read_yaml
from gfb_casadi.case.schema import keys_of
from gfb_casadi.case.schema.analyses import ANALYSIS_SPECS
from gfb_casadi.case.schema.bearings import BEARING_SPECS

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
CASES = sorted((ROOT / "cases").glob("*.yaml"))
SCHEMA = reference.json_schema()


def test_readme_reference_is_the_generated_one():
    section = README.split(reference.START, 1)[1].split(reference.END, 1)[0]
    generated = reference.markdown().split(reference.START, 1)[1].split(reference.END)[0]
    assert section == generated, ("README's case reference is stale: run "
                                  "python -m gfb_casadi.case.reference README.md")


def _blocks():
    """Every block class reachable from the case."""
    seen, todo = [], [reference.Case]
    while todo:
        cls = todo.pop()
        if cls in seen:
            continue
        seen.append(cls)
        todo += [k.spec for _, k in keys_of(cls) if k.spec is not None]
    return seen + list(BEARING_SPECS.values()) + list(ANALYSIS_SPECS.values())


@pytest.mark.parametrize("cls", _blocks(), ids=lambda c: c.__name__)
def test_every_key_has_a_description_and_numbers_a_unit(cls):
    assert cls.__doc__, cls
    for name, k in keys_of(cls):
        assert k.doc, f"{cls.__name__}.{name} has no description"
        if k.kind in ("num", "nums", "range"):
            assert k.unit, f"{cls.__name__}.{name} is a number without a unit"
        assert f"`{name}`" in README, f"{cls.__name__}.{name} not in the README"
    non_keys = {f.name for f in dataclasses.fields(cls)} - {n for n, _ in keys_of(cls)}
    assert non_keys <= {"name", "text", "source"}, non_keys


@pytest.mark.parametrize("path", CASES, ids=[p.name for p in CASES])
def test_shipped_cases_are_valid_for_the_json_schema(path):
    data = read_yaml(path.read_text(), str(path))
    jsonschema.validate(data, SCHEMA)


QUICK = ROOT / "cases" / "rotor_linear_bearings.yaml"


@pytest.mark.parametrize("change,path", [
    (lambda d: d["rotor"]["shaft"][0].update(lenght=0.5), "lenght"),
    (lambda d: d["rotor"]["shaft"][0].update(elements="five"), "elements"),
    (lambda d: d["analyses"][1].update(n_speeds=1), "n_speeds"),
    (lambda d: d["analyses"][0].update(type="modall"), "type"),
    (lambda d: d["bearings"][0].update(stiffness=[[1.0, 0.0]]), "stiffness"),
])
def test_json_schema_and_loader_refuse_the_same_mistakes(change, path):
    data = read_yaml(QUICK.read_text(), "q")
    jsonschema.validate(data, SCHEMA)
    bad = copy.deepcopy(data)
    change(bad)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, SCHEMA)
    with pytest.raises(CaseError, match=path):
        parse_case(json.dumps(bad))


def test_null_takes_the_default_in_both():
    data = read_yaml(QUICK.read_text(), "q")
    data["analyses"][0]["modes"] = None
    jsonschema.validate(data, SCHEMA)
    assert parse_case(json.dumps(data)).analyses[0].modes == 6


def test_gfb_schema_prints_the_json_schema(capsys):
    assert cli.main(["schema"]) == 0
    assert json.loads(capsys.readouterr().out) == json.loads(json.dumps(SCHEMA))
    assert cli.main(["schema", "--markdown"]) == 0
    assert capsys.readouterr().out.strip() == reference.markdown().strip()


def test_every_analysis_type_is_in_the_readme_table():
    section = README.split("### `analyses[i]`", 1)[1].split("\n## ", 1)[0]
    for kind in ANALYSIS_SPECS:
        assert f"| `{kind}` |" in section and f"#### `{kind}`" in section, kind


def test_setup_commands_match_ci():
    ci = (ROOT / ".ci" / "run").read_text().strip().splitlines()[-1]
    assert ci in README
    assert ("python3 -m venv .venv && . .venv/bin/activate && pip install -e . && "
            "gfb run cases/quickstart.yaml --out out/") in README

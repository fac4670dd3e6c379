"""The README documents every case key, and its test command is the one CI runs."""
import dataclasses
import re
from pathlib import Path

from gfb_casadi.case import specs as case_spec
from gfb_casadi.case.specs import ANALYSIS_OPTIONS

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
NOT_YAML = {"text", "source", "options"}      # Case bookkeeping, not case-file keys


def test_every_dataclass_field_is_documented():
    documented = set(re.findall(r"`([a-z_]+)", README))
    missing = []
    for obj in vars(case_spec).values():
        if dataclasses.is_dataclass(obj) and isinstance(obj, type):
            for f in dataclasses.fields(obj):
                if f.name not in NOT_YAML and f.name not in documented:
                    missing.append(f"{obj.__name__}.{f.name}")
    assert not missing, missing


def _analysis_tables():
    """{heading: [first-column key names]} of the key tables of the analyses section."""
    section = README.split("### `analyses[i]`", 1)[1].split("\n## ", 1)[0]
    tables, heading = {}, None
    for line in section.splitlines():
        if line.startswith("#### ") or (line.startswith("`") and line.endswith("only:")):
            heading = line.lstrip("# ").strip()
            tables[heading] = []
        elif heading and line.startswith("| `"):
            tables[heading] += re.findall(r"`([a-z_]+)`", line.split("|")[1])
    return tables


def test_every_option_key_is_documented_in_its_analysis_table():
    tables = _analysis_tables()
    periodic = tables["`continuation` and `stability_map`"]
    documented = {"equilibrium": tables["`equilibrium`"],
                  "transient": tables["`transient`"], "continuation": periodic,
                  "stability_map": periodic + tables["`stability_map` only:"]}
    for kind, keys in ANALYSIS_OPTIONS.items():
        missing = set(keys) - set(documented[kind])
        assert not missing, f"{kind}: {sorted(missing)} not in its README table"
        unknown = set(documented[kind]) - set(keys)
        assert not unknown, f"{kind}: README documents {sorted(unknown)}, not accepted"


def test_every_analysis_type_is_in_the_readme_table():
    from gfb_casadi.case import ANALYSIS_TYPES
    section = README.split("### `analyses[i]`", 1)[1].split("\n## ", 1)[0]
    for kind in ANALYSIS_TYPES:
        assert f"| `{kind}` |" in section, kind


def test_setup_commands_match_ci():
    ci = (ROOT / ".ci" / "run").read_text().strip().splitlines()[-1]
    assert ci in README
    assert ("python3 -m venv .venv && . .venv/bin/activate && pip install -e . && "
            "gfb run cases/quickstart.yaml --out out/") in README

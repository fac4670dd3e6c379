"""The layer rules of docs/architecture.md, checked from the imports of every module
(module-level and inside functions), and the size limit of a module."""
import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "gfb_casadi"
MODULES = sorted(PACKAGE.rglob("*.py"))
MAX_LINES = 500

# the layer of a module: its first package below gfb_casadi (or the module's own name)
FORBIDDEN = {
    "continuation": {"models", "analysis", "case", "run", "cli", "plotting", "io"},
    "models": {"analysis", "run", "cli", "plotting", "case", "io", "continuation"},
    "case": {"analysis", "run", "cli", "plotting", "io", "continuation"},
    "io": {"run", "cli", "plotting"},
    "plotting": {"analysis", "run", "cli", "case", "models", "continuation"},
    "reading": {"run", "cli", "analysis", "models", "continuation"},
}
# reading.py: read_results, the user's objects with .plot(), a front end like run.py
MAY_IMPORT_PLOTTING = {"analysis", "run", "cli", "plotting", "reading"}


def layer_of(path: Path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def dotted(path: Path, root: Path = PACKAGE) -> str:
    rel = path.relative_to(root.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path, root: Path = PACKAGE):
    """(imported gfb_casadi module, imported names) of every import in ``path``."""
    tree = ast.parse(path.read_text())
    here = dotted(path, root)
    package = here if path.name == "__init__.py" else here.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, []) for a in node.names if a.name.startswith("gfb_casadi")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            if module.startswith("gfb_casadi"):
                names = [a.name for a in node.names]
                out.append((module, names))
                out += [(f"{module}.{n}", []) for n in names]     # submodules imported
    return out


def target_layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_layer_rules(path):
    layer = layer_of(path)
    for module, names in imports(path):
        target = target_layer(module)
        if target is None or target == layer:
            continue
        assert target not in FORBIDDEN.get(layer, ()), \
            f"{layer} must not import {target}: {module}"
        if target == "plotting":
            assert layer in MAY_IMPORT_PLOTTING, f"only analysis, run, cli, reading draw: {module}"
        private = [n for n in names if n.startswith("_") and n != "__version__"]
        assert not private, f"imports private names {private} of {module}"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_module_size(path):
    n = len(path.read_text().splitlines())
    assert n <= MAX_LINES, f"{n} lines (at most {MAX_LINES})"


def test_the_rules_see_a_violation(tmp_path):
    """The import parser finds relative, function-local and private imports."""
    root = tmp_path / "gfb_casadi"
    (root / "continuation").mkdir(parents=True)
    probe = root / "continuation" / "probe.py"
    probe.write_text("def f():\n    from ..models import system\n    from ..case.load import _x\n")
    found = imports(probe, root)
    assert ("gfb_casadi.models", ["system"]) in found
    assert ("gfb_casadi.case.load", ["_x"]) in found

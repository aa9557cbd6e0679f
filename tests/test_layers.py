"""Layer order of the modules around the solver: domain code, figures, runners, command line.

Lowest first:

1. domain: records, reduction, the plot data (`tunnel.plot_data`, `tunnel.span_loads`),
   section tables (`tunnel.sections`, `tunnel.section_builder`), campaign files
   (`tunnel.campaign`), input files (`tunnel.io.toml`, ...), tunnel data (`tunnel.io.tables`),
   the branch map;
2. figures: `tunnel.plots` (draws what layer 1 computes);
3. runners and pages: `tunnel.batch`, `tunnel.io.index_page`;
4. the command line: `tunnel.cli*`.

Each layer is imported in a fresh interpreter in which the layers above it cannot be
imported (a meta-path finder refuses them), and the source of each layer is searched for
imports of a higher layer anywhere, including inside functions (the lazy imports that keep
start-up light).  A module that reached upwards fails here with the name it reached for.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "tunnel"

DOMAIN = ["tunnel.records", "tunnel.reduction", "tunnel.plot_data", "tunnel.span_loads", "tunnel.sections",
          "tunnel.section_builder", "tunnel.section_builder.post_stall", "tunnel.section_builder.table",
          "tunnel.section_builder.summary", "tunnel.section_builder.polar", "tunnel.section_builder.airfoil",
          "tunnel.section_builder.recipe", "tunnel.campaign", "tunnel.io.tables", "tunnel.io.toml",
          "tunnel.io.specimen_schema", "tunnel.io.maneuver", "tunnel.branches", "tunnel.initial_wake"]
FIGURES = ["tunnel.plots", "tunnel.plots.style", "tunnel.plots.static", "tunnel.plots.oscillation",
           "tunnel.plots.flight", "tunnel.plots.span_loads", "tunnel.plots.comparison", "tunnel.plots.sections",
           "tunnel.plots.render", "tunnel.plots.geometry"]
RUNNERS = ["tunnel.batch", "tunnel.io.index_page"]
COMMAND_LINE = ["tunnel.cli", "tunnel.cli_batch", "tunnel.cli_flight", "tunnel.cli_sections"]

#: (layer, the packages above it)
LAYERS = [
    (DOMAIN, FIGURES[:1] + RUNNERS + COMMAND_LINE),
    (FIGURES, RUNNERS + COMMAND_LINE),
    (RUNNERS, COMMAND_LINE),
]

_REFUSE = """
import importlib, importlib.abc, sys
above = {above!r}
class Refuse(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if any(name == a or name.startswith(a + ".") for a in above):
            raise ImportError("import of " + name + " refused: it is above this layer")
        return None
sys.meta_path.insert(0, Refuse())
for name in {layer!r}:
    importlib.import_module(name)
print("imported", len({layer!r}))
"""


@pytest.mark.parametrize("layer, above", LAYERS, ids=["domain", "figures", "runners"])
def test_each_layer_imports_without_the_layers_above(layer, above):
    out = subprocess.run([sys.executable, "-c", _REFUSE.format(layer=layer, above=above)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr.strip().splitlines()[-1:]
    assert out.stdout.split() == ["imported", str(len(layer))]


def _source(module: str) -> Path:
    path = PACKAGE.parent / Path(*module.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def _imported(module: str) -> set[str]:
    """Every module a source file imports, at any depth (absolute names)."""
    tree = ast.parse(_source(module).read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
    return names


@pytest.mark.parametrize("layer, above", LAYERS, ids=["domain", "figures", "runners"])
def test_no_lazy_import_reaches_a_higher_layer(layer, above):
    bad = {m: sorted(n for n in _imported(m) if any(n == a or n.startswith(a + ".") for a in above))
           for m in layer}
    assert not {m: v for m, v in bad.items() if v}


#: Private names still imported across modules, by files being restructured elsewhere
#: (issue 11 items 2-3); each is to be switched to a public name and removed from this list.
KNOWN_PRIVATE_IMPORTS = {
    ("tunnel/stepping.py", "tunnel.geometry", "_cross"),
    ("tunnel/stepping.py", "tunnel.sections", "_H"),
    ("tunnel/stepping.py", "tunnel.sections", "_N_HALF"),
    ("tunnel/branches.py", "tunnel.runs", "_case_record"),
    ("tunnel/branches.py", "tunnel.runs", "_options_dict"),
    ("tunnel/branches.py", "tunnel.runs", "_panel_geometry"),
    ("tunnel/branches.py", "tunnel.runs", "_units"),
    ("tunnel/flight.py", "tunnel.runs", "_options_dict"),
    ("tunnel/flight.py", "tunnel.runs", "_panel_geometry"),
    ("tunnel/flight.py", "tunnel.runs", "_units"),
} | {("tunnel/cli_flight.py", "tunnel.cli", name) for name in (
    "_assess", "_command_line", "_config_error", "_console", "_core_option", "_fail", "_guard", "_load_specimen",
    "_main", "_run_and_write", "_solver_options", "_summary")}


def test_no_module_imports_another_modules_private_names():
    """``from tunnel.x import _name`` across modules (private modules such as
    `tunnel._compiled` are imported whole, as modules)."""
    found = set()
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("tunnel"):
                for alias in node.names:
                    if (alias.name.startswith("_") and not alias.name.startswith("__")
                            and (node.module + "." + alias.name) != "tunnel._compiled"):
                        found.add((path.relative_to(PACKAGE.parent).as_posix(), node.module, alias.name))
    assert found - KNOWN_PRIVATE_IMPORTS == set()
    assert KNOWN_PRIVATE_IMPORTS - found == set(), "switched: remove from KNOWN_PRIVATE_IMPORTS"

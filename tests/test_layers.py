"""The package's layers: every module imports only its own layer and the layers below.

docs/architecture.md names the layers and what each module does.  Two checks:

- every ``import`` of a tunnel module anywhere in the package (at the top of a file or
  inside a function) goes to the same or a lower layer, and the modules import no
  private (underscore) name of another module, and there is no import cycle;
- each layer imports (its modules at module level) with every higher layer's modules
  made unimportable, in a fresh interpreter.
"""

from __future__ import annotations

import ast
import fnmatch
import subprocess
import sys
import textwrap

import pytest

from tests.conftest import ROOT

#: Lowest first; a module's layer is the first whose patterns match its dotted name.
LAYERS = [
    ("foundations", ["tunnel.conventions", "tunnel.induction", "tunnel._compiled", "tunnel._compiled_*", "tunnel.kernels",
                     "tunnel.sections", "tunnel.section_files", "tunnel.reynolds_sections", "tunnel.specimen", "tunnel.geometry", "tunnel.bodies",
                     "tunnel.lifting_line", "tunnel.blas", "tunnel.stall_model", "tunnel.options", "tunnel.frames", "tunnel.records",
                     "tunnel.reduction", "tunnel.maneuver", "tunnel.atmosphere", "tunnel.rigid_body",
                     "tunnel.dynamic_stall"]),
    ("aerodynamics", ["tunnel.model", "tunnel.wake", "tunnel.influence", "tunnel.guesses", "tunnel.recovery",
                      "tunnel.loads", "tunnel.step"]),
    ("motion", ["tunnel.march", "tunnel.rigs"]),
    ("configuration", ["tunnel.validation", "tunnel.config", "tunnel.campaign_config", "tunnel.resources"]),
    ("runs", ["tunnel.runs", "tunnel.trim", "tunnel.modes", "tunnel.flight", "tunnel.branches",
              "tunnel.section_builder", "tunnel.section_builder.*", "tunnel.sectionbuild*", "tunnel.plot_data",
              "tunnel.plot_data.*", "tunnel.span_loads", "tunnel.initial_wake"]),
    ("files", ["tunnel.io", "tunnel.io.*", "tunnel.campaign", "tunnel.plots", "tunnel.plots.*"]),
    ("interface", ["tunnel.api", "tunnel.batch", "tunnel.batch.*"]),
    ("command line", ["tunnel.cli", "tunnel.cli_*", "tunnel.cli.*", "tunnel.__main__"]),
]


def _modules() -> dict[str, ast.Module]:
    out = {}
    for path in sorted((ROOT / "tunnel").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = ast.parse(path.read_text(encoding="utf-8"))
    return out


MODULES = _modules()


def _layer(name: str) -> int:
    for i, (_, patterns) in enumerate(LAYERS):
        if any(fnmatch.fnmatchcase(name, p) for p in patterns):
            return i
    raise AssertionError(f"{name} is in no layer: add it to tests/test_layers.py and docs/architecture.md")


def _target(name: str) -> str | None:
    """The package module an imported dotted name lives in."""
    while name not in MODULES and "." in name:
        name = name.rsplit(".", 1)[0]
    return name if name in MODULES and name != "tunnel" else None


def _imports(tree: ast.Module):
    """(module imported, names imported from it) of every tunnel import in a module."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("tunnel"):
                    yield a.name, []
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("tunnel"):
            names = [a.name for a in node.names]
            if node.module == "tunnel":       # `from tunnel import kernels`: the submodules
                for a in names:
                    yield f"tunnel.{a}", []
            else:
                yield node.module, names


def test_every_module_has_a_layer():
    for name in MODULES:
        if name != "tunnel":
            _layer(name)


def test_imports_go_down_the_layers_and_never_to_private_names():
    bad = []
    for name, tree in MODULES.items():
        if name == "tunnel":
            continue                 # the package re-exports tunnel.api lazily
        here = _layer(name)
        for module, names in _imports(tree):
            target = _target(module)
            if target is None or target == name:
                continue
            if _layer(target) > here:
                bad.append(f"{name} ({LAYERS[here][0]}) imports {target} ({LAYERS[_layer(target)][0]})")
            private = [n for n in names if n.startswith("_") and n != "__version__"]
            if private:
                bad.append(f"{name} imports private {', '.join(private)} from {target}")
    assert not bad, "\n".join(bad)


def test_no_import_cycles():
    graph = {name: {t for m, _ in _imports(tree) if (t := _target(m)) and t != name}
             for name, tree in MODULES.items() if name != "tunnel"}
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(node, path):
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycle.extend(path[path.index(nxt):] + [nxt] if nxt in path else [node, nxt])
                return True
            if state.get(nxt) is None and visit(nxt, path + [nxt]):
                return True
        state[node] = 2
        return False

    for node in sorted(graph):
        if state.get(node) is None and visit(node, [node]):
            break
    assert not cycle, " -> ".join(cycle)


@pytest.mark.parametrize("k", range(len(LAYERS)))
def test_each_layer_imports_without_the_layers_above(k):
    """In a fresh interpreter, imports of the higher layers' modules raise; the layer's
    own modules still import."""
    above = sorted(n for n in MODULES if n != "tunnel" and _layer(n) > k)
    mine = sorted(n for n in MODULES if n != "tunnel" and _layer(n) <= k and n != "tunnel.__main__")
    code = textwrap.dedent(f"""
        import importlib, importlib.abc, sys
        BLOCKED = set({above!r})
        class Block(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                if name in BLOCKED:
                    raise ImportError(f"{{name}} is above the layer")
                return None
        sys.meta_path.insert(0, Block())
        for name in {mine!r}:
            importlib.import_module(name)
    """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, f"layer {LAYERS[k][0]}: {res.stderr.strip().splitlines()[-1:]}"

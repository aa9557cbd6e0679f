"""The package's layers: every package imports only its own layer and the layers below.

The layers are the table "Packages by layer" of docs/architecture.md, read here: one row per
package or top-level module, lowest layer first, so the page and this test cannot disagree.
Four checks:

- every module of the package belongs to a row of the table, and every row names modules
  that exist;
- every ``import`` of a tunnel module anywhere in the package (at the top of a file or
  inside a function) goes to the same or a lower layer; no module imports another
  module's private (underscore) name, nor an underscore module of another package;
- there is no import cycle, between the packages' modules or inside a package (among the
  imports that run: those under ``if TYPE_CHECKING:`` are read by the type check only);
- each layer imports (its modules at module level) with every higher layer's modules
  made unimportable, in a fresh interpreter (one for all the layers, lowest first).
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import textwrap

from tests.conftest import ROOT

ARCHITECTURE = ROOT / "docs" / "architecture.md"


def _layers() -> list[tuple[str, list[str]]]:
    """(layer name, its packages and top-level modules), lowest first, from the page's table."""
    text = ARCHITECTURE.read_text(encoding="utf-8")
    section = text.split("## Packages by layer", 1)[1].split("\n## ", 1)[0]
    layers: dict[str, list[str]] = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 3 or not cells[1].startswith("`tunnel"):
            continue
        layer = cells[0] or list(layers)[-1]
        layers.setdefault(layer, []).extend(re.findall(r"`(tunnel[\w.]*)`", cells[1]))
    return list(layers.items())


def _modules() -> dict[str, ast.Module]:
    out = {}
    for path in sorted((ROOT / "tunnel").rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = ast.parse(path.read_text(encoding="utf-8"))
    return out


LAYERS = _layers()
MODULES = _modules()


def _unit(name: str) -> str:
    """The row of the table a module belongs to: its package (``tunnel.<package>``) or itself."""
    for _, units in LAYERS:
        for unit in sorted(units, key=len, reverse=True):
            if name == unit or (unit != "tunnel" and name.startswith(unit + ".")):
                return unit
    raise AssertionError(f"{name} is in no row of docs/architecture.md, 'Packages by layer'")


def _layer(name: str) -> int:
    unit = _unit(name)
    return next(i for i, (_, units) in enumerate(LAYERS) if unit in units)


def _target(name: str) -> str | None:
    """The package module an imported dotted name lives in."""
    while name not in MODULES and "." in name:
        name = name.rsplit(".", 1)[0]
    return name if name in MODULES and name != "tunnel" else None


def _type_only(tree: ast.Module) -> set[int]:
    """The ids of the import nodes under ``if TYPE_CHECKING:`` (read by the type check only)."""
    out: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and (
            (isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING")
            or (isinstance(node.test, ast.Attribute) and node.test.attr == "TYPE_CHECKING")
        ):
            out.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return out


def _imports(tree: ast.Module, runtime: bool = False):
    """(module imported, names imported from it) of every tunnel import in a module; a name
    imported from a package that is itself a module is reported as that module.
    ``runtime``: leave out the imports under ``if TYPE_CHECKING:``, which never run."""
    skip = _type_only(tree) if runtime else set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("tunnel"):
                    yield a.name, []
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("tunnel"):
            names = [a.name for a in node.names]
            submodules = [n for n in names if f"{node.module}.{n}" in MODULES]
            for n in submodules:
                yield f"{node.module}.{n}", []
            rest = [n for n in names if n not in submodules]
            if node.module != "tunnel" and (rest or not submodules):
                yield node.module, rest


def test_the_table_lists_every_module_and_only_modules_that_exist():
    listed = [u for _, units in LAYERS for u in units]
    assert len(LAYERS) >= 8 and "tunnel.aero" in listed, "the layer table of docs/architecture.md was not read"
    assert sorted(set(listed)) == sorted(listed), "a package is listed twice"
    missing = [u for u in listed if u not in MODULES]
    assert not missing, f"docs/architecture.md lists modules that do not exist: {missing}"
    for name in MODULES:
        _unit(name)


def test_at_most_eight_modules_at_the_top():
    top = sorted(p.name for p in (ROOT / "tunnel").glob("*.py"))
    assert len(top) <= 8, top


def test_imports_go_down_the_layers_and_never_to_private_names():
    bad = []
    for name, tree in MODULES.items():
        if name == "tunnel":
            continue  # the package re-exports tunnel.api lazily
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
            leaf, parent = target.rsplit(".", 1)[1], target.rsplit(".", 1)[0]
            if (
                leaf.startswith("_")
                and not leaf.startswith("__")
                and name != parent
                and not name.startswith(parent + ".")
            ):
                bad.append(f"{name} imports {target}, a private module of another package")
    assert not bad, "\n".join(bad)


def test_inside_a_package_names_come_from_their_own_module():
    """A module never imports a name through its own package's ``__init__`` (the package
    re-exports what its modules define, so that import would run in a circle)."""
    bad = []
    for name, tree in MODULES.items():
        for module, names in _imports(tree):
            if names and name.startswith(module + ".") and module != "tunnel":
                bad.append(f"{name} imports {', '.join(names)} from its package {module}")
    assert not bad, "\n".join(bad)


def test_the_private_module_rule_catches_a_back_door():
    """The rule above on a made-up import: a command-line module reaching into the kernels."""
    tree = ast.parse("import tunnel.aero.kernels._compiled_step as compiled\n")
    ((module, _),) = list(_imports(tree))
    target = _target(module)
    parent = target.rsplit(".", 1)[0]
    assert target.rsplit(".", 1)[1].startswith("_") and not "tunnel.cli.first_run".startswith(parent + ".")


def test_no_import_cycles():
    graph = {  # the imports that run (a type-only import may close a loop: it never runs)
        name: {t for m, _ in _imports(tree, runtime=True) if (t := _target(m)) and t != name}
        for name, tree in MODULES.items()
        if name != "tunnel"
    }
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(node, path):
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycle.extend(path[path.index(nxt) :] + [nxt] if nxt in path else [node, nxt])
                return True
            if state.get(nxt) is None and visit(nxt, path + [nxt]):
                return True
        state[node] = 2
        return False

    for node in sorted(graph):
        if state.get(node) is None and visit(node, [node]):
            break
    assert not cycle, " -> ".join(cycle)


def test_each_layer_imports_without_the_layers_above():
    """In a fresh interpreter, layer after layer from the lowest: the layer's modules import
    while every module of the higher layers raises at its import.  The layers below were
    imported at their own turn, under a block that also held this layer, so each layer is
    checked as in an interpreter of its own (the modules of its layer and below imported, every
    higher one unimportable), in one interpreter instead of one per layer."""
    steps = [
        (
            LAYERS[k][0],
            sorted(n for n in MODULES if n != "tunnel" and _layer(n) > k),
            sorted(n for n in MODULES if n != "tunnel" and _layer(n) == k and n != "tunnel.__main__"),
        )
        for k in range(len(LAYERS))
    ]
    code = textwrap.dedent(f"""
        import importlib, importlib.abc, sys
        BLOCKED = set()
        class Block(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                if name in BLOCKED:
                    raise ImportError(f"{{name}} is above the layer")
                return None
        sys.meta_path.insert(0, Block())
        for layer, above, mine in {steps!r}:
            BLOCKED.clear()
            BLOCKED.update(above)
            loaded = sorted(set(above) & set(sys.modules))
            if loaded:
                sys.exit(f"layer {{layer}}: {{loaded[0]}} (above it) was imported by a layer below")
            for name in mine:
                try:
                    importlib.import_module(name)
                except ImportError as exc:
                    sys.exit(f"layer {{layer}}: {{name}}: {{exc}}")
        print(len({steps!r}))
    """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr.strip().splitlines()[-1:]
    assert res.stdout.split() == [str(len(LAYERS))]  # every layer was checked


def test_ci_runs_the_linter_of_the_lint_extra():
    """.ci/run installs the ruff and the mypy that pyproject.toml's ``lint`` extra pins, and runs
    them before the tests, the README's test command last and verbatim."""
    import tomllib

    pins = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]["lint"]
    ci = (ROOT / ".ci" / "run").read_text()
    for tool in ("ruff", "mypy"):
        pin = next(p for p in pins if p.startswith(f"{tool}=="))
        assert f'"{pin}"' in ci
    assert ci.index("ruff check .") < ci.index("\nmypy\n") < ci.index("pytest")
    assert ci.rstrip().endswith('pip install -e ".[test]" && python -m pytest -q')

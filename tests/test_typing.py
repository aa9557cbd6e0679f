"""The typed packages: every public callable of tunnel.aero, tunnel.results and tunnel.config is
fully annotated (every parameter and the return), so that the type check (mypy, run by
.ci/run with pyproject.toml's [tool.mypy]) checks their callers too.

Public: a module-level function or a method of a module-level class whose name has no
leading underscore (and each such class's ``__init__``), in a module whose name has none
(the compiled kernels' private modules are numba functions, typed by their signatures).
"""

from __future__ import annotations

import ast
import tomllib

import pytest

from tests.conftest import ROOT

PACKAGES = ("aero", "results", "config")


def _unannotated(fn: ast.FunctionDef) -> list[str]:
    args = fn.args.posonlyargs + fn.args.args + fn.args.kwonlyargs
    if args and args[0].arg in ("self", "cls"):
        args = args[1:]
    missing = [a.arg for a in args if a.annotation is None]
    for star, arg in (("*", fn.args.vararg), ("**", fn.args.kwarg)):
        if arg is not None and arg.annotation is None:
            missing.append(star + arg.arg)
    if fn.returns is None and fn.name != "__init__":
        missing.append("return")
    return missing


def _public_callables(tree: ast.Module):
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and not node.name.startswith("_"):
            yield node.name, node
        if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            for m in node.body:
                if isinstance(m, ast.FunctionDef) and (not m.name.startswith("_") or m.name == "__init__"):
                    yield f"{node.name}.{m.name}", m


@pytest.mark.parametrize("package", PACKAGES)
def test_public_callables_are_fully_annotated(package):
    bad = []
    for path in sorted((ROOT / "tunnel" / package).rglob("*.py")):
        if path.name.startswith("_") and path.name != "__init__.py":
            continue
        for name, fn in _public_callables(ast.parse(path.read_text(encoding="utf-8"))):
            missing = _unannotated(fn)
            if missing:
                bad.append(f"{path.relative_to(ROOT)}:{fn.lineno} {name}: {', '.join(missing)}")
    assert not bad, "\n".join(bad)


def test_the_type_check_covers_these_packages():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["mypy"]
    assert sorted(config["files"]) == sorted(f"tunnel/{p}" for p in PACKAGES)

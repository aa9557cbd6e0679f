"""A package's re-exports imported on first use (PEP 562's module ``__getattr__``).

The packages that pull in heavy libraries (`tunnel.io`, `tunnel.campaign`) and `tunnel.plots`
name their public objects in a table, name -> module, and import a module only when one of its
names is first asked for.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def exports(package: str, table: Mapping[str, str]) -> Callable[[str], Any]:
    """The module ``__getattr__`` of ``package`` that imports ``table[name]`` when ``name`` is
    first asked for and returns its attribute ``name``; any other name raises AttributeError."""

    def __getattr__(name: str) -> Any:
        if name in table:
            return getattr(importlib.import_module(table[name]), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__

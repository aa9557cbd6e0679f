"""The package as installed: its version written once, its type information shipped.

Reference: pyproject.toml (PEP 621 ``[project]``, PEP 561 ``py.typed``).
"""

from __future__ import annotations

import tomllib

import tunnel
from tests.conftest import ROOT


def test_the_version_is_pyprojects():
    """``tunnel.__version__`` comes from the distribution's metadata (importlib.metadata), which
    pyproject.toml's ``version`` writes; nothing in the package writes it a second time."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert tunnel.__version__ == project["version"]
    source = (ROOT / "tunnel" / "__init__.py").read_text()
    assert project["version"] not in source


def test_type_information_is_shipped():
    """``tunnel/py.typed`` exists and is package data, so that an installed tunnel is typed."""
    assert (ROOT / "tunnel" / "py.typed").is_file()
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "py.typed" in config["tool"]["setuptools"]["package-data"]["tunnel"]

"""The documentation inside the repository, checked against the code.

- docs/cli.md is what docs/scripts/cli_reference.py writes from the typer application now,
  and every argument and option has a help text (the page is made of them).
- No tracked file names a path outside the repository: a user's clone has nothing beside it.
  The committed campaigns, rigs and specimens resolve every path they name inside the clone.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from tests.conftest import ROOT

sys.path.insert(0, str(ROOT / "docs" / "scripts"))
import cli_reference  # noqa: E402

# --------------------------------------------------------------------------- docs/cli.md


def test_cli_reference_is_current():
    """docs/cli.md against the page the typer application gives now."""
    page = ROOT / "docs" / "cli.md"
    if not page.is_file() or page.read_text(encoding="utf-8") != cli_reference.render():
        pytest.fail("docs/cli.md is out of date: run python docs/scripts/cli_reference.py", pytrace=False)


def test_every_command_argument_and_option_has_a_help_text():
    missing = []

    def walk(path, command):
        if not (command.help or "").strip():
            missing.append(" ".join(path))
        for param in command.params:
            if not (getattr(param, "help", None) or "").strip():
                missing.append(f"{' '.join(path)} {param.opts[0] if param.opts else param.name}")
        for name, sub in (getattr(command, "commands", None) or {}).items():
            walk([*path, name], sub)

    walk(["tunnel"], cli_reference._cli())
    assert not missing, "without a help text: " + ", ".join(missing)


# --------------------------------------------------------------------------- paths


def _tracked_files() -> list[Path]:
    try:
        res = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: the tracked files are unknown")
    return [ROOT / name for name in res.stdout.decode().split("\0") if name]


#: Paths that lead out of a clone: the sibling directory of the development machine and its
#: absolute root (written in two parts, so that this file does not match itself).
OUTSIDE = re.compile(r"\.\./shared|" + "/wo" + "rk/")


def test_no_tracked_file_names_a_path_outside_the_repository():
    hits = []
    for path in _tracked_files():
        if not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" in data[:8192]:  # figures, arrays: not text
            continue
        for number, line in enumerate(data.decode("utf-8", "replace").splitlines(), start=1):
            if OUTSIDE.search(line):
                hits.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()[:100]}")
    assert not hits, "paths outside the repository (cite the publication, or vendor the file):\n" + "\n".join(hits)


def _inside(path: Path) -> bool:
    return path.resolve().is_relative_to(ROOT.resolve())


def test_committed_campaigns_resolve_inside_the_repository():
    """Every specimen, rig and data file a committed campaign names exists inside the clone."""
    campaigns = sorted((ROOT / "rigs" / "campaigns").glob("*.toml"))
    assert campaigns
    for file in campaigns:
        table = tomllib.loads(file.read_text())
        root = file.parent / table.get("root", ".")
        named = list(table.get("specimens", []))
        for run in table.get("runs", []):
            named += [run["rig"]] if "rig" in run else []
            named += run.get("specimens", [])
        named += [c["data"] for c in table.get("compare", [])]
        for name in named:
            path = root / name
            assert _inside(path) and path.exists(), f"{file.relative_to(ROOT)}: {name}"


def test_committed_specimens_read_their_tables_inside_the_repository():
    for file in sorted((ROOT / "specimens").glob("*.toml")):
        table = tomllib.loads(file.read_text())
        for name, section in table["sections"].items():
            paths = [section["table"]] if "table" in section else [t["table"] for t in section["tables"]]
            for p in paths:
                path = file.parent / p
                assert _inside(path) and path.is_file(), f"{file.relative_to(ROOT)}: sections.{name}: {p}"

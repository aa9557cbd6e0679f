"""Shared paths and fixtures of the test suite.

Tests import the paths (``from tests.conftest import ROOT, BASIC``) and take the
fixtures by name.  Synthetic result records come from `tests.factories`, synthetic
wings from `tests.wings`.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

#: The repository root, its specimens and rigs.
ROOT = Path(__file__).resolve().parents[1]
SPECIMENS = ROOT / "specimens"
RIGS = ROOT / "rigs"
BASIC = str(SPECIMENS / "basic_wing.toml")
YANKEE = str(SPECIMENS / "yankee.toml")
#: The reference tunnel data (NASA TM-86309 Table III), vendored (tests/data/README.md).
TUNNEL_STATIC_CSV = ROOT / "tests" / "data" / "tunnel_static_aa1.csv"
#: The command line in a subprocess (the installed package of this interpreter).
TUNNEL = [sys.executable, "-m", "tunnel"]


def wait_for(predicate, timeout: float, what: str) -> None:
    """Poll ``predicate`` every 0.05 s until it is true; AssertionError after ``timeout`` s."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def child_pids(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (Linux: read from /proc)."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


@pytest.fixture(scope="session")
def basic_wing():
    """specimens/basic_wing.toml, loaded once."""
    from tunnel.io.toml import load_specimen

    return load_specimen(BASIC)


@pytest.fixture(scope="session")
def yankee():
    """specimens/yankee.toml (the complete airplane), loaded once."""
    from tunnel.io.toml import load_specimen

    return load_specimen(YANKEE)

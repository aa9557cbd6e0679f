"""Shared paths and fixtures of the test suite.

Tests import the paths (``from tests.conftest import ROOT, BASIC``) and take the
fixtures by name.  Synthetic result records come from `tests.factories`, synthetic
wings from `tests.wings`.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

# One BLAS thread in each test process and the runs it starts (unless set already): the numpy
# Newton path solves many small systems, and with the two worker processes on the two cores
# BLAS threads only contend (a 32-panel spread-model sweep beside two busy processes: 43.7 s
# with OpenBLAS's default threads, 11.3 s with one).  OpenBLAS reads it when numpy loads, which
# is after this module in the test processes.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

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

# ---------------------------------------------------------------------------- the lanes
#
# CI (``python -m pytest -q``) runs every test not marked ``slow``; the tests marked ``slow``
# (long studies, the deep fuzz search, the command line's whole-job subprocess checks) are
# an opt-in lane: ``python -m pytest -q --runslow`` runs everything, ``-m slow`` the slow
# ones alone.  The developer's lane ``-m "not slow and not cli"`` also leaves out the tests
# of tests/cli/ (each of which drives the command line, most in a subprocess).


def pytest_addoption(parser):
    parser.addoption(
        "--runslow",
        action="store_true",
        default=False,
        help="also run the tests marked slow (the opt-in lane: long studies, the deep fuzz search)",
    )


def _runs_slow(config) -> bool:
    """--runslow, or a -m expression that names the marker (``-m slow``; ``-m "not slow"`` deselects anyway)."""
    return bool(config.getoption("--runslow") or "slow" in (config.getoption("markexpr") or ""))


def pytest_configure(config):
    # the fuzz tests' depth per input kind (tests/cli/test_fuzz.py): a few draws in CI, the
    # full search in the slow lane; TUNNEL_FUZZ_EXAMPLES set by hand stands
    os.environ.setdefault("TUNNEL_FUZZ_EXAMPLES", "30" if _runs_slow(config) else "3")


def pytest_collection_modifyitems(config, items):
    cli = Path(__file__).resolve().parent / "cli"
    skip = pytest.mark.skip(reason="slow: the opt-in lane (python -m pytest --runslow, or -m slow)")
    runs_slow = _runs_slow(config)
    for item in items:
        if Path(str(item.fspath)).resolve().is_relative_to(cli):
            item.add_marker(pytest.mark.cli)
        if not runs_slow and "slow" in item.keywords:
            item.add_marker(skip)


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

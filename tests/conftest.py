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

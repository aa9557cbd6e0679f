"""docs/tutorial.md cannot rot: its commands run, in a cheap form, and do what it says.

The tutorial's files and commands are read from the markdown by docs/scripts/tutorial.py
(the script that made its figures); here they run in-process (the command line through
typer's test runner, the Python snippet with runpy) with fewer angles and a shorter
oscillation (`tutorial.CHEAP`).  Every command must exit 0, and the files the tutorial
names must exist afterwards.
"""

from __future__ import annotations

import runpy
import shlex
import sys
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from tests.conftest import ROOT
from tunnel.cli.main import app

sys.path.insert(0, str(ROOT / "docs" / "scripts"))
import tutorial  # noqa: E402

runner = CliRunner()


def _in_process(command: str, workdir: Path, echo: bool) -> None:
    args = shlex.split(command)
    if args[0] == "python":
        runpy.run_path(str(workdir / args[1]), run_name="__main__")
        return
    assert args[0] == "tunnel", command
    res = runner.invoke(app, args[1:])
    assert res.exit_code == 0, f"{command}: exit {res.exit_code}\n{res.output}"


def test_tutorial_lists_its_steps():
    steps = tutorial.steps()
    files = [name for kind, name, _ in steps if kind == "file"]
    commands = [c for kind, c, _ in steps if kind == "run"]
    assert files == ["naca2412.toml", "my_wing.toml", "read_result.py", "my_wing.avl"]
    assert [c.split()[1] if c.startswith("tunnel") else c for c in commands] == [
        "sections",
        "show",
        "validate",
        "static",
        "roll-osc",
        "python read_result.py",
        "report",
        "import",
        "validate",
    ]
    assert all(tutorial.cheap(c) != c for c in commands if c.split()[1:2] in (["static"], ["roll-osc"]))


@pytest.mark.slow
def test_tutorial_commands_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    tutorial.run(tmp_path, fast=True, echo=False, execute=_in_process)
    out = capsys.readouterr().out
    assert "alpha   0.0 deg: Clp + Clbetadot sin(alpha) = " in out
    for name in tutorial.FIGURES:
        assert (tmp_path / name).is_file(), name
    with h5py.File(tmp_path / "reports" / "my_wing-roll-osc.h5", "r") as f:
        assert list(f["reduction/alpha_deg"][:]) == [0.0, 12.0]
    assert (tmp_path / "report" / "my_wing-roll-osc-damping.png").is_file()
    assert (tmp_path / "my_wing_avl.toml").is_file()
    # section 8 says the AVL file is the same wing: the same panels, to the 5 decimals of its numbers
    from tunnel.aero.geometry import discretize
    from tunnel.io.toml import load_specimen

    a, b = (discretize(load_specimen(tmp_path / n)) for n in ("my_wing.toml", "my_wing_avl.toml"))
    for key in ("a", "b", "control", "chord", "chord_dir"):
        assert getattr(a, key) == pytest.approx(getattr(b, key), abs=1e-5), key

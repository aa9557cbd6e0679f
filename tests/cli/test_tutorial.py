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
import numpy as np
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


def test_tutorial_installs_the_extras_its_steps_need():
    """The tutorial's install line names every optional extra its commands need
    (`tunnel.extras`): a section table from an airfoil and the AVL import need ``sections``.
    The slow test below runs with every extra installed, so it cannot see a missing one."""
    import re

    text = tutorial.TUTORIAL.read_text(encoding="utf-8")
    steps = tutorial.steps(text)
    files = {name: body for kind, name, body in steps if kind == "file"}
    needed = set()
    for command in (c for kind, c, _ in steps if kind == "run"):
        words = command.split()
        if words[:3] == ["tunnel", "import", "avl"]:
            needed.add("sections")
        if words[:3] == ["tunnel", "sections", "build"] and re.search(r'method\s*=\s*"airfoil"', files[words[3]]):
            needed.add("sections")
    installs = re.findall(r"^pip install (.+)$", text, re.M)
    assert installs, "the tutorial has no install line"
    named = set(re.findall(r"\[([\w,]+)\]", installs[0]))
    named = {extra for group in named for extra in group.split(",")}
    assert needed == {"sections"} and needed <= named, (needed, installs[0])


def test_the_tutorials_table_is_checked_against_the_program():
    """docs/scripts/tutorial.py, which runs the tutorial in full and makes its figures, reports
    the rows of its shown table that the program no longer prints (`table_drift`)."""
    (command, rows), *others = tutorial.shown_tables()
    assert command == "tunnel roll-osc my_wing.toml --alpha 0:24:4" and not others
    assert [r.split()[0] for r in rows] == ["0.0", "4.0", "8.0", "12.0", "16.0", "20.0", "24.0"]
    # the program's rows as it prints them (the columns the table leaves out in between)
    printed = "\n".join(f"{row.split('...')[0]} -0.0081 -0.1909 -0.0000 {row.split('...')[1]}  " for row in rows)
    assert tutorial.table_drift({command: printed}) == []
    moved = printed.replace("ok (35 it)", "ok (753 it)")
    (drift,) = tutorial.table_drift({command: moved})
    assert "ok (35 it)" in drift and "ok (753 it)" in drift
    assert len(tutorial.table_drift({command: ""})) == len(rows)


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
    # section 8 says the AVL file is the same wing: the same panel edges (AVL's -sine spacing is the
    # specimen's cosine), to the 5 decimals of its numbers; the import puts each control point at
    # AVL's control station, where the chord is the planform's (docs/theory.md section 11)
    from tunnel.aero.geometry import discretize
    from tunnel.io.toml import load_specimen

    a, b = (discretize(load_specimen(tmp_path / n)) for n in ("my_wing.toml", "my_wing_avl.toml"))
    for key in ("a", "b"):
        assert getattr(a, key) == pytest.approx(getattr(b, key), abs=1e-5), key
    # AVL turns the 2 deg about the span line, 3 deg of dihedral: atan(tan 2 / cos 3) = 2.0027 deg here
    assert b.chord_dir == pytest.approx(a.chord_dir, abs=1e-4)
    inc = np.degrees(np.arctan2(-b.chord_dir[:, 2], b.chord_dir[:, 0]))
    assert inc == pytest.approx(np.degrees(np.arctan(np.tan(np.radians(2.0)) / np.cos(np.radians(3.0)))), abs=1e-3)
    y = np.abs(b.control[:, 1])
    assert b.chord == pytest.approx(1.6 - 0.8 * y / 4.99315, abs=1e-5)  # the planform's chord at the control station
    assert np.all(np.abs(b.control[:, 1]) > np.minimum(np.abs(b.a[:, 1]), np.abs(b.b[:, 1])))

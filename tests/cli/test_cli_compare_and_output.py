"""Command-line regressions of issue 14 (runtime part): --compare checked before the run,
a result file that can be repeated from itself, --version, defaults and units in every --help."""

from __future__ import annotations

import hashlib

import h5py
import pytest
import typer
from typer.testing import CliRunner

from tests.conftest import BASIC, ROOT
from tunnel import __version__
from tunnel.cli.main import app
from tunnel.io.hdf5 import read_run

S = ["--alpha", "4", "--cycles", "2", "--steps-per-cycle", "16", "--no-png"]
runner = CliRunner()


def test_compare_with_a_bad_data_file_replaces_nothing(tmp_path):
    """Issue 14, item 4: the existing result was replaced, then the run exited 2."""
    out = tmp_path / "o.h5"
    out.write_bytes(b"an earlier result")
    data = tmp_path / "d.csv"
    data.write_text("# source: test\nalpha_deg,not_a_reduction_column\n0,1\n")
    res = runner.invoke(app, ["roll-osc", BASIC, *S, "--out", str(out), "--compare", str(data)])
    assert res.exit_code == 2
    assert res.output.startswith(f"error: {data}: none of the data columns")
    assert len(res.output.strip().splitlines()) == 1
    assert out.read_bytes() == b"an earlier result"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.csv", "o.h5"]


def test_result_file_holds_its_section_tables(tmp_path):
    """Issue 14, item 5: the section tables were neither stored nor hashed."""
    out = tmp_path / "o.h5"
    res = runner.invoke(app, ["roll-osc", BASIC, *S, "--out", str(out)])
    assert res.exit_code == 0, res.output
    table = ROOT / "specimens" / "sections" / "naca_64_2-415.csv"
    stored = read_run(out).section_tables
    assert set(stored) == {"naca_64_2_415"}
    entry = stored["naca_64_2_415"]
    assert entry["path"] == "sections/naca_64_2-415.csv"
    assert entry["text"] == table.read_text(encoding="utf-8")
    assert entry["sha256"] == hashlib.sha256(table.read_bytes()).hexdigest()
    with h5py.File(out) as f:  # beside the specimen text, as docs/formats.md has it
        assert "sections/naca_64_2_415" in f["specimen"]


def test_version():
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0 and res.output.strip() == f"tunnel {__version__}"


def _commands():
    group = typer.main.get_command(app)
    return [(name, cmd) for name, cmd in group.commands.items()]


@pytest.mark.parametrize("name", [n for n, _ in _commands()])
def test_every_help_shows_defaults(name):
    """Issue 14, item 6: every --help shows defaults and units.  An option either has a default
    the help prints ([default: ...]), or its text says what the default is, or it is required."""
    cmd = dict(_commands())[name]
    for param in cmd.params:
        if param.param_type_name != "option" or param.name == "help":
            continue
        text = param.help or ""
        shown = param.show_default is not False and param.default is not None  # a flag: off unless given
        assert param.required or shown or "default" in text.lower(), f"{name} {param.opts[0]}: {text!r}"
        if param.opts[0] in _QUANTITIES:
            assert "[" in text, f"{name} {param.opts[0]}: no unit in {text!r}"


#: Options that hold a quantity: their help gives its unit in brackets.
_QUANTITIES = {
    "--velocity",
    "--density",
    "--amplitude",
    "--frequency",
    "--alpha",
    "--beta",
    "--duration",
    "--dt",
    "--wake-chords",
    "--altitude",
    "--tail-incidence",
    "--pb2v",
    "--qc2v",
    "--rb2v",
    "--cycles",
    "--discard-cycles",
    "--steps-per-cycle",
    "--core-radius",
    "--workers",
}

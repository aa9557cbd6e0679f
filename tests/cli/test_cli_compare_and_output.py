"""Command-line regressions of issue 14 (runtime part): --compare checked before the run,
a result file that can be repeated from itself, --version, defaults and units in every --help."""

from __future__ import annotations

import hashlib
import os

import h5py
import pytest
import typer
from typer.testing import CliRunner

from tests.conftest import BASIC, ROOT
from tunnel import __version__
from tunnel.cli.main import app
from tunnel.io.hdf5 import read_run
from tunnel.plots import workers

S = ["--alpha", "4", "--cycles", "2", "--steps-per-cycle", "16", "--no-png"]
S_PNG = [x for x in S if x != "--no-png"]  # the same run with its figures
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


def _recorded_servers(monkeypatch) -> tuple[list, list]:
    """Every figure server a command forks, and the order of its forks and preparations."""
    import tunnel.api

    servers: list = []
    events: list[str] = []

    class Recorded(workers.FigureServer):
        def __init__(self):
            super().__init__()
            self.forked = self.pid
            servers.append(self)
            events.append("server")

    prepare = tunnel.api.prepare

    def prepared(*args, **kwargs):
        events.append("prepare")
        return prepare(*args, **kwargs)

    monkeypatch.setattr(workers, "FigureServer", Recorded)
    monkeypatch.setattr(tunnel.api, "prepare", prepared)
    return servers, events


@pytest.mark.skipif(not workers.available(), reason="figures are forked on Linux with 2+ processors only")
def test_the_figure_server_is_forked_before_the_run_is_prepared(tmp_path, monkeypatch):
    """The command forks its figure server before it prepares the run (so that matplotlib
    loads while the kernels are imported and the input checked), once, and that server draws
    the run's figures: they are the bytes drawn in this process (`render_png`)."""
    from tunnel.plots.render import figure_names, render_png

    servers, events = _recorded_servers(monkeypatch)
    out = tmp_path / "o.h5"
    res = runner.invoke(app, ["roll-osc", BASIC, *S_PNG, "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert events == ["server", "prepare"]
    assert servers[0].pid == 0  # used and ended
    run = read_run(out)
    names = figure_names(run, "o")
    here = render_png(run, range(len(names)))
    assert [(tmp_path / name).read_bytes() for name in names] == here


@pytest.mark.skipif(not workers.available(), reason="figures are forked on Linux with 2+ processors only")
def test_a_command_refused_before_its_run_ends_its_figure_server(tmp_path, monkeypatch):
    """Bad input (a rig key out of range, exit 2) after the figure server was forked: the
    command ends the server and reaps it, and the next command forks its own."""
    servers, events = _recorded_servers(monkeypatch)
    res = runner.invoke(app, ["roll-osc", BASIC, "--cycles", "0", "--out", str(tmp_path / "o.h5")])
    assert res.exit_code == 2, res.output
    assert len(servers) == 1 and servers[0].pid == 0
    assert not (tmp_path / "o.h5").exists()
    res = runner.invoke(app, ["roll-osc", BASIC, *S_PNG, "--out", str(tmp_path / "o.h5")])
    assert res.exit_code == 0, res.output
    assert len(servers) == 2 and events[-2:] == ["server", "prepare"]
    for server in servers:
        with pytest.raises(ChildProcessError):
            os.waitpid(server.forked, os.WNOHANG)  # reaped

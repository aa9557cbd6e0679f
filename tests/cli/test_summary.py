"""The summary a command prints after its run (tunnel.cli.summary): the table rendered ahead,
while the figures are drawn elsewhere, is the text the command would print at the end."""

from __future__ import annotations

import dataclasses
import io

import pytest
from rich.console import Console

from tests import factories
from tunnel.cli import summary as summary_module
from tunnel.cli.main import OSCILLATION_COLUMNS
from tunnel.io.transaction import write_result

#: the main job's columns: a table wider than a terminal of 120 columns with the red status
COLUMNS = OSCILLATION_COLUMNS["roll-osc"]


@pytest.fixture(scope="module")
def run():
    """A roll run with one case flagged unconverged (the red status and the closing line)."""
    record = factories.roll_osc_run(alphas_deg=(0.0, 20.0), cycles=2, steps_per_cycle=8)
    bad = dataclasses.replace(
        record.cases[1],
        attrs=dict(record.cases[1].attrs, converged=False, unconverged_steps=2, max_residual=3e-3),
    )
    return dataclasses.replace(record, cases=[record.cases[0], bad])


def _printed(monkeypatch, terminal: bool, show) -> str:
    """What ``show()`` prints through the summary's consoles: a plain file (as under a pipe)
    or a colour terminal of 120 columns."""
    out = io.StringIO()

    def console():
        if terminal:
            return Console(file=out, force_terminal=True, color_system="truecolor", width=120, highlight=False)
        return Console(file=out, highlight=False, width=160)

    monkeypatch.setattr(summary_module, "make_console", console)
    show()
    return out.getvalue()


@pytest.mark.parametrize("terminal", [False, True])
def test_a_table_rendered_ahead_prints_the_same_text(run, monkeypatch, terminal):
    """`render_table` then `summary` prints, byte for byte, what `summary` alone prints (the
    colours of a terminal included); `render_table` itself prints nothing."""
    written = ["reports/r.h5", "reports/r-damping.png"]
    plain = _printed(monkeypatch, terminal, lambda: summary_module.summary(run, written, False, COLUMNS))
    assert "NOT CONVERGED" in plain and "wrote reports/r.h5" in plain
    assert _printed(monkeypatch, terminal, lambda: summary_module.render_table(run, COLUMNS)) == ""
    ahead = _printed(monkeypatch, terminal, lambda: summary_module.summary(run, written, False, COLUMNS))
    assert ahead == plain


def test_a_table_rendered_for_another_run_or_columns_is_not_printed(run, monkeypatch):
    """The table printed is always that of the run and columns asked for: one rendered ahead
    for another run, or for other columns, is dropped."""
    other = dataclasses.replace(run, specimen_name="another")
    want = _printed(monkeypatch, False, lambda: summary_module.summary(run, [], False, COLUMNS))
    for ahead_run, ahead_columns in ((other, COLUMNS), (run, COLUMNS[:2])):
        summary_module.render_table(ahead_run, ahead_columns)
        assert _printed(monkeypatch, False, lambda: summary_module.summary(run, [], False, COLUMNS)) == want
        assert summary_module._Rendered.table is None  # used or dropped, never kept


def test_no_table_is_rendered_ahead_for_a_console_that_styles_by_its_own_calls(run, monkeypatch):
    """A legacy Windows console takes its styles through the console's own calls, not the
    rendered text: nothing is rendered ahead for it, and `summary` renders the table itself."""

    def legacy():
        console = Console(file=io.StringIO(), highlight=False, width=160)
        monkeypatch.setattr(console, "legacy_windows", True)
        return console

    monkeypatch.setattr(summary_module, "make_console", legacy)
    summary_module.render_table(run, COLUMNS)
    assert summary_module._Rendered.table is None


def test_a_table_that_fails_to_render_ahead_fails_where_it_did(run, monkeypatch):
    """`render_table` runs inside the output transaction: a table that cannot be built (a case
    without its solver status) raises nothing there, so the files are installed, and `summary`
    raises after them, as before."""
    broken = dataclasses.replace(run, cases=[dataclasses.replace(run.cases[0], attrs={})])
    summary_module.render_table(broken, COLUMNS)
    assert summary_module._Rendered.table is None
    with pytest.raises(KeyError):
        _printed(monkeypatch, False, lambda: summary_module.summary(broken, [], False, COLUMNS))


class _Drawing:
    """Figures drawn 'elsewhere': their names first, their bytes at `collect`."""

    def __init__(self, events, staged):
        self.events, self.staged, self.names = events, staged, ["r-damping.png"]

    def collect(self, check=None):
        self.events.append("collect")
        return [(self.names[0], b"\x89PNG\r\n\x1a\n" + b"IEND\xaeB`\x82")]


def test_meanwhile_runs_after_the_result_file_and_before_the_figures_are_collected(run, tmp_path):
    """`write_result`'s ``meanwhile`` is called once the HDF5 file is staged, while the figures
    are drawn elsewhere, before they are collected; without figures drawn elsewhere, never."""
    events: list[str] = []
    path = tmp_path / "r.h5"

    def meanwhile():
        staged = [p.name for p in tmp_path.rglob("r.h5")]
        events.append(f"meanwhile {staged}")

    written = write_result(path, run, "v", draw=lambda run_, stem: _Drawing(events, tmp_path), meanwhile=meanwhile)
    assert events == ["meanwhile ['r.h5']", "collect"]
    assert [p.name for p in written] == ["r.h5", "r-damping.png"]
    events.clear()
    write_result(tmp_path / "s.h5", run, "v", png=False, meanwhile=meanwhile)
    assert events == []

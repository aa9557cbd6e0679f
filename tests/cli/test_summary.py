"""The summary a command prints after its run (tunnel.cli.summary): the table rendered ahead,
while the figures are drawn elsewhere, is the text the command would print at the end."""

from __future__ import annotations

import dataclasses
import io

import numpy as np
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


def _table_at(run, width: int, terminal: bool = False) -> list[str]:
    """The summary's lines for ``run`` on a console of ``width`` columns (escape codes of a
    colour terminal removed)."""
    import re

    out = io.StringIO()
    console = Console(file=out, force_terminal=terminal, color_system="truecolor", width=width, highlight=False)
    summary_module._show(console, run, COLUMNS)
    assert console.width == width  # the console is left as it was
    return re.sub(r"\x1b\[[0-9;]*m", "", out.getvalue()).splitlines()


def _cells(lines: list[str], alpha: str) -> list[str]:
    return next(line.split() for line in lines if line.split()[:1] == [alpha])


@pytest.mark.parametrize("terminal", [False, True])
def test_on_a_narrow_console_no_number_or_ok_status_is_broken(run, terminal):
    """The main job's table (about 110 columns) on a terminal of 80: the headers wrap at their
    spaces, and every row keeps its numbers and its ``ok (N it)`` status on one line, within 80
    columns; only a NOT CONVERGED status wraps.  Below the narrow layout's own width (60
    columns) the table is printed at that width rather than cutting a number."""
    wide = _table_at(run, 160, terminal)
    first = _cells(wide, "0.0")
    assert first[-3:] == ["ok", "(5", "it)"] and len(first) == len(COLUMNS) + 3
    for width in (80, 60):
        lines = _table_at(run, width, terminal)
        assert not any("…" in line for line in lines), lines
        assert _cells(lines, "0.0") == first  # the same words: nothing cut, nothing wrapped
        assert _cells(lines, "20.0")[: len(COLUMNS)] == _cells(wide, "20.0")[: len(COLUMNS)]
        table = lines[: lines.index(next(line for line in lines if line.startswith("-")))]
        assert max(len(line.rstrip()) for line in table) <= max(width, 75)
    assert "Clp+Clbdot" in " ".join(_table_at(run, 80, terminal))  # the header's words whole


def test_a_value_not_defined_is_shown_as_such_and_said_why(run):
    """One kept cycle: the cycles' spread and the damping's standard error are NaN in the file;
    the table shows ``-`` and one line says why (``nan`` before)."""
    assert all(np.isnan(run.reduction[k]).all() for k in ("cycle_spread", "Clp_plus_Clbetadot_sin_alpha_sem"))
    lines = _table_at(run, 160)
    assert _cells(lines, "0.0")[len(COLUMNS) - 2 : len(COLUMNS)] == ["-", "-"]
    assert not any("nan" in line for line in lines)
    notes = [line for line in lines if line.startswith("- in ")]
    assert notes == [
        "- in spread, damp. s.e.: need two kept cycles, and the run kept one (--cycles minus --discard-cycles)"
    ]
    kept = factories.roll_osc_run(alphas_deg=(0.0,), cycles=3, steps_per_cycle=8)
    assert not [line for line in _table_at(kept, 160) if line.startswith("- in ")]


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

"""The summary a command prints after a run: the table, the solver status, --strict."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tunnel.cli.console import make_console
from tunnel.cli.exits import EXIT_UNCONVERGED, Failure

#: A value the table shows as `UNDEFINED` (NaN in the file), said why under it (`_why_undefined`).
UNDEFINED = "-"


def _why_undefined(key: str) -> str:
    """Why the reduction column ``key`` holds NaN: the cycles' spread and a damping's standard
    error (a column ending in ``_sem``) over the kept cycles need two of them."""
    if key == "cycle_spread" or key.endswith("_sem"):
        return "need two kept cycles, and the run kept one (--cycles minus --discard-cycles)"
    return "not defined for that case"


def _table(run: Any, columns: list[tuple[str, str]], console: Any) -> tuple[Any, int | None, int, list[str]]:
    """The summary's table of ``run`` for ``console`` (one row per case: the ``columns``'
    values, then the solver's status), the width to print it at (None: the console's), the
    number of cases with unconverged steps, and the notes that go under it (for the values
    shown as `UNDEFINED`).

    A number or an ``ok (N it)`` status is never broken across lines: on a console narrower
    than the table, the headers wrap at their spaces and the columns are one space apart
    (`_fit`); only a NOT CONVERGED status wraps."""
    import numpy as np

    red = run.reduction
    n = len(run.cases)
    bad = 0
    rows: list[tuple[list[str], str]] = []
    undefined: list[tuple[str, str]] = []
    for i in range(n):
        attrs = run.cases[i].attrs
        cells = []
        for title, key in columns:
            v = red[key][i] if key in red else attrs.get(key, "")
            if key == "alpha_deg":
                cells.append(f"{float(v):.1f}")
            elif isinstance(v, (float, np.floating)) and np.isnan(v):
                cells.append(UNDEFINED)
                if (title, key) not in undefined:
                    undefined.append((title, key))
            elif isinstance(v, (float, np.floating)):
                cells.append(f"{v:.4f}")
            else:
                cells.append(str(v))
        if attrs["converged"]:
            status = f"ok ({attrs['iterations_max']} it)"
        else:
            bad += 1
            status = (
                f"[red]NOT CONVERGED[/red] {attrs.get('unconverged_steps', '?')} step(s), "
                f"res {attrs['max_residual']:.1e}"
            )
        rows.append((cells, status))
    title = f"{run.specimen_name} — {run.rig_kind}"
    table, width = _fit(title, [t for t, _ in columns], rows, console)
    why: dict[str, list[str]] = {}
    for t, key in undefined:
        why.setdefault(_why_undefined(key), []).append(t)
    notes = [f"{UNDEFINED} in {', '.join(titles)}: {reason}" for reason, titles in why.items()]
    return table, width, bad, notes


def _fit(title: str, heads: list[str], rows: list[tuple[list[str], str]], console: Any) -> tuple[Any, int | None]:
    """The rich table of ``rows`` (cells, status) under ``heads``, and the width to print it at
    (None: the console's).  As it is where the console is wide enough; else each column as wide
    as its widest number and its header's longest word, one space apart, the headers wrapped at
    their spaces; on a console narrower than that too, at that width (the terminal then breaks
    the lines, but no number is cut)."""
    from rich.measure import Measurement
    from rich.table import Table
    from rich.text import Text

    def build(widths: list[int] | None) -> Any:
        table = Table(
            title=title,
            show_lines=False,
            box=None,
            pad_edge=False,
            collapse_padding=widths is not None,
            padding=(0, 1),
        )
        for j, head in enumerate(heads):
            table.add_column(head, justify="right", width=None if widths is None else widths[j])
        table.add_column("solver", justify="left", width=None if widths is None else widths[-1])
        for cells, status in rows:
            table.add_row(*cells, status)
        return table

    table = build(None)
    if Measurement.get(console, console.options.update_width(1 << 16), table).maximum <= console.width:
        return table, None
    widths = [
        max([len(cells[j]) for cells, _ in rows] + [len(w) for w in head.split()]) for j, head in enumerate(heads)
    ]
    # the status: an ok (N it) whole, and what the console has left (a NOT CONVERGED status wraps)
    done = max([len(status) for _, status in rows if not status.startswith("[")] + [len("solver")])
    longest = max(len(Text.from_markup(status)) for _, status in rows)
    widths.append(min(longest, max(done, console.width - sum(widths) - len(widths))))
    needed = sum(widths) + len(widths) - 1
    return build(widths), (needed if needed > console.width else None)


def _show(console: Any, run: Any, columns: list[tuple[str, str]]) -> int:
    """Print the summary's table of ``run`` on ``console`` (`_table`; at its own width where it
    is wider than the console: rich would otherwise fit it to the console's width) and the
    notes under it; returns the number of cases with unconverged steps."""
    table, width, bad, notes = _table(run, columns, console)
    wide = console.width
    if width is not None:
        console.width = width
    try:
        console.print(table)
    finally:
        console.width = wide
    for note in notes:
        console.print(note, markup=False)
    return bad


class _Rendered:
    """The summary table `render_table` rendered ahead: (the run, its columns, the text, the
    count of unconverged cases), or None."""

    table: tuple[Any, list[tuple[str, str]], str, int] | None = None


def render_table(run: Any, columns: list[tuple[str, str]]) -> None:
    """Render the summary's table of ``run`` now, as `summary` would print it on this
    process's console (its width and colours), for `summary` to print later.  The command
    line calls it while the figures are drawn in other processes and this one waits for them
    (`tunnel.cli.execute.run_and_write`), so that the rendering leaves the command's last,
    serial moments.  Nothing is printed here, and nothing raised: it is called inside the output
    transaction, which a failure of the table's must not undo (`summary`, after the commit,
    meets it again and reports it as before).  Not on a console that does not take the text as
    it is rendered (a legacy Windows console, styled through its own calls; a notebook's):
    there `summary` renders the table itself."""
    console = make_console()
    if console.legacy_windows or console.is_jupyter:
        return
    try:
        with console.capture() as captured:
            bad = _show(console, run, columns)
    except Exception:  # noqa: BLE001 - `summary` renders it again after the commit, and raises there
        return
    _Rendered.table = (run, list(columns), captured.get(), bad)


def summary(run: Any, written: list[Path], strict: bool, columns: list[tuple[str, str]], estimate: Any = None) -> None:
    """Print the summary table (and the run's resource ``estimate``), flag unconverged steps,
    apply --strict.  The table is the one `render_table` rendered for this run and these
    columns, if it did (the same text), else it is rendered now."""
    console = make_console()
    ahead, _Rendered.table = _Rendered.table, None
    if ahead is not None and ahead[0] is run and ahead[1] == list(columns):
        _, _, text, bad = ahead
        console.file.write(text)
        console.file.flush()
    else:
        bad = _show(console, run, columns)
    if run.rig.get("outside_verified_range"):
        console.print(
            f"[yellow]outside the verified range[/yellow] (recorded in the file): {run.rig['outside_verified_range']}"
        )
    if estimate is not None:
        console.print(f"resources: {estimate.summary()}", markup=False)
    for p in written:
        console.print(f"wrote {p}")
    if bad:
        console.print(f"[red]{bad} case(s) had solver steps that did not converge[/red] (see solver/ in the file)")
        if strict:
            raise Failure(f"--strict: {bad} case(s) did not converge", EXIT_UNCONVERGED)

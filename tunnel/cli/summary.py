"""The summary a command prints after a run: the table, the solver status, --strict."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tunnel.cli.console import make_console
from tunnel.cli.exits import EXIT_UNCONVERGED, Failure


def _table(run: Any, columns: list[tuple[str, str]]) -> tuple[Any, int]:
    """The summary's table of ``run`` (one row per case: the ``columns``' values, then the
    solver's status) and the number of cases with unconverged steps."""
    import numpy as np
    from rich.table import Table

    table = Table(title=f"{run.specimen_name} — {run.rig_kind}", show_lines=False, box=None, pad_edge=False)
    for title, _ in columns:
        table.add_column(title, justify="right")
    table.add_column("solver", justify="left")
    red = run.reduction
    n = len(run.cases)
    bad = 0
    for i in range(n):
        attrs = run.cases[i].attrs
        cells = []
        for _, key in columns:
            v = red[key][i] if key in red else attrs.get(key, "")
            if key == "alpha_deg":
                cells.append(f"{float(v):.1f}")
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
        table.add_row(*cells, status)
    return table, bad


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
        table, bad = _table(run, columns)
        with console.capture() as captured:
            console.print(table)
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
        table, bad = _table(run, columns)
        console.print(table)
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

"""The summary a command prints after a run: the table, the solver status, --strict."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tunnel.cli.console import make_console
from tunnel.cli.exits import EXIT_UNCONVERGED, Failure


def summary(run: Any, written: list[Path], strict: bool, columns: list[tuple[str, str]], estimate: Any = None) -> None:
    """Print the summary table (and the run's resource ``estimate``), flag unconverged steps,
    apply --strict."""
    import numpy as np
    from rich.table import Table

    console = make_console()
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

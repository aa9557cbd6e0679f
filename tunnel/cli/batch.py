"""``tunnel batch CAMPAIGN.toml [--workers N] [--scheduler ADDRESS] [--out DIR] [--max-tasks N]``.

`register(app)` adds the command to a typer app (tunnel.cli.main calls it).  The
work is in `tunnel.campaign.plan` (loading, planning), `tunnel.campaign.batch` (running) and
`tunnel.campaign.index_page` (the report index); this module parses options, shows a rich progress
bar with one line per finished run, prints the final table (run, status,
seconds, message) and writes the report index.

Exit codes: 0 every run ok (or kept), 1 any run failed, 2 bad campaign input (more tasks
than ``--max-tasks`` among them, refused before planning), a
Dask scheduler without the ``[batch]`` extra (dask, distributed) installed, or an
output directory that another campaign is writing (the directory is locked for the
whole campaign), 130 interrupted (Ctrl-C: the workers are stopped; every result is
its complete new set or its old one).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import Annotated

import typer

from tunnel.cli.exits import EXIT_INPUT, EXIT_INTERRUPTED
from tunnel.config.resources import MAX_CAMPAIGN_TASKS

#: Exit code of a campaign with a failed run.
EXIT_FAILED = 1

_STYLE = {"ok": "green", "skipped": "dim", "failed": "red"}


def register(app: typer.Typer) -> None:
    """Add the ``batch`` command to ``app``."""

    @app.command("batch")
    def batch(
        campaign: Annotated[Path, typer.Argument(help="Campaign TOML file (rigs/campaigns/*.toml).")],
        workers: Annotated[int, typer.Option("--workers", help="Local worker processes [1].")] = max(
            1, min(4, os.cpu_count() or 1)
        ),
        scheduler: Annotated[
            str | None,
            typer.Option(
                "--scheduler",
                help="Dask scheduler address, e.g. tcp://host:8786 (instead of local workers). "
                "Default: none (local workers).",
            ),
        ] = None,
        out: Annotated[
            Path | None,
            typer.Option(
                "--out",
                help="Output directory (overrides the campaign's). Default: the campaign's out, else "
                "reports/<campaign-stem>.",
            ),
        ] = None,
        force: Annotated[bool, typer.Option("--force", help="Rerun every task, even unchanged ones.")] = False,
        max_tasks: Annotated[
            int,
            typer.Option(
                "--max-tasks",
                help="Refuse a campaign of more tasks than this, counted before it is planned [1].",
            ),
        ] = MAX_CAMPAIGN_TASKS,
    ):
        """Run a campaign (specimens x rigs x parameters) on local workers or a Dask cluster."""
        raise typer.Exit(run_batch(campaign, workers, scheduler, out, force, max_tasks))


def run_batch(
    campaign_path: Path,
    workers: int,
    scheduler: str | None,
    out: Path | None,
    force: bool = False,
    max_tasks: int = MAX_CAMPAIGN_TASKS,
) -> int:
    """The body of ``tunnel batch``; returns the exit code."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from tunnel.campaign.plan import load_campaign, plan
    from tunnel.io.toml import InputError

    console = Console(highlight=False, width=None if sys.stdout.isatty() else 160)
    if workers < 1:
        typer.echo(f"error: --workers: must be >= 1 (got {workers})", err=True)
        return EXIT_INPUT
    if max_tasks < 1:
        typer.echo(f"error: --max-tasks: must be >= 1 (got {max_tasks})", err=True)
        return EXIT_INPUT
    if scheduler is not None:
        from tunnel.extras import MissingExtra, require

        try:
            require("batch", "a campaign on a Dask cluster")
        except MissingExtra as exc:
            typer.echo(f"error: --scheduler: {exc}", err=True)
            return EXIT_INPUT
    try:
        camp = load_campaign(campaign_path, max_tasks)
        tasks = plan(camp, out)
    except InputError as exc:
        typer.echo(f"error: {exc}", err=True)
        return EXIT_INPUT
    except KeyboardInterrupt:
        typer.echo("interrupted while planning the campaign; nothing was run or written", err=True)
        return EXIT_INTERRUPTED
    out_dir = Path(out) if out is not None else camp.out
    where = f"scheduler {scheduler}" if scheduler else f"{workers} local worker(s)"
    console.print(f"{camp.name}: {len(tasks)} run(s) on {where} -> {out_dir}")

    t0 = time.perf_counter()
    bar = Progress(
        TextColumn("batch"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        transient=True,
        disable=not console.is_terminal,
    )
    job = bar.add_task("batch", total=len(tasks))

    def progress(task, result):
        style = _STYLE.get(result.status, "")
        extra = f" ({result.message})" if result.status == "failed" else ""
        bar.console.print(f"[{style}]{result.status:>7}[/{style}] {task.name}  {result.seconds:.1f} s{extra}")
        bar.advance(job)

    from tunnel.io.transaction import DirectoryLock, OutputBusy

    finished: list = []
    try:
        lock = DirectoryLock(out_dir).__enter__()  # held through the runs and the index
    except OutputBusy as exc:
        typer.echo(f"error: --out: {exc}", err=True)
        return EXIT_INPUT
    try:
        return _run_locked(camp, tasks, workers, scheduler, force, out_dir, console, t0, progress, bar, job, finished)
    except KeyboardInterrupt:
        typer.echo(f"interrupted; {len(finished)} of {len(tasks)} result(s) done, the others kept as before", err=True)
        return EXIT_INTERRUPTED
    finally:
        lock.__exit__(None, None, None)


def _run_locked(camp, tasks, workers, scheduler, force, out_dir, console, t0, progress, bar, job, finished) -> int:
    from rich.table import Table

    from tunnel.campaign.batch import execute
    from tunnel.campaign.index_page import write_index

    def track(task, result):
        finished.append(result)
        progress(task, result)

    try:
        with bar:
            results = execute(tasks, workers=workers, scheduler=scheduler, progress=track, force=force, lock=False)
    except OSError as exc:  # e.g. the scheduler cannot be reached
        typer.echo(f"error: {scheduler or 'workers'}: {exc}", err=True)
        return EXIT_FAILED
    wall = time.perf_counter() - t0

    table = Table(title=f"{camp.name}: {len(results)} run(s) in {wall:.1f} s", box=None, pad_edge=False)
    for h, just in (("run", "left"), ("status", "left"), ("seconds", "right"), ("message", "left")):
        table.add_column(h, justify=just)
    for r in results:
        style = _STYLE.get(r.status, "")
        table.add_row(r.name, f"[{style}]{r.status}[/{style}]", f"{r.seconds:.1f}", r.message)
    console.print(table)
    warnings: list[str] = []
    try:
        index = write_index(camp, results, out_dir, warnings=warnings)
        for w in warnings:
            console.print(f"[yellow]warning:[/yellow] {w}")
        console.print(f"wrote {index}")
    except Exception as exc:  # noqa: BLE001 - the runs are done; a report problem is a warning
        console.print(f"[yellow]warning:[/yellow] report index not written: {type(exc).__name__}: {exc}")
    failed = sum(r.status == "failed" for r in results)
    if failed:
        console.print(f"[red]{failed} run(s) failed[/red]")
        return EXIT_FAILED
    return 0

"""The terminal: the console the commands print on, and the progress bar of a run."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any


def make_console() -> Any:
    """A rich console on stdout (160 columns when it is not a terminal)."""
    from rich.console import Console

    return Console(stderr=False, highlight=False, width=None if sys.stdout.isatty() else 160)


def progress_bar(label: str, enabled: bool) -> tuple[Any, Callable[[int, int], None] | None]:
    """A rich progress bar on a terminal; a no-op callback elsewhere."""
    if not enabled:
        return None, None
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(
        TextColumn(label), BarColumn(), TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(), transient=True
    )
    task = bar.add_task(label, total=1)

    def update(done, total):
        bar.update(task, completed=done, total=total)

    return bar, update

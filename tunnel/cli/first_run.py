"""The first-run notice: the run that compiles the solver's kernels says so, once."""

from __future__ import annotations

import typer


def first_run_notice() -> None:
    """Say once, on the run that compiles the kernels, what the wait is."""
    from tunnel.aero import kernels

    if not kernels.cached():
        typer.echo(kernels.compile_notice(), err=True)

"""How a command ends: its exit codes, and one line for every error a user can cause.

Bad input prints one line naming the file and key and exits with code 2; with
``--strict`` an unconverged solver step exits with code 3 (after the file is written,
so the evidence is kept); Ctrl-C exits with code 130 (`tunnel.cli.interrupts`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NoReturn

import typer

from tunnel.cli.interrupts import EXIT_INTERRUPTED, INTERRUPTS

EXIT_INPUT = 2
EXIT_UNCONVERGED = 3

__all__ = ["EXIT_INPUT", "EXIT_UNCONVERGED", "EXIT_INTERRUPTED", "Failure", "fail", "run_command"]


class Failure(Exception):
    """A one-line user-facing error with an exit code."""

    def __init__(self, message: str, code: int = EXIT_INPUT):
        super().__init__(message)
        self.code = code


def fail(message: str, code: int = EXIT_INPUT) -> NoReturn:
    """Stop the command with one line and an exit code (`run_command` prints it)."""
    raise Failure(message, code)


def run_command(fn: Callable[[], None]) -> None:
    """Run a command body, turning Failures into one line and an exit code, and Ctrl-C
    into one line and exit code 130 (`tunnel.cli.interrupts.Interrupts`), and a missing
    optional extra (`tunnel.extras.MissingExtra`) into one line naming it, exit code 2."""
    from tunnel.extras import MissingExtra

    INTERRUPTS.__init__()
    INTERRUPTS.install()
    try:
        fn()
    except Failure as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(exc.code) from None
    except MissingExtra as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(EXIT_INPUT) from None
    except KeyboardInterrupt:
        from tunnel.aero.kernels import stop_compiling

        stop_compiling()  # a first run's compiling children: not waited for at the exit
        typer.echo(INTERRUPTS.message(), err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    finally:
        from tunnel.cli.figure_server import discard_figure_server

        discard_figure_server()  # forked for a run the command did not start

"""The run-and-write step of a command: a prepared run through `tunnel.run`, its progress bar
and interrupt check as the callback, then its outputs as one transaction."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tunnel.cli.console import progress_bar
from tunnel.cli.exits import fail
from tunnel.cli.first_run import first_run_notice
from tunnel.cli.interrupts import INTERRUPTS
from tunnel.cli.output import PreloadWriters, open_output, write_outputs
from tunnel.cli.setup import check_out, command_line, run_inputs


def run_and_write(
    label: str,
    prepared: Any,
    out: Path,
    png: bool,
    extra: Callable[[Any], list] | None = None,
    branches: bool = False,
    columns: list[tuple[str, str]] | None = None,
    inputs: tuple[Path | None, ...] = (),
) -> tuple[Any, list[Path]]:
    """Run a prepared run (`tunnel.run`) with a progress bar on a terminal and the interrupt
    check as its progress callback, then write its result file and PNGs in one transaction:
    returns (run record, written paths).

    The output is checked first (`tunnel.cli.setup.check_out`: a file name, not a directory,
    neither it nor a figure ``<stem>-*.png`` beside it one of the run's input files, the
    specimen, the rig or maneuver file and ``inputs``, e.g. a --compare data file), then its
    lock is taken, both before the run.  ``extra(run)`` may return more figures
    of the result, [(file name, Figure)], written in the same transaction.
    The writers are loaded while the run computes (`PreloadWriters`: the HDF5 writer in a
    thread, matplotlib in a forked figure server that then draws the figures).  ``columns``:
    those of the summary the command prints next (`tunnel.cli.summary.summary`), whose table
    is then rendered while the figures are drawn (`tunnel.cli.summary.render_table`).
    """
    import tunnel

    check_out(out, "--out", [*run_inputs(prepared), *inputs])
    first_run_notice()
    preload = PreloadWriters(png, extra=extra is not None)
    bar, update = progress_bar(label, sys.stdout.isatty())

    def progress(done, total):
        INTERRUPTS.check()
        preload.start()
        if update is not None:
            update(done, total)

    from tunnel.config.rigs import OutsideAtmosphere  # not tunnel.flight's: that package is heavy

    INTERRUPTS.deferred = True
    try:
        with open_output(out) as txn:
            if bar is None:
                run = tunnel.run(prepared, progress=progress, command=command_line(), branches=branches).record
            else:
                with bar:
                    run = tunnel.run(prepared, progress=progress, command=command_line(), branches=branches).record
            INTERRUPTS.check()
            figures = extra(run) if extra is not None else []
            meanwhile = None
            if columns is not None:
                from tunnel.cli.summary import render_table

                meanwhile = functools.partial(render_table, run, columns)
            written = write_outputs(run, out, png, preload, txn=txn, extra=figures, meanwhile=meanwhile)
    except OutsideAtmosphere as exc:  # a flight the maneuver sent beyond the model's altitudes
        fail(f"{prepared.file or 'the maneuver'}: {exc}; nothing written")
    finally:
        INTERRUPTS.deferred = False
        preload.close()
    if INTERRUPTS.count:
        raise KeyboardInterrupt
    return run, written

"""The cyclic garbage collector in the command line's own process.

A command's start builds objects that live until its process ends: the imported modules,
numba's types and the kernels loaded from the cache.  With the default thresholds the
collector walks them again and again while they are built, and every one of them several
times more while the interpreter clears its modules at the exit.  For the main job that was
about 0.1 s of its start and 0.4 s of its exit (docs/notes/startup.md section 3.10), of a
process whose outputs were by then written and closed.

In the process that the console entry starts (`tunnel.__main__.main`) this module therefore
moves those objects out of the collector's reach (`gc.freeze`: they stay alive, and the
later collections skip them):

- after the command line is imported, during which the entry keeps the collector off;
- after a run is prepared, the kernels loaded (`settle`, from `tunnel.cli.setup.prepare_run`);
- when the command returns, before the interpreter's exit.

Between these the collector runs as usual, during the run and in every command.  A process
that imports the command line itself (the tests, `typer.testing.CliRunner`, a notebook) is not
the command line's own: `settle` and `finish` do nothing there, and its collector is left as it was.
"""

from __future__ import annotations

import gc

_OWNED = False


def own() -> None:
    """Called by the console entry (`tunnel.__main__.main`), which turned the collector off
    before importing the command line: this process is the command line's own.  Freezes what
    the import built, and turns the collector on."""
    global _OWNED
    _OWNED = True
    settle()


def settle() -> None:
    """In the command line's own process: freeze the objects alive now, and collect as usual
    from here on.  Elsewhere: nothing."""
    if _OWNED:
        gc.freeze()
        gc.enable()


def finish() -> None:
    """When the command returns, in the command line's own process: freeze everything alive,
    so that the interpreter's exit does not walk it."""
    if _OWNED:
        gc.freeze()

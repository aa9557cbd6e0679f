"""A command's output: its lock, its transaction, and the writers preloaded while it runs."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from tunnel.cli.exits import fail
from tunnel.cli.figure_server import take_figure_server
from tunnel.cli.interrupts import INTERRUPTS


def open_output(out: Path) -> Any:
    """Take the output's lock and open its transaction (before the run: a second run
    writing the same files is refused before it computes)."""
    from tunnel.io.transaction import OutputBusy, Transaction

    INTERRUPTS.out, INTERRUPTS.existed = out, out.exists()
    try:
        txn = Transaction(out)
    except OutputBusy as exc:
        fail(str(exc))
    except OSError as exc:
        fail(f"{out}: cannot write the result file ({exc.strerror or exc})")
    INTERRUPTS.txn = txn
    return txn


class PreloadWriters:
    """Loads the result writers while the solver runs: HDF5 in a background thread (the
    compiled steps release the GIL, so the import overlaps the time loop instead of following
    it), and the figures' matplotlib in a forked `tunnel.plots.workers.FigureServer` where
    `tunnel.plots.workers.available` (it then draws the figures in its own children while
    this process writes the HDF5 file); elsewhere matplotlib is imported in the thread too
    and the figures are drawn here.  The server is the one forked before the run's
    preparation (`tunnel.cli.figure_server`, from `tunnel.cli.setup.prepare_run`), else it
    is forked here, before the run starts any thread; the thread is started at the first
    progress report, once the first step (numba's start-up, itself interpreter-bound) is
    done; `write_outputs` joins it.  A failed import is left to `write_outputs`, which
    imports again and reports it; `close` ends an unused server.  ``extra``: the command
    draws figures of its own here (``--compare``), so matplotlib is imported in the thread
    as well."""

    def __init__(self, png: bool, extra: bool = False):
        self.png, self.extra = png, extra  # extra: figures of the command drawn here (a comparison)
        self.thread = None
        self.server = None
        if png:
            self.server = take_figure_server()  # forked before the run's preparation, else now

    def _work(self):
        try:
            import tunnel.io.hdf5  # noqa: F401

            if (self.png and self.server is None) or self.extra:
                import matplotlib.backends.backend_agg  # noqa: F401
                import matplotlib.figure  # noqa: F401
                import matplotlib.ticker  # noqa: F401

                import tunnel.plots.render  # noqa: F401 - every figure module
        except Exception:  # noqa: BLE001 - reported by the main thread's own import
            pass

    def start(self):
        if self.thread is None:
            import threading

            self.thread = threading.Thread(target=self._work, name="tunnel-preload-writers", daemon=True)
            self.thread.start()

    def join(self):
        if self.thread is not None:
            self.thread.join()

    @property
    def draw(self) -> Callable[..., Any] | None:
        """The figure server's ``draw`` (`tunnel.io.transaction.write_result`'s), or None."""
        return None if self.server is None else self.server.draw

    def close(self):
        if self.server is not None:
            self.server.close()


def write_outputs(
    run, out: Path, png: bool, preload: PreloadWriters | None = None, *, txn=None, extra=(), meanwhile=None
) -> list[Path]:
    """The result file, its figures and ``extra`` figures, as one transaction
    (`tunnel.io.transaction.write_result`; the figures drawn in forked processes while the
    HDF5 file is written, `tunnel.plots.workers`, and ``meanwhile()`` called while they are
    drawn)."""
    if preload is not None:
        preload.join()
    from tunnel import __version__
    from tunnel.io.transaction import write_result

    try:
        return write_result(
            out,
            run,
            __version__,
            png=png,
            extra=extra,
            txn=txn,
            check=INTERRUPTS.check,
            draw=None if preload is None else preload.draw,
            meanwhile=meanwhile,
        )
    except OSError as exc:
        fail(f"{out}: cannot write the result file ({exc.strerror or exc})")


def write_figures(key: Path, draw: Callable[[Path], Any]) -> list[Path]:
    """Figures drawn by ``draw(staging directory)``, installed together through the
    output transaction of ``key`` (its lock; no partial or mixed set)."""
    from tunnel.io.transaction import OutputBusy, Transaction

    try:
        with Transaction(key) as txn:
            INTERRUPTS.deferred = True
            try:
                draw(txn.staging)
                INTERRUPTS.check()
                return txn.commit()
            finally:
                INTERRUPTS.deferred = False
    except OutputBusy as exc:
        fail(str(exc))
    except OSError as exc:
        fail(f"{key.parent}: cannot write the figures ({exc.strerror or exc})")

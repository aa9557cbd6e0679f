"""Ctrl-C on the command line: one line, exit code 130, never a half-written output."""

from __future__ import annotations

import sys
from pathlib import Path

#: The exit code of an interrupted command (128 + SIGINT; `tunnel.cli.exits` re-exports it).
EXIT_INTERRUPTED = 130


class Interrupts:
    """Ctrl-C as one line and exit code 130, never a half-written output.

    While a run computes or writes (`deferred`), SIGINT only sets a flag;
    `check` (called from the progress callback after every solver step, and
    between the pieces of the output) turns it into `KeyboardInterrupt` there,
    in plain Python, instead of inside compiled code (where numba reports it
    as a ``SystemError``).  A second Ctrl-C does not wait for the step: it
    removes the staged output and exits at once.  Past the commit point of
    the output transaction nothing interrupts it: the new set is completed.
    Outside those phases SIGINT raises `KeyboardInterrupt` as usual.
    """

    def __init__(self):
        self.count = 0
        self.deferred = False
        self.txn = None  # the open output transaction, if any
        self.out: Path | None = None
        self.existed = False  # whether ``out`` existed before the run

    def install(self):
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, self._handler)

    def _handler(self, signum, frame):
        self.count += 1
        txn = self.txn
        if txn is not None and txn.state == "committing":
            return  # finishing the commit; reported after it
        if self.count >= 2 and self.deferred:
            import os
            import shutil

            if txn is not None and txn.state == "open":
                shutil.rmtree(txn.staging, ignore_errors=True)
            sys.stderr.write(self.message() + "\n")
            sys.stderr.flush()
            os._exit(EXIT_INTERRUPTED)
        if not self.deferred:
            raise KeyboardInterrupt

    def check(self):
        if self.count:
            raise KeyboardInterrupt

    def message(self) -> str:
        txn = self.txn
        if txn is not None and txn.state in ("committing", "committed"):
            return f"interrupted; {self.out} written (the run had finished)"
        if self.out is not None and self.existed:
            return f"interrupted; {self.out} kept as before"
        return "interrupted; nothing written"


INTERRUPTS = Interrupts()

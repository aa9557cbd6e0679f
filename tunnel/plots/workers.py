"""A run's figures drawn in forked processes while the caller writes the result file.

`ForkedFigures` forks one process per figure of a run (`tunnel.plots.render`'s list), right
after the run: each child inherits the run record and matplotlib as the parent holds them,
draws its one figure into memory (`render_png`) and sends the PNG bytes back through a pipe;
`ForkedFigures.collect` gathers them, in the figures' order.  The children never write a
file: the parent stays the only writer of the output (`tunnel.io.transaction.write_result`
writes the bytes into its staging directory), so the transaction's guarantees and its
kill test hold as they are.  The bytes are those of drawing the figure in the parent (the
same code on the same data; tests/plots/test_workers.py compares them).

The figures then cost their sum of CPU spread over the processors, beside the parent's
HDF5 file, instead of their sum of wall time after it.

- Where: Linux with two or more processors available to the process (`available`).  fork
  beside the solver's threads is safe there since they are idle between kernel calls and
  the children never call the kernels; elsewhere every figure is drawn in the caller.
- A child that fails (an exception, a signal, short data) is replaced by drawing its figure
  in the parent, which then raises what the drawing raises, as the serial path would.
- A child dies with its parent (``PR_SET_PDEATHSIG``), and `ForkedFigures.cancel` (an error
  or Ctrl-C in the parent) kills and reaps every child; Ctrl-C itself stops the children
  (they keep SIGINT's default action) and the parent's ``check`` reports it.
"""

from __future__ import annotations

import logging
import os
import signal
import sys
from collections.abc import Callable
from typing import Any

from tunnel.plots.render import figure_names, render_png
from tunnel.results.records import RunRecord

__all__ = ["ForkedFigures", "available", "warm_up"]

log = logging.getLogger(__name__)

_PR_SET_PDEATHSIG = 1  # linux/prctl.h
_PNG_START, _PNG_END = b"\x89PNG\r\n\x1a\n", b"IEND\xaeB`\x82"


def available() -> bool:
    """Whether figures may be drawn in forked processes here: Linux, ``os.fork``, and two or
    more processors in the process's affinity mask."""
    if not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return False
    try:
        return len(os.sched_getaffinity(0)) > 1
    except OSError:
        return False


def warm_up(dpi: int = 90) -> None:
    """Draw a small throw-away figure (a text label, a mathtext label), so that the fonts,
    the mathtext parser and the Agg renderer are loaded once here and every forked child
    inherits them instead of loading them again.  Nothing drawn later changes: these are
    caches of the same objects a first figure would load."""
    import io

    from tunnel.plots.style import new_figure

    fig, axes = new_figure(1, 1, figsize=(2.0, 1.5))
    ax = axes[0, 0]
    ax.plot([0.0, 1.0], [0.0, 1.0], marker="o")
    ax.set_xlabel(r"$C_{l_p} + C_{l_{\dot\beta}}\,\sin\alpha$ [1/rad]")
    ax.set_title("α₀ = 0°", fontsize=10)
    fig.suptitle("warm-up")
    fig.savefig(io.BytesIO(), dpi=dpi, format="png")


def _die_with(parent: int) -> None:
    """In a child: SIGKILL when the parent dies (Linux prctl), and exit now if it already has."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # pragma: no cover - no prctl: the broken pipe ends the child
        pass
    if os.getppid() != parent:
        os._exit(1)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def _read_all(fd: int) -> bytes:
    chunks = []
    while True:
        chunk = os.read(fd, 1 << 20)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)


class ForkedFigures:
    """The figures of ``run`` drawn by forked children, one per figure (see the module docstring).

    Parameters
    ----------
    run : RunRecord
    stem : str
        File name stem of the figures (``<stem>-<what>.png``, `figure_names`).
    data : optional
        Tunnel data for the damping and derivative figures (`render_png`).
    dpi : int
    fork : bool
        False: nothing is forked and `collect` draws every figure here (the fallback where
        `available` is False).

    Attributes
    ----------
    names : list of str
        The figure file names, in order (known before anything is drawn).
    """

    def __init__(self, run: RunRecord, stem: str, *, data=None, dpi: int = 90, fork: bool = True):
        self.run, self.data, self.dpi = run, data, dpi
        self.names = figure_names(run, stem, data=data)
        self._children: dict[int, tuple[int, int]] = {}  # figure index -> (pid, read fd)
        if fork:
            self._start()

    def _start(self) -> None:
        import gc

        parent = os.getpid()
        gc.freeze()  # the children's collector leaves the inherited objects (and their pages) alone
        try:
            self._fork_all(parent)
        finally:
            gc.unfreeze()

    def _fork_all(self, parent: int) -> None:
        for i in range(len(self.names)):
            read, write = os.pipe()
            try:
                pid = os.fork()
            except OSError as exc:  # no more processes: the rest are drawn here
                os.close(read)
                os.close(write)
                log.info("figure %s drawn in this process (fork failed: %s)", self.names[i], exc)
                break
            if pid == 0:  # the child: its figure, then out without the parent's exit handlers
                code = 1
                try:
                    os.close(read)
                    for _, fd in self._children.values():  # the pipes of earlier siblings
                        os.close(fd)
                    signal.signal(signal.SIGINT, signal.SIG_DFL)
                    signal.signal(signal.SIGTERM, signal.SIG_DFL)
                    _die_with(parent)
                    (png,) = render_png(self.run, [i], data=self.data, dpi=self.dpi)
                    _write_all(write, png)
                    code = 0
                except BaseException:  # noqa: BLE001 - reported by the parent's own drawing of it
                    pass
                finally:
                    os._exit(code)
            os.close(write)
            self._children[i] = (pid, read)

    def _receive(self, i: int) -> bytes | None:
        """Figure ``i``'s bytes from its child (None if it failed); the child is reaped."""
        pid, fd = self._children.pop(i)
        try:
            data = _read_all(fd)
        finally:
            os.close(fd)
        _, status = os.waitpid(pid, 0)
        if not (os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0):
            log.warning("the process drawing %s failed (status %s); drawing it here", self.names[i], status)
            return None
        return data if data.startswith(_PNG_START) and data.endswith(_PNG_END) else None

    def collect(self, check: Callable[[], Any] | None = None) -> list[tuple[str, bytes]]:
        """Every figure as (file name, PNG bytes), in order: from the children, else drawn here.

        ``check`` is called before each figure is taken (raising from it, e.g. on Ctrl-C,
        kills the remaining children and propagates).
        """
        out = []
        try:
            for i, name in enumerate(self.names):
                if check is not None:
                    check()
                png = self._receive(i) if i in self._children else None
                if png is None:
                    if check is not None:
                        check()
                    (png,) = render_png(self.run, [i], data=self.data, dpi=self.dpi)
                out.append((name, png))
        except BaseException:
            self.cancel()
            raise
        return out

    def cancel(self) -> None:
        """Kill and reap every child still drawing."""
        for pid, fd in self._children.values():
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
            try:
                os.close(fd)
            except OSError:
                pass
            try:
                os.waitpid(pid, 0)
            except OSError:
                pass
        self._children.clear()

"""A run's figures drawn in forked processes while the caller writes the result file.

Two pieces, both Linux-only (`available`):

- `ForkedFigures` forks one child per processor (at most one per figure of a run,
  `tunnel.plots.render`'s list): each inherits the run record and matplotlib as its parent
  holds them, takes the next figure from a queue the children share, draws it into memory
  (`render_png`) and sends the PNG bytes back through its pipe, until the queue is empty;
  `ForkedFigures.collect` gathers them in the figures' order.
- `FigureServer` is a process forked before the run (the command line's): it imports
  matplotlib and loads its fonts (`warm_up`) while the run computes, on the processor the
  run's interpreter-bound parts leave idle, then takes the run record (pickled through a
  pipe), draws its figures with `ForkedFigures` in its own children and sends back the
  bytes.  The run's process then never imports matplotlib for the rig's figures.

The children never write a file: the caller stays the only writer of the output
(`tunnel.io.transaction.write_result` writes the bytes into its staging directory), so the
transaction's guarantees and its kill test hold as they are.  The bytes are those of
drawing the figure in the caller (the same code on the same data; tests/plots/test_workers.py
compares them).  The figures then cost their sum of CPU spread over the processors, beside
the HDF5 file, instead of their sum of wall time after it.

- fork beside the solver's threads is safe on Linux since they are idle between kernel
  calls and the children never call the kernels; elsewhere every figure is drawn in the caller.
- The figures a child that fails (an exception, a signal, short data) did not send, or a
  server that fails, are drawn in the caller, which then raises what the drawing raises,
  as the serial path would.
- Every child dies with its parent (``PR_SET_PDEATHSIG``); `cancel` (an error or Ctrl-C in
  the caller) kills and reaps them; Ctrl-C itself stops them (they keep SIGINT's default
  action) and the caller's ``check`` reports it.
"""

from __future__ import annotations

import gc
import logging
import os
import pickle
import signal
import struct
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from tunnel.aero.kernels import die_with  # imported by the parent, so that no child imports it

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.results.records import RunRecord

__all__ = ["FigureServer", "ForkedFigures", "available", "processors", "warm_up"]

log = logging.getLogger(__name__)

_PNG_START, _PNG_END = b"\x89PNG\r\n\x1a\n", b"IEND\xaeB`\x82"


def figure_names(run: RunRecord, stem: str, *, data=None) -> list[str]:
    """`tunnel.plots.render.figure_names` (the figure modules imported on first use)."""
    from tunnel.plots.render import figure_names as names

    return names(run, stem, data=data)


def render_png(run: RunRecord, which, *, data=None, dpi: int = 90) -> list[bytes]:
    """`tunnel.plots.render.render_png` (the figure modules imported on first use)."""
    from tunnel.plots.render import render_png as draw

    return draw(run, which, data=data, dpi=dpi)


def available() -> bool:
    """Whether figures may be drawn in forked processes here: Linux, ``os.fork``, and two or
    more processors in the process's affinity mask."""
    if not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return False
    return processors() > 1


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


def _forget_inherited_fonts() -> None:
    """In a forked child: drop the parsed math texts the parent cached, which hold the
    parent's FreeType font objects.

    A font object reads its file lazily, glyph by glyph, through the file descriptor it
    opened, and a forked child shares that descriptor's offset with its parent and every
    sibling: siblings loading glyphs at once read each other's bytes (FreeType's "invalid
    outline" or "too many hints", or worse a wrong glyph drawn without error).  matplotlib
    itself empties its font cache in a forked child (``os.register_at_fork``), but not its
    math-text cache, whose parsed glyphs keep their font objects; once it is empty the child
    parses again with fonts of its own, the same glyphs."""
    mathtext = sys.modules.get("matplotlib.mathtext")
    if mathtext is not None:
        mathtext.MathTextParser._parse_cached.cache_clear()


def _child_setup(parent: int) -> None:
    """In a freshly forked child: default SIGINT and SIGTERM, no cyclic garbage collection,
    death with the parent, no font object shared with another process
    (`_forget_inherited_fonts`).

    A drawing process lives for one run's figures and then exits, so the artists' reference
    cycles it leaves need no collector: the collections a figure's allocations trigger were
    about a tenth of a child's CPU (the children's CPU of the main job 2.6 -> 2.3 s, median of
    6 runs each), and the PNG bytes are the same."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    gc.disable()
    die_with(parent)  # without prctl the broken pipe ends the child
    _forget_inherited_fonts()


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def _read_exactly(fd: int, size: int, timeout: float | None = None) -> bytes | None:
    """``size`` bytes from ``fd``, or None at an early end of file (or when no byte came for
    ``timeout`` seconds)."""
    chunks, left = [], size
    while left:
        if timeout is not None:
            import select

            if not select.select([fd], [], [], timeout)[0]:
                return None
        chunk = os.read(fd, min(left, 1 << 20))
        if not chunk:
            return None
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


_LENGTH = struct.Struct("<Q")  # the length before each message on a server's pipes

#: A figure server silent for this long is taken for dead (killed, its figures drawn here): far
#: beyond any figure's drawing time (under a second on the project's machine) or
#: matplotlib's first import on a fresh installation (it builds its font cache once).
SERVER_TIMEOUT = 600.0


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except OSError:
        pass
    try:
        os.waitpid(pid, 0)
    except OSError:
        pass


def _gather(drawing, take: Callable[[int], bytes | None], check: Callable[[], Any] | None) -> list[tuple[str, bytes]]:
    """Every figure of ``drawing`` (its ``names``, ``run``, ``data``, ``dpi``) as (file name,
    PNG bytes), in order: ``take(i)`` gives figure i's bytes from where it was drawn, or None,
    and then it is drawn here.  ``check`` is called before each figure is taken or drawn."""
    out = []
    for i, name in enumerate(drawing.names):
        if check is not None:
            check()
        png = take(i)
        if png is None:
            if check is not None:
                check()
            (png,) = render_png(drawing.run, [i], data=drawing.data, dpi=drawing.dpi)
        out.append((name, png))
    return out


#: a figure's index on the queue the drawing processes take their figures from
_INDEX = struct.Struct("<I")
#: before each figure a drawing process sends back: its index and its length in bytes
_FRAME = struct.Struct("<IQ")


def processors() -> int:
    """The processors in this process's affinity mask (1 where it cannot be read)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return 1


class ForkedFigures:
    """The figures of ``run`` drawn by forked children (see the module docstring): as many
    children as processors, at most one per figure, each taking the next figure from a queue
    shared by all of them (a pipe holding the figures' indices, in order) until it is empty.

    One process per processor rather than one per figure: every process pays its own start
    (its first figure's cold caches, the pages it copies from its parent), which five children
    on two processors paid five times (a roll run's five figures: 1.42 s of CPU in five
    children, 1.17 s in two, 1.09 s drawn in one).  The queue shares out figures whose cost is
    not known before they are drawn.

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
    workers : int, optional
        The number of children (at most one per figure); `processors` by default.

    Attributes
    ----------
    names : list of str
        The figure file names, in order (known before anything is drawn).
    """

    def __init__(
        self, run: RunRecord, stem: str, *, data=None, dpi: int = 90, fork: bool = True, workers: int | None = None
    ):
        self.run, self.data, self.dpi = run, data, dpi
        self.names = figure_names(run, stem, data=data)
        self._children: dict[int, tuple[int, int]] = {}  # child number -> (pid, read fd)
        self._pending: dict[int, bytearray] = {}  # child number -> bytes read, not yet a whole figure
        self._received: dict[int, bytes] = {}  # figure index -> its bytes, from whichever child
        if fork and self.names:
            self._start(min(len(self.names), processors() if workers is None else max(1, workers)))

    def _start(self, count: int) -> None:
        parent = os.getpid()
        queue, fill = os.pipe()
        try:
            # every index before any child starts, then end of file: a child's read of one
            # index (4 bytes, below the pipe's atomic size) takes a whole one or finds none
            _write_all(fill, b"".join(_INDEX.pack(i) for i in range(len(self.names))))
        finally:
            os.close(fill)
        gc.freeze()  # the children's collector leaves the inherited objects (and their pages) alone
        try:
            self._fork_all(parent, queue, count)
        finally:
            gc.unfreeze()
            os.close(queue)

    def _fork_all(self, parent: int, queue: int, count: int) -> None:
        for k in range(count):
            read, write = os.pipe()
            try:
                pid = os.fork()
            except OSError as exc:  # no more processes: the others draw the rest, or this one
                os.close(read)
                os.close(write)
                log.info("%d figure process(es) instead of %d (fork failed: %s)", k, count, exc)
                break
            if pid == 0:  # the child: figures from the queue, then out without the parent's exit handlers
                code = 1
                try:
                    os.close(read)
                    for _, fd in self._children.values():  # the pipes of earlier siblings
                        os.close(fd)
                    _child_setup(parent)
                    while True:
                        item = os.read(queue, _INDEX.size)
                        if len(item) < _INDEX.size:
                            break
                        (i,) = _INDEX.unpack(item)
                        (png,) = render_png(self.run, [i], data=self.data, dpi=self.dpi)
                        _write_all(write, _FRAME.pack(i, len(png)) + png)
                    code = 0
                except BaseException:  # noqa: BLE001 - reported by the parent's own drawing of it
                    pass
                finally:
                    os._exit(code)
            os.close(write)
            self._children[k] = (pid, read)
            self._pending[k] = bytearray()

    def _read_some(self, k: int) -> None:
        """What child ``k`` has sent, its whole figures into ``_received``; at its end of file
        it is reaped (a failed child's figures not sent are drawn by the caller)."""
        pid, fd = self._children[k]
        chunk = os.read(fd, 1 << 20)
        buffer = self._pending[k]
        if chunk:
            buffer += chunk
            while len(buffer) >= _FRAME.size:
                i, size = _FRAME.unpack_from(buffer)
                if len(buffer) < _FRAME.size + size:
                    break
                png = bytes(buffer[_FRAME.size : _FRAME.size + size])
                del buffer[: _FRAME.size + size]
                if i < len(self.names) and png.startswith(_PNG_START) and png.endswith(_PNG_END):
                    self._received[i] = png
            return
        os.close(fd)
        del self._children[k], self._pending[k]
        _, status = os.waitpid(pid, 0)
        if not (os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0):
            log.warning("a figure process failed (status %s); what it did not send is drawn here", status)

    def _receive(self, i: int) -> bytes | None:
        """Figure ``i``'s bytes from the child that drew it, or None once every child has ended
        without sending it."""
        import select

        while i not in self._received and self._children:
            fds = {fd: k for k, (_, fd) in self._children.items()}
            for fd in select.select(list(fds), [], [])[0]:
                self._read_some(fds[fd])
        return self._received.pop(i, None)

    def collect(self, check: Callable[[], Any] | None = None) -> list[tuple[str, bytes]]:
        """Every figure as (file name, PNG bytes), in order: from the children, else drawn here.

        ``check`` is called before each figure is taken (raising from it, e.g. on Ctrl-C,
        kills the remaining children and propagates).
        """
        try:
            out = _gather(self, self._receive, check)
        except BaseException:
            self.cancel()
            raise
        # a child that sent the last figure it drew may not have been read to its end of file
        # yet (it exits once the queue is empty): every figure is in, so it is killed and reaped
        self.cancel()
        return out

    def cancel(self) -> None:
        """Kill and reap every child still drawing."""
        for pid, fd in self._children.values():
            try:
                os.close(fd)
            except OSError:
                pass
            _kill(pid)
        self._children.clear()
        self._pending.clear()


class FigureServer:
    """A forked process that loads matplotlib now and draws a run's figures later (see the
    module docstring); `available` must be true.

    Start it before the run (no other thread running); `draw` the run's figures once, then
    `ServerFigures.collect` them.  `close` ends a server that was not used (the run failed);
    a server also ends when its parent dies.
    """

    def __init__(self):
        parent = os.getpid()
        request_read, self._request = os.pipe()
        self._response, response_write = os.pipe()
        self.pid = os.fork()
        if self.pid == 0:
            code = 1
            try:
                os.close(self._request)
                os.close(self._response)
                _child_setup(parent)
                _serve(request_read, response_write)
                code = 0
            except BaseException:  # noqa: BLE001 - the caller draws what it does not receive
                pass
            finally:
                os._exit(code)
        os.close(request_read)
        os.close(response_write)
        self._used = False

    def draw(self, run: RunRecord, stem: str, *, data=None, dpi: int = 90) -> ServerFigures:
        """Send ``run`` to the server, which starts drawing its figures; the bytes come back
        through `ServerFigures.collect` (drawn in the caller where the server fails)."""
        if self._used:
            raise RuntimeError("a figure server draws one run")
        self._used = True
        names = None
        try:
            message = pickle.dumps((run, stem, data, dpi), protocol=pickle.HIGHEST_PROTOCOL)
            _write_all(self._request, _LENGTH.pack(len(message)) + message)
        except (OSError, pickle.PicklingError, TypeError, AttributeError) as exc:
            log.info("figures drawn in this process (the figure server: %s)", exc)
        else:
            reply = self.receive()  # the figures' names come first
            try:
                names = None if reply is None else pickle.loads(reply)
            except Exception:  # noqa: BLE001 - a broken reply: drawn here
                names = None
        finally:
            os.close(self._request)
            self._request = -1
        return ServerFigures(self, run, stem, names, data=data, dpi=dpi)

    def receive(self) -> bytes | None:
        """The next message from the server, or None (it ended, failed, or was silent for
        `SERVER_TIMEOUT` seconds)."""
        try:
            head = _read_exactly(self._response, _LENGTH.size, SERVER_TIMEOUT)
            if head is None:
                return None
            return _read_exactly(self._response, _LENGTH.unpack(head)[0], SERVER_TIMEOUT)
        except OSError:
            return None

    def close(self) -> None:
        """End the server (killed if still running) and reap it; idempotent."""
        for fd in (self._request, self._response):
            if fd >= 0:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self._request = self._response = -1
        if self.pid:
            _kill(self.pid)
            self.pid = 0


class ServerFigures:
    """The figures a `FigureServer` draws for one run: `names` now, `collect` the bytes.

    ``names``: the file names as the server sent them, None if it failed (then they are
    found here, and every figure is drawn here)."""

    def __init__(self, server: FigureServer, run: RunRecord, stem: str, names, *, data=None, dpi: int = 90):
        self.server, self.run, self.data, self.dpi = server, run, data, dpi
        self.failed = not (isinstance(names, list) and all(isinstance(n, str) for n in names))
        self.names = figure_names(run, stem, data=data) if self.failed else names

    def collect(self, check: Callable[[], Any] | None = None) -> list[tuple[str, bytes]]:
        """Every figure as (file name, PNG bytes), in order: from the server, else drawn here.
        ``check`` as for `ForkedFigures.collect`."""
        try:
            out = _gather(self, self._take, check)
        except BaseException:
            self.cancel()
            raise
        self.server.close()
        return out

    def _take(self, i: int) -> bytes | None:
        """Figure ``i``'s bytes from the server, or None from its first failure on."""
        png = None if self.failed else self.server.receive()
        if png is None or not (png.startswith(_PNG_START) and png.endswith(_PNG_END)):
            if not self.failed:
                log.warning("the figure server failed at %s; drawing the rest here", self.names[i])
            self.failed = True
            return None
        return png

    def cancel(self) -> None:
        """Kill the server (its children die with it)."""
        self.server.close()


def _serve(request: int, response: int) -> None:
    """The server's life: load matplotlib and its fonts, wait for one run, draw its figures in
    forked children (`ForkedFigures`), send each figure's bytes in order."""
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.figure  # noqa: F401
    import matplotlib.ticker  # noqa: F401

    import tunnel.plots.render  # noqa: F401 - every figure module

    warm_up()
    head = _read_exactly(request, _LENGTH.size)
    if head is None:  # the caller closed without a run
        return
    message = _read_exactly(request, _LENGTH.unpack(head)[0])
    os.close(request)
    if message is None:
        return
    run, stem, data, dpi = pickle.loads(message)
    drawing = ForkedFigures(run, stem, data=data, dpi=dpi)
    names = pickle.dumps(drawing.names, protocol=pickle.HIGHEST_PROTOCOL)
    _write_all(response, _LENGTH.pack(len(names)) + names)
    for _, png in drawing.collect():
        _write_all(response, _LENGTH.pack(len(png)) + png)

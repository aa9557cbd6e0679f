"""Reading an input file, bounded: the one way the program reads a file it is given as text.

`read_input` refuses, before it reads a byte, a path that is not a regular file (a directory,
a device such as ``/dev/zero``, a FIFO, a socket: a device may never end, a FIFO may never
open) and a file larger than `MAX_TEXT_BYTES`, and then reads at most ``MAX_TEXT_BYTES + 1``
bytes (a file that grows while it is read is refused too).  It returns the bytes; each format
decodes them by its own rule (UTF-8, UTF-8 with a byte-order mark, AVL's Latin-1 fallback) and
words its own messages, naming the file (and the key that named it, where the reader knows
it).  Its readers: `tunnel.io.toml.read_toml` (specimen, rig, maneuver and campaign files),
the section tables a specimen names and their provenance (`tunnel.sections.files.read_section_csv`,
`tunnel.io.toml.section_files`), tunnel data and the static data of ``tunnel sections infer``
(`tunnel.io.tables.read_tunnel_csv`), AVL files and the airfoil files they name
(`tunnel.io.avl`).

The module lives in the lowest layer that reads files (this package reads its section tables,
and `tunnel.sections` may not import `tunnel.io`; docs/architecture.md), so that the section
table reader and every reader of `tunnel.io` share it.
"""

from __future__ import annotations

import os
import stat

__all__ = ["MAX_TEXT_BYTES", "UnreadableInput", "read_input"]

#: The most bytes an input text file may hold: 64 MiB.  Real inputs are a few kB to some tens
#: of kB (the committed section tables are under 17 kB, specimens and AVL files under 11 kB; a
#: section table at 0.25 deg, 1441 rows, is under 100 kB): the limit is over 600 times the
#: largest table one could sensibly write, far above any real file, yet small enough that
#: reading and parsing one file stays well inside a machine's memory.
MAX_TEXT_BYTES = 64 * 2**20


class UnreadableInput(OSError, ValueError):
    """A path that the readers refuse: not a regular file, or larger than the limit.

    An `OSError` (``strerror`` is the reason, ``filename`` the path as given), so that every
    handler of a read error takes it, and a `ValueError`, so that every handler of a bad file
    does (as `io.UnsupportedOperation` is both).  ``str()`` is ``<path>: <reason>``, one line.
    """

    def __init__(self, path: str | os.PathLike, reason: str) -> None:
        super().__init__(None, reason, os.fspath(path))

    def __str__(self) -> str:
        return f"{self.filename}: {self.strerror}"

    def __reduce__(self):
        return (type(self), (self.filename, self.strerror))


def _kind(mode: int) -> str | None:
    """What a path that is not a regular file is, as the refusal says it (None: a regular file)."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a directory, not a file"
    for test, name in (
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISFIFO, "a named pipe (FIFO)"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return f"is {name}, not a regular file"
    return "is not a regular file"


def _size_text(n: int) -> str:
    return f"{n / 2**20:g} MiB" if n and n % 2**20 == 0 else f"{n} bytes"


def _too_large(size: int | None, limit: int) -> str:
    """The refusal of a file over the limit, with its size (None: it grew while read)."""
    if size is None:
        return f"is larger than an input file may be (at most {_size_text(limit)}; it grew while read)"
    mib = f" ({size / 2**20:.1f} MiB)" if size >= 2**20 else ""
    return f"is {size} bytes{mib}, larger than an input file may be (at most {_size_text(limit)})"


def read_input(path: str | os.PathLike, limit: int | None = None) -> bytes:
    """The bytes of the input file ``path``, refused unless it is a regular file of at most
    ``limit`` bytes (default `MAX_TEXT_BYTES`).

    Raises
    ------
    UnreadableInput
        ``path`` is not a regular file (a directory, a device, a FIFO, a socket), or holds
        more than ``limit`` bytes (its size named); checked before reading, and at most
        ``limit + 1`` bytes are ever read.
    OSError
        As the system raises it for a path that cannot be opened: `FileNotFoundError`,
        `PermissionError`, ... (the readers word them).
    """
    limit = MAX_TEXT_BYTES if limit is None else limit
    kind = _kind(os.stat(path).st_mode)
    if kind is not None:
        raise UnreadableInput(path, kind)
    # not blocking: should the path have become a FIFO since the stat, opening it does not wait
    # for a writer (the fstat below then refuses it)
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    with open(fd, "rb", closefd=True) as f:
        info = os.fstat(fd)
        kind = _kind(info.st_mode)
        if kind is not None:
            raise UnreadableInput(path, kind)
        if info.st_size > limit:
            raise UnreadableInput(path, _too_large(info.st_size, limit))
        data = f.read(limit + 1)
    if len(data) > limit:  # it grew after the fstat
        raise UnreadableInput(path, _too_large(None, limit))
    return data

"""The output transaction: every file of one result replaced together, or none.

A result is a set of files in one directory: the HDF5 file ``<name>`` and the
figures beside it (``<stem>-<what>.png``).  `Transaction` writes a new set
and installs it in place of the old one so that, whatever happens to the
process (an exception, Ctrl-C, SIGKILL, a power cut after the commit point),
the directory ends up holding either the old set byte for byte or the new
set complete:

1. **Lock.**  ``<dir>/.<name>.lock`` is locked with ``flock`` (exclusive,
   non-blocking) for the life of the transaction.  A second writer of the
   same result is refused with `OutputBusy` (one line naming the file and
   the process that holds it).  The kernel drops the lock when its process
   dies, however it dies, so a lock is never stale.
2. **Recover.**  Holding the lock, leftovers of dead writers of this result
   are finished: a staging directory with a commit record is rolled forward
   (its files installed), one without is deleted, and stray
   ``.<name>.tmp-*`` files are removed.
3. **Stage.**  Every new file is written into the staging directory
   ``<dir>/.<name>.txn-<pid>-<token>/`` (same file system, so a rename moves
   it).  Nothing outside it is touched.
4. **Commit.**  The staged files are flushed to disk, then the commit record
   ``COMMIT`` (the files to install and the old files to remove) is written
   under a temporary name and renamed: that rename is the commit point.
   Before it, the old set stands; after it, recovery completes the new set.
5. **Install.**  Old files that the new set does not replace are removed,
   the new figures are renamed into place, and the HDF5 file last: a reader
   who sees the new result file also sees its figures.  The staging
   directory is then removed.

A transaction that is abandoned before its commit (`Transaction.abort`, or
leaving the ``with`` block by an exception) removes its staging directory
and leaves the old set as it was.

`check_output` is the check of an output path before any work (the command line's, a
campaign's): a file name, not a directory, none of the command's own input files, in a
directory that can be written.  A `Transaction` on a directory is refused before its lock.
"""

from __future__ import annotations

import errno
import json
import os
import secrets
import shutil
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.results.records import RunRecord

__all__ = [
    "Transaction",
    "OutputBusy",
    "OutputRefused",
    "check_output",
    "DirectoryLock",
    "recover",
    "COMMIT_RECORD",
    "write_run",
    "write_result",
]

COMMIT_RECORD = "COMMIT"


class OutputBusy(Exception):
    """Another live process is writing the same output."""


class OutputRefused(ValueError):
    """An output path that cannot be written as asked (`check_output`); the message names the
    path, the caller adds the option or the file and key that gave it."""


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


def _clash(target: Path, stem: str | None, given: Path) -> str | None:
    """Why writing ``target`` (and, with ``stem``, the figures ``<stem>-*.png`` beside it) would
    replace the input file ``given``; None if it would not."""
    if _same_file(target, given):
        if os.path.normpath(target) == os.path.normpath(given):
            return f"{str(target)!r} is an input of the command; give another output file"
        return f"{str(target)!r} is the same file as the input {str(given)!r}; give another output file"
    if stem is not None:
        for named in (given, Path(os.path.realpath(given))):  # as given, and where a link leads
            name = named.name
            if name.startswith(f"{stem}-") and name.endswith(".png") and _same_file(named.parent, target.parent):
                return (
                    f"the input {str(given)!r} would be replaced by a figure of {str(target)!r} "
                    f"({stem}-*.png beside it); give another output file"
                )
    return None


def _probe(directory: Path) -> None:
    """Raise the `OSError` of writing a file in ``directory``, else in the nearest directory above
    it that exists (where ``directory`` would be made).  The probe is an unnamed temporary file
    (``O_TMPFILE`` where the system has it): nothing is left, even if the process is killed."""
    import tempfile

    where = directory
    while not where.exists() and where.parent != where:
        where = where.parent
    if not where.is_dir():
        raise OutputRefused(f"{str(where)!r} is a file, not a directory")
    try:
        with tempfile.TemporaryFile(dir=where):
            pass
    except OSError as exc:  # named after the directory, not the probe's own name
        raise type(exc)(exc.errno, exc.strerror, str(where)) from None


def check_output(
    path: str | os.PathLike,
    inputs: Iterable[str | os.PathLike | None] = (),
    *,
    figures: bool = True,
    also: Iterable[str | os.PathLike] = (),
    directory: bool = False,
    probe: bool = True,
) -> Path:
    """Check before any work that ``path`` can be written as an output; returns it as a Path.

    Parameters
    ----------
    path : path-like
        The output file (with ``directory``: the output directory).
    inputs : iterable of path-like or None
        The command's input files (None entries are skipped): none of them may be an output,
        whatever the spelling of the path (compared with `os.path.samefile`).
    figures : bool
        The command also writes (or removes) figures ``<stem>-*.png`` beside ``path``.
    also : iterable of path-like
        More output files of the command (e.g. a section table's figure).
    directory : bool
        ``path`` is an output directory: it may exist as a directory or not exist.
    probe : bool
        Whether the directories are probed for writing (False: the caller has probed them,
        e.g. a campaign's output directory before its tasks' files).

    Raises
    ------
    OutputRefused
        An empty name or ``'.'``, a directory where a file is wanted (or a file where a
        directory is, here or above), or an output that is one of the ``inputs``.
    OSError
        The directory (or the nearest existing one above it, where it would be made) cannot
        be written in: the error of a probe file there, its ``filename`` that directory.
    """
    path = Path(path)
    if directory:
        if path.exists() and not path.is_dir():
            raise OutputRefused(f"{str(path)!r} is a file, not a directory")
        _probe(path)
        return path
    if str(path) in ("", "."):
        raise OutputRefused("an empty name (or '.') is not a file name; give the output file's name")
    targets = [path, *(Path(p) for p in also)]
    for target in targets:
        if target.is_dir():
            raise OutputRefused(f"{str(target)!r} is a directory, not a file; give the output file's name")
    for given in inputs:
        if given is None:
            continue
        for target in targets:
            why = _clash(target, path.stem if figures and target == path else None, Path(given))
            if why is not None:
                raise OutputRefused(why)
    for parent in dict.fromkeys(t.parent for t in targets) if probe else ():
        _probe(parent)
    return path


def _lock_file(lock_path: Path, what: str):
    """Create, open and flock ``lock_path``; returns the open file.  Raises `OutputBusy`.

    The lock file is removed by its holder on release (`_unlock`); a process
    that opened it just before may then hold a lock on a file that no longer
    has a name, so after locking the name is checked to still be this file,
    and the lock taken again if not.
    """
    import fcntl

    lock_path.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(100):
        handle = open(lock_path, "a+", encoding="utf-8")
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            handle.seek(0)
            holder = handle.read().strip() or "another process"
            handle.close()
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise OutputBusy(
                    f"{what}: in use by {holder}; wait for it to finish or choose another output"
                ) from None
            raise
        try:
            same = os.stat(lock_path).st_ino == os.fstat(handle.fileno()).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        handle.close()
    else:  # pragma: no cover - a hundred lost races in a row
        raise OutputBusy(f"{what}: its lock file keeps changing; another process is busy with it")
    handle.seek(0)
    handle.truncate()
    handle.write(f"tunnel process {os.getpid()}\n")
    handle.flush()
    handle.lock_path = lock_path
    return handle


def _unlock(handle) -> None:
    """Remove the lock file (still holding it), then release it."""
    import fcntl

    if handle is None or handle.closed:
        return
    try:
        Path(handle.lock_path).unlink(missing_ok=True)
        fcntl.flock(handle.fileno(), fcntl.LOCK_UN)
    finally:
        handle.close()


class DirectoryLock:
    """An exclusive lock on a whole output directory (a campaign's), as a context manager.

    ``<dir>/.tunnel-<purpose>.lock`` is flocked; `OutputBusy` if another
    process holds it.
    """

    def __init__(self, directory, purpose: str = "batch"):
        self.directory = Path(directory)
        self.path = self.directory / f".tunnel-{purpose}.lock"
        self._handle = None

    def __enter__(self) -> DirectoryLock:
        self._handle = _lock_file(self.path, f"{self.directory}")
        return self

    def __exit__(self, *exc) -> None:
        _unlock(self._handle)
        self._handle = None


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _fsync_file(path: Path) -> None:
    with open(path, "rb") as handle:
        os.fsync(handle.fileno())


def _install(directory: Path, staging: Path, record: dict) -> None:
    """Carry out a commit record (idempotent: safe to repeat after a crash)."""
    for name in record.get("remove", []):
        (directory / name).unlink(missing_ok=True)
    for name in record.get("install", []):
        src = staging / name
        if src.exists():
            os.replace(src, directory / name)
    _fsync_dir(directory)
    shutil.rmtree(staging, ignore_errors=True)


def recover(directory, name: str) -> list[str]:
    """Finish or undo dead transactions on ``<directory>/<name>``; remove its stray temp files.

    The caller must hold the result's lock (a `Transaction` does).  Returns
    one line per action taken, for a log.
    """
    directory = Path(directory)
    done = []
    if not directory.is_dir():
        return done
    for entry in sorted(directory.glob(f".{name}.txn-*")):
        if not entry.is_dir():
            continue
        record_path = entry / COMMIT_RECORD
        record = None
        if record_path.is_file():
            try:
                record = json.loads(record_path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                record = None  # a torn record cannot exist (it is renamed whole); be safe anyway
        if record is not None:
            _install(directory, entry, record)
            done.append(f"completed the interrupted write of {directory / name}")
        else:
            shutil.rmtree(entry, ignore_errors=True)
            done.append(f"removed the unfinished write {entry.name}")
    for entry in directory.glob(f".{name}.tmp-*"):
        if entry.is_file():
            entry.unlink(missing_ok=True)
            done.append(f"removed the stray temporary file {entry.name}")
    return done


class Transaction:
    """Replace the files of one result together (see the module docstring).

    Parameters
    ----------
    path : path-like
        The result's main file (e.g. ``reports/basic_wing-roll-osc.h5``); its
        directory is created if missing.  The lock is taken here: the
        constructor raises `OutputBusy` if another process holds it, and
        `IsADirectoryError` (before the lock) if ``path`` is a directory.

    Use as a context manager: leaving the block without `commit` aborts.
    """

    def __init__(self, path):
        self.path = Path(path)
        self.directory = self.path.parent
        self.name = self.path.name
        if not self.name or self.path.is_dir():  # before the lock: nothing made to be left behind
            raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(self.path))
        self._made_directory = not self.directory.exists()
        self._handle = _lock_file(self.directory / f".{self.name}.lock", str(self.path))
        self.recovered = recover(self.directory, self.name)
        self.staging = self.directory / f".{self.name}.txn-{os.getpid()}-{secrets.token_hex(4)}"
        self.staging.mkdir()
        self.state = "open"  # open -> committing -> committed | aborted

    # -- staging
    def stage(self, name: str) -> Path:
        """The staging path to write the new file ``name`` to (a plain file name)."""
        if Path(name).name != name or name in ("", ".", "..", COMMIT_RECORD):
            raise ValueError(f"not a plain output file name: {name!r}")
        return self.staging / name

    def staged(self) -> list[str]:
        return sorted(p.name for p in self.staging.iterdir() if p.is_file() and p.name != COMMIT_RECORD)

    # -- ending
    def commit(self, remove=()) -> list[Path]:
        """Install every staged file; remove the old files named in ``remove`` that the
        new set does not replace.  Returns the installed paths (the main file last)."""
        if self.state != "open":
            raise RuntimeError(f"transaction already {self.state}")
        names = self.staged()
        ordered = [n for n in names if n != self.name] + ([self.name] if self.name in names else [])
        stale = sorted({Path(n).name for n in remove} - set(names) - {COMMIT_RECORD})
        for n in ordered:
            _fsync_file(self.staging / n)
        record = {"install": ordered, "remove": stale}
        tmp = self.staging / f".{COMMIT_RECORD}.tmp"
        with open(tmp, "w", encoding="utf-8") as handle:
            json.dump(record, handle)
            handle.flush()
            os.fsync(handle.fileno())
        self.state = "committing"
        os.replace(tmp, self.staging / COMMIT_RECORD)  # the commit point
        _fsync_dir(self.staging)
        _install(self.directory, self.staging, record)
        self.state = "committed"
        self.release()
        return [self.directory / n for n in ordered]

    def abort(self) -> None:
        """Drop the staged files; the old set stays as it was."""
        if self.state == "open":
            shutil.rmtree(self.staging, ignore_errors=True)
            self.state = "aborted"
            self.release()
            if self._made_directory:  # leave no trace of a run that wrote nothing
                try:
                    self.directory.rmdir()
                except OSError:
                    pass
            return
        elif self.state == "committing":  # past the commit point: finish it
            recover(self.directory, self.name)
            self.state = "committed"
        self.release()

    def release(self) -> None:
        _unlock(self._handle)
        self._handle = None

    def __enter__(self) -> Transaction:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self.state in ("open", "committing"):
            self.abort()
        else:
            self.release()


def _write_figure(path: Path, png: bytes) -> None:
    """A figure drawn elsewhere (`tunnel.plots.workers`), written to its staging path."""
    with open(path, "wb") as handle:
        handle.write(png)


def write_result(
    path,
    run,
    tunnel_version: str,
    *,
    png: bool = True,
    extra=(),
    txn: Transaction | None = None,
    check=None,
    dpi: int | None = None,
    draw=None,
    meanwhile=None,
) -> list[Path]:
    """Write a run's whole output set in one transaction: the figures, the HDF5 file, extra figures.

    The one writer of results (command line, campaigns).

    Parameters
    ----------
    path : path-like
        The HDF5 result file; figures go beside it as ``<stem>-<what>.png``.
    run : RunRecord
    tunnel_version : str
    png : bool
        Draw the rig's figures (`tunnel.plots.render.render_run`).
    extra : sequence of (file name, matplotlib Figure)
        More figures of the same result (e.g. a comparison with tunnel data).
    txn : Transaction, optional
        An open transaction on ``path`` (taken before the run, so that a
        second writer is refused before it computes); made here if None.
    check : callable, optional
        Called between the pieces; raising from it (e.g. on Ctrl-C) aborts
        the transaction, leaving the old set untouched.
    draw : callable, optional
        ``draw(run, stem, dpi=...)`` starts drawing the rig's figures elsewhere and returns
        the drawing (`tunnel.plots.workers.ForkedFigures`, or a
        `tunnel.plots.workers.FigureServer`'s ``draw``): its ``names``, then its
        ``collect(check)``, the (file name, PNG bytes) pairs, after this process has
        written the HDF5 file meanwhile.  The other processes only draw: this one writes
        every file, the figures' bytes included, so the files and the guarantees are
        those of the default (None: the figures drawn here, before the HDF5 file).  For a
        short-lived process such as the command line's, not for a library caller's.
    meanwhile : callable, optional
        Called with no argument once the HDF5 file is written, while ``draw``'s figures are
        drawn elsewhere and before they are collected: work of the caller's that would
        otherwise wait until the end (the command line's summary, rendered).  Not called
        without ``draw``, nor when no figures are drawn.  What it raises aborts the
        transaction, as ``check`` does.

    Returns
    -------
    list of pathlib.Path
        The files installed, the HDF5 file first.
    """
    from tunnel.io.hdf5 import previous_outputs, write_file

    path = Path(path)
    own = txn is None
    if own:
        txn = Transaction(path)
    kwargs = {} if dpi is None else {"dpi": dpi}
    drawing = None
    try:
        figures: list[str] = []
        if png and draw is not None:
            drawing = draw(run, path.stem, **kwargs)
            figures += drawing.names
            if check is not None:
                check()
            write_file(txn.stage(path.name), run, tunnel_version, figures + [name for name, _ in extra])
            if meanwhile is not None:
                meanwhile()
            for name, data in drawing.collect(check):
                _write_figure(txn.stage(name), data)
        elif png:
            from tunnel.plots.render import render_run

            figures += [p.name for p in render_run(run, txn.staging, path.stem, **kwargs)]
        for name, fig in extra:
            if check is not None:
                check()
            fig.savefig(txn.stage(name), dpi=110)
            figures.append(name)
        if check is not None:
            check()
        if drawing is None:
            write_file(txn.stage(path.name), run, tunnel_version, figures)
            if check is not None:
                check()
        txn.commit(remove=previous_outputs(path))
    except BaseException:
        if drawing is not None:
            drawing.cancel()
        txn.abort()
        raise
    return [path] + [path.parent / name for name in figures]


def write_run(path, run: RunRecord, tunnel_version: str) -> Path:
    """Write a run to an HDF5 result file, atomically.

    Parameters
    ----------
    path : str or path-like
        Target file; its directory is created if missing.  An existing file
        is replaced only once the new one is complete; figures of the old
        result (its ``figures`` attribute) are removed with it, since they no
        longer describe the file.
    run : RunRecord
        The results; ``run.reduction`` columns must be 1-D of equal length.
    tunnel_version : str
        Stored in the root attribute ``tunnel_version``.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        Reduction columns of unequal length or not 1-D.
    TypeError
        A value HDF5 cannot hold (the message names it).
    OutputBusy
        Another process is writing the same result.
    Any exception leaves no temporary file and ``path`` untouched.
    """
    from tunnel.io.hdf5 import check_reduction, previous_outputs, write_file

    path = Path(path)
    check_reduction(run.reduction)
    path.parent.mkdir(parents=True, exist_ok=True)
    with Transaction(path) as txn:
        write_file(txn.stage(path.name), run, tunnel_version)
        txn.commit(remove=previous_outputs(path))
    return path

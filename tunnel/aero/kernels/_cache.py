"""Where the compiled kernels are cached, and a cache that a damaged file cannot break.

numba keeps each compiled kernel in an index file (``.nbi``) and a data file per signature
(``.nbc``).  Two things went wrong with its own handling:

- a truncated or otherwise damaged file (a full disk, a partial copy of an installation)
  made every later run fail with an ``UnpicklingError`` traceback, since numba unpickles
  the files without a guard; `GuardedCache` treats such a file as a miss: it removes the
  function's index, says so in one line, and the kernel is compiled and saved afresh;
- a write that fails (a full disk) raised out of the run that had just compiled; it is
  now reported in one line and the run goes on (the kernels are compiled again next run).

Processes that need the same kernel at once on an empty cache (a campaign's workers, a test
suite's, two commands of a user) compile it once: at a miss a process takes the lock of that
kernel's signature (`_compile_lock`, a file beside the index), waiting while another holds it,
reads the cache again, and holds the lock until it has saved what it compiled.

`choose_directory` picks the cache directory: beside the kernels
(``tunnel/aero/kernels/__pycache__/numba-<hash>``) when that can be written, else the
user's own cache directory (``$XDG_CACHE_HOME/tunnel`` or ``~/.cache/tunnel`` on Linux,
``~/Library/Caches/tunnel`` on macOS, ``%LOCALAPPDATA%\\tunnel\\Cache`` on Windows), else a
temporary directory for this process only.  The ``<hash>`` is that of all the kernel
sources, so that a change of any of them compiles everything afresh (numba keys a cached
function on its own file only).

Each kernel-source change leaves the previous sources' ``numba-<hash>`` directory behind (7-10
MB).  `prune` marks the directory a process uses (its ``last-used`` file) and removes the other
``numba-*`` directories beside it that no process has used for `STALE_DAYS` days (by that file,
else by their newest file): an upgrade's old kernels go within a month, while checkouts that
switch between sources, or several installations sharing the user's cache, keep theirs.

`announce_compile` prints the first-run notice when numba is about to compile a kernel
that is not in the cache, once per process, unless the command line has already said it
(`note_announced`).
"""

from __future__ import annotations

import hashlib
import math
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

#: The first words of the compilation notice (the command line's notice starts the same way).
COMPILING = "compiling the solver's kernels"

_STATE: dict[str, Any] = {"announced": False, "damaged": False, "unsaved": False, "where": None}


def source_digest(here: Path) -> str:
    """The first 16 hex digits of the SHA-256 of every kernel source (``_compiled*.py``) in ``here``."""
    digest = hashlib.sha256()
    for path in sorted(here.glob("_compiled*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def user_cache_root(platform: str | None = None, environ=None) -> Path:
    """The per-user cache directory of the package on this platform.

    Parameters
    ----------
    platform : str, optional
        ``sys.platform`` by default.
    environ : mapping, optional
        ``os.environ`` by default.

    Returns
    -------
    Path
        ``%LOCALAPPDATA%/tunnel/Cache`` (Windows), ``~/Library/Caches/tunnel`` (macOS),
        else ``$XDG_CACHE_HOME/tunnel`` (an absolute XDG_CACHE_HOME) or ``~/.cache/tunnel``.
    """
    platform = sys.platform if platform is None else platform
    environ = os.environ if environ is None else environ
    home = Path(environ.get("HOME") or os.path.expanduser("~"))
    if platform.startswith("win"):
        base = environ.get("LOCALAPPDATA") or str(home / "AppData" / "Local")
        return Path(base) / "tunnel" / "Cache"
    if platform == "darwin":
        return home / "Library" / "Caches" / "tunnel"
    xdg = environ.get("XDG_CACHE_HOME", "")
    return (Path(xdg) if os.path.isabs(xdg) else home / ".cache") / "tunnel"


def writable(path: Path) -> bool:
    """Whether ``path`` exists or can be made, and a file can be created in it (as numba checks)."""
    try:
        os.makedirs(path, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


#: A cache directory of other kernel sources that no process has used for this many days is
#: removed (`prune`).
STALE_DAYS = 30
#: The file whose modification time says when a process last used a cache directory.
USED = "last-used"


def _last_used(directory: Path) -> float:
    """When a process last used ``directory``: its `USED` file's time, else its newest file's
    (a directory from before the `USED` files), which is then written into a `USED` file so
    that the next process reads one file, not every one."""
    marker = directory / USED
    try:
        return marker.stat().st_mtime
    except OSError:
        pass
    newest = -math.inf
    for root, _, files in os.walk(directory):
        for name in files:
            try:
                newest = max(newest, os.stat(os.path.join(root, name)).st_mtime)
            except OSError:
                pass
    if newest == -math.inf:  # no file: the directory's own time
        newest = directory.stat().st_mtime
    try:
        marker.touch()
        os.utime(marker, (newest, newest))
    except OSError:
        pass
    return newest


def prune(directory: Path, now: float | None = None) -> list[Path]:
    """Mark ``directory`` (the cache this process uses) used now and remove the ``numba-*``
    directories beside it that were last used more than `STALE_DAYS` days ago.  Best effort:
    what cannot be read or removed is left as it is.  Returns the directories removed."""
    import shutil
    import time

    now = time.time() if now is None else now
    removed: list[Path] = []
    try:
        (directory / USED).touch()
        siblings = [d for d in directory.parent.glob("numba-*") if d.name != directory.name and d.is_dir()]
    except OSError:
        return removed
    for d in siblings:
        try:
            stale = now - _last_used(d) > STALE_DAYS * 86400.0
        except OSError:
            continue
        if stale:
            shutil.rmtree(d, ignore_errors=True)
            if not d.exists():
                removed.append(d)
    return removed


def choose_directory(here: Path) -> tuple[str, str]:
    """The cache directory of the kernels in ``here`` and which kind it is (`prune` run beside it).

    Returns
    -------
    (str, str)
        The directory, and ``"install"`` (beside the kernels), ``"user"`` (the per-user
        cache, `user_cache_root`) or ``"temporary"`` (neither can be written: a directory
        for this process, removed by the system's temporary-file cleaning).
    """
    name = f"numba-{source_digest(here)}"
    install = here / "__pycache__" / name
    if writable(install):
        prune(install)
        return str(install), "install"
    user = user_cache_root() / name
    if writable(user):
        prune(user)
        return str(user), "user"
    return tempfile.mkdtemp(prefix=f"tunnel-{name}-"), "temporary"


def _say(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def note_announced() -> None:
    """The caller has told the user that the kernels compile (`announce_compile` stays quiet)."""
    _STATE["announced"] = True


def compile_notice() -> str:
    """The first-run notice's one line (the command line's and the kernels' own): what
    compiles, how long it takes once, and where the kernels go when not beside the install."""
    where = _STATE["where"]
    tail = "" if where in (None, "install") else f", in {where}"
    return (
        f"{COMPILING} that this run needs, once for this installation (the paper model's about 15 s, "
        f"spread with memory's about a minute; later runs that need them start in seconds{tail})"
    )


def announce_compile() -> None:
    """The first-run notice, once per process: a kernel is about to be compiled."""
    if _STATE["announced"]:
        return
    _STATE["announced"] = True
    _say(compile_notice())


def set_location(directory: str, kind: str) -> None:
    """Record where the kernels are cached (for the notices); a temporary directory is said at once."""
    _STATE["where"] = directory
    if kind == "temporary":
        _say(
            f"the kernel cache cannot be written beside the package nor in {user_cache_root()}: "
            "the kernels are compiled for this run only"
        )


def _index_files(cache) -> list[Path]:
    """The index file of a numba cache object and its data files."""
    index = Path(cache._cache_file._index_path)
    stem = index.name[: -len(".nbi")]
    return [index, *index.parent.glob(stem + ".*.nbc")]


def install(dispatchers) -> None:
    """Give every cached numba dispatcher in ``dispatchers`` the guarded cache (`GuardedCache`).

    The class of each dispatcher's cache object is switched in place, so nothing is
    located or hashed again."""
    from numba.core.caching import FunctionCache

    guarded = _guarded_class(FunctionCache)
    for d in dispatchers:
        cache = getattr(d, "_cache", None)
        if type(cache) is FunctionCache:
            cache.__class__ = guarded


_GUARDED: Any = None


def _guarded_class(base: Any) -> Any:
    global _GUARDED
    if _GUARDED is not None:
        return _GUARDED

    class GuardedCache(base):
        """numba's function cache, with a damaged file a miss and a failed write a notice."""

        def load_overload(self, sig, target_context):
            data = self._load_or_discard(sig, target_context)
            key = _lock_key(self, sig)
            if data is None and key is not None and key not in _HELD:
                # a miss: compile only once another process compiling it has saved it, or not
                lock = _compile_lock(key)
                if lock is not None:
                    data = self._load_or_discard(sig, target_context)
                    if data is None:
                        _HELD[key] = lock  # this process compiles it
                    else:
                        _unlock(lock)
            if data is None:
                announce_compile()
            return data

        def _load_or_discard(self, sig, target_context):
            try:
                return _load(self, super(), sig, target_context)
            except Exception as exc:  # noqa: BLE001 - any unreadable entry: compile afresh
                _discard(self, exc)
                return None

        def save_overload(self, sig, data):
            try:
                super().save_overload(sig, data)
            except Exception as exc:  # noqa: BLE001 - the run has its kernel; the cache only lacks it
                if not _STATE["unsaved"]:
                    _STATE["unsaved"] = True
                    _say(
                        f"the compiled kernels could not be saved in {self._cache_path} "
                        f"({_reason(exc)}); the next run compiles them again"
                    )
            finally:
                key = _lock_key(self, sig)
                lock = None if key is None else _HELD.pop(key, None)
                if lock is not None:
                    _unlock(lock)

    _GUARDED = GuardedCache
    return GuardedCache


#: The longest a process waits for another that compiles the same kernel (`_compile_lock`)
#: before it compiles the kernel itself: several times the longest kernel's compile on the
#: project's machine (about a minute), so that only a process that hangs is not waited for.
LOCK_WAIT = 600.0

_HELD: dict[tuple[str, str], int] = {}  # (kernel, signature) -> the lock this process holds


def _lock_key(cache: Any, sig: Any) -> tuple[str, str] | None:
    """A kernel's signature as `_HELD` keys it: its index file and the signature's text (the same
    in every process); None where numba's cache object has no index path (then no lock)."""
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    return None if index is None else (str(index), repr(sig))


def _lock_path(key: tuple[str, str]) -> Path:
    """The lock file of a kernel's signature: beside the kernel's index, named by a hash of the
    signature's text."""
    index, text = Path(key[0]), key[1]
    tag = hashlib.sha256(text.encode()).hexdigest()[:16]
    return index.with_name(f"{index.name[: -len('.nbi')]}.{tag}.lock")


def _compile_lock(key: tuple[str, str]) -> int | None:
    """The lock of a kernel's signature that a process holds while it compiles and saves it, so
    that processes compiling at once (a campaign's workers, a test suite's, a user's second
    command on a fresh install) compile each kernel once: taken at a cache miss, waiting while
    another process holds it (with the compile notice), then the cache is read again.  None
    where no lock can be had (no ``fcntl``, a directory that cannot be written, `LOCK_WAIT`
    passed): then the kernel is compiled as without it."""
    try:
        import fcntl
        import time
    except ImportError:  # pragma: no cover - not POSIX
        return None
    try:
        fd = os.open(_lock_path(key), os.O_RDWR | os.O_CREAT, 0o644)
    except OSError:
        return None
    deadline = None
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return fd
        except BlockingIOError:
            if deadline is None:
                announce_compile()  # another process is compiling the kernels for this installation
                deadline = time.monotonic() + LOCK_WAIT
            if time.monotonic() > deadline:
                break
            time.sleep(0.05)
        except OSError:
            break
    os.close(fd)
    return None


def _unlock(fd: int) -> None:
    import fcntl

    try:
        fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


def _load(cache: Any, base: Any, sig: Any, target_context: Any) -> Any:
    """A cached kernel's machine code, loaded without numba's registry refresh.

    numba's ``Cache.load_overload`` first calls ``target_context.refresh()``, which imports
    and installs every lowering and typing registry of numba (typed containers, cffi,
    ``np.random``, ...: about 0.25 s of CPU per process) although loading compiled code needs
    only its runtime (NRT), which the refresh initialises first.  This initialises the runtime
    and loads, as numba's ``load_overload`` does after its refresh (its guard against spurious
    I/O errors included); a kernel that is not in the cache is compiled by numba's compiler,
    which refreshes the contexts itself.  If numba's internals are not those this is written
    against, numba's own ``load_overload`` (``base``) runs instead."""
    try:
        from numba.core.runtime.nrt import rtsys

        guard, load = cache._guard_against_spurious_io_errors, cache._load_overload
    except (ImportError, AttributeError):
        return base.load_overload(sig, target_context)
    rtsys.initialize(target_context)
    with guard():
        return load(sig, target_context)
    return None  # the guard swallowed a spurious I/O error: a miss, as in numba


def _reason(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def _discard(cache, exc: BaseException) -> None:
    """Remove a kernel's damaged cache files and say so, once per process."""
    files = _index_files(cache)
    for path in files:
        try:
            path.unlink()
        except OSError:
            pass
    if not _STATE["damaged"]:
        _STATE["damaged"] = True
        _say(
            f"the kernel cache in {files[0].parent} was damaged ({files[0].name}: {_reason(exc)}); "
            "recompiling the kernels"
        )
        _STATE["announced"] = True  # this line says that the kernels compile

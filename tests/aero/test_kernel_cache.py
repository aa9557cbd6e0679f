"""The compiled kernels' cache: where it is, and that no state of it locks a user out.

Each test runs the package from a copy of its tree in a subprocess (its own kernel
cache, so the installation's is never touched) and compiles one small kernel
(`tunnel.aero.kernels._compiled_newton.section_at` and the table lookup it calls), which
goes through the same cache as every kernel.  The main job on a damaged cache is in the
opt-in lane (it compiles every kernel the job uses).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import BASIC, ROOT
from tunnel.aero import kernels
from tunnel.aero.kernels import _cache

needs_numba = pytest.mark.skipif(not kernels.AVAILABLE, reason="numba not installed")

#: One small kernel through the cache: the section lookup of a one-row table.
SMALL = """
import numpy as np
import numba
import tunnel
from tunnel.aero.kernels import _compiled
rows = np.arange(8 * 15, dtype=float).reshape(8, 15)  # one section, 4 intervals each side
print(tunnel.__file__)
print(numba.config.CACHE_DIR)
print(_compiled.section_at(rows, 4, 0.1, 0, 0.05))
"""


def _tree(tmp_path: Path) -> Path:
    """A copy of the package (no caches) under tmp_path; returns the directory to put on the path."""
    root = tmp_path / "install"
    shutil.copytree(ROOT / "tunnel", root / "tunnel", ignore=shutil.ignore_patterns("__pycache__"))
    return root


def _env(root: Path, tmp_path: Path, **env_extra) -> dict[str, str]:
    """The environment of a test's process: the copy ``root`` on the path, its own home and caches."""
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "TUNNEL_NUMBA")}
    env.update(PYTHONPATH=str(root), HOME=str(tmp_path / "home"), XDG_CACHE_HOME=str(tmp_path / "xdg"), **env_extra)
    return env


def _run(root: Path, tmp_path: Path, code: str = SMALL, **env_extra) -> subprocess.CompletedProcess:
    proc = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env=_env(root, tmp_path, **env_extra),
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert "Traceback" not in proc.stderr, proc.stderr
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert Path(lines[0]).resolve().is_relative_to(root.resolve()), lines[0]  # the copy ran, not the installation
    return proc


def _kernel_files(directory: Path) -> list[Path]:
    return sorted(p for p in directory.rglob("*") if p.suffix in (".nbi", ".nbc"))


def test_user_cache_root_by_platform():
    """The per-user cache directory of each platform's convention (XDG base directory
    specification on Linux: a relative XDG_CACHE_HOME is ignored)."""
    env = {"HOME": "/home/u", "XDG_CACHE_HOME": "/var/cache/u", "LOCALAPPDATA": r"C:\Users\u\AppData\Local"}
    assert _cache.user_cache_root("linux", env) == Path("/var/cache/u/tunnel")
    assert _cache.user_cache_root("linux", {**env, "XDG_CACHE_HOME": "rel"}) == Path("/home/u/.cache/tunnel")
    assert _cache.user_cache_root("linux", {"HOME": "/home/u"}) == Path("/home/u/.cache/tunnel")
    assert _cache.user_cache_root("darwin", env) == Path("/home/u/Library/Caches/tunnel")
    assert _cache.user_cache_root("win32", env) == Path(r"C:\Users\u\AppData\Local") / "tunnel" / "Cache"


@needs_numba
def test_stale_cache_directories_of_other_sources_are_removed(tmp_path):
    """`_cache.prune`: the directory in use is marked used now; beside it, the ``numba-*``
    directories of other kernel sources last used more than `STALE_DAYS` days ago go (by their
    ``last-used`` file, else by their newest file, which then becomes their ``last-used``
    time), those used more recently stay, and so does anything that is not a cache directory."""
    import time

    day = 86400.0
    now = time.time()
    parent = tmp_path / "__pycache__"
    current = parent / "numba-current"

    def cache_dir(name: str, age_days: float, marker: bool) -> Path:
        d = parent / name / "kernels_0"
        d.mkdir(parents=True)
        f = d / "k.nbi"
        f.write_bytes(b"x")
        t = now - age_days * day
        os.utime(f, (t, t))
        if marker:
            (parent / name / _cache.USED).touch()
            os.utime(parent / name / _cache.USED, (t, t))
        return parent / name

    current.mkdir(parents=True)
    old_marked = cache_dir("numba-old1", _cache.STALE_DAYS + 1, marker=True)
    old_files = cache_dir("numba-old2", _cache.STALE_DAYS + 5, marker=False)
    recent = cache_dir("numba-recent", _cache.STALE_DAYS - 1, marker=False)
    used = cache_dir("numba-used", _cache.STALE_DAYS + 10, marker=True)
    os.utime(used / _cache.USED, (now - day, now - day))  # its kernels old, used yesterday
    other = parent / "something-else"
    other.mkdir()
    os.utime(other, (now - 400 * day, now - 400 * day))

    removed = _cache.prune(current, now=now)
    assert sorted(p.name for p in removed) == ["numba-old1", "numba-old2"]
    assert not old_marked.exists() and not old_files.exists()
    assert recent.exists() and used.exists() and other.exists() and current.exists()
    assert abs((current / _cache.USED).stat().st_mtime - now) < 60
    # the recent directory's time, read from its files once, is kept in a marker
    assert abs((recent / _cache.USED).stat().st_mtime - (now - (_cache.STALE_DAYS - 1) * day)) < 1
    assert _cache.prune(current, now=now) == []  # nothing more to remove


def test_choose_directory_prunes_beside_the_install(tmp_path):
    """The kernels' own start-up (`choose_directory`) prunes beside the directory it picks: a
    copy of the package with a stale cache directory of other sources starts without it."""
    root = _tree(tmp_path)
    stale = root / "tunnel" / "aero" / "kernels" / "__pycache__" / "numba-0123456789abcdef"
    stale.mkdir(parents=True)
    t = os.path.getmtime(stale) - (_cache.STALE_DAYS + 1) * 86400.0
    (stale / _cache.USED).touch()
    os.utime(stale / _cache.USED, (t, t))
    proc = _run(root, tmp_path)
    assert not stale.exists()
    assert Path(proc.stdout.splitlines()[1], _cache.USED).exists()


def test_unwritable_install_falls_back_to_the_user_cache(tmp_path):
    """An installation the user cannot write (a system-wide install): the kernels are
    cached in the user's own cache directory, and the second run loads them from there."""
    root = _tree(tmp_path)
    kernels_dir = root / "tunnel" / "aero" / "kernels"
    # the __pycache__ directory cannot be made: a file in its place stops even root, and
    # without write permission on the directory an ordinary user cannot make one either
    (kernels_dir / "__pycache__").write_text("")
    kernels_dir.chmod(0o555)
    try:
        first = _run(root, tmp_path)
        second = _run(root, tmp_path)
    finally:
        kernels_dir.chmod(0o755)
    where = Path(first.stdout.splitlines()[1])
    assert where.parent == tmp_path / "xdg" / "tunnel" and where.name.startswith("numba-")
    assert _kernel_files(where)
    assert first.stderr.startswith(_cache.COMPILING) and f"in {where}" in first.stderr
    assert second.stderr == "" and second.stdout == first.stdout


@needs_numba
@pytest.mark.parametrize("damage", ["every file", pytest.param("data files", marks=pytest.mark.slow)])
def test_damaged_cache_recompiles_with_one_line(tmp_path, damage):
    """Truncated cache files (a full disk, a partial copy) made every later run fail with an
    UnpicklingError traceback until the user deleted the cache by hand.  Now the run
    says so in one line, compiles again, and the run after it loads the repaired cache.
    The first run also shows where a writable installation keeps its cache (beside the
    kernels) and the one-line first-run notice."""
    root = _tree(tmp_path)
    first = _run(root, tmp_path)
    where = Path(first.stdout.splitlines()[1])
    assert where.parent == root / "tunnel" / "aero" / "kernels" / "__pycache__" and where.name.startswith("numba-")
    assert first.stderr.startswith(_cache.COMPILING) and len(first.stderr.splitlines()) == 1
    files = _kernel_files(where)
    assert any(p.suffix == ".nbi" for p in files) and any(p.suffix == ".nbc" for p in files)
    for path in files:
        if damage == "every file" or path.suffix == ".nbc":
            data = path.read_bytes()
            path.write_bytes(data[: len(data) // 2])
    second = _run(root, tmp_path)
    lines = second.stderr.splitlines()
    assert len(lines) == 1 and "damaged" in lines[0] and "recompiling" in lines[0], second.stderr
    assert second.stdout == first.stdout
    third = _run(root, tmp_path)
    assert third.stderr == "" and third.stdout == first.stdout


@needs_numba
def test_failed_cache_write_is_a_notice(tmp_path):
    """A cache write that fails (here: the disk is full) leaves the run with its kernels and
    one line; the next run compiles again."""
    root = _tree(tmp_path)
    full_disk = (
        "import errno\nfrom numba.core import caching\n"
        "def full(self, path):\n    raise OSError(errno.ENOSPC, 'No space left on device')\n"
        "caching.IndexDataCacheFile._open_for_write = full\n"
    )
    proc = _run(root, tmp_path, full_disk + SMALL)
    lines = proc.stderr.splitlines()
    assert lines[0].startswith(_cache.COMPILING)
    assert len(lines) == 2 and "could not be saved" in lines[1] and "No space left" in lines[1], proc.stderr
    assert not _kernel_files(Path(proc.stdout.splitlines()[1]))
    again = _run(root, tmp_path)
    assert again.stderr.startswith(_cache.COMPILING) and again.stdout.splitlines()[2] == proc.stdout.splitlines()[2]


@needs_numba
@pytest.mark.slow
def test_main_job_on_a_truncated_cache(tmp_path):
    """The issue's case: the main job on an installation whose kernel cache was truncated
    (every file cut to half) runs, with one line, and writes the same result as before."""
    root = _tree(tmp_path)
    job = (
        "import sys\nimport tunnel\nprint(tunnel.__file__)\n"
        "from tunnel.cli import app\n"
        f"sys.argv = ['tunnel', 'roll-osc', {BASIC!r}, '--no-png', '--out', 'out.h5']\n"
        "try:\n    app()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
    )
    first = _run(root, tmp_path, job)
    where = next((root / "tunnel" / "aero" / "kernels" / "__pycache__").glob("numba-*"))
    for path in _kernel_files(where):
        data = path.read_bytes()
        path.write_bytes(data[: len(data) // 2])
    again = _run(root, tmp_path, job)
    notes = [l for l in again.stderr.splitlines() if "kernel" in l]
    assert len(notes) == 1 and "damaged" in notes[0], again.stderr
    assert again.stdout == first.stdout  # the same table, to the digits printed


#: A kernel compiled beside the run (`kernels.compile_beside`; not with {beside} False): {fail}
#: makes the child fail.
BESIDE = """
import threading
import numpy as np
import numba
import tunnel
from tunnel.aero import kernels
from tunnel.aero.kernels import _compiled
print(tunnel.__file__)
print(numba.config.CACHE_DIR)
d = _compiled.section_eval
rows = np.arange(8 * 15, dtype=float).reshape(8, 15)
args = (rows, 4, 0.1, np.zeros(2, dtype=np.int64), np.array([0.05, -0.2]))
stop = threading.Event()
other = threading.Thread(target=stop.wait)
other.start()
busy = kernels.compile_beside(d, args)  # another thread runs: no fork
stop.set()
other.join()
def boom(signature):
    raise RuntimeError("the child fails")
if {fail}:
    d.compile = boom  # the forked child inherits it
started = kernels.compile_beside(d, args) if {beside} else True
twice = kernels.compile_beside(d, args)  # a child is compiling it already
if {fail}:
    del d.compile
kernels.await_compiled(d)
out = d(*args)
print(busy, started, twice, sum(d.stats.cache_hits.values()), sum(d.stats.cache_misses.values()))
print([list(x) for x in out])
print(kernels.compile_beside(d, args))  # compiled in this process now: nothing to do
"""


@needs_numba
@pytest.mark.parametrize("fail", [False, True])
def test_kernel_compiled_beside_the_run(tmp_path, fail):
    """A first run compiles the Newton in a forked child while it computes the induction
    (`kernels.compile_beside`, `await_compiled`).  The child's kernel is loaded from the cache
    (a hit, no compilation in the run's process, no notice from the child); a child that fails
    leaves the kernel to the first call, which compiles it with the first-run notice and the
    same values; no child is forked while another thread runs, nor for a kernel already being
    compiled or compiled."""
    root = _tree(tmp_path)
    proc = _run(root, tmp_path, BESIDE.format(fail=fail, beside=True))
    flags = proc.stdout.splitlines()[2].split()
    assert flags[:3] == ["False", "True", "False"], proc.stdout
    assert proc.stdout.splitlines()[4] == "False"
    if fail:
        assert flags[3:] == ["0", "1"], proc.stdout  # compiled by the run's process
        assert proc.stderr.startswith(_cache.COMPILING) and len(proc.stderr.splitlines()) == 1, proc.stderr
    else:
        assert flags[3:] == ["1", "0"], proc.stdout  # loaded from the child's cache
        assert proc.stderr == "", proc.stderr
    # the values: those of a run that compiled the kernel in its own process
    plain = _run(_tree(tmp_path / "plain"), tmp_path / "plain", BESIDE.format(fail=False, beside=False))
    assert plain.stdout.splitlines()[3] == proc.stdout.splitlines()[3]


@needs_numba
@pytest.mark.slow
def test_first_run_loads_the_newton_its_child_compiled(tmp_path):
    """On a first run of a roll the Newton and the induction are compiled by children, not by
    the run's process: the run's `newton_batch_serial` and `step_induction` are cache hits and
    never misses (a miss would mean that a child compiled another signature than the run
    calls, and the run compiled the kernel again; a kernel the run's process compiles runs
    2.5-2.7x slower than one it loads, benchmarks/README.md section 28)."""
    root = _tree(tmp_path)
    job = (
        "import sys\nimport tunnel\nprint(tunnel.__file__)\n"
        "from tunnel.cli import app\n"
        f"sys.argv = ['tunnel', 'roll-osc', {BASIC!r}, '--alpha', '10', '--cycles', '2',"
        " '--steps-per-cycle', '8', '--no-png', '--out', 'out.h5']\n"
        "try:\n    app()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
        "from tunnel.aero.kernels import _compiled\n"
        "s = _compiled.newton_batch_serial.stats\n"
        "print('newton', sum(s.cache_hits.values()), sum(s.cache_misses.values()))\n"
        "s = _compiled.step_induction.stats\n"
        "print('induction', sum(s.cache_hits.values()), sum(s.cache_misses.values()))\n"
    )
    proc = _run(root, tmp_path, job)
    assert proc.stdout.splitlines()[-2:] == ["newton 1 0", "induction 1 0"], proc.stdout
    assert proc.stderr.count(_cache.COMPILING) == 1, proc.stderr  # the notice, once


def test_every_kernel_module_has_the_guarded_cache():
    """Every cached dispatcher of every kernel module (`tunnel/aero/kernels/_compiled_*.py`) has the
    guarded cache, so that a new kernel module cannot bring back the traceback on a damaged file."""
    import importlib

    numba = pytest.importorskip("numba")

    if kernels.compiled() is None:
        pytest.skip("the compiled kernels are off (TUNNEL_NUMBA=0)")
    here = Path(kernels.__file__).parent
    names = sorted(p.stem for p in here.glob("_compiled_*.py"))
    assert names, "no kernel modules found"
    unguarded = []
    for name in names:
        module = importlib.import_module(f"tunnel.aero.kernels.{name}")
        for key, value in vars(module).items():
            if isinstance(value, numba.core.registry.CPUDispatcher) and value._cache is not None:
                if type(value._cache).__name__ == "FunctionCache":
                    unguarded.append(f"{name}.{key}")
    assert not unguarded, f"kernels without the guarded cache: {unguarded}"


#: A cached kernel loaded in a fresh process while numba's registry refresh is watched, then a
#: signature the cache does not have (the table in Fortran order) compiled in the same process.
LOAD_WITHOUT_REFRESH = """
import numpy as np
import numba.core.base
import tunnel
from tunnel.aero.kernels import _compiled
calls = []
refresh = numba.core.base.BaseContext.refresh
numba.core.base.BaseContext.refresh = lambda self: calls.append(1) or refresh(self)
rows = np.arange(8 * 15, dtype=float).reshape(8, 15)
print(tunnel.__file__)
value = _compiled.section_at(rows, 4, 0.1, 0, 0.05)
print(len(calls), _compiled.section_at.stats.cache_hits.most_common(1)[0][1], value)
again = _compiled.section_at(np.asfortranarray(rows), 4, 0.1, 0, 0.05)
print(len(calls) > 0, again)
"""


@needs_numba
def test_a_cached_kernel_loads_without_numbas_refresh(tmp_path):
    """A kernel in the cache is loaded without numba's registry refresh (`_cache._load`: 0.25 s
    of CPU per process), from the cache (a cache hit), with the value it has when compiled; a
    signature that is not cached still compiles, numba's compiler refreshing the contexts
    itself.  Fails if numba's caching internals change (then numba's own load runs, and
    the refresh with it)."""
    root = _tree(tmp_path)
    compiled = _run(root, tmp_path).stdout.splitlines()[2]  # compiles and saves the kernel
    lines = _run(root, tmp_path, LOAD_WITHOUT_REFRESH).stdout.splitlines()
    refreshes, hits, value = lines[1].split(" ", 2)
    assert (refreshes, hits) == ("0", "1")
    assert value == compiled
    refreshed, again = lines[2].split(" ", 1)
    assert refreshed == "True" and again == compiled


#: The start of the scripts below: the package's path, then two kernels and their arguments (the
#: section lookup of 1-d angles and of (C, n) angles).
TWO_KERNELS = """
import sys
import numpy as np
import tunnel
from tunnel.aero import kernels
from tunnel.aero.kernels import _compiled
print(tunnel.__file__)
rows = np.arange(8 * 15, dtype=float).reshape(8, 15)
first, second = _compiled.section_eval, _compiled.section_eval_panels
a1 = (rows, 4, 0.1, np.zeros(2, dtype=np.int64), np.array([0.05, -0.2]))
a2 = (rows, 4, 0.1, np.zeros(2, dtype=np.int64), np.array([[0.05, -0.2]]))
"""

#: Two kernels compiled beside the run: the first by one child, the second (``also``) by another.
BESIDE_ALSO = (
    TWO_KERNELS
    + """
started = kernels.compile_beside(first, a1, also=((second, a2),))
pids = {kernels._BESIDE.get(kernels._kernel_name(d), (None,))[0] for d in (first, second)}
while not kernels.ready(second):  # the second child's kernel, asked for without waiting
    pass
kernels.await_compiled(first)
out1, out2 = first(*a1), second(*a2)
ok = started and kernels.ready(first) and kernels.ready(print)
print(ok, len(pids), [sum(d.stats.cache_hits.values()) for d in (first, second)],
      [sum(d.stats.cache_misses.values()) for d in (first, second)])
print("same values", bool(out2[4]) and all(np.array_equal(a, b[0]) for a, b in zip(out1, out2[:4])))
"""
)


@needs_numba
@pytest.mark.slow
def test_kernels_compiled_beside_by_two_children(tmp_path):
    """`compile_beside` with ``also``: the first kernel in one child, the others in a second
    (so that with the run's process two processors compile); each is awaited (`await_compiled`)
    or asked for (`ready`) on its own and loaded from the cache (hits, no miss), and the two
    give the same values at the same angles (the lookup of 1-d and of (C, n) angles)."""
    root = _tree(tmp_path)
    lines = _run(root, tmp_path, BESIDE_ALSO).stdout.splitlines()
    assert lines[1] == "True 2 [1, 1] [0, 0]", lines
    assert lines[2] == "same values True", lines


#: `compile_beside` of two kernels (one in each child), then the process ends at once, not
#: waiting for either; a second process then calls both.
BESIDE_EXIT = (
    TWO_KERNELS
    + """
if sys.argv[1] == "fork":
    print(kernels.compile_beside(first, a1, also=((second, a2),)), flush=True)
else:
    first(*a1), second(*a2)
    print([sum(d.stats.cache_hits.values()) for d in (first, second)],
          [sum(d.stats.cache_misses.values()) for d in (first, second)])
"""
)


def _with_argv(code: str, *argv: str) -> str:
    return f"import sys; sys.argv[1:] = {list(argv)!r}\n" + code


def _run_argv(root: Path, tmp_path: Path, code: str, *argv: str) -> subprocess.CompletedProcess:
    return _run(root, tmp_path, _with_argv(code, *argv))


@needs_numba
def test_a_run_that_ends_first_waits_for_its_compiling_children(tmp_path):
    """A process that ends while the children of `compile_beside` still compile waits for them
    at its exit, so that the next run finds every kernel it asked for in the cache (hits, no
    miss).  Without the wait the children die with it (`die_with`), and the next run compiles
    them itself, with the first-run notice again: a main job shorter than its second child's
    compile of the relaxation did exactly that."""
    root = _tree(tmp_path)
    forked = _run_argv(root, tmp_path, BESIDE_EXIT, "fork")
    assert forked.stdout.splitlines()[1] == "True", forked.stdout
    later = _run_argv(root, tmp_path, BESIDE_EXIT, "call")
    assert later.stdout.splitlines()[1] == "[1, 1] [0, 0]", later.stdout
    assert later.stderr == "", later.stderr  # nothing compiled, so no notice


@needs_numba
def test_ctrl_c_while_waiting_for_the_children_at_exit(tmp_path):
    """Ctrl-C while a process waits at its exit for the children of `compile_beside` stops them
    and ends the process without a traceback, with its own exit code (its work was done)."""
    import signal
    import time

    root = _tree(tmp_path)
    proc = subprocess.Popen(
        [sys.executable, "-c", _with_argv(BESIDE_EXIT, "fork")],
        cwd=tmp_path,
        env=_env(root, tmp_path),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None
    proc.stdout.readline()  # the package's path
    assert proc.stdout.readline().strip() == "True"  # forked: the process is now at (or near) its exit
    time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert proc.returncode == 0, (proc.returncode, err)


#: A command interrupted while a kernel compiles beside it (`tunnel.cli.exits.run_command`).
BESIDE_INTERRUPTED = (
    TWO_KERNELS
    + """
import os
import typer
from tunnel.cli.exits import run_command
started = kernels.compile_beside(first, a1)
pid = kernels._BESIDE[kernels._kernel_name(first)][0]
def interrupted():
    raise KeyboardInterrupt
try:
    run_command(interrupted)
except typer.Exit as exc:
    code = exc.exit_code
try:
    os.waitpid(pid, os.WNOHANG)
    reaped = False
except ChildProcessError:
    reaped = True
print(started, code, reaped, kernels.ready(first))
"""
)


@needs_numba
def test_an_interrupted_command_stops_its_compiling_children(tmp_path):
    """Ctrl-C in a command (`run_command`: one line, exit code 130) kills and reaps the children
    of `compile_beside` at once, so that the process does not wait for them at its exit; the
    next process compiles the kernel itself (a miss)."""
    root = _tree(tmp_path)
    proc = _run(root, tmp_path, BESIDE_INTERRUPTED)
    assert proc.stdout.splitlines()[1] == "True 130 True True", proc.stdout
    later = _run_argv(root, tmp_path, BESIDE_EXIT, "call")
    assert later.stdout.splitlines()[1] == "[0, 0] [1, 1]", later.stdout  # not saved: compiled here


#: `SMALL`, started at a signal: each process says it is ready, waits for the file ``go``, calls
#: the kernel, then prints its cache hits and misses of it.
AT_ONCE = """
import sys, time
from pathlib import Path
import numpy as np
import numba
import tunnel
from tunnel.aero.kernels import _compiled
print(tunnel.__file__)
Path(sys.argv[1] + ".ready").write_text("")
while not Path("go").exists():
    time.sleep(0.005)
rows = np.arange(8 * 15, dtype=float).reshape(8, 15)
print(_compiled.section_at(rows, 4, 0.1, 0, 0.05))
s = _compiled.section_at.stats
print(sum(s.cache_hits.values()), sum(s.cache_misses.values()))
"""


@needs_numba
def test_processes_compiling_at_once_compile_a_kernel_once(tmp_path):
    """Two processes of one installation that need the same kernel at the same moment on an
    empty cache (a campaign's workers, a test suite's, two commands of a user): one compiles it
    and the other waits for its lock (`_cache._compile_lock`), then loads what the first saved:
    one cache miss between the two, the same values.  Without the lock both miss (the compile
    takes far longer than the two processes' start apart)."""
    root = _tree(tmp_path)
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "TUNNEL_NUMBA")}
    env.update(PYTHONPATH=str(root), HOME=str(tmp_path / "home"), XDG_CACHE_HOME=str(tmp_path / "xdg"))
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", AT_ONCE, str(k)],
            cwd=tmp_path,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        for k in range(2)
    ]
    try:
        for k in range(2):
            while not (tmp_path / f"{k}.ready").exists():
                assert procs[k].poll() is None, procs[k].communicate()
        (tmp_path / "go").write_text("")
        outs = [p.communicate(timeout=600) for p in procs]
    finally:
        for p in procs:
            p.kill()
    for p, (_out, err) in zip(procs, outs):
        assert p.returncode == 0 and "Traceback" not in err, err
    values = [out.splitlines()[1] for out, _ in outs]
    counts = [tuple(int(x) for x in out.splitlines()[2].split()) for out, _ in outs]
    assert values[0] == values[1]
    assert sorted(counts) == [(0, 1), (1, 0)], counts  # one compiled (a miss), one loaded (a hit)


@pytest.mark.parametrize(
    "specimen,options",
    [
        ("basic_wing.toml", {}),
        ("yankee.toml", {}),
        ("basic_wing_tips.toml", {"stall_model": "spread"}),
        ("yankee.toml", {"stall_model": "spread", "separation": "memory"}),
    ],
)
def test_the_first_pass_asked_before_the_guesses_has_the_steps_types(monkeypatch, specimen, options):
    """A first run asks for the Newton's compile before the step's guesses
    (`tunnel.aero.influence.compile_first_pass_beside`), on zero arrays of the step's shapes.
    Their types must be those of the first pass the step then makes (`induce_fused`'s), or the
    child would compile a signature nobody calls and the run would compile the right one itself:
    compared by numba's own typing of each argument, of the Newton's and of the loads' kernel
    that the child compiles next (nothing is compiled).  The paper model on a wing and on the
    airplane (its fin's unpaired panels), the spread model, and the spread model with memory
    (whose first step, the impulsive start, makes the table's first pass)."""
    from tunnel.aero import influence
    from tunnel.aero import step as step_module
    from tunnel.aero.loads import panel_loads_arguments
    from tunnel.aero.options import SolverOptions
    from tunnel.io.toml import load_specimen
    from tunnel.rigs.runs import OscillationParameters, run_oscillation

    compiled = kernels.compiled()
    if compiled is None:
        pytest.skip("numba not available")
    calls = []
    monkeypatch.setattr(influence, "_compile_beside", lambda m, c, first, v, A: calls.append((m, first, v, A)))
    monkeypatch.setattr(kernels, "beside_idle", lambda dispatcher: False)
    monkeypatch.setattr(step_module, "compile_first_pass_beside", lambda model, cases: None)
    spec = load_specimen(ROOT / "specimens" / specimen)
    alphas = np.array([4.0, 18.0, 26.0])
    rig = OscillationParameters("roll-osc", alpha_deg=alphas, cycles=2, steps_per_cycle=8, discard_cycles=1)
    run_oscillation(spec, rig, SolverOptions(**options))
    assert calls, "the step made no first pass"
    model, real, v_real, A_real = calls[0]
    calls.clear()
    monkeypatch.undo()  # the early call itself, as a first run makes it
    monkeypatch.setattr(influence, "_compile_beside", lambda m, c, first, v, A: calls.append((m, first, v, A)))
    monkeypatch.setattr(kernels, "beside_idle", lambda dispatcher: False)
    influence.compile_first_pass_beside(model, len(alphas))
    (_, early, v_early, A_early) = calls[0]

    def types(dispatcher, args):
        return [dispatcher.typeof_pyval(x) for x in args]

    newton = compiled.newton_batch_serial
    assert len(early) == len(real)
    assert types(newton, early) == types(newton, real)
    n = model.lattice.n_panels
    loads = compiled.panel_loads
    assert types(loads, panel_loads_arguments(model, v_early[:, n:], A_early[:, n:])) == types(
        loads, panel_loads_arguments(model, v_real[:, n:], A_real[:, n:])
    )


@needs_numba
@pytest.mark.parametrize("collecting", [True, False])
def test_the_kernels_import_pauses_the_collector_and_restores_it(tmp_path, collecting):
    """numba's import (`kernels.compiled`, the first call) runs without a collection, and the
    collector is then on again only if it was on: the import builds some 40 000 long-lived
    objects, which the default thresholds walk over and over while they are built (the
    import without the pause: 109 collections, one of them full)."""
    code = f"""
import gc
import tunnel
print(tunnel.__file__)
{"" if collecting else "gc.disable()"}
from tunnel.aero import kernels
collections = []
gc.callbacks.append(lambda phase, info: collections.append(info["generation"]) if phase == "start" else None)
assert kernels.compiled() is not None
print(gc.isenabled(), collections)
"""
    proc = _run(_tree(tmp_path), tmp_path, code)
    enabled, collections = proc.stdout.splitlines()[1].split(" ", 1)
    assert enabled == str(collecting)
    # at most the one collection that the collector's return lets run, over what the import built
    assert len(eval(collections)) <= (1 if collecting else 0), collections

"""The induction kernels' entry points: compiled (numba) when available, numpy otherwise.

``ring_field(points (C, P, 3), corners (C, R, 4, 3), core (R,)) -> (C, P, R, 3)``
    Unit-strength ring velocities, equal to `tunnel.aero.induction.ring_velocity`.
``wake_velocity_sum(points (C, P, 3), corners (C, K, n, 4, 3), strength (C, K, n),
core (n,), pairs (n_pairs, 2), singles (m,)) -> (C, P, 3)``
    Velocity of the known wake, in the summation order of the numpy path:
    per ring (v01 + v23) + (v12 + v30) times its strength; per row the mirror
    pairs first, ``w[left] + w[right]``, those pair sums accumulated in pair
    order, then the others in order; rows accumulated in order onto zero.

The compiled kernels live in `tunnel.aero.kernels._compiled` (module-level functions, so
numba's on-disk cache holds between processes).  They repeat every
floating-point operation of `tunnel.aero.induction.segment_velocity` in the same
order and association (``fastmath`` off: no reassociation, no contraction),
so the values are numpy's bits, and the mirror symmetry carries over.

`tunnel.aero.step.step` itself calls two compiled functions per step on the
compiled path (`tunnel.aero.kernels._compiled.step_induction`: the geometry, both induction
sums and the rotation to body axes, with the values of the kernels above; then the first
Newton pass, `newton_batch_serial`); above a work threshold (`parallel_worth`) each call is
shared among threads by cases or points (`in_threads`), the results being the same.

`compiled()` decides once per process: the compiled module, or None when
numba is missing or ``TUNNEL_NUMBA=0`` (the numpy reference path).

On a first run (the kernels not in the cache) the fused step compiles the induction and the
Newton in forked children (`compile_beside`, `await_compiled`): the two largest kernels on
the two processors, the same kernels and the same values.  The run's process loads both from
the cache, since a kernel it compiled itself would run 2.5-2.7x slower (benchmarks/README.md
section 28).
"""

from __future__ import annotations

import gc
import importlib.util
import os
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from tunnel.aero.induction import mirror_sum, ring_velocity

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.sections.tables import SectionSet

#: numba importable (checked without importing it).
AVAILABLE: bool = importlib.util.find_spec("numba") is not None

_MODULE: Any = None  # the compiled module, False (none), or None (not decided yet)


def compiled() -> Any:
    """`tunnel.aero.kernels._compiled`, or None (no numba, or ``TUNNEL_NUMBA=0``)."""
    global _MODULE
    if _MODULE is None:
        _MODULE = False
        if AVAILABLE and os.environ.get("TUNNEL_NUMBA", "1") != "0":
            # numba's import builds some 40 000 objects that live to the end: the collector,
            # paused until they are built, walks them once afterwards instead of at every
            # collection during the import (its state restored as it was)
            collecting = gc.isenabled()
            gc.disable()
            try:
                from tunnel.aero.kernels import _compiled

                _MODULE = _compiled
            except ImportError:
                _MODULE = False
            finally:
                if collecting:
                    gc.enable()
    return (_MODULE or None) if AVAILABLE else None


def transient_kernels() -> Any:
    """`tunnel.aero.kernels._compiled_transient` (the transient branch rule's compiled
    pseudo-steps), imported at the first call, or None where `compiled` is None.  Only the
    transient rule asks for it, so the default path neither imports nor compiles it."""
    if compiled() is None:
        return None
    from tunnel.aero.kernels import _compiled_transient

    return _compiled_transient


#: Work below which a compiled batch runs in one thread: handing half a step to another
#: thread costs tens of microseconds, more than it saves on a small step.  Step:
#: (cases x points x ring rows x panels) ring evaluations, with fewer than
#: STEP_PARALLEL_CASES cases (threads then share the points of a case, which
#: paid only on large problems on the project's machine) STEP_PARALLEL_WORK_FEW;
#: Newton: cases x (2n)^3.
STEP_PARALLEL_WORK = 20_000
STEP_PARALLEL_CASES = 4
STEP_PARALLEL_WORK_FEW = 4_000_000
NEWTON_PARALLEL_WORK = 200_000


def threads() -> int:
    """The threads a compiled step is shared among: numba's configured count
    (``NUMBA_NUM_THREADS``, by default the processor count), without starting numba's own
    thread pool (the kernels are serial; `in_threads` runs them)."""
    import numba

    return max(1, int(numba.config.NUMBA_NUM_THREADS))


def parallel_worth(work: int, threshold: int) -> bool:
    """Whether a compiled call of this much work is shared among threads (`in_threads`; the
    results are the same either way: every case and point writes only its own output)."""
    return work >= threshold and threads() > 1


_POOL: dict[int, Any] = {}  # process id -> its thread pool (a forked process makes its own)


def in_threads(tasks: list[Callable[[], Any]]) -> list[Any]:
    """Run the calls ``tasks`` at once, the first in this thread and the others in a thread pool
    of this process, and return their results in order, once all have finished.

    Meant for compiled kernels that release the GIL, each call writing only its own rows of
    the arrays they share.  An exception of any call is raised (the first in order) after
    every call has ended, so no call is still writing when the caller sees it."""
    if len(tasks) == 1:
        return [tasks[0]()]
    from concurrent.futures import ThreadPoolExecutor

    pool = _POOL.get(os.getpid())
    if pool is None:
        _POOL.clear()  # a forked process has its parent's pool object, but not its threads
        pool = _POOL[os.getpid()] = ThreadPoolExecutor(
            max_workers=max(1, threads() - 1), thread_name_prefix="tunnel-kernel"
        )
    futures = [pool.submit(task) for task in tasks[1:]]
    outcomes: list[tuple[bool, Any]] = []
    try:
        outcomes.append((True, tasks[0]()))
    except BaseException as exc:  # noqa: BLE001 - raised below, once the other calls have ended
        outcomes.append((False, exc))
    for future in futures:
        try:
            outcomes.append((True, future.result()))
        except BaseException as exc:  # noqa: BLE001
            outcomes.append((False, exc))
    for ok, value in outcomes:
        if not ok:
            raise value
    return [value for _, value in outcomes]


def shares(count: int, parts: int) -> list[np.ndarray]:
    """Indices 0 .. count-1 dealt to ``parts`` threads in turn (part t: t, t + parts, ...), so
    that neighbouring cases, which carry alike work, go to different threads."""
    return [np.arange(t, count, parts, dtype=np.int64) for t in range(min(parts, count))]


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def _i64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.int64)


# ---------------------------------------------------------------------------- numpy reference path


def ring_field_numpy(points: np.ndarray, corners: np.ndarray, core: np.ndarray) -> np.ndarray:
    """The numpy path of `ring_field` (`tunnel.aero.induction.ring_velocity`)."""
    return ring_velocity(np.asarray(points, float), np.asarray(corners, float), np.asarray(core, float))


def wake_velocity_sum_numpy(
    points: np.ndarray,
    corners: np.ndarray,
    strength: np.ndarray,
    core: np.ndarray,
    pairs: np.ndarray,
    singles: np.ndarray,
    chunk_rows: int = 64,
) -> np.ndarray:
    """The numpy path of `wake_velocity_sum` (what `tunnel.aero.influence.wake_velocity` does)."""
    points = np.asarray(points, float)
    corners = np.asarray(corners, float)
    C, P = points.shape[:2]
    K, n = corners.shape[1:3]
    core = np.asarray(core, float)
    pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
    singles = np.asarray(singles, dtype=int)
    total = np.zeros((C, P, 3))
    for k0 in range(0, K, chunk_rows):
        sub = corners[:, k0 : k0 + chunk_rows]
        r = sub.shape[1]
        rc = np.broadcast_to(core, (r, n)).reshape(r * n)
        v = ring_velocity(points, sub.reshape(C, r * n, 4, 3), rc).reshape(C, P, r, n, 3)
        w = v * strength[:, None, k0 : k0 + chunk_rows, :, None]
        per_row = mirror_sum(w, 3, pairs, singles)
        for i in range(r):
            total = total + per_row[:, :, i]
    return total


# ---------------------------------------------------------------------------- public API


def ring_field(points: np.ndarray, corners: np.ndarray, core: np.ndarray) -> np.ndarray:
    """Unit-strength velocities of rings at points.

    Parameters
    ----------
    points : ndarray, shape (C, P, 3)
        Field points per case [length].
    corners : ndarray, shape (C, R, 4, 3)
        Ring corners c0..c3 [length], circulation right-handed about c0->c1->c2->c3.
    core : ndarray, shape (R,)
        Core radius of each ring [length].

    Returns
    -------
    ndarray, shape (C, P, R, 3)
        Induced velocity per unit circulation [1/length]; bitwise equal to
        ``tunnel.aero.induction.ring_velocity(points, corners, core)``.
    """
    mod = compiled()
    if mod is None:
        return ring_field_numpy(points, corners, core)
    f = mod.ring_field
    corners = _f64(corners)
    core = _f64(np.broadcast_to(np.asarray(core, float), corners.shape[1:2]))
    return f(_f64(points), corners, core)


def wake_velocity_sum(
    points: np.ndarray,
    corners: np.ndarray,
    strength: np.ndarray,
    core: np.ndarray,
    pairs: np.ndarray,
    singles: np.ndarray,
) -> np.ndarray:
    """Velocity induced at points by wake rings of known strength.

    Parameters
    ----------
    points : ndarray, shape (C, P, 3)
        Field points per case [length].
    corners : ndarray, shape (C, K, n, 4, 3)
        Ring corners, K rows of n rings [length].
    strength : ndarray, shape (C, K, n)
        Ring circulations [length^2/time].
    core : ndarray, shape (n,)
        Core radius of the rings of each panel [length].
    pairs : ndarray, shape (n_pairs, 2) int
        (left, right) mirror pairs of panels, summed first.
    singles : ndarray, shape (m,) int
        Remaining panels, summed after the pairs.

    Returns
    -------
    ndarray, shape (C, P, 3)
        Induced velocity [length/time], bitwise equal to the numpy path
        (`wake_velocity_sum_numpy`, i.e. `tunnel.aero.influence.wake_velocity`).
    """
    mod = compiled()
    if mod is None:
        return wake_velocity_sum_numpy(points, corners, strength, core, pairs, singles)
    f = mod.wake_velocity_sum
    corners = _f64(corners)
    core = _f64(np.broadcast_to(np.asarray(core, float), corners.shape[2:3]))
    return f(_f64(points), corners, _f64(strength), core, _i64(np.asarray(pairs).reshape(-1, 2)), _i64(singles))


def warm_up() -> float:
    """Compile (or load from cache) both kernels on a tiny problem; returns seconds taken."""
    import time

    t0 = time.perf_counter()
    if compiled() is not None:
        pts = np.zeros((1, 1, 3))
        cor = np.ones((1, 1, 2, 4, 3)) * np.arange(4)[None, None, None, :, None]
        ring_field(pts, cor[:, 0], np.ones(2))
        wake_velocity_sum(pts, cor, np.ones((1, 1, 2)), np.ones(2), np.array([[0, 1]]), np.zeros(0, int))
    return time.perf_counter() - t0


def rotate_back(R: np.ndarray, vec: np.ndarray) -> np.ndarray:
    """R^T v for R (C, 3, 3) and vec (C, M, 3): `tunnel.frames.rotate_back`, compiled when
    available (the same operations in the same order: the same bits)."""
    mod = compiled()
    if mod is None or vec.ndim != 3:
        from tunnel.frames import rotate_back as rotate_back_numpy

        return rotate_back_numpy(R, vec)
    return mod.rotate_back(_f64(R), _f64(vec))


def section_evaluate(sections: SectionSet, index: np.ndarray, alpha: np.ndarray) -> tuple:
    """`SectionSet.evaluate` (cl, dcl/dalpha, cd, cm), compiled when available.

    The compiled loop repeats the same operations (the same bits); non-finite
    angles take the numpy path, which returns NaN for them.
    """
    mod = compiled()
    alpha = np.asarray(alpha, dtype=float)
    if mod is None:
        return sections.evaluate(index, alpha)
    from tunnel.sections.tables import TABLE_POINTS, TABLE_STEP

    index = np.asarray(index)
    if (
        alpha.ndim == 2
        and index.ndim == 1
        and index.dtype == np.int64
        and alpha.shape[1] == index.shape[0]
        and alpha.flags.c_contiguous
    ):
        # the usual call, angles (C, n) of the panels' sections: no broadcasting or copies
        out = mod.section_eval_panels(sections.rows, TABLE_POINTS, TABLE_STEP, index, alpha)
        if out[4]:
            return out[:4]
        return sections.evaluate(index, alpha)  # non-finite angles (NaN where they are), or a bad index
    if not np.all(np.isfinite(alpha)):
        return sections.evaluate(index, alpha)
    a, i = np.broadcast_arrays(alpha, index)
    out = mod.section_eval(
        sections.rows, TABLE_POINTS, TABLE_STEP, np.array(i, dtype=np.int64).ravel(), np.array(a, dtype=float).ravel()
    )
    return tuple(x.reshape(a.shape) for x in out)


def kirchhoff_static(
    sections: SectionSet,
    alpha_0: np.ndarray,
    cl_alpha: np.ndarray,
    attached_tol: float,
    index: np.ndarray,
    alpha: np.ndarray,
) -> tuple | None:
    """The six arrays of `tunnel.aero.dynamic_stall.KirchhoffSections.static` (f, df, cl, dcl,
    delta, ddelta, each of the broadcast shape) from the compiled loop, which repeats its
    operations (the same bits), or None where the numpy path is to be taken: no compiled
    module, 0-d or empty input, non-finite angles, or an index that is not a valid
    integer section index (the numpy path then returns NaN or raises as it does)."""
    mod = compiled()
    if mod is None:
        return None
    index = np.asarray(index)
    alpha = np.asarray(alpha, dtype=float)
    a, i = np.broadcast_arrays(alpha, index)
    if (
        not a.ndim
        or not a.size
        or i.dtype.kind not in "iu"
        or i.min() < 0
        or i.max() >= len(sections)
        or not np.all(np.isfinite(a))
    ):
        return None
    from tunnel.sections.tables import TABLE_POINTS, TABLE_STEP

    out = mod.kirchhoff_static(
        sections.rows,
        TABLE_POINTS,
        TABLE_STEP,
        np.array(i, dtype=np.int64).ravel(),
        np.array(a, dtype=float).ravel(),
        alpha_0,
        cl_alpha,
        attached_tol,
    )
    return tuple(x.reshape(a.shape) for x in out)


# ---------------------------------------------------------------------------- compiling beside the run
# On a first run numba compiles the step's induction and then, at the first Newton pass, the
# Newton iteration, one after the other in one process (numba's compiler lock is per process).
# The fused step knows the Newton's argument types before its induction, so it forks a child
# that compiles the Newton into the on-disk cache while this process compiles and runs the
# induction; the first Newton pass waits for the child and loads the kernel from the cache.
# The process waits at its exit for the children still compiling (`_finish_at_exit`), so that a
# first run leaves in the cache every kernel it asked for; an interrupted run stops them
# (`stop_compiling`).

#: Seconds the first Newton pass waits for the child compiling it before it stops the child and
#: compiles the kernel itself (a safety net: the child is not expected to hang).
BESIDE_TIMEOUT = 600.0

_BESIDE: dict[str, tuple[int, Any, tuple]] = {}  # kernel name -> (child's pid, kernel, signature)
_EXITED: set[int] = set()  # the compiling children reaped
_LOOKED: set[tuple[int, str]] = set()  # (process id, kernel name): asked once per process
_AT_EXIT: set[int] = set()  # the processes that wait for their children at exit


def _kernel_name(dispatcher: Any) -> str:
    # the kernels' names are unique across their modules (a plain function: its own name)
    return getattr(dispatcher, "py_func", dispatcher).__qualname__


def _needs_compiling(dispatcher: Any, signature: tuple) -> bool:
    """Whether ``dispatcher`` has ``signature`` neither in this process nor in its on-disk cache."""
    if signature in dispatcher.overloads:
        return False
    cache = getattr(dispatcher, "_cache", None)
    if cache is None or not hasattr(cache, "_cache_file"):
        return False  # no on-disk cache: a child's work would be lost
    codegen = dispatcher.targetctx.codegen()
    return cache._index_key(signature, codegen) not in cache._cache_file._load_index()


def beside_asked(dispatcher: Any) -> bool:
    """Whether `compile_beside` has been asked about ``dispatcher`` in this process (then it
    returns False at once: a caller can skip building its arguments)."""
    name = _kernel_name(dispatcher)
    return (os.getpid(), name) in _LOOKED or name in _BESIDE


def beside_idle(dispatcher: Any) -> bool:
    """Whether `compile_beside` would return False at once for ``dispatcher`` now, so that a
    caller can skip building its arguments: it has been asked (`beside_asked`), or another
    thread runs (it is asked again at a call when none does).  A process that always runs
    other threads (a notebook's kernel, a campaign's worker) then builds no arguments at
    every step."""
    import threading

    return beside_asked(dispatcher) or threading.active_count() != 1


def compile_beside(dispatcher: Any, args: tuple, also: tuple = ()) -> bool:
    """Compile the kernel ``dispatcher`` for the types of ``args`` in a forked child process,
    which saves it in the on-disk cache, while this process goes on; `await_compiled` waits for
    the child before the kernel's first call, which then loads it from the cache.  ``also``:
    further (kernel, args) pairs a second child compiles, in order, each on its own
    (`await_compiled` waits until that kernel is in the cache, `ready` asks without waiting):
    on a first run the run's process, the kernel's child and that one keep two processors busy.

    Only where it is safe and can pay: Linux, two or more processors, this process running one
    thread (a fork copies no other thread, nor a lock another thread holds), the kernel in
    neither this process nor the cache.  Asked once per process and kernel (the first call
    of a run; the types of the arguments cost about 100 us, every step): later calls return
    False at once.  Anything that goes wrong (no fork, a failed or killed child) leaves the
    kernel to be compiled at its first call, as without this.

    Returns
    -------
    bool
        Whether a child was started.
    """
    import sys
    import threading

    if beside_asked(dispatcher):
        return False
    if threading.active_count() != 1:
        return False  # asked again at the next call (this check costs a microsecond)
    jobs = []
    for d, a in ((dispatcher, args), *also):
        if beside_asked(d):
            continue
        _LOOKED.add((os.getpid(), _kernel_name(d)))
        if not sys.platform.startswith("linux") or (os.cpu_count() or 1) < 2:
            continue
        try:
            signature = tuple(d.typeof_pyval(x) for x in a)
            if _needs_compiling(d, signature):
                jobs.append((d, signature))
        except Exception:  # noqa: BLE001 - numba's cache internals moved: compile at the first call
            continue
    if not jobs or jobs[0][0] is not dispatcher:
        return False
    sys.stdout.flush()
    sys.stderr.flush()
    started = False
    # the kernel in one child, the others in a second at a lower priority: they have numpy
    # code with the same bits (`ready`), so they take the processors only when they are idle
    for group, nice in (([jobs[0]], 0), (jobs[1:], 10)):
        if group and _fork_compiling(group, nice):
            started = True
    return started


def _fork_compiling(jobs: list, nice: int = 0) -> bool:
    """Fork a child that compiles the (kernel, signature) pairs ``jobs`` in order into the cache,
    at ``nice`` (`os.nice`); each kernel is then awaited or asked for on its own."""
    parent = os.getpid()
    try:
        pid = os.fork()
    except OSError:
        return False
    if pid == 0:  # the child: compile, save, leave without running the parent's exit handlers
        code = 0
        try:
            die_with(parent)
            if nice:
                os.nice(nice)
            from tunnel.aero.kernels import _cache

            _cache.note_announced()  # the parent says what is happening
            for d, signature in jobs:
                try:
                    d.compile(signature)
                except Exception:  # noqa: BLE001 - the parent compiles this kernel itself
                    code = 1
        except BaseException:  # noqa: BLE001 - the parent compiles the kernels itself
            code = 1
        finally:
            os._exit(code)
    for d, signature in jobs:
        _BESIDE[_kernel_name(d)] = (pid, d, signature)
    if parent not in _AT_EXIT:
        import atexit

        _AT_EXIT.add(parent)
        atexit.register(_finish_at_exit, parent)
    return True


def _finish_at_exit(owner: int) -> None:
    """At the exit of the process that forked them, wait for the children of `compile_beside`
    still compiling (`await_every_compiled`), so that a first run leaves every kernel it
    asked for in the cache.  Without it, a run shorter than the second child's compile kills
    that child (`die_with`) and the next run compiles the rest itself, with the first-run
    notice again.  A Ctrl-C here stops the children (the next run compiles what they had not
    saved) and exits without a traceback: the run's own outputs are already written."""
    if os.getpid() != owner:
        return  # a forked child of the owner (a figure or campaign process): not its children
    try:
        await_every_compiled()
    except BaseException:  # noqa: BLE001 - Ctrl-C while waiting: the children are stopped
        stop_compiling()


def stop_compiling() -> None:
    """Kill and reap every child of `compile_beside` still compiling: a run interrupted by the
    user does not wait for them at its exit (`_finish_at_exit`).  The next run compiles what
    they had not saved (a kernel's index is written after its data, so nothing half-saved is
    read)."""
    for name, (pid, _, _) in list(_BESIDE.items()):
        _BESIDE.pop(name, None)
        _stop(pid)


def _stop(pid: int) -> None:
    """Kill and reap the compiling child ``pid`` (once: several kernels may share a child)."""
    if pid in _EXITED:
        return
    try:
        os.kill(pid, 9)
        os.waitpid(pid, 0)
    except OSError:  # gone already, or reaped elsewhere
        pass
    _EXITED.add(pid)


def _saved(dispatcher: Any, signature: tuple) -> bool:
    """Whether the child has saved ``dispatcher``'s ``signature`` in the cache (its index is
    written after its data, and replaced whole)."""
    try:
        return not _needs_compiling(dispatcher, signature)
    except Exception:  # noqa: BLE001 - unreadable now: not yet
        return False


def ready(dispatcher: Any) -> bool:
    """Whether ``dispatcher`` can be called without waiting: no child of `compile_beside` is
    compiling it, or its child has saved it (or exited).  For kernels whose numpy code gives
    the same bits (the loads, the relaxation): a first run takes the numpy path until the child
    is done, instead of waiting for it."""
    name = _kernel_name(dispatcher)
    entry = _BESIDE.get(name)
    if entry is None:
        return True
    pid, _, signature = entry
    if _exited(pid) or _saved(dispatcher, signature):
        _BESIDE.pop(name, None)
        return True
    return False


def _exited(pid: int) -> bool:
    """Whether the compiling child ``pid`` has exited (reaped here, once)."""
    if pid not in _EXITED:
        try:
            done, _ = os.waitpid(pid, os.WNOHANG)
        except ChildProcessError:  # reaped elsewhere
            done = pid
        if done:
            _EXITED.add(pid)
    return pid in _EXITED


def await_compiled(dispatcher: Any, timeout: float | None = None) -> None:
    """Wait for the child that `compile_beside` started for ``dispatcher``, if any (at most
    ``timeout`` seconds, `BESIDE_TIMEOUT` by default: then the child is killed, and the kernel's
    first call compiles it).  Returns at once when there is none."""
    import time

    entry = _BESIDE.pop(_kernel_name(dispatcher), None)
    if entry is None:
        return
    pid, _, signature = entry
    deadline = time.monotonic() + (BESIDE_TIMEOUT if timeout is None else timeout)
    try:
        while True:
            if _exited(pid) or _saved(dispatcher, signature):
                return
            if time.monotonic() > deadline:
                _stop(pid)
                return
            time.sleep(0.02)
    except ProcessLookupError:  # gone already: nothing to wait for
        return
    except BaseException:
        _stop(pid)  # Ctrl-C or an error while waiting: stop the child before going on
        raise


def await_every_compiled(timeout: float | None = None) -> None:
    """`await_compiled` for every kernel a child of `compile_beside` is compiling (a benchmark's
    warm-up, so that its measured run takes none of their numpy code)."""
    for _, dispatcher, _ in list(_BESIDE.values()):
        await_compiled(dispatcher, timeout)


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def die_with(parent: int) -> bool:
    """In a child of ``parent``: ask the kernel to SIGKILL this process when the parent dies
    (Linux ``prctl(PR_SET_PDEATHSIG)``, through ctypes), and exit now if the parent has already
    died (before the request took effect).  The one definition for every child the product
    forks or spawns: the Newton's compiling child here (`compile_beside`), the figure processes
    (`tunnel.plots.workers`), the local campaign workers (`tunnel.campaign.batch`).

    Returns
    -------
    bool
        Whether the kernel took the request (False elsewhere or when the call failed: then the
        caller watches the parent itself, or relies on a broken pipe)."""
    import signal
    import sys

    armed = False
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            armed = ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
        except (OSError, AttributeError):
            armed = False
    if os.getppid() != parent:
        os._exit(1)
    return armed


def compile_notice() -> str:
    """The first-run notice's one line, the same wherever it is said
    (`tunnel.aero.kernels._cache.compile_notice`)."""
    from tunnel.aero.kernels import _cache

    return _cache.compile_notice()


def cached() -> bool:
    """Whether numba's cache holds the step's induction kernel of this installation
    (`tunnel.aero.kernels._compiled_step.step_induction`), where numba itself looks for it
    (`tunnel.aero.kernels._cache.choose_directory`).

    A caller that gets False is expected to tell the user that the kernels compile; the
    kernels' own notice (printed when numba is about to compile one,
    `tunnel.aero.kernels._cache.announce_compile`) then stays quiet in this process."""
    if compiled() is None:
        return True  # numpy path: nothing to compile
    from tunnel.aero.kernels import _cache, _compiled

    try:
        found = os.path.exists(_compiled.step_induction._cache._cache_file._index_path)
    except AttributeError:  # caching off (a numba without it): nothing is kept
        found = False
    if not found:
        _cache.note_announced()
    return found

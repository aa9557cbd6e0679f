"""Campaigns run: the tasks of a campaign on many workers, with the skip rule.

No command-line code here; `tunnel.cli.batch` adds ``tunnel batch``.  The
campaign file, its validation and its expansion into `Task` objects are
`tunnel.campaign.plan` (`load_campaign`, `plan`); the report page is
`tunnel.campaign.index_page.write_index`.  `execute` runs the tasks:

* locally (default) on a `concurrent.futures.ProcessPoolExecutor` of N
  processes.  A `dask.distributed.LocalCluster` takes about 5 s to start on
  the reference machine against about 0.3 s for a process pool, which is the
  run time of a small task; a worker that dies (BrokenProcessPool) makes the
  pool be rebuilt and the tasks that were in flight be resubmitted, at most
  ``retries`` more times each;
* on a Dask cluster given ``scheduler="tcp://host:port"`` through
  ``distributed.Client(address)``, each task submitted with
  ``retries=retries`` (a worker killed mid-task is rescheduled by Dask).
  A task whose client is gone (``tunnel batch`` killed or interrupted) is
  stopped between two solver steps, its output left as before
  (`run_task_on_dask`): Dask itself lets a running task finish.

Skip rule: a task whose output file exists and whose ``/rig`` attribute
``campaign_task_id`` equals the task's id (`tunnel.campaign.plan.task_id`) is not
run again; change the specimen, its tables, the parameters, the solver
options or the code and the task reruns.  A task's result file and figures
are one output transaction (`tunnel.io.transaction.write_result`, the
result's lock held from before the run), so an interrupted task leaves the
old set or the new one, never a file that looks finished beside figures of
another run.  `execute` locks the output directory (`DirectoryLock`): a
second campaign writing into it is refused.  Local workers die with the
process that started them (`_worker_init`).

A task that fails (bad specimen, solver error, ``strict`` with unconverged
steps) is reported with its one-line message; the others continue.
"""

from __future__ import annotations

import os
import time
import traceback
from collections.abc import Callable
from pathlib import Path

import tunnel
from tunnel.campaign.plan import Campaign, Task, TaskResult, plan, task_outputs
from tunnel.io.toml import InputError

__all__ = ["run_task", "stored_task_id", "check_done", "execute"]

# --------------------------------------------------------------------------- running one task


def stored_task_id(path: str | os.PathLike) -> str | None:
    """The ``campaign_task_id`` in a result file's /rig attrs (None if absent or unreadable)."""
    import h5py

    try:
        with h5py.File(path, "r") as f:
            value = f["rig"].attrs.get("campaign_task_id")
    except (OSError, KeyError, ValueError):
        return None
    if value is None:
        return None
    return value.decode() if isinstance(value, bytes) else str(value)


def _unconverged_cases(path) -> int:
    import h5py

    with h5py.File(path, "r") as f:
        return sum(1 for g in f["cases"].values() if not bool(g.attrs.get("converged", True)))


def check_done(task: Task) -> TaskResult | None:
    """A "skipped" (or, for strict runs with unconverged cases, "failed") result if the task's
    output exists with the same task id; None if the task must run."""
    if not Path(task.out).is_file() or stored_task_id(task.out) != task.id:
        return None
    msg = "unchanged inputs, result kept"
    status = "skipped"
    try:
        bad = _unconverged_cases(task.out)
    except (OSError, KeyError):
        return None
    if bad and task.strict:
        status, msg = "failed", f"strict: {bad} case(s) did not converge (existing result)"
    elif bad:
        msg += f"; {bad} case(s) did not converge"
    return TaskResult(task.id, task.name, status, 0.0, msg, task_outputs(task), 0)


def run_task(task: Task, progress=None) -> TaskResult:
    """Load the specimen, run the rig, write the HDF5 (atomically) and the PNGs.

    Never raises for a problem of the task's inputs or of the solver: those
    come back as ``status="failed"`` with a one-line message.  (A worker that
    dies is the executor's business: it retries.)  ``progress(done, total)`` is
    called after every solver step; what it raises outside `Exception` (a
    `TaskCancelled`) stops the run, its output left as before.
    """
    t0 = time.perf_counter()
    try:
        return _run_task(task, t0, progress)
    except InputError as exc:
        return TaskResult(task.id, task.name, "failed", time.perf_counter() - t0, str(exc))
    except Exception as exc:  # noqa: BLE001 - one failing run must not stop the campaign
        where = traceback.extract_tb(exc.__traceback__)[-1]
        msg = f"{type(exc).__name__}: {exc} ({Path(where.filename).name}:{where.lineno})"
        return TaskResult(task.id, task.name, "failed", time.perf_counter() - t0, " ".join(msg.split()))


def _run_task(task: Task, t0: float, progress=None) -> TaskResult:
    from tunnel.io.transaction import OutputBusy, Transaction

    out = Path(task.out)
    try:
        txn = Transaction(out)  # the result's lock, held from before the run to its commit
    except OutputBusy as exc:
        return TaskResult(task.id, task.name, "failed", time.perf_counter() - t0, str(exc))
    with txn:
        return _run_task_locked(task, t0, txn, progress)


def _run_task_locked(task: Task, t0: float, txn, progress=None) -> TaskResult:
    from tunnel.api import prepare, run
    from tunnel.config.resources import ResourceError
    from tunnel.config.validation import ConfigError
    from tunnel.io.toml import load_specimen
    from tunnel.io.transaction import write_result

    specimen = load_specimen(task.specimen)
    try:  # the one way into a run: the configuration, its checks and the resource estimate
        prepared = prepare(specimen, task.kind if task.rig is None else task.rig, origin="campaign", **task.changes)
    except ConfigError as exc:
        raise InputError(task.specimen, exc.key, exc.message) from None
    except ResourceError as exc:
        return TaskResult(task.id, task.name, "failed", time.perf_counter() - t0, str(exc))
    command = f"tunnel batch ({task.name})"
    try:
        run_ = run(prepared, progress=progress, command=command).record
    except ConfigError as exc:
        raise InputError(task.specimen, exc.key, exc.message) from None
    run_.rig["campaign_task_id"] = task.id
    run_.rig["campaign_inputs_sha256"] = task.inputs_sha256
    run_.rig["campaign_run"] = task.label
    out = Path(task.out)
    write_result(out, run_, tunnel.__version__, png=task.png, txn=txn)  # HDF5 installed last: marks it done
    bad = sum(1 for c in run_.cases if not c.attrs.get("converged", True))
    seconds = time.perf_counter() - t0
    files = task_outputs(task)
    if bad and task.strict:
        return TaskResult(
            task.id, task.name, "failed", seconds, f"strict: {bad} case(s) did not converge (file written)", files
        )
    msg = f"{len(run_.cases)} case(s)" + (f", {bad} did not converge" if bad else "")
    msg += "".join(f"; warning: {w}" for w in prepared.warnings)
    return TaskResult(task.id, task.name, "ok", seconds, msg, files)


# --------------------------------------------------------------------------- executing


def _crashed(task: Task, exc: BaseException, attempts: int) -> TaskResult:
    msg = f"worker lost after {attempts} attempt(s): {type(exc).__name__}: {exc}"
    return TaskResult(task.id, task.name, "failed", 0.0, " ".join(msg.split()), [], attempts)


def execute(
    campaign: Campaign | list[Task],
    workers: int = 1,
    scheduler: str | None = None,
    progress: Callable[[Task, TaskResult], None] | None = None,
    *,
    out=None,
    retries: int = 2,
    force: bool = False,
    lock: bool = True,
) -> list[TaskResult]:
    """Run a campaign (or a task list from `plan`); results in task order.

    Parameters
    ----------
    campaign : Campaign or list of Task
    workers : int
        Local worker processes (ignored with ``scheduler``).
    scheduler : str, optional
        Address of a Dask scheduler, e.g. ``"tcp://10.0.0.5:8786"``.
    progress : callable(task, result), optional
        Called in the calling process as each task finishes or is skipped.
    out : path, optional
        Output directory overriding the campaign's.
    retries : int
        Extra attempts of a task whose worker died.
    force : bool
        Run every task, even those whose result is up to date.
    lock : bool
        Lock each output directory for the campaign (`DirectoryLock`;
        `tunnel.io.transaction.OutputBusy` if another process holds it).
        False when the caller holds the lock itself.
    """
    tasks = plan(campaign, out) if isinstance(campaign, Campaign) else list(campaign)
    if lock:
        from contextlib import ExitStack

        from tunnel.io.transaction import DirectoryLock

        with ExitStack() as stack:
            for directory in sorted({str(Path(t.out).parent) for t in tasks}):
                stack.enter_context(DirectoryLock(directory))
            return execute(tasks, workers, scheduler, progress, retries=retries, force=force, lock=False)
    results: dict[int, TaskResult] = {}

    def done(i: int, result: TaskResult):
        results[i] = result
        if progress is not None:
            progress(tasks[i], result)

    todo = []
    for i, task in enumerate(tasks):
        kept = None if force else check_done(task)
        if kept is not None:
            done(i, kept)
        else:
            todo.append(i)
    if todo:
        if scheduler:
            _execute_dask(tasks, todo, scheduler, retries, done)
        else:
            _execute_pool(tasks, todo, max(1, int(workers)), retries, done)
    return [results[i] for i in range(len(tasks))]


def _execute_dask(tasks, todo, address, retries, done):
    from tunnel.extras import require

    require("batch", "a campaign on a Dask cluster")
    from distributed import Client, as_completed

    with Client(address, timeout="20s") as client:
        futures = {}
        for i in todo:
            fut = client.submit(
                run_task_on_dask, tasks[i], key=f"tunnel-{tasks[i].name}-{tasks[i].id}", pure=False, retries=retries
            )
            futures[fut] = i
        for fut in as_completed(list(futures)):
            i = futures[fut]
            try:
                result = fut.result()
            except Exception as exc:  # KilledWorker after the retries, or a scheduler problem
                result = _crashed(tasks[i], exc, retries + 1)
            done(i, result)


class TaskCancelled(BaseException):
    """Raised in a Dask task's thread when the scheduler no longer wants the task (its client,
    the ``tunnel batch`` that submitted it, is gone or cancelled it).  A BaseException, so that
    `run_task`'s one-line failure report does not swallow it: the output transaction is
    abandoned and the old set stays."""


class _DaskCancelWatch:
    """While a task runs on a Dask worker, stop it once the worker marks it cancelled or
    released (what the scheduler does to the tasks of a client that disconnects: a SIGKILLed
    or interrupted ``tunnel batch``).  A Dask worker cannot stop a running task itself, so a
    watching thread polls the task's state, and once the task is no longer wanted:

    - raises `TaskCancelled` in the task's thread (``PyThreadState_SetAsyncExc``), which
      takes effect at its next Python instruction, within a solver step;
    - if the task is still running ``FALLBACK_S`` later, sets a flag that the run's
      progress callback (`check`, called after every solver step) turns into
      `TaskCancelled` in the task's own thread.  The exception raised into the thread
      was lost in about one run in three while the worker compiled the kernels (a cold
      kernel cache): the task then solved on for hours, holding its output's lock
      (tests/campaign/test_dask_lifetimes.py).  The check stops it between two solver steps.

    Outside a Dask worker it does nothing."""

    POLL_S = 0.5
    FALLBACK_S = 2.0

    def __init__(self):
        import threading

        self._lock = threading.Lock()
        self._done = threading.Event()
        self._cancelled = threading.Event()
        self._fired = False
        self._thread = threading.get_ident()
        try:
            from distributed import get_worker

            self._worker = get_worker()
            self._key = self._worker.get_current_task()
        except Exception:  # noqa: BLE001 - not on a Dask worker (or an older distributed): no watch
            self._worker = None

    def _wanted(self) -> bool:
        ts = self._worker.state.tasks.get(self._key)
        return ts is not None and ts.state not in ("cancelled", "released", "forgotten")

    def _watch(self):
        import ctypes

        while not self._done.wait(self.POLL_S):
            try:
                wanted = self._wanted()
            except Exception:  # noqa: BLE001 - the worker is shutting down: its own business
                return
            if not wanted:
                with self._lock:
                    if self._done.is_set():
                        return
                    self._fired = True
                    ctypes.pythonapi.PyThreadState_SetAsyncExc(
                        ctypes.c_ulong(self._thread), ctypes.py_object(TaskCancelled)
                    )
                if not self._done.wait(self.FALLBACK_S):  # still running: the exception was lost
                    self._cancelled.set()
                return

    def check(self, done=None, total=None):
        """The run's progress callback: raise `TaskCancelled` once the task is no longer wanted
        and the exception raised into its thread has not stopped it."""
        if self._cancelled.is_set():
            raise TaskCancelled()

    def __enter__(self):
        if self._worker is not None:
            import threading

            threading.Thread(target=self._watch, name="tunnel-dask-cancel-watch", daemon=True).start()
        return self

    def __exit__(self, *exc):
        import ctypes

        with self._lock:
            self._done.set()
            if self._fired:  # raised, or still pending: clear a pending one so that it cannot land later
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(self._thread), None)
        return False


def run_task_on_dask(task: Task) -> TaskResult:
    """`run_task` on a Dask worker, stopped when its client is gone (`_DaskCancelWatch`)."""
    t0 = time.perf_counter()
    try:
        with _DaskCancelWatch() as watch:
            return run_task(task, progress=watch.check)
    except TaskCancelled:
        return TaskResult(
            task.id,
            task.name,
            "failed",
            time.perf_counter() - t0,
            "cancelled: the campaign that submitted it is gone; the old result is kept",
        )


def _worker_init(parent: int) -> None:
    """Start of a local worker: die with the parent, leave Ctrl-C to it.

    On Linux the kernel kills the worker when its parent dies
    (``prctl(PR_SET_PDEATHSIG, SIGKILL)``, through ctypes); elsewhere, or if
    that call fails, a daemon thread checks the parent once a second.  A
    parent that died before the call is caught by comparing the parent id.
    SIGINT is ignored: the parent handles Ctrl-C and stops the workers.
    """
    import signal
    import threading

    from tunnel.aero.kernels import die_with

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if not die_with(parent):

        def watch():
            while os.getppid() == parent:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, name="tunnel-parent-watch", daemon=True).start()


#: Seconds a broken pool's surviving workers get to exit on SIGTERM before they are killed.
_BROKEN_GRACE_S = 10.0


def _execute_pool(tasks, todo, workers, retries, done):
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    # fork: workers start in milliseconds with tunnel, numpy and h5py already imported, and
    # scripts without a ``__main__`` guard work; spawn where fork does not exist.
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    attempts = {i: 0 for i in todo}
    pending = list(todo)
    while pending:
        pool = ProcessPoolExecutor(
            max_workers=min(workers, len(pending)), mp_context=ctx, initializer=_worker_init, initargs=(os.getpid(),)
        )
        try:
            futures = {}
            for i in pending:
                attempts[i] += 1
                futures[pool.submit(run_task, tasks[i])] = i
            pending = []
            broken = False
            waiting = set(futures)
            while waiting:
                finished, waiting = wait(waiting, return_when=FIRST_COMPLETED)
                for fut in finished:
                    i = futures[fut]
                    try:
                        result = fut.result()
                    except BrokenProcessPool as exc:  # a worker died: every unfinished task is lost
                        broken = True
                        if attempts[i] <= retries:
                            pending.append(i)
                        else:
                            done(i, _crashed(tasks[i], exc, attempts[i]))
                        continue
                    except Exception as exc:  # noqa: BLE001 - e.g. a pickling problem
                        done(i, _crashed(tasks[i], exc, attempts[i]))
                        continue
                    result.attempts = attempts[i]
                    done(i, result)
        except BaseException:  # Ctrl-C or an error here: stop the workers now, not after their tasks
            for process in list(getattr(pool, "_processes", {}).values()):
                process.kill()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        if broken:
            # The pool stops its surviving workers (SIGTERM) after it has failed their futures;
            # a task resubmitted before its old worker is gone finds its output locked by it.
            # So wait for every old worker to exit (SIGKILL after a grace period) first.
            survivors = list(getattr(pool, "_processes", {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for process in survivors:
                process.join(_BROKEN_GRACE_S)
                if process.is_alive():
                    process.kill()
                    process.join()
        else:
            pool.shutdown(wait=True)
        pending.sort()

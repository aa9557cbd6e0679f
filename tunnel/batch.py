"""Campaigns: many runs (specimens x rigs x parameter grids) on many workers.

No command-line code here; `tunnel.cli_batch` adds ``tunnel batch``.

A campaign file (``rigs/campaigns/*.toml``; the format is documented in
``rigs/campaigns/README.md``) is loaded by `load_campaign`, expanded into
independent `Task` objects by `plan` (specimens x runs x grid points of
frequency x amplitude x velocity; the alpha list of a run stays inside one
task because it is the solver's batched case dimension), and `execute`
runs them:

* locally (default) on a `concurrent.futures.ProcessPoolExecutor` of N
  processes.  A `dask.distributed.LocalCluster` takes about 5 s to start on
  the reference machine against about 0.3 s for a process pool, which is the
  run time of a small task; a worker that dies (BrokenProcessPool) makes the
  pool be rebuilt and the tasks that were in flight be resubmitted, at most
  ``retries`` more times each;
* on a Dask cluster given ``scheduler="tcp://host:port"`` through
  ``distributed.Client(address)``, each task submitted with
  ``retries=retries`` (a worker killed mid-task is rescheduled by Dask).

Skip rule: a task whose output file exists and whose ``/rig`` attribute
``campaign_task_id`` equals the task's id is not run again.  The id is a
hash of the specimen text (and of its section tables), the fully expanded
rig parameters and solver options, and the code version (`code_fingerprint`:
the package version and a hash of its source); change any of
them and the task reruns.  A task's result file and figures are one output
transaction (`tunnel.io.transaction.write_result`, the result's lock held
from before the run), so an interrupted task leaves the old set or the new
one, never a file that looks finished beside figures of another run.
`execute` locks the output directory (`DirectoryLock`): a second campaign
writing into it is refused.  Local workers die with the process that
started them (`_worker_init`).

A task that fails (bad specimen, solver error, ``strict`` with unconverged
steps) is reported with its one-line message; the others continue.
`write_index` writes a static ``index.html`` linking every result with
overlay plots of the damping curves and comparisons against tunnel data.
"""

from __future__ import annotations

import functools
import glob
import hashlib
import html
import json
import os
import time
import tomllib
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable


import tunnel
from tunnel.config import override, solver_options
from tunnel.io.toml import InputError

__all__ = ["Campaign", "RunSpec", "CompareSpec", "Task", "TaskResult", "load_campaign", "plan",
           "task_id", "run_task", "stored_task_id", "execute", "write_index"]

KINDS = ("static", "roll-osc", "pitch-osc")

#: Grid dimensions (a list gives one task per value) and their file-name tags.
GRID = {"frequency_hz": "f", "amplitude_deg": "a", "velocity": "v"}

# --------------------------------------------------------------------------- data model


@dataclass(frozen=True)
class RunSpec:
    """One ``[[runs]]`` entry after validation.

    ``rig`` is the base configuration (the rig file's, or the kind's
    defaults: `tunnel.config`); ``points`` the validated changes of each grid
    point (`tunnel.config.grid_points`), applied to it by `tunnel.config.override`.
    """

    label: str
    kind: str
    rig: Any
    points: tuple[dict, ...]
    rig_path: str | None = None
    strict: bool = False
    png: bool = True
    specimens: tuple[Path, ...] | None = None    # replaces the campaign's list for this run


@dataclass(frozen=True)
class CompareSpec:
    data: Path
    specimen: str = "*"        # specimen stem or "*"
    run: str = "*"             # run label or "*"


@dataclass(frozen=True)
class Campaign:
    name: str
    path: Path                 # the campaign file
    root: Path                 # relative paths in the file resolve against this
    out: Path                  # output directory
    specimens: tuple[Path, ...]
    runs: tuple[RunSpec, ...]
    compare: tuple[CompareSpec, ...] = ()


@dataclass(frozen=True)
class Task:
    """One run: a specimen, a kind and fully expanded parameters -> one HDF5 file."""

    id: str                    # 16 hex digits of `inputs_sha256`
    inputs_sha256: str
    specimen: str              # path of the specimen file
    specimen_stem: str
    label: str                 # the run label
    kind: str
    params: dict               # every rig parameter (alpha_deg as a list of floats)
    options: dict              # solver options: wake_chords, far_wake
    out: str                   # result file path
    name: str                  # <specimen-stem>-<label>[-<grid label>]
    strict: bool = False
    png: bool = True


@dataclass
class TaskResult:
    task_id: str
    name: str
    status: str                # "ok" | "skipped" | "failed"
    seconds: float = 0.0
    message: str = ""
    files: list[str] = field(default_factory=list)
    attempts: int = 1


# --------------------------------------------------------------------------- loading


def _resolve(root: Path, text: str) -> Path:
    p = Path(os.path.expanduser(text))
    return p if p.is_absolute() else Path(os.path.normpath(root / p))


def _specimen_list(value, root: Path, file: str, where: str) -> list[Path]:
    """Specimen paths or globs (relative to ``root``), expanded, in order, without repeats."""
    items = value if isinstance(value, list) else [value]
    specimens: list[Path] = []
    for i, text in enumerate(items):
        key = f"{where}[{i}]" if isinstance(value, list) else where
        full = _resolve(root, text)
        if glob.has_magic(text):
            matches = sorted(Path(m) for m in glob.glob(str(full)))
            if not matches:
                raise InputError(file, key, f"the pattern {text!r} matches no file (under {root})")
        else:
            if full.is_dir():
                raise InputError(file, key, f"{str(full)!r} is a directory, not a specimen file")
            if not full.is_file():
                raise InputError(file, key, f"no such file {str(full)!r}")
            matches = [full]
        for m in matches:
            if m not in specimens:
                specimens.append(m)
    return specimens


def load_campaign(path: str | os.PathLike) -> Campaign:
    """Read and validate a campaign file (`tunnel.config.CampaignFile`).

    Relative paths in the file (``out``, ``specimens``, ``[[runs]].rig``,
    ``[[compare]].data``) resolve against ``root``, which is itself relative
    to the campaign file's directory (default ``"."``: the campaign file's
    directory).  ``out`` defaults to ``<root>/reports/<campaign-stem>``.
    Each run's parameters are applied to its rig file's configuration (or
    the kind's defaults) by `tunnel.config.override`, grid point by grid
    point, so every rule of a rig file holds here too.

    Raises
    ------
    InputError
        Unreadable file, bad TOML, unknown key, wrong type or value, a
        specimen path or glob that matches no file, a bad rig file, or two
        runs with the same label.
    """
    from tunnel.config import CampaignFile, ConfigError, grid_points, rig_for, validate
    from tunnel.io.toml import _read_toml, load_rig

    file, _text, raw = _read_toml(path)
    try:
        camp = validate(CampaignFile, raw)
    except ConfigError as exc:
        raise InputError(file, exc.key, exc.message) from None
    here = Path(file).resolve().parent
    root = _resolve(here, camp.root)
    name = camp.name or Path(file).stem
    out = _resolve(root, camp.out) if camp.out is not None else root / "reports" / Path(file).stem
    specimens = _specimen_list(camp.specimens, root, file, "specimens") if camp.specimens is not None else []

    runs: list[RunSpec] = []
    for i, entry in enumerate(camp.runs):
        where = f"runs[{i}]"
        rig_path = None
        if entry.rig is not None:
            rig_path = _resolve(root, entry.rig)
            base = load_rig(rig_path)
            if base.kind not in KINDS:
                raise InputError(file, f"{where}.rig", f"a campaign runs static, roll-osc or pitch-osc rigs "
                                                       f"(got {base.kind!r})")
            if entry.kind is not None and entry.kind != base.kind:
                raise InputError(file, f"{where}.kind", f"{entry.kind!r} contradicts the rig's kind {base.kind!r}")
        else:
            base = rig_for(entry.kind)
        try:
            points = grid_points(base, dict(entry.model_extra or {}))
        except ConfigError as exc:
            raise InputError(file, f"{where}.{exc.key}", exc.message) from None
        label = entry.label or base.kind
        if any(r.label == label for r in runs):
            raise InputError(file, f"{where}.label", f"two runs named {label!r}: give each run its own 'label'")
        own = (tuple(_specimen_list(entry.specimens, root, file, f"{where}.specimens"))
               if entry.specimens is not None else None)
        if own is None and not specimens:
            raise InputError(file, f"{where}.specimens", "missing key (the campaign has no 'specimens' list)")
        runs.append(RunSpec(label, base.kind, base, tuple(points), str(rig_path) if rig_path else None,
                            camp.strict if entry.strict is None else entry.strict,
                            camp.png if entry.png is None else entry.png, own))

    compares: list[CompareSpec] = []
    for i, entry in enumerate(camp.compare):
        where = f"compare[{i}]"
        if entry.run != "*" and not any(r.label == entry.run for r in runs):
            raise InputError(file, f"{where}.run", f"no run labelled {entry.run!r} "
                                                   f"(labels: {', '.join(r.label for r in runs)})")
        compares.append(CompareSpec(_resolve(root, entry.data), entry.specimen, entry.run))
    return Campaign(name, Path(file), root, out, tuple(specimens), tuple(runs), tuple(compares))


# --------------------------------------------------------------------------- planning


def _inputs_text(specimen: Path) -> dict:
    """The specimen text and its section tables' hashes (the inputs of a task;
    `tunnel.runs.section_tables`, as the result file records them)."""
    from tunnel.runs import section_tables

    try:
        text = specimen.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        return {"specimen": f"<unreadable: {exc}>", "tables": {}}
    tables = {t["path"]: t["sha256"] for t in section_tables(text, str(specimen)).values()}
    return {"specimen": text, "tables": tables}


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """The code version: the package version and a sha256 of every module's source.

    A version string alone would keep results computed by older code of the
    same version; the source hash makes any change of the solver rerun them.
    """
    h = hashlib.sha256(tunnel.__version__.encode())
    root = Path(tunnel.__file__).resolve().parent
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def task_id(specimen: Path, kind: str, params: dict, options: dict) -> str:
    """Full sha256 of (specimen text and tables, kind, parameters, options, code version)."""
    blob = json.dumps({"inputs": _inputs_text(Path(specimen)), "kind": kind, "params": params,
                       "options": options, "code": code_fingerprint()}, sort_keys=True, default=float)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def _tag(value: float) -> str:
    return f"{value:g}".replace("-", "m")


#: The solver options a campaign run may set (`tunnel.config.solver_options`), kept apart from the rig.
SOLVER_KEYS = ("wake_chords", "far_wake", "core_radius")


def _specimen_units(specimen: Path) -> str | None:
    """The ``units`` of a specimen file (None if it cannot be read: its task then fails with the reason)."""
    from tunnel.config import UNITS

    try:
        units = tomllib.loads(Path(specimen).read_text(encoding="utf-8")).get("units")
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return None
    return units if units in UNITS else None


def plan(campaign: Campaign, out: str | os.PathLike | None = None) -> list[Task]:
    """Expand a campaign into tasks: specimens x runs x (frequency x amplitude x velocity).

    The output file of a task is ``<out>/<specimen-stem>-<label>[-<grid label>].h5``;
    the grid label lists the grid dimensions the run gives more than one value
    (e.g. ``f0.3-a15``).  ``out`` overrides the campaign's directory.
    """
    out_dir = Path(out) if out is not None else campaign.out
    tasks: list[Task] = []
    names: dict[str, str] = {}
    pairs = [(i, sp, run) for i, run in enumerate(campaign.runs) for sp in (run.specimens or campaign.specimens)]
    for i, specimen, run in pairs:
        varying = [k for k in GRID if len({repr(p.get(k)) for p in run.points}) > 1]
        base = run.rig
        units = _specimen_units(specimen)
        if units is not None and units != base.units:   # speed and density in the specimen's units
            if run.rig_path is not None:
                raise InputError(str(campaign.path), f"runs[{i}].rig",
                                 f"{run.rig_path} is in {base.units!r} but the specimen {specimen} is in "
                                 f"{units!r}; give the rig's velocity and density in the specimen's units")
            base = override(base, {"units": units})     # the defaults converted (`tunnel.config`)
        for point in run.points:
            rig = override(base, point)
            params = rig.model_dump(mode="json", exclude={"notes", *SOLVER_KEYS})
            solver = solver_options(rig)
            options = {k: getattr(solver, k) for k in SOLVER_KEYS}
            label_parts = [f"{GRID[k]}{_tag(getattr(rig, k))}" for k in varying]
            name = f"{specimen.stem}-{run.label}" + ("-" + "-".join(label_parts) if label_parts else "")
            if name in names:
                raise InputError(str(campaign.path), "specimens",
                                 f"two tasks write {name}.h5 ({names[name]} and {specimen}): "
                                 f"specimen file stems must be distinct")
            names[name] = str(specimen)
            digest = task_id(specimen, run.kind, params, options)
            tasks.append(Task(digest[:16], digest, str(specimen), specimen.stem, run.label, run.kind, params,
                              options, str(out_dir / f"{name}.h5"), name, run.strict, run.png))
    return tasks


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


def _outputs(task: Task) -> list[str]:
    """The task's result file and its figures (as the file records them)."""
    from tunnel.io.hdf5 import previous_outputs

    out = Path(task.out)
    files = [str(out)]
    if task.png:
        files += [str(out.parent / name) for name in previous_outputs(out)
                  if not name.startswith(f"{out.stem}-vs-")]
    return files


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
    return TaskResult(task.id, task.name, status, 0.0, msg, _outputs(task), 0)


def run_task(task: Task) -> TaskResult:
    """Load the specimen, run the rig, write the HDF5 (atomically) and the PNGs.

    Never raises for a problem of the task's inputs or of the solver: those
    come back as ``status="failed"`` with a one-line message.  (A worker that
    dies is the executor's business: it retries.)
    """
    t0 = time.perf_counter()
    try:
        return _run_task(task, t0)
    except InputError as exc:
        return TaskResult(task.id, task.name, "failed", time.perf_counter() - t0, str(exc))
    except Exception as exc:  # noqa: BLE001 - one failing run must not stop the campaign
        where = traceback.extract_tb(exc.__traceback__)[-1]
        msg = f"{type(exc).__name__}: {exc} ({Path(where.filename).name}:{where.lineno})"
        return TaskResult(task.id, task.name, "failed", time.perf_counter() - t0, " ".join(msg.split()))


def _run_task(task: Task, t0: float) -> TaskResult:
    from tunnel.io.transaction import OutputBusy, Transaction

    out = Path(task.out)
    try:
        txn = Transaction(out)      # the result's lock, held from before the run to its commit
    except OutputBusy as exc:
        return TaskResult(task.id, task.name, "failed", time.perf_counter() - t0, str(exc))
    with txn:
        return _run_task_locked(task, t0, txn)


def _run_task_locked(task: Task, t0: float, txn) -> TaskResult:
    from tunnel.io.toml import load_specimen
    from tunnel.config import ConfigError, rig_for
    from tunnel.io.transaction import write_result
    from tunnel.runs import run_oscillation, run_static
    from tunnel.options import SolverOptions

    specimen = load_specimen(task.specimen)
    options = SolverOptions(**task.options)
    rig = rig_for(task.kind, task.params)
    command = f"tunnel batch ({task.name})"
    runner = run_static if task.kind == "static" else run_oscillation
    try:
        run = runner(specimen, rig, options, command=command)
    except ConfigError as exc:
        raise InputError(task.specimen, exc.key, exc.message) from None
    run.rig["campaign_task_id"] = task.id
    run.rig["campaign_inputs_sha256"] = task.inputs_sha256
    run.rig["campaign_run"] = task.label
    out = Path(task.out)
    write_result(out, run, tunnel.__version__, png=task.png, txn=txn)   # HDF5 installed last: marks it done
    bad = sum(1 for c in run.cases if not c.attrs.get("converged", True))
    seconds = time.perf_counter() - t0
    files = _outputs(task)
    if bad and task.strict:
        return TaskResult(task.id, task.name, "failed", seconds,
                          f"strict: {bad} case(s) did not converge (file written)", files)
    msg = f"{len(run.cases)} case(s)" + (f", {bad} did not converge" if bad else "")
    return TaskResult(task.id, task.name, "ok", seconds, msg, files)


# --------------------------------------------------------------------------- executing


def _crashed(task: Task, exc: BaseException, attempts: int) -> TaskResult:
    msg = f"worker lost after {attempts} attempt(s): {type(exc).__name__}: {exc}"
    return TaskResult(task.id, task.name, "failed", 0.0, " ".join(msg.split()), [], attempts)


def execute(campaign: Campaign | list[Task], workers: int = 1, scheduler: str | None = None,
            progress: Callable[[Task, TaskResult], None] | None = None, *, out=None,
            retries: int = 2, force: bool = False, lock: bool = True) -> list[TaskResult]:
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
    from distributed import Client, as_completed

    with Client(address, timeout="20s") as client:
        futures = {}
        for i in todo:
            fut = client.submit(run_task, tasks[i], key=f"tunnel-{tasks[i].name}-{tasks[i].id}", pure=False,
                                retries=retries)
            futures[fut] = i
        for fut in as_completed(list(futures)):
            i = futures[fut]
            try:
                result = fut.result()
            except Exception as exc:  # KilledWorker after the retries, or a scheduler problem
                result = _crashed(tasks[i], exc, retries + 1)
            done(i, result)


def _worker_init(parent: int) -> None:
    """Start of a local worker: die with the parent, leave Ctrl-C to it.

    On Linux the kernel kills the worker when its parent dies
    (``prctl(PR_SET_PDEATHSIG, SIGKILL)``, through ctypes); elsewhere, or if
    that call fails, a daemon thread checks the parent once a second.  A
    parent that died before the call is caught by comparing the parent id.
    SIGINT is ignored: the parent handles Ctrl-C and stops the workers.
    """
    import signal
    import sys
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    armed = False
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(1, int(signal.SIGKILL), 0, 0, 0) == 0     # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            armed = False
    if os.getppid() != parent:
        os._exit(1)
    if not armed:
        def watch():
            while os.getppid() == parent:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, name="tunnel-parent-watch", daemon=True).start()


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
        pool = ProcessPoolExecutor(max_workers=min(workers, len(pending)), mp_context=ctx,
                                   initializer=_worker_init, initargs=(os.getpid(),))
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
                    except BrokenProcessPool as exc:   # a worker died: every unfinished task is lost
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
        except BaseException:       # Ctrl-C or an error here: stop the workers now, not after their tasks
            for process in list(getattr(pool, "_processes", {}).values()):
                process.kill()
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        if broken:
            pool.shutdown(wait=False, cancel_futures=True)
        pool.shutdown(wait=True)
        pending.sort()


# --------------------------------------------------------------------------- report index

#: The damping parameter overlaid across specimens, per rig kind.
DAMPING = {"roll-osc": "Clp_plus_Clbetadot_sin_alpha", "pitch-osc": "Cmq_plus_Cmalphadot"}


def _rel(path, base: Path) -> str:
    return Path(os.path.relpath(path, base)).as_posix()


def _save(fig, txn, out_dir: Path, name: str) -> Path:
    """Stage a figure of the index in its transaction; returns its final path."""
    fig.savefig(txn.stage(name), dpi=100)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return out_dir / name


def write_index(campaign: Campaign, results: list[TaskResult], out_dir=None,
                warnings: list[str] | None = None) -> Path:
    """Write ``<out_dir>/index.html``: every run with its HDF5 and PNG links, damping
    overlays across specimens (one figure per oscillation run and grid point), and
    comparisons with tunnel data (figure and RMS table per ``[[compare]]`` match).

    A ``[[compare]]`` data file that is missing or does not match the run is a
    warning in the page (and appended to ``warnings``), not an error.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from tunnel.io.transaction import Transaction

    out_dir = Path(out_dir) if out_dir is not None else campaign.out
    out_dir.mkdir(parents=True, exist_ok=True)
    with Transaction(out_dir / "index.html") as txn:    # the page and its figures replaced together
        return _write_index(campaign, results, out_dir, warnings, txn)


def _write_index(campaign, results, out_dir: Path, warnings, txn) -> Path:
    from tunnel.io.hdf5 import read_run
    from tunnel.io.plots import plot_damping, reduction_curve
    from tunnel.io.tables import compare, format_compare_table, plot_compare, read_tunnel_csv

    warns = warnings if warnings is not None else []
    tasks = {t.name: t for t in plan(campaign, out_dir)}
    by_name = {r.name: r for r in results}
    runs: dict[str, Any] = {}

    def load(name):
        if name not in runs:
            r = by_name.get(name)
            t = tasks.get(name)
            runs[name] = None
            if r is not None and t is not None and r.status in ("ok", "skipped") and Path(t.out).is_file():
                try:
                    runs[name] = read_run(t.out)
                except (OSError, ValueError, KeyError) as exc:
                    warns.append(f"{t.out}: cannot read ({exc})")
        return runs[name]

    # damping overlays: group tasks by run label and grid point, curves across specimens
    overlays = []
    groups: dict[str, list[Task]] = {}
    for t in tasks.values():
        if t.kind in DAMPING:
            groups.setdefault(t.name[len(t.specimen_stem) + 1:], []).append(t)
    for key, members in groups.items():
        curves = []
        for t in members:
            run = load(t.name)
            if run is None:
                continue
            try:
                alpha, values = reduction_curve(run, DAMPING[t.kind])
            except ValueError:
                continue
            curves.append((run.specimen_name or t.specimen_stem, alpha, values))
        if not curves:
            continue
        fig = plot_damping(curves, column=DAMPING[members[0].kind], title=f"{key}: damping across specimens")
        overlays.append((key, _save(fig, txn, out_dir, f"overlay-{key}-damping.png")))

    # comparisons with tunnel data
    comparisons = []
    for i, c in enumerate(campaign.compare):
        matches = [t for t in tasks.values() if (c.specimen in ("*", t.specimen_stem))
                   and (c.run in ("*", t.label))]
        if not c.data.is_file():
            warns.append(f"compare[{i}]: tunnel data {c.data} not found; comparison skipped")
            continue
        try:
            data = read_tunnel_csv(c.data)
        except (OSError, ValueError) as exc:
            warns.append(f"compare[{i}]: {exc}")
            continue
        if not matches:
            warns.append(f"compare[{i}]: no run matches specimen {c.specimen!r}, run {c.run!r}")
        for t in matches:
            run = load(t.name)
            if run is None:
                warns.append(f"compare[{i}]: {t.name} has no result; comparison with {c.data.name} skipped")
                continue
            try:
                res = compare(run, data)
            except ValueError as exc:
                warns.append(f"compare[{i}]: {t.name} vs {c.data.name}: {exc}")
                continue
            fig = plot_compare(run, data, res)
            png = _save(fig, txn, out_dir, f"{t.name}-vs-{c.data.stem}.png")
            comparisons.append((t.name, c.data, format_compare_table(res), png))

    # the page
    e = html.escape
    css = ("body{font-family:sans-serif;margin:2em;max-width:1200px}table{border-collapse:collapse}"
           "td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}.failed{color:#b00}"
           ".ok{color:#070}.skipped{color:#555}img.thumb{height:120px;margin:2px}.warn{color:#a60}")
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>{e(campaign.name)}</title>"
             f"<style>{css}</style></head><body><h1>{e(campaign.name)}</h1>",
             f"<p>Campaign file <code>{e(str(campaign.path))}</code>; tunnel {e(tunnel.__version__)}; "
             f"written {e(time.strftime('%Y-%m-%d %H:%M:%S'))}.</p>"]
    n_bad = sum(r.status == "failed" for r in results)
    parts.append(f"<p>{len(results)} run(s): {sum(r.status == 'ok' for r in results)} run, "
                 f"{sum(r.status == 'skipped' for r in results)} kept, {n_bad} failed.</p>")
    if warns:
        parts.append("<h2>Warnings</h2><ul>" + "".join(f"<li class='warn'>{e(w)}</li>" for w in warns) + "</ul>")
    parts.append("<h2>Runs</h2><table><tr><th>run</th><th>status</th><th>seconds</th><th>message</th>"
                 "<th>files</th></tr>")
    for r in results:
        t = tasks.get(r.name)
        links = []
        if t is not None and Path(t.out).is_file():
            links.append(f"<a href='{e(_rel(t.out, out_dir))}'>{e(Path(t.out).name)}</a><br>")
            for f in _outputs(t)[1:]:
                rel = e(_rel(f, out_dir))
                links.append(f"<a href='{rel}'><img class='thumb' src='{rel}' title='{e(Path(f).name)}'></a>")
        parts.append(f"<tr><td>{e(r.name)}</td><td class='{r.status}'>{e(r.status)}</td>"
                     f"<td>{r.seconds:.1f}</td><td>{e(r.message)}</td><td>{''.join(links)}</td></tr>")
    parts.append("</table>")
    if overlays:
        parts.append("<h2>Damping across specimens</h2>")
        for key, png in overlays:
            parts.append(f"<h3>{e(key)}</h3><img src='{e(_rel(png, out_dir))}'>")
    if comparisons:
        parts.append("<h2>Comparison with tunnel data</h2>")
        for name, data, rows, png in comparisons:
            parts.append(f"<h3>{e(name)} vs {e(data.name)}</h3><table><tr>"
                         + "".join(f"<th>{e(h)}</th>" for h in _COMPARE_HEADER()) + "</tr>")
            for row in rows:
                parts.append("<tr>" + "".join(f"<td>{e(str(x))}</td>" for x in row) + "</tr>")
            parts.append(f"</table><p><img src='{e(_rel(png, out_dir))}'></p>")
    parts.append("</body></html>\n")
    txn.stage("index.html").write_text("\n".join(parts), encoding="utf-8")
    return txn.commit()[-1]


def _COMPARE_HEADER():
    from tunnel.io.tables import COMPARE_TABLE_COLUMNS

    return COMPARE_TABLE_COLUMNS

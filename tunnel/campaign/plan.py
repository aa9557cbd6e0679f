"""Campaign files: validation, the data model and the plan (specimens x rigs x parameter grids).

A campaign file (``rigs/campaigns/*.toml``; the format is documented in
``rigs/campaigns/README.md``) is loaded and validated by `load_campaign`
(`tunnel.campaign.config.CampaignFile`) and expanded into independent `Task` objects
by `plan` (specimens x runs x grid points of frequency x amplitude x
velocity; the alpha list of a run stays inside one task because it is the
solver's batched case dimension).  `tunnel.campaign.batch` runs the tasks and
`tunnel.campaign.index_page` writes the campaign's ``index.html``.

A task's id (`task_id`) is a hash of the specimen text (and of its section
tables), the fully expanded rig parameters and solver options, and the code
version (`code_fingerprint`: the package version and a hash of its source);
it is the skip rule's key (`tunnel.campaign.batch`).
"""

from __future__ import annotations

import functools
import glob
import hashlib
import json
import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tunnel
from tunnel.api import UnitsMismatch, configure
from tunnel.config.resources import MAX_CAMPAIGN_TASKS
from tunnel.config.rigs import SOLVER_KEYS, solver_options
from tunnel.config.validation import ConfigError
from tunnel.io.toml import InputError

__all__ = [
    "KINDS",
    "GRID",
    "SOLVER_KEYS",
    "Campaign",
    "RunSpec",
    "CompareSpec",
    "Task",
    "TaskResult",
    "load_campaign",
    "plan",
    "task_id",
    "code_fingerprint",
    "task_outputs",
]

KINDS = ("static", "roll-osc", "pitch-osc", "rotary")

#: Grid dimensions (a list gives one task per value) and their file-name tags.
GRID = {"frequency_hz": "f", "amplitude_deg": "a", "velocity": "v"}

# --------------------------------------------------------------------------- data model


@dataclass(frozen=True)
class RunSpec:
    """One ``[[runs]]`` entry after validation.

    ``rig`` is the base configuration (the rig file's, or the kind's
    defaults: `tunnel.config.rigs`); ``points`` the validated changes of each grid
    point (`tunnel.campaign.config.grid_points`), applied to it by `tunnel.config.rigs.override`.
    """

    label: str
    kind: str
    rig: Any
    points: tuple[dict, ...]
    rig_path: str | None = None
    strict: bool = False
    png: bool = True
    specimens: tuple[Path, ...] | None = None  # replaces the campaign's list for this run


@dataclass(frozen=True)
class CompareSpec:
    data: Path
    specimen: str = "*"  # specimen stem or "*"
    run: str = "*"  # run label or "*"


@dataclass(frozen=True)
class Campaign:
    name: str
    path: Path  # the campaign file
    root: Path  # relative paths in the file resolve against this
    out: Path  # output directory
    specimens: tuple[Path, ...]
    runs: tuple[RunSpec, ...]
    compare: tuple[CompareSpec, ...] = ()


@dataclass(frozen=True)
class Task:
    """One run: a specimen, a kind and fully expanded parameters -> one HDF5 file.

    ``params`` and ``options`` are the configuration the run gets (`tunnel.api.configure`,
    as `tunnel.api.prepare` makes it), hashed into the task's id; ``rig`` (the rig file's
    configuration, None for the kind's defaults) and ``changes`` (the campaign's keys of the
    task's run and grid point) are what `tunnel.campaign.batch.run_task` prepares the run
    from, so that the campaign's keys are recorded as such.
    """

    id: str  # 16 hex digits of `inputs_sha256`
    inputs_sha256: str
    specimen: str  # path of the specimen file
    specimen_stem: str
    label: str  # the run label
    kind: str
    params: dict  # every rig parameter (alpha_deg as a list of floats)
    options: dict  # solver options (SOLVER_KEYS)
    out: str  # result file path
    name: str  # <specimen-stem>-<label>[-<grid label>]
    strict: bool = False
    png: bool = True
    rig: Any = None
    changes: dict = field(default_factory=dict)


@dataclass
class TaskResult:
    task_id: str
    name: str
    status: str  # "ok" | "skipped" | "failed"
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


def load_campaign(path: str | os.PathLike, max_tasks: int = MAX_CAMPAIGN_TASKS) -> Campaign:
    """Read and validate a campaign file (`tunnel.campaign.config.CampaignFile`).

    Relative paths in the file (``out``, ``specimens``, ``[[runs]].rig``,
    ``[[compare]].data``) resolve against ``root``, which is itself relative
    to the campaign file's directory (default ``"."``: the campaign file's
    directory).  ``out`` defaults to ``<root>/reports/<campaign-stem>``.
    Each run's parameters are applied to its rig file's configuration (or
    the kind's defaults) by `tunnel.config.rigs.override`, grid point by grid
    point, so every rule of a rig file holds here too.

    The tasks are counted run by run before any grid is expanded (specimens x the lengths of
    the grid's lists): a campaign of more than ``max_tasks`` is refused with its size, before
    its planning takes the time and the memory that many tasks would.

    Raises
    ------
    InputError
        Unreadable file, bad TOML, unknown key, wrong type or value, a
        specimen path or glob that matches no file, a bad rig file, two
        runs with the same label, or more than ``max_tasks`` tasks.
    """
    from tunnel.campaign.config import CampaignFile, grid_axes, grid_points
    from tunnel.config.rigs import rig_for
    from tunnel.config.validation import ConfigError, validate
    from tunnel.io.toml import load_rig, read_toml

    file, _text, raw = read_toml(path)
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
    counted = 0  # tasks of the runs so far
    for i, entry in enumerate(camp.runs):
        where = f"runs[{i}]"
        rig_path = None
        if entry.rig is not None:
            rig_path = _resolve(root, entry.rig)
            base = load_rig(rig_path)
            if base.kind not in KINDS:
                raise InputError(
                    file,
                    f"{where}.rig",
                    f"a campaign runs static, roll-osc, pitch-osc or rotary rigs (got {base.kind!r})",
                )
            if entry.kind is not None and entry.kind != base.kind:
                raise InputError(file, f"{where}.kind", f"{entry.kind!r} contradicts the rig's kind {base.kind!r}")
        else:
            base = rig_for(entry.kind)
        own = (
            tuple(_specimen_list(entry.specimens, root, file, f"{where}.specimens"))
            if entry.specimens is not None
            else None
        )
        if own is None and not specimens:
            raise InputError(file, f"{where}.specimens", "missing key (the campaign has no 'specimens' list)")
        values = dict(entry.model_extra or {})
        axes = grid_axes(values)
        run_specimens = len(own if own is not None else specimens)
        count = run_specimens * math.prod(size for _, size in axes)
        counted += count
        if counted > max_tasks:
            sizes = "".join(f" x {size} {key}" for key, size in axes)
            total = "" if counted == count else f", bringing the campaign to at least {counted}"
            raise InputError(
                file,
                where,
                f"{count} tasks ({run_specimens} specimen(s){sizes}){total}, more "
                f"than the {max_tasks} a campaign may hold; refused before planning "
                "(tunnel batch --max-tasks N raises the limit)",
            )
        try:
            points = grid_points(base, values)
        except ConfigError as exc:
            raise InputError(file, f"{where}.{exc.key}", exc.message) from None
        label = entry.label or base.kind
        if any(r.label == label for r in runs):
            raise InputError(file, f"{where}.label", f"two runs named {label!r}: give each run its own 'label'")
        runs.append(
            RunSpec(
                label,
                base.kind,
                base,
                tuple(points),
                str(rig_path) if rig_path else None,
                camp.strict if entry.strict is None else entry.strict,
                camp.png if entry.png is None else entry.png,
                own,
            )
        )

    compares: list[CompareSpec] = []
    for i, entry in enumerate(camp.compare):
        where = f"compare[{i}]"
        if entry.run != "*" and not any(r.label == entry.run for r in runs):
            raise InputError(
                file, f"{where}.run", f"no run labelled {entry.run!r} (labels: {', '.join(r.label for r in runs)})"
            )
        compares.append(CompareSpec(_resolve(root, entry.data), entry.specimen, entry.run))
    return Campaign(name, Path(file), root, out, tuple(specimens), tuple(runs), tuple(compares))


# --------------------------------------------------------------------------- planning


def _inputs_text(specimen: Path) -> dict:
    """The specimen text and its section tables' hashes (the inputs of a task;
    `tunnel.io.toml.section_files`, as the result file records them)."""
    from tunnel.io.toml import section_files
    from tunnel.sections.textfile import read_input

    try:
        text = read_input(specimen).decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        return {"specimen": f"<unreadable: {exc}>", "tables": {}}
    tables = {t["path"]: t["sha256"] for t in section_files(text, str(specimen)).values()}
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
    blob = json.dumps(
        {
            "inputs": _inputs_text(Path(specimen)),
            "kind": kind,
            "params": params,
            "options": options,
            "code": code_fingerprint(),
        },
        sort_keys=True,
        default=float,
    )
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def _tag(value: float) -> str:
    return f"{value:g}".replace("-", "m")


def _specimen_settings(specimen: Path) -> tuple[str | None, dict]:
    """The ``units`` and the ``[model]`` settings of a specimen file (None and {} where they cannot
    be read: its task then fails with the reason when it loads the specimen)."""
    from typing import get_args

    from tunnel.config.rigs import UNITS, Separation, StallModel
    from tunnel.sections.textfile import read_input

    try:
        table = tomllib.loads(read_input(specimen).decode("utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return None, {}
    units = table.get("units")
    stated = table.get("model") if isinstance(table.get("model"), dict) else {}
    choices = {"stall_model": get_args(StallModel), "separation": get_args(Separation)}
    model = {k: stated[k] for k, allowed in choices.items() if stated.get(k) in allowed}
    return (units if units in UNITS else None), model


def plan(campaign: Campaign, out: str | os.PathLike | None = None) -> list[Task]:
    """Expand a campaign into tasks: specimens x runs x (frequency x amplitude x velocity).

    The output file of a task is ``<out>/<specimen-stem>-<label>[-<grid label>].h5``;
    the grid label lists the grid dimensions the run gives more than one value
    (e.g. ``f0.3-a15``; a control axis ``aileron5``).  ``out`` overrides the campaign's directory.

    The output directory and every task's output are checked first (`check_outputs`).
    """
    out_dir = Path(out) if out is not None else campaign.out
    where = ("--out", "") if out is not None else (str(campaign.path), "out")
    check_outputs(out_dir, where)
    inputs = campaign_inputs(campaign)
    tasks: list[Task] = []
    names: dict[str, str] = {}
    pairs = [(i, sp, run) for i, run in enumerate(campaign.runs) for sp in (run.specimens or campaign.specimens)]
    for i, specimen, run in pairs:
        varying = [k for k in GRID if len({repr(p.get(k)) for p in run.points}) > 1]
        cnames = list(dict.fromkeys(n for p in run.points for n in (p.get("controls") or {})))
        moving = [n for n in cnames if len({repr((p.get("controls") or {}).get(n)) for p in run.points}) > 1]
        base = run.rig if run.rig_path is not None else None
        units, model = _specimen_settings(specimen)
        for point in run.points:
            try:  # the unit-system rule and the specimen's [model], as `tunnel.api.prepare` applies them
                rig = configure(run.kind if base is None else base, units, point, origin="campaign", model=model).config
            except UnitsMismatch as exc:
                raise InputError(
                    str(campaign.path),
                    f"runs[{i}].rig",
                    f"{run.rig_path} is in {exc.rig_units!r} but the specimen {specimen} is in "
                    f"{exc.specimen_units!r}; give the rig's velocity and density in the specimen's units",
                ) from None
            except ConfigError as exc:
                raise InputError(str(campaign.path), f"runs[{i}].{exc.key}", exc.message) from None
            params = rig.model_dump(mode="json", exclude={"notes", *SOLVER_KEYS})
            solver = solver_options(rig)
            options = {k: getattr(solver, k) for k in SOLVER_KEYS}
            label_parts = [f"{GRID[k]}{_tag(getattr(rig, k))}" for k in varying]
            label_parts += [f"{n}{_tag(rig.controls.get(n, 0.0))}" for n in moving]
            name = f"{specimen.stem}-{run.label}" + ("-" + "-".join(label_parts) if label_parts else "")
            if name in names:
                raise InputError(
                    str(campaign.path),
                    "specimens",
                    f"two tasks write {name}.h5 ({names[name]} and {specimen}): specimen file stems must be distinct",
                )
            names[name] = str(specimen)
            check_outputs(out_dir / f"{name}.h5", where, inputs)
            digest = task_id(specimen, run.kind, params, options)
            tasks.append(
                Task(
                    digest[:16],
                    digest,
                    str(specimen),
                    specimen.stem,
                    run.label,
                    run.kind,
                    params,
                    options,
                    str(out_dir / f"{name}.h5"),
                    name,
                    run.strict,
                    run.png,
                    base,
                    dict(point),
                )
            )
    return tasks


def campaign_inputs(campaign: Campaign) -> list[Path]:
    """The input files of a campaign: the campaign file, its specimens, rig files and data files."""
    files = [campaign.path, *campaign.specimens]
    for run in campaign.runs:
        files += [*(run.specimens or ()), *([Path(run.rig_path)] if run.rig_path else [])]
    return files + [c.data for c in campaign.compare]


def check_outputs(path: Path, where: tuple[str, str], inputs: list[Path] | None = None) -> None:
    """The campaign's output directory ``path`` (with ``inputs``, the campaign's input files,
    `campaign_inputs`: a task's result file there, and its figures ``<stem>-*.png``) checked
    before anything runs (`tunnel.io.transaction.check_output`): a directory (or none yet) that
    can be written in (probed once, for the directory), and no output one of ``inputs``.

    Raises `InputError` naming ``where``, (file, key): the campaign file and ``out``, or ``--out``."""
    from tunnel.io.transaction import OutputRefused, check_output

    try:
        if inputs is not None:
            check_output(path, inputs, probe=False)
        else:
            check_output(path, directory=True)
    except OutputRefused as exc:
        raise InputError(where[0], where[1], str(exc)) from None
    except OSError as exc:
        what = f"cannot write in {exc.filename or path} ({exc.strerror or exc})"
        if exc.filename is not None and Path(exc.filename) != path:
            what = f"{str(path)!r}: {what}"
        raise InputError(where[0], where[1], what) from None


def task_outputs(task: Task) -> list[str]:
    """The task's result file and its figures (as the file records them)."""
    from tunnel.io.hdf5 import previous_outputs

    out = Path(task.out)
    files = [str(out)]
    if task.png:
        files += [str(out.parent / name) for name in previous_outputs(out) if not name.startswith(f"{out.stem}-vs-")]
    return files

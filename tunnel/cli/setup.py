"""From the command line to a prepared run: the specimen, the rig, the options, the checks.

Every command that runs calls `prepare_run`, which is `tunnel.api.prepare` with its errors
as one line naming the option or the file and key (exit code 2).
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Any

import typer

from tunnel.cli.collector import settle
from tunnel.cli.console import make_console
from tunnel.cli.exits import fail
from tunnel.cli.options import core_option
from tunnel.config.resources import DEFAULT_MAX_WORK

#: Settings of the whole command line (`tunnel.cli.main`'s root callback): ``max_work``, the work
#: threshold of the resource estimate (``tunnel --max-work``).
SETTINGS: dict = {}


#: The command-line option of each configuration key (`tunnel.config.rigs`), for error messages.
OPTIONS = {
    "alpha_deg": "--alpha",
    "beta_deg": "--beta",
    "direction": "--direction",
    "pb2v": "--pb2v",
    "qc2v": "--qc2v",
    "rb2v": "--rb2v",
    "start": "--start",
    "seed": "--seed",
    "velocity": "--velocity",
    "amplitude_deg": "--amplitude",
    "frequency_hz": "--frequency",
    "cycles": "--cycles",
    "discard_cycles": "--discard-cycles",
    "steps_per_cycle": "--steps-per-cycle",
    "wake_chords": "--wake-chords",
    "far_wake": "--far-wake",
    "duration": "--duration",
    "dt": "--dt",
    "tail_incidence_deg": "--tail-incidence",
    "seed_steps": "--seed-steps",
    "altitude": "--altitude",
    "density": "--density",
    "core_radius": "--core-radius",
    "stall_model": "--stall-model",
    "separation": "--separation",
    "controls": "--control",
    "omega_b2v": "--omega",
    "steps_per_chord": "--steps-per-chord",
    "wake_lengths": "--wake-lengths",
    "settle_tolerance": "--settle-tolerance",
}


def load_specimen_file(path: Path) -> Any:
    """The specimen file (`tunnel.io.toml.load_specimen`); a problem is one line, exit 2."""
    from tunnel.io.toml import InputError, load_specimen

    try:
        return load_specimen(path)
    except InputError as exc:
        fail(str(exc))


def check_run(path: Path) -> Any:
    """A result file read and checked (`tunnel.io.hdf5.read_run`, `RunRecord.check`); one line
    naming the file, exit 2, if it is not one."""
    from tunnel.io.hdf5 import check_run_file, read_run

    if path.is_dir():
        fail(f"{path}: is a directory, not a result file")
    try:
        check_run_file(path)
        run = read_run(path)
        run.check()
        return run
    except (ValueError, OSError, KeyError, TypeError) as exc:
        fail(named(path, exc))


def named(path: Path, exc: Exception) -> str:
    """``path: message`` on one line, the path only once."""
    from tunnel.config.validation import one_line

    if isinstance(exc, KeyError) and exc.args:
        text = str(exc.args[0])
    else:
        text = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
    msg = one_line(text)
    return msg if msg.startswith(str(path)) else f"{path}: {msg}"


def option_name(key: str) -> str:
    """The command-line option of a configuration key (`OPTIONS`)."""
    return OPTIONS.get(key, "--" + key.replace("_", "-"))


def config_failure(exc, source) -> None:
    """A `ConfigError` as one line: the option if an option is responsible (``exc.override``),
    else the file (``exc.file``, else ``source``) and the key."""
    if exc.override is not None:
        fail(f"{option_name(exc.override)}: {exc.message}")
    fail(f"{exc.file or source}: {exc.key}: {exc.message}")


def configure_view(kind: str, changes: dict, source: Any) -> Any:
    """A configuration that is not a run (`tunnel show`, `tunnel modes`): the kind's defaults
    with the options applied (`tunnel.api.configure`); a bad value is one line naming the
    option, else ``source``."""
    from tunnel.api import configure
    from tunnel.config.validation import ConfigError

    try:
        return configure(kind, None, changes).config
    except ConfigError as exc:
        config_failure(exc, source)


def prepare_run(
    kind: str,
    specimen_path: Path,
    rig_path: Path | None,
    changes: dict,
    spec: Any = None,
    figures: bool = False,
    branches: bool = False,
) -> Any:
    """The run the command starts (`tunnel.api.prepare`): the specimen, the rig file (else the
    kind's defaults) with the options ``changes`` (config key -> value; None: not given), and
    every check before the run.  ``figures``: the command draws the run's figures, and their
    server is forked first (`tunnel.cli.figure_server.start_figure_server`).  ``branches``: the
    run maps the static branches too (``--branches``), and its estimate counts the map.

    A problem is one line naming the option or the file and key (exit 2).  A rig file must
    be in the specimen's unit system (else refused, naming both files); the defaults are
    taken in the specimen's units (converted from `tunnel.conventions.RIG_DEFAULT_UNITS`,
    and the command says so).  The estimate's warnings (``tunnel --max-work``) go to stderr."""
    from tunnel.api import UnitsMismatch, prepare
    from tunnel.config.resources import ResourceError
    from tunnel.config.validation import ConfigError
    from tunnel.conventions import RIG_DEFAULT_UNITS, UNIT_LABELS
    from tunnel.io.toml import InputError

    if figures:
        from tunnel.cli.figure_server import start_figure_server

        start_figure_server()
    spec = spec if spec is not None else load_specimen_file(specimen_path)
    changes = dict(changes, core_radius=core_option(changes.get("core_radius")))
    try:
        prepared = prepare(
            spec,
            rig_path if rig_path is not None else kind,
            kind=kind,
            max_work=SETTINGS.get("max_work", DEFAULT_MAX_WORK),
            branches=branches,
            **changes,
        )
    except InputError as exc:
        fail(str(exc))
    except UnitsMismatch as exc:
        if kind == "free-flight":
            fail(f"{exc.file}: units: the maneuver is in {exc.rig_units!r}, the specimen in {exc.specimen_units!r}")
        fail(
            f"{exc.file}: units: the rig is in {exc.rig_units!r} but the specimen {specimen_path} is in "
            f"{exc.specimen_units!r}; give the rig's velocity and density in the specimen's units"
        )
    except ConfigError as exc:
        config_failure(exc, rig_path or f"the {kind} defaults")
    except ResourceError as exc:
        fail(str(exc))
    settle()  # the start's objects, the kernels among them, out of the collector's walks
    if prepared.converted and spec.units != RIG_DEFAULT_UNITS:
        labels = UNIT_LABELS[spec.units]
        make_console().print(
            f"rig defaults converted from {RIG_DEFAULT_UNITS} to {spec.units}: "
            + ", ".join(f"{q} {getattr(prepared.config, q):.6g} {labels[q]}" for q in prepared.converted),
            markup=False,
        )
    stated = [k for k in ("stall_model", "separation") if prepared.sources.get(k) == "specimen"]
    if stated:
        make_console().print(
            "model from the specimen's [model]: "
            + ", ".join(f"{k} {getattr(prepared.options, k)}" for k in stated)
            + " ("
            + " / ".join(option_name(k) for k in stated)
            + " override it)",
            markup=False,
        )
    for w in prepared.warnings:
        typer.echo(f"warning: {w}", err=True)
    return prepared


def command_line() -> str:
    """The command as typed (recorded in the result file)."""
    return "tunnel " + " ".join(shlex.quote(a) for a in sys.argv[1:])


def check_out(
    path: Path,
    option: str,
    inputs: Any = (),
    *,
    figures: bool = True,
    also: Any = (),
    what: str = "the result file",
    where: Path | None = None,
) -> Path:
    """An output path checked before any work (`tunnel.io.transaction.check_output`): one
    line naming ``option`` (``--out``, or ``<file>: <key>``) and the path if it is empty, a
    directory or one of the command's ``inputs`` (None entries skipped; with ``figures``, the
    figures ``<stem>-*.png`` beside it count as outputs, and ``also`` are more outputs); if its
    directory cannot be written, ``<where>: cannot write <what> (<reason>)`` (``where``: the
    path itself by default), as the output's transaction would say.  Exit code 2."""
    from tunnel.io.transaction import OutputRefused, check_output

    try:
        return check_output(path, inputs, figures=figures, also=also)
    except OutputRefused as exc:
        fail(f"{option}: {exc}")
    except OSError as exc:
        fail(f"{where if where is not None else path}: cannot write {what} ({exc.strerror or exc})")


def run_inputs(prepared: Any) -> list[Any]:
    """The input files of a prepared run: its specimen file and its rig or maneuver file."""
    return [prepared.specimen.source_path or None, prepared.file]


def default_out(specimen_path: Path, stem: str, out: Path | None) -> Path:
    """``out``, else ``reports/<specimen-stem>-<stem>.h5``."""
    if out is not None:
        return out
    return Path("reports") / f"{specimen_path.stem}-{stem}.h5"

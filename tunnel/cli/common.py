"""What every command shares: options, configuration, checks, the run-and-write transaction,
the summary, interrupts and exit codes (`tunnel.cli.main` and its command modules use these).

Bad input prints one line naming the file and key and exits with code 2; with
``--strict`` an unconverged solver step exits with code 3 (after the file is written,
so the evidence is kept); Ctrl-C exits with code 130.
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Annotated

import typer

from tunnel.aero.options import SolverOptions

EXIT_INPUT = 2
EXIT_UNCONVERGED = 3
EXIT_INTERRUPTED = 130

from tunnel.config.resources import DEFAULT_MAX_WORK  # noqa: E402  (light: math, os)

#: Settings of the whole command line (`_root`): the work threshold of the resource estimate.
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


class Failure(Exception):
    """A one-line user-facing error with an exit code."""

    def __init__(self, message: str, code: int = EXIT_INPUT):
        super().__init__(message)
        self.code = code


def fail(message: str, code: int = EXIT_INPUT):
    raise Failure(message, code)


def make_console():
    from rich.console import Console

    return Console(stderr=False, highlight=False, width=None if sys.stdout.isatty() else 160)


def load_specimen_file(path: Path):
    from tunnel.io.toml import InputError, load_specimen

    try:
        return load_specimen(path)
    except InputError as exc:
        fail(str(exc))


def load_rig_file(path: Path, kind: str):
    """The rig file's configuration, checked to be of this kind."""
    from tunnel.io.toml import InputError, load_rig

    try:
        rig = load_rig(path)
    except InputError as exc:
        fail(str(exc))
    if rig.kind != kind:
        fail(f"{path}: kind: this command needs a {kind!r} rig (got {rig.kind!r})")
    return rig


def config_error(exc, changes: dict, source) -> None:
    """A `ConfigError` as one line: the option if the key was given on the command line, else the file."""
    field = exc.key.split("[")[0].split(".")[0]
    for name in (field, *getattr(exc, "related", ())):
        if changes.get(name) is not None:
            fail(f"{OPTIONS.get(name, '--' + name.replace('_', '-'))}: {exc.message}")
    fail(f"{source}: {exc.key}: {exc.message}")


def configure_run(kind: str, rig_path: Path | None, changes: dict, spec=None, specimen_path=None):
    """The run's configuration (`tunnel.api.configure`): the rig file (else the kind's
    defaults) with the command-line ``changes`` (config key -> value; None: not given).

    A rig file must be in the specimen's unit system (else refused, naming both files);
    the defaults are taken in the specimen's units (converted from
    `tunnel.conventions.RIG_DEFAULT_UNITS`, and the summary says so).  Options are read in
    the specimen's units."""
    from tunnel.api import UnitsMismatch, configure
    from tunnel.config.validation import ConfigError
    from tunnel.conventions import RIG_DEFAULT_UNITS, UNIT_LABELS

    base = load_rig_file(rig_path, kind) if rig_path is not None else kind
    source = rig_path or f"the {kind} defaults"
    changes = dict(changes, core_radius=core_option(changes.get("core_radius")))
    try:
        config, converted = configure(base, spec, changes)
    except UnitsMismatch as exc:
        fail(
            f"{rig_path}: units: the rig is in {exc.rig_units!r} but the specimen {specimen_path} is in "
            f"{exc.specimen_units!r}; give the rig's velocity and density in the specimen's units"
        )
    except ConfigError as exc:
        config_error(exc, changes, source)
    if converted and spec.units != RIG_DEFAULT_UNITS:
        labels = UNIT_LABELS[spec.units]
        make_console().print(
            f"rig defaults converted from {RIG_DEFAULT_UNITS} to {spec.units}: "
            + ", ".join(f"{q} {getattr(config, q):.6g} {labels[q]}" for q in converted),
            markup=False,
        )
    return config


def control_option(items: list[str] | None) -> dict | None:
    """--control NAME=DEG (repeatable) as the rig's ``controls`` (name -> deg); None when not given.
    A malformed item is one line naming the option (exit 2)."""
    if not items:
        return None
    out: dict = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        try:
            deg = float(value)
        except ValueError:
            deg = None
        if not sep or not name or deg is None:
            fail(f"--control: expected NAME=DEG, a control of the specimen and its deflection in deg (got {item!r})")
        if name in out:
            fail(f"--control: {name!r} given twice")
        out[name] = deg
    return out


def core_option(text: str | None):
    """--core-radius as typed: "auto", a number, or the text itself (then refused by the rule)."""
    if text is None or text == "auto":
        return text
    try:
        return float(text)
    except ValueError:
        return text


def solver_options_of(rig, **extra):
    """`tunnel.config.rigs.solver_options`: the configuration's wake and core (unset: the solver's defaults)."""
    from tunnel.config.rigs import solver_options

    try:
        return solver_options(rig, **extra)
    except ValueError as exc:  # a combination the options refuse (each key alone is validated before)
        fail(f"--stall-model / --separation (or the rig's stall_model / separation): {exc}")


def assess_run(rig, spec, options, changes: dict, source, distance: bool = False) -> list[str]:
    """`tunnel.config.rigs.assess`: refuse what the model cannot represent, return the range notes
    (``distance``: the distance-flown rule too, applied after the resource estimate)."""
    from tunnel.config.rigs import assess
    from tunnel.config.validation import ConfigError

    try:
        return assess(rig, spec, options.wake_chords, distance=distance)
    except ConfigError as exc:
        config_error(exc, changes, source)


def default_out(specimen_path: Path, stem: str, out: Path | None) -> Path:
    if out is not None:
        return out
    return Path("reports") / f"{specimen_path.stem}-{stem}.h5"


def progress_bar(label: str, enabled: bool):
    """A rich progress bar on a terminal; a no-op callback elsewhere."""
    if not enabled:
        return None, None
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(
        TextColumn(label), BarColumn(), TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(), transient=True
    )
    task = bar.add_task(label, total=1)

    def update(done, total):
        bar.update(task, completed=done, total=total)

    return bar, update


class Interrupts:
    """Ctrl-C as one line and exit code 130, never a half-written output.

    While a run computes or writes (`deferred`), SIGINT only sets a flag;
    `check` (called from the progress callback after every solver step, and
    between the pieces of the output) turns it into `KeyboardInterrupt` there,
    in plain Python, instead of inside compiled code (where numba reports it
    as a ``SystemError``).  A second Ctrl-C does not wait for the step: it
    removes the staged output and exits at once.  Past the commit point of
    the output transaction nothing interrupts it: the new set is completed.
    Outside those phases SIGINT raises `KeyboardInterrupt` as usual.
    """

    def __init__(self):
        self.count = 0
        self.deferred = False
        self.txn = None  # the open output transaction, if any
        self.out: Path | None = None
        self.existed = False  # whether ``out`` existed before the run

    def install(self):
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, self._handler)

    def _handler(self, signum, frame):
        self.count += 1
        txn = self.txn
        if txn is not None and txn.state == "committing":
            return  # finishing the commit; reported after it
        if self.count >= 2 and self.deferred:
            import os
            import shutil

            if txn is not None and txn.state == "open":
                shutil.rmtree(txn.staging, ignore_errors=True)
            sys.stderr.write(self.message() + "\n")
            sys.stderr.flush()
            os._exit(EXIT_INTERRUPTED)
        if not self.deferred:
            raise KeyboardInterrupt

    def check(self):
        if self.count:
            raise KeyboardInterrupt

    def message(self) -> str:
        txn = self.txn
        if txn is not None and txn.state in ("committing", "committed"):
            return f"interrupted; {self.out} written (the run had finished)"
        if self.out is not None and self.existed:
            return f"interrupted; {self.out} kept as before"
        return "interrupted; nothing written"


INTERRUPTS = Interrupts()


def open_output(out: Path):
    """Take the output's lock and open its transaction (before the run: a second run
    writing the same files is refused before it computes)."""
    from tunnel.io.transaction import OutputBusy, Transaction

    INTERRUPTS.out, INTERRUPTS.existed = out, out.exists()
    try:
        txn = Transaction(out)
    except OutputBusy as exc:
        fail(str(exc))
    except OSError as exc:
        fail(f"{out}: cannot write the result file ({exc.strerror or exc})")
    INTERRUPTS.txn = txn
    return txn


def guard(make_estimate):
    """The resource estimate of the run about to start (`tunnel.config.resources`): refuse one that
    does not fit in memory (one line naming the option, exit 2), warn above the work
    threshold (``tunnel --max-work``).  Kept for the summary."""
    from tunnel.config.resources import ResourceError, check

    est = make_estimate()
    try:
        warnings = check(est, SETTINGS.get("max_work", DEFAULT_MAX_WORK))
    except ResourceError as exc:
        fail(str(exc))
    for w in warnings:
        typer.echo(f"warning: {w}", err=True)
    SETTINGS["estimate"] = est
    return est


def first_run_notice():
    """Say once, on the run that compiles the kernels, what the wait is."""
    from tunnel.aero import kernels

    if not kernels.cached():
        typer.echo(
            "compiling the solver's kernels for this installation (once; about 1-2 minutes, "
            "later runs start in seconds)",
            err=True,
        )


def with_branches(fn, velocity: float, density: float):
    """``fn`` (a runner taking ``specimen`` and ``options``) followed by the static branch
    map over the angles its run passed through, at ``velocity`` and ``density``, and the
    nearest branch of every step (`tunnel.rigs.branches.record_nearest_branches`)."""

    def run(progress=None, **kwargs):
        from tunnel.rigs.branches import map_angles, map_branches, record_nearest_branches

        result = fn(progress=progress, **kwargs)
        bmap = map_branches(
            kwargs["specimen"], map_angles(result), kwargs["options"], velocity=velocity, density=density
        )
        return record_nearest_branches(result, bmap)

    return run


def run_and_write(label, fn, out: Path, png: bool, extra=None, **kwargs):
    """Run ``fn`` with a progress bar on a terminal, then write its result file and PNGs
    in one transaction: returns (run, written paths).

    The output's lock is taken first.  ``extra(run)`` may return more figures
    of the result, [(file name, Figure)], written in the same transaction.
    The writers are imported in the background from the first progress report
    on (`PreloadWriters`).
    """
    first_run_notice()
    preload = PreloadWriters(png)
    bar, update = progress_bar(label, sys.stdout.isatty())

    def progress(done, total):
        INTERRUPTS.check()
        preload.start()
        if update is not None:
            update(done, total)

    INTERRUPTS.deferred = True
    try:
        with open_output(out) as txn:
            if bar is None:
                run = fn(progress=progress, **kwargs)
            else:
                with bar:
                    run = fn(progress=progress, **kwargs)
            INTERRUPTS.check()
            figures = extra(run) if extra is not None else []
            written = write_outputs(run, out, png, preload, txn=txn, extra=figures)
    finally:
        INTERRUPTS.deferred = False
    if INTERRUPTS.count:
        raise KeyboardInterrupt
    return run, written


class PreloadWriters:
    """Imports the result writers (HDF5; matplotlib for the figures) in a background
    thread while the solver runs.  The compiled steps release the GIL, so these imports
    overlap the time loop instead of following it.  Started at the first progress
    report, once the first step (numba's start-up, itself interpreter-bound) is done;
    `write_outputs` joins it.  A failed import is left to `write_outputs`, which imports again and
    reports it."""

    def __init__(self, png: bool):
        self.png = png
        self.thread = None

    def _work(self):
        try:
            import tunnel.io.hdf5  # noqa: F401

            if self.png:
                import matplotlib.backends.backend_agg  # noqa: F401
                import matplotlib.figure  # noqa: F401
                import matplotlib.ticker  # noqa: F401

                import tunnel.plots  # noqa: F401
        except Exception:  # noqa: BLE001 - reported by the main thread's own import
            pass

    def start(self):
        if self.thread is None:
            import threading

            self.thread = threading.Thread(target=self._work, name="tunnel-preload-writers", daemon=True)
            self.thread.start()

    def join(self):
        if self.thread is not None:
            self.thread.join()


def write_outputs(
    run, out: Path, png: bool, preload: PreloadWriters | None = None, *, txn=None, extra=()
) -> list[Path]:
    """The result file, its figures and ``extra`` figures, as one transaction
    (`tunnel.io.transaction.write_result`)."""
    if preload is not None:
        preload.join()
    from tunnel import __version__
    from tunnel.io.transaction import write_result

    try:
        return write_result(out, run, __version__, png=png, extra=extra, txn=txn, check=INTERRUPTS.check)
    except OSError as exc:
        fail(f"{out}: cannot write the result file ({exc.strerror or exc})")


def summary(run, written: list[Path], strict: bool, columns: list[tuple[str, str]]):
    """Print the summary table, flag unconverged steps, apply --strict."""
    import numpy as np
    from rich.table import Table

    console = make_console()
    table = Table(title=f"{run.specimen_name} — {run.rig_kind}", show_lines=False, box=None, pad_edge=False)
    for title, _ in columns:
        table.add_column(title, justify="right")
    table.add_column("solver", justify="left")
    red = run.reduction
    n = len(run.cases)
    bad = 0
    for i in range(n):
        attrs = run.cases[i].attrs
        cells = []
        for _, key in columns:
            v = red[key][i] if key in red else attrs.get(key, "")
            if key == "alpha_deg":
                cells.append(f"{float(v):.1f}")
            elif isinstance(v, (float, np.floating)):
                cells.append(f"{v:.4f}")
            else:
                cells.append(str(v))
        if attrs["converged"]:
            status = f"ok ({attrs['iterations_max']} it)"
        else:
            bad += 1
            status = (
                f"[red]NOT CONVERGED[/red] {attrs.get('unconverged_steps', '?')} step(s), "
                f"res {attrs['max_residual']:.1e}"
            )
        table.add_row(*cells, status)
    console.print(table)
    if run.rig.get("outside_verified_range"):
        console.print(
            f"[yellow]outside the verified range[/yellow] (recorded in the file): {run.rig['outside_verified_range']}"
        )
    est = SETTINGS.get("estimate")
    if est is not None:
        console.print(f"resources: {est.summary()}", markup=False)
    for p in written:
        console.print(f"wrote {p}")
    if bad:
        console.print(f"[red]{bad} case(s) had solver steps that did not converge[/red] (see solver/ in the file)")
        if strict:
            raise Failure(f"--strict: {bad} case(s) did not converge", EXIT_UNCONVERGED)


def run_command(fn):
    """Run a command body, turning Failures into one line and an exit code, and Ctrl-C
    into one line and exit code 130 (`Interrupts`)."""
    INTERRUPTS.__init__()
    INTERRUPTS.install()
    try:
        fn()
    except Failure as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(exc.code) from None
    except KeyboardInterrupt:
        typer.echo(INTERRUPTS.message(), err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None


def default_of(kind: str, key: str):
    """A rig default, from its one definition (`tunnel.config.rigs`), for the option help."""
    from tunnel.config.rigs import rig_for

    value = getattr(rig_for(kind), key)
    if key == "alpha_deg":
        a = [float(x) for x in value]
        step = a[1] - a[0] if len(a) > 1 else 0.0
        return f"{a[0]:g}:{a[-1]:g}:{step:g}"
    return value


def command_line() -> str:
    return "tunnel " + " ".join(shlex.quote(a) for a in sys.argv[1:])


#: The solver's defaults, for the option help (`tunnel.aero.options.SolverOptions`: written there once).
_SOLVER = SolverOptions()

SpecimenArg = Annotated[Path, typer.Argument(help="Specimen TOML file.")]
RigOpt = Annotated[
    Path | None,
    typer.Option("--rig", help="Rig TOML file (its values are the defaults). Default: none (the defaults below)."),
]
AlphaOpt = Annotated[
    str | None,
    typer.Option(
        "--alpha",
        help="start:stop:step (stop included) or a comma list [deg]. Default: the rig file's, else "
        f"{default_of('static', 'alpha_deg')} (static), {default_of('roll-osc', 'alpha_deg')} (roll-osc), "
        f"{default_of('pitch-osc', 'alpha_deg')} (pitch-osc).",
    ),
]
WakeOpt = Annotated[
    float | None,
    typer.Option(
        "--wake-chords",
        help=f"Retained wake length [reference chords]. Default: the rig file's, else {_SOLVER.wake_chords:g}.",
    ),
]
FarOpt = Annotated[
    str | None,
    typer.Option("--far-wake", help=f"closure or truncate. Default: the rig file's, else {_SOLVER.far_wake}."),
]
StrictOpt = Annotated[
    bool, typer.Option("--strict", help="Exit with code 3 if any solver step did not converge. Default: off.")
]
OutOpt = Annotated[
    Path | None,
    typer.Option(
        "--out",
        help="Result file (HDF5). Default: reports/<specimen-stem>-<command>.h5 "
        "(fly: reports/<specimen-stem>-<maneuver-stem>.h5).",
    ),
]
PngOpt = Annotated[bool, typer.Option("--png/--no-png", help="Write PNG figures beside the result file.")]
VelocityOpt = Annotated[
    float | None, typer.Option("--velocity", help="Speed [specimen units: ft/s or m/s]; default the rig's.")
]
DensityOpt = Annotated[
    float | None,
    typer.Option("--density", help="Air density [specimen units: slug/ft^3 or kg/m^3]; default the rig's."),
]
BranchesOpt = Annotated[
    bool,
    typer.Option(
        "--branches",
        help="Also map the static branches over the angles the run passes through and record, "
        "step by step, which one the solution is nearest (/cases/NNNN/branch, /branch_map).",
    ),
]
StallOpt = Annotated[
    str | None,
    typer.Option(
        "--stall-model",
        help="paper (default: the seed paper's lifting line), regularised (the circulation "
        "smoothed on the chord above the stall) or spread (the separation past the stall "
        "shared along the span over half a chord; numpy path); "
        "docs/theory.md section 2.",
    ),
]
SepOpt = Annotated[
    str | None,
    typer.Option(
        "--separation",
        help="static (default: the section table's lift) or memory (the separation point lags "
        "the angle, Goman-Khrabrov with the Hansen-Gaunaa-Madsen time constants, in every "
        "unsteady step; solved on the numpy path, slower; docs/theory.md section 2).",
    ),
]
ControlOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--control",
        help="NAME=DEG: deflect the specimen's control surface NAME (its [[surfaces.controls]]) by DEG "
        "[deg], trailing edge down (against the panel normal) positive, held through the run; "
        "repeatable, |DEG| < 90. Default: the rig file's controls (any --control replaces them all), "
        "else none (every control at 0).",
    ),
]
CoreOpt = Annotated[
    str | None,
    typer.Option(
        "--core-radius",
        help="Vortex core radius [reference chords], 0 allowed; 'auto' (default): the "
        "trailing-edge boundary layer, capped at 0.05 panel widths.",
    ),
]


def write_figures(key: Path, draw) -> list[Path]:
    """Figures drawn by ``draw(staging directory)``, installed together through the
    output transaction of ``key`` (its lock; no partial or mixed set)."""
    from tunnel.io.transaction import OutputBusy, Transaction

    try:
        with Transaction(key) as txn:
            INTERRUPTS.deferred = True
            try:
                draw(txn.staging)
                INTERRUPTS.check()
                return txn.commit()
            finally:
                INTERRUPTS.deferred = False
    except OutputBusy as exc:
        fail(str(exc))
    except OSError as exc:
        fail(f"{key.parent}: cannot write the figures ({exc.strerror or exc})")


def check_run(path: Path):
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

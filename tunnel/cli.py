"""The command line: `tunnel static | roll-osc | pitch-osc | fly | batch | compare | report | show | validate`.

Each command parses its options, loads through `tunnel.io`, calls one runner,
writes through `tunnel.io`, and prints a summary.  Bad input prints one line
naming the file and key and exits with code 2; with ``--strict`` an
unconverged solver step exits with code 3 (after the file is written, so the
evidence is kept).
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

try:   # typer >= 0.25 carries its own copy of click
    from typer._click.exceptions import NoArgsIsHelpError as _NoArgsIsHelp
    from typer._click.exceptions import UsageError as _UsageError
except ImportError:  # pragma: no cover - older typer on click
    from click.exceptions import UsageError as _UsageError

    _NoArgsIsHelp = ()
from typer.core import TyperGroup


class _OneLineUsage(TyperGroup):
    """A usage error (unknown option, missing argument, bad value) as one line
    ``Error: ...`` with exit code 2, instead of the usage text and a hint."""

    @staticmethod
    def _one_line(exc):
        if isinstance(exc, _UsageError) and not isinstance(exc, _NoArgsIsHelp):
            exc.ctx = None
        return exc

    def make_context(self, *args, **kwargs):
        try:
            return super().make_context(*args, **kwargs)
        except _UsageError as exc:
            raise self._one_line(exc)

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except _UsageError as exc:
            raise self._one_line(exc)


app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False, rich_markup_mode=None,
                  cls=_OneLineUsage, help="tunnel: a virtual wind tunnel for aircraft at and beyond the stall.")

EXIT_INPUT = 2
EXIT_UNCONVERGED = 3
EXIT_INTERRUPTED = 130

from tunnel.resources import DEFAULT_MAX_WORK as _DEFAULT_MAX_WORK  # noqa: E402  (light: math, os)

#: Settings of the whole command line (`_root`): the work threshold of the resource estimate.
_SETTINGS: dict = {}


def _show_version(value: bool):
    if value:
        from tunnel import __version__

        typer.echo(f"tunnel {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: Annotated[bool, typer.Option("--version", is_eager=True, callback=_show_version,
                                          help="Print the version and exit.")] = False,
    max_work: Annotated[float, typer.Option(
        "--max-work", help="Warn before a run that needs more segment-point evaluations than this [1] "
                           "(the resource estimate; tunnel.resources).")] = _DEFAULT_MAX_WORK,
):
    """tunnel: a virtual wind tunnel for aircraft at and beyond the stall."""
    _SETTINGS["max_work"] = max_work

#: The command-line option of each configuration key (`tunnel.config`), for error messages.
OPTIONS = {"alpha_deg": "--alpha", "beta_deg": "--beta", "direction": "--direction", "pb2v": "--pb2v",
           "qc2v": "--qc2v", "rb2v": "--rb2v", "start": "--start", "seed": "--seed", "velocity": "--velocity",
           "amplitude_deg": "--amplitude", "frequency_hz": "--frequency", "cycles": "--cycles",
           "steps_per_cycle": "--steps-per-cycle", "wake_chords": "--wake-chords", "far_wake": "--far-wake",
           "duration": "--duration", "dt": "--dt", "tail_incidence_deg": "--tail-incidence",
           "seed_steps": "--seed-steps", "altitude": "--altitude", "density": "--density",
           "core_radius": "--core-radius", "stall_model": "--stall-model"}


class Failure(Exception):
    """A one-line user-facing error with an exit code."""

    def __init__(self, message: str, code: int = EXIT_INPUT):
        super().__init__(message)
        self.code = code


def _fail(message: str, code: int = EXIT_INPUT):
    raise Failure(message, code)


def _console():
    from rich.console import Console

    return Console(stderr=False, highlight=False, width=None if sys.stdout.isatty() else 160)


def _load_specimen(path: Path):
    from tunnel.io.toml import InputError, load_specimen

    try:
        return load_specimen(path)
    except InputError as exc:
        _fail(str(exc))


def _load_rig(path: Path, kind: str):
    """The rig file's configuration, checked to be of this kind."""
    from tunnel.io.toml import InputError, load_rig

    try:
        rig = load_rig(path)
    except InputError as exc:
        _fail(str(exc))
    if rig.kind != kind:
        _fail(f"{path}: kind: this command needs a {kind!r} rig (got {rig.kind!r})")
    return rig


def _config_error(exc, changes: dict, source) -> None:
    """A `ConfigError` as one line: the option if the key was given on the command line, else the file."""
    field = exc.key.split("[")[0].split(".")[0]
    for name in (field, *getattr(exc, "related", ())):
        if changes.get(name) is not None:
            _fail(f"{OPTIONS.get(name, '--' + name.replace('_', '-'))}: {exc.message}")
    _fail(f"{source}: {exc.key}: {exc.message}")


def _configure(kind: str, rig_path: Optional[Path], changes: dict, spec=None, specimen_path=None):
    """The run's configuration (`tunnel.api.configure`): the rig file (else the kind's
    defaults) with the command-line ``changes`` (config key -> value; None: not given).

    A rig file must be in the specimen's unit system (else refused, naming both files);
    the defaults are taken in the specimen's units (converted from
    `tunnel.conventions.RIG_DEFAULT_UNITS`, and the summary says so).  Options are read in
    the specimen's units."""
    from tunnel.api import UnitsMismatch, configure
    from tunnel.config import ConfigError
    from tunnel.conventions import RIG_DEFAULT_UNITS, UNIT_LABELS

    base = _load_rig(rig_path, kind) if rig_path is not None else kind
    source = rig_path or f"the {kind} defaults"
    changes = dict(changes, core_radius=_core_option(changes.get("core_radius")))
    try:
        config, converted = configure(base, spec, changes)
    except UnitsMismatch as exc:
        _fail(f"{rig_path}: units: the rig is in {exc.rig_units!r} but the specimen {specimen_path} is in "
              f"{exc.specimen_units!r}; give the rig's velocity and density in the specimen's units")
    except ConfigError as exc:
        _config_error(exc, changes, source)
    if converted and spec.units != RIG_DEFAULT_UNITS:
        labels = UNIT_LABELS[spec.units]
        _console().print(f"rig defaults converted from {RIG_DEFAULT_UNITS} to {spec.units}: "
                         + ", ".join(f"{q} {getattr(config, q):.6g} {labels[q]}" for q in converted), markup=False)
    return config


def _core_option(text: Optional[str]):
    """--core-radius as typed: "auto", a number, or the text itself (then refused by the rule)."""
    if text is None or text == "auto":
        return text
    try:
        return float(text)
    except ValueError:
        return text


def _solver_options(rig, **extra):
    """`tunnel.config.solver_options`: the configuration's wake and core (unset: the solver's defaults)."""
    from tunnel.config import solver_options

    return solver_options(rig, **extra)


def _assess(rig, spec, options, changes: dict, source, distance: bool = False) -> list[str]:
    """`tunnel.config.assess`: refuse what the model cannot represent, return the range notes
    (``distance``: the distance-flown rule too, applied after the resource estimate)."""
    from tunnel.config import ConfigError, assess

    try:
        return assess(rig, spec, options.wake_chords, distance=distance)
    except ConfigError as exc:
        _config_error(exc, changes, source)


def _default_out(specimen_path: Path, stem: str, out: Optional[Path]) -> Path:
    if out is not None:
        return out
    return Path("reports") / f"{specimen_path.stem}-{stem}.h5"


def _progress(label: str, enabled: bool):
    """A rich progress bar on a terminal; a no-op callback elsewhere."""
    if not enabled:
        return None, None
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(TextColumn(label), BarColumn(), TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(),
                   transient=True)
    task = bar.add_task(label, total=1)

    def update(done, total):
        bar.update(task, completed=done, total=total)

    return bar, update


class _Interrupts:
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
        self.txn = None          # the open output transaction, if any
        self.out: Path | None = None
        self.existed = False     # whether ``out`` existed before the run

    def install(self):
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, self._handler)

    def _handler(self, signum, frame):
        self.count += 1
        txn = self.txn
        if txn is not None and txn.state == "committing":
            return                            # finishing the commit; reported after it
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


_INTERRUPTS = _Interrupts()


def _open_output(out: Path):
    """Take the output's lock and open its transaction (before the run: a second run
    writing the same files is refused before it computes)."""
    from tunnel.io.transaction import OutputBusy, Transaction

    _INTERRUPTS.out, _INTERRUPTS.existed = out, out.exists()
    try:
        txn = Transaction(out)
    except OutputBusy as exc:
        _fail(str(exc))
    except OSError as exc:
        _fail(f"{out}: cannot write the result file ({exc.strerror or exc})")
    _INTERRUPTS.txn = txn
    return txn


def _guard(make_estimate):
    """The resource estimate of the run about to start (`tunnel.resources`): refuse one that
    does not fit in memory (one line naming the option, exit 2), warn above the work
    threshold (``tunnel --max-work``).  Kept for the summary."""
    from tunnel.resources import DEFAULT_MAX_WORK, ResourceError, check

    est = make_estimate()
    try:
        warnings = check(est, _SETTINGS.get("max_work", DEFAULT_MAX_WORK))
    except ResourceError as exc:
        _fail(str(exc))
    for w in warnings:
        typer.echo(f"warning: {w}", err=True)
    _SETTINGS["estimate"] = est
    return est


def _kernels_cached() -> bool:
    """Whether numba's cache holds the compiled kernels of this installation (`tunnel._compiled`,
    compiled with ``cache=True``): an index file per kernel, newer than the module source."""
    import glob
    import os

    from tunnel import kernels

    if kernels.compiled() is None:
        return True                        # numpy path: nothing to compile
    import tunnel._compiled as compiled

    source = Path(compiled.__file__)
    where = [str(source.parent / "__pycache__")]
    if os.environ.get("NUMBA_CACHE_DIR"):
        where.append(os.path.join(os.environ["NUMBA_CACHE_DIR"], "**"))
    where.append(os.path.join(os.path.expanduser("~"), ".cache", "numba", "**"))
    stamp = source.stat().st_mtime
    for base in where:
        found = glob.glob(os.path.join(base, "_compiled.fused_step_serial-*.nbi"), recursive=True)
        if any(os.path.getmtime(f) >= stamp for f in found):
            return True
    return False


def _first_run_notice():
    """Say once, on the run that compiles the kernels, what the wait is."""
    if not _kernels_cached():
        typer.echo("compiling the solver's kernels for this installation (once; about 1-2 minutes, "
                   "later runs start in seconds)", err=True)


def _run_and_write(label, fn, out: Path, png: bool, extra=None, **kwargs):
    """Run ``fn`` with a progress bar on a terminal, then write its result file and PNGs
    in one transaction: returns (run, written paths).

    The output's lock is taken first.  ``extra(run)`` may return more figures
    of the result, [(file name, Figure)], written in the same transaction.
    The writers are imported in the background from the first progress report
    on (`_PreloadWriters`).
    """
    _first_run_notice()
    preload = _PreloadWriters(png)
    bar, update = _progress(label, sys.stdout.isatty())

    def progress(done, total):
        _INTERRUPTS.check()
        preload.start()
        if update is not None:
            update(done, total)

    _INTERRUPTS.deferred = True
    try:
        with _open_output(out) as txn:
            if bar is None:
                run = fn(progress=progress, **kwargs)
            else:
                with bar:
                    run = fn(progress=progress, **kwargs)
            _INTERRUPTS.check()
            figures = extra(run) if extra is not None else []
            written = _write(run, out, png, preload, txn=txn, extra=figures)
    finally:
        _INTERRUPTS.deferred = False
    if _INTERRUPTS.count:
        raise KeyboardInterrupt
    return run, written


class _PreloadWriters:
    """Imports the result writers (HDF5; matplotlib for the figures) in a background
    thread while the solver runs.  The compiled steps release the GIL, so these imports
    overlap the time loop instead of following it.  Started at the first progress
    report, once the first step (numba's start-up, itself interpreter-bound) is done;
    `_write` joins it.  A failed import is left to `_write`, which imports again and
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
        except Exception:   # noqa: BLE001 - reported by the main thread's own import
            pass

    def start(self):
        if self.thread is None:
            import threading

            self.thread = threading.Thread(target=self._work, name="tunnel-preload-writers", daemon=True)
            self.thread.start()

    def join(self):
        if self.thread is not None:
            self.thread.join()


def _write(run, out: Path, png: bool, preload: _PreloadWriters | None = None, *, txn=None,
           extra=()) -> list[Path]:
    """The result file, its figures and ``extra`` figures, as one transaction
    (`tunnel.io.transaction.write_result`)."""
    if preload is not None:
        preload.join()
    from tunnel import __version__
    from tunnel.io.transaction import write_result

    try:
        return write_result(out, run, __version__, png=png, extra=extra, txn=txn, check=_INTERRUPTS.check)
    except OSError as exc:
        _fail(f"{out}: cannot write the result file ({exc.strerror or exc})")


def _summary(run, written: list[Path], strict: bool, columns: list[tuple[str, str]]):
    """Print the summary table, flag unconverged steps, apply --strict."""
    import numpy as np
    from rich.table import Table

    console = _console()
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
            status = (f"[red]NOT CONVERGED[/red] {attrs.get('unconverged_steps', '?')} step(s), "
                      f"res {attrs['max_residual']:.1e}")
        table.add_row(*cells, status)
    console.print(table)
    if run.rig.get("outside_verified_range"):
        console.print(f"[yellow]outside the verified range[/yellow] (recorded in the file): "
                      f"{run.rig['outside_verified_range']}")
    est = _SETTINGS.get("estimate")
    if est is not None:
        console.print(f"resources: {est.summary()}", markup=False)
    for p in written:
        console.print(f"wrote {p}")
    if bad:
        console.print(f"[red]{bad} case(s) had solver steps that did not converge[/red] (see solver/ in the file)")
        if strict:
            raise Failure(f"--strict: {bad} case(s) did not converge", EXIT_UNCONVERGED)


def _main(fn):
    """Run a command body, turning Failures into one line and an exit code, and Ctrl-C
    into one line and exit code 130 (`_Interrupts`)."""
    _INTERRUPTS.__init__()
    _INTERRUPTS.install()
    try:
        fn()
    except Failure as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(exc.code)
    except KeyboardInterrupt:
        typer.echo(_INTERRUPTS.message(), err=True)
        raise typer.Exit(EXIT_INTERRUPTED)


def _default(kind: str, key: str):
    """A rig default, from its one definition (`tunnel.config`), for the option help."""
    from tunnel.config import rig_for

    value = getattr(rig_for(kind), key)
    if key == "alpha_deg":
        a = [float(x) for x in value]
        step = a[1] - a[0] if len(a) > 1 else 0.0
        return f"{a[0]:g}:{a[-1]:g}:{step:g}"
    return value


def _command_line() -> str:
    return "tunnel " + " ".join(shlex.quote(a) for a in sys.argv[1:])


SpecimenArg = Annotated[Path, typer.Argument(help="Specimen TOML file.")]
RigOpt = Annotated[Optional[Path], typer.Option("--rig", help="Rig TOML file (its values are the defaults). Default: none (the defaults below).")]
AlphaOpt = Annotated[Optional[str], typer.Option("--alpha", help="start:stop:step (stop included) or a comma list [deg]. Default: the rig file's, else "
                                               f"{_default('static', 'alpha_deg')} (static), {_default('roll-osc', 'alpha_deg')} (roll-osc), "
                                               f"{_default('pitch-osc', 'alpha_deg')} (pitch-osc).")]
WakeOpt = Annotated[Optional[float], typer.Option("--wake-chords", help="Retained wake length [reference chords]. Default: the rig file's, else 8.")]
FarOpt = Annotated[Optional[str], typer.Option("--far-wake", help="closure or truncate. Default: the rig file's, else closure.")]
StrictOpt = Annotated[bool, typer.Option("--strict", help="Exit with code 3 if any solver step did not converge. Default: off.")]
OutOpt = Annotated[Optional[Path], typer.Option("--out", help="Result file (HDF5). Default: reports/<specimen-stem>-<command>.h5 "
                                                  "(fly: reports/<specimen-stem>-<maneuver-stem>.h5).")]
PngOpt = Annotated[bool, typer.Option("--png/--no-png", help="Write PNG figures beside the result file.")]
VelocityOpt = Annotated[Optional[float], typer.Option(
    "--velocity", help="Speed [specimen units: ft/s or m/s]; default the rig's.")]
DensityOpt = Annotated[Optional[float], typer.Option(
    "--density", help="Air density [specimen units: slug/ft^3 or kg/m^3]; default the rig's.")]
StallOpt = Annotated[Optional[str], typer.Option(
    "--stall-model", help="paper (default: the seed paper's lifting line) or regularised (smoothed on the "
                          "chord above the stall; docs/theory.md section 2).")]
CoreOpt = Annotated[Optional[str], typer.Option(
    "--core-radius", help="Vortex core radius [reference chords], 0 allowed; 'auto' (default): the "
                          "trailing-edge boundary layer, capped at 0.05 panel widths.")]


@app.command()
def static(
    specimen: SpecimenArg, rig: RigOpt = None, alpha: AlphaOpt = None,
    beta: Annotated[Optional[float], typer.Option("--beta", help="Sideslip [deg]. Default: the rig file's, else 0.")] = None,
    direction: Annotated[Optional[str], typer.Option("--direction", help="up, down or both. Default: the rig file's, else both.")] = None,
    pb2v: Annotated[Optional[float], typer.Option("--pb2v", help="Steady roll rate p b/2V (body axes) [1]. Default: 0.")] = None,
    qc2v: Annotated[Optional[float], typer.Option("--qc2v", help="Steady pitch rate q c/2V [1]. Default: 0.")] = None,
    rb2v: Annotated[Optional[float], typer.Option("--rb2v", help="Steady yaw rate r b/2V [1]. Default: 0.")] = None,
    start: Annotated[Optional[str], typer.Option("--start", help="steady or impulsive. Default: steady.")] = None,
    seed: Annotated[Optional[str], typer.Option("--seed", help="symmetric or asymmetric (adds branch 1). Default: symmetric.")] = None,
    velocity: VelocityOpt = None, density: DensityOpt = None,
    wake_chords: WakeOpt = None, far_wake: FarOpt = None, core_radius: CoreOpt = None, strict: StrictOpt = False,
    out: OutOpt = None, png: PngOpt = True, stall_model: StallOpt = None,
    branches: Annotated[bool, typer.Option(
        "--branches", help="Map every distinct steady solution at each angle, with its stability "
                           "(tunnel.branches), and draw the branch diagram.")] = False,
):
    """Static rig: alpha (and beta) sweeps, up and down, steady rates, impulsive starts."""

    def body():
        from tunnel.runs import run_static

        spec = _load_specimen(specimen)
        changes = dict(alpha_deg=alpha, beta_deg=beta, direction=direction, pb2v=pb2v, qc2v=qc2v, rb2v=rb2v,
                       start=start, seed=seed, velocity=velocity, density=density, wake_chords=wake_chords,
                       far_wake=far_wake, core_radius=core_radius, stall_model=stall_model)
        params = _configure("static", rig, changes, spec, specimen)
        opts = _solver_options(params)
        _assess(params, spec, opts, changes, rig or "the static defaults")
        from tunnel.resources import static_estimate

        _guard(lambda: static_estimate(spec, params, opts))
        _assess(params, spec, opts, changes, rig or "the static defaults", distance=True)
        if branches:
            _static_branches(spec, specimen, params, opts, out, png, strict)
            return
        run, written = _run_and_write("static", run_static, _default_out(specimen, "static", out), png,
                                      specimen=spec, params=params, options=opts, command=_command_line())
        _summary(run, written, strict, [("alpha", "alpha_deg"), ("dir", "direction"), ("branch", "branch"),
                                        ("CL", "CL"), ("CD", "CD"), ("Cm", "Cm"), ("Cl", "Cl"), ("Cn", "Cn")])

    _main(body)


def _static_branches(spec, specimen: Path, params, opts, out, png: bool, strict: bool):
    """`tunnel static --branches`: the branch map, its file and its diagram
    (<out stem>-branches.png)."""
    from tunnel.branches import map_branches
    from tunnel.plots.static import plot_branches

    def fn(progress=None, **kw):
        return map_branches(spec, params.alpha_deg, opts, velocity=params.velocity, density=params.density,
                            beta_deg=params.beta_deg, command=_command_line(), progress=progress)

    target = _default_out(specimen, "static-branches", out)
    run, written = _run_and_write("branches", fn, target, False)
    if png:
        path = target.with_name(f"{target.stem}-branches.png")
        plot_branches(run).savefig(path, dpi=110)
        written.append(path)
    _summary(run, written, strict, [("alpha", "alpha_deg"), ("branch", "branch"), ("CL", "CL"), ("Cl", "Cl"),
                                    ("Cm", "Cm"), ("stable", "stable"), ("growth", "growth"),
                                    ("stalled", "stalled_panels")])


def _oscillation(kind, specimen, rig, alpha, amplitude, frequency, velocity, density, cycles, steps_per_cycle,
                 wake_chords, far_wake, core_radius, strict, out, png, compare, stall_model=None):
    from tunnel.runs import run_oscillation

    spec = _load_specimen(specimen)
    changes = dict(alpha_deg=alpha, amplitude_deg=amplitude, frequency_hz=frequency, velocity=velocity,
                   density=density, cycles=cycles, steps_per_cycle=steps_per_cycle, wake_chords=wake_chords,
                   far_wake=far_wake, core_radius=core_radius, stall_model=stall_model)
    params = _configure(kind, rig, changes, spec, specimen)
    opts = _solver_options(params)
    _assess(params, spec, opts, changes, rig or f"the {kind} defaults")
    target = _default_out(specimen, kind, out)
    data = extra = None
    compared = {}
    if compare is not None:     # checked before the run: a bad data file replaces nothing
        from tunnel.io.tables import check_compare_columns
        from tunnel.reduction import oscillation_columns

        data = _read_data(compare)
        try:
            check_compare_columns(data, oscillation_columns(kind))
        except ValueError as exc:
            _fail(f"{compare}: {exc}")

        def extra(run):
            compared["result"], fig = _compare(run, data, compare)
            return [(f"{target.stem}-vs-{compare.stem}.png", fig)]
    from tunnel.resources import oscillation_estimate

    _guard(lambda: oscillation_estimate(spec, params, opts))
    _assess(params, spec, opts, changes, rig or f"the {kind} defaults", distance=True)
    run, written = _run_and_write(kind, run_oscillation, target, png, extra=extra,
                                  specimen=spec, params=params, options=opts, command=_command_line())
    if kind == "roll-osc":
        cols = [("alpha0", "alpha_deg"), ("Clp+Clbdot sin a", "Clp_plus_Clbetadot_sin_alpha"),
                ("Clb sin a-k2 Clpdot", "Clbeta_sin_alpha_minus_k2_Clpdot"),
                ("Cnp+Cnbdot sin a", "Cnp_plus_Cnbetadot_sin_alpha"), ("Cl mean", "Cl_mean"),
                ("harm.", "harmonic_share"), ("spread", "cycle_spread")]
    else:
        cols = [("alpha0", "alpha_deg"), ("Cmq+Cmadot", "Cmq_plus_Cmalphadot"),
                ("Cma-k2 Cmqdot", "Cmalpha_minus_k2_Cmqdot"), ("CLq+CLadot", "CLq_plus_CLalphadot"),
                ("CL mean", "CL_mean"), ("harm.", "harmonic_share"), ("spread", "cycle_spread")]
    if data is not None:
        _print_compare(compared["result"], written[0], compare)
    _summary(run, written, strict, cols)


def _read_data(path: Path):
    from tunnel.io.tables import read_tunnel_csv

    if path.is_dir():
        _fail(f"{path}: is a directory, not a tunnel-data CSV file")
    try:
        return read_tunnel_csv(path)
    except (ValueError, OSError) as exc:
        _fail(_named(path, exc))


def _compare(run, data, data_path: Path):
    """(comparison, overlay figure) of a run with tunnel data; one line on a mismatch."""
    from tunnel.io.tables import compare
    from tunnel.plots.comparison import plot_compare

    try:
        result = compare(run, data)
    except ValueError as exc:
        _fail(f"{data_path}: {exc}")
    return result, plot_compare(run, data, result)


def _print_compare(result, run_path: Path, data_path: Path) -> None:
    from rich.table import Table

    from tunnel.io.tables import COMPARE_TABLE_COLUMNS, format_compare_table

    table = Table(title=f"{run_path.name} vs {data_path.name}")
    for h in COMPARE_TABLE_COLUMNS:
        table.add_column(h, justify="right")
    for row in format_compare_table(result):
        table.add_row(*[str(x) for x in row])
    _console().print(table)


def _compare_and_print(run, data, data_path: Path, run_path: Path, out: Optional[Path] = None) -> list[Path]:
    """`tunnel compare`: the table and the overlay figure, written as its own output."""
    result, fig = _compare(run, data, data_path)
    _print_compare(result, run_path, data_path)
    target = out or run_path.with_name(f"{run_path.stem}-vs-{data_path.stem}.png")
    return _write_figures(target, lambda staging: fig.savefig(staging / target.name, dpi=110))


def _write_figures(key: Path, draw) -> list[Path]:
    """Figures drawn by ``draw(staging directory)``, installed together through the
    output transaction of ``key`` (its lock; no partial or mixed set)."""
    from tunnel.io.transaction import OutputBusy, Transaction

    try:
        with Transaction(key) as txn:
            _INTERRUPTS.deferred = True
            try:
                draw(txn.staging)
                _INTERRUPTS.check()
                return txn.commit()
            finally:
                _INTERRUPTS.deferred = False
    except OutputBusy as exc:
        _fail(str(exc))
    except OSError as exc:
        _fail(f"{key.parent}: cannot write the figures ({exc.strerror or exc})")


AmpOpt = Annotated[Optional[float], typer.Option("--amplitude", help="Oscillation amplitude [deg]. Default: the rig file's, else "
                                                                 f"{_default('roll-osc', 'amplitude_deg'):g} (roll-osc), {_default('pitch-osc', 'amplitude_deg'):g} (pitch-osc).")]
FreqOpt = Annotated[Optional[float], typer.Option("--frequency", help="Frequency [Hz]. Default: the rig file's, else "
                                                                f"{_default('roll-osc', 'frequency_hz'):g} (roll-osc), {_default('pitch-osc', 'frequency_hz'):g} (pitch-osc).")]
CycOpt = Annotated[Optional[int], typer.Option("--cycles", help="Simulated cycles; the first is discarded [1]. Default: the rig file's, else "
                                                             f"{_default('roll-osc', 'cycles')}.")]
SpcOpt = Annotated[Optional[int], typer.Option("--steps-per-cycle", help="Time steps per cycle [1]. Default: the rig file's, else "
                                                                      f"{_default('roll-osc', 'steps_per_cycle')}.")]
CmpOpt = Annotated[Optional[Path], typer.Option("--compare", help="Tunnel-data CSV to compare against (checked before the run). Default: none.")]


@app.command("roll-osc")
def roll_osc(specimen: SpecimenArg, rig: RigOpt = None, alpha: AlphaOpt = None, amplitude: AmpOpt = None,
             frequency: FreqOpt = None, velocity: VelocityOpt = None, density: DensityOpt = None,
             cycles: CycOpt = None, steps_per_cycle: SpcOpt = None, wake_chords: WakeOpt = None,
             far_wake: FarOpt = None, core_radius: CoreOpt = None, strict: StrictOpt = False, out: OutOpt = None,
             png: PngOpt = True, compare: CmpOpt = None, stall_model: StallOpt = None):
    """Forced roll oscillation about the body x axis: the damping-in-roll curve."""
    _main(lambda: _oscillation("roll-osc", specimen, rig, alpha, amplitude, frequency, velocity, density, cycles,
                               steps_per_cycle, wake_chords, far_wake, core_radius, strict, out, png, compare,
                               stall_model))


@app.command("pitch-osc")
def pitch_osc(specimen: SpecimenArg, rig: RigOpt = None, alpha: AlphaOpt = None, amplitude: AmpOpt = None,
              frequency: FreqOpt = None, velocity: VelocityOpt = None, density: DensityOpt = None,
              cycles: CycOpt = None, steps_per_cycle: SpcOpt = None, wake_chords: WakeOpt = None,
              far_wake: FarOpt = None, core_radius: CoreOpt = None, strict: StrictOpt = False, out: OutOpt = None,
              png: PngOpt = True, compare: CmpOpt = None, stall_model: StallOpt = None):
    """Forced pitch oscillation about the moment centre: pitch damping and loops."""
    _main(lambda: _oscillation("pitch-osc", specimen, rig, alpha, amplitude, frequency, velocity, density, cycles,
                               steps_per_cycle, wake_chords, far_wake, core_radius, strict, out, png, compare,
                               stall_model))


def _check_run(path: Path):
    from tunnel.io.hdf5 import check_run_file, read_run

    if path.is_dir():
        _fail(f"{path}: is a directory, not a result file")
    try:
        check_run_file(path)
        run = read_run(path)
        run.check()
        return run
    except (ValueError, OSError, KeyError, TypeError) as exc:
        _fail(_named(path, exc))


def _named(path: Path, exc: Exception) -> str:
    """``path: message`` on one line, the path only once."""
    from tunnel.config import one_line

    if isinstance(exc, KeyError) and exc.args:
        text = str(exc.args[0])
    else:
        text = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
    msg = one_line(text)
    return msg if msg.startswith(str(path)) else f"{path}: {msg}"


@app.command("compare")
def compare_cmd(run_file: Annotated[Path, typer.Argument(help="Result file (HDF5).")],
                data: Annotated[Path, typer.Argument(help="Tunnel-data CSV.")],
                out: Annotated[Optional[Path], typer.Option("--out", help="Overlay figure (PNG). Default: <run-stem>-vs-<data-stem>.png beside the result file.")] = None):
    """Compare a run with tabulated tunnel data: RMS and largest difference per column, overlay plot."""

    def body():
        target = _figure_target(out, None)
        run = _check_run(run_file)
        table = _read_data(data)
        for p in _compare_and_print(run, table, data, run_file, target):
            _console().print(f"wrote {p}")

    _main(body)


@app.command()
def report(run_file: Annotated[Path, typer.Argument(help="Result file (HDF5).")],
           out: Annotated[Optional[Path], typer.Option("--out", help="Directory for the figures. Default: the result file's directory.")] = None):
    """Redraw every figure of a run from its result file alone."""

    def body():
        from tunnel.plots.render import render_run

        if out is not None and out.exists() and not out.is_dir():
            _fail(f"--out: {str(out)!r} is a file; give the directory for the figures")
        run = _check_run(run_file)
        target = (out or run_file.parent) / run_file.name
        try:
            written = list(_write_figures(target, lambda staging: render_run(run, staging, run_file.stem)))
        except ValueError as exc:
            _fail(_named(run_file, exc))
        for p in written:
            _console().print(f"wrote {p}")

    _main(body)


@app.command()
def validate(specimen: SpecimenArg):
    """Load and check a specimen; print its surfaces and panels."""

    def body():
        from rich.table import Table

        from tunnel.geometry import discretize

        spec = _load_specimen(specimen)
        lat = discretize(spec)
        resources = _validate_resources(spec, lat.n_panels)
        table = Table(title=f"{spec.name} ({spec.units}): S={spec.reference_area:g}, b={spec.reference_span:g}, "
                            f"c={spec.reference_chord:g}")
        for h in ("surface", "kind", "panels", "span", "sections", "mirror pairs"):
            table.add_column(h)
        for k, s in enumerate(spec.surfaces):
            sel = lat.surface == k
            pairs = int(sum(1 for a, b in lat.pairs if sel[a]))
            table.add_row(s.name, s.kind, str(s.n_panels), f"{s.span:g}", ", ".join(sorted(set(s.sections))),
                          str(pairs))
        _console().print(table)
        loads = "lift, section drag and section moment" if spec.section_moment else \
            "lift and section drag (no section moment: [loads] section_moment = false)"
        _console().print(f"panel loads: {loads}", markup=False)
        _console().print(resources)
        _console().print(f"{specimen}: valid ({lat.n_panels} panels)")

    _main(body)


def _validate_resources(spec, n_panels: int):
    """`tunnel validate`: a table of the resource estimates of the default rigs on this
    specimen; exit 2 if even the smallest run (one static angle) does not fit in memory."""
    from rich.table import Table

    from tunnel.config import override, rig_for
    from tunnel.resources import available_memory, format_bytes, oscillation_estimate, static_estimate
    from tunnel.options import SolverOptions

    opts = SolverOptions()
    smallest = static_estimate(spec, override(rig_for("static"), {"alpha_deg": "0", "direction": "up"}), opts,
                               n_panels)
    memory = available_memory()
    if not smallest.memory <= memory:
        _fail(f"{spec.source_path}: surfaces: {n_panels} panels need an estimated "
              f"{format_bytes(smallest.memory)} of memory for a single steady solve, more than the "
              f"{format_bytes(memory)} available")
    table = Table(title=f"resources of the default rigs (available memory {format_bytes(memory)})", box=None)
    for h in ("rig", "cases", "steps", "wake rows", "memory", "segment-point evaluations"):
        table.add_column(h, justify="right")
    rows = [("static", static_estimate(spec, rig_for("static"), opts, n_panels))]
    for kind in ("roll-osc", "pitch-osc"):
        rows.append((kind, oscillation_estimate(spec, rig_for(kind), opts, n_panels)))
    for kind, e in rows:
        table.add_row(kind, str(e.cases), str(e.samples), str(e.wake_rows), format_bytes(e.memory), f"{e.work:.2g}")
    return table


@app.command()
def show(specimen: SpecimenArg,
         out: Annotated[Optional[Path], typer.Option("--out", help="Figure file (PNG). Default: reports/<specimen-stem>-show.png.")] = None,
         wake_chords: WakeOpt = None,
         alpha: Annotated[float, typer.Option("--alpha", help="Angle of attack of the initial wake [deg].")] = 10.0):
    """Draw the panels, control points and the initial wake (paper Figs. 1-2)."""

    def body():
        from tunnel.plots.geometry import plot_specimen

        spec = _load_specimen(specimen)
        changes = {"alpha_deg": alpha, "wake_chords": wake_chords}
        view = _configure("static", None, changes)
        target = _figure_target(out, Path("reports") / f"{specimen.stem}-show.png")
        fig = plot_specimen(spec, alpha_deg=view.alpha_deg[0], wake_chords=_solver_options(view).wake_chords)
        target.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(target, dpi=120)
        _console().print(f"wrote {target}")

    _main(body)


def _figure_target(out: Optional[Path], default: Path, option: str = "--out") -> Path:
    """A PNG file to write: refuse a directory, an empty name or another format."""
    if out is None:
        return default
    if str(out) in ("", ".") or out.is_dir():
        _fail(f"{option}: {str(out)!r} is a directory; give a file name ending in .png")
    if out.suffix.lower() != ".png":
        _fail(f"{option}: {str(out)!r}: the figure is written as PNG; give a name ending in .png")
    return out


def main():  # pragma: no cover - entry point for python -m tunnel
    app()


from tunnel.cli_batch import register as _register_batch  # noqa: E402  (commands defined in their own modules)

_register_batch(app)

from tunnel.cli_flight import register as _register_flight  # noqa: E402

_register_flight(app)

from tunnel.cli_sections import register as _register_sections  # noqa: E402

_register_sections(app)

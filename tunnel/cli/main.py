"""The command line: `tunnel static | roll-osc | pitch-osc | rotary | spin | fly | batch | compare | report | show |
validate | export`.

Each command parses its options, loads through `tunnel.io`, calls one runner,
writes through `tunnel.io`, and prints a summary.  Bad input prints one line
naming the file and key and exits with code 2; with ``--strict`` an
unconverged solver step exits with code 3 (after the file is written, so the
evidence is kept).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

try:  # typer >= 0.25 carries its own copy of click
    from typer._click.exceptions import NoArgsIsHelpError as _NoArgsIsHelp
    from typer._click.exceptions import UsageError as _UsageError
except ImportError:  # pragma: no cover - older typer on click
    from click.exceptions import UsageError as _UsageError

    _NoArgsIsHelp = ()
from typer.core import TyperGroup

from tunnel.cli.console import make_console
from tunnel.cli.execute import run_and_write
from tunnel.cli.exits import fail, run_command
from tunnel.cli.options import (
    AlphaOpt,
    BranchesOpt,
    ControlOpt,
    CoreOpt,
    DensityOpt,
    FarOpt,
    OutOpt,
    PngOpt,
    RigOpt,
    SepOpt,
    SpecimenArg,
    StallOpt,
    StrictOpt,
    VelocityOpt,
    WakeOpt,
    control_option,
    default_of,
)
from tunnel.cli.output import write_figures
from tunnel.cli.setup import SETTINGS, check_out, configure_view, default_out, load_specimen_file, prepare_run
from tunnel.cli.setup import check_run as _check_run
from tunnel.cli.setup import named as _named
from tunnel.cli.summary import summary
from tunnel.config.resources import DEFAULT_MAX_WORK, REFUSE_FACTOR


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
            raise self._one_line(exc) from None

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except _UsageError as exc:
            raise self._one_line(exc) from None


app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    cls=_OneLineUsage,
    help="tunnel: a virtual wind tunnel for aircraft at and beyond the stall.",
)


def _show_version(value: bool):
    if value:
        from tunnel import __version__

        typer.echo(f"tunnel {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", is_eager=True, callback=_show_version, help="Print the version and exit.")
    ] = False,
    max_work: Annotated[
        float,
        typer.Option(
            "--max-work",
            help="Warn before a run that needs more segment-point evaluations than this [1], and refuse "
            f"one that needs more than {REFUSE_FACTOR:g} times it (the resource estimate; "
            "tunnel.config.resources).",
        ),
    ] = DEFAULT_MAX_WORK,
):
    """tunnel: a virtual wind tunnel for aircraft at and beyond the stall."""

    def check():
        if not (math.isfinite(max_work) and max_work > 0):
            fail(f"--max-work: expected a positive number of segment-point evaluations (got {max_work!r})")

    run_command(check)
    SETTINGS["max_work"] = max_work


@app.command()
def static(
    specimen: SpecimenArg,
    rig: RigOpt = None,
    alpha: AlphaOpt = None,
    beta: Annotated[
        float | None, typer.Option("--beta", help="Sideslip [deg]. Default: the rig file's, else 0.")
    ] = None,
    direction: Annotated[
        str | None, typer.Option("--direction", help="up, down or both. Default: the rig file's, else both.")
    ] = None,
    pb2v: Annotated[
        float | None, typer.Option("--pb2v", help="Steady roll rate p b/2V (body axes) [1]. Default: 0.")
    ] = None,
    qc2v: Annotated[float | None, typer.Option("--qc2v", help="Steady pitch rate q c/2V [1]. Default: 0.")] = None,
    rb2v: Annotated[float | None, typer.Option("--rb2v", help="Steady yaw rate r b/2V [1]. Default: 0.")] = None,
    start: Annotated[str | None, typer.Option("--start", help="steady or impulsive. Default: steady.")] = None,
    seed: Annotated[
        str | None, typer.Option("--seed", help="symmetric or asymmetric (adds branch 1). Default: symmetric.")
    ] = None,
    tail_incidence: Annotated[
        float | None,
        typer.Option(
            "--tail-incidence",
            help="Incidence of the all-moving surface named 'tail' [deg], the pitch control as in tunnel fly. "
            "Default: the rig file's, else the specimen's.",
        ),
    ] = None,
    velocity: VelocityOpt = None,
    density: DensityOpt = None,
    control: ControlOpt = None,
    wake_chords: WakeOpt = None,
    far_wake: FarOpt = None,
    core_radius: CoreOpt = None,
    strict: StrictOpt = False,
    out: OutOpt = None,
    png: PngOpt = True,
    stall_model: StallOpt = None,
    separation: SepOpt = None,
    branches: Annotated[
        bool,
        typer.Option(
            "--branches",
            help="Map every distinct steady solution at each angle, with its stability "
            "(tunnel.rigs.branches), and draw the branch diagram.",
        ),
    ] = False,
):
    """Static rig: alpha (and beta) sweeps, up and down, steady rates, impulsive starts."""

    def body():
        changes = dict(
            alpha_deg=alpha,
            beta_deg=beta,
            direction=direction,
            pb2v=pb2v,
            qc2v=qc2v,
            rb2v=rb2v,
            start=start,
            seed=seed,
            tail_incidence_deg=tail_incidence,
            velocity=velocity,
            density=density,
            wake_chords=wake_chords,
            far_wake=far_wake,
            core_radius=core_radius,
            stall_model=stall_model,
            separation=separation,
            controls=control_option(control),
        )
        prepared = prepare_run("static", specimen, rig, changes, figures=png and not branches, branches=branches)
        if branches:
            _no_branches_with_controls(prepared.config, str(rig) if rig else "the static defaults")
            if prepared.config.tail_incidence_deg is not None:
                fail("--tail-incidence: not with --branches (the branch map uses the specimen's tail)")
            _static_branches(prepared, specimen, out, png, strict)
            return
        columns = [
            ("alpha", "alpha_deg"),
            ("dir", "direction"),
            ("branch", "branch"),
            ("CL", "CL"),
            ("CD", "CD"),
            ("Cm", "Cm"),
            ("Cl", "Cl"),
            ("Cn", "Cn"),
        ]
        run, written = run_and_write("static", prepared, default_out(specimen, "static", out), png, columns=columns)
        summary(run, written, strict, columns, prepared.estimate)

    run_command(body)


def _static_branches(prepared, specimen: Path, out, png: bool, strict: bool):
    """`tunnel static --branches`: the branch map, its file and its diagram
    (<out stem>-branches.png)."""
    from tunnel.plots.static import plot_branches

    target = default_out(specimen, "static-branches", out)
    run, written = run_and_write("branches", prepared, target, False, branches=True)
    if png:
        path = target.with_name(f"{target.stem}-branches.png")
        plot_branches(run).savefig(path, dpi=110)
        written.append(path)
    summary(
        run,
        written,
        strict,
        [
            ("alpha", "alpha_deg"),
            ("branch", "branch"),
            ("CL", "CL"),
            ("Cl", "Cl"),
            ("Cm", "Cm"),
            ("stable", "stable"),
            ("growth", "growth"),
            ("stalled", "stalled_panels"),
        ],
        prepared.estimate,
    )


#: The summary's columns of each oscillation rig: (title, reduction column).
OSCILLATION_COLUMNS = {
    "roll-osc": [
        ("alpha0", "alpha_deg"),
        ("Clp+Clbdot sin a", "Clp_plus_Clbetadot_sin_alpha"),
        ("Clb sin a-k2 Clpdot", "Clbeta_sin_alpha_minus_k2_Clpdot"),
        ("Cnp+Cnbdot sin a", "Cnp_plus_Cnbetadot_sin_alpha"),
        ("Cl mean", "Cl_mean"),
        ("harm.", "harmonic_share"),
        ("spread", "cycle_spread"),
        ("damp. s.e.", "Clp_plus_Clbetadot_sin_alpha_sem"),
    ],
    "pitch-osc": [
        ("alpha0", "alpha_deg"),
        ("Cmq+Cmadot", "Cmq_plus_Cmalphadot"),
        ("Cma-k2 Cmqdot", "Cmalpha_minus_k2_Cmqdot"),
        ("CLq+CLadot", "CLq_plus_CLalphadot"),
        ("CL mean", "CL_mean"),
        ("harm.", "harmonic_share"),
        ("spread", "cycle_spread"),
        ("damp. s.e.", "Cmq_plus_Cmalphadot_sem"),
    ],
}


def _oscillation(
    kind,
    specimen,
    rig,
    alpha,
    amplitude,
    frequency,
    velocity,
    density,
    cycles,
    steps_per_cycle,
    wake_chords,
    far_wake,
    core_radius,
    strict,
    out,
    png,
    compare,
    stall_model=None,
    separation=None,
    branches=False,
    discard_cycles=None,
    control=None,
):
    changes = dict(
        alpha_deg=alpha,
        amplitude_deg=amplitude,
        frequency_hz=frequency,
        velocity=velocity,
        density=density,
        cycles=cycles,
        discard_cycles=discard_cycles,
        steps_per_cycle=steps_per_cycle,
        wake_chords=wake_chords,
        far_wake=far_wake,
        core_radius=core_radius,
        stall_model=stall_model,
        separation=separation,
        controls=control_option(control),
    )
    prepared = prepare_run(kind, specimen, rig, changes, figures=png, branches=branches)
    target = default_out(specimen, kind, out)
    data = extra = None
    compared = {}
    if compare is not None:  # checked before the run: a bad data file replaces nothing
        from tunnel.results.comparison import check_compare_columns
        from tunnel.results.reduction import oscillation_columns

        data = _read_data(compare)
        try:
            check_compare_columns(data, oscillation_columns(kind))
        except ValueError as exc:
            fail(f"{compare}: {exc}")

        def extra(run):
            compared["result"], fig = _compare(run, data, compare)
            return [(f"{target.stem}-vs-{compare.stem}.png", fig)]

    if branches:
        _no_branches_with_controls(prepared.config, str(rig) if rig else f"the {kind} defaults")
    cols = OSCILLATION_COLUMNS[kind]
    run, written = run_and_write(
        kind, prepared, target, png, extra=extra, branches=branches, columns=cols, inputs=(compare,)
    )
    if data is not None:
        _print_compare(compared["result"], written[0], compare)
    summary(run, written, strict, cols, prepared.estimate)


def _no_branches_with_controls(params, source: str) -> None:
    """--branches maps the undeflected specimen's branches: refused with control deflections
    (one line, exit 2) rather than compared against the wrong map."""
    if getattr(params, "controls", None):
        fail(
            f"--branches: the branch map is of the specimen without deflections; {source} or --control deflects "
            f"{', '.join(params.controls)} (run without --branches, or without the deflections)"
        )


def _read_data(path: Path):
    from tunnel.io.tables import read_tunnel_csv

    if path.is_dir():
        fail(f"{path}: is a directory, not a tunnel-data CSV file")
    try:
        return read_tunnel_csv(path)
    except (ValueError, OSError) as exc:
        fail(_named(path, exc))


def _compare(run, data, data_path: Path):
    """(comparison, overlay figure) of a run with tunnel data; one line on a mismatch."""
    from tunnel.plots.comparison import plot_compare
    from tunnel.results.comparison import compare

    try:
        result = compare(run, data)
    except ValueError as exc:
        fail(f"{data_path}: {exc}")
    return result, plot_compare(run, data, result)


def _print_compare(result, run_path: Path, data_path: Path) -> None:
    from rich.table import Table

    from tunnel.results.comparison import COMPARE_TABLE_COLUMNS, format_compare_table

    table = Table(title=f"{run_path.name} vs {data_path.name}")
    for h in COMPARE_TABLE_COLUMNS:
        table.add_column(h, justify="right")
    for row in format_compare_table(result):
        table.add_row(*[str(x) for x in row])
    make_console().print(table)


def _compare_target(run_path: Path, data_path: Path, out: Path | None = None) -> Path:
    """`tunnel compare`'s figure: ``out``, else ``<run-stem>-vs-<data-stem>.png`` beside the result."""
    return out or run_path.with_name(f"{run_path.stem}-vs-{data_path.stem}.png")


def _compare_and_print(run, data, data_path: Path, run_path: Path, out: Path | None = None) -> list[Path]:
    """`tunnel compare`: the table and the overlay figure, written as its own output."""
    result, fig = _compare(run, data, data_path)
    _print_compare(result, run_path, data_path)
    target = _compare_target(run_path, data_path, out)
    return write_figures(target, lambda staging: fig.savefig(staging / target.name, dpi=110))


AmpOpt = Annotated[
    float | None,
    typer.Option(
        "--amplitude",
        help="Oscillation amplitude [deg]. Default: the rig file's, else "
        f"{default_of('roll-osc', 'amplitude_deg'):g} (roll-osc), "
        f"{default_of('pitch-osc', 'amplitude_deg'):g} (pitch-osc).",
    ),
]
FreqOpt = Annotated[
    float | None,
    typer.Option(
        "--frequency",
        help="Frequency [Hz]. Default: the rig file's, else "
        f"{default_of('roll-osc', 'frequency_hz'):g} (roll-osc), "
        f"{default_of('pitch-osc', 'frequency_hz'):g} (pitch-osc).",
    ),
]
CycOpt = Annotated[
    int | None,
    typer.Option(
        "--cycles",
        help="Simulated cycles, the discarded ones included [1]. Default: the rig file's, else "
        f"{default_of('roll-osc', 'cycles')}.",
    ),
]
DiscardOpt = Annotated[
    int | None,
    typer.Option(
        "--discard-cycles",
        help="Leading cycles dropped as transient before the reduction [1]. "
        "Default: the rig file's, else "
        f"{default_of('roll-osc', 'discard_cycles')}.",
    ),
]
SpcOpt = Annotated[
    int | None,
    typer.Option(
        "--steps-per-cycle",
        help=f"Time steps per cycle [1]. Default: the rig file's, else {default_of('roll-osc', 'steps_per_cycle')}.",
    ),
]
CmpOpt = Annotated[
    Path | None,
    typer.Option("--compare", help="Tunnel-data CSV to compare against (checked before the run). Default: none."),
]


@app.command("roll-osc")
def roll_osc(
    specimen: SpecimenArg,
    rig: RigOpt = None,
    alpha: AlphaOpt = None,
    amplitude: AmpOpt = None,
    frequency: FreqOpt = None,
    velocity: VelocityOpt = None,
    density: DensityOpt = None,
    control: ControlOpt = None,
    cycles: CycOpt = None,
    discard_cycles: DiscardOpt = None,
    steps_per_cycle: SpcOpt = None,
    wake_chords: WakeOpt = None,
    far_wake: FarOpt = None,
    core_radius: CoreOpt = None,
    strict: StrictOpt = False,
    out: OutOpt = None,
    png: PngOpt = True,
    compare: CmpOpt = None,
    stall_model: StallOpt = None,
    separation: SepOpt = None,
    branches: BranchesOpt = False,
):
    """Forced roll oscillation about the body x axis: the damping-in-roll curve."""
    run_command(
        lambda: _oscillation(
            "roll-osc",
            specimen,
            rig,
            alpha,
            amplitude,
            frequency,
            velocity,
            density,
            cycles,
            steps_per_cycle,
            wake_chords,
            far_wake,
            core_radius,
            strict,
            out,
            png,
            compare,
            stall_model,
            separation,
            branches,
            discard_cycles,
            control,
        )
    )


@app.command("pitch-osc")
def pitch_osc(
    specimen: SpecimenArg,
    rig: RigOpt = None,
    alpha: AlphaOpt = None,
    amplitude: AmpOpt = None,
    frequency: FreqOpt = None,
    velocity: VelocityOpt = None,
    density: DensityOpt = None,
    control: ControlOpt = None,
    cycles: CycOpt = None,
    discard_cycles: DiscardOpt = None,
    steps_per_cycle: SpcOpt = None,
    wake_chords: WakeOpt = None,
    far_wake: FarOpt = None,
    core_radius: CoreOpt = None,
    strict: StrictOpt = False,
    out: OutOpt = None,
    png: PngOpt = True,
    compare: CmpOpt = None,
    stall_model: StallOpt = None,
    separation: SepOpt = None,
    branches: BranchesOpt = False,
):
    """Forced pitch oscillation about the moment centre: pitch damping and loops."""
    run_command(
        lambda: _oscillation(
            "pitch-osc",
            specimen,
            rig,
            alpha,
            amplitude,
            frequency,
            velocity,
            density,
            cycles,
            steps_per_cycle,
            wake_chords,
            far_wake,
            core_radius,
            strict,
            out,
            png,
            compare,
            stall_model,
            separation,
            branches,
            discard_cycles,
            control,
        )
    )


@app.command("compare")
def compare_cmd(
    run_file: Annotated[Path, typer.Argument(help="Result file (HDF5).")],
    data: Annotated[Path, typer.Argument(help="Tunnel-data CSV.")],
    out: Annotated[
        Path | None,
        typer.Option(
            "--out", help="Overlay figure (PNG). Default: <run-stem>-vs-<data-stem>.png beside the result file."
        ),
    ] = None,
):
    """Compare a run with tabulated tunnel data: RMS and largest difference per column, overlay plot."""

    def body():
        target = _figure_target(out, None)
        run = _check_run(run_file)
        table = _read_data(data)
        _check_figure_out(_compare_target(run_file, data, target), [run_file, data])
        for p in _compare_and_print(run, table, data, run_file, target):
            make_console().print(f"wrote {p}")

    run_command(body)


@app.command()
def report(
    run_file: Annotated[Path, typer.Argument(help="Result file (HDF5).")],
    out: Annotated[
        Path | None, typer.Option("--out", help="Directory for the figures. Default: the result file's directory.")
    ] = None,
):
    """Redraw every figure of a run from its result file alone."""

    def body():
        from tunnel.plots.render import render_run

        if out is not None and out.exists() and not out.is_dir():
            fail(f"--out: {str(out)!r} is a file; give the directory for the figures")
        run = _check_run(run_file)
        target = (out or run_file.parent) / run_file.name
        try:
            written = list(write_figures(target, lambda staging: render_run(run, staging, run_file.stem)))
        except ValueError as exc:
            fail(_named(run_file, exc))
        for p in written:
            make_console().print(f"wrote {p}")

    run_command(body)


@app.command()
def validate(specimen: SpecimenArg):
    """Load and check a specimen; print its surfaces and panels."""

    def body():
        from rich.table import Table

        from tunnel.aero.geometry import discretize

        spec = load_specimen_file(specimen)
        lat = discretize(spec)
        resources = _validate_resources(spec, lat.n_panels)
        table = Table(
            title=f"{spec.name} ({spec.units}): S={spec.reference_area:g}, b={spec.reference_span:g}, "
            f"c={spec.reference_chord:g}"
        )
        for h in ("surface", "kind", "panels", "span", "sections", "mirror pairs"):
            table.add_column(h)
        for k, s in enumerate(spec.surfaces):
            sel = lat.surface == k
            pairs = int(sum(1 for a, b in lat.pairs if sel[a]))
            table.add_row(
                s.name, s.kind, str(s.n_panels), f"{s.span:g}", ", ".join(sorted(set(s.sections))), str(pairs)
            )
        make_console().print(table)
        loads = (
            "lift, section drag and section moment"
            if spec.section_moment
            else "lift and section drag (no section moment: [loads] section_moment = false)"
        )
        make_console().print(f"panel loads: {loads}", markup=False)
        if spec.model:
            stated = ", ".join(f"{k} = {v!r}" for k, v in spec.model.items())
            make_console().print(f"model: {stated} ([model]; a rig key or an option overrides it)", markup=False)
        make_console().print(resources)
        make_console().print(f"{specimen}: valid ({lat.n_panels} panels)")

    run_command(body)


def _validate_resources(spec, n_panels: int):
    """`tunnel validate`: a table of the resource estimates of the default rigs on this
    specimen; exit 2 if even the smallest run (one static angle) does not fit in memory."""
    from rich.table import Table

    from tunnel.aero.options import SolverOptions
    from tunnel.config.resources import (
        available_memory,
        format_bytes,
        oscillation_estimate,
        rotary_estimate,
        static_estimate,
    )
    from tunnel.config.rigs import override, rig_for

    opts = SolverOptions()
    smallest = static_estimate(spec, override(rig_for("static"), {"alpha_deg": "0", "direction": "up"}), opts, n_panels)
    memory = available_memory()
    if not smallest.memory <= memory:
        fail(
            f"{spec.source_path}: surfaces: {n_panels} panels need an estimated "
            f"{format_bytes(smallest.memory)} of memory for a single steady solve, more than the "
            f"{format_bytes(memory)} available"
        )
    table = Table(title=f"resources of the default rigs (available memory {format_bytes(memory)})", box=None)
    for h in ("rig", "cases", "steps", "wake rows", "memory", "segment-point evaluations"):
        table.add_column(h, justify="right")
    rows = [("static", static_estimate(spec, rig_for("static"), opts, n_panels))]
    for kind in ("roll-osc", "pitch-osc"):
        rows.append((kind, oscillation_estimate(spec, rig_for(kind), opts, n_panels)))
    rows.append(("rotary", rotary_estimate(spec, rig_for("rotary"), opts, n_panels)))
    for kind, e in rows:
        marched = str(e.cases) if e.lanes == "case(s)" else f"{e.cases} {e.lanes.replace('(s)', 's')}"
        table.add_row(kind, marched, str(e.samples), str(e.wake_rows), format_bytes(e.memory), f"{e.work:.2g}")
    return table


#: `tunnel show`: the longest initial wake drawn [reference chords]; the figure draws a row per
#: chord, and far beyond the default's 8 chords the rows merge into a line (1e12 asked for 7 TiB)
SHOW_MAX_WAKE_CHORDS = 1000.0


@app.command()
def show(
    specimen: SpecimenArg,
    out: Annotated[
        Path | None, typer.Option("--out", help="Figure file (PNG). Default: reports/<specimen-stem>-show.png.")
    ] = None,
    wake_chords: WakeOpt = None,
    alpha: Annotated[float, typer.Option("--alpha", help="Angle of attack of the initial wake [deg].")] = 10.0,
):
    """Draw the panels, control points and the initial wake (paper Figs. 1-2)."""

    def body():
        from tunnel.plots.geometry import plot_specimen

        spec = load_specimen_file(specimen)
        from tunnel.config.rigs import solver_options

        changes = {"alpha_deg": alpha, "wake_chords": wake_chords}
        view = configure_view("static", changes, "the static defaults")
        shown = solver_options(view).wake_chords  # one row per chord (`tunnel.plots.geometry.plot_specimen`)
        if not shown <= SHOW_MAX_WAKE_CHORDS:
            fail(
                f"--wake-chords: the figure would draw {shown:.3g} wake rows, one per chord (at most "
                f"{SHOW_MAX_WAKE_CHORDS:g}); give a shorter wake"
            )
        target = _check_figure_out(_figure_target(out, Path("reports") / f"{specimen.stem}-show.png"), [specimen])

        def draw(staging: Path) -> None:
            fig = plot_specimen(spec, alpha_deg=view.alpha_deg[0], wake_chords=shown)
            fig.savefig(staging / target.name, dpi=120)

        for p in write_figures(target, draw):  # the figure replaced whole, as the other commands' are
            make_console().print(f"wrote {p}")

    run_command(body)


def _check_figure_out(target: Path, inputs: list[Path]) -> Path:
    """A figure file checked before any work (`tunnel.cli.setup.check_out`): not one of the
    command's ``inputs``, and its directory writable (else ``<dir>: cannot write the figures``,
    as `tunnel.cli.output.write_figures` says)."""
    return check_out(target, "--out", inputs, figures=False, what="the figures", where=target.parent)


def _figure_target(out: Path | None, default: Path, option: str = "--out") -> Path:
    """A PNG file to write: refuse a directory, an empty name or another format."""
    if out is None:
        return default
    if str(out) in ("", ".") or out.is_dir():
        fail(f"{option}: {str(out)!r} is a directory; give a file name ending in .png")
    if out.suffix.lower() != ".png":
        fail(f"{option}: {str(out)!r}: the figure is written as PNG; give a name ending in .png")
    return out


from tunnel.cli.batch import register as _register_batch  # noqa: E402  (commands defined in their own modules)

_register_batch(app)

from tunnel.cli.flight import register as _register_flight  # noqa: E402

_register_flight(app)

from tunnel.cli.sections import register as _register_sections  # noqa: E402

_register_sections(app)

from tunnel.cli.imports import register as _register_import  # noqa: E402

_register_import(app)

from tunnel.cli.rotary import register as _register_rotary  # noqa: E402

_register_rotary(app)

from tunnel.cli.export import register as _register_export  # noqa: E402

_register_export(app)

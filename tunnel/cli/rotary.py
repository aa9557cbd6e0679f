"""Rotary-balance commands: ``tunnel rotary`` and ``tunnel spin`` (added to the app by `register`).

``tunnel rotary SPECIMEN [--rig FILE] [--alpha LIST] [--beta LIST] [--omega LIST] ...`` prepares
the rotary balance as every rig command does (`tunnel.cli.setup.prepare_run`, i.e.
`tunnel.api.prepare`), runs it through `tunnel.run` (`tunnel.rigs.rotary.run_rotary`) and writes
``reports/<specimen-stem>-rotary.h5`` with its figures.

``tunnel spin SPECIMEN [--rotary FILE.h5] [--spin-density RHO | --altitude H] [--fly S] ...`` finds the
steady spins (`tunnel.flight.spin.spin_modes`) from a rotary result file, or from a rotary run it
makes first (then written as ``tunnel rotary`` writes it), prints them and draws the balances
(``<stem>-spin.png`` beside the rotary file); ``--fly S`` flies S seconds of free flight from
each mode and prints how far the airplane moves from it.
"""

import math
from pathlib import Path
from typing import Annotated

import typer

#: The defaults of a spin analysis's own rotary run: the rig's grid with sideslips on both
#: sides of zero (the roll and yaw balance go through a small sideslip).
SPIN_BETA_DEG = "-5,0,5"


def register(app: typer.Typer) -> None:
    """Add the ``rotary`` and ``spin`` commands to a typer app."""
    from tunnel.cli.options import (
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
        VelocityOpt,
        WakeOpt,
        default_of,
    )

    StrictOpt = Annotated[
        bool,
        typer.Option(
            "--strict",
            help="Exit with code 3 if any solver step did not converge or any case did not settle. Default: off.",
        ),
    ]
    RotAlphaOpt = Annotated[
        str | None,
        typer.Option(
            "--alpha",
            help="Angles of attack held while coning: start:stop:step (stop included) or a comma list [deg]. "
            f"Default: the rig file's, else {default_of('rotary', 'alpha_deg')}.",
        ),
    ]
    BetaListOpt = Annotated[
        str | None,
        typer.Option(
            "--beta",
            help="Sideslips held while coning, a list as --alpha [deg], each within -90..90. "
            "Default: the rig file's, else 0.",
        ),
    ]
    SpinBetaOpt = Annotated[
        str | None,
        typer.Option(
            "--beta",
            help="Sideslips held while coning in the rotary run made first, a list as --alpha [deg], each "
            f"within -90..90 (the spin balance needs both sides of 0). Default: the rig file's, else "
            f"{SPIN_BETA_DEG}.",
        ),
    ]
    OmegaOpt = Annotated[
        str | None,
        typer.Option(
            "--omega",
            help="Rates Omega b/2V of the coning about the velocity vector, a list as --alpha [1]; > 0 a right "
            f"spin (clockwise seen from behind). Default: the rig file's, else {_range_text('omega_b2v')}.",
        ),
    ]
    SpcOpt = Annotated[
        int | None,
        typer.Option(
            "--steps-per-chord",
            help="Time steps per reference chord flown [1]: dt = c_ref / (N V). "
            f"Default: the rig file's, else {default_of('rotary', 'steps_per_chord')}.",
        ),
    ]
    LengthsOpt = Annotated[
        float | None,
        typer.Option(
            "--wake-lengths",
            help="Distance flown, in retained wake lengths (--wake-chords) [1], at least 2. "
            f"Default: the rig file's, else {default_of('rotary', 'wake_lengths'):g}.",
        ),
    ]
    SettleOpt = Annotated[
        float | None,
        typer.Option(
            "--settle-tolerance",
            help="A case has settled when no body-axis coefficient changed by more than this over the "
            "last retained wake length [1]. Default: the rig file's, else "
            f"{default_of('rotary', 'settle_tolerance'):g}.",
        ),
    ]

    @app.command()
    def rotary(
        specimen: SpecimenArg,
        rig: RigOpt = None,
        alpha: RotAlphaOpt = None,
        beta: BetaListOpt = None,
        omega: OmegaOpt = None,
        velocity: VelocityOpt = None,
        density: DensityOpt = None,
        steps_per_chord: SpcOpt = None,
        wake_lengths: LengthsOpt = None,
        settle_tolerance: SettleOpt = None,
        control: ControlOpt = None,
        wake_chords: WakeOpt = None,
        far_wake: FarOpt = None,
        core_radius: CoreOpt = None,
        stall_model: StallOpt = None,
        separation: SepOpt = None,
        strict: StrictOpt = False,
        out: OutOpt = None,
        png: PngOpt = True,
    ):
        """Rotary balance: the model cones about the velocity vector at each alpha, beta and Omega b/2V."""
        from tunnel.cli.exits import run_command

        def body():
            changes = _changes(
                alpha, beta, omega, velocity, density, steps_per_chord, wake_lengths, settle_tolerance,
                wake_chords, far_wake, core_radius, stall_model, separation, control,
            )  # fmt: skip
            run, written, prepared = _run_rotary(specimen, rig, changes, out, png)
            _rotary_summary(run, written, strict, estimate=prepared.estimate)

        run_command(body)

    @app.command()
    def spin(
        specimen: SpecimenArg,
        rotary_file: Annotated[
            Path | None,
            typer.Option(
                "--rotary",
                help="A rotary result file (tunnel rotary) to analyse. Default: none, a rotary run is made "
                f"first (the rotary options below; sideslips {SPIN_BETA_DEG} deg unless --beta is given).",
            ),
        ] = None,
        spin_density: Annotated[
            float | None,
            typer.Option(
                "--spin-density",
                help="Air density of the spin [specimen units: slug/ft^3 or kg/m^3]. "
                "Default: the rotary run's density, else the ISA density at --altitude.",
            ),
        ] = None,
        altitude: Annotated[
            float | None,
            typer.Option(
                "--altitude",
                help="Altitude of the spin [specimen length: ft or m], for the ISA density. "
                "Default: none (the rotary run's density).",
            ),
        ] = None,
        fly: Annotated[
            float | None,
            typer.Option(
                "--fly",
                help="Fly this many seconds of free flight from each mode (tunnel fly's model) and print "
                "the largest departure from it after the first second [s]. Default: none.",
            ),
        ] = None,
        rig: RigOpt = None,
        alpha: RotAlphaOpt = None,
        beta: SpinBetaOpt = None,
        omega: OmegaOpt = None,
        velocity: VelocityOpt = None,
        density: DensityOpt = None,
        steps_per_chord: SpcOpt = None,
        wake_lengths: LengthsOpt = None,
        settle_tolerance: SettleOpt = None,
        control: ControlOpt = None,
        wake_chords: WakeOpt = None,
        far_wake: FarOpt = None,
        core_radius: CoreOpt = None,
        stall_model: StallOpt = None,
        separation: SepOpt = None,
        strict: StrictOpt = False,
        out: OutOpt = None,
        png: PngOpt = True,
    ):
        """Steady spins: the equilibria of the rotary data and the mass properties, with their stability."""
        from tunnel.cli.exits import fail, run_command
        from tunnel.cli.setup import load_specimen_file

        def body():
            spec = load_specimen_file(specimen)
            if spec.mass is None:
                fail(f"{specimen}: mass: the spin analysis needs a [mass] block")
            if spin_density is not None and altitude is not None:
                fail("--spin-density, --altitude: give one of them")
            if rotary_file is not None:
                given = [
                    name
                    for name, value in (
                        ("--rig", rig),
                        ("--alpha", alpha),
                        ("--beta", beta),
                        ("--omega", omega),
                        ("--velocity", velocity),
                        ("--density", density),
                        ("--steps-per-chord", steps_per_chord),
                        ("--wake-lengths", wake_lengths),
                        ("--settle-tolerance", settle_tolerance),
                        ("--wake-chords", wake_chords),
                        ("--far-wake", far_wake),
                        ("--core-radius", core_radius),
                        ("--stall-model", stall_model),
                        ("--separation", separation),
                        ("--control", control),
                        ("--out", out),
                    )  # fmt: skip
                    if value is not None
                ]
                if given:
                    fail(f"{given[0]}: a rotary run's option, but --rotary gives the data (run nothing)")
            _check_spin_options(spec, spin_density, altitude, fly)
            if rotary_file is not None:
                run = _read_rotary(rotary_file)
                analysis = _spin_analysis(spec, run, rotary_file, spin_density, altitude)
                if png:
                    _spin_figure(run, analysis, rotary_file)
            else:
                changes = _changes(
                    alpha, beta if beta is not None else (None if rig is not None else SPIN_BETA_DEG), omega,
                    velocity, density, steps_per_chord, wake_lengths, settle_tolerance, wake_chords, far_wake,
                    core_radius, stall_model, separation, control,
                )  # fmt: skip
                found = {}
                target = out if out is not None else Path("reports") / f"{specimen.stem}-rotary.h5"

                def spin_figure(run):  # the spin figure in the rotary run's own output transaction
                    found["analysis"] = _spin_analysis(spec, run, target, spin_density, altitude)
                    if not png:
                        return []
                    return [(f"{target.stem}-spin.png", _spin_figure_of(run, found["analysis"]))]

                run, written, prepared = _run_rotary(
                    specimen, rig, changes, out, png, extra=spin_figure, check=_straddles
                )
                _rotary_summary(run, written, strict, table=False, estimate=prepared.estimate)
                analysis = found["analysis"]
            _spin_report(spec, run, analysis)
            if fly:
                _fly_checks(spec, run, analysis["modes"], analysis["density"], fly)

        run_command(body)


def _range_text(key: str) -> str:
    """A rotary default list as start:stop:step (from its one definition, `tunnel.config.rigs.RotaryRig`)."""
    from tunnel.config.rigs import rig_for

    v = [float(x) for x in getattr(rig_for("rotary"), key)]
    step = round(v[1] - v[0], 10) if len(v) > 1 else 0.0
    return f"{v[0]:g}:{v[-1]:g}:{step:g}"


def _changes(
    alpha, beta, omega, velocity, density, steps_per_chord, wake_lengths, settle_tolerance,
    wake_chords, far_wake, core_radius, stall_model, separation, control,
) -> dict:  # fmt: skip
    from tunnel.cli.options import control_option

    return dict(
        alpha_deg=alpha,
        beta_deg=beta,
        omega_b2v=omega,
        velocity=velocity,
        density=density,
        steps_per_chord=steps_per_chord,
        wake_lengths=wake_lengths,
        settle_tolerance=settle_tolerance,
        wake_chords=wake_chords,
        far_wake=far_wake,
        core_radius=core_radius,
        stall_model=stall_model,
        separation=separation,
        controls=control_option(control),
    )


def _run_rotary(specimen: Path, rig, changes: dict, out, png: bool, *, extra=None, check=None):
    """Prepare (`tunnel.cli.setup.prepare_run`: configuration, checks, estimate), run and write
    a rotary run, as the other rig commands do.

    ``check(config)``: a further check of the configuration before the run; ``extra(run)``:
    more figures [(file name, Figure)] written in the run's output transaction.  Returns
    (run record, written paths, the prepared run)."""
    from tunnel.cli.execute import run_and_write
    from tunnel.cli.setup import default_out, prepare_run

    prepared = prepare_run("rotary", specimen, rig, changes, figures=png)
    if check is not None:
        check(prepared.config)
    run, written = run_and_write("rotary", prepared, default_out(specimen, "rotary", out), png, extra=extra)
    return run, written, prepared


def _rotary_summary(run, written, strict: bool, table: bool = True, estimate=None) -> None:
    """The summary table (every case) with the run's resource ``estimate``, the unsettled cases,
    and --strict (exit 3 on either)."""
    from tunnel.cli.console import make_console
    from tunnel.cli.exits import EXIT_UNCONVERGED, Failure
    from tunnel.cli.summary import summary

    columns = [
        ("alpha", "alpha_deg"),
        ("beta", "beta_deg"),
        ("W=Ob/2V", "omega_b2v"),
        ("CX", "CX"),
        ("CY", "CY"),
        ("CZ", "CZ"),
        ("Cl", "Cl"),
        ("Cm", "Cm"),
        ("Cn", "Cn"),
        ("settled", "settled"),
    ]
    if table:
        summary(run, written, False, columns, estimate)
    else:
        for p in written:
            make_console().print(f"wrote {p}")
    red = run.reduction
    unsettled = int(sum(1 for s in red["settled"] if not s))
    unconverged = sum(1 for c in run.cases if not c.attrs["converged"])
    console = make_console()
    if unsettled:
        worst = max(float(x) for x in red["settle_change"])
        console.print(
            f"[red]{unsettled} case(s) did not settle[/red]: a coefficient changed by up to {worst:.2g} over the "
            f"last retained wake length (settle_tolerance {run.rig['settle_tolerance']:g}); fly more with "
            "--wake-lengths"
        )
    if not table and unconverged:
        console.print(f"[red]{unconverged} case(s) had solver steps that did not converge[/red] (solver/ in the file)")
    if strict and (unsettled or unconverged):
        raise Failure(f"--strict: {unconverged} case(s) did not converge, {unsettled} did not settle", EXIT_UNCONVERGED)


def _read_rotary(path: Path):
    from tunnel.cli.exits import fail
    from tunnel.cli.setup import check_run

    run = check_run(path)
    if run.rig_kind != "rotary":
        fail(f"{path}: rig: not a rotary run (rig kind {run.rig_kind!r})")
    return run


def _check_spin_options(spec, spin_density, altitude, fly) -> None:
    """The spin's own options, refused before anything runs."""
    from tunnel.cli.exits import fail

    if spin_density is not None and altitude is not None:
        fail("--spin-density, --altitude: give one of them")
    if altitude is not None:
        from tunnel.config.rigs import check_altitude

        try:
            check_altitude(altitude, spec.units)
        except ValueError as exc:
            fail(f"--altitude: {exc}")
    if spin_density is not None and not (math.isfinite(spin_density) and spin_density > 0):
        fail(f"--spin-density: must be a finite number > 0 (got {spin_density!r})")
    if fly is not None and not (math.isfinite(fly) and fly > 1.0):
        fail(f"--fly: must be a number of seconds > 1 (got {fly!r})")


def _straddles(params) -> None:
    """A spin analysis's own rotary run needs sideslips on both sides of zero."""
    from tunnel.cli.exits import fail

    b = sorted(params.beta_deg)
    if not (b[0] < 0.0 < b[-1]):
        fail(
            "--beta: the spin analysis balances roll and yaw through sideslip: give sideslips on both sides of 0 "
            f"(default {SPIN_BETA_DEG})"
        )


def _spin_analysis(spec, run, key: Path, spin_density, altitude) -> dict:
    """The grid, density, modes and balance curves of a rotary run (one line, exit 2, if it has none)."""
    from tunnel.cli.exits import fail
    from tunnel.flight.spin import SpinCoefficients, spin_curves, spin_modes
    from tunnel.results.rotary import rotary_grid

    try:
        grid = rotary_grid(run)
    except ValueError as exc:
        fail(f"{key}: {exc}")
    if altitude is not None:
        from tunnel.flight.atmosphere import density_at

        rho = density_at(altitude, spec.units)
    else:
        rho = spin_density if spin_density is not None else float(run.rig["density"])
    try:
        modes = spin_modes(grid, spec, rho)
    except ValueError as exc:
        fail(f"{key}: {exc}")
    return {"grid": grid, "density": rho, "modes": modes, "curves": spin_curves(SpinCoefficients(grid), spec, rho)}


def _spin_report(spec, run, analysis: dict) -> None:
    """The table of modes (alpha, Omega, the descent rate, the stabilities)."""
    from rich.table import Table

    from tunnel.cli.console import make_console
    from tunnel.flight.spin import inertia_factors

    grid, rho, modes = analysis["grid"], analysis["density"], analysis["modes"]
    console = make_console()
    k = inertia_factors(spec, rho)
    u = _units(spec.units)
    console.print(
        f"{spec.name}: steady spins at density {rho:.6g} {u['density']} "
        f"(K_m {k['K_m']:.3g}, K_l {k['K_l']:.3g}, K_n {k['K_n']:.3g}) from the rotary data of {run.specimen_name}",
        markup=False,
    )
    bad = int(sum(1 for s, c in zip(grid.settled.flat, grid.converged.flat) if not (s and c)))
    if bad:
        console.print(
            f"[yellow]{bad} rotary case(s) did not settle or converge[/yellow]: the modes near them are suspect"
        )
    if not modes:
        console.print(
            f"no steady spin: pitch, roll and yaw do not balance together within alpha "
            f"{grid.alpha_deg[0]:g}..{grid.alpha_deg[-1]:g} deg and |Omega b/2V| <= {max(abs(grid.omega_b2v)):g}"
        )
        return
    table = Table(title="steady spins (stability: one-degree-of-freedom, in rate and in pitch)", box=None)
    for h in (
        "spin", "alpha deg", "beta deg", "W=Ob/2V", "Omega deg/s", "turn s", f"V {u['velocity']}",
        f"radius {u['length']}", "helix deg", "CD", "rate", "pitch", "residual",
    ):  # fmt: skip
        table.add_column(h, justify="right")
    for m in modes:
        table.add_row(
            m.direction, f"{m.alpha_deg:.2f}", f"{m.beta_deg:.2f}", f"{m.omega_b2v:.4f}",
            f"{math.degrees(m.omega):.1f}", f"{m.turn_time:.2f}", f"{m.velocity:.1f}", f"{m.radius:.2f}",
            f"{m.helix_deg:.2f}", f"{m.CD:.3f}", "stable" if m.stable_rate else "unstable",
            "stable" if m.stable_pitch else "unstable",
            f"{m.residual:.1e}" + ("" if m.converged else " NOT CONVERGED"),
        )  # fmt: skip
    console.print(table)


def _units(units: str) -> dict:
    from tunnel.conventions import UNIT_LABELS

    return UNIT_LABELS[units]


def _spin_figure_of(run, analysis: dict):
    from tunnel.plots.rotary import plot_spin_balances

    return plot_spin_balances(run, analysis["curves"], analysis["modes"])


def _spin_figure(run, analysis: dict, key: Path) -> None:
    """``<key stem>-spin.png`` beside a rotary file read (its own output transaction)."""
    from tunnel.cli.console import make_console
    from tunnel.cli.output import write_figures

    fig = _spin_figure_of(run, analysis)
    target = key.with_name(f"{key.stem}-spin.png")
    for p in write_figures(target, lambda staging: fig.savefig(staging / target.name, dpi=100)):
        make_console().print(f"wrote {p}")


def _fly_checks(spec, run, modes, rho: float, seconds: float) -> None:
    from rich.table import Table

    from tunnel.cli.console import make_console
    from tunnel.cli.exits import fail
    from tunnel.config.rigs import rig_for, solver_options
    from tunnel.flight.spin import check_in_flight

    keys = ("wake_chords", "far_wake", "stall_model", "separation")
    values = {k: run.rig.get(k) for k in keys if run.rig.get(k) is not None}
    if run.rig.get("core_radius_setting") not in (None, "auto"):
        values["core_radius"] = float(run.rig["core_radius_setting"])
    try:
        opts = solver_options(rig_for("free-flight", values))
    except ValueError as exc:  # a combination the options refuse (the rotary file's own settings)
        fail(f"{run.rig.get('stall_model')} / {run.rig.get('separation')} (the rotary run's): {exc}")
    table = Table(
        title=f"free flight from each mode, {seconds:g} s (largest departure after the first second)", box=None
    )
    for h in ("spin", "alpha deg", "d alpha deg", "d beta deg", "d W", "d V / V", "solver"):
        table.add_column(h, justify="right")
    for m in modes:
        chk = check_in_flight(spec, m, rho, opts, duration=seconds)
        table.add_row(
            m.direction, f"{m.alpha_deg:.2f}", f"{chk.alpha_error:.2f}", f"{chk.beta_error:.2f}",
            f"{chk.omega_error:.4f}", f"{chk.velocity_error:.3f}", "ok" if chk.converged else "NOT CONVERGED",
        )  # fmt: skip
    make_console().print(table)

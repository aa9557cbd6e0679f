"""Free-flight commands: ``tunnel fly`` and ``tunnel modes`` (added to the app by `register`).

``tunnel fly SPECIMEN --maneuver FILE [--duration S] [--dt S] [--tail-incidence DEG]
[--seed-steps N] [--wake-chords L] [--far-wake closure|truncate] [--strict] [--out FILE.h5] [--png/--no-png]``
flies the maneuver (`tunnel.io.maneuver`) and writes
``reports/<specimen-stem>-<maneuver-stem>.h5`` by default.

``tunnel modes SPECIMEN --velocity V --altitude H [--mode level|glide]`` trims
and prints the linear modes (stability derivatives of the same model, w-dot terms
from a forced pitch oscillation; `tunnel.flight.modes.linear_modes`).
"""

import math
from pathlib import Path
from typing import Annotated

import typer

from tunnel.config.maneuver import Maneuver


def _needs_airplane(specimen, tail_use: str | None) -> None:
    """`tunnel.api.check_airplane` as one line and exit code 2."""
    from tunnel.api import check_airplane
    from tunnel.cli.exits import fail
    from tunnel.io.toml import InputError

    try:
        check_airplane(specimen, tail_use)
    except InputError as exc:
        fail(str(exc))


def register(app: typer.Typer) -> None:
    """Add the ``fly`` and ``modes`` commands to a typer app.

    The shared pieces come from the command line's modules (`tunnel.cli.options`,
    `tunnel.cli.setup`, `tunnel.cli.execute`, ...); `tunnel.cli.main` calls `register` at its end.
    """
    from tunnel.cli.console import make_console
    from tunnel.cli.execute import run_and_write
    from tunnel.cli.exits import fail, run_command
    from tunnel.cli.options import (
        BranchesOpt,
        CoreOpt,
        FarOpt,
        OutOpt,
        PngOpt,
        SepOpt,
        SpecimenArg,
        StallOpt,
        StrictOpt,
        WakeOpt,
        core_option,
    )
    from tunnel.cli.setup import configure_view, load_specimen_file, prepare_run
    from tunnel.cli.summary import summary

    @app.command()
    def fly(
        specimen: SpecimenArg,
        maneuver: Annotated[Path, typer.Option("--maneuver", help="Maneuver TOML file (kind = 'free-flight').")],
        duration: Annotated[
            float | None, typer.Option("--duration", help="Flight time [s]. Default: the maneuver file's.")
        ] = None,
        dt: Annotated[float | None, typer.Option("--dt", help="Time step [s]. Default: the maneuver file's.")] = None,
        tail_incidence: Annotated[
            float | None,
            typer.Option(
                "--tail-incidence",
                help="Initial tail incidence [deg] (overrides the file). Default: the maneuver file's, "
                "else the trim's.",
            ),
        ] = None,
        seed_steps: Annotated[
            int | None, typer.Option("--seed-steps", help="Asymmetric seed steps [1]. Default: the maneuver file's.")
        ] = None,
        wake_chords: WakeOpt = None,
        far_wake: FarOpt = None,
        core_radius: CoreOpt = None,
        stall_model: StallOpt = None,
        separation: SepOpt = None,
        branches: BranchesOpt = False,
        strict: StrictOpt = False,
        out: OutOpt = None,
        png: PngOpt = True,
    ):
        """Free flight: 6-DoF rigid body flown by the lifting-line aerodynamics (paper Figs. 7-9)."""

        def body():
            from tunnel.flight.trim import TrimError

            changes = {
                "duration": duration,
                "dt": dt,
                "tail_incidence_deg": tail_incidence,
                "seed_steps": seed_steps,
                "wake_chords": wake_chords,
                "far_wake": far_wake,
                "core_radius": core_radius,
                "stall_model": stall_model,
                "separation": separation,
            }
            prepared = prepare_run("free-flight", specimen, maneuver, changes, figures=png, branches=branches)
            target = out if out is not None else Path("reports") / f"{specimen.stem}-{maneuver.stem}.h5"
            columns = [("t_stall s", "t_stall"), ("phi_max deg", "phi_max_deg"), ("t_roll_90 s", "t_roll_90")]
            try:
                if branches and prepared.maneuver.controls:
                    fail(
                        f"--branches: the branch map is of the specimen without deflections; {maneuver} "
                        "deflects its controls (run without --branches)"
                    )
                run, written = run_and_write("fly", prepared, target, png, branches=branches, columns=columns)
            except TrimError as exc:
                fail(f"{maneuver}: trim: {exc}")
            summary(run, written, strict, columns, prepared.estimate)

        run_command(body)

    @app.command()
    def modes(
        specimen: SpecimenArg,
        velocity: Annotated[float, typer.Option("--velocity", help="True airspeed [specimen units: ft/s or m/s].")],
        altitude: Annotated[
            float, typer.Option("--altitude", help=f"Altitude [specimen length]. Default: {Maneuver.altitude:g}.")
        ] = Maneuver.altitude,
        mode: Annotated[str, typer.Option("--mode", help="level (thrust) or glide (power off).")] = "level",
        wake_chords: WakeOpt = None,
        far_wake: FarOpt = None,
        core_radius: CoreOpt = None,
        stall_model: StallOpt = None,
    ):
        """Trim at a speed and altitude and print the linear modes (eigenvalue table)."""

        def body():
            from rich.table import Table

            from tunnel.config.rigs import solver_options
            from tunnel.flight.modes import linear_modes
            from tunnel.flight.trim import TrimError, trim

            spec = load_specimen_file(specimen)
            _needs_airplane(spec, "a trim (tunnel modes)")
            if mode not in ("level", "glide"):
                fail(f"--mode: expected level or glide (got {mode!r})")
            changes = {
                "velocity": velocity,
                "altitude": altitude,
                "wake_chords": wake_chords,
                "far_wake": far_wake,
                "core_radius": core_option(core_radius),
                "stall_model": stall_model,
            }
            point = configure_view("free-flight", {"units": spec.units, "trim": mode, **changes}, specimen)
            opts = solver_options(point)
            try:
                tp = trim(spec, point.velocity, point.altitude, mode=mode, options=opts)
            except TrimError as exc:
                fail(f"--velocity: {exc}")
            m = linear_modes(spec, tp, options=opts)
            console = make_console()
            console.print(
                f"trim ({tp.mode}) at V = {tp.velocity:g}, altitude {tp.altitude:g}: "
                f"alpha {math.degrees(tp.alpha):.3f} deg, tail {tp.tail_incidence_deg:.3f} deg, "
                f"gamma {math.degrees(tp.gamma):.3f} deg, thrust {tp.thrust:.2f}, CL {tp.CL:.4f}, "
                f"CD {tp.CD:.4f}"
            )
            table = Table(
                title=f"{spec.name}: linear modes (steady-solve derivatives + w-dot from forced pitch)", box=None
            )
            for h in ("mode", "eigenvalue 1/s", "period s", "damping ratio", "omega_n rad/s", "t_half s", "t_double s"):
                table.add_column(h, justify="right")
            f = lambda v: "-" if not math.isfinite(v) else f"{v:.3f}"
            for md in m.modes:
                lam = md.eigenvalue
                ev = f"{lam.real:.4f}" + (f" ± {lam.imag:.4f}j" if lam.imag else "")
                table.add_row(
                    md.name,
                    ev,
                    f(md.period),
                    f"{md.damping_ratio:.3f}",
                    f(md.natural_frequency),
                    f(md.time_to_half),
                    f(md.time_to_double),
                )
            console.print(table)

        run_command(body)

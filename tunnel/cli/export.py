"""``tunnel export jsbsim SPECIMEN RUN.h5 ... [--out DIR] [--name NAME]``: a JSBSim aircraft.

`register(app)` adds the ``export`` command group.  The tables come from the result files
(`tunnel.results.table_model.build_table_model`), the metrics and mass balance from the
specimen, the XML from `tunnel.io.jsbsim`.  An export from runs that do not cover the envelope
names the missing axis in one line (exit 2); nothing is written then.
"""

from pathlib import Path
from typing import Annotated

import typer


def register(app: typer.Typer) -> None:
    """Add ``export jsbsim`` to ``app``."""
    from tunnel.cli.options import SpecimenArg

    export = typer.Typer(help="Export the tunnel's results to other programs.", no_args_is_help=True)

    @export.command("jsbsim")
    def jsbsim(
        specimen: SpecimenArg,
        runs: Annotated[
            list[Path],
            typer.Argument(
                help="Result files (HDF5): static sweeps at beta = 0 and another sideslip (and at other tail "
                "incidences, --tail-incidence, for the pitch control; with one --control NAME=DEG each, for "
                "the control surfaces), a static sweep with --rb2v, a roll-osc and a pitch-osc run (else "
                "static sweeps with --pb2v, --qc2v), optionally a rotary run."
            ),
        ],
        out: Annotated[
            Path | None,
            typer.Option(
                "--out",
                help="The aircraft directory, written as <out>/<name>.xml. Default: reports/<name>/.",
            ),
        ] = None,
        name: Annotated[
            str | None,
            typer.Option(
                "--name", help="The aircraft's name (letters, digits, - and _). Default: the specimen's stem."
            ),
        ] = None,
    ):
        """Write a JSBSim aircraft: metrics, mass balance, the aerodynamic tables with their source runs."""
        from tunnel.cli.exits import run_command

        run_command(lambda: _export(specimen, runs, out, name))

    app.add_typer(export, name="export")


def _export(specimen: Path, runs: list[Path], out: Path | None, name: str | None) -> None:
    import re

    from tunnel import __version__
    from tunnel.cli.console import make_console
    from tunnel.cli.exits import fail
    from tunnel.cli.setup import check_run, load_specimen_file
    from tunnel.io.jsbsim import aircraft_xml, file_sha256, write_aircraft
    from tunnel.results.table_model import EnvelopeError, build_table_model

    spec = load_specimen_file(specimen)
    if spec.mass is None:
        fail(f"{specimen}: mass: a JSBSim aircraft needs a [mass] block")
    name = name or specimen.stem
    if not re.fullmatch(r"[A-Za-z0-9_-]+", name):
        fail(f"--name: {name!r}: use letters, digits, - and _ only")
    records = []
    for path in runs:
        run = check_run(path)
        if run.specimen_name != spec.name:
            fail(f"{path}: specimen: the run is of {run.specimen_name!r}, not of {spec.name!r} ({specimen})")
        records.append((str(path), file_sha256(path), run))
    try:
        model = build_table_model(records)
    except EnvelopeError as exc:
        fail(f"export: the runs do not cover the envelope: {exc}")
    except ValueError as exc:
        fail(f"export: {exc}")
    import hashlib

    text = aircraft_xml(
        model,
        spec,
        name,
        sources=[(p, sha) for p, sha, _ in records],
        stall_alpha_deg=model.stall_alpha_deg,
        version=__version__,
        specimen_sha256=hashlib.sha256(spec.source_text.encode("utf-8")).hexdigest(),
    )
    directory = out if out is not None else Path("reports") / name
    if directory.exists() and not directory.is_dir():
        fail(f"--out: {str(directory)!r} is a file; give the aircraft directory")
    try:
        written = write_aircraft(directory, name, text)
    except OSError as exc:
        fail(f"{directory}: cannot write the aircraft ({exc.strerror or exc})")
    console = make_console()
    console.print(
        f"{spec.name}: alpha {model.alpha_range[0]:g}..{model.alpha_range[1]:g} deg, beta "
        f"{model.beta_range[0]:g}..{model.beta_range[1]:g} deg, {len(model.tables)} tables"
        + (", rotary" if model.rotary else "")
        + (", pitch control" if model.tail_incidence_deg is not None else "")
        + (f", controls {', '.join(model.controls)}" if model.controls else ""),
        markup=False,
    )
    for note in model.notes:
        console.print(f"note: {note}", markup=False)
    for p in written:
        console.print(f"wrote {p}")

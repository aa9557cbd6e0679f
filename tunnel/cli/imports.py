"""``tunnel import avl FILE.avl [--out SPECIMEN.toml] [--reynolds RE | --velocity V] [--units U]``.

`register(app)` adds the ``import`` command group to a typer app (tunnel.cli.main
calls it).  The reading is `tunnel.io.avl`, the mapping `tunnel.io.avl_specimen`; this module
builds the section tables (`tunnel.sections.builder.build_from_airfoil`,
NeuralFoil), checks the specimen by loading it (`tunnel.io.toml.load_specimen`)
and installs the files: the tables under ``sections/`` beside the specimen
(``<stem>-<name>.csv``, with a ``.dat`` of inline AIRFOIL coordinates), the
specimen last.  Everything is first written into a hidden staging directory
beside the output and checked, so a refused import writes nothing.

Exit codes: 0 written, 2 bad AVL file or option (one line naming the file, the
line and the keyword; nothing written), or the ``[sections]`` extra (NeuralFoil,
AeroSandbox) not installed.
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path
from typing import Annotated

import typer

from tunnel.cli.exits import EXIT_INPUT

#: ISA sea-level density, ISO 2533 [kg/m^3], for a Reynolds number from --velocity.
SEA_LEVEL_DENSITY_SI = 1.225


class _Refused(Exception):
    pass


def register(app: typer.Typer) -> None:
    """Add ``import avl`` to ``app``."""
    group = typer.Typer(help="Convert another tool's geometry into a specimen.", no_args_is_help=True)

    @group.command("avl")
    def avl(
        file: Annotated[Path, typer.Argument(help="AVL geometry file (.avl).")],
        out: Annotated[
            Path | None,
            typer.Option("--out", help="Specimen TOML to write. Default: the AVL file's name with .toml."),
        ] = None,
        reynolds: Annotated[
            float | None,
            typer.Option(
                "--reynolds",
                help="Chord Reynolds number of the section tables [1]. Default: none; give this or --velocity.",
            ),
        ] = None,
        velocity: Annotated[
            float | None,
            typer.Option(
                "--velocity",
                help="Speed [length/s of --units] giving the Reynolds number V Cref / nu at ISA sea "
                "level. Default: none; give this or --reynolds.",
            ),
        ] = None,
        units: Annotated[
            str,
            typer.Option(
                "--units",
                help="Unit system of the AVL numbers (AVL has none): ft-slug-s or m-kg-s. Default: ft-slug-s.",
            ),
        ] = "ft-slug-s",
    ):
        """Write a specimen TOML and its section tables from an AVL geometry file."""
        raise typer.Exit(run_import_avl(file, out, reynolds, velocity, units))

    app.add_typer(group, name="import")


def _reynolds(geom, reynolds, velocity, units) -> tuple[float, str]:
    from tunnel.conventions import DYNAMIC_VISCOSITY_SEA_LEVEL, convert

    if (reynolds is None) == (velocity is None):
        raise _Refused(
            "give one of --reynolds RE or --velocity V (the section tables are built at one Reynolds number)"
        )
    if reynolds is not None:
        if not (math.isfinite(reynolds) and reynolds > 0):
            raise _Refused(f"--reynolds: must be a finite number > 0 (got {reynolds!r})")
        return float(reynolds), "--reynolds"
    if not (math.isfinite(velocity) and velocity > 0):
        raise _Refused(f"--velocity: must be a finite number > 0 (got {velocity!r})")
    rho = convert(SEA_LEVEL_DENSITY_SI, "density", "m-kg-s", units)
    re = velocity * geom.cref * rho / DYNAMIC_VISCOSITY_SEA_LEVEL[units]
    return re, f"V Cref / nu with --velocity {velocity:g}, Cref {geom.cref:g} and ISA sea-level air"


def run_import_avl(
    file: Path, out: Path | None, reynolds: float | None, velocity: float | None, units: str = "ft-slug-s"
) -> int:
    """The body of ``tunnel import avl``; returns the exit code."""
    from tunnel.extras import MissingExtra, require
    from tunnel.io.avl import parse_avl
    from tunnel.io.avl_specimen import specimen_toml
    from tunnel.io.toml import InputError

    try:
        require("sections", "tunnel import avl (its section tables, through NeuralFoil)")
        if units not in ("ft-slug-s", "m-kg-s"):
            raise _Refused(f"--units: expected 'ft-slug-s' or 'm-kg-s' (got {units!r})")
        geom = parse_avl(file)
        re_number, re_source = _reynolds(geom, reynolds, velocity, units)
        target = Path(out) if out is not None else Path(file).with_suffix(".toml")
        if str(out) == "" or target.is_dir():
            raise _Refused(f"--out: {str(target)!r} is a directory; give a file name ending in .toml")
        if target.suffix.lower() != ".toml":
            raise _Refused(f"--out: {str(target)!r}: a specimen is a TOML file; give a name ending in .toml")
        from tunnel import __version__

        text, requests, notices = specimen_toml(
            geom, stem=target.stem, units=units, reynolds=re_number, reynolds_source=re_source, version=__version__
        )
        written = _stage_and_install(file, target, text, requests, re_number, re_source)
    except (InputError, _Refused, MissingExtra) as exc:
        typer.echo(f"error: {exc}", err=True)
        return EXIT_INPUT
    for n in notices:
        typer.echo(f"notice: {n}")
    n_s, n_t = written["surfaces"], len(requests)
    typer.echo(
        f"wrote {target} ({n_s} surface{'s' if n_s != 1 else ''}, {written['panels']} panels) and "
        f"{n_t} section table{'s' if n_t != 1 else ''} in {target.parent / 'sections'}"
    )
    return 0


def _stage_and_install(avl_file: Path, target: Path, text: str, requests, re_number: float, re_source: str) -> dict:
    """Build the tables, write everything into a staging directory, check the specimen, install."""
    import secrets

    from tunnel.io.toml import InputError, load_specimen
    from tunnel.sections.builder import build_from_airfoil
    from tunnel.sections.files import write_section_csv

    parent = target.parent if str(target.parent) else Path(".")
    stage = parent / f".{target.name}.import-{os.getpid()}-{secrets.token_hex(4)}"
    try:
        (stage / "sections").mkdir(parents=True)
    except OSError as exc:
        raise _Refused(f"{target}: cannot write: {exc.strerror or type(exc).__name__}") from None
    try:
        files = []
        for r in requests:
            name = f"{target.stem}-{r.name}"
            airfoil = r.airfoil
            if r.dat_text is not None:
                dat = stage / "sections" / f"{name}.dat"
                dat.write_text(r.dat_text, encoding="utf-8")
                files.append(f"sections/{name}.dat")
                airfoil = str(dat)
            try:
                table = build_from_airfoil(
                    airfoil,
                    re_number,
                    title=f"{r.source}: section table at Re {re_number:.4g}, built by tunnel import avl from "
                    f"{avl_file} through NeuralFoil",
                    sources={"reynolds": re_source, "airfoil": r.source},
                )
            except ValueError as exc:
                raise _Refused(f"{avl_file}: {r.source}: cannot build the section table: {exc}") from None
            write_section_csv(stage / "sections" / f"{name}.csv", table, table.header_lines)
            files.append(f"sections/{name}.csv")
        staged = stage / target.name
        staged.write_text(text, encoding="utf-8")
        try:
            from tunnel.aero.geometry import discretize

            spec = load_specimen(staged)
            lattice = discretize(spec)
        except InputError as exc:
            raise _Refused(
                f"{avl_file}: the converted specimen is refused: {str(exc).replace(str(staged), str(target))}"
            ) from None
        (parent / "sections").mkdir(exist_ok=True)
        for rel in files:
            os.replace(stage / rel, parent / rel)
        os.replace(staged, target)
        return {"surfaces": len(spec.surfaces), "panels": lattice.n_panels}
    except OSError as exc:
        raise _Refused(f"{target}: cannot write: {exc.strerror or type(exc).__name__}") from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)

"""``tunnel import avl FILE.avl [--out SPECIMEN.toml] (--reynolds RE | --velocity V) [options]``.

`register(app)` adds the ``import`` command group to a typer app (tunnel.cli.main
calls it).  The reading is `tunnel.io.avl`, the mapping `tunnel.io.avl_specimen`; this module
builds the section tables (`tunnel.io.avl_specimen.build_table`: NeuralFoil, or thin-airfoil
theory), checks the specimen by loading it (`tunnel.io.toml.load_specimen`) and installs the
files: the tables under ``sections/`` beside the specimen (``<stem>-<name>.csv``, with a
``.dat`` of inline AIRFOIL coordinates), the specimen last.  Everything is first written into a
hidden staging directory beside the output and checked, so a refused import writes nothing.

Exit codes: 0 written, 2 bad AVL file or option (one line naming the file, the line and the
keyword; nothing written), or, with ``--airfoils neuralfoil``, the ``[sections]`` extra
(NeuralFoil, AeroSandbox) not installed.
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
                help="Chord Reynolds number of the section tables [1]. Default: none; give this or --velocity "
                "(not needed with --airfoils thin).",
            ),
        ] = None,
        velocity: Annotated[
            float | None,
            typer.Option(
                "--velocity",
                help="Speed [length/s of --units] giving the Reynolds number V Cref / nu at ISA sea level, Cref "
                "converted by the length unit. Default: none; give this or --reynolds.",
            ),
        ] = None,
        units: Annotated[
            str,
            typer.Option(
                "--units",
                help="Unit system of the specimen written: ft-slug-s or m-kg-s. Default: ft-slug-s.",
            ),
        ] = "ft-slug-s",
        length_unit: Annotated[
            str | None,
            typer.Option(
                "--length-unit",
                help="Unit of the AVL file's lengths: in, ft, m, cm or mm (AVL has none of its own). Default: "
                "AVL's Lunit from the .mass file beside the input when it has one, else the length of --units "
                "(ft or m).",
            ),
        ] = None,
        airfoils: Annotated[
            str,
            typer.Option(
                "--airfoils",
                help="How airfoils become section tables: neuralfoil (NeuralFoil polars at the Reynolds number, "
                "Viterna-Corrigan post-stall; a section NeuralFoil cannot analyse falls back to thin, with a "
                "notice) or thin (thin-airfoil theory: lift slope 2 pi x AVL's CLAF, the camber line's "
                "zero-lift angle and moment, an assumed stall: AVL's own section model). Default: neuralfoil.",
            ),
        ] = "neuralfoil",
        section: Annotated[
            list[str] | None,
            typer.Option(
                "--section",
                help="NAME=TABLE.csv: the section table (a tunnel section CSV) of the section NAME of the import "
                "(the notices and the specimen name them), instead of building it. Repeatable. Default: none.",
            ),
        ] = None,
        low_aspect: Annotated[
            str,
            typer.Option(
                "--low-aspect",
                help="A surface of aspect ratio below 0.5 (a flat-plate fuselage): keep (a lifting surface, with a "
                "notice: its lift and carry-over hold, its centre of pressure sits at its quarter chord), body "
                "(a slender body of radius half its width: the plate's own lift by slender-wing theory, no "
                "carry-over) or drop (left out). Default: keep.",
            ),
        ] = "keep",
    ):
        """Write a specimen TOML and its section tables from an AVL geometry file.

        The file is read as AVL reads it; AVL's spanwise strips become the panels and its CONTROL
        lines the specimen's control surfaces; whatever has no counterpart is named in one notice
        line per kind (docs/theory.md section 11).
        """
        raise typer.Exit(
            run_import_avl(
                file,
                out,
                reynolds,
                velocity,
                units,
                length_unit=length_unit,
                airfoils=airfoils,
                sections=section or [],
                low_aspect=low_aspect,
            )
        )

    app.add_typer(group, name="import")


def _reynolds(cref: float, reynolds, velocity, units, airfoils) -> tuple[float, str]:
    """The Reynolds number of the tables from --reynolds or --velocity (``cref`` in the specimen's
    length)."""
    from tunnel.conventions import DYNAMIC_VISCOSITY_SEA_LEVEL, convert

    if reynolds is not None and velocity is not None:
        raise _Refused("give one of --reynolds RE or --velocity V, not both")
    if reynolds is None and velocity is None:
        if airfoils == "thin":
            return math.nan, "none (thin-airfoil tables)"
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
    re = velocity * cref * rho / DYNAMIC_VISCOSITY_SEA_LEVEL[units]
    return re, f"V Cref / nu with --velocity {velocity:g}, Cref {cref:g} and ISA sea-level air"


def _length(file: Path, length_unit: str | None, units: str) -> tuple[float, str, list[str]]:
    """The factor from the AVL file's lengths to the specimen's, where it comes from, notices."""
    from tunnel.io.avl_specimen import LENGTH_UNITS, length_factor, mass_file_length_unit

    notices = []
    try:
        mass = mass_file_length_unit(Path(file))
    except ValueError as exc:
        if length_unit is None:
            raise _Refused(str(exc)) from None
        mass = None
        notices.append(f"{exc} (--length-unit {length_unit} given)")
    target = "ft" if units == "ft-slug-s" else "m"
    if length_unit is not None:
        if length_unit not in ("in", "ft", "m", "cm", "mm"):
            raise _Refused(f"--length-unit: expected in, ft, m, cm or mm (got {length_unit!r})")
        if mass is not None and not math.isclose(mass[1], LENGTH_UNITS[length_unit], rel_tol=1e-9):
            notices.append(
                f"{mass[0]}: {mass[2]}: AVL's Lunit differs from --length-unit {length_unit}; --length-unit is used"
            )
        return length_factor(length_unit, units), f"--length-unit {length_unit}", notices
    if mass is not None:
        factor = mass[1] / LENGTH_UNITS[target]
        return factor, f"AVL's Lunit of {mass[0]}: {mass[2]}", notices
    return 1.0, f"no --length-unit and no .mass file: AVL's numbers taken in {target}", notices


def run_import_avl(
    file: Path,
    out: Path | None,
    reynolds: float | None,
    velocity: float | None,
    units: str = "ft-slug-s",
    *,
    length_unit: str | None = None,
    airfoils: str = "neuralfoil",
    sections: list[str] | tuple[str, ...] = (),
    low_aspect: str = "keep",
) -> int:
    """The body of ``tunnel import avl``; returns the exit code (options as the command's)."""
    from tunnel.extras import MissingExtra, require
    from tunnel.io.avl import parse_avl
    from tunnel.io.avl_specimen import ImportOptions, specimen_toml
    from tunnel.io.toml import InputError

    try:
        if units not in ("ft-slug-s", "m-kg-s"):
            raise _Refused(f"--units: expected 'ft-slug-s' or 'm-kg-s' (got {units!r})")
        if airfoils not in ("neuralfoil", "thin"):
            raise _Refused(f"--airfoils: expected 'neuralfoil' or 'thin' (got {airfoils!r})")
        if airfoils == "neuralfoil":
            require("sections", "tunnel import avl (its section tables, through NeuralFoil; or give --airfoils thin)")
        if low_aspect not in ("body", "drop", "keep"):
            raise _Refused(f"--low-aspect: expected 'body', 'drop' or 'keep' (got {low_aspect!r})")
        tables = {}
        for item in sections:
            name, sep, path = item.partition("=")
            if not sep or not name or not path:
                raise _Refused(f"--section: expected NAME=TABLE.csv (got {item!r})")
            if not Path(path).is_file():
                raise _Refused(f"--section {name}: no such file {path!r}")
            tables[name] = Path(path)
        factor, length_source, unit_notices = _length(Path(file), length_unit, units)
        geom = parse_avl(file)
        re_number, re_source = _reynolds(geom.cref * factor, reynolds, velocity, units, airfoils)
        target = Path(out) if out is not None else Path(file).with_suffix(".toml")
        if str(out) == "" or target.is_dir():
            raise _Refused(f"--out: {str(target)!r} is a directory; give a file name ending in .toml")
        if target.suffix.lower() != ".toml":
            raise _Refused(f"--out: {str(target)!r}: a specimen is a TOML file; give a name ending in .toml")
        from tunnel import __version__

        opts = ImportOptions(
            units=units,
            length_factor=factor,
            length_source=length_source,
            reynolds=re_number,
            reynolds_source=re_source,
            airfoils=airfoils,
            tables=tables,
            low_aspect=low_aspect,
        )
        text, requests, notices = specimen_toml(geom, opts, stem=target.stem, version=__version__)
        written, build_notices = _stage_and_install(Path(file), target, text, requests, opts)
    except (InputError, _Refused, MissingExtra) as exc:
        typer.echo(f"error: {exc}", err=True)
        return EXIT_INPUT
    for n in unit_notices + notices.lines(geom.path) + build_notices:
        typer.echo(f"notice: {n}")
    n_s, n_t = written["surfaces"], len(requests)
    bodies = f", {written['bodies']} bod{'ies' if written['bodies'] != 1 else 'y'}" if written["bodies"] else ""
    typer.echo(
        f"wrote {target} ({n_s} surface{'s' if n_s != 1 else ''}, {written['panels']} panels{bodies}) and "
        f"{n_t} section table{'s' if n_t != 1 else ''} in {target.parent / 'sections'}"
    )
    return 0


def _stage_and_install(avl_file: Path, target: Path, text: str, requests, opts) -> tuple[dict, list[str]]:
    """Build the tables, write everything into a staging directory, check the specimen, install."""
    import secrets

    from tunnel.io.avl_specimen import build_table
    from tunnel.io.toml import InputError, load_specimen
    from tunnel.sections.files import read_section_csv, write_section_csv

    parent = target.parent if str(target.parent) else Path(".")
    stage = parent / f".{target.name}.import-{os.getpid()}-{secrets.token_hex(4)}"
    try:
        (stage / "sections").mkdir(parents=True)
    except OSError as exc:
        raise _Refused(f"{target}: cannot write: {exc.strerror or type(exc).__name__}") from None
    notices: list[str] = []
    try:
        files = []
        for r in requests:
            name = f"{target.stem}-{r.name}"
            dest = stage / "sections" / f"{name}.csv"
            given = opts.tables.get(r.name)
            if given is not None:
                try:
                    read_section_csv(given, r.name)
                except (ValueError, OSError) as exc:
                    raise _Refused(f"--section {r.name}: {given}: {exc}") from None
                shutil.copyfile(given, dest)
                files.append(f"sections/{name}.csv")
                continue
            airfoil = r.airfoil
            if r.dat_text is not None:
                dat = stage / "sections" / f"{name}.dat"
                dat.write_text(r.dat_text, encoding="utf-8")
                files.append(f"sections/{name}.dat")
                airfoil = str(dat)
            try:
                table, notice = build_table(r, opts, str(avl_file), airfoil)
            except ImportError as exc:
                raise _Refused(
                    f"{avl_file}: the section builder needs NeuralFoil and AeroSandbox ({exc}); install them, or "
                    "give --airfoils thin"
                ) from None
            except ValueError as exc:
                raise _Refused(
                    f"{avl_file}: {r.source}: cannot build the section table: {exc}; give --section {r.name}=TABLE.csv"
                ) from None
            if notice:
                notices.append(f"{avl_file}: {notice}")
            write_section_csv(dest, table, table.header_lines)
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
        return {"surfaces": len(spec.surfaces), "panels": lattice.n_panels, "bodies": len(spec.bodies)}, notices
    except OSError as exc:
        raise _Refused(f"{target}: cannot write: {exc.strerror or type(exc).__name__}") from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)

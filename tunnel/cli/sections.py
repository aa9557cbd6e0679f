"""``tunnel sections build RECIPE.toml [--out CSV]``: build a -180..180 deg section table;
``tunnel sections infer SPECIMEN DATA.csv --surface NAME ...``: infer section tables from a
measured static sweep (`tunnel.rigs.inference`).

`register(app)` adds the ``sections`` command group to a typer app (tunnel.cli.main
calls it).  The work is in `tunnel.io.section_recipe` (`build_from_recipe`) and the figure
in `tunnel.plots.sections` (`plot_section_table`); this module writes the CSV
(`tunnel.sections.files.write_section_csv`) and its figure (same name, ``.png``) and prints what it wrote.

Exit codes: 0 written, 2 bad recipe or input (one line naming the file and
key; nothing is written), or a recipe whose method needs the ``[sections]`` extra
(NeuralFoil, AeroSandbox) when it is not installed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from tunnel.cli.exits import EXIT_INPUT


def register(app: typer.Typer) -> None:
    """Add ``sections build`` to ``app``."""
    sections = typer.Typer(
        help="Section tables: build one from summary values, a polar or an airfoil.", no_args_is_help=True
    )

    @sections.command("build")
    def build(
        recipe: Annotated[Path, typer.Argument(help="Recipe TOML (method, inputs, sources).")],
        out: Annotated[Path | None, typer.Option("--out", help="Output CSV (overrides the recipe's).")] = None,
    ):
        """Write a section CSV (with its sources in the header) and a PNG figure beside it."""
        raise typer.Exit(run_build(recipe, out))

    @sections.command("infer")
    def infer(
        specimen: Annotated[
            Path, typer.Argument(help="Specimen TOML; its tables of the unknown sections are the prior.")
        ],
        data: Annotated[
            Path,
            typer.Argument(
                help="Measured static coefficients (tunnel-data CSV, formats.md): alpha_deg and CL, optionally "
                "CD (or CA, the axial force) and Cm; an optional direction column (up/down) holds two sweeps."
            ),
        ],
        surface: Annotated[
            list[str],
            typer.Option(
                "--surface",
                help="A surface whose section is unknown (repeat for several; a section shared with other "
                "surfaces is inferred for all of them).",
            ),
        ],
        out: Annotated[
            Path | None,
            typer.Option(
                "--out",
                help="Output directory (default reports/<specimen-stem>-infer/): <section>.csv per inferred "
                "section, <section>-band.csv, inference.png, inference.json.",
            ),
        ] = None,
        alpha: Annotated[
            str | None,
            typer.Option(
                "--alpha",
                help="START:STOP [deg]: the angles to fit (the data must cover them; default: all the data's).",
            ),
        ] = None,
        stall_model: Annotated[
            str | None,
            typer.Option(
                "--stall-model",
                help="paper | regularised | spread: the model the sweeps run with. Default: the specimen's "
                "[model] table, else paper.",
            ),
        ] = None,
        separation: Annotated[
            str | None,
            typer.Option(
                "--separation",
                help="static | memory: the separation setting of the sweeps. Default: the specimen's "
                "[model] table, else static.",
            ),
        ] = None,
        velocity: Annotated[
            float | None,
            typer.Option("--velocity", help="Sweep speed, specimen units (default: the static rig's, 103 ft/s)."),
        ] = None,
        density: Annotated[
            float | None,
            typer.Option("--density", help="Air density, specimen units (default: the static rig's, sea level)."),
        ] = None,
        step: Annotated[
            float, typer.Option("--step", help="Step of the model's sweep between the data angles [deg].")
        ] = 1.0,
        smoothing: Annotated[
            float, typer.Option("--smoothing", help="Correlation length of the section correction [deg].")
        ] = 3.0,
        max_sweeps: Annotated[int, typer.Option("--max-sweeps", help="Static sweeps at most (outer iterations).")] = 16,
        axial_force: Annotated[
            bool,
            typer.Option(
                "--axial-force/--section-drag",
                help="Also write axial-force.csv (CA = CD cos a - CL sin a of the data, or its CA column) for the "
                "specimen's [loads] axial_force, the paper's drag model; the section cd is then not inferred.",
            ),
        ] = False,
        png: Annotated[bool, typer.Option("--png/--no-png", help="Write the figure.")] = True,
    ):
        """Infer section tables from a measured static sweep, so that the model's own sweep reproduces it."""
        raise typer.Exit(
            run_infer(
                specimen,
                data,
                surface,
                out,
                alpha=alpha,
                stall_model=stall_model,
                separation=separation,
                velocity=velocity,
                density=density,
                step=step,
                smoothing=smoothing,
                max_sweeps=max_sweeps,
                axial_force=axial_force,
                png=png,
            )
        )

    app.add_typer(sections, name="sections")


def run_build(recipe: Path, out: Path | None = None) -> int:
    """The body of ``tunnel sections build``; returns the exit code."""
    import os
    import tempfile

    from tunnel.cli.exits import Failure
    from tunnel.extras import MissingExtra
    from tunnel.io.section_recipe import build_from_recipe
    from tunnel.io.toml import InputError
    from tunnel.plots.sections import plot_section_table
    from tunnel.sections.files import write_section_csv

    try:
        inputs, output = _recipe_files(recipe)
        if out is not None:  # the output checked before the build
            _check_table_out(Path(out), "--out", inputs)
        elif output is not None:
            _check_table_out(output, f"{recipe}: output", inputs)
        table, path = build_from_recipe(recipe)
    except Failure as exc:
        typer.echo(f"error: {exc}", err=True)
        return exc.code
    except InputError as exc:
        typer.echo(f"error: {exc}", err=True)
        return EXIT_INPUT
    except MissingExtra as exc:
        typer.echo(f"error: {recipe}: method: {exc}", err=True)
        return EXIT_INPUT
    path = Path(out) if out is not None else Path(path)
    png = path.with_suffix(".png")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        # write beside the target and rename: an existing table is never left half-written
        for target, write in (
            (path, lambda p: write_section_csv(p, table, table.header_lines)),
            (png, lambda p: plot_section_table(table, p)),
        ):
            fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.stem}.", suffix=target.suffix)
            os.close(fd)
            try:
                write(tmp)
                os.replace(tmp, target)
            finally:
                if os.path.exists(tmp):
                    os.unlink(tmp)
    except OSError as exc:
        typer.echo(f"error: {path}: cannot write: {exc.strerror or type(exc).__name__}", err=True)
        return EXIT_INPUT
    cl_max = float(table.cl[(table.alpha_deg >= -45) & (table.alpha_deg <= 45)].max())
    typer.echo(f"wrote {path} ({len(table.alpha_deg)} rows, cl_max {cl_max:.3f}) and {png}")
    return 0


def _check_table_out(path: Path, option: str, inputs: list[Path]) -> None:
    """The table and its figure (same name, ``.png``) checked before they are written
    (`tunnel.cli.setup.check_out`): a file name, not a directory, not an input (``inputs``),
    in a directory that can be written; else one line naming ``option`` (a `Failure`)."""
    from tunnel.cli.setup import check_out

    also = [path.with_suffix(".png")] if path.name else []
    check_out(path, option, inputs, figures=False, also=also, what="the section table")


def _recipe_files(recipe: Path) -> tuple[list[Path], Path | None]:
    """(the input files of a recipe, its output table): the recipe itself and, for the polar
    method, its polar CSV (``inputs.file``); the ``output`` key, else the recipe's name with
    ``.csv`` (both relative to the recipe, as `tunnel.io.section_recipe.build_from_recipe` reads
    them).  An ``output`` that is not a string is one line (a `Failure`); a recipe that cannot
    be read is left to `build_from_recipe` to report (no output: None)."""
    import tomllib

    from tunnel.cli.exits import fail
    from tunnel.sections.textfile import read_input

    try:
        data = tomllib.loads(read_input(Path(recipe)).decode("utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return [recipe], None
    polar = data.get("inputs", {}).get("file") if isinstance(data.get("inputs"), dict) else None
    inputs = [recipe] + ([Path(recipe).parent / polar] if isinstance(polar, str) and polar else [])
    if "output" not in data:
        return inputs, Path(recipe).with_suffix(".csv")
    if not isinstance(data["output"], str):
        fail(f"{recipe}: output: expected a string, the table's file name (got {data['output']!r})")
    return inputs, Path(recipe).parent / data["output"]


def _sha256(path: Path) -> str:
    """sha256 of a text input, read as every input is (`tunnel.sections.textfile.read_input`:
    the file was read and checked before; should it have changed since into something else,
    it is refused rather than read without a bound)."""
    import hashlib

    from tunnel.sections.textfile import read_input

    return hashlib.sha256(read_input(path)).hexdigest()


def run_infer(
    specimen_path: Path,
    data_path: Path,
    surfaces: list[str],
    out: Path | None = None,
    *,
    alpha: str | None = None,
    stall_model: str | None = None,
    separation: str | None = None,
    velocity: float | None = None,
    density: float | None = None,
    step: float = 1.0,
    smoothing: float = 3.0,
    max_sweeps: int = 16,
    axial_force: bool = False,
    png: bool = True,
    echo=None,
) -> int:
    """The body of ``tunnel sections infer``; returns the exit code (0 written, 2 bad input or
    an inverse that did not converge: one line, nothing written)."""
    import json
    import math

    import numpy as np

    from tunnel.cli.exits import Failure
    from tunnel.cli.setup import load_specimen_file, prepare_run
    from tunnel.io.tables import read_sweeps
    from tunnel.rigs.inference import InferenceError, InferenceSettings, SweepData, infer_sections

    echo = echo or typer.echo
    try:
        spec = load_specimen_file(specimen_path)
        prepared = prepare_run(
            "static",
            specimen_path,
            None,
            {"velocity": velocity, "density": density, "stall_model": stall_model, "separation": separation},
            spec=spec,
        )
        cfg, options = prepared.config, prepared.options
    except Failure as exc:
        echo(f"error: {exc}", err=True)
        return exc.code
    try:
        raw = read_sweeps(data_path)
    except ValueError as exc:
        echo(f"error: {exc}", err=True)
        return EXIT_INPUT
    if alpha is not None:
        try:
            a_lo, a_hi = (float(v) for v in alpha.split(":"))
            if not (math.isfinite(a_lo) and math.isfinite(a_hi) and a_lo < a_hi):
                raise ValueError
        except ValueError:
            echo(f"error: --alpha: expected START:STOP in degrees, START < STOP (got {alpha!r})", err=True)
            return EXIT_INPUT
        for direction, a, _ in raw:
            if a.min() > a_lo + 1e-9 or a.max() < a_hi - 1e-9:
                echo(
                    f"error: {data_path}: alpha_deg: the {direction} sweep covers {a.min():g}..{a.max():g} deg, "
                    f"not the --alpha range {a_lo:g}..{a_hi:g} deg",
                    err=True,
                )
                return EXIT_INPUT
        raw = [
            (
                d,
                a[(a >= a_lo - 1e-9) & (a <= a_hi + 1e-9)],
                {k: v[(a >= a_lo - 1e-9) & (a <= a_hi + 1e-9)] for k, v in vals.items()},
            )
            for d, a, vals in raw
        ]
    sweeps, axial_rows = [], []
    for direction, angles, values in raw:
        values = dict(values)
        if "CA" in values and "CD" not in values and "CL" in values:  # the axial force: CD from CA and CL
            a = np.radians(angles)
            values["CD"] = (values["CA"] + values["CL"] * np.sin(a)) / np.cos(a)
        if axial_force:
            a = np.radians(angles)
            if "CA" in values:
                ca = values["CA"]
            elif "CD" in values and "CL" in values:
                ca = values["CD"] * np.cos(a) - values["CL"] * np.sin(a)
            else:
                echo(f"error: {data_path}: CD: --axial-force needs CA, or CD and CL, in the data", err=True)
                return EXIT_INPUT
            axial_rows.append((direction, angles, ca))
            values.pop("CD", None)
        values = {k: v for k, v in values.items() if k in ("CL", "CD", "Cm")}
        sweeps.append(SweepData(direction, angles, values))
    try:
        settings = InferenceSettings(step_deg=step, smoothing_deg=smoothing, max_sweeps=max_sweeps)
    except InferenceError as exc:
        echo(f"error: --{exc.key.replace('_deg', '').replace('_', '-')}: {exc.message}", err=True)
        return EXIT_INPUT
    lo = min(float(np.min(sw.alpha_deg)) for sw in sweeps)
    hi = max(float(np.max(sw.alpha_deg)) for sw in sweeps)

    def progress(entry):
        rms = ", ".join(f"{k} {v:.4f}" for k, v in entry["rms"].items())
        if entry["kind"] == "sweep":
            echo(
                f"sweep {entry['iteration']}: objective {entry['objective']:.4g}, RMS {rms} ({entry['seconds']:.1f} s)"
            )
        else:
            echo(
                f"  step {entry['iteration']} on the sweep's branches: objective {entry['objective']:.4g}, RMS {rms}"
                f"{'' if entry['accepted'] else ' (no step lowers it)'} ({entry['seconds']:.1f} s)"
            )

    try:
        result = infer_sections(
            spec,
            sweeps,
            surfaces,
            options,
            velocity=cfg.velocity,
            density=cfg.density,
            settings=settings,
            source=str(data_path),
            progress=progress,
        )
    except InferenceError as exc:
        message = exc.message
        if not message.startswith((str(data_path), "--", str(specimen_path))):
            message = f"{data_path}: {message}"
        echo(f"error: {message}", err=True)
        return EXIT_INPUT
    if not result.converged:
        rms = ", ".join(f"{k} RMS {v['rms']:.4f}" for k, v in result.reproduction.items())
        echo(
            f"error: {data_path}: the inverse did not converge in {result.iterations} sweeps "
            f"(objective {result.objective:.4g}, {rms}; solver steps unconverged: {result.solver_unconverged}); "
            "nothing written",
            err=True,
        )
        return EXIT_INPUT

    from tunnel.io.transaction import OutputBusy, Transaction
    from tunnel.sections.files import write_section_csv

    out_dir = Path(out) if out is not None else Path("reports") / f"{Path(specimen_path).stem}-infer"
    data_sha = _sha256(data_path)
    spec_sha = _sha256(specimen_path)
    model_line = (
        f"model: stall_model {options.stall_model}, separation {options.separation}, wake {options.wake_chords} "
        f"chords ({options.far_wake}), core {'auto' if options.core_radius is None else options.core_radius}; "
        f"static sweep {lo:g}..{hi:g} deg step {step:g} deg at V {cfg.velocity:g}, rho {cfg.density:g} "
        f"({spec.units})"
    )
    weights = settings.record()
    summary = {
        "data": {"path": str(data_path), "sha256": data_sha},
        "specimen": {"path": str(specimen_path), "sha256": spec_sha, "name": spec.name},
        "model": model_line,
        "settings": weights,
        "converged": result.converged,
        "sweeps": result.iterations,
        "seconds": result.seconds,
        "objective": result.objective,
        "unknowns": [
            {"section": u.section, "function": u.function, "surfaces": list(u.surfaces)} for u in result.unknowns
        ],
        "reproduction": {
            k: {q: v[q] for q in ("n", "rms", "max_abs", "alpha_at_max_deg", "mean")}
            for k, v in result.reproduction.items()
        },
        "prior_reproduction": {
            k: {q: v[q] for q in ("n", "rms", "max_abs", "alpha_at_max_deg", "mean")}
            for k, v in result.prior_reproduction.items()
        },
        "undetermined_deg": result.undetermined,
        "history": result.history,
    }
    try:
        with Transaction(out_dir / "inference.json") as txn:
            written = []
            for name, table in result.tables.items():
                users = sorted({s for u in result.unknowns if u.section == name for s in u.surfaces})
                funcs = [u.function for u in result.unknowns if u.section == name]
                header = [
                    f"source: inferred by tunnel sections infer from {data_path.name} (sha256 {data_sha}), "
                    f"the static sweep of {Path(specimen_path).name} (sha256 {spec_sha}, {spec.name!r}), "
                    f"surfaces {', '.join(users)}; the model's own sweep reproduces the data "
                    "(docs/theory.md section 13)",
                    f"data: {result_line(result)}",
                    model_line,
                    f"inferred: {', '.join(funcs)} from -89 to 89 deg; the rest is the prior's",
                    "prior: the specimen's table of this section: "
                    + (spec.sections[name].source.splitlines() or [""])[0][:200],
                    "regularisation: "
                    + "; ".join(f"{k} {v}" for k, v in weights.items() if k not in ("max_sweeps", "max_inner")),
                    f"iterations: {result.iterations} sweeps, {result.seconds:.0f} s, objective {result.objective:.4g}",
                ]
                for f in funcs:
                    spans = result.undetermined[name][f]
                    header.append(
                        f"not determined by the data ({f}, posterior sigma above half the prior's): "
                        + (", ".join(f"{a:g}..{b:g}" for a, b in spans) or "none")
                        + " deg"
                    )
                write_section_csv(txn.stage(f"{name}.csv"), table, header)
                written.append(f"{name}.csv")
                band = result.band[name]
                cols = ["alpha_deg"] + [f"{f}_{q}" for f in funcs for q in ("sigma", "prior_sigma", "determined")]
                lines = [
                    f"# source: the band of {name}.csv (linearised posterior standard deviation), same inference",
                    ",".join(cols),
                ]
                for k, a in enumerate(band[funcs[0]]["alpha_deg"]):
                    cells = [f"{a:g}"]
                    for f in funcs:
                        b = band[f]
                        cells += [f"{b['sigma'][k]:.6f}", f"{b['prior_sigma'][k]:.6f}", str(int(b["determined"][k]))]
                    lines.append(",".join(cells))
                txn.stage(f"{name}-band.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
                written.append(f"{name}-band.csv")
            if axial_rows:
                lines = [
                    f"# source: axial force coefficient CA of {data_path.name} (sha256 {data_sha}): its CA column, "
                    "or CD cos(alpha) - CL sin(alpha)",
                    "alpha_deg,CA",
                ]
                for _direction, angles, ca in axial_rows[:1]:
                    lines += [f"{a:g},{c:.6f}" for a, c in zip(angles, ca) if math.isfinite(c)]
                txn.stage("axial-force.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
                written.append("axial-force.csv")
            if png:
                from tunnel.plots.inference import plot_inference

                plot_inference(
                    result, txn.stage("inference.png"), title=f"{spec.name}: sections inferred from {data_path.name}"
                )
                written.append("inference.png")
            txn.stage("inference.json").write_text(json.dumps(summary, indent=1, default=_plain), encoding="utf-8")
            txn.commit()
    except OutputBusy as exc:
        echo(f"error: {exc}", err=True)
        return EXIT_INPUT
    except OSError as exc:
        echo(f"error: {out_dir}: cannot write: {exc.strerror or type(exc).__name__}", err=True)
        return EXIT_INPUT
    echo(f"inferred in {result.iterations} sweeps, {result.seconds:.1f} s; reproduction (model - data):")
    for k, v in result.reproduction.items():
        p = result.prior_reproduction[k]
        echo(
            f"  {k}: RMS {v['rms']:.4f} (prior tables {p['rms']:.4f}), largest {v['max_abs']:.4f} at "
            f"{v['alpha_at_max_deg']:g} deg, mean {v['mean']:+.4f}"
        )
    for name, funcs in result.undetermined.items():
        for f, spans in funcs.items():
            echo(
                f"  {name} {f}: not determined at "
                + (", ".join(f"{a:g}..{b:g}" for a, b in spans) or "no angle")
                + " deg"
            )
    echo(f"wrote {out_dir}: " + ", ".join(["inference.json"] + written))
    return 0


def result_line(result) -> str:
    """The reproduction in one line (for table headers)."""
    return "; ".join(
        f"{k} RMS {v['rms']:.4f} (prior {result.prior_reproduction[k]['rms']:.4f}) over {v['n']} angles"
        for k, v in result.reproduction.items()
    )


def _plain(value):
    import numpy as np

    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    return str(value)

"""``tunnel sections build RECIPE.toml [--out CSV]``: build a -180..180 deg section table.

`register(app)` adds the ``sections`` command group to a typer app (tunnel.cli.main
calls it).  The work is in `tunnel.io.section_recipe` (`build_from_recipe`) and the figure
in `tunnel.plots.sections` (`plot_section_table`); this module writes the CSV
(`tunnel.sections.files.write_section_csv`) and its figure (same name, ``.png``) and prints what it wrote.

Exit codes: 0 written, 2 bad recipe or input (one line naming the file and
key; nothing is written).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

EXIT_INPUT = 2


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

    app.add_typer(sections, name="sections")


def run_build(recipe: Path, out: Path | None = None) -> int:
    """The body of ``tunnel sections build``; returns the exit code."""
    import os
    import tempfile

    from tunnel.io.section_recipe import build_from_recipe
    from tunnel.io.toml import InputError
    from tunnel.plots.sections import plot_section_table
    from tunnel.sections.files import write_section_csv

    try:
        table, path = build_from_recipe(recipe)
    except InputError as exc:
        typer.echo(f"error: {exc}", err=True)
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

"""Section tables as CSV files: read, write, and the in-memory equivalent of a round trip.

The file format (docs/formats.md): comment lines with the method and every input's
source, then ``alpha_deg,cl,cd,cm`` rows from exactly -180 to exactly 180 deg.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

from tunnel.sections.tables import Section
from tunnel.sections.textfile import read_input

#: Decimals written to (and assumed of) section CSV files.
CSV_DECIMALS = 6

TABLE_COLUMNS = ("alpha_deg", "cl", "cd", "cm")


def _make_section(name: str, alpha_deg: np.ndarray, cl, cd, cm, source: str) -> Section:
    """A Section from a degree table; the end knots are set to exactly -pi and pi."""
    alpha = np.radians(np.asarray(alpha_deg, dtype=float))
    alpha[0], alpha[-1] = -math.pi, math.pi
    return Section(name=name, alpha=alpha, cl=cl, cd=cd, cm=cm, source=source)


def read_section_csv(path: str | os.PathLike, name: str) -> Section:
    """Read a section table (docs/formats.md, "Specimen file").

    The file has comment lines starting with ``#`` (at least one of them
    containing the word "source" and saying where the numbers come from), a
    header line naming the columns ``alpha_deg,cl`` and optionally ``cd``,
    ``cm`` (missing ones are zeros), and one row per angle, ``alpha_deg``
    strictly increasing from exactly -180 to exactly 180 deg, the rows at
    -180 and 180 equal (the section is periodic).

    Parameters
    ----------
    path : str or path-like
    name : str
        The section's name.

    Returns
    -------
    Section
        ``source`` holds the comment lines without their leading ``"# "``.

    Raises
    ------
    ValueError
        One line, without the path (the caller prefixes the file and key):
        unreadable or malformed file (a path that is not a regular file, or a
        file over `tunnel.sections.textfile.MAX_TEXT_BYTES`, is unreadable),
        missing or unknown columns, a value that is not a number or not
        finite, non-increasing alpha, a table not covering -180..180 deg
        (naming the range it covers), rows at -180 and 180 that differ, or no
        source comment.
    """
    try:  # bounded: not a device, a FIFO, a directory or a file over 64 MiB
        text = read_input(path).decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ValueError("cannot read table: not a UTF-8 text file") from None
    except OSError as exc:
        raise ValueError(f"cannot read table: {exc.strerror or type(exc).__name__}") from None

    comments: list[str] = []
    header: list[str] | None = None
    rows: list[list[float]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            c = raw.lstrip()[1:]
            comments.append(c[1:] if c.startswith(" ") else c)
            continue
        cells = [v.strip() for v in line.split(",")]
        if header is None:
            header = cells
            for col in header:
                if col not in TABLE_COLUMNS:
                    raise ValueError(
                        f"line {lineno}: unknown column {col!r} (expected alpha_deg, cl and optionally cd, cm)"
                    )
            if len(set(header)) != len(header):
                raise ValueError(f"line {lineno}: a column is named twice")
            for col in ("alpha_deg", "cl"):
                if col not in header:
                    raise ValueError(f"missing column {col!r} (header line {lineno}: {line!r})")
            continue
        if len(cells) != len(header):
            raise ValueError(f"line {lineno}: {len(cells)} values for {len(header)} columns")
        row = []
        for col, v in zip(header, cells):
            try:
                x = float(v)
            except ValueError:
                raise ValueError(f"line {lineno}: column {col!r}: cannot read {v!r} as a number") from None
            if not math.isfinite(x):
                raise ValueError(f"line {lineno}: column {col!r}: non-finite value {v!r}")
            row.append(x)
        if rows and row[header.index("alpha_deg")] <= rows[-1][header.index("alpha_deg")]:
            raise ValueError(
                f"line {lineno}: alpha_deg must increase strictly "
                f"({row[header.index('alpha_deg')]:g} after {rows[-1][header.index('alpha_deg')]:g})"
            )
        rows.append(row)
    if header is None:
        raise ValueError("no header line (expected alpha_deg,cl[,cd][,cm])")
    if len(rows) < 3:
        raise ValueError(f"only {len(rows)} data rows")
    data = np.array(rows)
    cols = {col: data[:, i] for i, col in enumerate(header)}
    alpha_deg = cols["alpha_deg"]
    if alpha_deg[0] != -180.0 or alpha_deg[-1] != 180.0:
        raise ValueError(f"table covers {alpha_deg[0]:g}..{alpha_deg[-1]:g} deg, needs -180..180")
    zeros = np.zeros_like(alpha_deg)
    cl, cd, cm = cols["cl"], cols.get("cd", zeros), cols.get("cm", zeros)
    for col, v in (("cl", cl), ("cd", cd), ("cm", cm)):
        if v[0] != v[-1]:
            raise ValueError(
                f"column {col!r}: rows at -180 and 180 deg differ ({v[0]:g} vs {v[-1]:g}); the table is periodic"
            )
    if not any("source" in c.lower() and c.lower().replace("source", "").strip(" :-") for c in comments):
        raise ValueError(
            "no comment saying where the numbers come from (expected a line like '# source: NACA Report 824, ...')"
        )
    return _make_section(name, alpha_deg, cl, cd, cm, "\n".join(comments))


def _rounded(v: np.ndarray) -> np.ndarray:
    """Values as written to and read back from a CSV (``CSV_DECIMALS`` decimals, no -0)."""
    return np.round(np.asarray(v, dtype=float), CSV_DECIMALS) + 0.0


def write_section_csv(path: str | os.PathLike, table, header_lines: Sequence[str]) -> None:
    """Write a section table that `read_section_csv` reads back.

    Parameters
    ----------
    path : str or path-like
    table : SectionTable or mapping
        Arrays ``alpha_deg`` [deg], ``cl``, ``cd``, ``cm`` (a `SectionTable`,
        a dict or a pandas DataFrame).
    header_lines : sequence of str
        Comment lines, written as ``# line``; one must contain "source".

    Notes
    -----
    Coefficients are written with 6 decimals (``%.6f`` after rounding, so
    that x and -x are written as exact negatives and no ``-0.000000``
    appears); alpha with up to 10 significant digits.  Lines end with
    ``\\n``.
    """
    cols = [np.asarray(table[k], dtype=float) for k in TABLE_COLUMNS]
    lines = [f"# {h}".rstrip() for h in header_lines]
    lines.append(",".join(TABLE_COLUMNS))
    a = cols[0] + 0.0
    vals = [_rounded(c) for c in cols[1:]]
    for i in range(a.size):
        lines.append(f"{a[i]:.10g}," + ",".join(f"{v[i]:.{CSV_DECIMALS}f}" for v in vals))
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(lines) + "\n")


def section_from_table(table, header_lines: Sequence[str], name: str) -> Section:
    """The Section that writing ``table`` with `write_section_csv` and reading it back gives.

    Coefficients are rounded exactly as in the file, so an in-memory table
    (e.g. a perturbed assumption in a test) and its CSV give identical results.
    """
    return _make_section(
        name,
        np.asarray(table["alpha_deg"], dtype=float),
        *(_rounded(table[k]) for k in ("cl", "cd", "cm")),
        "\n".join(header_lines),
    )

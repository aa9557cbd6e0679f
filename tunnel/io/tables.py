"""Tabulated tunnel data (formats.md, "Tabulated tunnel data"): reading and checking a file.

A tunnel-data file is a CSV whose leading ``#`` lines say where the numbers
come from (a ``# source:`` line is required) and which configuration and
conditions they belong to; its header names ``alpha_deg`` and any number of
columns named exactly as the `/reduction` datasets they compare with::

    # source: NASA TM-86309, Table III
    # specimen: basic airplane; conditions: ...
    alpha_deg,CL,CD,Cm
    -10,-0.41,0.0666,0.27

`read_tunnel_csv` checks the layout and the numbers (not the column names:
`tunnel.results.comparison.compare` reports the columns a run does not hold).
Empty cells are missing values.  pandas is imported inside the functions.
"""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = ["read_tunnel_csv"]

_SOURCE = re.compile(r"^#\s*source\s*:\s*(.*?)\s*$", re.IGNORECASE)
_KEY_VALUE = re.compile(r"^#\s*([A-Za-z][\w -]*?)\s*:\s*(.*?)\s*$")


# --------------------------------------------------------------------------- reading


def read_tunnel_csv(path) -> pd.DataFrame:
    """Read a tunnel-data CSV (formats.md).

    Parameters
    ----------
    path : str or path-like
        The file.

    Returns
    -------
    pandas.DataFrame
        ``alpha_deg`` [deg] and one float column per data column, in file
        order (empty cells are NaN).  ``attrs`` holds ``source`` (text of the
        ``# source:`` line), ``comments`` (every comment line without its
        ``#``), ``metadata`` (``key: value`` comment lines as a dict, e.g.
        ``specimen``, ``conditions``), ``path`` and ``label`` (for legends:
        the file stem).

    Raises
    ------
    ValueError
        One line naming the file and the problem: missing file, no
        ``# source:`` line or an empty one, no header, no or duplicate
        ``alpha_deg``, duplicate or empty column names, no data column, a row
        with the wrong number of cells, a cell that is not a number (with its
        line and column), a non-finite number (``nan``, ``inf``: leave a
        missing value empty), a missing angle, a row repeating an earlier
        row exactly, or no data rows.
    """
    import pandas as pd

    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a directory, not a tunnel-data CSV file")
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as error:
        raise ValueError(f"{path}: not UTF-8 text ({error.reason} at byte {error.start})") from None

    comments: list[str] = []
    metadata: dict[str, str] = {}
    source = None
    rows: list[tuple[int, str]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            comments.append(stripped[1:].strip())
            match = _SOURCE.match(stripped)
            if match and source is None:
                source = match.group(1)
            kv = _KEY_VALUE.match(stripped)
            if kv:
                metadata.setdefault(kv.group(1).strip().lower(), kv.group(2))
            continue
        rows.append((number, line))
    if source is None:
        raise ValueError(f"{path}: no '# source:' comment line (say where the numbers come from)")
    if not source:
        raise ValueError(f"{path}: the '# source:' line is empty (say where the numbers come from)")
    if not rows:
        raise ValueError(f"{path}: no header line (expected e.g. 'alpha_deg,CL')")

    parsed = list(csv.reader([line for _, line in rows], skipinitialspace=True))
    header_line = rows[0][0]
    header = [name.strip() for name in parsed[0]]
    if any(not name for name in header):
        raise ValueError(f"{path}: line {header_line}: empty column name in the header")
    duplicates = sorted({name for name in header if header.count(name) > 1})
    if duplicates:
        raise ValueError(f"{path}: line {header_line}: duplicate column(s) {', '.join(duplicates)}")
    if "alpha_deg" not in header:
        raise ValueError(f"{path}: line {header_line}: no alpha_deg column (header: {','.join(header)})")
    if len(header) < 2:
        raise ValueError(f"{path}: line {header_line}: no data column besides alpha_deg")

    columns: dict[str, list[float]] = {name: [] for name in header}
    seen_rows: dict[tuple, int] = {}
    for (number, _), cells in zip(rows[1:], parsed[1:]):
        if len(cells) != len(header):
            raise ValueError(f"{path}: line {number}: {len(cells)} cells, the header has {len(header)}")
        for name, cell in zip(header, cells):
            cell = cell.strip()
            if not cell:
                if name == "alpha_deg":
                    raise ValueError(f"{path}: line {number}: alpha_deg is empty")
                columns[name].append(math.nan)
                continue
            try:
                value = float(cell)
            except ValueError:
                raise ValueError(f"{path}: line {number}, column {name}: not a number ({cell!r})") from None
            if name == "alpha_deg" and not math.isfinite(value):
                raise ValueError(f"{path}: line {number}: alpha_deg must be finite (got {cell!r})")
            if not math.isfinite(value):
                raise ValueError(
                    f"{path}: line {number}, column {name}: must be a finite number "
                    f"(got {cell!r}; leave the cell empty for a missing value)"
                )
            columns[name].append(value)
        row = tuple(columns[name][-1] for name in header)
        if row in seen_rows:
            raise ValueError(f"{path}: line {number}: the same row as line {seen_rows[row]} (a duplicated line?)")
        seen_rows[row] = number
    if not columns["alpha_deg"]:
        raise ValueError(f"{path}: no data rows after the header")

    frame = pd.DataFrame({name: np.asarray(values, dtype=float) for name, values in columns.items()})
    frame.attrs.update(source=source, comments=comments, metadata=metadata, path=str(path), label=path.stem)
    return frame

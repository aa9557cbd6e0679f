"""Tabulated tunnel data (docs/formats.md, "Tabulated tunnel data"): reading and checking a file.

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
Empty cells are missing values.  An optional ``direction`` column (``up`` or ``down``)
says which sweep of a static test a row belongs to (`read_sweeps`); within a sweep the angles
are strictly monotone in file order, either way (refused otherwise, by `read_tunnel_csv`, for
``tunnel compare`` and ``tunnel sections infer`` alike).  pandas is imported inside the functions.
"""

from __future__ import annotations

import csv
import hashlib
import math
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tunnel.sections.textfile import UnreadableInput, read_input

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

__all__ = ["read_tunnel_csv", "read_sweeps", "DIRECTION"]

#: The optional column that says which sweep a row belongs to ("up" or "down").
DIRECTION = "direction"

_SOURCE = re.compile(r"^#\s*source\s*:\s*(.*?)\s*$", re.IGNORECASE)
_KEY_VALUE = re.compile(r"^#\s*([A-Za-z][\w -]*?)\s*:\s*(.*?)\s*$")


# --------------------------------------------------------------------------- reading


def read_tunnel_csv(path) -> pd.DataFrame:
    """Read a tunnel-data CSV (docs/formats.md).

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
        ``specimen``, ``conditions``), ``path``, ``label`` (for legends:
        the file stem) and ``sha256`` (of the bytes read).

    Raises
    ------
    ValueError
        One line naming the file and the problem: missing file, no
        ``# source:`` line or an empty one, no header, no or duplicate
        ``alpha_deg``, duplicate or empty column names, no data column, a row
        with the wrong number of cells, a cell that is not a number (with its
        line and column), a non-finite number (``nan``, ``inf``: leave a
        missing value empty), a missing angle, a row repeating an earlier
        row exactly, no data rows, or a sweep whose angles are not strictly
        monotone in file order (`_check_sweeps`); a path that is not a regular
        file or a file over `tunnel.sections.textfile.MAX_TEXT_BYTES`.
    """
    import pandas as pd

    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a directory, not a tunnel-data CSV file")
    try:  # bounded: not a device, a FIFO or a file over 64 MiB
        raw = read_input(path)
        text = raw.decode("utf-8-sig")
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file") from None
    except UnreadableInput as error:
        raise ValueError(str(error)) from None
    except OSError as error:
        raise ValueError(f"{path}: cannot read: {error.strerror or type(error).__name__}") from None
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
    if len([name for name in header if name != DIRECTION]) < 2:
        raise ValueError(f"{path}: line {header_line}: no data column besides alpha_deg")

    columns: dict[str, list] = {name: [] for name in header}
    seen_rows: dict[tuple, int] = {}
    lines: list[int] = []
    for (number, _), cells in zip(rows[1:], parsed[1:]):
        if len(cells) != len(header):
            raise ValueError(f"{path}: line {number}: {len(cells)} cells, the header has {len(header)}")
        lines.append(number)
        for name, cell in zip(header, cells):
            cell = cell.strip()
            if name == DIRECTION:
                if cell.lower() not in ("up", "down"):
                    raise ValueError(
                        f"{path}: line {number}, column {DIRECTION}: must be 'up' or 'down' (got {cell!r})"
                    )
                columns[name].append(cell.lower())
                continue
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
    _check_sweeps(path, columns["alpha_deg"], columns.get(DIRECTION), lines)

    frame = pd.DataFrame(
        {name: np.asarray(values, dtype=object if name == DIRECTION else float) for name, values in columns.items()}
    )
    frame.attrs.update(
        source=source,
        comments=comments,
        metadata=metadata,
        path=str(path),
        label=path.stem,
        lines=lines,
        sha256=hashlib.sha256(raw).hexdigest(),
    )
    return frame


def _check_sweeps(path, alpha: list, direction: list | None, lines: list[int]) -> None:
    """docs/formats.md: within a sweep (the rows of one ``direction``, every row without the
    column) the angles are strictly monotone in file order, either way.  Raises ValueError
    naming the file, the line and ``alpha_deg`` at the first angle that breaks it."""
    a_all = np.asarray(alpha, dtype=float)
    d_all = np.asarray(direction, dtype=object).astype(str) if direction is not None else np.full(a_all.size, "up")
    for d in ("up", "down"):
        rows = np.flatnonzero(d_all == d)
        a = a_all[rows]
        steps = np.diff(a)
        if steps.size and not (np.all(steps > 0) or np.all(steps < 0)):
            sign = np.sign(steps[0]) if steps[0] != 0 else 1.0
            k = int(np.flatnonzero(np.sign(steps) != sign)[0]) + 1
            raise ValueError(
                f"{path}: line {lines[rows[k]]}: alpha_deg: the {d} sweep is not monotone "
                f"({a[k - 1]:g} then {a[k]:g} deg; a sweep's angles must increase or decrease strictly)"
            )


def read_sweeps(path) -> list[tuple[str, np.ndarray, dict[str, np.ndarray]]]:
    """The measured static sweeps of a tunnel-data CSV, for `tunnel sections infer`.

    Rows with ``direction`` "up" form the up sweep and rows with "down" the down sweep;
    without a ``direction`` column every row is the up sweep.  Within a sweep the angles
    must be strictly monotone in file order (either way); each sweep is returned with
    its angles increasing.

    Returns
    -------
    list of (direction, alpha_deg, {column: values})
        Up first.  Values are NaN where a cell is empty.

    Raises
    ------
    ValueError
        Everything `read_tunnel_csv` refuses, among it (one line naming the file, the line
        and ``alpha_deg``) a sweep whose angles are not strictly monotone.
    """
    frame = read_tunnel_csv(path)  # its sweeps are strictly monotone (`_check_sweeps`)
    if DIRECTION in frame:
        direction = np.asarray(frame[DIRECTION]).astype(str)
    else:
        direction = np.full(len(frame), "up")
    out = []
    columns = [c for c in frame.columns if c not in ("alpha_deg", DIRECTION)]
    for d in ("up", "down"):
        rows = np.flatnonzero(direction == d)
        if not rows.size:
            continue
        a = np.asarray(frame["alpha_deg"], dtype=float)[rows]
        order = np.argsort(a)
        out.append((d, a[order], {c: np.asarray(frame[c], dtype=float)[rows][order] for c in columns}))
    return out

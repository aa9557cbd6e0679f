"""A run against tabulated tunnel data: the rows compared, the simulation interpolated onto
the data's angles, the RMS and largest difference per column (`compare`), and the summary
table of it.  The data comes from `tunnel.io.tables.read_tunnel_csv` (any frame with
``alpha_deg`` will do); data angles outside the simulated range are excluded and listed,
empty cells are skipped.  The overlay figure is `tunnel.plots.comparison.plot_compare`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from tunnel.results.records import RunRecord

__all__ = [
    "compare",
    "select_rows",
    "simulation_curve",
    "check_compare_columns",
    "format_compare_table",
    "COMPARE_TABLE_COLUMNS",
]

#: Header of the rows `format_compare_table` returns.
COMPARE_TABLE_COLUMNS = ("column", "n", "RMS", "max |diff|", "at alpha [deg]", "mean diff", "excluded alpha [deg]")

#: Relative slack on the simulated angle range (round-off in angle lists).
_RANGE_RTOL = 1e-9


def select_rows(
    run: RunRecord, direction: str | None = None, branch: int | None = None
) -> tuple[np.ndarray, dict[str, Any]]:
    """Rows of ``run.reduction`` a comparison uses.

    For a static run with ``direction`` / ``branch`` columns, the rows of one
    sweep direction and branch: by default ``"up"`` (else the only direction
    present) and branch 0 (else the lowest present).  Other runs: all rows.

    Returns
    -------
    rows : ndarray of int
    selection : dict
        ``{"direction": str, "branch": int}`` for a static run, else ``{}``.

    Raises
    ------
    ValueError
        If a requested direction or branch is not in the run (the message
        lists those present).
    """
    red = run.reduction
    n = np.size(red.get("alpha_deg", []))
    if run.rig_kind != "static" or ("direction" not in red and "branch" not in red):
        if direction is not None or branch is not None:
            if run.rig_kind != "static":
                raise ValueError(f"direction/branch select static sweeps; this is a {run.rig_kind} run")
        return np.arange(n), {}
    directions = np.asarray(red["direction"]).astype(str) if "direction" in red else np.full(n, "up")
    branches = np.asarray(red["branch"]).astype(int) if "branch" in red else np.zeros(n, dtype=int)
    present_d = sorted(set(directions.tolist()))
    present_b = sorted(set(branches.tolist()))
    if direction is None:
        direction = "up" if "up" in present_d else (present_d[0] if present_d else "up")
    elif direction not in present_d:
        raise ValueError(f"no {direction!r} sweep in the run (directions: {', '.join(present_d)})")
    if branch is None:
        branch = 0 if 0 in present_b else (present_b[0] if present_b else 0)
    elif int(branch) not in present_b:
        raise ValueError(f"no branch {branch} in the run (branches: {', '.join(map(str, present_b))})")
    rows = np.flatnonzero((directions == direction) & (branches == int(branch)))
    if rows.size == 0:
        raise ValueError(f"the run has no rows for direction {direction!r}, branch {branch}")
    return rows, {"direction": str(direction), "branch": int(branch)}


def simulation_curve(run: RunRecord, column: str, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sorted, finite (alpha, value) of a reduction column; repeated angles averaged."""
    alpha = np.asarray(run.reduction["alpha_deg"], dtype=float)[rows]
    values = np.asarray(run.reduction[column], dtype=float)[rows]
    keep = np.isfinite(alpha) & np.isfinite(values)
    alpha, values = alpha[keep], values[keep]
    unique, inverse = np.unique(alpha, return_inverse=True)
    sums = np.bincount(inverse, weights=values, minlength=unique.size)
    counts = np.bincount(inverse, minlength=unique.size)
    return unique, sums / np.maximum(counts, 1)


def check_compare_columns(
    data: Any, reduction_columns: Iterable[str], columns: Sequence[str] | None = None
) -> list[str]:
    """The data columns `compare` will compare; ValueError (one line) if it cannot.

    ``reduction_columns`` are the run's `/reduction` column names (before a
    run: those its rig kind will have), so a data file can be checked before
    the run it is compared with.
    """
    reduction_columns = list(reduction_columns)
    if "alpha_deg" not in reduction_columns:
        raise ValueError("the run's /reduction has no alpha_deg column")
    if "alpha_deg" not in data:
        raise ValueError("the data has no alpha_deg column")
    names = [c for c in data.columns if c not in ("alpha_deg", "direction")] if columns is None else list(columns)
    missing = [c for c in names if c not in data.columns]
    if missing:
        raise ValueError(f"the data has no column(s) {', '.join(missing)}")
    matched = [c for c in names if c in reduction_columns]
    if names and not matched:
        available = sorted(k for k in reduction_columns if k not in ("alpha_deg", "direction", "branch"))
        raise ValueError(
            f"none of the data columns ({', '.join(names)}) is in the run's /reduction (it has: {', '.join(available)})"
        )
    return names


def compare(
    run: RunRecord,
    data: Any,
    *,
    direction: str | None = None,
    branch: int | None = None,
    columns: Sequence[str] | None = None,
) -> dict[str, dict[str, Any]]:
    """Compare a run's `/reduction` with tunnel data at the data's angles.

    Parameters
    ----------
    run : RunRecord
        The simulation; ``run.reduction`` must hold ``alpha_deg``.
    data : pandas.DataFrame
        From `read_tunnel_csv` (or any frame with ``alpha_deg``).
    direction, branch : optional
        Static runs: which sweep to compare (see `select_rows`; default the
        up sweep, symmetric branch).
    columns : sequence of str, optional
        Data columns to compare; default all but ``alpha_deg``.

    Returns
    -------
    dict
        Data column -> dict with
        ``status``: ``"ok"``, ``"not in run"`` (no such `/reduction` column)
        or ``"no overlap"`` (no data angle inside the simulated range);
        ``n``: points compared; ``rms``, ``max_abs``: RMS and largest
        ``|simulation - data|``; ``alpha_at_max_deg``: the data angle of the
        largest [deg]; ``mean_difference``: mean of ``simulation - data``
        (NaN where nothing is compared); ``excluded_alpha_deg``: list of data
        angles outside the simulated range [deg]; ``simulated_range_deg``:
        (min, max) or None; ``alpha_deg``, ``simulation``, ``data``,
        ``difference``: the compared points (ndarray); ``selection``: see
        `select_rows`.  Data points with an empty cell are skipped.

    Raises
    ------
    ValueError
        If the run has no ``alpha_deg`` in `/reduction`, the data has no
        ``alpha_deg``, a requested column is not in the data, or none of the
        data columns is a `/reduction` column of the run.
    """
    names = check_compare_columns(data, run.reduction, columns)
    rows, selection = select_rows(run, direction, branch)
    if "direction" in data.columns and "direction" in selection:  # the data's rows of that sweep
        data = data[np.asarray(data["direction"]).astype(str) == selection["direction"]]
    data_alpha_all = np.asarray(data["alpha_deg"], dtype=float)
    result: dict[str, dict[str, Any]] = {}
    for name in names:
        entry: dict[str, Any] = {
            "status": "not in run",
            "n": 0,
            "rms": math.nan,
            "max_abs": math.nan,
            "alpha_at_max_deg": math.nan,
            "mean_difference": math.nan,
            "excluded_alpha_deg": [],
            "simulated_range_deg": None,
            "selection": dict(selection),
            "alpha_deg": np.empty(0),
            "simulation": np.empty(0),
            "data": np.empty(0),
            "difference": np.empty(0),
        }
        result[name] = entry
        if name not in run.reduction:
            continue
        sim_alpha, sim_values = simulation_curve(run, name, rows)
        values = np.asarray(data[name], dtype=float)
        present = np.isfinite(values)
        alpha, values = data_alpha_all[present], values[present]
        if sim_alpha.size == 0:
            entry.update(status="no overlap", excluded_alpha_deg=[float(a) for a in alpha])
            continue
        lo, hi = float(sim_alpha[0]), float(sim_alpha[-1])
        slack = _RANGE_RTOL * max(1.0, abs(lo), abs(hi))
        inside = (alpha >= lo - slack) & (alpha <= hi + slack)
        entry["simulated_range_deg"] = (lo, hi)
        entry["excluded_alpha_deg"] = [float(a) for a in alpha[~inside]]
        if not np.any(inside):
            entry["status"] = "no overlap"
            continue
        alpha, values = alpha[inside], values[inside]
        simulated = np.interp(alpha, sim_alpha, sim_values)
        difference = simulated - values
        worst = int(np.argmax(np.abs(difference)))
        entry.update(
            status="ok",
            n=int(alpha.size),
            rms=float(np.sqrt(np.mean(difference**2))),
            max_abs=float(abs(difference[worst])),
            alpha_at_max_deg=float(alpha[worst]),
            mean_difference=float(np.mean(difference)),
            alpha_deg=alpha,
            simulation=simulated,
            data=values,
            difference=difference,
        )
    return result


def _number(value: float) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.4g}"


def format_compare_table(result: dict[str, dict[str, Any]]) -> list[tuple[str, ...]]:
    """Rows of strings for a summary table, one per compared column.

    Parameters
    ----------
    result : dict
        From `compare`.

    Returns
    -------
    list of tuple of str
        In the order of `COMPARE_TABLE_COLUMNS`: column, n, RMS, max |diff|,
        alpha of the max [deg], mean difference (simulation - data), and the
        excluded angles ("-" if none); a column the run lacks says
        "not in run" in the last cell, one without overlap "no overlap: ...".
    """
    rows: list[tuple[str, ...]] = []
    for name, entry in result.items():
        excluded = ", ".join(f"{a:g}" for a in entry.get("excluded_alpha_deg", [])) or "-"
        if entry["status"] == "not in run":
            excluded = "not in run"
        elif entry["status"] == "no overlap":
            excluded = f"no overlap: {excluded}"
        rows.append(
            (
                name,
                str(entry["n"]),
                _number(entry["rms"]),
                _number(entry["max_abs"]),
                _number(entry["alpha_at_max_deg"]),
                _number(entry["mean_difference"]),
                excluded,
            )
        )
    return rows

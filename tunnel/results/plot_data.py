"""The numbers behind the figures of a run: curves, loops, cycle phases, events.

Domain code, no drawing: each function takes a `RunRecord` (and a case) and
returns arrays or plain values that the figures of `tunnel.plots` draw and
the tests check directly.  Span loads are in `tunnel.results.span_loads`.

``c_ref`` (`reference_chord`) is taken from the rig (``reference_chord``),
else from ``[reference] chord`` of the stored specimen TOML, else the mean
panel chord.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Sequence
from typing import Any

import numpy as np

from tunnel.results.records import CaseRecord, RunRecord
from tunnel.results.reduction import hysteresis_loop

__all__ = [
    "DAMPING_COLUMN",
    "DIRECTION_ORDER",
    "as_case",
    "finite_or_none",
    "reference_chord",
    "case_alphas",
    "case_index_at",
    "nearest_distinct",
    "static_curves",
    "static_span_load_alphas",
    "travelled_chords",
    "reduction_curve",
    "data_series",
    "default_loop_alphas",
    "default_cycle_alphas",
    "least_damped_alpha",
    "cycle_layout",
    "displacement_name",
    "case_series",
    "loop_data",
    "cycle_phase_indices",
    "flight_events",
    "flight_snapshot_times",
    "has_panels",
]

#: The damping parameter of each oscillation rig (a `/reduction` column).
DAMPING_COLUMN = {"roll-osc": "Clp_plus_Clbetadot_sin_alpha", "pitch-osc": "Cmq_plus_Cmalphadot"}
#: Sweep directions in drawing order.
DIRECTION_ORDER = {"up": 0, "down": 1}


# --------------------------------------------------------------------------- cases


def as_case(run: RunRecord, case: int | CaseRecord) -> CaseRecord:
    if isinstance(case, CaseRecord):
        return case
    return run.cases[int(case)]


def finite_or_none(value: Any) -> float | None:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def reference_chord(run: RunRecord) -> float:
    """Reference chord c_ref [length] used to normalise span loads and travel.

    Looked up, in order, as ``run.rig["reference_chord"]`` (or ``c_ref``),
    ``[reference] chord`` of the stored specimen TOML, the mean of
    ``run.panel_geometry["chord"]``; 1.0 if none is available.
    """
    for key in ("reference_chord", "c_ref"):
        value = finite_or_none(run.rig.get(key))
        if value is not None and value > 0:
            return value
    try:
        value = finite_or_none(tomllib.loads(run.specimen_source)["reference"]["chord"])
    except (tomllib.TOMLDecodeError, KeyError, TypeError):
        value = None
    if value is not None and value > 0:
        return value
    chord = run.panel_geometry.get("chord")
    if chord is not None and np.size(chord):
        return float(np.mean(chord))
    return 1.0


def case_alphas(run: RunRecord) -> np.ndarray:
    values = [finite_or_none(c.attrs.get("alpha_deg")) for c in run.cases]
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def case_index_at(run: RunRecord, alpha_deg: float) -> int:
    """Index of the case whose ``alpha_deg`` attribute is nearest to ``alpha_deg``.

    Raises
    ------
    ValueError
        If the run has no case with a finite ``alpha_deg``.
    """
    alphas = case_alphas(run)
    if not np.any(np.isfinite(alphas)):
        raise ValueError("the run has no case with an alpha_deg attribute")
    return int(np.nanargmin(np.abs(alphas - float(alpha_deg))))


def nearest_distinct(available: np.ndarray, targets: Sequence[float] | np.ndarray) -> list[float]:
    """Each target snapped to the nearest available value; duplicates dropped, sorted."""
    available = np.asarray(available, dtype=float)
    available = available[np.isfinite(available)]
    out: list[float] = []
    for target in targets:
        if available.size == 0:
            break
        value = float(available[np.argmin(np.abs(available - target))])
        if value not in out:
            out.append(value)
    return sorted(out)


# --------------------------------------------------------------------------- static


def _column(values, n: int, default) -> np.ndarray:
    if values is None:
        return np.array([default] * n)
    return np.asarray(values)


def static_curves(run: RunRecord, coefficient: str = "CL") -> list[dict[str, Any]]:
    """One curve of a coefficient against alpha per (branch, direction) of a static run.

    Parameters
    ----------
    run : RunRecord
        ``run.reduction`` (``alpha_deg``, the coefficient, ``direction``,
        ``branch``) if it has the coefficient, else the last sample of each
        case (attrs ``alpha_deg``, ``direction``, ``branch``).
    coefficient : str
        ``CL``, ``CD``, ``CY``, ``Cl``, ``Cm`` or ``Cn``.

    Returns
    -------
    list of dict
        Ordered by branch, then "up" before "down".  Each has ``label``,
        ``branch`` (int), ``direction`` (str), ``alpha_deg`` (n,) [deg] and
        ``values`` (n,) [1] in sweep order (the order the run visited them),
        and ``rows`` (n,) int: the `/reduction` rows (= case indices).
    """
    red = run.reduction
    if coefficient in red and "alpha_deg" in red:
        alpha = np.asarray(red["alpha_deg"], dtype=float)
        values = np.asarray(red[coefficient], dtype=float)
        n = alpha.size
        direction = _column(red.get("direction"), n, "up").astype(str)
        branch = _column(red.get("branch"), n, 0).astype(int)
    else:
        cases = [c for c in run.cases if coefficient in c.coefficients]
        if not cases:
            return []
        alpha = np.array([float(c.attrs.get("alpha_deg", np.nan)) for c in run.cases], dtype=float)
        values = np.array(
            [
                float(np.asarray(c.coefficients[coefficient]).reshape(-1)[-1])
                if coefficient in c.coefficients
                else np.nan
                for c in run.cases
            ]
        )
        direction = np.array([str(c.attrs.get("direction", "up")) for c in run.cases])
        branch = np.array([int(c.attrs.get("branch", 0)) for c in run.cases])
    keys = sorted(
        {(int(b), str(d)) for b, d in zip(branch, direction)},
        key=lambda bd: (bd[0], DIRECTION_ORDER.get(bd[1], 2), bd[1]),
    )
    curves = []
    for b, d in keys:
        rows = np.flatnonzero((branch == b) & (direction == d))
        kind = {0: "symmetric", 1: "asymmetric"}.get(b, f"branch {b}")
        curves.append(
            {
                "label": f"{d}, {kind}",
                "branch": b,
                "direction": d,
                "alpha_deg": alpha[rows],
                "values": values[rows],
                "rows": rows,
            }
        )
    return curves


def static_span_load_alphas(run: RunRecord) -> list[float]:
    """Angles for the static span-load figure [deg].

    ``run.rig["span_load_alpha_deg"]`` if given (snapped to simulated
    angles); else the angle of maximum CL of the up-sweep symmetric curve
    (the first curve if there is none) and two above it, a third and two
    thirds of the way from there to the largest angle.
    """
    alphas = case_alphas(run)
    requested = run.rig.get("span_load_alpha_deg")
    if requested is not None and np.size(requested):
        return nearest_distinct(alphas, np.atleast_1d(np.asarray(requested, dtype=float)))
    curves = static_curves(run, "CL")
    if not curves:
        return nearest_distinct(alphas, [np.nanmax(alphas)]) if np.any(np.isfinite(alphas)) else []
    main = next((c for c in curves if c["direction"] == "up" and c["branch"] == 0), curves[0])
    finite = np.isfinite(main["values"])
    if not np.any(finite):
        return []
    a, v = main["alpha_deg"][finite], main["values"][finite]
    a_stall = float(a[np.argmax(v)])
    top = float(np.nanmax(alphas))
    targets = [a_stall]
    if top > a_stall:
        targets += [a_stall + (top - a_stall) / 3.0, a_stall + 2.0 * (top - a_stall) / 3.0]
    return nearest_distinct(alphas, targets)


def travelled_chords(run: RunRecord, case: int | CaseRecord) -> np.ndarray:
    """Distance travelled since the start in reference chords, ``s = int V dt / c_ref``.

    Parameters
    ----------
    case : CaseRecord or int

    Returns
    -------
    ndarray, shape (n_t,) [1]
        From ``state/V`` (trapezoid rule) if present, else ``rig["velocity"] t``.
    """
    case = as_case(run, case)
    t = np.asarray(case.time, dtype=float)
    c_ref = reference_chord(run)
    speed = case.state.get("V")
    if speed is not None and np.size(speed) == t.size:
        speed = np.asarray(speed, dtype=float)
        distance = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
    else:
        velocity = finite_or_none(run.rig.get("velocity"))
        if velocity is None:
            raise ValueError("no state/V and no rig velocity: cannot compute travelled chords")
        distance = velocity * (t - t[0])
    return distance / c_ref


# --------------------------------------------------------------------------- oscillation: reduction


def reduction_curve(run: RunRecord, column: str) -> tuple[np.ndarray, np.ndarray]:
    """A `/reduction` column against ``alpha_deg``, sorted by angle.

    Returns
    -------
    alpha_deg : ndarray, shape (n,) [deg]
        Mean angle of each case.
    values : ndarray, shape (n,)
        The column, in its `/reduction` units (see `unit_of`).

    Raises
    ------
    ValueError
        If ``run.reduction`` lacks ``alpha_deg`` or the column.
    """
    red = run.reduction
    for name in ("alpha_deg", column):
        if name not in red:
            raise ValueError(f"the run's /reduction has no column {name!r}")
    alpha = np.asarray(red["alpha_deg"], dtype=float)
    values = np.asarray(red[column], dtype=float)
    order = np.argsort(alpha, kind="stable")
    return alpha[order], values[order]


def data_series(data: Any, column: str) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Tunnel data as (label, alpha, values) triples: DataFrame/mapping or triples."""
    if data is None:
        return []
    if hasattr(data, "columns") or isinstance(data, dict):
        if column not in data or "alpha_deg" not in data:
            return []
        attrs = getattr(data, "attrs", {}) or {}
        label = str(attrs.get("label", "tunnel data"))
        return [(label, np.asarray(data["alpha_deg"], dtype=float), np.asarray(data[column], dtype=float))]
    return [(str(label), np.asarray(a, dtype=float), np.asarray(v, dtype=float)) for label, a, v in data]


def default_loop_alphas(run: RunRecord, n: int = 4) -> list[float]:
    """Mean angles for hysteresis loops [deg]: ``n`` spread over the range plus
    the angle where the damping parameter is most positive (least damped)."""
    alphas = case_alphas(run)
    finite = np.sort(alphas[np.isfinite(alphas)])
    if finite.size == 0:
        return []
    targets = list(np.linspace(finite[0], finite[-1], min(n, finite.size)))
    column = DAMPING_COLUMN.get(run.rig_kind)
    if column in run.reduction and "alpha_deg" in run.reduction:
        a, v = reduction_curve(run, column)
        if np.any(np.isfinite(v)):
            targets.append(float(a[np.nanargmax(v)]))
    return nearest_distinct(alphas, targets)


def default_cycle_alphas(run: RunRecord) -> list[float]:
    """Mean angles for the span-load-through-a-cycle strip [deg].

    The angle where the damping parameter is most positive (least damped),
    the nearest lower angle that is still damped (parameter < 0), and the
    lowest angle: the attached reference, the last damped angle and the loss.
    """
    alphas = case_alphas(run)
    finite = np.sort(alphas[np.isfinite(alphas)])
    if finite.size == 0:
        return []
    targets = [float(finite[0])]
    column = DAMPING_COLUMN.get(run.rig_kind)
    if column in run.reduction and "alpha_deg" in run.reduction:
        a, v = reduction_curve(run, column)
        ok = np.isfinite(v)
        if np.any(ok):
            worst = float(a[np.nanargmax(v)])
            targets.append(worst)
            damped = a[ok & (v < 0.0) & (a < worst)]
            if damped.size:
                targets.append(float(damped.max()))
    else:
        targets.append(float(finite[-1]))
    return nearest_distinct(alphas, targets)


def least_damped_alpha(run: RunRecord) -> float:
    """Mean angle [deg] where the rig's damping parameter (`DAMPING_COLUMN`) is most positive
    (least damped); the first angle if the column holds no finite value, the lowest case angle
    if the run's `/reduction` has no such column."""
    column = DAMPING_COLUMN.get(run.rig_kind)
    if column in run.reduction and "alpha_deg" in run.reduction:
        a, v = reduction_curve(run, column)
        return float(a[np.nanargmax(v)]) if np.any(np.isfinite(v)) else float(a[0])
    return float(np.nanmin(case_alphas(run)))


# --------------------------------------------------------------------------- oscillation: histories


def cycle_layout(run: RunRecord, case: CaseRecord) -> dict:
    """omega [rad/s], samples per cycle m, whole cycles, discarded cycles of a case."""
    t = np.asarray(case.time, dtype=float)
    frequency = finite_or_none(run.rig.get("frequency_hz"))
    if frequency is None and "frequency_hz" in run.reduction and np.size(run.reduction["frequency_hz"]):
        frequency = finite_or_none(np.asarray(run.reduction["frequency_hz"]).reshape(-1)[0])
    if frequency is None or frequency <= 0:
        raise ValueError("the rig has no frequency_hz")
    omega = 2.0 * math.pi * frequency
    m = run.rig.get("steps_per_cycle")
    if m is None:
        if t.size < 2:
            raise ValueError("a single sample has no cycle")
        m = round((2.0 * math.pi / omega) / ((t[-1] - t[0]) / (t.size - 1)))
    m = int(m)
    n_cycles = (t.size - 1) // m if (t.size - 1) % m == 0 else t.size // m
    if n_cycles < 1:
        raise ValueError(f"the record ({t.size} samples) holds no whole cycle of {m} samples")
    n_discard = int(run.rig.get("discard_cycles", 1))
    n_discard = min(max(n_discard, 0), n_cycles - 1)
    return {"omega": omega, "samples_per_cycle": m, "n_cycles": n_cycles, "n_discard": n_discard}


def displacement_name(run: RunRecord, case: CaseRecord) -> str:
    if run.rig_kind == "roll-osc":
        return "phi_deg"
    for name in ("theta_deg", "alpha_deg"):
        if name in case.state:
            return name
    return "theta_deg"


def case_series(case: CaseRecord, name: str) -> tuple[np.ndarray | None, str]:
    """A time history by name and the group it lives in."""
    for group in ("state", "coefficients", "controls"):
        values = getattr(case, group).get(name)
        if values is not None:
            return np.asarray(values, dtype=float), group
    return None, ""


def loop_data(run: RunRecord, case: int | CaseRecord, coefficient: str, displacement: str | None = None) -> dict:
    """The retained cycles' hysteresis loop of a coefficient (via `hysteresis_loop`).

    Parameters
    ----------
    case : CaseRecord or int
    coefficient : str
        e.g. ``"Cl"`` [1].
    displacement : str, optional
        State drawn on the x axis; default ``phi_deg`` (roll-osc), else
        ``alpha_deg`` if present, else ``theta_deg`` [deg].

    Returns
    -------
    dict
        `tunnel.results.reduction.hysteresis_loop` output (``displacement``,
        ``signal``, ``area`` [deg x coefficient], ...) plus ``name`` (the
        displacement state) and ``n_discard``.
    """
    case = as_case(run, case)
    if displacement is None:
        displacement = (
            "phi_deg" if run.rig_kind == "roll-osc" else ("alpha_deg" if "alpha_deg" in case.state else "theta_deg")
        )
    layout = cycle_layout(run, case)
    x, _ = case_series(case, displacement)
    c, _ = case_series(case, coefficient)
    if x is None or c is None:
        raise ValueError(f"the case lacks {displacement if x is None else coefficient}")
    loop = hysteresis_loop(case.time, x, c, layout["n_discard"], omega=layout["omega"])
    loop.update(name=displacement, n_discard=layout["n_discard"])
    return loop


def cycle_phase_indices(run: RunRecord, case: int | CaseRecord, n_phases: int = 8, cycle: int = -1) -> dict:
    """Samples at ``n_phases`` equally spaced phases of one cycle (default the last).

    Parameters
    ----------
    case : CaseRecord or int
    n_phases : int
        Snapshots per cycle; phases ``j 360 / n_phases`` deg, j = 0 .. n-1,
        rounded to the nearest sample.
    cycle : int
        Cycle number counted from 0; negative from the end (-1 = last).

    Returns
    -------
    dict
        ``indices`` (n_phases,) int into ``case.time``; ``time`` [s];
        ``phase_deg`` the displacement phase ``omega t mod 360`` [deg] of
        each sample; ``cycle`` the cycle used (non-negative).
    """
    case = as_case(run, case)
    layout = cycle_layout(run, case)
    m, n_cycles = layout["samples_per_cycle"], layout["n_cycles"]
    k = cycle + n_cycles if cycle < 0 else cycle
    if not 0 <= k < n_cycles:
        raise ValueError(f"cycle {cycle} out of range: the record holds {n_cycles} cycles")
    if n_phases < 1:
        raise ValueError(f"n_phases must be >= 1, got {n_phases}")
    indices = k * m + np.round(np.arange(n_phases) * m / n_phases).astype(int)
    t = np.asarray(case.time, dtype=float)[indices]
    phase = np.mod(np.degrees(layout["omega"] * t), 360.0)
    phase = np.where(np.isclose(phase, 360.0), 0.0, phase)
    return {"indices": indices, "time": t, "phase_deg": phase, "cycle": k}


# --------------------------------------------------------------------------- free flight


def flight_events(case: CaseRecord) -> dict[str, float]:
    """Named event times [s] of a flight case, from its attributes.

    ``attrs["events"]`` if it is a mapping of name -> time, plus every
    attribute ``t_<name>`` holding a finite number (e.g. ``t_stall``).
    Missing or malformed entries are ignored.
    """
    attrs = case.attrs
    events: dict[str, float] = {}
    raw = attrs.get("events")
    if isinstance(raw, dict):
        for name, value in raw.items():
            value = finite_or_none(value)
            if value is not None:
                events[str(name).removeprefix("t_")] = value
    for key, value in attrs.items():
        if isinstance(key, str) and key.startswith("t_") and not isinstance(value, (bool, np.bool_)):
            value = finite_or_none(value)
            if value is not None:
                events[key[2:]] = value
    return events


def flight_snapshot_times(run: RunRecord, case: int | CaseRecord = 0) -> list[tuple[str, float]]:
    """Default times for flight span-load snapshots: ``[(label, t [s]), ...]``.

    The stall penetration (``t_stall``, see `flight_events`) if recorded and
    the time of peak ``|p|`` if the case has a roll rate; the last sample if
    neither.
    """
    case = as_case(run, case)
    t = np.asarray(case.time, dtype=float)
    out: list[tuple[str, float]] = []
    events = flight_events(case)
    if "stall" in events:
        out.append(("stall", events["stall"]))
    p = case.state.get("p")
    if p is not None and np.size(p) == t.size and np.any(np.isfinite(p)):
        out.append(("peak |p|", float(t[np.nanargmax(np.abs(np.asarray(p, dtype=float)))])))
    if not out:
        out.append(("end", float(t[-1])))
    return out


def has_panels(run: RunRecord, name: str = "cl") -> bool:
    """True if every case of the run holds ``panels/<name>`` (and there is a case)."""
    return bool(run.cases) and all(name in c.panels for c in run.cases)

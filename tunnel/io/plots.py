"""Figures of a run: what a tunnel engineer draws from a `RunRecord`, as PNG.

Every public ``plot_*`` function takes arrays or a `RunRecord` and returns a
new `matplotlib.figure.Figure` with an Agg canvas attached; nothing touches
pyplot's global state, so figures can be built in threads or worker processes
and are freed when dropped.  matplotlib is imported inside the functions that
need it: importing this module loads numpy only.

Drawing time matters (the PNGs are part of the main job): figures use fixed
margins rather than a layout engine, few ticks, one axes per quantity rather
than per snapshot (the span load through a cycle overlays its phases), and
the renderers of all figures share one mathtext parser.

The numbers behind the figures come from small data functions that the tests
check directly (`static_curves`, `reduction_curve`, `span_load`,
`cycle_phase_indices`, `loop_data`, `travelled_chords`,
`flight_snapshot_times`, ...); the figures only draw them.

`render_run` writes every figure of a rig kind as ``<stem>-<what>.png``:

============  ===========================================================
rig kind      files
============  ===========================================================
static        ``coefficients``, ``span-load``, ``impulsive-start`` (only
              with ``rig["start"] == "impulsive"`` and time histories)
roll-osc      ``damping``, ``derivatives``, ``loops``, ``time-history``,
              ``span-load-cycle``
pitch-osc     ``damping``, ``derivatives``, ``loops``, ``time-history``,
              ``span-load-cycle``
free-flight   ``longitudinal``, ``lateral``, ``span-load``
============  ===========================================================

A figure whose data the run does not hold (no panels, no ``/reduction``
column) is skipped with a log message, not drawn empty.

Span loads are ``cl c / c_ref`` (or ``gamma``) against the signed span station
of each panel (``run.panel_geometry["span_station"]``: y for horizontal
surfaces, so the left wing is at negative stations).  Stalled panels are
drawn as filled red markers.  ``c_ref`` is taken from the rig
(``reference_chord``), else from ``[reference] chord`` of the stored specimen
TOML, else the mean panel chord.
"""

from __future__ import annotations

import logging
import math
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from tunnel.conventions import quantity_unit
from tunnel.records import CaseRecord, RunRecord
from tunnel.reduction import hysteresis_loop

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "DAMPING_COLUMN",
    "quantity_label",
    "unit_of",
    "reference_chord",
    "case_index_at",
    "span_load",
    "static_curves",
    "static_span_load_alphas",
    "travelled_chords",
    "plot_static_coefficients",
    "plot_static_span_loads",
    "plot_impulsive_start",
    "reduction_curve",
    "plot_damping",
    "plot_reduction_columns",
    "default_loop_alphas",
    "default_cycle_alphas",
    "loop_data",
    "plot_hysteresis_loops",
    "plot_time_histories",
    "cycle_phase_indices",
    "plot_span_load_cycle",
    "write_span_load_animation",
    "flight_events",
    "flight_snapshot_times",
    "plot_flight_longitudinal",
    "plot_flight_lateral",
    "plot_span_load_snapshots",
    "render_run",
]

log = logging.getLogger(__name__)

#: The damping parameter of each oscillation rig (a `/reduction` column).
DAMPING_COLUMN = {"roll-osc": "Clp_plus_Clbetadot_sin_alpha", "pitch-osc": "Cmq_plus_Cmalphadot"}

#: Secondary `/reduction` columns drawn in the ``derivatives`` figure.
_SECONDARY_COLUMNS = {
    "roll-osc": ("Clbeta_sin_alpha_minus_k2_Clpdot", "Cnp_plus_Cnbetadot_sin_alpha",
                 "CYp_plus_CYbetadot_sin_alpha", "Cnbeta_sin_alpha_minus_k2_Cnpdot"),
    "pitch-osc": ("Cmalpha_minus_k2_Cmqdot", "CLalpha_minus_k2_CLqdot"),
}
_PITCH_DAMPING_COLUMNS = ("Cmq_plus_Cmalphadot", "CLq_plus_CLalphadot")

_SYMBOLS = {
    "CL": "$C_L$", "CD": "$C_D$", "CY": "$C_Y$", "Cl": "$C_l$", "Cm": "$C_m$", "Cn": "$C_n$",
    "Clp_plus_Clbetadot_sin_alpha": r"$C_{l_p} + C_{l_{\dot\beta}}\,\sin\alpha$",
    "Clbeta_sin_alpha_minus_k2_Clpdot": r"$C_{l_\beta}\,\sin\alpha - k^2 C_{l_{\dot p}}$",
    "Cnp_plus_Cnbetadot_sin_alpha": r"$C_{n_p} + C_{n_{\dot\beta}}\,\sin\alpha$",
    "Cnbeta_sin_alpha_minus_k2_Cnpdot": r"$C_{n_\beta}\,\sin\alpha - k^2 C_{n_{\dot p}}$",
    "CYp_plus_CYbetadot_sin_alpha": r"$C_{Y_p} + C_{Y_{\dot\beta}}\,\sin\alpha$",
    "CYbeta_sin_alpha_minus_k2_CYpdot": r"$C_{Y_\beta}\,\sin\alpha - k^2 C_{Y_{\dot p}}$",
    "Cmq_plus_Cmalphadot": r"$C_{m_q} + C_{m_{\dot\alpha}}$",
    "Cmalpha_minus_k2_Cmqdot": r"$C_{m_\alpha} - k^2 C_{m_{\dot q}}$",
    "CLq_plus_CLalphadot": r"$C_{L_q} + C_{L_{\dot\alpha}}$",
    "CLalpha_minus_k2_CLqdot": r"$C_{L_\alpha} - k^2 C_{L_{\dot q}}$",
    "Cl_mean": r"$\overline{C_l}$", "Cn_mean": r"$\overline{C_n}$", "CY_mean": r"$\overline{C_Y}$",
    "CL_mean": r"$\overline{C_L}$", "Cm_mean": r"$\overline{C_m}$",
    "alpha_deg": r"$\alpha$", "beta_deg": r"$\beta$", "phi_deg": r"$\phi$",
    "theta_deg": r"$\theta$", "psi_deg": r"$\psi$", "p": "$p$", "q": "$q$", "r": "$r$",
    "V": "$V$", "altitude": "altitude", "x": "$x$", "y": "$y$", "time": "$t$",
    "tail_incidence_deg": r"$i_t$", "gamma": r"$\Gamma$", "alpha0_deg": r"$\alpha_0$",
}

_DIRECTION_STYLE = {
    "up": {"linestyle": "-", "marker": "o", "filled": True},
    "down": {"linestyle": "--", "marker": "v", "filled": False},
}
_DIRECTION_ORDER = {"up": 0, "down": 1}
_STALL_COLOR = "tab:red"

_LONGITUDINAL = ("V", "alpha_deg", "theta_deg", "q", "altitude")
_LONGITUDINAL_CONTROLS = ("tail_incidence_deg", "elevator_deg", "throttle")
_LATERAL = ("beta_deg", "phi_deg", "p", "r", "psi_deg")
_LATERAL_CONTROLS = ("aileron_deg", "rudder_deg")


# --------------------------------------------------------------------------- figures, labels

def _figure(nrows: int = 1, ncols: int = 1, *, figsize=None, sharex=False, sharey=False,
            left: float = 0.8, right: float = 0.2, bottom: float = 0.55, top: float = 0.5,
            wspace: float = 0.7, hspace: float = 0.45, width_ratios=None, height_ratios=None):
    """A new Figure with an Agg canvas and a (nrows, ncols) array of axes.

    The axes grid is placed with fixed margins, all in inches: ``left``,
    ``right``, ``bottom``, ``top`` around the grid and ``wspace``/``hspace``
    between its columns/rows.  No layout engine runs at draw time
    (constrained layout costs more than drawing a many-axes figure), so the
    builders size the margins for their labels.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    _canvas_class()(fig)
    width, height = fig.get_size_inches()
    axes_w = max((width - left - right - (ncols - 1) * wspace) / ncols, 0.1)
    axes_h = max((height - bottom - top - (nrows - 1) * hspace) / nrows, 0.1)
    gridspec = {"left": left / width, "right": 1.0 - right / width,
                "bottom": bottom / height, "top": 1.0 - top / height,
                "wspace": wspace / axes_w, "hspace": hspace / axes_h}
    if width_ratios is not None:
        gridspec["width_ratios"] = width_ratios
    if height_ratios is not None:
        gridspec["height_ratios"] = height_ratios
    axes = fig.subplots(nrows, ncols, sharex=sharex, sharey=sharey, squeeze=False,
                        gridspec_kw=gridspec)
    return fig, axes


_CANVAS: list = []


def _canvas_class():
    """An Agg canvas whose renderers share one mathtext parser (and its cache).

    Each Agg renderer owns a `MathTextParser` whose parse cache dies with it,
    so every figure would parse its labels (``$C_l$``, ...) again; sharing
    one parser makes a label cost its parse once per process.
    """
    if not _CANVAS:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        shared: list = []

        class _Canvas(FigureCanvasAgg):
            def get_renderer(self, *args, **kwargs):
                renderer = super().get_renderer(*args, **kwargs)
                parser = getattr(renderer, "mathtext_parser", None)
                if parser is not None:
                    if not shared:
                        shared.append(parser)
                    renderer.mathtext_parser = shared[0]
                return renderer

        _CANVAS.append(_Canvas)
    return _CANVAS[0]


_TICK_STEPS = (1, 2, 2.5, 5, 10)


def _few_ticks(ax: "Axes", x: int | None = None, y: int | None = 5) -> None:
    """At most ``x``/``y`` major ticks (MaxNLocator) on an axes."""
    from matplotlib.ticker import MaxNLocator

    if x:
        ax.xaxis.set_major_locator(MaxNLocator(x, steps=_TICK_STEPS))
    if y:
        ax.yaxis.set_major_locator(MaxNLocator(y, steps=_TICK_STEPS))


def unit_of(run: RunRecord | None, name: str, group: str = "") -> str:
    """Unit string of a quantity, as the HDF5 ``units`` attribute would hold it.

    Parameters
    ----------
    run : RunRecord or None
        ``run.units`` is looked up as ``"<group>/<name>"``, then ``name``.
    name : str
        Dataset name, e.g. ``"V"``, ``"phi_deg"``, ``"Clp_plus_Clbetadot_sin_alpha"``.
    group : str, optional
        "state", "coefficients", "controls", "panels", "reduction" or "".

    Returns
    -------
    str
        e.g. "deg", "ft/s", "rad/s", "1/rad"; "1" for a dimensionless value.
    """
    units = run.units if run is not None else {}
    for key in ([f"{group}/{name}"] if group else []) + [name]:
        if key in units:
            return str(units[key])
    return quantity_unit(name, run.unit_system if run is not None else "ft-slug-s")


def quantity_label(name: str, unit: str | None = None) -> str:
    """Axis label of a quantity: its symbol and, unless dimensionless, ``[unit]``.

    Parameters
    ----------
    name : str
        Dataset name (``"phi_deg"``, ``"Cl"``, ...); unknown names are shown as is.
    unit : str, optional
        Unit string; ``None``, ``""``, ``"1"`` and ``"none"`` add no bracket.
    """
    symbol = _SYMBOLS.get(name, name.replace("_deg", "").replace("_", " "))
    if unit in (None, "", "1", "none"):
        return symbol
    return f"{symbol} [{unit}]"


def _label(run: RunRecord, name: str, group: str = "") -> str:
    return quantity_label(name, unit_of(run, name, group))


def _title(run: RunRecord, what: str) -> str:
    return f"{run.specimen_name}: {what}" if run.specimen_name else what


def _signed(value: float, digits: int) -> str:
    """``+1.5`` / ``-0.3``, with no "-0.0" for values that round to zero."""
    text = f"{float(value):+.{digits}f}"
    return "+" + text[1:] if float(text) == 0.0 else text


def _legend_entries(axes) -> tuple[list, list[str]]:
    """Unique (handle, label) pairs of all axes, in drawing order."""
    handles, labels = [], []
    for ax in np.asarray(axes).flat:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    return handles, labels


def _as_case(run: RunRecord, case) -> CaseRecord:
    if isinstance(case, CaseRecord):
        return case
    return run.cases[int(case)]


def _finite(value) -> float | None:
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
        value = _finite(run.rig.get(key))
        if value is not None and value > 0:
            return value
    try:
        value = _finite(tomllib.loads(run.specimen_source)["reference"]["chord"])
    except (tomllib.TOMLDecodeError, KeyError, TypeError):
        value = None
    if value is not None and value > 0:
        return value
    chord = run.panel_geometry.get("chord")
    if chord is not None and np.size(chord):
        return float(np.mean(chord))
    return 1.0


def _case_alphas(run: RunRecord) -> np.ndarray:
    values = [_finite(c.attrs.get("alpha_deg")) for c in run.cases]
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def case_index_at(run: RunRecord, alpha_deg: float) -> int:
    """Index of the case whose ``alpha_deg`` attribute is nearest to ``alpha_deg``.

    Raises
    ------
    ValueError
        If the run has no case with a finite ``alpha_deg``.
    """
    alphas = _case_alphas(run)
    if not np.any(np.isfinite(alphas)):
        raise ValueError("the run has no case with an alpha_deg attribute")
    return int(np.nanargmin(np.abs(alphas - float(alpha_deg))))


def _nearest_distinct(available: np.ndarray, targets: Sequence[float]) -> list[float]:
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


# --------------------------------------------------------------------------- span loads

def _geometry(run: RunRecord, n_panels: int):
    geo = run.panel_geometry
    station = geo.get("span_station", geo.get("y"))
    station_label = _station_label(run)
    station = (np.asarray(station, dtype=float) if station is not None
               else np.arange(n_panels, dtype=float))
    surface = np.asarray(geo.get("surface", np.zeros(n_panels, dtype=int)), dtype=int)
    chord = geo.get("chord")
    names = geo.get("surface_names")
    n_surfaces = int(surface.max()) + 1 if surface.size else 1
    names = ([str(n) for n in np.atleast_1d(names)] if names is not None
             else [f"surface {k}" for k in range(n_surfaces)])
    names += [f"surface {k}" for k in range(len(names), n_surfaces)]
    if station.shape != (n_panels,) or surface.shape != (n_panels,):
        raise ValueError(f"panel_geometry does not match the panels: {n_panels} panels, "
                         f"span_station {station.shape}, surface {surface.shape}")
    return station, surface, chord, names, station_label


def _station_label(run: RunRecord) -> str:
    geo = run.panel_geometry
    if "span_station" in geo or "y" in geo:
        unit = unit_of(run, "span_station", "geometry")
        return "span station" if unit in ("", "1", "none") else f"span station [{unit}]"
    return "panel index"


def _wing_surface(names: list[str], surface: np.ndarray) -> int:
    """The surface called "wing" (else one whose name contains it, else the largest)."""
    lowered = [n.lower() for n in names]
    if "wing" in lowered:
        return lowered.index("wing")
    for k, name in enumerate(lowered):
        if "wing" in name:
            return k
    counts = np.bincount(surface) if surface.size else np.array([1])
    return int(np.argmax(counts))


def _panel_rows(case: CaseRecord, name: str) -> np.ndarray | None:
    value = case.panels.get(name)
    if value is None:
        return None
    value = np.asarray(value)
    return value[None, :] if value.ndim == 1 else value


def span_load(run: RunRecord, case, index: int = -1, *, quantity: str = "cl_c",
              surfaces="wing") -> dict[str, dict[str, np.ndarray]]:
    """Span loading of one sample of a case, per surface.

    Parameters
    ----------
    run : RunRecord
        Supplies ``panel_geometry`` and c_ref (see `reference_chord`).
    case : CaseRecord or int
        The case, or its index in ``run.cases``.
    index : int or array of int, optional
        Time sample (default the last); negative counts from the end.  With
        an array of k samples ``load`` and ``stalled`` are (k, n).
    quantity : {"cl_c", "gamma", "cl"}
        ``"cl_c"``: section lift times chord over c_ref, ``cl c / c_ref`` [1];
        ``"gamma"``: circulation [length^2/s]; ``"cl"``: section lift [1].
    surfaces : "wing", "all" or sequence of str
        Which surfaces: the wing (see module docstring), all, or those named.

    Returns
    -------
    dict
        surface name -> ``span_station`` (n,) [length], ``load`` (n,),
        ``stalled`` (n,) bool, ``panel`` (n,) int, sorted by span station.
    """
    case = _as_case(run, case)
    cl = _panel_rows(case, "cl")
    gamma = _panel_rows(case, "gamma")
    source = gamma if quantity == "gamma" else cl
    if quantity not in ("cl_c", "gamma", "cl"):
        raise ValueError(f"quantity must be 'cl_c', 'gamma' or 'cl', got {quantity!r}")
    if source is None:
        raise ValueError(f"the case has no panels/{'gamma' if quantity == 'gamma' else 'cl'}")
    n_panels = source.shape[1]
    station, surface, chord, names, _ = _geometry(run, n_panels)
    values = np.asarray(source[index], dtype=float)
    if quantity == "cl_c" and chord is not None:
        values = values * (np.asarray(chord, dtype=float) / reference_chord(run))
    stalled_rows = _panel_rows(case, "stalled")
    stalled = (np.asarray(stalled_rows[index], dtype=bool) if stalled_rows is not None
               else np.zeros(n_panels, dtype=bool))
    if isinstance(surfaces, str) and surfaces == "wing":
        chosen = [_wing_surface(names, surface)]
    elif isinstance(surfaces, str) and surfaces == "all":
        chosen = [k for k in range(len(names)) if np.any(surface == k)]
    else:
        wanted = [surfaces] if isinstance(surfaces, str) else list(surfaces)
        unknown = [s for s in wanted if s not in names]
        if unknown:
            raise ValueError(f"unknown surface(s) {unknown}; the specimen has {names}")
        chosen = [names.index(s) for s in wanted]
    out = {}
    for k in chosen:
        panel = np.flatnonzero(surface == k)
        panel = panel[np.argsort(station[panel], kind="stable")]
        out[names[k]] = {"span_station": station[panel], "load": values[..., panel],
                         "stalled": stalled[..., panel], "panel": panel}
    return out


def _span_load_ylabel(run: RunRecord, quantity: str) -> str:
    if quantity == "gamma":
        return _label(run, "gamma", "panels")
    if quantity == "cl":
        return "$c_l$"
    return r"$c_l\,c\,/\,c_{ref}$"


def _draw_span_load(ax: "Axes", distribution: dict, *, color=None, label=None,
                    linestyle="-", marker="o", stall_label=None, linewidth=1.4) -> None:
    """Lines of a `span_load` result; stalled panels as filled red markers."""
    multi = len(distribution) > 1
    styles = ("-", "--", ":", "-.")
    for j, (name, d) in enumerate(distribution.items()):
        line_label = f"{label}, {name}" if (multi and label) else (label or (name if multi else None))
        (line,) = ax.plot(d["span_station"], d["load"], linestyle=styles[j % 4] if multi else linestyle,
                          marker=marker, markersize=3, markerfacecolor="none", color=color,
                          linewidth=linewidth, label=line_label)
        stalled = d["stalled"]
        if np.any(stalled):
            ax.plot(d["span_station"][stalled], d["load"][stalled], linestyle="none", marker="o",
                    markersize=5, color=_STALL_COLOR, label=stall_label, zorder=3)
            stall_label = None


def _mark_sides(ax: "Axes") -> None:
    ax.axvline(0.0, color="0.6", linewidth=0.6, zorder=0)
    kwargs = {"transform": ax.transAxes, "fontsize": 7, "color": "0.35", "va": "bottom"}
    ax.text(0.02, 0.02, "left", ha="left", **kwargs)
    ax.text(0.98, 0.02, "right", ha="right", **kwargs)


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
        values = np.array([float(np.asarray(c.coefficients[coefficient]).reshape(-1)[-1])
                           if coefficient in c.coefficients else np.nan for c in run.cases])
        direction = np.array([str(c.attrs.get("direction", "up")) for c in run.cases])
        branch = np.array([int(c.attrs.get("branch", 0)) for c in run.cases])
    keys = sorted({(int(b), str(d)) for b, d in zip(branch, direction)},
                  key=lambda bd: (bd[0], _DIRECTION_ORDER.get(bd[1], 2), bd[1]))
    curves = []
    for b, d in keys:
        rows = np.flatnonzero((branch == b) & (direction == d))
        kind = {0: "symmetric", 1: "asymmetric"}.get(b, f"branch {b}")
        curves.append({"label": f"{d}, {kind}", "branch": b, "direction": d,
                       "alpha_deg": alpha[rows], "values": values[rows], "rows": rows})
    return curves


def _curve_style(curve: dict, colors: Sequence[str]) -> dict:
    style = _DIRECTION_STYLE.get(curve["direction"], {"linestyle": ":", "marker": "s", "filled": True})
    color = colors[curve["branch"] % len(colors)]
    return {"color": color, "linestyle": style["linestyle"], "marker": style["marker"],
            "markerfacecolor": color if style["filled"] else "none", "markersize": 4}


_BRANCH_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple")


def plot_static_coefficients(run: RunRecord,
                             coefficients: Sequence[str] = ("CL", "CD", "Cm", "Cl")) -> "Figure":
    """Static coefficients against alpha, one line per (branch, direction).

    Up sweeps are solid lines with filled circles, down sweeps dashed with
    open triangles; colours distinguish branches, so hysteresis loops and
    asymmetric branches are visible.

    Parameters
    ----------
    run : RunRecord
        A static run (see `static_curves`).
    coefficients : sequence of str
        Coefficients to draw, one subplot each (those the run lacks are left out).
    """
    present = [c for c in coefficients if static_curves(run, c)]
    if not present:
        raise ValueError(f"the run holds none of {list(coefficients)}")
    ncols = 2 if len(present) > 1 else 1
    nrows = math.ceil(len(present) / ncols)
    fig, axes = _figure(nrows, ncols, figsize=(5.0 * ncols, 3.4 * nrows + 0.4), sharex=True,
                        left=0.75, wspace=0.75, hspace=0.55)
    for ax, coefficient in zip(axes.flat, present):
        for curve in static_curves(run, coefficient):
            ax.plot(curve["alpha_deg"], curve["values"], label=curve["label"],
                    **_curve_style(curve, _BRANCH_COLORS))
        ax.axhline(0.0, color="0.5", linewidth=0.6, zorder=0)
        ax.set_ylabel(_label(run, coefficient, "coefficients"))
        ax.set_xlabel(_label(run, "alpha_deg", "state"))
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(present):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=8, title="sweep, branch", title_fontsize=8)
    fig.suptitle(_title(run, "static coefficients"))
    return fig


def static_span_load_alphas(run: RunRecord) -> list[float]:
    """Angles for the static span-load figure [deg].

    ``run.rig["span_load_alpha_deg"]`` if given (snapped to simulated
    angles); else the angle of maximum CL of the up-sweep symmetric curve
    (the first curve if there is none) and two above it, a third and two
    thirds of the way from there to the largest angle.
    """
    alphas = _case_alphas(run)
    requested = run.rig.get("span_load_alpha_deg")
    if requested is not None and np.size(requested):
        return _nearest_distinct(alphas, np.atleast_1d(np.asarray(requested, dtype=float)))
    curves = static_curves(run, "CL")
    if not curves:
        return _nearest_distinct(alphas, [np.nanmax(alphas)]) if np.any(np.isfinite(alphas)) else []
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
    return _nearest_distinct(alphas, targets)


def plot_static_span_loads(run: RunRecord, alphas_deg: Sequence[float] | None = None, *,
                           quantity: str = "cl_c", surfaces="wing") -> "Figure":
    """Span loading at a few angles, one line per (branch, direction) case there.

    Parameters
    ----------
    run : RunRecord
        A static run with ``panels/cl`` (final sample of each case is drawn).
    alphas_deg : sequence of float, optional
        Angles [deg]; default `static_span_load_alphas`.
    quantity, surfaces
        See `span_load`.
    """
    alphas = _case_alphas(run)
    chosen = (static_span_load_alphas(run) if alphas_deg is None
              else _nearest_distinct(alphas, list(alphas_deg)))
    if not chosen:
        raise ValueError("no angle to draw a span load at")
    fig, axes = _figure(1, len(chosen), figsize=(3.6 * len(chosen) + 0.6, 3.6),
                        sharex=True, sharey=True, left=0.75, top=0.7, wspace=0.2)
    for ax, alpha in zip(axes.flat, chosen):
        rows = [i for i in np.flatnonzero(np.isclose(alphas, alpha))]
        rows.sort(key=lambda i: (int(run.cases[i].attrs.get("branch", 0)),
                                 _DIRECTION_ORDER.get(str(run.cases[i].attrs.get("direction", "up")), 2)))
        stall_label = "stalled panel"
        for i in rows:
            case = run.cases[i]
            curve = {"branch": int(case.attrs.get("branch", 0)),
                     "direction": str(case.attrs.get("direction", "up"))}
            style = _curve_style(curve, _BRANCH_COLORS)
            kind = {0: "symmetric", 1: "asymmetric"}.get(curve["branch"], f"branch {curve['branch']}")
            dist = span_load(run, case, -1, quantity=quantity, surfaces=surfaces)
            _draw_span_load(ax, dist, color=style["color"], linestyle=style["linestyle"],
                            marker=style["marker"], label=f"{curve['direction']}, {kind}",
                            stall_label=stall_label)
            if any(np.any(d["stalled"]) for d in dist.values()):
                stall_label = None
        _mark_sides(ax)
        ax.set_title(f"α = {alpha:g}°", y=1.0)
        ax.set_xlabel(_station_label(run))
        ax.grid(True, alpha=0.3)
    return _finish_span_loads(fig, axes, run, quantity)


def _finish_span_loads(fig, axes, run: RunRecord, quantity: str):
    """Common ending of the span-load figures: y label, one legend, title."""
    axes[0, 0].set_ylabel(_span_load_ylabel(run, quantity))
    handles, labels = _legend_entries(axes)
    if handles:
        axes[0, 0].legend(handles, labels, fontsize=7)
    fig.suptitle(_title(run, "span loading"))
    return fig


def travelled_chords(run: RunRecord, case) -> np.ndarray:
    """Distance travelled since the start in reference chords, ``s = int V dt / c_ref``.

    Parameters
    ----------
    case : CaseRecord or int

    Returns
    -------
    ndarray, shape (n_t,) [1]
        From ``state/V`` (trapezoid rule) if present, else ``rig["velocity"] t``.
    """
    case = _as_case(run, case)
    t = np.asarray(case.time, dtype=float)
    c_ref = reference_chord(run)
    speed = case.state.get("V")
    if speed is not None and np.size(speed) == t.size:
        speed = np.asarray(speed, dtype=float)
        distance = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
    else:
        velocity = _finite(run.rig.get("velocity"))
        if velocity is None:
            raise ValueError("no state/V and no rig velocity: cannot compute travelled chords")
        distance = velocity * (t - t[0])
    return distance / c_ref


def plot_impulsive_start(run: RunRecord, coefficient: str = "CL", max_cases: int = 8) -> "Figure":
    """A coefficient against chords travelled after an impulsive start.

    Parameters
    ----------
    run : RunRecord
        A static run with time histories (``rig["start"] == "impulsive"``).
    coefficient : str
        Coefficient drawn [1].
    max_cases : int
        At most this many up-sweep, symmetric cases, spread over alpha.
    """
    rows = [i for i, c in enumerate(run.cases) if np.size(c.time) > 1 and coefficient in c.coefficients]
    if not rows:
        raise ValueError("no case has a time history")
    main = [i for i in rows if str(run.cases[i].attrs.get("direction", "up")) == "up"
            and int(run.cases[i].attrs.get("branch", 0)) == 0] or rows
    main.sort(key=lambda i: float(run.cases[i].attrs.get("alpha_deg", 0.0)))
    if len(main) > max_cases:
        main = [main[j] for j in np.unique(np.round(np.linspace(0, len(main) - 1, max_cases)).astype(int))]
    fig, axes = _figure(1, 1, figsize=(6.4, 4.2), left=0.75, top=0.4)
    ax = axes[0, 0]
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    for j, i in enumerate(main):
        case = run.cases[i]
        ax.plot(travelled_chords(run, case), case.coefficients[coefficient],
                color=cmap(j / max(len(main) - 1, 1)),
                label=rf"$\alpha$ = {float(case.attrs.get('alpha_deg', np.nan)):g}°")
    ax.set_xlabel(r"chords travelled, $\int V\,dt\,/\,c_{ref}$")
    ax.set_ylabel(_label(run, coefficient, "coefficients"))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncols=2)
    ax.set_title(_title(run, "impulsive start"))
    return fig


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


def _data_series(data, column: str) -> list[tuple[str, np.ndarray, np.ndarray]]:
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


def _draw_reduction(ax: "Axes", curves, data, column: str) -> None:
    for label, alpha, values in curves:
        alpha, values = np.asarray(alpha, dtype=float), np.asarray(values, dtype=float)
        order = np.argsort(alpha, kind="stable")
        ax.plot(alpha[order], values[order], marker="o", markersize=4, linewidth=1.4, label=label)
    for j, (label, alpha, values) in enumerate(_data_series(data, column)):
        ax.plot(alpha, values, linestyle="none", marker=("s", "D", "^", "v")[j % 4], markersize=5,
                markerfacecolor="none", markeredgewidth=1.2, color="k", label=label)
    ax.axhline(0.0, color="k", linewidth=0.8, zorder=0)
    ax.grid(True, alpha=0.3)


def plot_damping(curves: Sequence[tuple[str, Any, Any]], data=None, *,
                 column: str = "Clp_plus_Clbetadot_sin_alpha", ylabel: str | None = None,
                 title: str | None = None, unit: str = "1/rad") -> "Figure":
    """A damping parameter against mean angle of attack, several runs overlaid.

    Parameters
    ----------
    curves : sequence of (label, alpha_deg, values)
        Simulated curves: ``alpha_deg`` (n,) [deg], ``values`` (n,) in
        ``unit``; drawn as markers joined by lines, sorted by angle.
    data : pandas.DataFrame, mapping or sequence of (label, alpha_deg, values), optional
        Tunnel data drawn as open black markers: a frame/mapping with
        ``alpha_deg`` and ``column`` (its ``attrs["label"]`` names it), or triples.
    column : str
        The parameter (a `/reduction` column name); sets the default label
        and picks the data column.
    ylabel, title : str, optional
    unit : str
        Unit of the values for the default y label.

    Returns
    -------
    Figure
        One axes: ``ax.lines`` hold the curves in order, then the data, then
        the zero line.  Positive roll (pitch) damping parameter = unstable.
    """
    fig, axes = _figure(1, 1, figsize=(6.4, 4.2), left=0.85, top=0.4)
    ax = axes[0, 0]
    _draw_reduction(ax, curves, data, column)
    ax.set_xlabel(quantity_label("alpha0_deg", "deg"))
    ax.set_ylabel(ylabel or quantity_label(column, unit))
    if title:
        ax.set_title(title, y=1.0)
    if len(curves) + len(_data_series(data, column)) > 1 or (curves and curves[0][0]):
        ax.legend(fontsize=8)
    return fig


def plot_reduction_columns(run: RunRecord, columns: Sequence[str], data=None, *,
                           what: str = "forced-oscillation parameters") -> "Figure":
    """Several `/reduction` columns against mean angle, one subplot each.

    Cases that did not converge at every step are ringed in red.

    Parameters
    ----------
    run : RunRecord
        An oscillation run.
    columns : sequence of str
        `/reduction` column names; those missing are left out.
    data : optional
        Tunnel data as for `plot_damping` (each column picks its own).
    what : str
        Figure title after the specimen name.
    """
    present = [c for c in columns if c in run.reduction and "alpha_deg" in run.reduction]
    if not present:
        raise ValueError(f"the run's /reduction holds none of {list(columns)}")
    ncols = 2 if len(present) > 2 else 1
    nrows = math.ceil(len(present) / ncols)
    fig, axes = _figure(nrows, ncols, figsize=(5.0 * ncols + 0.4, 2.8 * nrows + 0.6), sharex=True,
                        left=0.9, wspace=0.95, hspace=0.2)
    converged = np.array([bool(c.attrs.get("converged", True)) for c in run.cases])
    for ax, column in zip(axes.flat, present):
        alpha, values = reduction_curve(run, column)
        _draw_reduction(ax, [("simulation", alpha, values)], data, column)
        red_alpha = np.asarray(run.reduction["alpha_deg"], dtype=float)
        if converged.size == red_alpha.size and not converged.all():
            bad = ~converged
            ax.plot(red_alpha[bad], np.asarray(run.reduction[column], dtype=float)[bad],
                    linestyle="none", marker="o", markersize=9, markerfacecolor="none",
                    color=_STALL_COLOR, label="not converged")
        ax.set_ylabel(_label(run, column, "reduction"))
        _few_ticks(ax, x=6, y=5)
    for ax in list(axes.flat)[len(present):]:
        ax.set_visible(False)
    # x labels under the lowest visible axes of each column (the x axis is shared)
    for j in range(ncols):
        visible = [i for i in range(nrows) if i * ncols + j < len(present)]
        if visible:
            ax = axes[visible[-1], j]
            ax.set_xlabel(quantity_label("alpha0_deg", "deg"))
            ax.xaxis.set_tick_params(labelbottom=True)
    if data is not None or not converged.all():
        axes.flat[0].legend(fontsize=7)
    fig.suptitle(_title(run, what))
    return fig


def default_loop_alphas(run: RunRecord, n: int = 4) -> list[float]:
    """Mean angles for hysteresis loops [deg]: ``n`` spread over the range plus
    the angle where the damping parameter is most positive (least damped)."""
    alphas = _case_alphas(run)
    finite = np.sort(alphas[np.isfinite(alphas)])
    if finite.size == 0:
        return []
    targets = list(np.linspace(finite[0], finite[-1], min(n, finite.size)))
    column = DAMPING_COLUMN.get(run.rig_kind)
    if column in run.reduction and "alpha_deg" in run.reduction:
        a, v = reduction_curve(run, column)
        if np.any(np.isfinite(v)):
            targets.append(float(a[np.nanargmax(v)]))
    return _nearest_distinct(alphas, targets)


def default_cycle_alphas(run: RunRecord) -> list[float]:
    """Mean angles for the span-load-through-a-cycle strip [deg].

    The angle where the damping parameter is most positive (least damped),
    the nearest lower angle that is still damped (parameter < 0), and the
    lowest angle: the attached reference, the last damped angle and the loss.
    """
    alphas = _case_alphas(run)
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
    return _nearest_distinct(alphas, targets)


# --------------------------------------------------------------------------- oscillation: histories

def _cycle_layout(run: RunRecord, case: CaseRecord) -> dict:
    """omega [rad/s], samples per cycle m, whole cycles, discarded cycles of a case."""
    t = np.asarray(case.time, dtype=float)
    frequency = _finite(run.rig.get("frequency_hz"))
    if frequency is None and "frequency_hz" in run.reduction and np.size(run.reduction["frequency_hz"]):
        frequency = _finite(np.asarray(run.reduction["frequency_hz"]).reshape(-1)[0])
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


def _displacement_name(run: RunRecord, case: CaseRecord) -> str:
    if run.rig_kind == "roll-osc":
        return "phi_deg"
    for name in ("theta_deg", "alpha_deg"):
        if name in case.state:
            return name
    return "theta_deg"


def _series(case: CaseRecord, name: str) -> tuple[np.ndarray | None, str]:
    """A time history by name and the group it lives in."""
    for group in ("state", "coefficients", "controls"):
        values = getattr(case, group).get(name)
        if values is not None:
            return np.asarray(values, dtype=float), group
    return None, ""


def loop_data(run: RunRecord, case, coefficient: str, displacement: str | None = None) -> dict:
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
        `tunnel.reduction.hysteresis_loop` output (``displacement``,
        ``signal``, ``area`` [deg x coefficient], ...) plus ``name`` (the
        displacement state) and ``n_discard``.
    """
    case = _as_case(run, case)
    if displacement is None:
        displacement = "phi_deg" if run.rig_kind == "roll-osc" else (
            "alpha_deg" if "alpha_deg" in case.state else "theta_deg")
    layout = _cycle_layout(run, case)
    x, _ = _series(case, displacement)
    c, _ = _series(case, coefficient)
    if x is None or c is None:
        raise ValueError(f"the case lacks {displacement if x is None else coefficient}")
    loop = hysteresis_loop(case.time, x, c, layout["n_discard"], omega=layout["omega"])
    loop.update(name=displacement, n_discard=layout["n_discard"])
    return loop


def plot_hysteresis_loops(run: RunRecord, alphas_deg: Sequence[float] | None = None, *,
                          coefficients: Sequence[str] | None = None,
                          displacement: str | None = None) -> "Figure":
    """Hysteresis loops of the retained cycles, one column per mean angle.

    Parameters
    ----------
    run : RunRecord
        A roll-osc or pitch-osc run.
    alphas_deg : sequence of float, optional
        Mean angles [deg]; default `default_loop_alphas`.
    coefficients : sequence of str, optional
        One row each; default ``("Cl",)`` for roll, ``("CL", "Cm")`` for pitch.
    displacement : str, optional
        See `loop_data`.

    Notes
    -----
    An arrow marks the sense of travel at the start of the retained window;
    the panel text gives the loop area per cycle ``oint C dx`` [deg], negative
    for a damped motion.
    """
    if coefficients is None:
        coefficients = ("Cl",) if run.rig_kind == "roll-osc" else ("CL", "Cm")
    chosen = (default_loop_alphas(run) if alphas_deg is None
              else _nearest_distinct(_case_alphas(run), list(alphas_deg)))
    if not chosen:
        raise ValueError("no case to draw a loop for")
    nrows, ncols = len(coefficients), len(chosen)
    fig, axes = _figure(nrows, ncols, figsize=(3.0 * ncols + 0.6, 2.8 * nrows + 0.6), sharex="col",
                        left=0.8, wspace=0.6, hspace=0.25, top=0.65)
    for j, alpha in enumerate(chosen):
        case = run.cases[case_index_at(run, alpha)]
        for i, coefficient in enumerate(coefficients):
            ax = axes[i, j]
            loop = loop_data(run, case, coefficient, displacement)
            x, y = loop["displacement"], loop["signal"]
            ax.plot(x, y, linewidth=1.2, color="tab:blue")
            if x.size > 2:
                ax.annotate("", xy=(x[2], y[2]), xytext=(x[0], y[0]),
                            arrowprops={"arrowstyle": "->", "color": "tab:red", "lw": 1.5})
            ax.text(0.03, 0.97, f"∮C dx = {loop['area']:+.3g} deg", transform=ax.transAxes,
                    fontsize=7, va="top")
            _few_ticks(ax, x=5, y=4)
            ax.grid(True, alpha=0.3)
            if i == 0:
                ax.set_title(f"α₀ = {alpha:g}°", fontsize=10, y=1.0)
            if i == nrows - 1:
                ax.set_xlabel(_label(run, loop["name"], "state"))
            if j == 0:
                ax.set_ylabel(_label(run, coefficient, "coefficients"))
    fig.suptitle(_title(run, "hysteresis loops (retained cycles)"))
    return fig


def plot_time_histories(run: RunRecord, alpha_deg: float | None = None, *,
                        names: Sequence[str] | None = None) -> "Figure":
    """Stacked time histories of one oscillation case, discarded cycles shaded.

    Parameters
    ----------
    run : RunRecord
        A roll-osc or pitch-osc run.
    alpha_deg : float, optional
        Mean angle [deg] (nearest case); default the least damped one.
    names : sequence of str, optional
        States, coefficients or controls; default ``phi_deg, Cl, Cn, CY``
        (roll) or ``theta_deg, CL, Cm, CD`` (pitch).
    """
    if alpha_deg is None:
        column = DAMPING_COLUMN.get(run.rig_kind)
        if column in run.reduction and "alpha_deg" in run.reduction:
            a, v = reduction_curve(run, column)
            alpha_deg = float(a[np.nanargmax(v)]) if np.any(np.isfinite(v)) else float(a[0])
        else:
            alpha_deg = float(np.nanmin(_case_alphas(run)))
    case = run.cases[case_index_at(run, alpha_deg)]
    if names is None:
        names = (("phi_deg", "Cl", "Cn", "CY") if run.rig_kind == "roll-osc"
                 else (_displacement_name(run, case), "CL", "Cm", "CD"))
    present = [(n,) + _series(case, n) for n in names if _series(case, n)[0] is not None]
    if not present:
        raise ValueError(f"the case holds none of {list(names)}")
    fig, axes = _figure(len(present), 1, figsize=(7.0, 1.6 * len(present) + 0.8), sharex=True,
                        left=0.9, hspace=0.15, top=0.4)
    t = np.asarray(case.time, dtype=float)
    try:
        layout = _cycle_layout(run, case)
        t_discard = t[0] + layout["n_discard"] * 2.0 * math.pi / layout["omega"]
    except ValueError:
        layout, t_discard = None, None
    for ax, (name, values, group) in zip(axes[:, 0], present):
        ax.plot(t, values, linewidth=1.2)
        if t_discard is not None and t_discard > t[0]:
            ax.axvspan(t[0], t_discard, color="0.88", zorder=0)
        ax.set_ylabel(_label(run, name, group))
        _few_ticks(ax, y=4)
        ax.grid(True, alpha=0.3)
    if t_discard is not None and t_discard > t[0]:
        axes[0, 0].text(0.01, 0.95, "discarded", transform=axes[0, 0].transAxes, fontsize=7,
                        va="top", color="0.4")
    axes[-1, 0].set_xlabel(_label(run, "time"))
    alpha_case = float(case.attrs.get("alpha_deg", alpha_deg))
    fig.suptitle(_title(run, f"time histories, α₀ = {alpha_case:g}°"))
    return fig


def cycle_phase_indices(run: RunRecord, case, n_phases: int = 8, cycle: int = -1) -> dict:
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
    case = _as_case(run, case)
    layout = _cycle_layout(run, case)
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


_UNICODE_SYMBOLS = {"phi_deg": "φ", "theta_deg": "θ", "alpha_deg": "α", "beta_deg": "β",
                    "psi_deg": "ψ"}


def _phase_colors(n: int) -> list:
    """Line colours of n phases of a cycle (turbo, blue to orange: no red, which marks stall)."""
    import matplotlib

    cmap = matplotlib.colormaps["turbo"]
    return [cmap(0.05 + 0.75 * j / max(n - 1, 1)) for j in range(n)]


def plot_span_load_cycle(run: RunRecord, alphas_deg: Sequence[float] | None = None, *,
                         n_phases: int = 8, quantity: str = "cl_c", surfaces="wing") -> "Figure":
    """Span loading through the last cycle: one column per mean angle.

    The top axes of a column overlay the load against the signed span station
    (left wing at negative stations) at ``n_phases`` phases of the
    displacement (``omega t`` = 0, 45, ... deg for 8 phases), one colour per
    phase, with stalled panels as filled red markers and the cycle-mean load
    as a black dotted line, so the asymmetry that drives the rolling moment
    stands out.  The bottom axes show the primary moment's loop through the
    same cycle (Cl against phi for roll, Cm against theta for pitch; one
    moment scale for the row) with the phases as markers of the same colours.  The legend gives each phase's
    ``omega t`` and displacement.

    Parameters
    ----------
    run : RunRecord
        A roll-osc or pitch-osc run with ``panels/cl``.
    alphas_deg : sequence of float, optional
        Mean angles [deg]; default `default_cycle_alphas`.
    n_phases : int
        Snapshots per cycle.
    quantity, surfaces
        See `span_load`.

    Returns
    -------
    Figure
        ``fig.axes`` are the span-load axes (one per angle, in order), then
        the loop axes.  The displacement in the legend is about its cycle mean
    (``Δθ`` for a pitch rig oscillating about alpha0).  A span-load axes holds, per surface, the cycle-mean
        line (label ``"cycle mean"``) and a `LineCollection` of the phases in
        phase order, then one red marker line (``"stalled panel"``) of every
        stalled (station, load) of the phases; the figure legend names the
        phases ``"ωt = <phase>°, <symbol> = <value>°"``.  A loop axes holds
        the loop line and the phase points (a collection, phase order).
    """
    chosen = (default_cycle_alphas(run) if alphas_deg is None
              else _nearest_distinct(_case_alphas(run), list(alphas_deg)))
    if not chosen:
        raise ValueError("no case to draw")
    primary = "Cl" if run.rig_kind == "roll-osc" else "Cm"
    ncols = len(chosen)
    fig, axes = _figure(2, ncols, figsize=(3.3 * ncols + 2.5, 6.2),
                        left=0.8, right=2.2, bottom=0.5, top=0.55, wspace=0.55, hspace=0.75,
                        height_ratios=(1.55, 1.0))
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    colors = _phase_colors(n_phases)
    styles = ("-", "--", ":", "-.")
    station_label = _station_label(run)
    legend_phases: list[str] = []
    surface_names: list[str] = []
    any_stalled = False
    for col, alpha in enumerate(chosen):
        ax, ax_loop = axes[0, col], axes[1, col]
        if col:     # one span axis for the row; the displacement (pitch: alpha0 + theta) differs
            ax.sharex(axes[0, 0])
        case = run.cases[case_index_at(run, alpha)]
        phases = cycle_phase_indices(run, case, n_phases)
        layout = _cycle_layout(run, case)
        m, k = layout["samples_per_cycle"], phases["cycle"]
        n_t = np.size(case.time)
        cycle_rows = np.arange(k * m, min((k + 1) * m, n_t))
        whole = span_load(run, case, cycle_rows, quantity=quantity, surfaces=surfaces)
        snaps = span_load(run, case, phases["indices"], quantity=quantity, surfaces=surfaces)
        disp_name = _displacement_name(run, case)
        disp, _ = _series(case, disp_name)
        moment, _ = _series(case, primary)
        if col == 0:
            # the legend serves every column: give the displacement about its cycle
            # mean (pitch rigs oscillate about alpha0; roll about phi = 0)
            offset, symbol = 0.0, _UNICODE_SYMBOLS.get(disp_name, disp_name)
            if disp is not None and run.rig_kind != "roll-osc":
                offset, symbol = float(np.mean(disp[cycle_rows])), "Δ" + symbol
            for j, phase in enumerate(phases["phase_deg"]):
                label = f"ωt = {phase:.0f}°"
                if disp is not None:
                    label += f", {symbol} = {_signed(disp[phases['indices'][j]] - offset, 1)}°"
                legend_phases.append(label)
        multi = len(snaps) > 1
        surface_names = surface_names or list(snaps)
        st_x, st_y = [], []
        for s_i, (name, d) in enumerate(snaps.items()):
            ax.plot(d["span_station"], whole[name]["load"].mean(axis=0), linestyle=":",
                    color="k", linewidth=1.5, zorder=2.5, label="cycle mean")
            station = d["span_station"]
            ax.add_collection(LineCollection(
                [np.column_stack((station, load)) for load in d["load"]], colors=colors,
                linewidths=1.2, linestyles=styles[s_i % 4] if multi else "-", label=name), autolim=True)
            st_x.append(np.broadcast_to(station, d["stalled"].shape)[d["stalled"]])
            st_y.append(d["load"][d["stalled"]])
        st_x, st_y = np.concatenate(st_x), np.concatenate(st_y)
        if st_x.size:
            any_stalled = True
            ax.plot(st_x, st_y, linestyle="none", marker="o", markersize=4.5, color=_STALL_COLOR,
                    label="stalled panel", zorder=3)
        ax.autoscale_view()
        _mark_sides(ax)
        _few_ticks(ax, x=5, y=4)
        ax.set_title(f"α₀ = {float(case.attrs.get('alpha_deg', alpha)):g}°", fontsize=10, y=1.0)
        ax.set_xlabel(station_label, fontsize=9)
        ax.tick_params(labelsize=8)
        ax.grid(True, alpha=0.3)
        if disp is not None and moment is not None:
            sel = slice(k * m, min((k + 1) * m + 1, n_t))
            ax_loop.plot(disp[sel], moment[sel], color="0.5", linewidth=1.0)
            idx = phases["indices"]
            ax_loop.scatter(disp[idx], moment[idx], c=colors, s=28, zorder=3,
                            edgecolors="k", linewidths=0.5)
            ax_loop.set_xlabel(_label(run, disp_name, "state"))
            _few_ticks(ax_loop, x=5, y=4)
            ax_loop.tick_params(labelsize=8)
            ax_loop.grid(True, alpha=0.3)
            if col == 0:
                ax_loop.set_ylabel(_label(run, primary, "coefficients"))
            else:   # one moment scale for the row: the loops compare directly
                ax_loop.sharey(axes[1, 0])
                ax_loop.tick_params(labelleft=False)
        else:
            ax_loop.set_visible(False)
    axes[0, 0].set_ylabel(_span_load_ylabel(run, quantity), fontsize=9)
    handles = [Line2D([], [], linestyle=":", color="k", linewidth=1.5)]
    handles += [Line2D([], [], color=c, linewidth=1.2) for c in colors]
    labels = ["cycle mean"] + legend_phases
    if any_stalled:
        handles.append(Line2D([], [], linestyle="none", marker="o", markersize=4.5,
                              color=_STALL_COLOR))
        labels.append("stalled panel")
    if len(surface_names) > 1:
        handles += [Line2D([], [], color="0.4", linewidth=1.2, linestyle=styles[i % 4])
                    for i in range(len(surface_names))]
        labels += surface_names
    width = fig.get_figwidth()
    fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0 - 2.05 / width, 0.91),
               fontsize=8, title="last cycle", title_fontsize=8, frameon=False)
    fig.suptitle(_title(run, "span loading through the last cycle"))
    return fig


def write_span_load_animation(run: RunRecord, case, path, *, cycle: int = -1,
                              quantity: str = "cl_c", surfaces="wing", fps: int = 12,
                              dpi: int = 80) -> Path:
    """An animated GIF of the span loading through one cycle (Pillow writer).

    The top axes show the span load (stalled panels red), the bottom axes the
    primary moment's loop (Cl vs phi for roll, Cm vs theta for pitch) with
    the current point.  Only on request: it renders one frame per sample.

    Parameters
    ----------
    case : CaseRecord or int
    path : str or path-like
        The ``.gif`` written (directory created if missing).
    cycle : int
        Which cycle (see `cycle_phase_indices`); default the last.
    quantity, surfaces
        See `span_load`.
    fps, dpi : int

    Returns
    -------
    pathlib.Path
    """
    from matplotlib.animation import FuncAnimation, PillowWriter

    case = _as_case(run, case)
    layout = _cycle_layout(run, case)
    m = layout["samples_per_cycle"]
    k = cycle + layout["n_cycles"] if cycle < 0 else cycle
    frames = list(range(k * m, (k + 1) * m))
    dists = [span_load(run, case, j, quantity=quantity, surfaces=surfaces) for j in frames]
    primary = "Cl" if run.rig_kind == "roll-osc" else "Cm"
    disp_name = _displacement_name(run, case)
    disp, _ = _series(case, disp_name)
    moment, _ = _series(case, primary)

    fig, axes = _figure(2, 1, figsize=(5.6, 5.6), top=0.4, hspace=0.65)
    ax, ax_loop = axes[0, 0], axes[1, 0]
    loads = np.concatenate([d["load"] for dist in dists for d in dist.values()])
    pad = 0.05 * (np.ptp(loads) or 1.0)
    ax.set_ylim(loads.min() - pad, loads.max() + pad)
    stations = np.concatenate([d["span_station"] for d in dists[0].values()])
    margin = 0.05 * (np.ptp(stations) or 1.0)
    ax.set_xlim(stations.min() - margin, stations.max() + margin)
    _mark_sides(ax)
    ax.set_xlabel(_station_label(run))
    ax.set_ylabel(_span_load_ylabel(run, quantity))
    ax.grid(True, alpha=0.3)
    lines = {name: ax.plot([], [], "-o", markersize=3, markerfacecolor="none", color="tab:blue")[0]
             for name in dists[0]}
    stalled_marks = ax.plot([], [], "o", color=_STALL_COLOR, markersize=5)[0]
    title = ax.set_title("")
    point = None
    if disp is not None and moment is not None:
        sel = slice(frames[0], frames[-1] + 1)
        ax_loop.plot(disp[sel], moment[sel], color="0.5", linewidth=1.0)
        point = ax_loop.plot([], [], "o", color="tab:red")[0]
        ax_loop.set_xlabel(_label(run, disp_name, "state"))
        ax_loop.set_ylabel(_label(run, primary, "coefficients"))
        ax_loop.grid(True, alpha=0.3)
    else:
        ax_loop.set_visible(False)
    t = np.asarray(case.time, dtype=float)

    def draw(f: int):
        dist = dists[f]
        st_x, st_y = [], []
        for name, d in dist.items():
            lines[name].set_data(d["span_station"], d["load"])
            st_x.append(d["span_station"][d["stalled"]])
            st_y.append(d["load"][d["stalled"]])
        stalled_marks.set_data(np.concatenate(st_x), np.concatenate(st_y))
        j = frames[f]
        phase = math.degrees(layout["omega"] * t[j]) % 360.0
        title.set_text(_title(run, rf"$\alpha_0$ = {float(case.attrs.get('alpha_deg', np.nan)):g}°, "
                                  rf"$\omega t$ = {phase:.0f}°"))
        if point is not None:
            point.set_data([disp[j]], [moment[j]])
        return list(lines.values()) + [stalled_marks, title] + ([point] if point else [])

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    animation = FuncAnimation(fig, draw, frames=len(frames), blit=False)
    animation.save(str(path), writer=PillowWriter(fps=fps), dpi=dpi)
    return path


# --------------------------------------------------------------------------- free flight

def flight_events(case) -> dict[str, float]:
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
            value = _finite(value)
            if value is not None:
                events[str(name).removeprefix("t_")] = value
    for key, value in attrs.items():
        if isinstance(key, str) and key.startswith("t_") and not isinstance(value, (bool, np.bool_)):
            value = _finite(value)
            if value is not None:
                events[key[2:]] = value
    return events


def flight_snapshot_times(run: RunRecord, case=0) -> list[tuple[str, float]]:
    """Default times for flight span-load snapshots: ``[(label, t [s]), ...]``.

    The stall penetration (``t_stall``, see `flight_events`) if recorded and
    the time of peak ``|p|`` if the case has a roll rate; the last sample if
    neither.
    """
    case = _as_case(run, case)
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


def _plot_flight(run: RunRecord, case, names: Sequence[str], what: str) -> "Figure":
    case = _as_case(run, case)
    present = [(n,) + _series(case, n) for n in names if _series(case, n)[0] is not None]
    if not present:
        raise ValueError(f"the flight holds none of {list(names)}")
    fig, axes = _figure(len(present), 1, figsize=(6.4, 1.45 * len(present) + 0.9), sharex=True,
                        left=0.9, hspace=0.15, top=0.6)
    t = np.asarray(case.time, dtype=float)
    events = flight_events(case)
    for ax, (name, values, group) in zip(axes[:, 0], present):
        ax.plot(t, values, linewidth=1.3, color="k")
        for label, t_event in events.items():
            ax.axvline(t_event, color=_STALL_COLOR, linestyle="--", linewidth=0.9)
        ax.set_ylabel(_label(run, name, group), fontsize=9)
        _few_ticks(ax, y=4)
        ax.grid(True, alpha=0.3)
    for label, t_event in events.items():
        axes[0, 0].annotate(label, (t_event, 1.0), xycoords=("data", "axes fraction"),
                            fontsize=7, color=_STALL_COLOR, ha="left", va="bottom")
    axes[-1, 0].set_xlabel(_label(run, "time"))
    axes[-1, 0].set_xlim(t[0], t[-1])
    fig.suptitle(_title(run, what))
    return fig


def plot_flight_longitudinal(run: RunRecord, case=0) -> "Figure":
    """Longitudinal motion against time, stacked panels sharing the time axis.

    V, alpha, theta, q, altitude and the longitudinal controls present
    (``tail_incidence_deg``, ...); recorded events (e.g. stall) are dashed
    red lines.
    """
    return _plot_flight(run, case, _LONGITUDINAL + _LONGITUDINAL_CONTROLS, "longitudinal motion")


def plot_flight_lateral(run: RunRecord, case=0) -> "Figure":
    """Lateral-directional motion against time: beta, phi, p, r, psi (+ controls)."""
    return _plot_flight(run, case, _LATERAL + _LATERAL_CONTROLS, "lateral-directional motion")


def plot_span_load_snapshots(run: RunRecord, case=0, times: Sequence | None = None, *,
                             quantity: str = "cl_c", surfaces="wing") -> "Figure":
    """Span loading at given times of a flight (nearest samples), one panel each.

    Parameters
    ----------
    case : CaseRecord or int
    times : sequence of float or of (label, float), optional
        Times [s]; default `flight_snapshot_times`.
    quantity, surfaces
        See `span_load`.
    """
    case = _as_case(run, case)
    if times is None:
        times = flight_snapshot_times(run, case)
    labelled = [(None, float(x)) if np.isscalar(x) else (str(x[0]), float(x[1])) for x in times]
    if not labelled:
        raise ValueError("no snapshot time")
    t = np.asarray(case.time, dtype=float)
    fig, axes = _figure(1, len(labelled), figsize=(3.6 * len(labelled) + 0.6, 3.6), sharey=True,
                        left=0.75, top=0.95, wspace=0.2)
    stall_label = "stalled panel"
    for ax, (label, time) in zip(axes.flat, labelled):
        index = int(np.argmin(np.abs(t - time)))
        dist = span_load(run, case, index, quantity=quantity, surfaces=surfaces)
        _draw_span_load(ax, dist, color="tab:blue", stall_label=stall_label)
        if any(np.any(d["stalled"]) for d in dist.values()):
            stall_label = None
        _mark_sides(ax)
        head = f"t = {t[index]:.2f} s" + (f" ({label})" if label else "")
        for name in ("alpha_deg", "phi_deg"):
            if name in case.state:
                head += "\n" + rf"{_SYMBOLS[name]} = {_signed(case.state[name][index], 1)}°"
        ax.set_title(head, fontsize=9, y=1.0)
        ax.set_xlabel(_station_label(run))
        ax.grid(True, alpha=0.3)
    return _finish_span_loads(fig, axes, run, quantity)


# --------------------------------------------------------------------------- render

def _has_panels(run: RunRecord, name: str = "cl") -> bool:
    return bool(run.cases) and all(name in c.panels for c in run.cases)


def _figures_for(run: RunRecord, data) -> list[tuple[str, Any]]:
    """(what, builder) pairs of the figures a run supports, in file order."""
    kind = run.rig_kind
    out: list[tuple[str, Any]] = []

    def skip(what: str, why: str) -> None:
        log.info("figure %s skipped: %s", what, why)

    if kind == "static":
        if any(static_curves(run, c) for c in ("CL", "CD", "Cm", "Cl")):
            out.append(("coefficients", lambda: plot_static_coefficients(run)))
        else:
            skip("coefficients", "no coefficients")
        if _has_panels(run):
            out.append(("span-load", lambda: plot_static_span_loads(run)))
        else:
            skip("span-load", "no panels/cl")
        if (run.rig.get("start") == "impulsive"
                and any(np.size(c.time) > 1 and "CL" in c.coefficients for c in run.cases)):
            out.append(("impulsive-start", lambda: plot_impulsive_start(run)))
    elif kind in ("roll-osc", "pitch-osc"):
        damping = ([DAMPING_COLUMN[kind]] if kind == "roll-osc" else list(_PITCH_DAMPING_COLUMNS))
        if any(c in run.reduction for c in damping) and "alpha_deg" in run.reduction:
            if kind == "roll-osc":
                out.append(("damping", lambda: _roll_damping_figure(run, data)))
            else:
                out.append(("damping", lambda: plot_reduction_columns(
                    run, _PITCH_DAMPING_COLUMNS, data, what="pitch damping")))
        else:
            skip("damping", "no damping column in /reduction")
        secondary = _SECONDARY_COLUMNS[kind]
        if any(c in run.reduction for c in secondary) and "alpha_deg" in run.reduction:
            out.append(("derivatives", lambda: plot_reduction_columns(
                run, secondary, data, what="in-phase and cross parameters")))
        if run.cases and (run.rig.get("frequency_hz") is not None or "frequency_hz" in run.reduction):
            out.append(("loops", lambda: plot_hysteresis_loops(run)))
            out.append(("time-history", lambda: plot_time_histories(run)))
            if _has_panels(run):
                out.append(("span-load-cycle", lambda: plot_span_load_cycle(run)))
            else:
                skip("span-load-cycle", "no panels/cl")
        else:
            skip("loops", "no frequency_hz")
    elif kind == "free-flight":
        if run.cases:
            out.append(("longitudinal", lambda: plot_flight_longitudinal(run)))
            out.append(("lateral", lambda: plot_flight_lateral(run)))
            if _has_panels(run):
                out.append(("span-load", lambda: plot_span_load_snapshots(run)))
    else:
        raise ValueError(f"unknown rig kind {kind!r}")
    return out


def _roll_damping_figure(run: RunRecord, data) -> "Figure":
    column = DAMPING_COLUMN["roll-osc"]
    alpha, values = reduction_curve(run, column)
    amplitude = run.rig.get("amplitude_deg")
    frequency = run.rig.get("frequency_hz")
    label = "simulation"
    if amplitude is not None and frequency is not None:
        label += f" (φ amplitude {float(amplitude):g}°, f = {float(frequency):g} Hz)"
    return plot_damping([(label, alpha, values)], data, column=column,
                        ylabel=_label(run, column, "reduction"), title=_title(run, "roll damping"))


def render_run(run: RunRecord, out_dir, stem: str, *, data=None, dpi: int = 90) -> list[Path]:
    """Write every figure of the run's rig kind as ``<out_dir>/<stem>-<what>.png``.

    Parameters
    ----------
    run : RunRecord
        Any rig kind (see the module docstring for the files per kind).
    out_dir : str or path-like
        Directory, created if missing.
    stem : str
        File name stem, e.g. ``"basic_wing-roll-osc"``.
    data : pandas.DataFrame, optional
        Tunnel data (`tunnel.io.tables.read_tunnel_csv`) overlaid on the
        damping and derivative figures where its columns match.
    dpi : int
        Resolution of the PNG files (90 keeps the labels readable and the
        main job's five figures well under a second).

    Returns
    -------
    list of pathlib.Path
        The files written, in order.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for what, build in _figures_for(run, data):
        fig = build()
        path = out_dir / f"{stem}-{what}.png"
        # zlib level 1: a third less encoding time than the default 6 for ~8 % more bytes
        fig.savefig(path, dpi=dpi, pil_kwargs={"compress_level": 1})
        written.append(path)
    return written

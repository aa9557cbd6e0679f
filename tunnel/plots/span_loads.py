"""Span-load figures: static angles, through an oscillation cycle (and its GIF), flight snapshots.

Span loads (`tunnel.results.span_loads.span_load`) are drawn against the signed span
station, the left wing at negative stations; stalled panels are filled red
markers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tunnel.plots.style import (
    BRANCH_COLORS,
    STALL_COLOR,
    SYMBOLS,
    UNICODE_SYMBOLS,
    axis_label,
    curve_style,
    few_ticks,
    figure_title,
    legend_entries,
    mark_sides,
    new_figure,
    phase_colors,
    signed,
    station_label,
)
from tunnel.results.plot_data import (
    DIRECTION_ORDER,
    as_case,
    case_alphas,
    case_index_at,
    case_series,
    cycle_layout,
    cycle_phase_indices,
    default_cycle_alphas,
    displacement_name,
    flight_snapshot_times,
    nearest_distinct,
    static_span_load_alphas,
)
from tunnel.results.records import RunRecord
from tunnel.results.span_loads import span_load

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "span_load_ylabel",
    "draw_span_load",
    "finish_span_loads",
    "plot_static_span_loads",
    "plot_span_load_cycle",
    "write_span_load_animation",
    "plot_span_load_snapshots",
]


def span_load_ylabel(run: RunRecord, quantity: str) -> str:
    if quantity == "gamma":
        return axis_label(run, "gamma", "panels")
    if quantity == "cl":
        return "$c_l$"
    if quantity == "separation":
        return "separation point $f$"
    return r"$c_l\,c\,/\,c_{ref}$"


def draw_span_load(
    ax: Axes,
    distribution: dict,
    *,
    color=None,
    label=None,
    linestyle="-",
    marker="o",
    stall_label=None,
    linewidth=1.4,
) -> None:
    """Lines of a `span_load` result; stalled panels as filled red markers."""
    multi = len(distribution) > 1
    styles = ("-", "--", ":", "-.")
    for j, (name, d) in enumerate(distribution.items()):
        line_label = f"{label}, {name}" if (multi and label) else (label or (name if multi else None))
        (line,) = ax.plot(
            d["span_station"],
            d["load"],
            linestyle=styles[j % 4] if multi else linestyle,
            marker=marker,
            markersize=3,
            markerfacecolor="none",
            color=color,
            linewidth=linewidth,
            label=line_label,
        )
        stalled = d["stalled"]
        if np.any(stalled):
            ax.plot(
                d["span_station"][stalled],
                d["load"][stalled],
                linestyle="none",
                marker="o",
                markersize=5,
                color=STALL_COLOR,
                label=stall_label,
                zorder=3,
            )
            stall_label = None


def plot_static_span_loads(
    run: RunRecord, alphas_deg: Sequence[float] | None = None, *, quantity: str = "cl_c", surfaces="wing"
) -> Figure:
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
    alphas = case_alphas(run)
    chosen = static_span_load_alphas(run) if alphas_deg is None else nearest_distinct(alphas, list(alphas_deg))
    if not chosen:
        raise ValueError("no angle to draw a span load at")
    fig, axes = new_figure(
        1, len(chosen), figsize=(3.6 * len(chosen) + 0.6, 3.6), sharex=True, sharey=True, left=0.75, top=0.7, wspace=0.2
    )
    for ax, alpha in zip(axes.flat, chosen):
        rows = [i for i in np.flatnonzero(np.isclose(alphas, alpha))]
        rows.sort(
            key=lambda i: (
                int(run.cases[i].attrs.get("branch", 0)),
                DIRECTION_ORDER.get(str(run.cases[i].attrs.get("direction", "up")), 2),
            )
        )
        stall_label = "stalled panel"
        for i in rows:
            case = run.cases[i]
            curve = {"branch": int(case.attrs.get("branch", 0)), "direction": str(case.attrs.get("direction", "up"))}
            style = curve_style(curve, BRANCH_COLORS)
            kind = {0: "symmetric", 1: "asymmetric"}.get(curve["branch"], f"branch {curve['branch']}")
            dist = span_load(run, case, -1, quantity=quantity, surfaces=surfaces)
            draw_span_load(
                ax,
                dist,
                color=style["color"],
                linestyle=style["linestyle"],
                marker=style["marker"],
                label=f"{curve['direction']}, {kind}",
                stall_label=stall_label,
            )
            if any(np.any(d["stalled"]) for d in dist.values()):
                stall_label = None
        mark_sides(ax)
        ax.set_title(f"α = {alpha:g}°", y=1.0)
        ax.set_xlabel(station_label(run))
        ax.grid(True, alpha=0.3)
    return finish_span_loads(fig, axes, run, quantity)


def finish_span_loads(fig, axes, run: RunRecord, quantity: str):
    """Common ending of the span-load figures: y label, one legend, title."""
    axes[0, 0].set_ylabel(span_load_ylabel(run, quantity))
    handles, labels = legend_entries(axes)
    if handles:
        axes[0, 0].legend(handles, labels, fontsize=7)
    fig.suptitle(figure_title(run, "separation point" if quantity == "separation" else "span loading"))
    return fig


def plot_span_load_cycle(
    run: RunRecord,
    alphas_deg: Sequence[float] | None = None,
    *,
    n_phases: int = 8,
    quantity: str = "cl_c",
    surfaces="wing",
) -> Figure:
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
    chosen = default_cycle_alphas(run) if alphas_deg is None else nearest_distinct(case_alphas(run), list(alphas_deg))
    if not chosen:
        raise ValueError("no case to draw")
    primary = "Cl" if run.rig_kind == "roll-osc" else "Cm"
    ncols = len(chosen)
    fig, axes = new_figure(
        2,
        ncols,
        figsize=(3.3 * ncols + 2.5, 6.2),
        left=0.8,
        right=2.2,
        bottom=0.5,
        top=0.55,
        wspace=0.55,
        hspace=0.75,
        height_ratios=(1.55, 1.0),
    )
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    colors = phase_colors(n_phases)
    styles = ("-", "--", ":", "-.")
    x_label = station_label(run)
    legend_phases: list[str] = []
    surface_names: list[str] = []
    any_stalled = False
    for col, alpha in enumerate(chosen):
        ax, ax_loop = axes[0, col], axes[1, col]
        if col:  # one span axis for the row; the displacement (pitch: alpha0 + theta) differs
            ax.sharex(axes[0, 0])
        case = run.cases[case_index_at(run, alpha)]
        phases = cycle_phase_indices(run, case, n_phases)
        layout = cycle_layout(run, case)
        m, k = layout["samples_per_cycle"], phases["cycle"]
        n_t = np.size(case.time)
        cycle_rows = np.arange(k * m, min((k + 1) * m, n_t))
        whole = span_load(run, case, cycle_rows, quantity=quantity, surfaces=surfaces)
        snaps = span_load(run, case, phases["indices"], quantity=quantity, surfaces=surfaces)
        disp_name = displacement_name(run, case)
        disp, _ = case_series(case, disp_name)
        moment, _ = case_series(case, primary)
        if col == 0:
            # the legend serves every column: give the displacement about its cycle
            # mean (pitch rigs oscillate about alpha0; roll about phi = 0)
            offset, symbol = 0.0, UNICODE_SYMBOLS.get(disp_name, disp_name)
            if disp is not None and run.rig_kind != "roll-osc":
                offset, symbol = float(np.mean(disp[cycle_rows])), "Δ" + symbol
            for j, phase in enumerate(phases["phase_deg"]):
                label = f"ωt = {phase:.0f}°"
                if disp is not None:
                    label += f", {symbol} = {signed(disp[phases['indices'][j]] - offset, 1)}°"
                legend_phases.append(label)
        multi = len(snaps) > 1
        surface_names = surface_names or list(snaps)
        st_x, st_y = [], []
        for s_i, (name, d) in enumerate(snaps.items()):
            ax.plot(
                d["span_station"],
                whole[name]["load"].mean(axis=0),
                linestyle=":",
                color="k",
                linewidth=1.5,
                zorder=2.5,
                label="cycle mean",
            )
            station = d["span_station"]
            ax.add_collection(
                LineCollection(
                    [np.column_stack((station, load)) for load in d["load"]],
                    colors=colors,
                    linewidths=1.2,
                    linestyles=styles[s_i % 4] if multi else "-",
                    label=name,
                ),
                autolim=True,
            )
            st_x.append(np.broadcast_to(station, d["stalled"].shape)[d["stalled"]])
            st_y.append(d["load"][d["stalled"]])
        st_x, st_y = np.concatenate(st_x), np.concatenate(st_y)
        if st_x.size:
            any_stalled = True
            ax.plot(
                st_x,
                st_y,
                linestyle="none",
                marker="o",
                markersize=4.5,
                color=STALL_COLOR,
                label="stalled panel",
                zorder=3,
            )
        ax.autoscale_view()
        mark_sides(ax)
        few_ticks(ax, x=5, y=4)
        ax.set_title(f"α₀ = {float(case.attrs.get('alpha_deg', alpha)):g}°", fontsize=10, y=1.0)
        ax.set_xlabel(x_label, fontsize=9)
        ax.tick_params(labelsize=8)
        ax.grid(True, alpha=0.3)
        if disp is not None and moment is not None:
            sel = slice(k * m, min((k + 1) * m + 1, n_t))
            ax_loop.plot(disp[sel], moment[sel], color="0.5", linewidth=1.0)
            idx = phases["indices"]
            ax_loop.scatter(disp[idx], moment[idx], c=colors, s=28, zorder=3, edgecolors="k", linewidths=0.5)
            ax_loop.set_xlabel(axis_label(run, disp_name, "state"))
            few_ticks(ax_loop, x=5, y=4)
            ax_loop.tick_params(labelsize=8)
            ax_loop.grid(True, alpha=0.3)
            if col == 0:
                ax_loop.set_ylabel(axis_label(run, primary, "coefficients"))
            else:  # one moment scale for the row: the loops compare directly
                ax_loop.sharey(axes[1, 0])
                ax_loop.tick_params(labelleft=False)
        else:
            ax_loop.set_visible(False)
    axes[0, 0].set_ylabel(span_load_ylabel(run, quantity), fontsize=9)
    handles = [Line2D([], [], linestyle=":", color="k", linewidth=1.5)]
    handles += [Line2D([], [], color=c, linewidth=1.2) for c in colors]
    labels = ["cycle mean"] + legend_phases
    if any_stalled:
        handles.append(Line2D([], [], linestyle="none", marker="o", markersize=4.5, color=STALL_COLOR))
        labels.append("stalled panel")
    if len(surface_names) > 1:
        handles += [
            Line2D([], [], color="0.4", linewidth=1.2, linestyle=styles[i % 4]) for i in range(len(surface_names))
        ]
        labels += surface_names
    width = fig.get_figwidth()
    fig.legend(
        handles,
        labels,
        loc="upper left",
        bbox_to_anchor=(1.0 - 2.05 / width, 0.91),
        fontsize=8,
        title="last cycle",
        title_fontsize=8,
        frameon=False,
    )
    fig.suptitle(
        figure_title(
            run, ("separation point" if quantity == "separation" else "span loading") + " through the last cycle"
        )
    )
    return fig


def write_span_load_animation(
    run: RunRecord,
    case,
    path,
    *,
    cycle: int = -1,
    quantity: str = "cl_c",
    surfaces="wing",
    fps: int = 12,
    dpi: int = 80,
) -> Path:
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

    case = as_case(run, case)
    layout = cycle_layout(run, case)
    m = layout["samples_per_cycle"]
    k = cycle + layout["n_cycles"] if cycle < 0 else cycle
    frames = list(range(k * m, (k + 1) * m))
    dists = [span_load(run, case, j, quantity=quantity, surfaces=surfaces) for j in frames]
    primary = "Cl" if run.rig_kind == "roll-osc" else "Cm"
    disp_name = displacement_name(run, case)
    disp, _ = case_series(case, disp_name)
    moment, _ = case_series(case, primary)

    fig, axes = new_figure(2, 1, figsize=(5.6, 5.6), top=0.4, hspace=0.65)
    ax, ax_loop = axes[0, 0], axes[1, 0]
    loads = np.concatenate([d["load"] for dist in dists for d in dist.values()])
    pad = 0.05 * (np.ptp(loads) or 1.0)
    ax.set_ylim(loads.min() - pad, loads.max() + pad)
    stations = np.concatenate([d["span_station"] for d in dists[0].values()])
    margin = 0.05 * (np.ptp(stations) or 1.0)
    ax.set_xlim(stations.min() - margin, stations.max() + margin)
    mark_sides(ax)
    ax.set_xlabel(station_label(run))
    ax.set_ylabel(span_load_ylabel(run, quantity))
    ax.grid(True, alpha=0.3)
    lines = {
        name: ax.plot([], [], "-o", markersize=3, markerfacecolor="none", color="tab:blue")[0] for name in dists[0]
    }
    stalled_marks = ax.plot([], [], "o", color=STALL_COLOR, markersize=5)[0]
    title = ax.set_title("")
    point = None
    if disp is not None and moment is not None:
        sel = slice(frames[0], frames[-1] + 1)
        ax_loop.plot(disp[sel], moment[sel], color="0.5", linewidth=1.0)
        point = ax_loop.plot([], [], "o", color="tab:red")[0]
        ax_loop.set_xlabel(axis_label(run, disp_name, "state"))
        ax_loop.set_ylabel(axis_label(run, primary, "coefficients"))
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
        title.set_text(
            figure_title(
                run,
                rf"$\alpha_0$ = {float(case.attrs.get('alpha_deg', np.nan)):g}°, "
                rf"$\omega t$ = {phase:.0f}°",
            )
        )
        if point is not None:
            point.set_data([disp[j]], [moment[j]])
        return list(lines.values()) + [stalled_marks, title] + ([point] if point else [])

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    animation = FuncAnimation(fig, draw, frames=len(frames), blit=False)
    animation.save(str(path), writer=PillowWriter(fps=fps), dpi=dpi)
    return path


def plot_span_load_snapshots(
    run: RunRecord, case=0, times: Sequence | None = None, *, quantity: str = "cl_c", surfaces="wing"
) -> Figure:
    """Span loading at given times of a flight (nearest samples), one panel each.

    Parameters
    ----------
    case : CaseRecord or int
    times : sequence of float or of (label, float), optional
        Times [s]; default `flight_snapshot_times`.
    quantity, surfaces
        See `span_load`.
    """
    case = as_case(run, case)
    if times is None:
        times = flight_snapshot_times(run, case)
    labelled = [(None, float(x)) if np.isscalar(x) else (str(x[0]), float(x[1])) for x in times]
    if not labelled:
        raise ValueError("no snapshot time")
    t = np.asarray(case.time, dtype=float)
    fig, axes = new_figure(
        1, len(labelled), figsize=(3.6 * len(labelled) + 0.6, 3.6), sharey=True, left=0.75, top=0.95, wspace=0.2
    )
    stall_label = "stalled panel"
    for ax, (label, time) in zip(axes.flat, labelled):
        index = int(np.argmin(np.abs(t - time)))
        dist = span_load(run, case, index, quantity=quantity, surfaces=surfaces)
        draw_span_load(ax, dist, color="tab:blue", stall_label=stall_label)
        if any(np.any(d["stalled"]) for d in dist.values()):
            stall_label = None
        mark_sides(ax)
        head = f"t = {t[index]:.2f} s" + (f" ({label})" if label else "")
        for name in ("alpha_deg", "phi_deg"):
            if name in case.state:
                head += "\n" + rf"{SYMBOLS[name]} = {signed(case.state[name][index], 1)}°"
        ax.set_title(head, fontsize=9, y=1.0)
        ax.set_xlabel(station_label(run))
        ax.grid(True, alpha=0.3)
    return finish_span_loads(fig, axes, run, quantity)

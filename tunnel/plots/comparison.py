"""Comparison figures: a run against tunnel data, and damping curves of several runs overlaid.

The numbers are `tunnel.results.comparison.compare` (RMS and largest difference per
column) and `tunnel.results.plot_data.reduction_curve`; this module only draws.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from tunnel.plots.oscillation import plot_damping
from tunnel.plots.style import axis_label, figure_title, new_figure
from tunnel.results.comparison import compare, select_rows, simulation_curve
from tunnel.results.plot_data import DAMPING_COLUMN, reduction_curve
from tunnel.results.records import RunRecord

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["plot_compare", "plot_damping_overlay"]


def plot_compare(
    run: RunRecord,
    data,
    result: dict[str, dict[str, Any]] | None = None,
    *,
    direction: str | None = None,
    branch: int | None = None,
) -> Figure:
    """Simulation (line) and tunnel data (markers), one subplot per compared column.

    Data points outside the simulated range are drawn as grey open markers;
    each subplot's title gives the RMS and largest difference.

    Parameters
    ----------
    run : RunRecord
    data : pandas.DataFrame
        From `tunnel.results.comparison.read_tunnel_csv`.
    result : dict, optional
        From `tunnel.results.comparison.compare` (computed with ``direction``/``branch`` if omitted).
    direction, branch : optional
        See `tunnel.results.comparison.select_rows`.
    """
    if result is None:
        result = compare(run, data, direction=direction, branch=branch)
    shown = [name for name, entry in result.items() if entry["status"] != "not in run"]
    if not shown:
        raise ValueError("nothing to draw: no data column is in the run's /reduction")
    ncols = 1 if len(shown) == 1 else 2
    nrows = math.ceil(len(shown) / ncols)
    fig, axes = new_figure(
        nrows,
        ncols,
        figsize=(5.0 * ncols + 0.4, 3.3 * nrows + 0.7),
        sharex=True,
        left=0.85,
        wspace=0.85,
        hspace=0.6,
        top=0.85,
    )
    label = data.attrs.get("label", "tunnel data") if hasattr(data, "attrs") else "tunnel data"
    for ax, name in zip(axes.flat, shown):
        entry = result[name]
        selection = entry["selection"]
        rows, _ = select_rows(run, selection.get("direction"), selection.get("branch"))
        sim_alpha, sim_values = simulation_curve(run, name, rows)
        sim_label = "simulation"
        if selection:
            sim_label += f" ({selection['direction']}, branch {selection['branch']})"
        ax.plot(sim_alpha, sim_values, "-", marker=".", color="tab:blue", label=sim_label)
        ax.plot(
            entry["alpha_deg"],
            entry["data"],
            linestyle="none",
            marker="s",
            markersize=5,
            markerfacecolor="none",
            color="k",
            label=label,
        )
        excluded = np.asarray(entry["excluded_alpha_deg"], dtype=float)
        if excluded.size:
            all_alpha = np.asarray(data["alpha_deg"], dtype=float)
            all_values = np.asarray(data[name], dtype=float)
            mask = np.isin(all_alpha, excluded) & np.isfinite(all_values)
            ax.plot(
                all_alpha[mask],
                all_values[mask],
                linestyle="none",
                marker="s",
                markersize=5,
                markerfacecolor="none",
                color="0.6",
                label="outside simulated range",
            )
        if entry["status"] == "ok":
            ax.set_title(
                f"RMS {entry['rms']:.3g}, max {entry['max_abs']:.3g} at {entry['alpha_at_max_deg']:g}°",
                fontsize=9,
                y=1.0,
            )
        else:
            ax.set_title("no overlap with the simulated range", fontsize=9, y=1.0)
        ax.axhline(0.0, color="0.5", linewidth=0.6, zorder=0)
        ax.set_ylabel(axis_label(run, name, "reduction"))
        ax.set_xlabel(axis_label(run, "alpha_deg", "state"))
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(shown) :]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7)
    source = str(data.attrs.get("source", "")) if hasattr(data, "attrs") else ""
    if len(source) > 90:
        source = source[:87] + "..."
    fig.suptitle(figure_title(run, "simulation and tunnel data") + (f"\n{source}" if source else ""), fontsize=10)
    return fig


def plot_damping_overlay(runs: Sequence[tuple[str, RunRecord]], kind: str, title: str | None = None) -> Figure | None:
    """The damping parameter of several runs of one rig kind against mean angle, overlaid
    (a campaign's index page: one run label and grid point across its specimens).

    Parameters
    ----------
    runs : sequence of (label, RunRecord)
        The runs, each drawn as one curve under its label; a run without the parameter in
        its ``/reduction`` is left out.
    kind : {"roll-osc", "pitch-osc"}
        The rig kind, whose damping parameter (`tunnel.results.plot_data.DAMPING_COLUMN`) is drawn.
    title : str, optional

    Returns
    -------
    Figure or None
        `plot_damping`'s figure; None if no run holds the parameter.
    """
    column = DAMPING_COLUMN[kind]
    curves = []
    for label, run in runs:
        try:
            alpha, values = reduction_curve(run, column)
        except ValueError:
            continue
        curves.append((label, alpha, values))
    if not curves:
        return None
    return plot_damping(curves, column=column, title=title)

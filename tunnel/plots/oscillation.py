"""Oscillation-rig figures: damping and derivative curves, hysteresis loops, time histories.

The numbers come from `tunnel.results.plot_data` (`reduction_curve`, `loop_data`,
...); the span loads through a cycle are in `tunnel.plots.span_loads`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from tunnel.plots.style import STALL_COLOR, axis_label, few_ticks, figure_title, new_figure, quantity_label
from tunnel.results.plot_data import (
    DAMPING_COLUMN,
    case_alphas,
    case_index_at,
    case_series,
    cycle_layout,
    data_series,
    default_loop_alphas,
    displacement_name,
    least_damped_alpha,
    loop_data,
    nearest_distinct,
    reduction_curve,
)
from tunnel.results.records import RunRecord

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "draw_reduction",
    "plot_damping",
    "plot_reduction_columns",
    "roll_damping_figure",
    "plot_hysteresis_loops",
    "plot_time_histories",
]


def draw_reduction(ax: Axes, curves, data, column: str) -> None:
    for label, alpha, values in curves:
        alpha, values = np.asarray(alpha, dtype=float), np.asarray(values, dtype=float)
        order = np.argsort(alpha, kind="stable")
        ax.plot(alpha[order], values[order], marker="o", markersize=4, linewidth=1.4, label=label)
    for j, (label, alpha, values) in enumerate(data_series(data, column)):
        ax.plot(
            alpha,
            values,
            linestyle="none",
            marker=("s", "D", "^", "v")[j % 4],
            markersize=5,
            markerfacecolor="none",
            markeredgewidth=1.2,
            color="k",
            label=label,
        )
    ax.axhline(0.0, color="k", linewidth=0.8, zorder=0)
    ax.grid(True, alpha=0.3)


def plot_damping(
    curves: Sequence[tuple[str, Any, Any]],
    data=None,
    *,
    column: str = "Clp_plus_Clbetadot_sin_alpha",
    ylabel: str | None = None,
    title: str | None = None,
    unit: str = "1/rad",
) -> Figure:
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
    fig, axes = new_figure(1, 1, figsize=(6.4, 4.2), left=0.85, top=0.4)
    ax = axes[0, 0]
    draw_reduction(ax, curves, data, column)
    ax.set_xlabel(quantity_label("alpha0_deg", "deg"))
    ax.set_ylabel(ylabel or quantity_label(column, unit))
    if title:
        ax.set_title(title, y=1.0)
    if len(curves) + len(data_series(data, column)) > 1 or (curves and curves[0][0]):
        ax.legend(fontsize=8)
    return fig


def plot_reduction_columns(
    run: RunRecord, columns: Sequence[str], data=None, *, what: str = "forced-oscillation parameters"
) -> Figure:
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
    fig, axes = new_figure(
        nrows, ncols, figsize=(5.0 * ncols + 0.4, 2.8 * nrows + 0.6), sharex=True, left=0.9, wspace=0.95, hspace=0.2
    )
    converged = np.array([bool(c.attrs.get("converged", True)) for c in run.cases])
    for ax, column in zip(axes.flat, present):
        alpha, values = reduction_curve(run, column)
        draw_reduction(ax, [("simulation", alpha, values)], data, column)
        red_alpha = np.asarray(run.reduction["alpha_deg"], dtype=float)
        if converged.size == red_alpha.size and not converged.all():
            bad = ~converged
            ax.plot(
                red_alpha[bad],
                np.asarray(run.reduction[column], dtype=float)[bad],
                linestyle="none",
                marker="o",
                markersize=9,
                markerfacecolor="none",
                color=STALL_COLOR,
                label="not converged",
            )
        ax.set_ylabel(axis_label(run, column, "reduction"))
        few_ticks(ax, x=6, y=5)
    for ax in list(axes.flat)[len(present) :]:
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
    fig.suptitle(figure_title(run, what))
    return fig


def roll_damping_figure(run: RunRecord, data) -> Figure:
    column = DAMPING_COLUMN["roll-osc"]
    alpha, values = reduction_curve(run, column)
    amplitude = run.rig.get("amplitude_deg")
    frequency = run.rig.get("frequency_hz")
    label = "simulation"
    if amplitude is not None and frequency is not None:
        label += f" (φ amplitude {float(amplitude):g}°, f = {float(frequency):g} Hz)"
    return plot_damping(
        [(label, alpha, values)],
        data,
        column=column,
        ylabel=axis_label(run, column, "reduction"),
        title=figure_title(run, "roll damping"),
    )


def plot_hysteresis_loops(
    run: RunRecord,
    alphas_deg: Sequence[float] | None = None,
    *,
    coefficients: Sequence[str] | None = None,
    displacement: str | None = None,
) -> Figure:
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
    chosen = default_loop_alphas(run) if alphas_deg is None else nearest_distinct(case_alphas(run), list(alphas_deg))
    if not chosen:
        raise ValueError("no case to draw a loop for")
    nrows, ncols = len(coefficients), len(chosen)
    fig, axes = new_figure(
        nrows,
        ncols,
        figsize=(3.0 * ncols + 0.6, 2.8 * nrows + 0.6),
        sharex="col",
        left=0.8,
        wspace=0.6,
        hspace=0.25,
        top=0.65,
    )
    for j, alpha in enumerate(chosen):
        case = run.cases[case_index_at(run, alpha)]
        for i, coefficient in enumerate(coefficients):
            ax = axes[i, j]
            loop = loop_data(run, case, coefficient, displacement)
            x, y = loop["displacement"], loop["signal"]
            ax.plot(x, y, linewidth=1.2, color="tab:blue")
            if x.size > 2:
                ax.annotate(
                    "",
                    xy=(x[2], y[2]),
                    xytext=(x[0], y[0]),
                    arrowprops={"arrowstyle": "->", "color": "tab:red", "lw": 1.5},
                )
            ax.text(0.03, 0.97, f"∮C dx = {loop['area']:+.3g} deg", transform=ax.transAxes, fontsize=7, va="top")
            few_ticks(ax, x=5, y=4)
            ax.grid(True, alpha=0.3)
            if i == 0:
                ax.set_title(f"α₀ = {alpha:g}°", fontsize=10, y=1.0)
            if i == nrows - 1:
                ax.set_xlabel(axis_label(run, loop["name"], "state"))
            if j == 0:
                ax.set_ylabel(axis_label(run, coefficient, "coefficients"))
    fig.suptitle(figure_title(run, "hysteresis loops (retained cycles)"))
    return fig


def plot_time_histories(
    run: RunRecord, alpha_deg: float | None = None, *, names: Sequence[str] | None = None
) -> Figure:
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
        alpha_deg = least_damped_alpha(run)
    case = run.cases[case_index_at(run, alpha_deg)]
    if names is None:
        names = (
            ("phi_deg", "Cl", "Cn", "CY")
            if run.rig_kind == "roll-osc"
            else (displacement_name(run, case), "CL", "Cm", "CD")
        )
    present = [(n,) + case_series(case, n) for n in names if case_series(case, n)[0] is not None]
    if not present:
        raise ValueError(f"the case holds none of {list(names)}")
    fig, axes = new_figure(
        len(present), 1, figsize=(7.0, 1.6 * len(present) + 0.8), sharex=True, left=0.9, hspace=0.15, top=0.4
    )
    t = np.asarray(case.time, dtype=float)
    try:
        layout = cycle_layout(run, case)
        t_discard = t[0] + layout["n_discard"] * 2.0 * math.pi / layout["omega"]
    except ValueError:
        layout, t_discard = None, None
    for ax, (name, values, group) in zip(axes[:, 0], present):
        ax.plot(t, values, linewidth=1.2)
        if t_discard is not None and t_discard > t[0]:
            ax.axvspan(t[0], t_discard, color="0.88", zorder=0)
        ax.set_ylabel(axis_label(run, name, group))
        few_ticks(ax, y=4)
        ax.grid(True, alpha=0.3)
    if t_discard is not None and t_discard > t[0]:
        axes[0, 0].text(0.01, 0.95, "discarded", transform=axes[0, 0].transAxes, fontsize=7, va="top", color="0.4")
    axes[-1, 0].set_xlabel(axis_label(run, "time"))
    alpha_case = float(case.attrs.get("alpha_deg", alpha_deg))
    fig.suptitle(figure_title(run, f"time histories, α₀ = {alpha_case:g}°"))
    return fig

"""Free-flight figures: the longitudinal and lateral-directional motion against time.

The span-load snapshots of a flight are in `tunnel.plots.span_loads`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from tunnel.plots.style import STALL_COLOR, axis_label, few_ticks, figure_title, new_figure
from tunnel.results.plot_data import as_case, case_series, flight_events
from tunnel.results.records import RunRecord

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["plot_flight_longitudinal", "plot_flight_lateral", "plot_flight_comparison"]

_LONGITUDINAL = ("V", "alpha_deg", "theta_deg", "q", "altitude")
_LONGITUDINAL_CONTROLS = ("tail_incidence_deg", "elevator_deg", "throttle")
_LATERAL = ("beta_deg", "phi_deg", "p", "r", "psi_deg")
_LATERAL_CONTROLS = ("aileron_deg", "rudder_deg")


def _plot_flight(run: RunRecord, case, names: Sequence[str], what: str) -> Figure:
    case = as_case(run, case)
    present = [(n,) + case_series(case, n) for n in names if case_series(case, n)[0] is not None]
    if not present:
        raise ValueError(f"the flight holds none of {list(names)}")
    fig, axes = new_figure(
        len(present), 1, figsize=(6.4, 1.45 * len(present) + 0.9), sharex=True, left=0.9, hspace=0.15, top=0.6
    )
    t = np.asarray(case.time, dtype=float)
    events = flight_events(case)
    for ax, (name, values, group) in zip(axes[:, 0], present):
        ax.plot(t, values, linewidth=1.3, color="k")
        for t_event in events.values():
            ax.axvline(t_event, color=STALL_COLOR, linestyle="--", linewidth=0.9)
        ax.set_ylabel(axis_label(run, name, group), fontsize=9)
        few_ticks(ax, y=4)
        ax.grid(True, alpha=0.3)
    for label, t_event in events.items():
        axes[0, 0].annotate(
            label,
            (t_event, 1.0),
            xycoords=("data", "axes fraction"),
            fontsize=7,
            color=STALL_COLOR,
            ha="left",
            va="bottom",
        )
    axes[-1, 0].set_xlabel(axis_label(run, "time"))
    axes[-1, 0].set_xlim(t[0], t[-1])
    fig.suptitle(figure_title(run, what))
    return fig


def plot_flight_longitudinal(run: RunRecord, case=0) -> Figure:
    """Longitudinal motion against time, stacked panels sharing the time axis.

    V, alpha, theta, q, altitude and the longitudinal controls present
    (``tail_incidence_deg``, ...); recorded events (e.g. stall) are dashed
    red lines.
    """
    return _plot_flight(run, case, _LONGITUDINAL + _LONGITUDINAL_CONTROLS, "longitudinal motion")


def plot_flight_lateral(run: RunRecord, case=0) -> Figure:
    """Lateral-directional motion against time: beta, phi, p, r, psi (+ controls)."""
    return _plot_flight(run, case, _LATERAL + _LATERAL_CONTROLS, "lateral-directional motion")


def plot_flight_comparison(
    time: np.ndarray, flights: dict, names: Sequence[str] = ("alpha_deg", "theta_deg", "phi_deg", "V"), title: str = ""
) -> Figure:
    """Several flights of the same maneuver against time, one panel per state (a tunnel flight
    beside its JSBSim table model, docs/notes/jsbsim.md).

    Parameters
    ----------
    time : ndarray (n_t,)
        [s], shared.
    flights : dict
        label -> {state name: ndarray (n_t,)} (`tunnel.flight.free_flight.flight_state` names).
    names : sequence of str
        The states drawn, one panel each.
    """
    from tunnel.plots.style import quantity_label

    units = {"alpha_deg": "deg", "theta_deg": "deg", "phi_deg": "deg", "beta_deg": "deg", "psi_deg": "deg",
             "p": "rad/s", "q": "rad/s", "r": "rad/s", "V": "ft/s", "altitude": "ft"}  # fmt: skip
    fig, axes = new_figure(len(names), 1, figsize=(6.8, 1.6 * len(names) + 0.9), sharex=True, left=0.9,
                           hspace=0.15, top=0.6)  # fmt: skip
    styles = ({"color": "k", "linewidth": 1.4}, {"color": "tab:blue", "linewidth": 1.2, "linestyle": "--"},
              {"color": "tab:orange", "linewidth": 1.0, "linestyle": ":"})  # fmt: skip
    for ax, name in zip(axes[:, 0], names):
        for (label, states), style in zip(flights.items(), styles):
            ax.plot(time, states[name], label=label, **style)
        ax.set_ylabel(quantity_label(name, units.get(name)))
        ax.grid(True, alpha=0.3)
        few_ticks(ax, 8, 4)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig

"""Rotary-balance figures, in the layout of the NASA rotary-balance data reports: coefficients
against the rate parameter Omega b/2V, one panel per coefficient (a curve per alpha) and one
panel per alpha (the rolling and yawing moments that decide a spin)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from tunnel.plots.style import STALL_COLOR, few_ticks, figure_title, new_figure, quantity_label
from tunnel.results.records import RunRecord
from tunnel.results.rotary import rotary_grid

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["plot_rotary_coefficients", "plot_rotary_moments", "plot_spin_balances", "plot_spin_flight"]

_RATE_LABEL = r"$\Omega b / 2V$"


def _alpha_colors(n: int) -> list:
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    return [cmap(0.9 * j / max(n - 1, 1)) for j in range(n)]


def _flag_bad(ax, w, values, good) -> None:
    """Cases that did not settle or converge: open red markers on their points."""
    bad = ~good
    if np.any(bad):
        ax.plot(w[bad], values[bad], "o", markerfacecolor="none", markeredgecolor=STALL_COLOR, markersize=7)


def plot_rotary_coefficients(
    run: RunRecord, beta_deg: float = 0.0, coefficients=("CX", "CY", "CZ", "Cl", "Cm", "Cn")
) -> Figure:
    """Each body-axis coefficient against Omega b/2V, one panel per coefficient, one curve per alpha.

    Parameters
    ----------
    run : RunRecord
        A rotary run (`tunnel.rigs.rotary.run_rotary`).
    beta_deg : float
        The sideslip drawn (one of the run's), default 0.
    coefficients : sequence of str
        One panel each, in a grid of three columns.

    Cases that did not settle or whose solver did not converge are circled in red.
    """
    grid = rotary_grid(run)
    data = grid.at_beta(beta_deg)
    k = int(np.argmin(np.abs(grid.beta_deg - beta_deg)))
    good = grid.settled[:, k, :] & grid.converged[:, k, :]
    w = grid.omega_b2v
    ncols = 3
    nrows = math.ceil(len(coefficients) / ncols)
    fig, axes = new_figure(nrows, ncols, figsize=(12.5, 3.3 * nrows + 0.9), sharex=True, left=0.75, right=1.3)
    colors = _alpha_colors(len(grid.alpha_deg))
    for ax, name in zip(axes.flat, coefficients):
        for i, a in enumerate(grid.alpha_deg):
            ax.plot(w, data[name][i], "-o", color=colors[i], markersize=2.5, linewidth=1.0, label=f"{a:g}")
            _flag_bad(ax, w, data[name][i], good[i])
        ax.axhline(0.0, color="0.5", linewidth=0.6, zorder=0)
        ax.axvline(0.0, color="0.5", linewidth=0.6, zorder=0)
        ax.set_ylabel(quantity_label(name))
        ax.set_xlabel(_RATE_LABEL)
        ax.grid(True, alpha=0.3)
        few_ticks(ax, 6, 5)
    for ax in list(axes.flat)[len(coefficients) :]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="center right", fontsize=7, title=r"$\alpha$ [deg]", title_fontsize=8)
    fig.suptitle(figure_title(run, f"rotary balance, body axes, beta = {grid.beta_deg[k]:g} deg (> 0: right spin)"))
    return fig


def plot_rotary_moments(run: RunRecord, beta_deg: float = 0.0) -> Figure:
    """The rolling and yawing moments Cl and Cn against Omega b/2V, one panel per alpha.

    A Cn of the sign of Omega b/2V propels the rotation (pro-spin); the opposite sign damps it.
    Cases that did not settle or whose solver did not converge are circled in red.
    """
    grid = rotary_grid(run)
    data = grid.at_beta(beta_deg)
    k = int(np.argmin(np.abs(grid.beta_deg - beta_deg)))
    good = grid.settled[:, k, :] & grid.converged[:, k, :]
    w = grid.omega_b2v
    n = len(grid.alpha_deg)
    ncols = min(5, n)
    nrows = math.ceil(n / ncols)
    fig, axes = new_figure(
        nrows,
        ncols,
        figsize=(2.6 * ncols + 1.0, 2.1 * nrows + 1.0),
        sharex=True,
        left=0.75,
        wspace=0.45,
        hspace=0.35,
        bottom=0.6,
        top=0.7,
    )
    for i, ax in enumerate(axes.flat):
        if i >= n:
            ax.set_visible(False)
            continue
        ax.plot(w, data["Cn"][i], "-o", color="tab:blue", markersize=2.5, linewidth=1.0, label=r"$C_n$")
        ax.plot(w, data["Cl"][i], "--s", color="tab:orange", markersize=2.5, linewidth=1.0, label=r"$C_l$")
        _flag_bad(ax, w, data["Cn"][i], good[i])
        _flag_bad(ax, w, data["Cl"][i], good[i])
        ax.axhline(0.0, color="0.5", linewidth=0.6, zorder=0)
        ax.axvline(0.0, color="0.5", linewidth=0.6, zorder=0)
        ax.text(0.04, 0.92, rf"$\alpha$ = {grid.alpha_deg[i]:g}", transform=ax.transAxes, fontsize=8, va="top")
        ax.grid(True, alpha=0.3)
        few_ticks(ax, 4, 4)
        ax.tick_params(labelsize=7)
        if i % ncols == 0:
            ax.set_ylabel("coefficient")
        if i >= n - ncols:
            ax.set_xlabel(_RATE_LABEL)
    axes.flat[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(
        figure_title(
            run,
            f"rotary balance: rolling and yawing moments, beta = {grid.beta_deg[k]:g} deg "
            r"($C_n$ with the sign of $\Omega$: pro-spin)",
        )
    )
    return fig


def plot_spin_balances(run: RunRecord, curves: list, modes: list) -> Figure:
    """The steady-spin analysis of rotary data: against alpha, the rate Omega b/2V that balances
    the pitching moment (each branch), the sideslip that balances the rolling moment there, and
    the yawing moment left over (both drawn where that sideslip lies inside the data's); a
    steady spin is where the yawing moment left over vanishes (marked: filled if stable in rate
    and pitch, open if not).

    Parameters
    ----------
    run : RunRecord
        The rotary run (for the title).
    curves : list of dict
        `tunnel.flight.spin.spin_curves`.
    modes : list of tunnel.flight.spin.SpinMode
    """
    fig, axes = new_figure(3, 1, figsize=(7.0, 8.4), sharex=True, left=0.95, hspace=0.3, top=0.6)
    colors = {1: "tab:blue", -1: "tab:orange"}
    labels = {1: "right spin", -1: "left spin"}
    shown = set()
    betas = np.asarray(run.reduction["beta_deg"], float)
    reach = float(np.max(np.abs(betas))) if betas.size else 0.0
    for br in curves:
        s = br["sign"]
        label = labels[s] if s not in shown else None
        shown.add(s)
        # the roll-balancing sideslip and the yaw left over only where that sideslip is inside the data
        inside = np.abs(br["beta_deg"]) <= reach
        beta = np.where(inside, br["beta_deg"], np.nan)
        left = np.where(inside, br["yaw_residual"], np.nan)
        axes[0, 0].plot(br["alpha_deg"], br["omega_b2v"], color=colors[s], linewidth=1.2, label=label)
        axes[1, 0].plot(br["alpha_deg"], beta, color=colors[s], linewidth=1.2)
        axes[2, 0].plot(br["alpha_deg"], left, color=colors[s], linewidth=1.2)
    for m in modes:
        s = 1 if m.omega_b2v > 0 else -1
        face = colors[s] if m.stable else "none"
        for ax, y in zip(axes[:, 0], (m.omega_b2v, m.beta_deg, 0.0)):
            ax.plot([m.alpha_deg], [y], "o", color=colors[s], markerfacecolor=face, markersize=7)
    axes[0, 0].set_ylabel(r"$\Omega b/2V$ (pitch balance)")
    axes[1, 0].set_ylabel(r"$\beta$ [deg] (roll balance)")
    axes[2, 0].set_ylabel(r"$C_n$ left over")
    axes[2, 0].set_xlabel(r"$\alpha$ [deg]")
    for ax in axes[:, 0]:
        ax.axhline(0.0, color="0.5", linewidth=0.6, zorder=0)
        ax.grid(True, alpha=0.3)
        few_ticks(ax, 8, 5)
    if shown:
        axes[0, 0].legend(fontsize=8)
    n = len(modes)
    fig.suptitle(
        figure_title(run, "steady spins from the rotary data")
        + f"\n{n} mode{'s' if n != 1 else ''} (filled: stable in rate and pitch)",
        fontsize=10,
    )
    return fig


def plot_spin_flight(check, title: str = "") -> Figure:
    """A free flight started at a spin mode (`tunnel.flight.spin.check_in_flight`): alpha, beta,
    Omega b/2V and the speed against time, the mode's values dashed."""
    m = check.mode
    fig, axes = new_figure(4, 1, figsize=(7.0, 8.0), sharex=True, left=0.95, hspace=0.25, top=0.6)
    rows = (
        (check.alpha_deg, m.alpha_deg, r"$\alpha$ [deg]"),
        (check.beta_deg, m.beta_deg, r"$\beta$ [deg]"),
        (check.omega_b2v, m.omega_b2v, r"$\Omega b/2V$"),
        (check.velocity, m.velocity, "V"),
    )
    for ax, (y, ref, label) in zip(axes[:, 0], rows):
        ax.plot(check.time, y, color="tab:blue", linewidth=1.2, label="free flight")
        ax.axhline(ref, color="tab:red", linestyle="--", linewidth=1.0, label="spin mode")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        few_ticks(ax, 8, 4)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(title or f"free flight from the {m.direction} spin mode at alpha {m.alpha_deg:.1f} deg", fontsize=10)
    return fig

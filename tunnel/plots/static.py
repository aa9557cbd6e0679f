"""Static-rig figures: coefficients against alpha per (branch, direction), the impulsive start,
the branch diagram."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from tunnel.plots.style import BRANCH_COLORS, axis_label, curve_style, figure_title, new_figure
from tunnel.results.plot_data import static_curves, travelled_chords
from tunnel.results.records import RunRecord

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["plot_static_coefficients", "plot_impulsive_start", "plot_branches"]


def plot_static_coefficients(run: RunRecord, coefficients: Sequence[str] = ("CL", "CD", "Cm", "Cl")) -> Figure:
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
    fig, axes = new_figure(
        nrows, ncols, figsize=(5.0 * ncols, 3.4 * nrows + 0.4), sharex=True, left=0.75, wspace=0.75, hspace=0.55
    )
    for ax, coefficient in zip(axes.flat, present):
        for curve in static_curves(run, coefficient):
            ax.plot(curve["alpha_deg"], curve["values"], label=curve["label"], **curve_style(curve, BRANCH_COLORS))
        ax.axhline(0.0, color="0.5", linewidth=0.6, zorder=0)
        ax.set_ylabel(axis_label(run, coefficient, "coefficients"))
        ax.set_xlabel(axis_label(run, "alpha_deg", "state"))
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(present) :]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=8, title="sweep, branch", title_fontsize=8)
    fig.suptitle(figure_title(run, "static coefficients"))
    return fig


def plot_impulsive_start(run: RunRecord, coefficient: str = "CL", max_cases: int = 8) -> Figure:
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
    main = [
        i
        for i in rows
        if str(run.cases[i].attrs.get("direction", "up")) == "up" and int(run.cases[i].attrs.get("branch", 0)) == 0
    ] or rows
    main.sort(key=lambda i: float(run.cases[i].attrs.get("alpha_deg", 0.0)))
    if len(main) > max_cases:
        main = [main[j] for j in np.unique(np.round(np.linspace(0, len(main) - 1, max_cases)).astype(int))]
    fig, axes = new_figure(1, 1, figsize=(6.4, 4.2), left=0.75, top=0.4)
    ax = axes[0, 0]
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    for j, i in enumerate(main):
        case = run.cases[i]
        ax.plot(
            travelled_chords(run, case),
            case.coefficients[coefficient],
            color=cmap(j / max(len(main) - 1, 1)),
            label=rf"$\alpha$ = {float(case.attrs.get('alpha_deg', np.nan)):g}°",
        )
    ax.set_xlabel(r"chords travelled, $\int V\,dt\,/\,c_{ref}$")
    ax.set_ylabel(axis_label(run, coefficient, "coefficients"))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncols=2)
    ax.set_title(figure_title(run, "impulsive start"))
    return fig


def plot_branches(run: RunRecord, *, title: str | None = None) -> Figure:
    """CL and Cl against alpha with every branch (a bifurcation diagram of the wing).

    Each solution of a `tunnel.rigs.branches.map_branches` run is joined to the
    same branch continued at the next angle (`tunnel.rigs.branches.branch_links`);
    solid where both are stable, dashed otherwise; stable points filled,
    unstable open.
    """
    from tunnel.rigs.branches import branch_links

    red = run.reduction
    a, st = red["alpha_deg"], red["stable"].astype(bool)
    links = branch_links(run)
    fig, axes = new_figure(1, 2, figsize=(11, 4.5), wspace=0.9)
    for ax, name in zip(axes[0], ("CL", "Cl")):
        v = red[name]
        for i, j in links:
            both = st[i] and st[j]
            ax.plot(a[[i, j]], v[[i, j]], color="C0" if both else "C3", lw=1.2, linestyle="-" if both else "--")
        ax.scatter(a[st], v[st], s=14, color="C0", label="stable", zorder=3)
        ax.scatter(a[~st], v[~st], s=16, facecolors="none", edgecolors="C3", label="unstable", zorder=3)
        ax.set_xlabel("alpha [deg]")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0][0].legend()
    model = run.rig.get("stall_model", "")
    fig.suptitle(title or f"{run.specimen_name}: static branches ({model} stall model)")
    return fig


def plot_nearest_branches(run: RunRecord, *, max_cases: int = 8) -> Figure:
    """Where a cycle or a flight jumps between static branches: for each case with
    ``branch`` data (`tunnel.rigs.branches.nearest_branches`), the number of the nearest
    static branch against time (left; a step is a jump of the stall pattern) and the
    step's Cl against the branch's (right: the branch's Cl dotted), with the steps whose
    stall pattern is none of the static ones (``mismatch`` > 0) marked."""
    cases = [c for c in run.cases if c.branch][:max_cases]
    fig, axes = new_figure(1, 2, figsize=(11, 4.5), wspace=0.9)
    left, right = axes[0]
    for k, c in enumerate(cases):
        b, t = c.branch, np.asarray(c.time)
        label = f"alpha0 {c.attrs.get('alpha_deg', float('nan')):g}" if run.rig_kind != "free-flight" else None
        off = b["mismatch"] > 0
        left.step(t, b["branch"], where="post", color=f"C{k}", lw=1.0, label=label)
        left.scatter(t[off], b["branch"][off], s=8, color=f"C{k}", marker="x")
        right.plot(t, c.coefficients["Cl"], color=f"C{k}", lw=1.0)
        right.plot(t, b["Cl"], color=f"C{k}", lw=1.0, linestyle=":")
    left.set_xlabel("time [s]")
    left.set_ylabel("nearest static branch (x: pattern not static)")
    right.set_xlabel("time [s]")
    right.set_ylabel("Cl (dotted: the nearest branch's)")
    for ax in (left, right):
        ax.grid(alpha=0.3)
    if cases and cases[0].attrs.get("alpha_deg") is not None and run.rig_kind != "free-flight":
        left.legend(fontsize=7)
    fig.suptitle(f"{run.specimen_name}: the static branch of every step ({run.rig.get('stall_model', '')} stall model)")
    return fig

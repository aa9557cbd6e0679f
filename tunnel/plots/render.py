"""Every figure of a run as PNG files: `render_run` (the file table is in `tunnel.plots`).

`figure_names` gives the file names before anything is drawn, and `render_png` draws
chosen figures into memory (the PNG bytes `render_run` would write), for figures drawn in
other processes (`tunnel.plots.workers`) and written by the output transaction.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

from tunnel.plots.flight import plot_flight_lateral, plot_flight_longitudinal
from tunnel.plots.oscillation import (
    plot_hysteresis_loops,
    plot_reduction_columns,
    plot_time_histories,
    roll_damping_figure,
)
from tunnel.plots.rotary import plot_rotary_coefficients, plot_rotary_moments
from tunnel.plots.span_loads import plot_span_load_cycle, plot_span_load_snapshots, plot_static_span_loads
from tunnel.plots.static import plot_impulsive_start, plot_nearest_branches, plot_static_coefficients
from tunnel.results.plot_data import DAMPING_COLUMN, has_panels, static_curves
from tunnel.results.records import RunRecord

__all__ = ["figure_names", "render_png", "render_run"]

log = logging.getLogger(__name__)

#: Secondary `/reduction` columns drawn in the ``derivatives`` figure.
_SECONDARY_COLUMNS = {
    "roll-osc": (
        "Clbeta_sin_alpha_minus_k2_Clpdot",
        "Cnp_plus_Cnbetadot_sin_alpha",
        "CYp_plus_CYbetadot_sin_alpha",
        "Cnbeta_sin_alpha_minus_k2_Cnpdot",
    ),
    "pitch-osc": ("Cmalpha_minus_k2_Cmqdot", "CLalpha_minus_k2_CLqdot"),
}
_PITCH_DAMPING_COLUMNS = ("Cmq_plus_Cmalphadot", "CLq_plus_CLalphadot")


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
        if has_panels(run):
            out.append(("span-load", lambda: plot_static_span_loads(run)))
        else:
            skip("span-load", "no panels/cl")
        if run.rig.get("start") == "impulsive" and any(
            np.size(c.time) > 1 and "CL" in c.coefficients for c in run.cases
        ):
            out.append(("impulsive-start", lambda: plot_impulsive_start(run)))
    elif kind in ("roll-osc", "pitch-osc"):
        damping = [DAMPING_COLUMN[kind]] if kind == "roll-osc" else list(_PITCH_DAMPING_COLUMNS)
        if any(c in run.reduction for c in damping) and "alpha_deg" in run.reduction:
            if kind == "roll-osc":
                out.append(("damping", lambda: roll_damping_figure(run, data)))
            else:
                out.append(
                    ("damping", lambda: plot_reduction_columns(run, _PITCH_DAMPING_COLUMNS, data, what="pitch damping"))
                )
        else:
            skip("damping", "no damping column in /reduction")
        secondary = _SECONDARY_COLUMNS[kind]
        if any(c in run.reduction for c in secondary) and "alpha_deg" in run.reduction:
            out.append(
                (
                    "derivatives",
                    lambda: plot_reduction_columns(run, secondary, data, what="in-phase and cross parameters"),
                )
            )
        if run.cases and (run.rig.get("frequency_hz") is not None or "frequency_hz" in run.reduction):
            out.append(("loops", lambda: plot_hysteresis_loops(run)))
            out.append(("time-history", lambda: plot_time_histories(run)))
            if has_panels(run):
                out.append(("span-load-cycle", lambda: plot_span_load_cycle(run)))
            else:
                skip("span-load-cycle", "no panels/cl")
            if has_panels(run, "separation"):  # separation memory: the separation point through the cycle
                out.append(("separation-cycle", lambda: plot_span_load_cycle(run, quantity="separation")))
        else:
            skip("loops", "no frequency_hz")
    elif kind == "rotary":
        if all(k in run.reduction for k in ("alpha_deg", "beta_deg", "omega_b2v", "Cn")):
            betas = np.unique(np.asarray(run.reduction["beta_deg"], float))
            beta = 0.0 if np.any(betas == 0.0) else float(betas[0])
            out.append(("coefficients", lambda: plot_rotary_coefficients(run, beta)))
            out.append(("moments", lambda: plot_rotary_moments(run, beta)))
        else:
            skip("coefficients", "no rotary /reduction columns")
    elif kind == "free-flight":
        if run.cases:
            out.append(("longitudinal", lambda: plot_flight_longitudinal(run)))
            out.append(("lateral", lambda: plot_flight_lateral(run)))
            if has_panels(run):
                out.append(("span-load", lambda: plot_span_load_snapshots(run)))
            if has_panels(run, "separation"):
                out.append(("separation", lambda: plot_span_load_snapshots(run, quantity="separation")))
    else:
        raise ValueError(f"unknown rig kind {kind!r}")
    if kind != "static" and any(c.branch for c in run.cases):
        out.append(("branches", lambda: plot_nearest_branches(run)))
    return out


def figure_names(run: RunRecord, stem: str, *, data=None) -> list[str]:
    """The file names `render_run` writes for this run, in order (``<stem>-<what>.png``),
    without drawing."""
    return [f"{stem}-{what}.png" for what, _ in _figures_for(run, data)]


def _save(fig, target, dpi: int) -> None:
    """A figure as PNG into ``target`` (a path or a binary file object): the same bytes either way."""
    # zlib level 1: a third less encoding time than the default 6 for ~8 % more bytes
    fig.savefig(target, dpi=dpi, format="png", pil_kwargs={"compress_level": 1})


def render_png(run: RunRecord, which, *, data=None, dpi: int = 90) -> list[bytes]:
    """The PNG bytes of the figures ``which`` (indices into `figure_names`' order), as
    `render_run` writes them (the same bytes: the same drawing, in memory).

    Parameters
    ----------
    run : RunRecord
    which : iterable of int
        Positions in the run's figure list.
    data, dpi
        As for `render_run`.

    Returns
    -------
    list of bytes
        One PNG per index, in the order given.
    """
    import io

    figures = _figures_for(run, data)
    out = []
    for i in which:
        buffer = io.BytesIO()
        _save(figures[i][1](), buffer, dpi)
        out.append(buffer.getvalue())
    return out


def render_run(run: RunRecord, out_dir, stem: str, *, data=None, dpi: int = 90) -> list[Path]:
    """Write every figure of the run's rig kind as ``<out_dir>/<stem>-<what>.png``.

    Parameters
    ----------
    run : RunRecord
        Any rig kind (the files per kind are listed in `tunnel.plots`).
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
        _save(fig, path, dpi)
        written.append(path)
    return written

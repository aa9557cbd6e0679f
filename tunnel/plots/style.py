"""Common styling of the figures: the figure factory, symbols, units, labels, colours.

`new_figure` makes a Figure with an Agg canvas and fixed margins (no layout
engine at draw time) whose renderers share one mathtext parser; the other
functions turn quantity names into axis labels and hold the colours and line
styles every figure uses.  matplotlib is imported inside the functions that
need it: importing this module loads numpy only.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from tunnel.conventions import quantity_unit
from tunnel.results.records import RunRecord

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

__all__ = [
    "SYMBOLS",
    "UNICODE_SYMBOLS",
    "STALL_COLOR",
    "BRANCH_COLORS",
    "new_figure",
    "few_ticks",
    "unit_of",
    "quantity_label",
    "axis_label",
    "figure_title",
    "signed",
    "legend_entries",
    "station_label",
    "mark_sides",
    "curve_style",
    "phase_colors",
]

#: Axis-label symbol of each quantity (mathtext).
SYMBOLS = {
    "CL": "$C_L$",
    "CD": "$C_D$",
    "CY": "$C_Y$",
    "Cl": "$C_l$",
    "Cm": "$C_m$",
    "Cn": "$C_n$",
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
    "Cl_mean": r"$\overline{C_l}$",
    "Cn_mean": r"$\overline{C_n}$",
    "CY_mean": r"$\overline{C_Y}$",
    "CL_mean": r"$\overline{C_L}$",
    "Cm_mean": r"$\overline{C_m}$",
    "alpha_deg": r"$\alpha$",
    "beta_deg": r"$\beta$",
    "phi_deg": r"$\phi$",
    "theta_deg": r"$\theta$",
    "psi_deg": r"$\psi$",
    "p": "$p$",
    "q": "$q$",
    "r": "$r$",
    "V": "$V$",
    "altitude": "altitude",
    "x": "$x$",
    "y": "$y$",
    "time": "$t$",
    "tail_incidence_deg": r"$i_t$",
    "gamma": r"$\Gamma$",
    "alpha0_deg": r"$\alpha_0$",
}

_DIRECTION_STYLE = {
    "up": {"linestyle": "-", "marker": "o", "filled": True},
    "down": {"linestyle": "--", "marker": "v", "filled": False},
}
STALL_COLOR = "tab:red"


# --------------------------------------------------------------------------- figures, labels


def new_figure(
    nrows: int = 1,
    ncols: int = 1,
    *,
    figsize=None,
    sharex=False,
    sharey=False,
    left: float = 0.8,
    right: float = 0.2,
    bottom: float = 0.55,
    top: float = 0.5,
    wspace: float = 0.7,
    hspace: float = 0.45,
    width_ratios=None,
    height_ratios=None,
):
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
    gridspec = {
        "left": left / width,
        "right": 1.0 - right / width,
        "bottom": bottom / height,
        "top": 1.0 - top / height,
        "wspace": wspace / axes_w,
        "hspace": hspace / axes_h,
    }
    if width_ratios is not None:
        gridspec["width_ratios"] = width_ratios
    if height_ratios is not None:
        gridspec["height_ratios"] = height_ratios
    axes = fig.subplots(nrows, ncols, sharex=sharex, sharey=sharey, squeeze=False, gridspec_kw=gridspec)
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


def few_ticks(ax: Axes, x: int | None = None, y: int | None = 5) -> None:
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
    symbol = SYMBOLS.get(name, name.replace("_deg", "").replace("_", " "))
    if unit in (None, "", "1", "none"):
        return symbol
    return f"{symbol} [{unit}]"


def axis_label(run: RunRecord, name: str, group: str = "") -> str:
    return quantity_label(name, unit_of(run, name, group))


def figure_title(run: RunRecord, what: str) -> str:
    return f"{run.specimen_name}: {what}" if run.specimen_name else what


def signed(value: float, digits: int) -> str:
    """``+1.5`` / ``-0.3``, with no "-0.0" for values that round to zero."""
    text = f"{float(value):+.{digits}f}"
    return "+" + text[1:] if float(text) == 0.0 else text


def legend_entries(axes) -> tuple[list, list[str]]:
    """Unique (handle, label) pairs of all axes, in drawing order."""
    handles, labels = [], []
    for ax in np.asarray(axes).flat:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    return handles, labels


def station_label(run: RunRecord) -> str:
    geo = run.panel_geometry
    if "span_station" in geo or "y" in geo:
        unit = unit_of(run, "span_station", "geometry")
        return "span station" if unit in ("", "1", "none") else f"span station [{unit}]"
    return "panel index"


def mark_sides(ax: Axes) -> None:
    ax.axvline(0.0, color="0.6", linewidth=0.6, zorder=0)
    kwargs = {"transform": ax.transAxes, "fontsize": 7, "color": "0.35", "va": "bottom"}
    ax.text(0.02, 0.02, "left", ha="left", **kwargs)
    ax.text(0.98, 0.02, "right", ha="right", **kwargs)


def curve_style(curve: dict, colors: Sequence[str]) -> dict:
    style = _DIRECTION_STYLE.get(curve["direction"], {"linestyle": ":", "marker": "s", "filled": True})
    color = colors[curve["branch"] % len(colors)]
    return {
        "color": color,
        "linestyle": style["linestyle"],
        "marker": style["marker"],
        "markerfacecolor": color if style["filled"] else "none",
        "markersize": 4,
    }


BRANCH_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple")


UNICODE_SYMBOLS = {"phi_deg": "φ", "theta_deg": "θ", "alpha_deg": "α", "beta_deg": "β", "psi_deg": "ψ"}


def phase_colors(n: int) -> list:
    """Line colours of n phases of a cycle (turbo, blue to orange: no red, which marks stall)."""
    import matplotlib

    cmap = matplotlib.colormaps["turbo"]
    return [cmap(0.05 + 0.75 * j / max(n - 1, 1)) for j in range(n)]

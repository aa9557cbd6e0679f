"""Figures of a run: what a tunnel engineer draws from a `RunRecord`, as PNG.

One module per rig, plus the pieces they share:

===========================  ==================================================
module                       figures
===========================  ==================================================
`tunnel.plots.style`         the figure factory, symbols, units, labels, colours
`tunnel.plots.static`        static coefficients, impulsive start, branch diagram
`tunnel.plots.oscillation`   damping and derivative curves, loops, time histories
`tunnel.plots.flight`        free-flight motion against time
`tunnel.plots.span_loads`    span loads: static, through a cycle (and GIF), flight
`tunnel.plots.comparison`    simulation against tunnel data; campaign overlays
`tunnel.plots.sections`      a section table over -180..180 deg
`tunnel.plots.geometry`      panels, control points and the initial wake
`tunnel.plots.render`        `render_run`: every figure of a rig kind as PNG
===========================  ==================================================

The plotting modules only draw: the numbers behind the figures come from the
domain modules `tunnel.results.plot_data` (curves, loops, cycle phases, events) and
`tunnel.results.span_loads`, which the tests check directly.

Every public ``plot_*`` function takes arrays or a `RunRecord` and returns a
new `matplotlib.figure.Figure` with an Agg canvas attached; nothing touches
pyplot's global state, so figures can be built in threads or worker processes
and are freed when dropped.  matplotlib is imported inside the functions that
need it: importing this package loads numpy only.

Drawing time matters (the PNGs are part of the main job): figures use fixed
margins rather than a layout engine, few ticks, one axes per quantity rather
than per snapshot (the span load through a cycle overlays its phases), and
the renderers of all figures share one mathtext parser.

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

A run made with ``--branches`` (the oscillations, free flight) also gets
``branches``: the nearest static branch of every step (`plot_nearest_branches`).

A figure whose data the run does not hold (no panels, no ``/reduction``
column) is skipped with a log message, not drawn empty.

Span loads are ``cl c / c_ref`` (or ``gamma``) against the signed span station
of each panel; stalled panels are drawn as filled red markers
(`tunnel.results.span_loads`).
"""

from tunnel.plots.comparison import plot_compare, plot_damping_overlay
from tunnel.plots.flight import plot_flight_lateral, plot_flight_longitudinal
from tunnel.plots.geometry import plot_specimen
from tunnel.plots.oscillation import (
    plot_damping,
    plot_hysteresis_loops,
    plot_reduction_columns,
    plot_time_histories,
    roll_damping_figure,
)
from tunnel.plots.render import render_run
from tunnel.plots.sections import plot_section_table
from tunnel.plots.span_loads import (
    plot_span_load_cycle,
    plot_span_load_snapshots,
    plot_static_span_loads,
    write_span_load_animation,
)
from tunnel.plots.static import plot_branches, plot_impulsive_start, plot_nearest_branches, plot_static_coefficients
from tunnel.plots.style import quantity_label, unit_of

__all__ = [
    "quantity_label",
    "unit_of",
    "plot_static_coefficients",
    "plot_branches",
    "plot_nearest_branches",
    "plot_static_span_loads",
    "plot_impulsive_start",
    "plot_damping",
    "roll_damping_figure",
    "plot_reduction_columns",
    "plot_hysteresis_loops",
    "plot_time_histories",
    "plot_span_load_cycle",
    "write_span_load_animation",
    "plot_flight_longitudinal",
    "plot_flight_lateral",
    "plot_span_load_snapshots",
    "plot_compare",
    "plot_damping_overlay",
    "plot_section_table",
    "plot_specimen",
    "render_run",
]

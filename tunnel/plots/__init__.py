"""Figures of a run: what a tunnel engineer draws from a `RunRecord`, as PNG.

One module per rig, plus the pieces they share:

===========================  ==================================================
module                       figures
===========================  ==================================================
`tunnel.plots.style`         the figure factory, symbols, units, labels, colours
`tunnel.plots.static`        static coefficients, impulsive start, branch diagram
`tunnel.plots.oscillation`   damping and derivative curves, loops, time histories
`tunnel.plots.flight`        free-flight motion against time
`tunnel.plots.rotary`        rotary-balance coefficients against Omega b/2V, the spin balances
`tunnel.plots.span_loads`    span loads: static, through a cycle (and GIF), flight
`tunnel.plots.comparison`    simulation against tunnel data; campaign overlays
`tunnel.plots.sections`      a section table over -180..180 deg
`tunnel.plots.geometry`      panels, control points and the initial wake
`tunnel.plots.render`        `render_run`: every figure of a rig kind as PNG
`tunnel.plots.workers`       the figures drawn in forked processes, as PNG bytes
===========================  ==================================================

The plotting modules only draw: the numbers behind the figures come from the
domain modules `tunnel.results.plot_data` (curves, loops, cycle phases, events) and
`tunnel.results.span_loads`, which the tests check directly.

Every public ``plot_*`` function takes arrays or a `RunRecord` and returns a
new `matplotlib.figure.Figure` with an Agg canvas attached; nothing touches
pyplot's global state, so figures can be built in threads or worker processes
and are freed when dropped.  matplotlib is imported inside the functions that
need it, and the package's names are imported from their modules on first use:
importing this package loads numpy only.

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
rotary        ``coefficients`` (one panel per body-axis coefficient), ``moments``
              (Cl and Cn, one panel per alpha), at beta = 0 (else the first beta)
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

#: The public names and the module of each, imported on first use (``tunnel.plots.X``), so
#: that importing the package, or one of its modules such as `tunnel.plots.workers`, does not
#: load every figure module.
from tunnel.lazy import exports

_EXPORTS = {
    "quantity_label": "tunnel.plots.style",
    "unit_of": "tunnel.plots.style",
    "plot_static_coefficients": "tunnel.plots.static",
    "plot_branches": "tunnel.plots.static",
    "plot_nearest_branches": "tunnel.plots.static",
    "plot_impulsive_start": "tunnel.plots.static",
    "plot_static_span_loads": "tunnel.plots.span_loads",
    "plot_span_load_cycle": "tunnel.plots.span_loads",
    "write_span_load_animation": "tunnel.plots.span_loads",
    "plot_span_load_snapshots": "tunnel.plots.span_loads",
    "plot_damping": "tunnel.plots.oscillation",
    "roll_damping_figure": "tunnel.plots.oscillation",
    "plot_reduction_columns": "tunnel.plots.oscillation",
    "plot_hysteresis_loops": "tunnel.plots.oscillation",
    "plot_time_histories": "tunnel.plots.oscillation",
    "plot_flight_longitudinal": "tunnel.plots.flight",
    "plot_flight_lateral": "tunnel.plots.flight",
    "plot_rotary_coefficients": "tunnel.plots.rotary",
    "plot_rotary_moments": "tunnel.plots.rotary",
    "plot_spin_balances": "tunnel.plots.rotary",
    "plot_compare": "tunnel.plots.comparison",
    "plot_damping_overlay": "tunnel.plots.comparison",
    "plot_section_table": "tunnel.plots.sections",
    "plot_specimen": "tunnel.plots.geometry",
    "render_run": "tunnel.plots.render",
}

__all__ = list(_EXPORTS)


__getattr__ = exports(__name__, _EXPORTS)

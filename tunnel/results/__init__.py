"""Results of a run in memory, and what is computed from them: records, reduction, the numbers behind the figures.

===========================  ======================================================================================
module                       what it is
===========================  ======================================================================================
`tunnel.results.comparison`  A run against tabulated tunnel data: the rows compared, the simulation interpolated
                             onto the data's angles, the RMS and largest difference per column (`compare`), and the
                             summary table of it.
`tunnel.results.plot_data`   The numbers behind the figures of a run: curves, loops, cycle phases, events.
`tunnel.results.records`     In-memory results of a run: what the HDF5 file holds (docs/formats.md), as arrays.
`tunnel.results.reduction`   Data reduction of forced-oscillation time histories (theory.md section 7).
`tunnel.results.span_loads`  Span loads of a run: section lift (or circulation) against the signed span station.
===========================  ======================================================================================
"""

from tunnel.results.comparison import (
    COMPARE_TABLE_COLUMNS,
    check_compare_columns,
    compare,
    format_compare_table,
    select_rows,
    simulation_curve,
)
from tunnel.results.plot_data import (
    DAMPING_COLUMN,
    DIRECTION_ORDER,
    as_case,
    case_alphas,
    case_index_at,
    case_series,
    cycle_layout,
    cycle_phase_indices,
    data_series,
    default_cycle_alphas,
    default_loop_alphas,
    displacement_name,
    finite_or_none,
    flight_events,
    flight_snapshot_times,
    has_panels,
    least_damped_alpha,
    loop_data,
    nearest_distinct,
    reduction_curve,
    reference_chord,
    static_curves,
    static_span_load_alphas,
    travelled_chords,
)
from tunnel.results.records import CaseRecord, RunRecord
from tunnel.results.reduction import (
    harmonic_components,
    hysteresis_loop,
    pitch_oscillation_derivatives,
    roll_oscillation_derivatives,
)
from tunnel.results.span_loads import panel_layout, panel_rows, span_load, wing_surface

__all__ = [
    "compare",
    "select_rows",
    "simulation_curve",
    "check_compare_columns",
    "format_compare_table",
    "COMPARE_TABLE_COLUMNS",
    "DAMPING_COLUMN",
    "DIRECTION_ORDER",
    "as_case",
    "finite_or_none",
    "reference_chord",
    "case_alphas",
    "case_index_at",
    "nearest_distinct",
    "static_curves",
    "static_span_load_alphas",
    "travelled_chords",
    "reduction_curve",
    "data_series",
    "default_loop_alphas",
    "default_cycle_alphas",
    "least_damped_alpha",
    "cycle_layout",
    "displacement_name",
    "case_series",
    "loop_data",
    "cycle_phase_indices",
    "flight_events",
    "flight_snapshot_times",
    "has_panels",
    "CaseRecord",
    "RunRecord",
    "harmonic_components",
    "roll_oscillation_derivatives",
    "pitch_oscillation_derivatives",
    "hysteresis_loop",
    "panel_layout",
    "wing_surface",
    "panel_rows",
    "span_load",
]

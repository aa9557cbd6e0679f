"""Run configurations: the rigs' and maneuvers' typed, frozen settings, their checks, and the resource estimate.

==========================  ======================================================================================
module                      what it is
==========================  ======================================================================================
`tunnel.config.maneuver`    A free-flight scenario: initial state, controls, thrust, seed and time step
                            (`Maneuver`).
`tunnel.config.resources`   The resource estimate of a run: memory and work, before it starts.
`tunnel.config.rigs`        Run configurations: one frozen, typed object per rig kind, validated by one mechanism.
`tunnel.config.validation`  Validation: raw values into checked configurations, and every problem into one line.
==========================  ======================================================================================
"""

from tunnel.config.maneuver import ControlStep, Maneuver
from tunnel.config.resources import (
    BASE_BYTES,
    DEFAULT_MAX_WORK,
    NEWTON_ITERATIONS,
    SEGMENT_MULTIPLY_ADDS,
    Estimate,
    ResourceError,
    available_memory,
    check,
    estimate,
    flight_estimate,
    format_bytes,
    oscillation_estimate,
    static_estimate,
)
from tunnel.config.rigs import (
    ALTITUDE_RANGE_M,
    MAX_REDUCED_FREQUENCY,
    RIGS,
    UNITS,
    VERIFIED_REDUCED_FREQUENCY,
    VERIFIED_ROW_CHORDS,
    FlightRig,
    PitchOscRig,
    Rig,
    RollOscRig,
    StaticRig,
    assess,
    check_altitude,
    check_distance,
    override,
    rig_for,
    solver_options,
)
from tunnel.config.validation import (
    MAX_ANGLES,
    ConfigError,
    SubKeyError,
    angle_range,
    angle_values,
    describe,
    error_of,
    key_path,
    number_text,
    one_line,
    parse_angles,
    validate,
)

__all__ = [
    "ControlStep",
    "Maneuver",
    "Estimate",
    "estimate",
    "available_memory",
    "check",
    "ResourceError",
    "format_bytes",
    "DEFAULT_MAX_WORK",
    "BASE_BYTES",
    "NEWTON_ITERATIONS",
    "SEGMENT_MULTIPLY_ADDS",
    "oscillation_estimate",
    "static_estimate",
    "flight_estimate",
    "ConfigError",
    "StaticRig",
    "RollOscRig",
    "PitchOscRig",
    "FlightRig",
    "RIGS",
    "Rig",
    "override",
    "validate",
    "assess",
    "check_distance",
    "rig_for",
    "solver_options",
    "angle_range",
    "parse_angles",
    "describe",
    "check_altitude",
    "UNITS",
    "ALTITUDE_RANGE_M",
    "MAX_ANGLES",
    "MAX_REDUCED_FREQUENCY",
    "VERIFIED_REDUCED_FREQUENCY",
    "VERIFIED_ROW_CHORDS",
    "SubKeyError",
    "one_line",
    "number_text",
    "key_path",
    "error_of",
    "angle_values",
]

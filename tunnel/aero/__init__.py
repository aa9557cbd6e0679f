"""The aerodynamic model: the lattice, the wake fixed in the air, the nonlinear lifting line and one step of it.

===========================  ==================================================================================================
module                       what it is
===========================  ==================================================================================================
`tunnel.aero.blas`           One BLAS thread for the lifting-line solve on the numpy path.
`tunnel.aero.bodies`         Slender bodies of revolution (a fuselage): slender-body potential loads plus viscous crossflow.
`tunnel.aero.dynamic_stall`  Separation with memory: a one-state dynamic-stall model per section.
`tunnel.aero.geometry`       Panel geometry in body axes: bound vortices, control points, panel frames.
`tunnel.aero.guesses`        Starting guesses for the lifting-line solve: kinematic angles, Prandtl's downwash,
`tunnel.aero.induction`      Biot-Savart induction of straight vortex segments and closed vortex rings.
`tunnel.aero.influence`      The step's geometry and induction: the bound rings, the wake's velocity, and the two kernel paths.
`tunnel.aero.kernels`        The induction kernels' entry points: compiled (numba) when available, numpy otherwise.
`tunnel.aero.lifting_line`   The nonlinear lifting-line system of one time step, and its solver.
`tunnel.aero.loads`          Loads of a solved step: vector Kutta-Joukowski at the bound-vortex midpoints, the
`tunnel.aero.model`          The aerodynamic model of a specimen: everything that does not change during a run.
`tunnel.aero.options`        The solver's options: wake length, far wake, vortex core, stall model and Newton controls.
`tunnel.aero.recovery`       The lifting-line solve of a step, with recovery when the continued branch has ended.
`tunnel.aero.stall_model`    The regularised stall model: spanwise smoothing of the circulation past the stall.
`tunnel.aero.step`           One step of the aerodynamic state: induce -> solve the lifting line -> loads -> shed.
`tunnel.aero.wake`           The wake fixed in the air: its rows, the shedding line, and the rings they make.
===========================  ==================================================================================================
"""

from tunnel.aero.blas import one_blas_thread
from tunnel.aero.bodies import Body, body_loads, ALLEN_PERKINS_CD_C
from tunnel.aero.dynamic_stall import (HGM_TF_SEMICHORDS, HGM_TP_SEMICHORDS, SEPARATIONS, ATTACHED_TOL, TimeConstants, published_time_constants, lag_step, StaticSeparation, KirchhoffSections, SeparationLag, StepMemory)
from tunnel.aero.geometry import MIRROR, Lattice, discretize, mirror_map
from tunnel.aero.guesses import (flow_angle, kinematic_alpha, circulation_for, first_guess, seed_panels, seeded, guess, continuation)
from tunnel.aero.induction import FOUR_PI, ON_LINE_SIN2, segment_velocity, ring_velocity, mirror_sum
from tunnel.aero.influence import (bound_rings, ring_field, bound_field, wake_velocity, kinematic_velocity, induce_call_by_call, induce_fused, induce)
from tunnel.aero.lifting_line import TWO_PI, LiftingLineSolution, PanelSystem, Evaluator, solve, resume
from tunnel.aero.loads import COEFFICIENT_NAMES, coefficients
from tunnel.aero.model import CORE_WIDTH_FRACTION, default_core_radius, Model, build_model
from tunnel.aero.options import SolverOptions
from tunnel.aero.recovery import (merge_solution, solver_keywords, solve_step, solve_system, REGIME_ROUNDS, fixed_regimes, nearest_branch, branch_end, mirror_symmetric)
from tunnel.aero.stall_model import (STALL_MODELS, SMOOTHING_K, SPREAD_SIGMA_CHORDS, stall_points, stall_slope, spanwise_neighbours, smoothing_arguments, smoothing_coefficient, memory_coefficient, SeparationSpread, past_stall, regimes, spread_separation, SharedSeparation, spread_lift)
from tunnel.aero.step import (StepResult, SETTLE_STEP, SETTLE_TOLERANCE, SETTLE_MAX_STEPS, settle_separation, held_separation, step_memory, AeroState, start_state, advance)
from tunnel.aero.wake import (CLOSURE_LENGTH_SPANS, WakeState, wake_rows, flight_direction, shedding_line, wake_rings, initial_wake, steady_wake, shed)

__all__ = [
    "one_blas_thread",
    "Body",
    "body_loads",
    "ALLEN_PERKINS_CD_C",
    "HGM_TF_SEMICHORDS",
    "HGM_TP_SEMICHORDS",
    "SEPARATIONS",
    "ATTACHED_TOL",
    "TimeConstants",
    "published_time_constants",
    "lag_step",
    "StaticSeparation",
    "KirchhoffSections",
    "SeparationLag",
    "StepMemory",
    "MIRROR",
    "Lattice",
    "discretize",
    "mirror_map",
    "flow_angle",
    "kinematic_alpha",
    "circulation_for",
    "first_guess",
    "seed_panels",
    "seeded",
    "guess",
    "continuation",
    "FOUR_PI",
    "ON_LINE_SIN2",
    "segment_velocity",
    "ring_velocity",
    "mirror_sum",
    "bound_rings",
    "ring_field",
    "bound_field",
    "wake_velocity",
    "kinematic_velocity",
    "induce_call_by_call",
    "induce_fused",
    "induce",
    "TWO_PI",
    "LiftingLineSolution",
    "PanelSystem",
    "Evaluator",
    "solve",
    "resume",
    "COEFFICIENT_NAMES",
    "coefficients",
    "CORE_WIDTH_FRACTION",
    "default_core_radius",
    "Model",
    "build_model",
    "SolverOptions",
    "merge_solution",
    "solver_keywords",
    "solve_step",
    "solve_system",
    "REGIME_ROUNDS",
    "fixed_regimes",
    "nearest_branch",
    "branch_end",
    "mirror_symmetric",
    "STALL_MODELS",
    "SMOOTHING_K",
    "SPREAD_SIGMA_CHORDS",
    "stall_points",
    "stall_slope",
    "spanwise_neighbours",
    "smoothing_arguments",
    "smoothing_coefficient",
    "memory_coefficient",
    "SeparationSpread",
    "past_stall",
    "regimes",
    "spread_separation",
    "SharedSeparation",
    "spread_lift",
    "StepResult",
    "SETTLE_STEP",
    "SETTLE_TOLERANCE",
    "SETTLE_MAX_STEPS",
    "settle_separation",
    "held_separation",
    "step_memory",
    "AeroState",
    "start_state",
    "advance",
    "CLOSURE_LENGTH_SPANS",
    "WakeState",
    "wake_rows",
    "flight_direction",
    "shedding_line",
    "wake_rings",
    "initial_wake",
    "steady_wake",
    "shed",
]

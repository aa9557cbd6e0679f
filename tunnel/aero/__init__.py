"""The aerodynamic model: the lattice, the wake fixed in the air, the nonlinear lifting line and one step of it.

===========================  ======================================================================================
module                       what it is
===========================  ======================================================================================
`tunnel.aero.blas`           One BLAS thread for the lifting-line solve on the numpy path.
`tunnel.aero.bodies`         Slender bodies of revolution (a fuselage): slender-body potential loads plus viscous
                             crossflow.
`tunnel.aero.controls`       Control surfaces on the panels: from the deflections of a step to each panel's
                             increments.
`tunnel.aero.dynamic_stall`  Separation with memory: a one-state dynamic-stall model per section.
`tunnel.aero.geometry`       Panel geometry in body axes: bound vortices, control points, panel frames.
`tunnel.aero.guesses`        Starting guesses for the lifting-line solve: kinematic angles, Prandtl's downwash, the
                             paper's continuation rule, and the asymmetric seed.
`tunnel.aero.induction`      Biot-Savart induction of straight vortex segments and closed vortex rings.
`tunnel.aero.influence`      The step's geometry and induction: the bound rings, the wake's velocity, and the two
                             kernel paths.
`tunnel.aero.kernels`        The induction kernels' entry points: compiled (numba) when available, numpy otherwise.
`tunnel.aero.lifting_line`   The nonlinear lifting-line system of one time step, and its solver.
`tunnel.aero.loads`          Loads of a solved step: vector Kutta-Joukowski at the bound-vortex midpoints, the
                             sections' drag and moment along the local flow, the bodies' loads, and coefficients.
`tunnel.aero.model`          The aerodynamic model of a specimen: everything that does not change during a run.
`tunnel.aero.options`        The solver's options: wake length, far wake, vortex core, stall model and Newton
                             controls.
`tunnel.aero.recovery`       The lifting-line solve of a step, with recovery when the continued branch has ended.
`tunnel.aero.stall_model`    The regularised stall model: spanwise smoothing of the circulation past the stall.
`tunnel.aero.step`           One step of the aerodynamic state: induce -> solve the lifting line -> loads -> shed.
`tunnel.aero.wake`           The wake fixed in the air: its rows, the shedding line, and the rings they make.
===========================  ======================================================================================
"""

from tunnel.aero.blas import one_blas_thread
from tunnel.aero.bodies import ALLEN_PERKINS_CD_C, Body, body_loads
from tunnel.aero.dynamic_stall import (
    ATTACHED_TOL,
    HGM_TF_SEMICHORDS,
    HGM_TP_SEMICHORDS,
    SEPARATIONS,
    KirchhoffSections,
    SeparationLag,
    StaticSeparation,
    StepMemory,
    TimeConstants,
    lag_step,
    published_time_constants,
)
from tunnel.aero.geometry import MIRROR, Lattice, discretize, mirror_map
from tunnel.aero.guesses import (
    circulation_for,
    continuation,
    first_guess,
    flow_angle,
    guess,
    kinematic_alpha,
    seed_panels,
    seeded,
)
from tunnel.aero.induction import FOUR_PI, ON_LINE_SIN2, mirror_sum, ring_velocity, segment_velocity
from tunnel.aero.influence import (
    bound_field,
    bound_rings,
    induce,
    induce_call_by_call,
    induce_fused,
    kinematic_velocity,
    ring_field,
    wake_velocity,
)
from tunnel.aero.lifting_line import TWO_PI, Evaluator, LiftingLineSolution, PanelSystem, resume, solve
from tunnel.aero.loads import COEFFICIENT_NAMES, coefficients
from tunnel.aero.model import CORE_WIDTH_FRACTION, Model, build_model, default_core_radius
from tunnel.aero.options import SolverOptions
from tunnel.aero.recovery import (
    REGIME_ROUNDS,
    branch_end,
    fixed_regimes,
    merge_solution,
    mirror_symmetric,
    nearest_branch,
    solve_step,
    solve_system,
    solver_keywords,
)
from tunnel.aero.stall_model import (
    SMOOTHING_K,
    SPREAD_SIGMA_CHORDS,
    STALL_MODELS,
    SeparationSpread,
    SharedSeparation,
    memory_coefficient,
    past_stall,
    regimes,
    smoothing_arguments,
    smoothing_coefficient,
    spanwise_neighbours,
    spread_lift,
    spread_separation,
    stall_points,
    stall_slope,
)
from tunnel.aero.step import (
    SETTLE_MAX_STEPS,
    SETTLE_STEP,
    SETTLE_TOLERANCE,
    AeroState,
    StepResult,
    advance,
    held_separation,
    settle_separation,
    start_state,
    step_memory,
)
from tunnel.aero.wake import (
    CLOSURE_LENGTH_SPANS,
    WakeState,
    flight_direction,
    initial_wake,
    shed,
    shedding_line,
    steady_wake,
    wake_rings,
    wake_rows,
)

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

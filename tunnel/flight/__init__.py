"""Free flight: the atmosphere, the rigid body, trim, linear modes, steady spins and the six-degree-of-freedom
flight.

===========================  =====================================================================================
module                       what it is
===========================  =====================================================================================
`tunnel.flight.atmosphere`   The standard atmosphere: ISA density at an altitude, in either unit system
                             (`ambiance`).
`tunnel.flight.free_flight`  Free flight: six-degree-of-freedom rigid body flown by the lifting-line aerodynamics.
`tunnel.flight.modes`        Linear modes about a trim: quasi-steady derivatives of the same model, w-dot from
                             forced pitch.
`tunnel.flight.rigid_body`   The rigid body of free flight: state vector, mass model, equations of motion, RK4.
`tunnel.flight.spin`         Steady spins from rotary-balance data: the classic rotary-balance spin analysis.
`tunnel.flight.trim`         Trim: the steady equilibrium of the airplane at a speed and altitude.
===========================  =====================================================================================
"""

from tunnel.flight.atmosphere import density_at
from tunnel.flight.free_flight import (
    FlightResult,
    RigidBodyFlight,
    flight_figures,
    flight_state,
    fly,
    initial_density,
    run_flight,
    stall_step,
)
from tunnel.flight.modes import LATERAL, LONGITUDINAL, STATE_NAMES, Mode, Modes, alpha_dot_derivatives, linear_modes
from tunnel.flight.rigid_body import (
    MassModel,
    derivative,
    initial_state,
    mechanical_energy,
    pose_of,
    quaternion_from_euler,
    quaternion_matrix,
    rk4,
)
from tunnel.flight.trim import AeroCache, Trim, TrimError, steady_loads, wing_panels

__all__ = [
    "density_at",
    "FlightResult",
    "stall_step",
    "RigidBodyFlight",
    "initial_density",
    "fly",
    "flight_state",
    "flight_figures",
    "run_flight",
    "LONGITUDINAL",
    "LATERAL",
    "STATE_NAMES",
    "Mode",
    "Modes",
    "linear_modes",
    "alpha_dot_derivatives",
    "quaternion_from_euler",
    "quaternion_matrix",
    "MassModel",
    "derivative",
    "rk4",
    "pose_of",
    "initial_state",
    "mechanical_energy",
    "TrimError",
    "AeroCache",
    "steady_loads",
    "wing_panels",
    "Trim",
]

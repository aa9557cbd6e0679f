"""A free-flight scenario: initial state, controls, thrust, seed and time step (`Maneuver`).

Plain frozen data; maneuver files (`tunnel.io.maneuver`, `tunnel.config.rigs.FlightRig`)
make one, `tunnel.flight.free_flight.fly` flies it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ControlStep:
    """A step of the tail incidence [deg] at a time [s] or on an event ("stall" or "drop"),
    ``delay`` [s] after it."""

    tail_incidence_deg: float
    time: float | None = None
    event: str | None = None
    delay: float = 0.0


@dataclass(frozen=True)
class ControlHistory:
    """A control surface's deflection against time: piecewise linear through (``time`` [s],
    ``deflection_deg`` [deg]), held before the first point and after the last.  With
    ``event`` ("stall" or "drop") the times count from the event, and until the event the
    first deflection holds."""

    name: str
    time: tuple
    deflection_deg: tuple
    event: str | None = None

    def at(self, t: float, t_event: float | None) -> float:
        """The deflection [deg] at time ``t`` [s]; ``t_event``: the event's time (None: not yet)."""
        import numpy as np

        if self.event is not None:
            if t_event is None:
                return float(self.deflection_deg[0])
            t = t - t_event
        return float(np.interp(t, self.time, self.deflection_deg))


@dataclass(frozen=True)
class Maneuver:
    """Free-flight scenario (file keys: `tunnel.io.maneuver`).

    velocity : float            initial true airspeed [velocity]
    altitude : float            initial altitude [length]
    density : float or None     fixed density [mass/length^3]; None: ISA at the current altitude
    alpha_deg, beta_deg : float initial air angles [deg]
    gamma_deg : float           initial flight-path angle [deg]; theta = alpha + gamma
    phi_deg, psi_deg : float    initial bank and heading [deg]
    rates_deg_s : tuple         initial body rates p, q, r [deg/s]
    trim : str or None          "level" | "glide": start from the trim at velocity/altitude
                                (alpha, gamma, tail incidence and thrust from `trim`;
                                alpha_deg/gamma_deg then are offsets added to it)
    tail_incidence_deg : float or None   initial tail incidence [deg] (None: the trim's, or the file's)
    schedule : tuple of ControlStep      later steps of the tail incidence
    controls : tuple of ControlHistory   the control surfaces' deflections against time
    drop_bank_deg : float or None        the bank magnitude [deg] whose first crossing is the
                                         "drop" event (None: no drop event)
    thrust : str                "none" | "constant" | "trim"
    thrust_force : float        [force], for thrust = "constant"
    seed_steps : int            asymmetric seed window length from stall penetration [steps]
    duration, dt : float        [s]
    integrator : str            "extrapolated" | "frozen"
    """

    velocity: float = 103.0
    altitude: float = 3000.0
    density: float | None = None
    alpha_deg: float = 10.0
    beta_deg: float = 0.0
    gamma_deg: float = 0.0
    phi_deg: float = 0.0
    psi_deg: float = 0.0
    rates_deg_s: tuple = (0.0, 0.0, 0.0)
    trim: str | None = None
    tail_incidence_deg: float | None = None
    schedule: tuple = ()
    controls: tuple = ()
    drop_bank_deg: float | None = None
    thrust: str = "none"
    thrust_force: float = 0.0
    seed_steps: int = 0
    duration: float = 5.0
    dt: float = 0.01
    integrator: str = "extrapolated"
    aerodynamics: bool = True
    name: str = ""

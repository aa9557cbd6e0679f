"""Free flight: six-degree-of-freedom rigid body flown by the lifting-line aerodynamics.

Pure kernel (no files, no printing).  The flight is a motion of the one step
loop (`tunnel.rigs.march`, `RigidBodyFlight`): the same `tunnel.aero.step.advance` that
serves the rigs gives the loads, and the wake keeps following the real flight
path (the true pose is passed every step and the new row is shed there).

The rigid body, its state vector and its equations of motion are `tunnel.flight.rigid_body`.

Density: the ISA density at the current altitude, from `ambiance`
(altitude converted to metres with `tunnel.conventions.METRES_PER_LENGTH`,
density back with `tunnel.conventions.convert`), re-evaluated every
step; a maneuver may fix it instead (``density``).

Integrator (chosen by the convergence study in docs/validation.md, section 7):
one aerodynamic solve per step at the state of the beginning of the step
(the paper's sequence), then a classical RK4 step of the rigid body in which
the aerodynamic force and moment are *linearly extrapolated in time* from the
last two solves, F(t) = F_n + (t - t_n) (F_n - F_{n-1}) / dt
(``integrator="extrapolated"``, second order in the coupling; the first step
and the step after a control change hold F_n).  ``integrator="frozen"`` holds
F_n over the step (first order in the coupling) and is kept for comparison.

Events and controls:

- stall penetration: the first step at which any panel of the surface named
  ``"wing"`` (every mirrored surface if there is none) has alpha_eff above
  its section's positive stall angle (``StepResult.stalled`` and
  alpha_eff > 0), i.e. ``alpha_eff > Model.stall_pos``; its time is
  ``t_stall``.
- asymmetric seed: ``seed_steps`` steps beginning *at* the stall step use
  ``tunnel.aero.guesses.guess(..., asymmetric=True)`` (the stall step is re-solved
  with the seeded guess as soon as it is detected), then the previous
  solution again (the paper's default guess).
- tail incidence (the all-moving tail is the pitch control): an initial value
  and a list of steps triggered at a time or at the stall event; an
  event-triggered step takes effect from the step after the event.  A changed
  incidence changes the tail geometry, so a `tunnel.aero.model.Model` is built per
  distinct incidence value and cached (0.15 s each for the Yankee); the
  stored wake (inertial, one row per panel) carries over unchanged.

Trim (`tunnel.flight.trim`) and the linear modes (`tunnel.flight.modes`) use the same model.

Maneuver parameters (`Maneuver`; file keys in `tunnel.io.maneuver`): see
the dataclass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tunnel.aero.loads import COEFFICIENT_NAMES
from tunnel.aero.model import Model
from tunnel.aero.options import SolverOptions
from tunnel.config.maneuver import Maneuver
from tunnel.flight.atmosphere import OutsideAtmosphere, density_at
from tunnel.flight.rigid_body import QUAT, VEL, MassModel, initial_state, pose_of, quaternion_matrix, rk4
from tunnel.flight.trim import AeroCache, Trim, trim, wing_panels
from tunnel.frames import euler_angles
from tunnel.rigs.march import History, Motion, march


@dataclass
class FlightResult:
    """Time histories of one flight (a `History` with C = 1) plus its controls and events."""

    history: History
    states: np.ndarray  # (n_t, 13)
    tail_incidence_deg: np.ndarray
    thrust: np.ndarray
    density: np.ndarray
    t_stall: float
    stall_step: int
    trim: Trim | None
    mass: MassModel
    t_drop: float = math.nan  # the "drop" event's time [s] (the maneuver's drop_bank_deg first exceeded)
    control_names: tuple = ()  # the controls of ``history.deflection``, in its order


def stall_step(model: Model, res) -> bool:
    """Whether a step has a wing panel past its positive stall angle (the stall event)."""
    wing = wing_panels(model)
    sol = res.solution
    return bool(np.any(res.stalled[0, wing] & (sol.alpha_eff[0, wing] > 0)))


class RigidBodyFlight(Motion):
    """Free flight as a motion of the step loop: the pose of the rigid-body state, which
    is advanced by RK4 with the step's loads (`fly`).

    Per step: the tail incidence from the schedule (a new model when it changes),
    the density at the current altitude, the pose of the state; after the solve, the
    stall event (with the asymmetric seed window from it, the stall step re-solved
    seeded), then the rigid body advanced to the next step.
    """

    start = "steady"

    def __init__(
        self,
        specimen,
        man: Maneuver,
        cache: AeroCache,
        x0: np.ndarray,
        incidence: float,
        thrust: float,
        rho0: float,
        mass: MassModel,
        n_steps: int,
    ):
        self.specimen, self.man, self.cache, self.mass = specimen, man, cache, mass
        self.dt = man.dt
        self.x = x0
        self.incidence = incidence
        self.thrust = thrust
        self.rho0 = rho0
        self.n_steps = n_steps
        self.timed = sorted([s for s in man.schedule if s.time is not None], key=lambda s: s.time)
        self.on_event = [s for s in man.schedule if s.event is not None]
        self.applied: set[int] = set()  # the event steps of the schedule already taken
        self._model = cache.get(incidence) if man.aerodynamics else None
        self.stall_k, self.t_stall = -1, math.nan
        self.events: dict[str, tuple[int, float]] = {}  # event -> (step, time) once it has happened
        self.names = () if self._model is None or self._model.controls is None else self._model.controls.names
        self.changed = False
        self.last_loads = None
        self.rho = rho0
        self.T = np.array([thrust, 0.0, 0.0])
        self.record = {k: [] for k in ("tail", "T", "rho", "x")}

    def model(self, k, t):
        self.changed = False
        new_inc = self.incidence
        for s in self.timed:
            if s.time <= t + 1e-9 * self.dt:
                new_inc = s.tail_incidence_deg
        for i, s in enumerate(self.on_event):  # from the step after the event, ``delay`` after it
            seen = self.events.get(s.event)
            if i not in self.applied and seen is not None and k > seen[0] and t >= seen[1] + s.delay - 1e-9 * self.dt:
                new_inc = s.tail_incidence_deg
                self.applied.add(i)
        if new_inc != self.incidence:
            self.incidence, self.changed = new_inc, True
            if self.man.aerodynamics:
                self._model = self.cache.get(self.incidence)
        man = self.man
        if man.density is not None:
            self.rho = self.rho0
        else:
            try:
                self.rho = density_at(-self.x[2], self.specimen.units)
            except OutsideAtmosphere as exc:
                raise OutsideAtmosphere(f"the flight left the atmosphere at t = {t:.4g} s: {exc}") from None
        return self._model

    def pose(self, k, t):
        return pose_of(self.x)

    def density(self, k, t):
        return self.rho

    def deflection(self, k, t):
        """The controls' deflections (1, K) [rad] at time t (`tunnel.config.maneuver.ControlHistory`), or
        None for a maneuver without controls."""
        if not self.man.controls or not self.names:
            return None
        out = np.zeros((1, len(self.names)))
        for h in self.man.controls:
            seen = self.events.get(h.event) if h.event is not None else None
            out[0, self.names.index(h.name)] = math.radians(h.at(t, None if seen is None else seen[1]))
        return out

    def asymmetric(self, k):
        return self.stall_k >= 0 and self.man.seed_steps > 0 and k < self.stall_k + self.man.seed_steps

    def retry(self, k, t, result):
        if self.stall_k < 0 and stall_step(self._model, result):
            self.stall_k, self.t_stall = k, float(t)
            self.events["stall"] = (k, float(t))
            return self.man.seed_steps > 0  # the seed window begins at the stall step itself
        return False

    def feed(self, k, t, result):
        zero3 = np.zeros(3)
        if result is not None:
            F, M = result.force[0], result.moment[0]
        else:
            F, M = zero3, zero3
        rec = self.record
        rec["tail"].append(self.incidence)
        rec["T"].append(self.thrust)
        rec["rho"].append(self.rho)
        rec["x"].append(self.x.copy())
        if self.man.drop_bank_deg is not None and "drop" not in self.events:
            phi = euler_angles(quaternion_matrix(self.x[QUAT]))[0]
            if abs(math.degrees(float(phi))) > self.man.drop_bank_deg:
                self.events["drop"] = (k, float(t))
        if k == self.n_steps:
            return
        if self.man.integrator == "extrapolated" and self.last_loads is not None and not self.changed:
            dF, dM = F - self.last_loads[0], M - self.last_loads[1]
        else:
            dF, dM = zero3, zero3
        self.last_loads = (F, M)
        T = self.T
        self.x = rk4(self.x, self.dt, lambda s: (F + s * dF + T, M + s * dM), self.mass)


def initial_density(man: Maneuver, units: str) -> float:
    """The density at the maneuver's start: its fixed ``density``, else the ISA density at
    its initial altitude (`tunnel.flight.atmosphere.density_at`)."""
    return density_at(man.altitude, units) if man.density is None else float(man.density)


def fly(
    specimen, man: Maneuver, options: SolverOptions | None = None, *, progress=None, cache: AeroCache | None = None
) -> FlightResult:
    """Integrate a free flight.

    Step k (t = k dt): the pose of state x_k is solved (`tunnel.rigs.march.march` of a
    `RigidBodyFlight`) with the wake so far (step 0: the steady flat-wake solution,
    paper Fig. 2); the row is shed; the rigid body advances to x_{k+1} by RK4 with
    the loads extrapolated (or frozen) over the step.  ``man.aerodynamics =
    False`` flies the bare rigid body (ballistic, for tests).

    Returns
    -------
    FlightResult
    """
    options = options or SolverOptions()
    mass = MassModel.from_specimen(specimen)
    rho0 = initial_density(man, specimen.units)
    cache = cache or AeroCache(specimen, options, man.velocity, rho0)
    tr = None
    alpha, gamma = math.radians(man.alpha_deg), math.radians(man.gamma_deg)
    incidence = man.tail_incidence_deg
    thrust = 0.0
    if man.trim is not None or man.thrust == "trim":
        tr = trim(
            specimen,
            man.velocity,
            man.altitude,
            mode=man.trim or "level",
            density=man.density,
            options=options,
            cache=cache,
        )
    if man.trim is not None:
        alpha, gamma = tr.alpha + alpha, tr.gamma + gamma
        if incidence is None:
            incidence = tr.tail_incidence_deg
    if man.thrust == "trim":
        thrust = tr.thrust
    elif man.thrust == "constant":
        thrust = float(man.thrust_force)
    if incidence is None:
        incidence = cache.file_incidence_deg()
    rates = np.radians(np.asarray(man.rates_deg_s, float))
    x = initial_state(
        man.velocity,
        alpha,
        math.radians(man.beta_deg),
        alpha + gamma,
        math.radians(man.phi_deg),
        math.radians(man.psi_deg),
        man.altitude,
        rates,
    )
    n_steps = int(round(man.duration / man.dt))
    times = np.arange(n_steps + 1) * man.dt
    motion = RigidBodyFlight(specimen, man, cache, x, incidence, thrust, rho0, mass, n_steps)
    hist = march(motion, times, progress=progress)
    if not man.aerodynamics:
        n_t = len(times)
        z = np.zeros((n_t, 1, 0))
        hist = History(
            times,
            hist.poses,
            {c: np.zeros((n_t, 1)) for c in COEFFICIENT_NAMES},
            z,
            z,
            z,
            z.astype(bool),
            np.ones((n_t, 1), bool),
            np.zeros((n_t, 1)),
            np.zeros((n_t, 1), int),
        )
    rec = motion.record
    return FlightResult(
        hist,
        np.array(rec["x"]),
        np.array(rec["tail"], float),
        np.array(rec["T"], float),
        np.array(rec["rho"], float),
        motion.t_stall,
        motion.stall_k,
        tr,
        mass,
        motion.events["drop"][1] if "drop" in motion.events else math.nan,
        motion.names if hist.deflection is not None else (),
    )


def flight_state(result: FlightResult) -> dict:
    """State histories (docs/formats.md names) of a flight: degrees, rad/s, velocity, length."""
    xs = result.states
    R = np.array([quaternion_matrix(q) for q in xs[:, QUAT]])
    phi, theta, psi = euler_angles(R)
    v = xs[:, VEL]
    V = np.sqrt(np.sum(v**2, axis=1))
    return {
        "phi_deg": np.degrees(phi),
        "theta_deg": np.degrees(theta),
        "psi_deg": np.degrees(psi),
        "alpha_deg": np.degrees(np.arctan2(v[:, 2], v[:, 0])),
        "beta_deg": np.degrees(np.arcsin(v[:, 1] / V)),
        "p": xs[:, 10],
        "q": xs[:, 11],
        "r": xs[:, 12],
        "V": V,
        "x": xs[:, 0],
        "y": xs[:, 1],
        "altitude": -xs[:, 2],
    }


def flight_figures(result: FlightResult) -> dict:
    """Case attributes: t_stall, phi_max_deg, t_roll_90 [s] (NaN if |phi| never exceeds 90 deg)."""
    st = flight_state(result)
    t = result.history.time
    phi = np.abs(st["phi_deg"])
    over = np.nonzero(phi > 90.0)[0]
    return {
        "t_stall": result.t_stall,
        "phi_max_deg": float(np.max(phi)),
        "t_roll_90": float(t[over[0]]) if over.size else math.nan,
    }


def run_flight(
    specimen,
    man: Maneuver,
    options: SolverOptions | None = None,
    *,
    command: str = "",
    maneuver_dict: dict | None = None,
    progress=None,
):
    """A free flight as a `RunRecord` (rig_kind "free-flight", one case)."""
    from tunnel.conventions import UNIT_LABELS
    from tunnel.rigs.runs import case_record, options_dict, run_record

    options = options or SolverOptions()
    res = fly(specimen, man, options, progress=progress)
    hist = res.history
    st = flight_state(res)
    attrs = {
        "alpha_deg": float(st["alpha_deg"][0]),
        "beta_deg": float(st["beta_deg"][0]),
        "stall_step": int(res.stall_step),
        **flight_figures(res),
    }
    if man.drop_bank_deg is not None:
        attrs["t_drop"] = res.t_drop
    if res.trim is not None:
        attrs.update(
            trim_alpha_deg=math.degrees(res.trim.alpha),
            trim_tail_incidence_deg=res.trim.tail_incidence_deg,
            trim_gamma_deg=math.degrees(res.trim.gamma),
            trim_thrust=res.trim.thrust,
        )
    controls = {"tail_incidence_deg": res.tail_incidence_deg, "thrust": res.thrust}
    case = case_record(hist, 0, attrs, state=st, controls=controls, control_names=res.control_names)
    rig = {"kind": "free-flight", **{k: v for k, v in (maneuver_dict or {}).items() if v is not None}}
    rig.update(
        velocity=man.velocity,
        altitude=man.altitude,
        dt=man.dt,
        duration=man.duration,
        seed_steps=man.seed_steps,
        thrust=man.thrust,
        integrator=man.integrator,
        reference_chord=specimen.reference_chord,
        density=float(res.density[0]),
    )
    rig.pop("schedule", None)
    rig.pop("controls", None)
    cache = AeroCache(specimen, options, man.velocity, float(res.density[0]))
    model = cache.get(None)
    rig.update(options_dict(options, model))
    units = {"thrust": UNIT_LABELS[specimen.units]["force"]}
    return run_record(specimen, model, "free-flight", rig, [case], {}, command, units)

"""The one step loop: a motion, stepped in time over `tunnel.aero.step.advance`.

A motion says, at each step k (time t), the pose of every case, the model and
the air density, how the aerodynamic state starts, and what happens with the
step's loads:

- `Prescribed`: a rig's pose against time (forced roll and pitch oscillations,
  impulsive starts at a fixed attitude);
- `Sweep`: a static sweep, one steady flat-wake solve per angle, each started
  from the previous angle's solution (continuation, which is what gives
  hysteresis);
- `tunnel.flight.free_flight.RigidBodyFlight`: a rigid body whose pose is integrated from
  the loads (free flight).

`march` runs any of them and returns the `History` of every step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tunnel.aero import guesses
from tunnel.aero.step import AeroState, StepResult, advance, start_state
from tunnel.aero.wake import steady_wake
from tunnel.frames import Pose, speeds


@dataclass
class History:
    """Time histories collected by `march`, arrays (n_t, C, ...)."""

    time: np.ndarray
    poses: list
    coefficients: dict
    circulation: np.ndarray
    alpha_eff: np.ndarray
    cl: np.ndarray
    stalled: np.ndarray
    converged: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    loads: np.ndarray | None = None  # (n_t, C, 6) body-axis force and moment [force, force length]
    separation: np.ndarray | None = None  # (n_t, C, n) separation point f, with separation memory only
    deflection: np.ndarray | None = None  # (n_t, C, K) the controls' deflections [rad], where given

    def sample(self, k: int) -> History:
        """Step ``k`` alone, as a one-sample history at time 0 (a static sweep's angle)."""
        one = slice(k, k + 1)
        return History(
            np.zeros(1),
            [self.poses[k]],
            {name: v[one] for name, v in self.coefficients.items()},
            self.circulation[one],
            self.alpha_eff[one],
            self.cl[one],
            self.stalled[one],
            self.converged[one],
            self.residual[one],
            self.iterations[one],
            None if self.loads is None else self.loads[one],
            None if self.separation is None else self.separation[one],
            None if self.deflection is None else self.deflection[one],
        )


class HistoryRecorder:
    """Collects per-step poses and `StepResult` fields into a `History`.

    ``append(pose, result)`` once per step, in time order; ``result=None``
    records the pose only (a step without aerodynamics).  ``finish(times)``
    stacks the lists into arrays of shape (n_t, C, ...).
    """

    def __init__(self):
        self.poses: list = []
        self._fields = {k: [] for k in ("gamma", "alpha", "cl", "stalled", "conv", "res", "it", "loads", "f", "d")}
        self._coefficients: dict[str, list] = {}

    def append(self, pose: Pose, result: StepResult | None = None) -> None:
        self.poses.append(pose)
        if result is None:
            return
        sol = result.solution
        rec = self._fields
        rec["gamma"].append(sol.circulation)
        rec["alpha"].append(sol.alpha_eff)
        rec["cl"].append(sol.lift_coefficient)
        rec["stalled"].append(result.stalled)
        rec["conv"].append(sol.converged)
        rec["res"].append(sol.residual)
        rec["it"].append(sol.iterations)
        rec["loads"].append(np.concatenate([result.force, result.moment], axis=1))
        if result.separation is not None:
            rec["f"].append(result.separation)
        if result.deflection is not None:
            rec["d"].append(result.deflection)
        for name, value in result.coefficients.items():
            self._coefficients.setdefault(name, []).append(value)

    def finish(self, times: np.ndarray) -> History:
        rec = self._fields
        return History(
            times,
            self.poses,
            {k: np.array(v) for k, v in self._coefficients.items()},
            np.array(rec["gamma"]),
            np.array(rec["alpha"]),
            np.array(rec["cl"]),
            np.array(rec["stalled"]),
            np.array(rec["conv"]),
            np.array(rec["res"]),
            np.array(rec["it"]),
            np.array(rec["loads"]) if rec["loads"] else None,
            np.array(rec["f"]) if rec["f"] else None,
            np.array(rec["d"]) if rec["d"] else None,
        )


class Motion:
    """What `march` asks of a motion at step k, time t (override what differs).

    Attributes: ``dt`` (the step, [time]) and ``start``: "steady" (the flat-wake steady
    solution at step 0), "impulsive" (no wake at step 0) or "sweep" (every step its own
    steady solve, `Sweep`).
    """

    dt: float
    start: str = "steady"

    def model(self, k: int, t: float):
        """The model at this step, or None for a step without aerodynamics."""
        raise NotImplementedError

    def pose(self, k: int, t: float) -> Pose:
        raise NotImplementedError

    def density(self, k: int, t: float) -> float:
        raise NotImplementedError

    def asymmetric(self, k: int) -> bool:
        """Give this step's guess the asymmetric seed (`tunnel.aero.guesses.seeded`)."""
        return False

    def deflection(self, k: int, t: float):
        """The controls' deflections (C, K) [rad] at this step (`tunnel.aero.controls`), or None."""
        return None

    def guess(self, model, state: AeroState, pose: Pose):
        """The starting guess, or None for the paper's rule (`tunnel.aero.guesses.guess`)."""
        return None

    def retry(self, k: int, t: float, result: StepResult) -> bool:
        """Solve this step again with the asymmetric seed (after looking at its result)."""
        return False

    def feed(self, k: int, t: float, result: StepResult | None) -> None:
        """The step's result, for a motion driven by its loads."""


class Prescribed(Motion):
    """A rig's prescribed pose against time (`tunnel.rigs.motions`), from a steady or impulsive
    start; ``seed_steps`` steps from ``seed_start`` take the asymmetric seed."""

    def __init__(
        self,
        model,
        rig,
        dt: float,
        density: float,
        *,
        start: str = "steady",
        seed_steps: int = 0,
        seed_start: int = 0,
        deflection=None,
    ):
        self._model, self.rig, self.dt, self._density = model, rig, dt, density
        self.start, self.seed_steps, self.seed_start = start, seed_steps, seed_start
        self._deflection = deflection  # (C, K) held at every step, or None

    def deflection(self, k, t):
        return self._deflection

    def model(self, k, t):
        return self._model

    def pose(self, k, t):
        return self.rig.pose(t)

    def density(self, k, t):
        return self._density

    def asymmetric(self, k):
        return self.seed_steps > 0 and self.seed_start <= k < self.seed_start + self.seed_steps


class Sweep(Motion):
    """A static sweep: step k is a steady flat-wake solve in pose ``poses[k]``, guessed
    from step k-1's solution (`tunnel.aero.guesses.continuation`); the cases flagged in
    ``seeded_cases`` take the asymmetric seed at every angle.  ``dt`` sets the
    shedding line of the flat wake; ``speed`` (C,) is the rig's speed, the normal speed of
    the guessed circulations."""

    start = "sweep"

    def __init__(self, model, poses, dt: float, density: float, speed: np.ndarray, seeded_cases=None, deflection=None):
        self._model, self.poses, self.dt, self._density = model, poses, dt, density
        self.speed, self.seeded_cases = speed, seeded_cases
        self._deflection = deflection  # (C, K) held at every angle, or None

    def deflection(self, k, t):
        return self._deflection

    def model(self, k, t):
        return self._model

    def pose(self, k, t):
        return self.poses[k]

    def density(self, k, t):
        return self._density

    def guess(self, model, state, pose):
        return guesses.continuation(model, state.previous, pose, self.speed, self.seeded_cases)


def march(motion: Motion, times: np.ndarray, *, state: AeroState | None = None, progress=None) -> History:
    """Step ``motion`` through ``times`` (step k at times[k]) and collect its history.

    Step 0 of a steady start is the steady flat-wake solution at t = 0 (paper
    Fig. 2); an impulsive start has no wake.  ``state``: an aerodynamic state to
    start from instead (every step then unsteady).  ``progress(done, total)`` is
    called after every step.
    """
    recorder = HistoryRecorder()
    given = state is not None
    dt = motion.dt
    sweep = motion.start == "sweep"
    steady_start = motion.start == "steady"
    for k, t in enumerate(times):
        model = motion.model(k, t)
        pose = motion.pose(k, t)
        if model is None:
            result = None
        else:
            density = motion.density(k, t)
            if sweep:
                state = AeroState(steady_wake(model, pose, dt), state.previous if state else None, 1)
            elif state is None:
                state = start_state(model, pose, dt, steady_start)
            steady = sweep or (k == 0 and steady_start and not given)
            before = state
            deflection = motion.deflection(k, t)
            result, state = advance(
                model,
                before,
                pose,
                dt,
                density,
                steady=steady,
                asymmetric=motion.asymmetric(k),
                guess=motion.guess(model, before, pose),
                settle=sweep,
                deflection=deflection,
            )
            if motion.retry(k, t, result):
                result, state = advance(
                    model,
                    before,
                    pose,
                    dt,
                    density,
                    steady=steady,
                    asymmetric=True,
                    settle=sweep,
                    deflection=deflection,
                )
        recorder.append(pose, result)
        motion.feed(k, t, result)
        if progress is not None:
            progress(k + 1, len(times))
    return recorder.finish(times)


def steady_solve(
    model, pose: Pose, density: float, *, dt: float | None = None, guess=None, deflection=None
) -> StepResult:
    """The steady flat-wake solution in ``pose`` (a one-angle sweep): trim, derivatives,
    branch maps.  ``dt`` (default c_ref / 4V) sets the shedding line; ``guess``: the
    starting (alpha, circulation), default Prandtl's downwash; ``deflection``: the controls'
    (C, K) [rad] (`tunnel.aero.step.advance`)."""
    speed = speeds(pose)
    dt = model.reference_chord / (4 * float(np.max(speed))) if dt is None else dt
    state = AeroState(steady_wake(model, pose, dt), None, 1)
    if guess is None:
        guess = guesses.guess(model, None, guesses.kinematic_alpha(model, pose), speed)
    result, _ = advance(model, state, pose, dt, density, steady=True, guess=guess, deflection=deflection)
    return result

"""Rigs: prescribed motions, and the drivers that run the solver step under them.

A rig gives the pose of every case at any time (attitude, position, velocity
through the air, body rates).  The same `Aerodynamics.step` then runs for
every rig: static sweeps (a steady solve per angle, continued along the
sweep), impulsive starts, forced pitch and roll oscillations; free flight
(`tunnel.flight`) integrates the pose instead of prescribing it.

Kinematics are exact (no small-angle shortcuts): the forced roll about the
inclined body x axis turns pitch into sideslip as sin(beta) = sin(theta)
sin(phi).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tunnel.stepping import Aerodynamics, Pose, WakeState, rotate_back


def attitude_matrix(phi, theta, psi) -> np.ndarray:
    """Body -> inertial direction cosines for Euler angles (3-2-1), shape (C, 3, 3).

    Written out so that phi = psi = 0 gives exact zeros off the x-z block
    (symmetric motion stays exactly symmetric).
    """
    phi, theta, psi = (np.atleast_1d(np.asarray(x, dtype=float)) for x in (phi, theta, psi))
    phi, theta, psi = np.broadcast_arrays(phi, theta, psi)
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    R = np.empty(phi.shape + (3, 3))
    R[..., 0, 0] = ct * cp
    R[..., 0, 1] = sf * st * cp - cf * sp
    R[..., 0, 2] = cf * st * cp + sf * sp
    R[..., 1, 0] = ct * sp
    R[..., 1, 1] = sf * st * sp + cf * cp
    R[..., 1, 2] = cf * st * sp - sf * cp
    R[..., 2, 0] = -st
    R[..., 2, 1] = sf * ct
    R[..., 2, 2] = cf * ct
    return R


def euler_angles(R: np.ndarray):
    """(phi, theta, psi) [rad] of body -> inertial direction cosines (3-2-1)."""
    theta = -np.arcsin(np.clip(R[..., 2, 0], -1.0, 1.0))
    phi = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    psi = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return phi, theta, psi


def air_angles(velocity_body: np.ndarray):
    """alpha = atan(w/u), beta = asin(v/V) [rad] of body-axis velocities (..., 3)."""
    V = np.sqrt(np.sum(velocity_body**2, axis=-1))
    return np.arctan2(velocity_body[..., 2], velocity_body[..., 0]), np.arcsin(velocity_body[..., 1] / V)


def _flight_pose(R, t, speed, rates) -> Pose:
    """Moment centre moving along inertial +x at ``speed``; body velocity from the attitude."""
    C = R.shape[0]
    v_in = np.zeros((C, 1, 3))
    v_in[:, 0, 0] = speed
    velocity = rotate_back(R, v_in)[:, 0]
    position = np.zeros((C, 3))
    position[:, 0] = speed * t
    return Pose(R, position, velocity, rates)


@dataclass(frozen=True)
class RollOscillation:
    """Sting pitched at theta = alpha0, roll phi = A sin(omega t) about body x."""

    alpha0: np.ndarray       # (C,) [rad]
    amplitude: float         # [rad]
    omega: float             # [rad/s]
    speed: float

    def displacement(self, t):
        return self.amplitude * np.sin(self.omega * t)

    def pose(self, t: float) -> Pose:
        C = len(self.alpha0)
        phi = np.full(C, self.amplitude * np.sin(self.omega * t))
        R = attitude_matrix(phi, self.alpha0, np.zeros(C))
        rates = np.zeros((C, 3))
        rates[:, 0] = self.amplitude * self.omega * np.cos(self.omega * t)
        return _flight_pose(R, t, self.speed, rates)


@dataclass(frozen=True)
class PitchOscillation:
    """Pitch theta = alpha0 + A sin(omega t) about the moment centre, level flight path."""

    alpha0: np.ndarray
    amplitude: float
    omega: float
    speed: float

    def displacement(self, t):
        return self.amplitude * np.sin(self.omega * t)

    def pose(self, t: float) -> Pose:
        C = len(self.alpha0)
        theta = self.alpha0 + self.amplitude * np.sin(self.omega * t)
        R = attitude_matrix(np.zeros(C), theta, np.zeros(C))
        rates = np.zeros((C, 3))
        rates[:, 1] = self.amplitude * self.omega * np.cos(self.omega * t)
        return _flight_pose(R, t, self.speed, rates)


@dataclass(frozen=True)
class FixedAttitude:
    """A fixed angle of attack and sideslip with steady body rates (static rig)."""

    alpha: np.ndarray        # (C,) [rad]
    beta: np.ndarray         # (C,) [rad]
    rates: np.ndarray        # (C, 3) [rad/s]
    speed: float

    def pose(self, t: float) -> Pose:
        R = attitude_matrix(np.zeros(len(self.alpha)), self.alpha, -self.beta)
        return _flight_pose(R, t, self.speed, self.rates)


@dataclass
class History:
    """Time histories collected by a driver, arrays (n_t, C, ...)."""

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
    loads: np.ndarray | None = None     # (n_t, C, 6) body-axis force and moment [force, force length]


class HistoryRecorder:
    """Collects a driver's per-step poses and `StepResult` fields into a `History`.

    ``append(pose, result)`` once per step, in time order; ``result=None``
    records the pose only (a step without aerodynamics).  ``finish(times)``
    stacks the lists into arrays of shape (n_t, C, ...).
    """

    def __init__(self):
        self.poses: list = []
        self._fields = {k: [] for k in ("gamma", "alpha", "cl", "stalled", "conv", "res", "it", "loads")}
        self._coefficients: dict[str, list] = {}

    def append(self, pose: Pose, result=None) -> None:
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
        for name, value in result.coefficients.items():
            self._coefficients.setdefault(name, []).append(value)

    def finish(self, times: np.ndarray) -> History:
        rec = self._fields
        return History(times, self.poses, {k: np.array(v) for k, v in self._coefficients.items()},
                       np.array(rec["gamma"]), np.array(rec["alpha"]), np.array(rec["cl"]),
                       np.array(rec["stalled"]), np.array(rec["conv"]), np.array(rec["res"]),
                       np.array(rec["it"]), np.array(rec["loads"]) if rec["loads"] else None)


def march(aero: Aerodynamics, rig, dt: float, n_steps: int, density: float, *, start: str = "steady",
          seed_steps: int = 0, seed_start: int = 0, progress=None) -> History:
    """Advance every case of a prescribed-motion rig through ``n_steps`` steps.

    Step 0 is the initial condition at t = 0: the steady flat-wake solution
    (``start="steady"``, paper Fig. 2) or an impulsive start with no wake.
    ``seed_steps`` steps from ``seed_start`` use the asymmetric guess.
    """
    pose = rig.pose(0.0)
    speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
    steady = start == "steady"
    wake = aero.initial_wake(pose, dt, steady)
    max_rows = aero.wake_rows(float(np.max(speed)), dt)
    prev = None
    recorder = HistoryRecorder()
    times = np.arange(n_steps + 1) * dt
    for k, t in enumerate(times):
        pose = rig.pose(t)
        speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
        seeded = seed_steps > 0 and seed_start <= k < seed_start + seed_steps
        ag, gg = aero.guess(prev, pose, speed, asymmetric=seeded)   # kinematic angles only if no prev
        res = aero.step(pose, wake, dt, ag, gg, steady=(k == 0 and steady), density=density)
        wake = aero.shed(wake, res, max_rows, steady=(k == 0 and steady))
        prev = res
        recorder.append(pose, res)
        if progress is not None:
            progress(k + 1, n_steps + 1)
    return recorder.finish(times)

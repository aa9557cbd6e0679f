"""Rigs: prescribed motions, the pose of every case against time.

A rig gives the pose of every case at any time (attitude, position, velocity
through the air, body rates): forced roll and pitch oscillations, a fixed
attitude (static sweeps, impulsive starts).  `tunnel.rigs.march.Prescribed` steps the
aerodynamics under one; free flight (`tunnel.flight.free_flight`) integrates the pose
instead of prescribing it.

Kinematics are exact (no small-angle shortcuts): the forced roll about the
inclined body x axis turns pitch into sideslip as sin(beta) = sin(theta)
sin(phi).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tunnel.frames import Pose, attitude_matrix, rotate_back


def flight_pose(R, t, speed, rates) -> Pose:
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

    alpha0: np.ndarray  # (C,) [rad]
    amplitude: float  # [rad]
    omega: float  # [rad/s]
    speed: float

    def displacement(self, t):
        return self.amplitude * np.sin(self.omega * t)

    def pose(self, t: float) -> Pose:
        C = len(self.alpha0)
        phi = np.full(C, self.amplitude * np.sin(self.omega * t))
        R = attitude_matrix(phi, self.alpha0, np.zeros(C))
        rates = np.zeros((C, 3))
        rates[:, 0] = self.amplitude * self.omega * np.cos(self.omega * t)
        return flight_pose(R, t, self.speed, rates)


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
        return flight_pose(R, t, self.speed, rates)


@dataclass(frozen=True)
class FixedAttitude:
    """A fixed angle of attack and sideslip with steady body rates (static rig)."""

    alpha: np.ndarray  # (C,) [rad]
    beta: np.ndarray  # (C,) [rad]
    rates: np.ndarray  # (C, 3) [rad/s]
    speed: float

    def pose(self, t: float) -> Pose:
        R = attitude_matrix(np.zeros(len(self.alpha)), self.alpha, -self.beta)
        return flight_pose(R, t, self.speed, self.rates)

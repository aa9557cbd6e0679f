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

from tunnel.aero import kernels
from tunnel.frames import Pose, attitude_matrix


def flight_pose(R, t, speed, rates) -> Pose:
    """Moment centre moving along inertial +x at ``speed``; body velocity from the attitude."""
    C = R.shape[0]
    v_in = np.zeros((C, 1, 3))
    v_in[:, 0, 0] = speed
    velocity = kernels.rotate_back(R, v_in)[:, 0]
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


def _compose(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A B for stacks (C, 3, 3), written out component by component (mirror-exact, no BLAS)."""
    out = np.empty(np.broadcast_shapes(A.shape, B.shape))
    for i in range(3):
        for j in range(3):
            out[..., i, j] = A[..., i, 0] * B[..., 0, j] + A[..., i, 1] * B[..., 1, j] + A[..., i, 2] * B[..., 2, j]
    return out


@dataclass(frozen=True)
class Coning:
    """Coning about the velocity vector (rotary balance): the model at fixed alpha, beta
    turns at the rate Omega about the free-stream direction through the moment centre.

    The moment centre moves along inertial +x at ``speed``; the attitude is
    R(t) = R_x(Omega t) R_0 with R_0 the static rig's attitude (theta = alpha, psi = -beta)
    and R_x a right-handed turn about inertial x, the direction of motion.  The body
    velocity and the body rates are then constant: v = V v_hat and
    (p, q, r) = Omega v_hat with v_hat = (cos a cos b, sin b, sin a cos b).  Omega > 0
    turns the model clockwise seen from behind, looking along the velocity: a right
    spin (p, r > 0 for 0 < alpha < 90 deg).
    """

    alpha: np.ndarray  # (C,) [rad]
    beta: np.ndarray  # (C,) [rad]
    omega: np.ndarray  # (C,) [rad/time]
    speed: float

    def pose(self, t: float) -> Pose:
        C = len(self.alpha)
        R0 = attitude_matrix(np.zeros(C), self.alpha, -self.beta)
        turn = self.omega * t
        c, s = np.cos(turn), np.sin(turn)
        Rx = np.zeros((C, 3, 3))
        Rx[:, 0, 0] = 1.0
        Rx[:, 1, 1], Rx[:, 1, 2] = c, -s
        Rx[:, 2, 1], Rx[:, 2, 2] = s, c
        vhat = R0[:, 0, :]  # R_0^T e_x: the direction of motion in body axes
        return flight_pose(_compose(Rx, R0), t, self.speed, self.omega[:, None] * vhat)

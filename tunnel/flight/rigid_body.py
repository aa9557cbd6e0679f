"""The rigid body of free flight: state vector, mass model, equations of motion, RK4.

Equations of motion (body axes x fwd, y right, z down; inertial axes x north,
y east, z down, the air at rest in them)::

    m (dv/dt + w x v) = F_aero + T e_x + m R^T g e_z
    I dw/dt + w x (I w) = M_aero                (about the CG = moment centre)
    dX/dt = R v,     dq/dt = 1/2 q (x) (0, w)   (unit quaternion, R body->inertial)

with m = weight / g (`tunnel.conventions.GRAVITY` of the specimen's unit
system) and I = [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]] (Etkin's Ixz =
integral of x z dm).  The inverse of I is written out so that a symmetric
motion keeps p = r = 0 exactly.  State x (13,): position X (0:3), quaternion
(3:7), body velocity (7:10), body rates (10:13).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tunnel.conventions import GRAVITY
from tunnel.frames import Pose, cross


def quaternion_from_euler(phi: float, theta: float, psi: float) -> np.ndarray:
    """Unit quaternion (q0, q1, q2, q3) of the 3-2-1 Euler angles [rad]."""
    cf, sf = math.cos(phi / 2), math.sin(phi / 2)
    ct, st = math.cos(theta / 2), math.sin(theta / 2)
    cp, sp = math.cos(psi / 2), math.sin(psi / 2)
    return np.array(
        [
            cf * ct * cp + sf * st * sp,
            sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp,
            cf * ct * sp - sf * st * cp,
        ]
    )


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Body -> inertial direction cosines (3, 3) of a unit quaternion, written out."""
    q0, q1, q2, q3 = q
    return np.array(
        [
            [1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
            [2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 - q0 * q1)],
            [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2)],
        ]
    )


@dataclass(frozen=True)
class MassModel:
    """Mass [mass] and inertia [mass length^2] about the CG, body axes; gravity [length/s^2]."""

    mass: float
    Ixx: float
    Iyy: float
    Izz: float
    Ixz: float
    gravity: float

    @classmethod
    def from_specimen(cls, specimen) -> MassModel:
        if specimen.mass is None:
            raise ValueError("mass: the specimen has no [mass] block (free flight needs weight and inertia)")
        g = GRAVITY[specimen.units]
        m = specimen.mass
        return cls(m.weight / g, m.Ixx, m.Iyy, m.Izz, m.Ixz, g)

    @property
    def weight(self) -> float:
        return self.mass * self.gravity

    def angular_acceleration(self, w: np.ndarray, moment: np.ndarray) -> np.ndarray:
        """dw/dt = I^-1 (M - w x I w), written out (exact zeros for symmetric motion)."""
        p, q, r = w
        Iw = np.array([self.Ixx * p - self.Ixz * r, self.Iyy * q, self.Izz * r - self.Ixz * p])
        L, M, N = moment - cross(w, Iw)
        D = self.Ixx * self.Izz - self.Ixz * self.Ixz
        return np.array([(self.Izz * L + self.Ixz * N) / D, M / self.Iyy, (self.Ixz * L + self.Ixx * N) / D])


#: Layout of the 13-element rigid-body state vector.
POS, VEL, QUAT, RATES = slice(0, 3), slice(3, 6), slice(6, 10), slice(10, 13)


def derivative(x: np.ndarray, force: np.ndarray, moment: np.ndarray, mass: MassModel) -> np.ndarray:
    """Time derivative of the state [X (inertial), v (body), quaternion, w (body)].

    ``force`` [force] and ``moment`` [force length] are body-axis totals
    other than gravity (aerodynamics plus thrust).
    """
    v, q, w = x[VEL], x[QUAT], x[RATES]
    R = quaternion_matrix(q)
    g_body = mass.gravity * R[2]  # R^T (0, 0, g)
    dX = np.array([R[i, 0] * v[0] + R[i, 1] * v[1] + R[i, 2] * v[2] for i in range(3)])
    dv = force / mass.mass + g_body - cross(w, v)
    q0, q1, q2, q3 = q
    p, qq, r = w
    dq = 0.5 * np.array(
        [-q1 * p - q2 * qq - q3 * r, q0 * p + q2 * r - q3 * qq, q0 * qq + q3 * p - q1 * r, q0 * r + q1 * qq - q2 * p]
    )
    dw = mass.angular_acceleration(w, moment)
    return np.concatenate([dX, dv, dq, dw])


def rk4(x: np.ndarray, dt: float, loads, mass: MassModel) -> np.ndarray:
    """One classical RK4 step; ``loads(s)`` gives (force, moment) at s in [0, 1] of the step.

    The quaternion is renormalised at the end of the step.
    """
    f0, m0 = loads(0.0)
    k1 = derivative(x, f0, m0, mass)
    fh, mh = loads(0.5)
    k2 = derivative(x + 0.5 * dt * k1, fh, mh, mass)
    k3 = derivative(x + 0.5 * dt * k2, fh, mh, mass)
    f1, m1 = loads(1.0)
    k4 = derivative(x + dt * k3, f1, m1, mass)
    out = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    out[QUAT] = out[QUAT] / math.sqrt(float(np.sum(out[QUAT] ** 2)))
    return out


def pose_of(x: np.ndarray) -> Pose:
    """A one-case `Pose` of the state vector."""
    return Pose(quaternion_matrix(x[QUAT])[None], x[POS][None].copy(), x[VEL][None].copy(), x[RATES][None].copy())


def initial_state(
    velocity: float,
    alpha: float,
    beta: float,
    theta: float,
    phi: float = 0.0,
    psi: float = 0.0,
    altitude: float = 0.0,
    rates=(0.0, 0.0, 0.0),
) -> np.ndarray:
    """State vector of a speed [velocity], air angles, attitude [rad], altitude [length], rates [rad/s]."""
    v = np.array(
        [
            velocity * math.cos(alpha) * math.cos(beta),
            velocity * math.sin(beta),
            velocity * math.sin(alpha) * math.cos(beta),
        ]
    )
    if beta == 0.0:
        v[1] = 0.0
    return np.concatenate([[0.0, 0.0, -altitude], v, quaternion_from_euler(phi, theta, psi), np.asarray(rates, float)])


def mechanical_energy(x: np.ndarray, mass: MassModel) -> float:
    """Kinetic (translation and rotation) plus potential energy [force length]."""
    v, w = x[VEL], x[RATES]
    Iw = np.array([mass.Ixx * w[0] - mass.Ixz * w[2], mass.Iyy * w[1], mass.Izz * w[2] - mass.Ixz * w[0]])
    return 0.5 * mass.mass * float(v @ v) + 0.5 * float(w @ Iw) + mass.weight * (-x[2])

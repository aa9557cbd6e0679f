"""Frames and poses: the rigid-body state of every case, and the rotations between axes.

Body axes: x forward, y right, z down, origin at the moment reference point.
Inertial axes: fixed in the air.  Everything is batched over a leading case
axis C.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cross product written out component by component (exactly mirror-equivariant)."""
    x = u[..., 1] * v[..., 2] - u[..., 2] * v[..., 1]
    y = u[..., 2] * v[..., 0] - u[..., 0] * v[..., 2]
    z = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    out = np.empty(x.shape + (3,), dtype=np.result_type(x, y, z))  # np.stack's result, assembled directly
    out[..., 0] = x
    out[..., 1] = y
    out[..., 2] = z
    return out


@dataclass(frozen=True)
class Pose:
    """Rigid-body state of every case at one instant.

    rotation : (C, 3, 3) body -> inertial direction cosines
    position : (C, 3) inertial position of the moment reference point [length]
    velocity : (C, 3) its velocity through the air, body axes [length/time]
    rates : (C, 3) body angular rates p, q, r [rad/time]
    """

    rotation: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    rates: np.ndarray


def rotate(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R v for R (C, 3, 3) and v (C, ..., 3), written out (no BLAS, mirror-exact)."""
    shape = (R.shape[0],) + (1,) * (v.ndim - 2)
    r = R.reshape(shape + (3, 3))
    parts = [r[..., i, 0] * v[..., 0] + r[..., i, 1] * v[..., 1] + r[..., i, 2] * v[..., 2] for i in range(3)]
    out = np.empty(parts[0].shape + (3,), dtype=np.result_type(*parts))  # np.stack's result, assembled directly
    for i in range(3):
        out[..., i] = parts[i]
    return out


def rotate_back(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R^T v, as `rotate`."""
    return rotate(np.swapaxes(R, -1, -2), v)


def inertial_points(pose: Pose, p_body: np.ndarray) -> np.ndarray:
    """Inertial positions (C, ..., 3) of body points ``p_body`` (..., 3) relative to the moment
    reference point."""
    n_cases = pose.rotation.shape[0]
    pts = np.broadcast_to(p_body, (n_cases,) + p_body.shape)
    extra = (1,) * (p_body.ndim - 1)
    return pose.position.reshape((n_cases,) + extra + (3,)) + rotate(pose.rotation, pts)


def point_velocity(pose: Pose, p_body: np.ndarray) -> np.ndarray:
    """Velocity (C, ..., 3) of body points ``p_body`` through the air, body axes: v + w x r."""
    n_cases = pose.rotation.shape[0]
    extra = (1,) * (p_body.ndim - 1)
    w = pose.rates.reshape((n_cases,) + extra + (3,))
    v = pose.velocity.reshape((n_cases,) + extra + (3,))
    return v + cross(np.broadcast_to(w, (n_cases,) + p_body.shape), np.broadcast_to(p_body, (n_cases,) + p_body.shape))


def attitude_matrix(phi, theta, psi) -> np.ndarray:
    """Body -> inertial direction cosines for Euler angles (3-2-1), shape (C, 3, 3).

    Written out so that phi = psi = 0 gives exact zeros off the x-z block
    (symmetric motion stays exactly symmetric).
    """
    given = (phi, theta, psi)
    if not all(type(x) is np.ndarray and x.dtype == np.float64 and x.ndim and x.shape == phi.shape for x in given):
        phi, theta, psi = (np.atleast_1d(np.asarray(x, dtype=float)) for x in given)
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


def speeds(pose: Pose) -> np.ndarray:
    """Speed (C,) of the moment reference point through the air."""
    return np.sqrt(np.sum(pose.velocity**2, axis=1))

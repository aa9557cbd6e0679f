"""The wake fixed in the air: its rows, the shedding line, and the rings they make.

The wake is a set of quadrilateral vortex rings ("parallelogram elements"),
one per panel per time step, fixed in inertial space once shed.  At step n
with shedding-line positions S(n):

- wake ring k = 0, 1, ...: front edge S(n) (k = 0) or the k-th stored row,
  rear edge the (k+1)-th stored row, circulation Gamma_j(n-1-k) (known);
- far-wake closure (default): the last retained ring continued to infinity
  along the flight path (a ring whose far edge lies 1000 spans away), which
  stands for the trailing vortices of the dropped part of the wake.

Shedding line: the trailing-edge points moved back by half a step of their
own motion through the air, S = TE - (dt/2) v_TE.  The vorticity shed during
a step then sits at the mid-point of the path the trailing edge covered in
that step, which makes the shed-wake convection second-order in dt; as
dt -> 0 the wake starts at the trailing edge (docs/theory.md).

Net vorticity: the trailing legs carry differences between neighbouring
panels and the spanwise segments differences in time (Kelvin).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from tunnel.frames import Pose, inertial_points, point_velocity, rotate, speeds

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.model import Model

#: The far edge of the closure ring, in reference spans behind its front edge.
CLOSURE_LENGTH_SPANS = 1000.0


@dataclass(frozen=True)
class WakeState:
    """The shed wake of every case, inertial axes.

    nodes : (C, R, n, 2, 3)   stored shedding-line rows, newest first
                              ([..., 0, :] behind head a, [..., 1, :] behind tail b)
    strength : (C, R, n)      circulation of the ring whose rear edge is that row
    closed : bool             the wake stands for an infinite one (closure applies)
    """

    nodes: np.ndarray
    strength: np.ndarray
    closed: bool


def wake_rows(model: Model, speed: float, dt: float) -> int:
    """Number of stored wake rows for the retained length at this speed and step."""
    if model.options.keep_whole_wake:
        return 10**9
    return max(1, math.ceil(model.options.wake_chords * model.reference_chord / (speed * dt) - 1e-9))


def flight_direction(pose: Pose, speed: np.ndarray) -> np.ndarray:
    """Unit vector (C, 3) of each case's motion through the air, inertial axes."""
    return -rotate(pose.rotation, pose.velocity[:, None, :])[:, 0] / speed[:, None]


def shedding_line(model: Model, pose: Pose, dt: float) -> np.ndarray:
    """S(n) = TE - (dt/2) v_TE, inertial, shape (C, n, 2, 3)."""
    te_in = inertial_points(pose, model.trailing_edge)
    v_te = rotate(pose.rotation, point_velocity(pose, model.trailing_edge))
    return te_in - 0.5 * dt * v_te


def wake_rings(
    model: Model, wake: WakeState, shed: np.ndarray, flight_dir: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Corners (C, R(+1), n, 4, 3) and strengths of the shed rings (and the closure)."""
    nodes = wake.nodes
    n_rows = nodes.shape[1]
    corners, strength = [], []
    if n_rows:
        front = np.concatenate([shed[:, None], nodes[:, :-1]], axis=1)
        corners.append(np.stack([front[..., 0, :], front[..., 1, :], nodes[..., 1, :], nodes[..., 0, :]], axis=3))
        strength.append(wake.strength)
    if wake.closed and model.options.far_wake == "closure":
        last = nodes[:, -1] if n_rows else shed
        far = CLOSURE_LENGTH_SPANS * model.reference_span * flight_dir[:, None, None, :]
        corners.append(
            np.stack(
                [last[..., 0, :], last[..., 1, :], last[..., 1, :] + far[:, :, 0], last[..., 0, :] + far[:, :, 0]],
                axis=2,
            )[:, None]
        )
        strength.append((wake.strength[:, -1] if n_rows else np.zeros(shed.shape[:2]))[:, None])
    if not corners:
        n_cases, n = shed.shape[:2]
        return np.zeros((n_cases, 0, n, 4, 3)), np.zeros((n_cases, 0, n))
    return np.concatenate(corners, axis=1), np.concatenate(strength, axis=1)


def initial_wake(model: Model, pose: Pose, dt: float, steady: bool, rows: int | None = None) -> WakeState:
    """Flat wake along the flight path behind every panel (steady), or none (impulsive).
    ``rows``: its first rows only (None: the retained length, `wake_rows`)."""
    C = pose.rotation.shape[0]
    n = model.lattice.n_panels
    if not steady:
        return WakeState(np.zeros((C, 0, n, 2, 3)), np.zeros((C, 0, n)), False)
    speed = speeds(pose)
    n_rows = wake_rows(model, float(np.max(speed)), dt)
    if model.options.keep_whole_wake:
        n_rows = max(1, math.ceil(model.options.wake_chords * model.reference_chord / (float(np.max(speed)) * dt)))
    if rows is not None:
        n_rows = min(n_rows, rows)
    shed = shedding_line(model, pose, dt)
    flight_dir = flight_direction(pose, speed)
    k = np.arange(1, n_rows + 1, dtype=float)
    offs = (k[None, :] * (speed * dt)[:, None])[:, :, None, None, None] * flight_dir[:, None, None, None, :]
    nodes = shed[:, None] + offs
    return WakeState(nodes, np.zeros((C, n_rows, n)), True)


def steady_wake(model: Model, pose: Pose, dt: float) -> WakeState:
    """The flat wake of a steady solve (static rigs, trim, derivatives).

    With the far-wake closure one row stands for all of them (in a steady
    wake every ring has the same circulation, so their shared edges cancel),
    and only that row is built (the first of the retained length's, the same
    numbers); truncated, the wake spans the retained length.
    """
    return initial_wake(model, pose, dt, True, rows=1 if model.options.far_wake == "closure" else None)


def shed(wake: WakeState, circulation: np.ndarray, shedding: np.ndarray, max_rows: int, steady: bool) -> WakeState:
    """The wake after a step: the newest row (at the step's shedding line, with the step's
    circulation) added, and the oldest beyond ``max_rows`` dropped.  ``steady``: the
    step was a flat-wake steady solve, so every stored ring takes its circulation."""
    gamma = circulation
    if steady:
        strength = np.broadcast_to(gamma[:, None], wake.strength.shape).copy()
        wake = replace(wake, strength=strength)
    nodes = np.concatenate([shedding[:, None], wake.nodes], axis=1)
    strength = np.concatenate([gamma[:, None], wake.strength], axis=1)
    closed = wake.closed
    if nodes.shape[1] > max_rows:
        nodes, strength, closed = nodes[:, :max_rows], strength[:, :max_rows], True
    return WakeState(nodes, strength, closed)

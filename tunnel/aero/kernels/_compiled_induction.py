"""Compiled (numba) vortex-ring induction: the segment law of `tunnel.aero.induction`, bit for bit
(`tunnel.aero.kernels._compiled`)."""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

# numba's own thread pool rather than GNU OpenMP: OpenMP does not survive a
# fork, and the batch runner's local workers are forked processes
numba.config.THREADING_LAYER = "workqueue"

from tunnel.aero.induction import ON_LINE_SIN2

# ---------------------------------------------------------------------------- induction
# The same operations, in the same order and association, as
# `tunnel.aero.induction.segment_velocity` / `ring_velocity`, so the values are the
# bits numpy computes; the corner differences, norms and r/|r| are computed
# once per ring corner and shared by the two segments meeting there.

FOUR_PI = 4.0 * math.pi


@njit(cache=True, error_model="numpy")
def _corner(px, py, pz, c, j, k):
    ax = px - c[j, k, 0]
    ay = py - c[j, k, 1]
    az = pz - c[j, k, 2]
    nk = max(math.sqrt(ax * ax + ay * ay + az * az), 1e-300)
    return ax, ay, az, ax / nk, ay / nk, az / nk


@njit(cache=True, error_model="numpy")
def segment(r1x, r1y, r1z, u1x, u1y, u1z, r2x, r2y, r2z, u2x, u2y, u2z, rc2):
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    r0x = r1x - r2x
    r0y = r1y - r2y
    r0z = r1z - r2z
    dot = r0x * (u1x - u2x) + r0y * (u1y - u2y) + r0z * (u1z - u2z)
    r0sq = r0x * r0x + r0y * r0y + r0z * r0z
    csq = cx * cx + cy * cy + cz * cz
    f = dot / (FOUR_PI * (csq + rc2 * r0sq) + 1e-300)
    # on the segment's line: nothing induced (`tunnel.aero.induction.ON_LINE_SIN2`)
    on = csq <= ON_LINE_SIN2 * ((r1x * r1x + r1y * r1y + r1z * r1z) * (r2x * r2x + r2y * r2y + r2z * r2z))
    return (0.0 if on else cx * f), (0.0 if on else cy * f), (0.0 if on else cz * f)


@njit(cache=True, error_model="numpy")
def _ring(px, py, pz, c, j, rc):
    """Unit ring velocity of ring c[j] (4, 3) at p: (v01 + v23) + (v12 + v30)."""
    a0x, a0y, a0z, u0x, u0y, u0z = _corner(px, py, pz, c, j, 0)
    a1x, a1y, a1z, u1x, u1y, u1z = _corner(px, py, pz, c, j, 1)
    a2x, a2y, a2z, u2x, u2y, u2z = _corner(px, py, pz, c, j, 2)
    a3x, a3y, a3z, u3x, u3y, u3z = _corner(px, py, pz, c, j, 3)
    rc2 = rc * rc
    x01, y01, z01 = segment(a0x, a0y, a0z, u0x, u0y, u0z, a1x, a1y, a1z, u1x, u1y, u1z, rc2)
    x12, y12, z12 = segment(a1x, a1y, a1z, u1x, u1y, u1z, a2x, a2y, a2z, u2x, u2y, u2z, rc2)
    x23, y23, z23 = segment(a2x, a2y, a2z, u2x, u2y, u2z, a3x, a3y, a3z, u3x, u3y, u3z, rc2)
    x30, y30, z30 = segment(a3x, a3y, a3z, u3x, u3y, u3z, a0x, a0y, a0z, u0x, u0y, u0z, rc2)
    return (x01 + x23) + (x12 + x30), (y01 + y23) + (y12 + y30), (z01 + z23) + (z12 + z30)


@njit(cache=True, parallel=True)
def ring_field(points, corners, core):
    """Unit-strength ring velocities: points (C, P, 3), corners (C, R, 4, 3), core (R,) -> (C, P, R, 3).

    Parallel over cases x points, each writing its own output row (deterministic)."""
    C, P = points.shape[0], points.shape[1]
    R = corners.shape[1]
    out = np.empty((C, P, R, 3))
    for cp in prange(C * P):
        ci = cp // P
        pi = cp - ci * P
        c = corners[ci]
        if True:
            px = points[ci, pi, 0]
            py = points[ci, pi, 1]
            pz = points[ci, pi, 2]
            for j in range(R):
                vx, vy, vz = _ring(px, py, pz, c, j, core[j])
                out[ci, pi, j, 0] = vx
                out[ci, pi, j, 1] = vy
                out[ci, pi, j, 2] = vz
    return out


@njit(cache=True, parallel=True)
def wake_velocity_sum(points, corners, strength, core, pairs, singles):
    """Velocity of rings with known strengths at points, summed as `Aerodynamics.wake_velocity`:
    per row the mirror pairs first, ``w[left] + w[right]``, the pair sums in
    pair order, then the other panels in order; rows accumulated in order.

    points (C, P, 3), corners (C, K, n, 4, 3), strength (C, K, n), core (n,) -> (C, P, 3).
    """
    C, P = points.shape[0], points.shape[1]
    K, n = corners.shape[1], corners.shape[2]
    n_pairs = pairs.shape[0]
    m = singles.shape[0]
    out = np.empty((C, P, 3))
    for cp in prange(C * P):  # every (case, point) owns its sums: deterministic
        ci = cp // P
        pi = cp - ci * P
        w = np.empty((n, 3))
        if True:
            px = points[ci, pi, 0]
            py = points[ci, pi, 1]
            pz = points[ci, pi, 2]
            tx = 0.0
            ty = 0.0
            tz = 0.0
            for k in range(K):
                c = corners[ci, k]
                for j in range(n):
                    vx, vy, vz = _ring(px, py, pz, c, j, core[j])
                    g = strength[ci, k, j]
                    w[j, 0] = vx * g
                    w[j, 1] = vy * g
                    w[j, 2] = vz * g
                # pairs first, the pair sums in order, then the others in order, each
                # sum starting from its first term: numpy's order (its pairwise summation
                # is sequential below 8 terms), so the same bits for up to 8 pairs
                rx = 0.0
                ry = 0.0
                rz = 0.0
                if n_pairs:
                    rx = w[pairs[0, 0], 0] + w[pairs[0, 1], 0]
                    ry = w[pairs[0, 0], 1] + w[pairs[0, 1], 1]
                    rz = w[pairs[0, 0], 2] + w[pairs[0, 1], 2]
                    for q in range(1, n_pairs):
                        lq = pairs[q, 0]
                        rq = pairs[q, 1]
                        rx = rx + (w[lq, 0] + w[rq, 0])
                        ry = ry + (w[lq, 1] + w[rq, 1])
                        rz = rz + (w[lq, 2] + w[rq, 2])
                if m:
                    qx = w[singles[0], 0]
                    qy = w[singles[0], 1]
                    qz = w[singles[0], 2]
                    for q in range(1, m):
                        sq = singles[q]
                        qx = qx + w[sq, 0]
                        qy = qy + w[sq, 1]
                        qz = qz + w[sq, 2]
                    rx = rx + qx
                    ry = ry + qy
                    rz = rz + qz
                tx = tx + rx
                ty = ty + ry
                tz = tz + rz
            out[ci, pi, 0] = tx
            out[ci, pi, 1] = ty
            out[ci, pi, 2] = tz
    return out

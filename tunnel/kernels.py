"""Compiled induction kernels (numba), bit-identical to the numpy path.

Two functions, the hot path of `tunnel.stepping.Aerodynamics`:

``ring_field(points (C, P, 3), corners (C, R, 4, 3), core (R,)) -> (C, P, R, 3)``
    Unit-strength ring velocities, equal to `tunnel.induction.ring_velocity`.
``wake_velocity_sum(points (C, P, 3), corners (C, K, n, 4, 3), strength (C, K, n),
core (n,), pairs (n_pairs, 2), singles (m,)) -> (C, P, 3)``
    Velocity of the known wake, equal to what `Aerodynamics.wake_velocity`
    computes, in the same summation order: per ring (v01 + v23) + (v12 + v30)
    times its strength; per row the mirror pairs first, ``w[left] + w[right]``,
    those pair sums accumulated in pair order, then the singles accumulated in
    order and added; rows accumulated in order onto zero.

Bit-identity with numpy: every floating-point operation of
`tunnel.induction.segment_velocity` is repeated in the same order and
association, compiled with ``fastmath=False`` (no reassociation, no fused
multiply-add contraction).  The corner differences ``p - c_k``, their norms
and ``r/|r|`` are computed once per ring corner and shared by the two
segments meeting there; the values are the same bits numpy computes twice.
Hence the mirror symmetry (a point and its mirror image, mirrored rings and
strengths, give bitwise mirrored results) carries over.

Parallelism: ``prange`` over the flattened cases x points; every (case,
point) owns its output and its private sums, so the result does not depend
on the number of threads or on scheduling (deterministic).

numba is optional (the ``fast`` extra).  ``AVAILABLE`` tells whether it can be
imported; it is imported, and the kernels compiled (or loaded from the
on-disk cache), only at the first call.  Without numba both functions run
the numpy path (`tunnel.induction`) with the same results.
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np

from tunnel.induction import FOUR_PI, mirror_sum, ring_velocity

#: numba importable (checked without importing it).
AVAILABLE: bool = importlib.util.find_spec("numba") is not None

_compiled = None


def _build():
    """Import numba and define the compiled kernels (once)."""
    global _compiled
    if _compiled is not None:
        return _compiled
    import numba
    from numba import njit, prange

    four_pi = FOUR_PI

    @njit(cache=True, fastmath=False)
    def _corner(px, py, pz, c, j, k):
        ax = px - c[j, k, 0]
        ay = py - c[j, k, 1]
        az = pz - c[j, k, 2]
        nk = math.sqrt(ax * ax + ay * ay + az * az)
        nk = max(nk, 1e-300)
        return ax, ay, az, ax / nk, ay / nk, az / nk

    @njit(cache=True, fastmath=False)
    def _segment(r1x, r1y, r1z, u1x, u1y, u1z, r2x, r2y, r2z, u2x, u2y, u2z, rc2):
        cx = r1y * r2z - r1z * r2y
        cy = r1z * r2x - r1x * r2z
        cz = r1x * r2y - r1y * r2x
        r0x = r1x - r2x
        r0y = r1y - r2y
        r0z = r1z - r2z
        dot = r0x * (u1x - u2x) + r0y * (u1y - u2y) + r0z * (u1z - u2z)
        r0sq = r0x * r0x + r0y * r0y + r0z * r0z
        den = four_pi * ((cx * cx + cy * cy + cz * cz) + rc2 * r0sq) + 1e-300
        f = dot / den
        return cx * f, cy * f, cz * f

    @njit(cache=True, fastmath=False)
    def _ring(px, py, pz, c, j, rc):
        """Unit ring velocity of ring c[j] (4, 3) at p: (v01 + v23) + (v12 + v30)."""
        a0x, a0y, a0z, u0x, u0y, u0z = _corner(px, py, pz, c, j, 0)
        a1x, a1y, a1z, u1x, u1y, u1z = _corner(px, py, pz, c, j, 1)
        a2x, a2y, a2z, u2x, u2y, u2z = _corner(px, py, pz, c, j, 2)
        a3x, a3y, a3z, u3x, u3y, u3z = _corner(px, py, pz, c, j, 3)
        rc2 = rc * rc
        x01, y01, z01 = _segment(a0x, a0y, a0z, u0x, u0y, u0z, a1x, a1y, a1z, u1x, u1y, u1z, rc2)
        x12, y12, z12 = _segment(a1x, a1y, a1z, u1x, u1y, u1z, a2x, a2y, a2z, u2x, u2y, u2z, rc2)
        x23, y23, z23 = _segment(a2x, a2y, a2z, u2x, u2y, u2z, a3x, a3y, a3z, u3x, u3y, u3z, rc2)
        x30, y30, z30 = _segment(a3x, a3y, a3z, u3x, u3y, u3z, a0x, a0y, a0z, u0x, u0y, u0z, rc2)
        return (x01 + x23) + (x12 + x30), (y01 + y23) + (y12 + y30), (z01 + z23) + (z12 + z30)

    @njit(cache=True, fastmath=False)
    def _point(points, cp, P):
        """Case, point index and coordinates of flattened point ``cp`` of points (C, P, 3)."""
        ci = cp // P
        pi = cp - ci * P
        return ci, pi, points[ci, pi, 0], points[ci, pi, 1], points[ci, pi, 2]

    @njit(cache=True, fastmath=False, parallel=True)
    def ring_field_nb(points, corners, core):
        C, P = points.shape[0], points.shape[1]
        R = corners.shape[1]
        out = np.empty((C, P, R, 3))
        for cp in prange(C * P):
            ci, pi, px, py, pz = _point(points, cp, P)
            c = corners[ci]
            for j in range(R):
                vx, vy, vz = _ring(px, py, pz, c, j, core[j])
                out[ci, pi, j, 0] = vx
                out[ci, pi, j, 1] = vy
                out[ci, pi, j, 2] = vz
        return out

    @njit(cache=True, fastmath=False, parallel=True)
    def wake_velocity_sum_nb(points, corners, strength, core, pairs, singles):
        C, P = points.shape[0], points.shape[1]
        K, n = corners.shape[1], corners.shape[2]
        n_pairs = pairs.shape[0]
        m = singles.shape[0]
        out = np.empty((C, P, 3))
        for cp in prange(C * P):
            ci, pi, px, py, pz = _point(points, cp, P)
            w = np.empty((n, 3))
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
                # pairs first, then pair sums in order (numpy's sum starts from the first term)
                if n_pairs:
                    l0 = pairs[0, 0]
                    r0 = pairs[0, 1]
                    rx = w[l0, 0] + w[r0, 0]
                    ry = w[l0, 1] + w[r0, 1]
                    rz = w[l0, 2] + w[r0, 2]
                    for q in range(1, n_pairs):
                        lq = pairs[q, 0]
                        rq = pairs[q, 1]
                        rx = rx + (w[lq, 0] + w[rq, 0])
                        ry = ry + (w[lq, 1] + w[rq, 1])
                        rz = rz + (w[lq, 2] + w[rq, 2])
                else:
                    rx = 0.0
                    ry = 0.0
                    rz = 0.0
                if m:
                    s0 = singles[0]
                    qx = w[s0, 0]
                    qy = w[s0, 1]
                    qz = w[s0, 2]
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

    _compiled = (numba, ring_field_nb, wake_velocity_sum_nb)
    return _compiled


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def _i64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.int64)


# ---------------------------------------------------------------------------- numpy reference path


def ring_field_numpy(points, corners, core) -> np.ndarray:
    """The numpy path of `ring_field` (`tunnel.induction.ring_velocity`)."""
    return ring_velocity(np.asarray(points, float), np.asarray(corners, float), np.asarray(core, float))


def wake_velocity_sum_numpy(points, corners, strength, core, pairs, singles, chunk_rows: int = 64) -> np.ndarray:
    """The numpy path of `wake_velocity_sum` (what `Aerodynamics.wake_velocity` does)."""
    points = np.asarray(points, float)
    corners = np.asarray(corners, float)
    C, P = points.shape[:2]
    K, n = corners.shape[1:3]
    core = np.asarray(core, float)
    pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
    singles = np.asarray(singles, dtype=int)
    total = np.zeros((C, P, 3))
    for k0 in range(0, K, chunk_rows):
        sub = corners[:, k0:k0 + chunk_rows]
        r = sub.shape[1]
        rc = np.broadcast_to(core, (r, n)).reshape(r * n)
        v = ring_velocity(points, sub.reshape(C, r * n, 4, 3), rc).reshape(C, P, r, n, 3)
        w = v * strength[:, None, k0:k0 + chunk_rows, :, None]
        per_row = mirror_sum(w, 3, pairs, singles)
        for i in range(r):
            total = total + per_row[:, :, i]
    return total


# ---------------------------------------------------------------------------- public API


def ring_field(points, corners, core) -> np.ndarray:
    """Unit-strength velocities of rings at points.

    Parameters
    ----------
    points : ndarray, shape (C, P, 3)
        Field points per case [length].
    corners : ndarray, shape (C, R, 4, 3)
        Ring corners c0..c3 [length], circulation right-handed about c0->c1->c2->c3.
    core : ndarray, shape (R,)
        Core radius of each ring [length].

    Returns
    -------
    ndarray, shape (C, P, R, 3)
        Induced velocity per unit circulation [1/length]; bitwise equal to
        ``tunnel.induction.ring_velocity(points, corners, core)``.
    """
    if not AVAILABLE:
        return ring_field_numpy(points, corners, core)
    _, f, _ = _build()
    corners = _f64(corners)
    core = _f64(np.broadcast_to(np.asarray(core, float), corners.shape[1:2]))
    return f(_f64(points), corners, core)


def wake_velocity_sum(points, corners, strength, core, pairs, singles) -> np.ndarray:
    """Velocity induced at points by wake rings of known strength.

    Parameters
    ----------
    points : ndarray, shape (C, P, 3)
        Field points per case [length].
    corners : ndarray, shape (C, K, n, 4, 3)
        Ring corners, K rows of n rings [length].
    strength : ndarray, shape (C, K, n)
        Ring circulations [length^2/time].
    core : ndarray, shape (n,)
        Core radius of the rings of each panel [length].
    pairs : ndarray, shape (n_pairs, 2) int
        (left, right) mirror pairs of panels, summed first.
    singles : ndarray, shape (m,) int
        Remaining panels, summed after the pairs.

    Returns
    -------
    ndarray, shape (C, P, 3)
        Induced velocity [length/time], bitwise equal to the numpy path
        (`wake_velocity_sum_numpy`, i.e. `Aerodynamics.wake_velocity`).
    """
    if not AVAILABLE:
        return wake_velocity_sum_numpy(points, corners, strength, core, pairs, singles)
    _, _, f = _build()
    corners = _f64(corners)
    core = _f64(np.broadcast_to(np.asarray(core, float), corners.shape[2:3]))
    return f(_f64(points), corners, _f64(strength), core, _i64(np.asarray(pairs).reshape(-1, 2)),
             _i64(singles))


def warm_up() -> float:
    """Compile (or load from cache) both kernels on a tiny problem; returns seconds taken."""
    import time

    t0 = time.perf_counter()
    if AVAILABLE:
        pts = np.zeros((1, 1, 3))
        cor = np.ones((1, 1, 2, 4, 3)) * np.arange(4)[None, None, None, :, None]
        ring_field(pts, cor[:, 0], np.ones(2))
        wake_velocity_sum(pts, cor, np.ones((1, 1, 2)), np.ones(2), np.array([[0, 1]]), np.zeros(0, int))
    return time.perf_counter() - t0

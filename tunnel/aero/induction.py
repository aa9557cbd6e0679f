"""Biot-Savart induction of straight vortex segments and closed vortex rings.

Regularised kernel (Scully / Vatistas n = 1 core): for a segment from ``s``
to ``e`` with unit circulation, at a field point ``p``, with r1 = p - s,
r2 = p - e, r0 = e - s,

    v = (r1 x r2) / (4 pi (|r1 x r2|^2 + rc^2 |r0|^2)) * r0 . (r1/|r1| - r2/|r2|)

which is the classical singular law with 1/h^2 replaced by 1/(h^2 + rc^2)
(h the distance from the segment's line, rc the core radius): solid-body-like
inside the core, exact outside it (Katz & Plotkin, *Low-Speed Aerodynamics*,
2nd ed., eq. 10.115; Vatistas et al. 1991 with n = 1).  A point on the
segment's line (`ON_LINE_SIN2`) gets exactly zero, whatever the core: a
segment never induces on a point lying on itself or on its extension, so the
result does not hang on round-off when the core vanishes.

Circulation is positive right-handed about s -> e.  The expression is written
so that swapping s and e negates it bit for bit, and reflecting every point
about the x-z plane reflects the result bit for bit; together with the
pair-first summation of `mirror_sum` this keeps the arithmetic exactly
mirror-symmetric.

A ring is a closed quadrilateral of four corners c0 -> c1 -> c2 -> c3 -> c0
carrying one circulation; its four segment velocities are summed as
(v01 + v23) + (v12 + v30), the order that keeps a mirrored ring (corners
relabelled in reverse) bit-for-bit mirrored.
"""

from __future__ import annotations

import numpy as np

FOUR_PI = 4.0 * np.pi

#: A point lies on a segment's line when the sine of the angle between its
#: directions to the two ends is below 1e-8 (the test compares squares:
#: |r1 x r2|^2 <= 1e-16 |r1|^2 |r2|^2).  There the segment induces nothing:
#: exactly, for the singular law on the line outside the segment; as the
#: principal value on the segment itself; and in the limit of any core.  The
#: threshold sits far above round-off (a point computed on the line lands
#: within about 1e-15 |x| / |r0| of it in sine, |x| its coordinates' size,
#: 1e-11 for a point 10 km from the origin on a 1 ft panel) and far below any
#: physical distance (at mid-segment it is 2.5e-9 of the segment's length).
ON_LINE_SIN2 = 1e-16


def segment_velocity(
    points: np.ndarray, starts: np.ndarray, ends: np.ndarray, core_radius: np.ndarray | float
) -> np.ndarray:
    """Velocity induced per unit circulation by straight vortex segments.

    Parameters
    ----------
    points : ndarray, shape (..., 3)
        Field points [length]; broadcast against the segments.
    starts, ends : ndarray, shape (..., 3)
        Segment end points [length]; circulation right-handed about start->end.
    core_radius : float or ndarray broadcastable to the result's leading shape
        Core radius rc [length]; 0 gives the singular law.

    Returns
    -------
    ndarray, shape broadcast(points, starts, ends)
        Induced velocity per unit circulation [1/length], same axes as input.
    """
    r1x, r1y, r1z = (points[..., k] - starts[..., k] for k in range(3))
    r2x, r2y, r2z = (points[..., k] - ends[..., k] for k in range(3))
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    r1sq = r1x * r1x + r1y * r1y + r1z * r1z
    r2sq = r2x * r2x + r2y * r2y + r2z * r2z
    n1 = np.maximum(np.sqrt(r1sq), 1e-300)
    n2 = np.maximum(np.sqrt(r2sq), 1e-300)
    # r0 = r1 - r2 written symmetrically so that swapping ends only flips signs
    r0x, r0y, r0z = r1x - r2x, r1y - r2y, r1z - r2z
    dot = r0x * (r1x / n1 - r2x / n2) + r0y * (r1y / n1 - r2y / n2) + r0z * (r1z / n1 - r2z / n2)
    r0sq = r0x * r0x + r0y * r0y + r0z * r0z
    csq = cx * cx + cy * cy + cz * cz
    den = FOUR_PI * (csq + core_radius * core_radius * r0sq) + 1e-300
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        f = dot / den
        on_line = csq <= ON_LINE_SIN2 * (r1sq * r2sq)
        out = np.stack(
            [np.where(on_line, 0.0, cx * f), np.where(on_line, 0.0, cy * f), np.where(on_line, 0.0, cz * f)], axis=-1
        )
    return out


def ring_velocity(points: np.ndarray, corners: np.ndarray, core_radius: np.ndarray | float) -> np.ndarray:
    """Velocity induced per unit circulation by closed quadrilateral rings.

    Parameters
    ----------
    points : ndarray, shape (..., n_points, 3)
        Field points [length].
    corners : ndarray, shape (..., n_rings, 4, 3)
        Ring corners c0..c3 [length]; circulation right-handed about
        c0 -> c1 -> c2 -> c3 -> c0.
    core_radius : float or ndarray, shape (..., n_rings)
        Core radius of each ring's segments [length].

    Returns
    -------
    ndarray, shape (..., n_points, n_rings, 3)
        Induced velocity per unit circulation [1/length].
    """
    p = points[..., :, None, :]
    c = corners[..., None, :, :, :]
    rc = np.asarray(core_radius, dtype=float)
    rc = rc[..., None, :] if rc.ndim else rc
    v01 = segment_velocity(p, c[..., 0, :], c[..., 1, :], rc)
    v12 = segment_velocity(p, c[..., 1, :], c[..., 2, :], rc)
    v23 = segment_velocity(p, c[..., 2, :], c[..., 3, :], rc)
    v30 = segment_velocity(p, c[..., 3, :], c[..., 0, :], rc)
    return (v01 + v23) + (v12 + v30)


def mirror_sum(values: np.ndarray, axis: int, pairs: np.ndarray, singles: np.ndarray) -> np.ndarray:
    """Sum over a panel axis in an order that keeps mirror images exact.

    Mirror pairs are added first, ``values[left] + values[right]`` (a
    commutative, hence mirror-exact, operation), then the pair sums and the
    remaining panels are summed in one fixed order.  Evaluated at a point and
    at its mirror image with mirrored circulations, the two results are exact
    mirror images, which a plain sum (or a BLAS product) does not guarantee.

    Parameters
    ----------
    values : ndarray
        Contributions, with the panel axis at ``axis``.
    pairs : ndarray, shape (n_pairs, 2) int
        (left, right) panel indices of mirror pairs.
    singles : ndarray, shape (m,) int
        Panels in the mirror plane or without a mirror image.
    """
    axis = axis % values.ndim
    paired = values.take(pairs[:, 0], axis=axis) + values.take(pairs[:, 1], axis=axis)
    out = paired.sum(axis=axis)
    if len(singles):
        out = out + values.take(singles, axis=axis).sum(axis=axis)
    return out

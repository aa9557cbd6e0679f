"""Compiled (numba) step: the step's geometry, the section evaluation and the step's induction
(geometry and both induction sums in one call, `step_induction`; `tunnel.aero.kernels._compiled`)."""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit

# numba's own thread pool rather than GNU OpenMP: OpenMP does not survive a
# fork, and the batch runner's local workers are forked processes
numba.config.THREADING_LAYER = "workqueue"

from tunnel.aero.kernels._compiled_induction import segment
from tunnel.aero.kernels._compiled_lift import kirchhoff_at, section_at

# ---------------------------------------------------------------------------- step geometry and sections
# The same elementwise operations, in the same order, as the numpy helpers of
# `tunnel.stepping` (`rotate`, `_inertial`, `_point_velocity`,
# `shedding_line`, `bound_rings`) and `SectionSet.evaluate`: the same bits.


@njit(cache=True)
def _case_points(c, R, X, v, w, pts, te, h, points_in, kin, shed):
    """Inertial points, kinematic velocities (body axes) and shedding line of case c."""
    P = pts.shape[0]
    n = te.shape[0]
    r = R[c]
    for p in range(P):
        p0, p1, p2 = pts[p, 0], pts[p, 1], pts[p, 2]
        for i in range(3):
            points_in[c, p, i] = X[c, i] + (r[i, 0] * p0 + r[i, 1] * p1 + r[i, 2] * p2)
        kin[c, p, 0] = -(v[c, 0] + (w[c, 1] * p2 - w[c, 2] * p1))
        kin[c, p, 1] = -(v[c, 1] + (w[c, 2] * p0 - w[c, 0] * p2))
        kin[c, p, 2] = -(v[c, 2] + (w[c, 0] * p1 - w[c, 1] * p0))
    for j in range(n):
        for s in range(2):
            t0, t1, t2 = te[j, s, 0], te[j, s, 1], te[j, s, 2]
            u0 = v[c, 0] + (w[c, 1] * t2 - w[c, 2] * t1)
            u1 = v[c, 1] + (w[c, 2] * t0 - w[c, 0] * t2)
            u2 = v[c, 2] + (w[c, 0] * t1 - w[c, 1] * t0)
            for i in range(3):
                tin = X[c, i] + (r[i, 0] * t0 + r[i, 1] * t1 + r[i, 2] * t2)
                vin = r[i, 0] * u0 + r[i, 1] * u1 + r[i, 2] * u2
                shed[c, j, s, i] = tin - h * vin


@njit(cache=True)
def step_geometry(R, X, v, w, pts, te, a, b, dt):
    """Inertial points, kinematic air velocity (body), shedding line and bound rings of every case.

    R (C, 3, 3) body -> inertial; X, v, w (C, 3); pts (P, 3), te (n, 2, 3), a, b (n, 3)
    body points relative to the moment centre; dt [s].
    Returns points_in (C, P, 3), kin (C, P, 3), shed (C, n, 2, 3), bound (C, 2, n, 4, 3)
    (the chord ring a b TE_b TE_a and the near-wake ring TE_a TE_b S_b S_a).
    """
    C = R.shape[0]
    P = pts.shape[0]
    n = a.shape[0]
    points_in = np.empty((C, P, 3))
    kin = np.empty((C, P, 3))
    shed = np.empty((C, n, 2, 3))
    bound = np.empty((C, 2, n, 4, 3))
    h = 0.5 * dt
    for c in range(C):
        _case_points(c, R, X, v, w, pts, te, h, points_in, kin, shed)
        r = R[c]
        for j in range(n):
            for i in range(3):
                ta = X[c, i] + (r[i, 0] * te[j, 0, 0] + r[i, 1] * te[j, 0, 1] + r[i, 2] * te[j, 0, 2])
                tb = X[c, i] + (r[i, 0] * te[j, 1, 0] + r[i, 1] * te[j, 1, 1] + r[i, 2] * te[j, 1, 2])
                bound[c, 0, j, 0, i] = X[c, i] + (r[i, 0] * a[j, 0] + r[i, 1] * a[j, 1] + r[i, 2] * a[j, 2])
                bound[c, 0, j, 1, i] = X[c, i] + (r[i, 0] * b[j, 0] + r[i, 1] * b[j, 1] + r[i, 2] * b[j, 2])
                bound[c, 0, j, 2, i] = tb
                bound[c, 0, j, 3, i] = ta
                bound[c, 1, j, 0, i] = ta
                bound[c, 1, j, 1, i] = tb
                bound[c, 1, j, 2, i] = shed[c, j, 1, i]
                bound[c, 1, j, 3, i] = shed[c, j, 0, i]
    return points_in, kin, shed, bound


@njit(cache=True)
def rotate_back(R, vec):
    """R^T v for R (C, 3, 3) and vec (C, M, 3) (as `tunnel.stepping.rotate_back`)."""
    C, M = vec.shape[0], vec.shape[1]
    out = np.empty((C, M, 3))
    for c in range(C):
        r = R[c]
        for m in range(M):
            v0, v1, v2 = vec[c, m, 0], vec[c, m, 1], vec[c, m, 2]
            for i in range(3):
                out[c, m, i] = r[0, i] * v0 + r[1, i] * v1 + r[2, i] * v2
    return out


@njit(cache=True)
def section_eval(rows, n_half, h, index, alpha):
    """`SectionSet.evaluate` on flat arrays of finite angles: cl, dcl/dalpha, cd, cm."""
    m = alpha.shape[0]
    cl = np.empty(m)
    dcl = np.empty(m)
    cd = np.empty(m)
    cm = np.empty(m)
    for k in range(m):
        cl[k], dcl[k], cd[k], cm[k] = section_at(rows, n_half, h, index[k], alpha[k])
    return cl, dcl, cd, cm


@njit(cache=True)
def kirchhoff_static(rows, n_half, h, index, alpha, alpha_0, cl_alpha, attached_tol):
    """`tunnel.aero.dynamic_stall.KirchhoffSections.static` on flat arrays of finite angles: the
    rows f, df, cl, dcl, delta, ddelta (6, m), with its operations in its order."""
    m = alpha.shape[0]
    out = np.empty((6, m))
    for k in range(m):
        f, df, cl, dcl, delta, ddelta = kirchhoff_at(
            rows, n_half, h, index[k], alpha[k], alpha_0, cl_alpha, attached_tol
        )
        out[0, k] = f
        out[1, k] = df
        out[2, k] = cl
        out[3, k] = dcl
        out[4, k] = delta
        out[5, k] = ddelta
    return out


# ---------------------------------------------------------------------------- the step's induction
# One call per step (`step_induction`): the geometry of `step_geometry`, the bound-ring field of
# `ring_field`, the known-wake velocity of `wake_velocity_sum` (or, on a steady step, the unit
# wake rings added to the bound-ring field) and the rotation back to body axes of
# `rotate_back`, case by case, with the same operations on the same values as those kernels.
# The first Newton pass is then `tunnel.aero.kernels._compiled_newton.newton_batch_serial`,
# called on its result (`tunnel.aero.influence.induce_fused`): the Newton code is compiled in
# one entry point only.
#
# The rings of a step form "lines" of panel-edge points: the bound vortices
# a-b, the trailing edge, the shedding line, the stored rows, the far edge of
# the closure; ring row q runs from line q to line q + 1 (rows 0 and 1, the
# chord and near-wake rings, carry the unknown circulation), ring j of it has the corners
# (front a, front b, rear b, rear a).  At a field point each line's corner
# differences and directions are computed once, for the two ring rows that
# meet there, and so is its spanwise segment a -> b: the rear edge b -> a of
# row q is the front edge of row q + 1 reversed, which the segment law
# negates bit for bit (`tunnel.aero.induction`).  The lines are stored component by
# component (panels contiguous), so that the loops over the panels of a line
# run on the processor's vector units; each lane does the scalar operations,
# so the values do not change.  ``error_model="numpy"`` where every divisor
# is bounded away from zero (|r| >= 1e-300, the segment law's denominator
# >= 1e-300): Python's zero-division check, which never fires there, would
# keep the loops scalar.


#: panels per block of the line arrays (the vector loops run over the W panels of a block)
_W = 16


@njit(cache=True, error_model="numpy")
def _step_setup(c, R, X, v, w, speed, pts, te, a, b, h, nodes, far_len, closure, points_in, kin, shed, lines, L, nb):
    """Points, kinematic velocities, shedding line and the L lines of case c.

    ``lines`` is flat: line l, block k, component m (ends a then b, x y z), panel
    j = k W + jj at ((((c L + l) nb + k) 6 + m) W + jj); panels beyond n stay 0.
    Line 0 is the bound vortex, 1 the trailing edge, 2 the shedding line, 3 ... the
    stored rows, and the last the closure's far edge."""
    n = a.shape[0]
    K = nodes.shape[1]
    r = R[c]
    _case_points(c, R, X, v, w, pts, te, h, points_in, kin, shed)
    for j in range(n):
        blk = j // _W
        jj = j - blk * _W
        for i in range(3):
            o = ((c * L * nb + blk) * 6 + i) * _W + jj  # line 0, end a, component i
            lines[o] = X[c, i] + (r[i, 0] * a[j, 0] + r[i, 1] * a[j, 1] + r[i, 2] * a[j, 2])
            lines[o + 3 * _W] = X[c, i] + (r[i, 0] * b[j, 0] + r[i, 1] * b[j, 1] + r[i, 2] * b[j, 2])
            for s in range(2):
                lines[o + nb * 6 * _W + 3 * s * _W] = X[c, i] + (
                    r[i, 0] * te[j, s, 0] + r[i, 1] * te[j, s, 1] + r[i, 2] * te[j, s, 2]
                )
                lines[o + 2 * nb * 6 * _W + 3 * s * _W] = shed[c, j, s, i]
                for k in range(K):
                    lines[o + (3 + k) * nb * 6 * _W + 3 * s * _W] = nodes[c, k, j, s, i]
    if closure:
        # the far edge: the last line moved 1000 spans along the flight path
        # (`Aerodynamics.wake_rings`: flight_dir = -R v / |v|, far = length * flight_dir)
        last = 2 + K
        for i in range(3):
            fd = -(r[i, 0] * v[c, 0] + r[i, 1] * v[c, 1] + r[i, 2] * v[c, 2]) / speed[c]
            f = far_len * fd
            for j in range(n):
                blk = j // _W
                jj = j - blk * _W
                for s in range(2):
                    o = (((c * L + last) * nb + blk) * 6 + 3 * s + i) * _W + jj
                    lines[o + nb * 6 * _W] = lines[o] + f


@njit(cache=True, error_model="numpy", inline="always")
def _line_corners(px, py, pz, lines, li, ci, jj, rc2, cd):
    """Corner data of panel lane jj of the line block at lines[li:] (see `_step_setup`)
    at the point, stored into cd at ci (rows as `_first_line` says) and returned:
    the differences and directions of ends a and b, then the spanwise segment a -> b."""
    ax = px - lines[li + jj]
    ay = py - lines[li + _W + jj]
    az = pz - lines[li + 2 * _W + jj]
    na = max(math.sqrt(ax * ax + ay * ay + az * az), 1e-300)
    bx = px - lines[li + 3 * _W + jj]
    by = py - lines[li + 4 * _W + jj]
    bz = pz - lines[li + 5 * _W + jj]
    nb_ = max(math.sqrt(bx * bx + by * by + bz * bz), 1e-300)
    uax = ax / na
    uay = ay / na
    uaz = az / na
    ubx = bx / nb_
    uby = by / nb_
    ubz = bz / nb_
    sx, sy, sz = segment(ax, ay, az, uax, uay, uaz, bx, by, bz, ubx, uby, ubz, rc2)
    cd[ci + jj] = ax
    cd[ci + _W + jj] = ay
    cd[ci + 2 * _W + jj] = az
    cd[ci + 3 * _W + jj] = uax
    cd[ci + 4 * _W + jj] = uay
    cd[ci + 5 * _W + jj] = uaz
    cd[ci + 6 * _W + jj] = bx
    cd[ci + 7 * _W + jj] = by
    cd[ci + 8 * _W + jj] = bz
    cd[ci + 9 * _W + jj] = ubx
    cd[ci + 10 * _W + jj] = uby
    cd[ci + 11 * _W + jj] = ubz
    cd[ci + 12 * _W + jj] = sx
    cd[ci + 13 * _W + jj] = sy
    cd[ci + 14 * _W + jj] = sz
    return ax, ay, az, uax, uay, uaz, bx, by, bz, ubx, uby, ubz, sx, sy, sz


@njit(cache=True, inline="always")
def _line_block(lines, start):
    """The block of a line at lines[start:] (6 W values, see `_step_setup`) as an array of its
    own, read at the constant offsets k W + jj of `_line_corners`.

    Read in place at start + k W + jj, the loads are gathers: numba wraps a negative index
    around, and LLVM cannot prove that start, an argument, keeps the index non-negative, so
    each lane's address is chosen apart.  From offset 0 the lanes of a component are
    contiguous loads (the induction's vector loop 20-25 % faster on AVX-512); the values
    read are the same."""
    return lines[start : start + 6 * _W]


@njit(cache=True, error_model="numpy")
def _first_line(px, py, pz, lines, lo, nb, core, cd):
    """Corner data of the line at lines[lo:] (see `_step_setup`) at the point, into cd:
    block k, row m, lane jj at (15 k + m) W + jj; rows 0-5 the difference r and
    direction r/|r| of end a, rows 6-11 those of end b, rows 12-14 the spanwise
    segment a -> b."""
    for blk in range(nb):
        block = _line_block(lines, lo + blk * 6 * _W)
        ci = blk * 15 * _W
        for jj in range(_W):
            rc = core[blk * _W + jj]
            _line_corners(px, py, pz, block, 0, ci, jj, rc * rc, cd)


@njit(cache=True, error_model="numpy")
def _ring_row(px, py, pz, lines, lo, nb, core, fr, rr, ring):
    """The rings from the line of corner data fr to the line at lines[lo:]: its corner
    data into rr (as `_first_line`), the unit ring velocities (v01 + v23) + (v12 + v30)
    into ring (block k, component m, lane jj at (3 k + m) W + jj)."""
    for blk in range(nb):
        block = _line_block(lines, lo + blk * 6 * _W)
        ci = blk * 15 * _W
        ri = blk * 3 * _W
        for jj in range(_W):
            rc = core[blk * _W + jj]
            rc2 = rc * rc
            ax, ay, az, uax, uay, uaz, bx, by, bz, ubx, uby, ubz, sx, sy, sz = _line_corners(
                px, py, pz, block, 0, ci, jj, rc2, rr
            )
            # v12: front b -> rear b; v30: rear a -> front a; v23 = -(rear a -> b)
            x12, y12, z12 = segment(
                fr[ci + 6 * _W + jj],
                fr[ci + 7 * _W + jj],
                fr[ci + 8 * _W + jj],
                fr[ci + 9 * _W + jj],
                fr[ci + 10 * _W + jj],
                fr[ci + 11 * _W + jj],
                bx,
                by,
                bz,
                ubx,
                uby,
                ubz,
                rc2,
            )
            x30, y30, z30 = segment(
                ax,
                ay,
                az,
                uax,
                uay,
                uaz,
                fr[ci + jj],
                fr[ci + _W + jj],
                fr[ci + 2 * _W + jj],
                fr[ci + 3 * _W + jj],
                fr[ci + 4 * _W + jj],
                fr[ci + 5 * _W + jj],
                rc2,
            )
            ring[ri + jj] = (fr[ci + 12 * _W + jj] + (-sx)) + (x12 + x30)
            ring[ri + _W + jj] = (fr[ci + 13 * _W + jj] + (-sy)) + (y12 + y30)
            ring[ri + 2 * _W + jj] = (fr[ci + 14 * _W + jj] + (-sz)) + (z12 + z30)


@njit(cache=True)
def _point_scratch(nb):
    """Scratch of `_step_point`: two lines of corner data, ring velocities, the bound field."""
    return np.empty(15 * _W * nb), np.empty(15 * _W * nb), np.empty(3 * _W * nb), np.empty(3 * _W * nb)


@njit(cache=True)
def _step_point(
    c,
    i,
    R,
    points_in,
    kin,
    lines,
    L,
    nb,
    n,
    strength,
    steady,
    core,
    pairs,
    singles,
    A_body,
    v_fixed,
    cd0,
    cd1,
    ring,
    acc,
):
    """Bound-ring field (and on a steady step the unit wake rings) and known-wake
    velocity at point i of case c, rotated to body axes (scratch from `_point_scratch`;
    ``core`` padded to nb W panels)."""
    K = strength.shape[1]
    n_pairs = pairs.shape[0]
    m = singles.shape[0]
    px = points_in[c, i, 0]
    py = points_in[c, i, 1]
    pz = points_in[c, i, 2]
    step = nb * 6 * _W
    lo = c * L * step
    fr = cd0
    rr = cd1
    _first_line(px, py, pz, lines, lo, nb, core, fr)
    tx = 0.0
    ty = 0.0
    tz = 0.0
    for q in range(L - 1):
        _ring_row(px, py, pz, lines, lo + (q + 1) * step, nb, core, fr, rr, ring)
        fr, rr = rr, fr
        if q == 0:
            for t in range(3 * _W * nb):
                acc[t] = ring[t]
        elif q == 1 or steady:
            # the near-wake ring (q = 1) carries the bound circulation, as the chord ring does
            for t in range(3 * _W * nb):
                acc[t] = acc[t] + ring[t]
        else:
            # ring row q >= 2: stored row q - 2, or the closure (the last row's strength)
            row = q - 2 if q - 2 < K else K - 1
            for j in range(n):
                g = strength[c, row, j] if K > 0 else 0.0
                t = (j // _W) * 3 * _W + j % _W
                ring[t] = ring[t] * g
                ring[t + _W] = ring[t + _W] * g
                ring[t + 2 * _W] = ring[t + 2 * _W] * g
            # pairs first, the pair sums in order, then the others in order (`wake_velocity_sum`)
            rx = 0.0
            ry = 0.0
            rz = 0.0
            if n_pairs:
                tl = (pairs[0, 0] // _W) * 3 * _W + pairs[0, 0] % _W
                tr = (pairs[0, 1] // _W) * 3 * _W + pairs[0, 1] % _W
                rx = ring[tl] + ring[tr]
                ry = ring[tl + _W] + ring[tr + _W]
                rz = ring[tl + 2 * _W] + ring[tr + 2 * _W]
                for p in range(1, n_pairs):
                    tl = (pairs[p, 0] // _W) * 3 * _W + pairs[p, 0] % _W
                    tr = (pairs[p, 1] // _W) * 3 * _W + pairs[p, 1] % _W
                    rx = rx + (ring[tl] + ring[tr])
                    ry = ry + (ring[tl + _W] + ring[tr + _W])
                    rz = rz + (ring[tl + 2 * _W] + ring[tr + 2 * _W])
            if m:
                t = (singles[0] // _W) * 3 * _W + singles[0] % _W
                qx = ring[t]
                qy = ring[t + _W]
                qz = ring[t + 2 * _W]
                for p in range(1, m):
                    t = (singles[p] // _W) * 3 * _W + singles[p] % _W
                    qx = qx + ring[t]
                    qy = qy + ring[t + _W]
                    qz = qz + ring[t + 2 * _W]
                rx = rx + qx
                ry = ry + qy
                rz = rz + qz
            tx = tx + rx
            ty = ty + ry
            tz = tz + rz
    r = R[c]
    for j in range(n):
        t = (j // _W) * 3 * _W + j % _W
        a0, a1, a2 = acc[t], acc[t + _W], acc[t + 2 * _W]
        for k in range(3):
            A_body[c, i, j, k] = r[0, k] * a0 + r[1, k] * a1 + r[2, k] * a2
    for k in range(3):
        v_fixed[c, i, k] = kin[c, i, k] + (r[0, k] * tx + r[1, k] * ty + r[2, k] * tz)


@njit(cache=True, nogil=True)
def step_induction(
    R,
    X,
    v,
    w,
    speed,
    pts,
    te,
    a,
    b,
    dt,
    nodes,
    strength,
    closure,
    far_len,
    core,
    pairs,
    singles,
    steady,
    cases,
    lo,
    hi,
    setup,
    points_in,
    kin,
    shed,
    lines,
    A_body,
    v_fixed,
):
    """The step's geometry and induction (see the section comment) for the cases ``cases``,
    into the arrays given: with ``setup``, each case's points, kinematic velocities, shedding
    line and lines (``points_in``, ``kin`` (C, P, 3), ``shed`` (C, n, 2, 3), ``lines``, zeros
    of `step_lines_size`); then, at its points ``lo`` to ``hi``, ``A_body`` (C, P, n, 3) and
    ``v_fixed`` (C, P, 3).  Every case and point writes only its own rows, so calls on
    disjoint cases or points may run at once (the kernel releases the GIL) and give the
    same values as one call on all of them."""
    n, K = a.shape[0], nodes.shape[1]
    L = 3 + K + (1 if closure else 0)
    nb = (n + _W - 1) // _W
    corep = np.zeros(nb * _W)
    for j in range(n):
        corep[j] = core[j]
    if setup:
        for c in cases:
            _step_setup(
                c,
                R,
                X,
                v,
                w,
                speed,
                pts,
                te,
                a,
                b,
                0.5 * dt,
                nodes,
                far_len,
                closure,
                points_in,
                kin,
                shed,
                lines,
                L,
                nb,
            )
    cd0, cd1, ring, acc = _point_scratch(nb)
    for c in cases:
        for i in range(lo, hi):
            _step_point(
                c,
                i,
                R,
                points_in,
                kin,
                lines,
                L,
                nb,
                n,
                strength,
                steady,
                corep,
                pairs,
                singles,
                A_body,
                v_fixed,
                cd0,
                cd1,
                ring,
                acc,
            )


def step_lines_size(C: int, n: int, K: int, closure: bool) -> int:
    """The length of `step_induction`'s ``lines`` for C cases of n panels and K stored rows."""
    return C * (3 + K + (1 if closure else 0)) * ((n + _W - 1) // _W) * 6 * _W


@njit(cache=True)
def section_eval_panels(rows, n_half, h, index, alpha):
    """`section_eval` of angles alpha (C, n) at the panels' sections index (n,): cl, dcl/dalpha,
    cd, cm (C, n), and whether every angle was finite and every index a section of the table
    (if not, the values are not used)."""
    C, n = alpha.shape
    cl = np.empty((C, n))
    dcl = np.empty((C, n))
    cd = np.empty((C, n))
    cm = np.empty((C, n))
    n_sections = rows.shape[0] // (2 * n_half)
    for j in range(n):
        if index[j] < 0 or index[j] >= n_sections:
            return cl, dcl, cd, cm, False
    for c in range(C):
        for j in range(n):
            a = alpha[c, j]
            if not math.isfinite(a):
                return cl, dcl, cd, cm, False
            cl[c, j], dcl[c, j], cd[c, j], cm[c, j] = section_at(rows, n_half, h, index[j], a)
    return cl, dcl, cd, cm, True


# ---------------------------------------------------------------------------- a solved step's loads
# The operations of `tunnel.aero.loads.loads` (its numpy path), in the same order and
# association: a panel sum (`tunnel.aero.induction.mirror_sum`) adds each mirror pair first and
# the pair sums onto zero in pair order, then the other panels onto zero in order, the two added
# last; numpy's sum over an axis that is not the last is that same sequence, from zero.


@njit(cache=True, error_model="numpy")
def panel_loads(
    v_fixed,
    A,
    gamma,
    bound_a,
    bound_b,
    vel,
    chord_dir,
    normal,
    cd,
    cm,
    chord,
    width,
    midpoint,
    centre,
    density,
    axial,
    has_axial,
    section_moment,
    pairs,
    singles,
    force,
    moment,
):
    """Body-axis force and moment (C, 3), into ``force`` and ``moment``, of the panels'
    vector Kutta-Joukowski force at the bound-vortex midpoints (the known velocity ``v_fixed``
    (C, n, 3) plus the bound rings' ``A`` (C, n, n, 3) times ``gamma`` (C, n)), the sections'
    drag ``cd`` (C, n) along the local flow ``vel`` (C, n, 3) and, if ``section_moment``, their
    moment ``cm``; with ``has_axial``, the panels' body-x force replaced by ``axial`` (C, n)."""
    C, n = gamma.shape
    n_pairs = pairs.shape[0]
    n_singles = singles.shape[0]
    h = 0.5 * density
    V = np.empty(3)
    f = np.empty((n, 3))
    m = np.empty((n, 3))
    for c in range(C):
        for i in range(n):
            for k in range(3):
                s = 0.0
                for p in range(n_pairs):
                    left, right = pairs[p, 0], pairs[p, 1]
                    s += A[c, i, left, k] * gamma[c, left] + A[c, i, right, k] * gamma[c, right]
                if n_singles:
                    t = 0.0
                    for q in range(n_singles):
                        j = singles[q]
                        t += A[c, i, j, k] * gamma[c, j]
                    s = s + t
                V[k] = v_fixed[c, i, k] + s
            s0 = bound_b[i, 0] - bound_a[i, 0]
            s1 = bound_b[i, 1] - bound_a[i, 1]
            s2 = bound_b[i, 2] - bound_a[i, 2]
            g = density * gamma[c, i]
            kj0 = g * (V[1] * s2 - V[2] * s1)
            kj1 = g * (V[2] * s0 - V[0] * s2)
            kj2 = g * (V[0] * s1 - V[1] * s0)
            cd0, cd1, cd2 = chord_dir[i, 0], chord_dir[i, 1], chord_dir[i, 2]
            nd0, nd1, nd2 = normal[i, 0], normal[i, 1], normal[i, 2]
            v0, v1, v2 = vel[c, i, 0], vel[c, i, 1], vel[c, i, 2]
            uc = -(v0 * cd0 + v1 * cd1 + v2 * cd2)
            un = v0 * nd0 + v1 * nd1 + v2 * nd2
            vn2 = uc * uc + un * un
            qa = h * vn2 * chord[i] * width[i]
            vn = math.sqrt(vn2)
            qcd = qa * cd[c, i]
            f0 = kj0 + qcd * ((-uc * cd0 + un * nd0) / vn)
            f1 = kj1 + qcd * ((-uc * cd1 + un * nd1) / vn)
            f2 = kj2 + qcd * ((-uc * cd2 + un * nd2) / vn)
            if has_axial:
                f0 = axial[c, i]
            f[i, 0], f[i, 1], f[i, 2] = f0, f1, f2
            r0 = midpoint[i, 0] - centre[0]
            r1 = midpoint[i, 1] - centre[1]
            r2 = midpoint[i, 2] - centre[2]
            m0 = r1 * f2 - r2 * f1
            m1 = r2 * f0 - r0 * f2
            m2 = r0 * f1 - r1 * f0
            if section_moment:
                qm = qa * chord[i] * cm[c, i]
                m0 = m0 + qm * (cd1 * nd2 - cd2 * nd1)
                m1 = m1 + qm * (cd2 * nd0 - cd0 * nd2)
                m2 = m2 + qm * (cd0 * nd1 - cd1 * nd0)
            m[i, 0], m[i, 1], m[i, 2] = m0, m1, m2
        for k in range(3):
            sf = 0.0
            sm = 0.0
            for p in range(n_pairs):
                left, right = pairs[p, 0], pairs[p, 1]
                sf += f[left, k] + f[right, k]
                sm += m[left, k] + m[right, k]
            if n_singles:
                tf = 0.0
                tm = 0.0
                for q in range(n_singles):
                    tf += f[singles[q], k]
                    tm += m[singles[q], k]
                sf = sf + tf
                sm = sm + tm
            force[c, k] = sf
            moment[c, k] = sm

"""Compiled (numba) inner loops of the lifting-line solve; imported only when numba is present.

`newton_batch` runs the damped Newton iteration of `tunnel.lifting_line` for
every case of a batch in one compiled call: the same residual, the same
analytic Jacobian, the same mirror-adapted basis, the same backtracking line
search and Levenberg-Marquardt fallback, case by case.  What it saves is the
interpreter: a residual of a 16-panel wing costs microseconds here against a
quarter of a millisecond of numpy dispatch.

Mirror exactness carries over: every panel sum adds each mirror pair first
(``A[i, l] G[l] + A[i, r] G[r]``) and then the pair sums in a fixed order;
all other operations are elementwise in a fixed order; the linear solve is
done in the mirror-adapted basis (LAPACK through numba), as in the numpy
path.  ``fastmath`` is off (no reassociation, no contraction).

`fused_step_serial` / `fused_step_parallel` (at the end) are the whole step
up to the loads in one call.  The batch entry points release the GIL
(``nogil``), so other Python threads run while a step computes.
"""

from __future__ import annotations

import math

import numpy as np
import numba
from numba import njit, prange

from tunnel.induction import ON_LINE_SIN2

# numba's own thread pool rather than GNU OpenMP: OpenMP does not survive a
# fork, and the batch runner's local workers are forked processes
numba.config.THREADING_LAYER = "workqueue"

TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _section(rows, n_half, h, index, alpha):
    """cl, dcl/dalpha, cd, cm of one section at one angle (as `SectionSet.evaluate`)."""
    r = alpha - TWO_PI * np.rint(alpha / TWO_PI)
    x = abs(r)
    u = x / h
    j = min(math.floor(u), n_half - 1)
    s = u - j
    neg = r < 0.0
    row = index * (2 * n_half) + (n_half if neg else 0) + int(j)
    c = rows[row]
    cl_t = c[0] + s * (c[1] + s * (c[2] + s * c[3]))
    dcl = c[4] + s * (c[5] + s * c[6])
    cd = c[7] + s * (c[8] + s * (c[9] + s * c[10]))
    cm_t = c[11] + s * (c[12] + s * (c[13] + s * c[14]))
    if neg:
        return -cl_t, dcl, cd, -cm_t
    return cl_t, dcl, cd, cm_t


@njit(cache=True)
def _wrap(a):
    return (a + math.pi) % TWO_PI - math.pi


@njit(cache=True)
def _residual(g, alpha, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs, singles,
              f, V, uc, un, vn, cl, dcl, gamma):
    n = g.shape[0]
    for j in range(n):
        gamma[j] = g[j] * scale[j]
    for i in range(n):
        for k in range(3):
            acc = 0.0
            for p in range(pairs.shape[0]):
                left = pairs[p, 0]
                right = pairs[p, 1]
                acc += A[i, left, k] * gamma[left] + A[i, right, k] * gamma[right]
            for q in range(singles.shape[0]):
                s = singles[q]
                acc += A[i, s, k] * gamma[s]
            V[i, k] = vfix[i, k] + acc
    worst = 0.0
    for i in range(n):
        uc[i] = -(V[i, 0] * cdir[i, 0] + V[i, 1] * cdir[i, 1] + V[i, 2] * cdir[i, 2])
        un[i] = V[i, 0] * nrm[i, 0] + V[i, 1] * nrm[i, 1] + V[i, 2] * nrm[i, 2]
        vn[i] = math.sqrt(uc[i] * uc[i] + un[i] * un[i])
        c, d, _, _ = _section(rows, n_half, h, sec[i], alpha[i])
        cl[i] = c
        dcl[i] = d
        f[i] = g[i] - vn[i] * c / vref
        f[n + i] = _wrap(alpha[i] - c / TWO_PI - math.atan2(un[i], uc[i]))
    for m in range(2 * n):
        a = abs(f[m])
        if not a <= worst:
            worst = a if a == a else np.inf
    return worst


@njit(cache=True)
def _influence_dots(A, cdir, nrm, ac, an):
    """d uc_i / d Gamma_j and d un_i / d Gamma_j (the same for every Newton iteration of a step)."""
    n = ac.shape[0]
    for i in range(n):
        for j in range(n):
            ac[i, j] = -(A[i, j, 0] * cdir[i, 0] + A[i, j, 1] * cdir[i, 1] + A[i, j, 2] * cdir[i, 2])
            an[i, j] = A[i, j, 0] * nrm[i, 0] + A[i, j, 1] * nrm[i, 1] + A[i, j, 2] * nrm[i, 2]


@njit(cache=True)
def _jacobian(ac, an, scale, vref, uc, un, vn, cl, dcl, J):
    n = uc.shape[0]
    for i in range(n):
        for j in range(n):
            dvn = (uc[i] * ac[i, j] + un[i] * an[i, j]) / vn[i] * scale[j]
            datan = (uc[i] * an[i, j] - un[i] * ac[i, j]) / (vn[i] * vn[i]) * scale[j]
            J[i, j] = (1.0 if i == j else 0.0) - (cl[i] / vref) * dvn
            J[i, n + j] = 0.0
            J[n + i, j] = -datan
            J[n + i, n + j] = 0.0
        J[i, n + i] = -vn[i] * dcl[i] / vref
        J[n + i, n + i] = 1.0 - dcl[i] / TWO_PI


@njit(cache=True)
def _newton_case(g, alpha, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs, singles,
                 B, Binv, tol, budget, V, cl, dcl, gamma):
    """Damped Newton for one case, in place.  Returns (residual, iterations, stuck).

    A and vfix may have more rows than panels (the step's midpoints follow the
    control points); only the first n are read."""
    n = g.shape[0]
    f = np.empty(2 * n)
    uc = np.empty(n); un = np.empty(n); vn = np.empty(n)
    res = _residual(g, alpha, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs, singles,
                    f, V, uc, un, vn, cl, dcl, gamma)
    if res <= tol:
        return res, 0, False
    ac = np.empty((n, n)); an = np.empty((n, n))
    _influence_dots(A, cdir, nrm, ac, an)
    J = np.empty((2 * n, 2 * n))
    gt = np.empty(n); at = np.empty(n); ft = np.empty(2 * n)
    Vt = np.empty((n, 3)); uct = np.empty(n); unt = np.empty(n); vnt = np.empty(n)
    clt = np.empty(n); dclt = np.empty(n); gamt = np.empty(n)
    its = 0
    mus = np.array([1e-6, 1e-4, 1e-2, 1e-1, 1.0, 10.0, 100.0])
    for _ in range(budget):
        if res <= tol:
            return res, its, False
        _jacobian(ac, an, scale, vref, uc, un, vn, cl, dcl, J)
        Jb = np.dot(np.dot(B, J), Binv)
        rhs = -np.dot(B, f)
        step_b = np.linalg.solve(Jb, rhs)
        step = np.dot(Binv, step_b)
        lam = 1.0
        accepted = False
        for _ls in range(12):
            for j in range(n):
                gt[j] = g[j] + lam * step[j]
                at[j] = alpha[j] + lam * step[n + j]
            nres = _residual(gt, at, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs, singles,
                             ft, Vt, uct, unt, vnt, clt, dclt, gamt)
            if nres < res or nres <= tol:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            JtJ = np.dot(Jb.T, Jb)
            Jtf = np.dot(Jb.T, rhs)
            sc = 0.0
            for m in range(2 * n):
                sc += JtJ[m, m]
            sc /= 2 * n
            for mu in mus:
                M = JtJ.copy()
                for m in range(2 * n):
                    M[m, m] += mu * sc
                st = np.dot(Binv, np.linalg.solve(M, Jtf))
                for j in range(n):
                    gt[j] = g[j] + st[j]
                    at[j] = alpha[j] + st[n + j]
                nres = _residual(gt, at, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs,
                                 singles, ft, Vt, uct, unt, vnt, clt, dclt, gamt)
                if nres < res:
                    accepted = True
                    break
        its += 1
        if not accepted:
            return res, its, True
        g[:] = gt; alpha[:] = at; f[:] = ft; V[:, :] = Vt
        uc[:] = uct; un[:] = unt; vn[:] = vnt; cl[:] = clt; dcl[:] = dclt; gamma[:] = gamt
        res = nres
    return res, its, False


@njit(cache=True)
def _newton_one(c, g, alpha, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs, singles,
                B, Binv, tol, budget, active, V, cl, dcl, gamma, res, iterations, stuck):
    if not active[c]:
        return
    r, it, st = _newton_case(g[c], alpha[c], vfix[c], A[c], cdir, nrm, sec, rows, n_half, h, scale[c],
                             vref[c], pairs, singles, B, Binv, tol, budget, V[c], cl[c], dcl[c], gamma[c])
    res[c] = r
    iterations[c] += it
    stuck[c] = st


@njit(cache=True, parallel=True, nogil=True)
def newton_batch(g, alpha, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs, singles,
                 B, Binv, tol, budget, active, V, cl, dcl, gamma, res, iterations, stuck):
    """`_newton_case` for every active case (arrays with a leading case axis, updated in place).

    Cases run in parallel; each writes only its own rows, so the result does not
    depend on the number of threads or their scheduling."""
    for c in prange(g.shape[0]):
        _newton_one(c, g, alpha, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs, singles,
                    B, Binv, tol, budget, active, V, cl, dcl, gamma, res, iterations, stuck)


@njit(cache=True, nogil=True)
def newton_batch_serial(g, alpha, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs, singles,
                        B, Binv, tol, budget, active, V, cl, dcl, gamma, res, iterations, stuck):
    """`newton_batch` in one thread (small batches, where starting the threads costs more
    than they save); the same results."""
    for c in range(g.shape[0]):
        _newton_one(c, g, alpha, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs, singles,
                    B, Binv, tol, budget, active, V, cl, dcl, gamma, res, iterations, stuck)


# ---------------------------------------------------------------------------- induction
# The same operations, in the same order and association, as
# `tunnel.induction.segment_velocity` / `ring_velocity`, so the values are the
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
def _segment(r1x, r1y, r1z, u1x, u1y, u1z, r2x, r2y, r2z, u2x, u2y, u2z, rc2):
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
    # on the segment's line: nothing induced (`tunnel.induction.ON_LINE_SIN2`)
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
    x01, y01, z01 = _segment(a0x, a0y, a0z, u0x, u0y, u0z, a1x, a1y, a1z, u1x, u1y, u1z, rc2)
    x12, y12, z12 = _segment(a1x, a1y, a1z, u1x, u1y, u1z, a2x, a2y, a2z, u2x, u2y, u2z, rc2)
    x23, y23, z23 = _segment(a2x, a2y, a2z, u2x, u2y, u2z, a3x, a3y, a3z, u3x, u3y, u3z, rc2)
    x30, y30, z30 = _segment(a3x, a3y, a3z, u3x, u3y, u3z, a0x, a0y, a0z, u0x, u0y, u0z, rc2)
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
    for cp in prange(C * P):        # every (case, point) owns its sums: deterministic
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
        cl[k], dcl[k], cd[k], cm[k] = _section(rows, n_half, h, index[k], alpha[k])
    return cl, dcl, cd, cm


# ---------------------------------------------------------------------------- the fused step
# One call per step: the geometry of `step_geometry`, the bound-ring field of
# `ring_field`, the known-wake velocity of `wake_velocity_sum` (or, on a steady
# step, the unit wake rings added to the bound-ring field), the rotation back
# to body axes of `rotate_back`, and the first Newton pass of `newton_batch`,
# case by case, with the same operations on the same values as those kernels.
#
# The rings of a step form "lines" of panel-edge points: the bound vortices
# a-b, the trailing edge, the shedding line, the stored rows, the far edge of
# the closure; ring row q runs from line q to line q + 1 (rows 0 and 1, the
# chord and near-wake rings, carry the unknown circulation), ring j of it has the corners
# (front a, front b, rear b, rear a).  At a field point each line's corner
# differences and directions are computed once, for the two ring rows that
# meet there, and so is its spanwise segment a -> b: the rear edge b -> a of
# row q is the front edge of row q + 1 reversed, which the segment law
# negates bit for bit (`tunnel.induction`).  The lines are stored component by
# component (panels contiguous), so that the loops over the panels of a line
# run on the processor's vector units; each lane does the scalar operations,
# so the values do not change.  ``error_model="numpy"`` where every divisor
# is bounded away from zero (|r| >= 1e-300, the segment law's denominator
# >= 1e-300): Python's zero-division check, which never fires there, would
# keep the loops scalar.


#: panels per block of the line arrays (the vector loops run over the W panels of a block)
_W = 16


@njit(cache=True, error_model="numpy")
def _step_setup(c, R, X, v, w, speed, pts, te, a, b, h, nodes, far_len, closure, points_in, kin, shed, lines,
                L, nb):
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
            o = ((c * L * nb + blk) * 6 + i) * _W + jj          # line 0, end a, component i
            lines[o] = X[c, i] + (r[i, 0] * a[j, 0] + r[i, 1] * a[j, 1] + r[i, 2] * a[j, 2])
            lines[o + 3 * _W] = X[c, i] + (r[i, 0] * b[j, 0] + r[i, 1] * b[j, 1] + r[i, 2] * b[j, 2])
            for s in range(2):
                lines[o + nb * 6 * _W + 3 * s * _W] = X[c, i] + (r[i, 0] * te[j, s, 0] + r[i, 1] * te[j, s, 1]
                                                                 + r[i, 2] * te[j, s, 2])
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
    sx, sy, sz = _segment(ax, ay, az, uax, uay, uaz, bx, by, bz, ubx, uby, ubz, rc2)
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


@njit(cache=True, error_model="numpy")
def _first_line(px, py, pz, lines, lo, nb, core, cd):
    """Corner data of the line at lines[lo:] (see `_step_setup`) at the point, into cd:
    block k, row m, lane jj at (15 k + m) W + jj; rows 0-5 the difference r and
    direction r/|r| of end a, rows 6-11 those of end b, rows 12-14 the spanwise
    segment a -> b."""
    for blk in range(nb):
        li = lo + blk * 6 * _W
        ci = blk * 15 * _W
        for jj in range(_W):
            rc = core[blk * _W + jj]
            _line_corners(px, py, pz, lines, li, ci, jj, rc * rc, cd)


@njit(cache=True, error_model="numpy")
def _ring_row(px, py, pz, lines, lo, nb, core, fr, rr, ring):
    """The rings from the line of corner data fr to the line at lines[lo:]: its corner
    data into rr (as `_first_line`), the unit ring velocities (v01 + v23) + (v12 + v30)
    into ring (block k, component m, lane jj at (3 k + m) W + jj)."""
    for blk in range(nb):
        li = lo + blk * 6 * _W
        ci = blk * 15 * _W
        ri = blk * 3 * _W
        for jj in range(_W):
            rc = core[blk * _W + jj]
            rc2 = rc * rc
            ax, ay, az, uax, uay, uaz, bx, by, bz, ubx, uby, ubz, sx, sy, sz = _line_corners(
                px, py, pz, lines, li, ci, jj, rc2, rr)
            # v12: front b -> rear b; v30: rear a -> front a; v23 = -(rear a -> b)
            x12, y12, z12 = _segment(fr[ci + 6 * _W + jj], fr[ci + 7 * _W + jj], fr[ci + 8 * _W + jj],
                                     fr[ci + 9 * _W + jj], fr[ci + 10 * _W + jj], fr[ci + 11 * _W + jj],
                                     bx, by, bz, ubx, uby, ubz, rc2)
            x30, y30, z30 = _segment(ax, ay, az, uax, uay, uaz,
                                     fr[ci + jj], fr[ci + _W + jj], fr[ci + 2 * _W + jj],
                                     fr[ci + 3 * _W + jj], fr[ci + 4 * _W + jj], fr[ci + 5 * _W + jj], rc2)
            ring[ri + jj] = (fr[ci + 12 * _W + jj] + (-sx)) + (x12 + x30)
            ring[ri + _W + jj] = (fr[ci + 13 * _W + jj] + (-sy)) + (y12 + y30)
            ring[ri + 2 * _W + jj] = (fr[ci + 14 * _W + jj] + (-sz)) + (z12 + z30)


@njit(cache=True)
def _point_scratch(nb):
    """Scratch of `_step_point`: two lines of corner data, ring velocities, the bound field."""
    return np.empty(15 * _W * nb), np.empty(15 * _W * nb), np.empty(3 * _W * nb), np.empty(3 * _W * nb)


@njit(cache=True)
def _step_point(c, i, R, points_in, kin, lines, L, nb, n, strength, steady, core, pairs, singles, A_body,
                v_fixed, cd0, cd1, ring, acc):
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


@njit(cache=True)
def _step_newton(c, ag, gg, chord, vref, A_body, v_fixed, cdir, nrm, sec, rows, n_half, h, pairs, singles,
                 B, Binv, tol, budget, g, alpha, V, cl, dcl, gamma, scale, res, iterations, stuck):
    """The first Newton pass of `tunnel.lifting_line.solve` for case c, from the guess (ag, gg)."""
    n = ag.shape[1]
    for j in range(n):
        scale[c, j] = (0.5 * chord[j]) * vref[c]
        g[c, j] = gg[c, j] / scale[c, j]
        alpha[c, j] = ag[c, j]
    r, it, st = _newton_case(g[c], alpha[c], v_fixed[c], A_body[c], cdir, nrm, sec, rows, n_half, h, scale[c],
                             vref[c], pairs, singles, B, Binv, tol, budget, V[c], cl[c], dcl[c], gamma[c])
    res[c] = r
    iterations[c] = it
    stuck[c] = st


@njit(cache=True)
def _step_arrays(C, P, n, K, closure):
    L = 3 + K + (1 if closure else 0)
    nb = (n + _W - 1) // _W
    return (np.empty((C, P, 3)), np.empty((C, P, 3)), np.empty((C, n, 2, 3)), np.zeros(C * L * nb * 6 * _W),
            np.empty((C, P, n, 3)), np.empty((C, P, 3)),
            np.empty((C, n)), np.empty((C, n)), np.empty((C, n, 3)), np.empty((C, n)), np.empty((C, n)),
            np.empty((C, n)), np.empty((C, n)), np.empty(C), np.zeros(C, dtype=np.int64),
            np.zeros(C, dtype=np.bool_))


@njit(cache=True, nogil=True)
def fused_step_serial(R, X, v, w, speed, pts, te, a, b, dt, nodes, strength, closure, far_len, core, pairs,
                      singles, steady, ag, gg, chord, cdir, nrm, sec, rows, n_half, h, B, Binv, tol, budget):
    """One step of every case (see the section comment); returns
    kin (C, P, 3), shed (C, n, 2, 3), A_body (C, P, n, 3), v_fixed (C, P, 3) and the
    Newton state g, alpha, V, cl, dcl, gamma, scale, res, iterations, stuck."""
    C, P, n, K = R.shape[0], pts.shape[0], a.shape[0], nodes.shape[1]
    (points_in, kin, shed, lines, A_body, v_fixed, g, alpha, V, cl, dcl, gamma, scale, res, its,
     stuck) = _step_arrays(C, P, n, K, closure)
    L = 3 + K + (1 if closure else 0)
    nb = (n + _W - 1) // _W
    corep = np.zeros(nb * _W)
    corep[:n] = core
    for c in range(C):
        _step_setup(c, R, X, v, w, speed, pts, te, a, b, 0.5 * dt, nodes, far_len, closure, points_in, kin,
                    shed, lines, L, nb)
    cd0, cd1, ring, acc = _point_scratch(nb)
    for c in range(C):
        for i in range(P):
            _step_point(c, i, R, points_in, kin, lines, L, nb, n, strength, steady, corep, pairs, singles, A_body,
                        v_fixed, cd0, cd1, ring, acc)
        _step_newton(c, ag, gg, chord, speed, A_body, v_fixed, cdir, nrm, sec, rows, n_half, h, pairs, singles,
                     B, Binv, tol, budget, g, alpha, V, cl, dcl, gamma, scale, res, its, stuck)
    return kin, shed, A_body, v_fixed, g, alpha, V, cl, dcl, gamma, scale, res, its, stuck


@njit(cache=True, parallel=True, nogil=True)
def fused_step_parallel(R, X, v, w, speed, pts, te, a, b, dt, nodes, strength, closure, far_len, core, pairs,
                        singles, steady, ag, gg, chord, cdir, nrm, sec, rows, n_half, h, B, Binv, tol, budget):
    """`fused_step_serial` shared among the threads: with several cases, whole cases
    (even ones, then odd ones, so that the two halves of the range carry alike
    Newton work); with one, its points, then its Newton pass.  Every point and
    every case writes only its own rows (the same results)."""
    C, P, n, K = R.shape[0], pts.shape[0], a.shape[0], nodes.shape[1]
    (points_in, kin, shed, lines, A_body, v_fixed, g, alpha, V, cl, dcl, gamma, scale, res, its,
     stuck) = _step_arrays(C, P, n, K, closure)
    L = 3 + K + (1 if closure else 0)
    nb = (n + _W - 1) // _W
    corep = np.zeros(nb * _W)
    corep[:n] = core
    half = (C + 1) // 2
    if C > 1:
        for t in prange(C):
            c = 2 * t if t < half else 2 * (t - half) + 1
            _step_setup(c, R, X, v, w, speed, pts, te, a, b, 0.5 * dt, nodes, far_len, closure, points_in, kin,
                        shed, lines, L, nb)
            cd0, cd1, ring, acc = _point_scratch(nb)
            for i in range(P):
                _step_point(c, i, R, points_in, kin, lines, L, nb, n, strength, steady, corep, pairs, singles,
                            A_body, v_fixed, cd0, cd1, ring, acc)
            _step_newton(c, ag, gg, chord, speed, A_body, v_fixed, cdir, nrm, sec, rows, n_half, h, pairs,
                         singles, B, Binv, tol, budget, g, alpha, V, cl, dcl, gamma, scale, res, its, stuck)
    else:
        for c in range(C):
            _step_setup(c, R, X, v, w, speed, pts, te, a, b, 0.5 * dt, nodes, far_len, closure, points_in, kin,
                        shed, lines, L, nb)
        chunk = 8
        for t in prange((C * P + chunk - 1) // chunk):
            cd0, cd1, ring, acc = _point_scratch(nb)
            for cp in range(t * chunk, min((t + 1) * chunk, C * P)):
                c = cp // P
                _step_point(c, cp - c * P, R, points_in, kin, lines, L, nb, n, strength, steady, corep, pairs,
                            singles, A_body, v_fixed, cd0, cd1, ring, acc)
        for c in range(C):
            _step_newton(c, ag, gg, chord, speed, A_body, v_fixed, cdir, nrm, sec, rows, n_half, h, pairs,
                         singles, B, Binv, tol, budget, g, alpha, V, cl, dcl, gamma, scale, res, its, stuck)
    return kin, shed, A_body, v_fixed, g, alpha, V, cl, dcl, gamma, scale, res, its, stuck


@njit(cache=True)
def section_eval_panels(rows, n_half, h, index, alpha):
    """`section_eval` of angles alpha (C, n) at the panels' sections index (n,): cl, dcl/dalpha,
    cd, cm (C, n), and whether every angle was finite (if not, the values are not used)."""
    C, n = alpha.shape
    cl = np.empty((C, n))
    dcl = np.empty((C, n))
    cd = np.empty((C, n))
    cm = np.empty((C, n))
    for c in range(C):
        for j in range(n):
            a = alpha[c, j]
            if not math.isfinite(a):
                return cl, dcl, cd, cm, False
            cl[c, j], dcl[c, j], cd[c, j], cm[c, j] = _section(rows, n_half, h, index[j], a)
    return cl, dcl, cd, cm, True

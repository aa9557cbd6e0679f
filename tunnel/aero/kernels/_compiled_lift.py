"""Compiled (numba) section lift of the lifting line: the table, Kirchhoff's separation point,
the spread model's shared separation and the separation lag (`tunnel.aero.kernels._compiled`).

Each function repeats the operations of its numpy reference in their order and association
(``fastmath`` off), so on the same machine it gives the same values:

- `section_at`, `section_d2`: `tunnel.sections.tables.SectionSet.evaluate` and ``curvature``;
- `kirchhoff_at`: `tunnel.aero.dynamic_stall.KirchhoffSections.static` at one angle;
- `case_lift` / `lift_matrix`: the section lift of one case and its angle derivatives, as
  `tunnel.aero.lifting_line.Evaluator.lift` takes it: the table's, the spread model's
  (`tunnel.aero.stall_model.spread_lift`, with its held stall sides), the lag's
  (`tunnel.aero.dynamic_stall.SeparationLag.section_lift`) with the table's or the spread
  model's separation point as its input.  The spread model's row sums over the Gaussian
  are numpy's pairwise sums (`pairwise_sum`), the order ``np.sum(..., axis=-1)`` adds them in.

The lift model of a solve is ``lift`` (`tunnel.aero.lifting_line.lift_arguments` builds it):
None for the table's lift (the paper's and the regularised model's without memory), else one
tuple, of the same types for every other model:

    (spread, lag, held, mu_given, tau1 (n,), tau2 (n,): each panel's lag constants [chords]
     (empty without memory), attached_tol,
     kirchhoff (2, sections): alpha_0, cl_alpha,  stall (n, 4): alpha_stall_pos, cl there,
     alpha_stall_neg, cl there,  f_stall (n, 2),  order (n, n) int64,  weight (n, n),
     kernel (n, n),
     regime (C, n) int8,  f_old (C, n),  alpha_old (C, n),  ds (C, n),  mu (C, n))

``spread``: the spread model's separation (`SeparationSpread`); ``lag``: the separation lag of
the step (memory), its input the spread model's point if ``spread``; ``held``: the spread
model's stall sides held at ``regime`` (`tunnel.aero.stall_model.regimes`); ``mu_given``: the
regularised model's smoothing coefficient is the step's ``mu`` (memory), not a function of the
angle.  Per-case arrays a model does not use may have no columns.

numba compiles a kernel once per type of its arguments, so the two kinds are two signatures:
the functions below that read ``lift`` are chosen on its type when a kernel is compiled
(`numba.extending.overload`: `lift_table`, `lift_coupled`, `lift_mu_given`, `lift_mu` and the
models' lift, `_model_lift` / `_model_matrix`), and a table's solve compiles none of the spread
model's, Kirchhoff's or the lag's code.  The models' own lift (`_models_case_lift`,
`_models_lift_matrix`) is a plain function, not inlined in numba's IR: an inlined function is
typed and lowered again at each call site (six: the Newton's residual and Jacobian, the
relaxation's residual and sweep, the transient's), which made a spread model's first
compile about 30 s longer; LLVM may still inline it.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, types
from numba.extending import overload

# numba's own thread pool rather than GNU OpenMP: OpenMP does not survive a
# fork, and the batch runner's local workers are forked processes
numba.config.THREADING_LAYER = "workqueue"

TWO_PI = 2.0 * math.pi

#: rows of the scratch `case_lift` and `lift_matrix` take (`lift_scratch`)
SCRATCH_ROWS = 30


@njit(cache=True, inline="always")
def table_row(rows, n_half, h, index, alpha):
    """The table row of one section at one angle, the position in its interval and whether
    the angle is negative (its mirrored curve), as `tunnel.sections.tables.SectionSet._locate`."""
    r = alpha - TWO_PI * np.rint(alpha / TWO_PI)
    x = abs(r)
    u = x / h
    j = min(math.floor(u), n_half - 1)
    s = u - j
    neg = r < 0.0
    return rows[index * (2 * n_half) + (n_half if neg else 0) + int(j)], s, neg


@njit(cache=True, inline="always")
def section_at(rows, n_half, h, index, alpha):
    """cl, dcl/dalpha, cd, cm of one section at one angle (as `SectionSet.evaluate`; NaN for a
    non-finite angle, as there)."""
    if not math.isfinite(alpha):
        return math.nan, math.nan, math.nan, math.nan
    c, s, neg = table_row(rows, n_half, h, index, alpha)
    cl_t = c[0] + s * (c[1] + s * (c[2] + s * c[3]))
    dcl = c[4] + s * (c[5] + s * c[6])
    cd = c[7] + s * (c[8] + s * (c[9] + s * c[10]))
    cm_t = c[11] + s * (c[12] + s * (c[13] + s * c[14]))
    if neg:
        return -cl_t, dcl, cd, -cm_t
    return cl_t, dcl, cd, cm_t


@njit(cache=True, inline="always")
def section_d2(rows, n_half, h, index, alpha):
    """d2 cl / d alpha2 of one section at one angle (as `tunnel.sections.tables.SectionSet.curvature`)."""
    if not math.isfinite(alpha):
        return math.nan
    c, s, neg = table_row(rows, n_half, h, index, alpha)
    d2 = (c[5] + 2.0 * s * c[6]) / h
    return -d2 if neg else d2


@njit(cache=True)
def kirchhoff_at(rows, n_half, h, i, a, alpha_0, cl_alpha, attached_tol):
    """`tunnel.aero.dynamic_stall.KirchhoffSections.static` of section i at angle a: f, df, cl,
    dcl, delta, ddelta, with its operations in its order."""
    half_pi = 0.5 * math.pi
    cl, dcl, _, _ = section_at(rows, n_half, h, i, a)
    cla = cl_alpha[i]
    x = (a - alpha_0[i] + math.pi) % (2.0 * math.pi) - math.pi
    forward = abs(x) <= half_pi
    cl_inv = cla * x
    if cl_inv != 0.0:
        r = cl / cl_inv
        dr = (dcl * cl_inv - cl * cla) / (cl_inv * cl_inv)
    else:
        r = 1.0
        dr = 0.0
    sign = 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)
    full = forward and ((r >= 1.0) or ((cl - cl_inv) * sign >= -attached_tol))
    mid = forward and not full and r > 0.25 and r < 1.0
    sr = math.sqrt(r) if mid else 1.0
    q = 2.0 * sr - 1.0
    dq = dr / sr if mid else 0.0
    onep = 1.0 + q
    g = (3.0 + q) / (4.0 * onep)
    dg = -1.0 / (2.0 * (onep * onep))
    if not forward:
        return 0.0, 0.0, cl, dcl, 0.0, 0.0
    if full:
        return 1.0, 0.0, cl, dcl, 0.5 * cl_inv, 0.5 * cla
    if mid:
        return q * q, 2.0 * q * dq, cl, dcl, cl_inv * g, cla * g + cl_inv * dg * dq
    return 0.0, 0.0, cl, dcl, cl_inv - cl, cla - dcl


@njit(cache=True)
def _pairwise_block(a, lo, n):
    """numpy's pairwise sum of at most 128 terms (`pairwise_sum`)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0 = a[lo]
    r1 = a[lo + 1]
    r2 = a[lo + 2]
    r3 = a[lo + 3]
    r4 = a[lo + 4]
    r5 = a[lo + 5]
    r6 = a[lo + 6]
    r7 = a[lo + 7]
    i = 8
    while i < n - (n % 8):
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


#: the levels of numpy's halving tree `pairwise_sum` can walk: any length that fits in memory
PAIRWISE_LEVELS = 64


@njit(cache=True)
def pairwise_nodes():
    """The scratch of `pairwise_sum`: a stack of the halving tree's nodes (lo, n, whether the
    right half is the one being summed) and their left halves' sums."""
    return np.empty((PAIRWISE_LEVELS, 3), np.int64), np.empty(PAIRWISE_LEVELS)


@njit(cache=True)
def pairwise_sum(a, lo, n, nodes, left):
    """sum(a[lo:lo + n]) in numpy's pairwise order (`np.add.reduce` along a contiguous axis):
    below 8 terms one after the other; up to 128 in eight interleaved partial sums,
    ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7)), then the rest; above, the two halves
    (the first a multiple of 8 long) summed so and added, left + right.  numba's on-disk cache
    does not hold a recursive function, so the halving tree is walked depth first, its nodes
    on a stack (``nodes``, ``left``: `pairwise_nodes`)."""
    if n <= 128:
        return _pairwise_block(a, lo, n)
    nodes[0, 0] = lo
    nodes[0, 1] = n
    top = 0
    while True:
        m = nodes[top, 1]
        if m > 128:  # a node: its left half first
            n2 = m // 2
            n2 -= n2 % 8
            nodes[top, 2] = 0
            nodes[top + 1, 0] = nodes[top, 0]
            nodes[top + 1, 1] = n2
            top += 1
            continue
        value = _pairwise_block(a, nodes[top, 0], m)
        top -= 1
        while top >= 0 and nodes[top, 2]:  # both halves known: the node's sum, up the tree
            value = left[top] + value
            top -= 1
        if top < 0:
            return value
        left[top] = value  # the left half known: the right half next
        nodes[top, 2] = 1
        n2 = nodes[top, 1] // 2
        n2 -= n2 % 8
        nodes[top + 1, 0] = nodes[top, 0] + n2
        nodes[top + 1, 1] = nodes[top, 1] - n2
        top += 1


@njit(cache=True, inline="always")
def lift_scratch(n):
    """Scratch rows for `case_lift` and `lift_matrix` (SCRATCH_ROWS x n)."""
    return np.empty((SCRATCH_ROWS, n))


@njit(cache=True)
def _deficit(lift, c, sec, rows, n_half, h, alpha, st, d, dd, lag, terms, use_regime):
    """`tunnel.aero.stall_model._shared_deficit` of one case at angles ``alpha`` (n,): Kirchhoff's
    static quantities at the wrapped angles into ``st`` (6 rows: f, df, cl, dcl, delta,
    ddelta), the deficit d, its slope dd (0 between the stalls) and the separation point's
    departure d - G d into ``lag``; ``terms``: scratch of one row."""
    kirch, stall, f_stall, order, weight = lift[7], lift[8], lift[9], lift[10], lift[11]
    regime = lift[13]
    tol = lift[6]
    n = alpha.shape[0]
    for j in range(n):
        r = alpha[j] - TWO_PI * np.rint(alpha[j] / TWO_PI)
        f, df, cl, dcl, delta, ddelta = kirchhoff_at(rows, n_half, h, sec[j], r, kirch[0], kirch[1], tol)
        st[0, j] = f
        st[1, j] = df
        st[2, j] = cl
        st[3, j] = dcl
        st[4, j] = delta
        st[5, j] = ddelta
        if use_regime:
            up = regime[c, j] > 0
            down = regime[c, j] < 0
        else:
            up = r > stall[j, 0]
            down = r < stall[j, 2]
        if up or down:
            d[j] = (f_stall[j, 0] if up else f_stall[j, 1]) - f
            dd[j] = -df
        else:
            d[j] = 0.0
            dd[j] = 0.0
    nodes, left = pairwise_nodes()
    for i in range(n):
        for k in range(n):
            terms[k] = weight[i, k] * d[order[i, k]]
        lag[i] = d[i] - pairwise_sum(terms, 0, n, nodes, left)


@njit(cache=True, inline="always")
def _lag_weights(ds, tau):
    """`tunnel.aero.dynamic_stall.lag_step`'s weights e, w_old, beta of one element."""
    if not tau > 0.0:
        return 0.0, 1.0 - 1.0, 1.0
    hh = ds / tau
    e = math.exp(-hh)
    one_minus_e = -math.expm1(-hh)
    beta = 1.0 - one_minus_e / hh if hh > 1e-4 else hh * (0.5 - hh / 6.0)
    return e, one_minus_e - beta, beta


@njit(cache=True, inline="always")
def _lagged_angles(lift, c, alpha, j):
    """The lag's input angles at the step's two ends (alpha_old and alpha_new less tau2 times the
    step's rate) and c = tau2 / ds (`SeparationLag.step`)."""
    tau2 = lift[5][j]
    a_old = lift[15][c, j]
    a_new = alpha[j]
    ds = lift[16][c, j]
    if tau2 > 0.0:
        rate = (a_new - a_old) / ds
        a_old, a_new = a_old - tau2 * rate, a_new - tau2 * rate
    return a_old, a_new, tau2 / ds


# ---------------------------------------------------------------------------- the lift chosen on its type
# ``lift`` None: the table's lift, known when the kernel is compiled; a tuple: the model's flags
# say at run time.  Each accessor below has one implementation per kind.


def _table_kind(lift) -> bool:
    """Whether the numba type ``lift`` is the table's lift (None)."""
    return isinstance(lift, (types.NoneType, types.Omitted))


def lift_table(lift):
    """Whether the lift is the table's alone (no spread model, no lag); compiled code only."""
    raise NotImplementedError("compiled code only")


@overload(lift_table, inline="always")
def _ol_lift_table(lift):
    if _table_kind(lift):
        return lambda lift: True
    return lambda lift: not lift[0] and not lift[1]


def lift_coupled(lift):
    """Whether the lift couples the panels' angles (the spread model); compiled code only."""
    raise NotImplementedError("compiled code only")


@overload(lift_coupled, inline="always")
def _ol_lift_coupled(lift):
    if _table_kind(lift):
        return lambda lift: False
    return lambda lift: lift[0]


def lift_mu_given(lift):
    """Whether the regularised model's smoothing coefficient is the step's (memory); compiled code only."""
    raise NotImplementedError("compiled code only")


@overload(lift_mu_given, inline="always")
def _ol_lift_mu_given(lift):
    if _table_kind(lift):
        return lambda lift: False
    return lambda lift: lift[3]


def lift_mu(lift, c, i):
    """The step's smoothing coefficient of case c at panel i (memory; 0 for the table's lift); compiled code only."""
    raise NotImplementedError("compiled code only")


@overload(lift_mu, inline="always")
def _ol_lift_mu(lift, c, i):
    if _table_kind(lift):
        return lambda lift, c, i: 0.0
    return lambda lift, c, i: lift[17][c, i]


def _model_lift(lift, c, sec, rows, n_half, h, alpha, cl, dcl, work):
    """`_models_case_lift` for a model's tuple, nothing for the table's lift; compiled code only."""
    raise NotImplementedError("compiled code only")


@overload(_model_lift, inline="always")
def _ol_model_lift(lift, c, sec, rows, n_half, h, alpha, cl, dcl, work):
    if _table_kind(lift):

        def nothing(lift, c, sec, rows, n_half, h, alpha, cl, dcl, work):
            return None

        return nothing

    def models(lift, c, sec, rows, n_half, h, alpha, cl, dcl, work):
        _models_case_lift(lift, c, sec, rows, n_half, h, alpha, cl, dcl, work)

    return models


def _model_matrix(lift, c, sec, rows, n_half, h, alpha, D, work):
    """`_models_lift_matrix` for a model's tuple, nothing for the table's lift; compiled code only."""
    raise NotImplementedError("compiled code only")


@overload(_model_matrix, inline="always")
def _ol_model_matrix(lift, c, sec, rows, n_half, h, alpha, D, work):
    if _table_kind(lift):

        def nothing(lift, c, sec, rows, n_half, h, alpha, D, work):
            return None

        return nothing

    def models(lift, c, sec, rows, n_half, h, alpha, D, work):
        _models_lift_matrix(lift, c, sec, rows, n_half, h, alpha, D, work)

    return models


@njit(cache=True, inline="always")
def case_lift(lift, c, sec, rows, n_half, h, alpha, cl, dcl, work):
    """The section lift cl (n,) of case c at angles ``alpha`` and d cl_i / d alpha_i into ``cl``,
    ``dcl``, as `tunnel.aero.lifting_line.Evaluator.lift` gives them (``work``: `lift_scratch`;
    ``lift`` None: the table's)."""
    if lift_table(lift):
        for j in range(alpha.shape[0]):
            cl[j], dcl[j], _, _ = section_at(rows, n_half, h, sec[j], alpha[j])
        return
    _model_lift(lift, c, sec, rows, n_half, h, alpha, cl, dcl, work)


@njit(cache=True, inline="always")
def lift_matrix(lift, c, sec, rows, n_half, h, alpha, D, work):
    """d cl_i / d alpha_j (n, n) of case c at angles ``alpha`` into ``D`` for the models whose lift
    couples the panels' angles (the spread model's, with or without the lag), as
    ``spread_lift(..., matrix=True)`` and ``SeparationLag.section_lift(..., matrix=True)``
    (nothing for the table's lift, whose matrix is diagonal: `case_lift`'s ``dcl``)."""
    _model_matrix(lift, c, sec, rows, n_half, h, alpha, D, work)


@njit(cache=True, error_model="numpy")
def _models_case_lift(lift, c, sec, rows, n_half, h, alpha, cl, dcl, work):
    """`case_lift` of a model's tuple (the spread model's, the lag's or the table's by its flags)."""
    n = alpha.shape[0]
    spread, lagged, held = lift[0], lift[1], lift[2]
    kirch, kernel = lift[7], lift[12]
    tau1, tol = lift[4], lift[6]
    if not spread and not lagged:
        for j in range(n):
            cl[j], dcl[j], _, _ = section_at(rows, n_half, h, sec[j], alpha[j])
        return
    if spread and not lagged:  # `stall_model.spread_lift`
        st = work[0:6]
        _deficit(lift, c, sec, rows, n_half, h, alpha, st, work[6], work[7], work[8], work[9], held)
        dd, lag = work[7], work[8]
        for j in range(n):
            cl[j] = st[2, j] + lag[j] * st[4, j]
            own = st[3, j] + lag[j] * st[5, j] + dd[j] * st[4, j]
            dcl[j] = own - st[4, j] * kernel[j, j] * dd[j]
        return
    f_old = lift[14]
    if not spread:  # `SeparationLag.section_lift` with the table's separation point
        for j in range(n):
            a_old, a_new, cc = _lagged_angles(lift, c, alpha, j)
            f_o, df_o, _, _, _, _ = kirchhoff_at(rows, n_half, h, sec[j], a_old, kirch[0], kirch[1], tol)
            f_n, df_n, _, _, _, _ = kirchhoff_at(rows, n_half, h, sec[j], a_new, kirch[0], kirch[1], tol)
            e, w_old, w_new = _lag_weights(lift[16][c, j], tau1[j])
            f_new = e * f_old[c, j] + w_old * f_o + w_new * f_n
            df = w_old * df_o * (-cc) + w_new * df_n * (1.0 - cc)
            f, sdf, scl, sdcl, delta, ddelta = kirchhoff_at(rows, n_half, h, sec[j], alpha[j], kirch[0], kirch[1], tol)
            lag = f_new - f
            cl[j] = scl + lag * delta
            dcl[j] = sdcl + (df - sdf) * delta + lag * ddelta
        return
    # the lag with the spread model's separation point as its input (`SeparationLag._spread_step`)
    a_old = work[20]
    a_new = work[21]
    cc = work[22]
    for j in range(n):
        a_old[j], a_new[j], cc[j] = _lagged_angles(lift, c, alpha, j)
    st_o = work[0:6]
    st_n = work[10:16]
    _deficit(lift, c, sec, rows, n_half, h, a_old, st_o, work[6], work[7], work[8], work[9], False)
    _deficit(lift, c, sec, rows, n_half, h, a_new, st_n, work[16], work[17], work[18], work[9], False)
    dd_o, lag_o, dd_n, lag_n = work[7], work[8], work[17], work[18]
    for j in range(n):
        e, w_old, w_new = _lag_weights(lift[16][c, j], tau1[j])
        u_old = st_o[0, j] + lag_o[j]
        u_new = st_n[0, j] + lag_n[j]
        f_new = e * f_old[c, j] + w_old * u_old + w_new * u_new
        own = w_old * (st_o[1, j] + dd_o[j]) * (-cc[j]) + w_new * (st_n[1, j] + dd_n[j]) * (1.0 - cc[j])
        g_old = dd_o[j] * (-cc[j])
        g_new = dd_n[j] * (1.0 - cc[j])
        df = own - kernel[j, j] * (w_old * g_old + w_new * g_new)
        f, sdf, scl, sdcl, delta, ddelta = kirchhoff_at(rows, n_half, h, sec[j], alpha[j], kirch[0], kirch[1], tol)
        lag = f_new - f
        cl[j] = scl + lag * delta
        dcl[j] = sdcl + (df - sdf) * delta + lag * ddelta


@njit(cache=True, error_model="numpy")
def _models_lift_matrix(lift, c, sec, rows, n_half, h, alpha, D, work):
    """`lift_matrix` of a model's tuple."""
    n = alpha.shape[0]
    lagged, held = lift[1], lift[2]
    kirch, kernel = lift[7], lift[12]
    tau1, tol = lift[4], lift[6]
    if not lagged:
        st = work[0:6]
        _deficit(lift, c, sec, rows, n_half, h, alpha, st, work[6], work[7], work[8], work[9], held)
        dd, lag = work[7], work[8]
        for i in range(n):
            for j in range(n):
                D[i, j] = -(st[4, i] * kernel[i, j] * dd[j])
        for i in range(n):
            own = st[3, i] + lag[i] * st[5, i] + dd[i] * st[4, i]
            D[i, i] = D[i, i] + own
        return
    f_old = lift[14]
    a_old = work[20]
    a_new = work[21]
    cc = work[22]
    for j in range(n):
        a_old[j], a_new[j], cc[j] = _lagged_angles(lift, c, alpha, j)
    st_o = work[0:6]
    st_n = work[10:16]
    _deficit(lift, c, sec, rows, n_half, h, a_old, st_o, work[6], work[7], work[8], work[9], False)
    _deficit(lift, c, sec, rows, n_half, h, a_new, st_n, work[16], work[17], work[18], work[9], False)
    dd_o, lag_o, dd_n, lag_n = work[7], work[8], work[17], work[18]
    w_o = work[23]
    w_n = work[24]
    g_o = work[25]
    g_n = work[26]
    f_new = work[27]
    own = work[28]
    for j in range(n):
        e, w_old, w_new = _lag_weights(lift[16][c, j], tau1[j])
        w_o[j] = w_old
        w_n[j] = w_new
        f_new[j] = e * f_old[c, j] + w_old * (st_o[0, j] + lag_o[j]) + w_new * (st_n[0, j] + lag_n[j])
        own[j] = w_old * (st_o[1, j] + dd_o[j]) * (-cc[j]) + w_new * (st_n[1, j] + dd_n[j]) * (1.0 - cc[j])
        g_o[j] = dd_o[j] * (-cc[j])
        g_n[j] = dd_n[j] * (1.0 - cc[j])
    for i in range(n):
        for j in range(n):
            D[i, j] = -(w_o[i] * kernel[i, j] * g_o[j] + w_n[i] * kernel[i, j] * g_n[j])
        D[i, i] = D[i, i] + own[i]
    for i in range(n):
        f, sdf, scl, sdcl, delta, ddelta = kirchhoff_at(rows, n_half, h, sec[i], alpha[i], kirch[0], kirch[1], tol)
        lag = f_new[i] - f
        dcl = sdcl + (D[i, i] - sdf) * delta + lag * ddelta
        for j in range(n):
            D[i, j] = delta * D[i, j]
        D[i, i] = dcl

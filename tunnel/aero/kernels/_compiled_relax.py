"""Compiled (numba) relaxation of the lifting line: `tunnel.aero.lifting_line._relax`, the same bits.

The classical under-relaxed fixed-point iteration on the circulation is the fallback of a step
whose Newton iteration fails (three of them, of up to 400 sweeps each, in the fallback chain
and in every flip of the branch search).  In numpy each sweep is some forty calls on small
arrays; a post-stall step that goes through the chain spends most of its time there.

The sweep is chaotic where it wanders (docs/notes/solver.md section 5): the solution it lands
in depends on every bit of every sweep.  So this kernel is not a close copy but the same
computation: every operation of the numpy residual (`Evaluator.residual`) and sweep, in the
same order and association.  In particular the induced velocity sums each mirror pair first,
the pair sums onto zero in pair order, then the panels in the mirror plane onto zero in order,
the two added last (`tunnel.aero.induction.mirror_sum`; the compiled Newton's `_residual`
adds the panels in the mirror plane onto the pair sums instead, which is why it is not used
here).  The lift is `case_lift` (`tunnel.aero.kernels._compiled_lift`), which repeats the
section tables', the spread model's and the separation lag's numpy operations.  The
regularised model's smoothing is not here: its relaxations run in numpy.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit

# numba's own thread pool rather than GNU OpenMP: OpenMP does not survive a
# fork, and the batch runner's local workers are forked processes
numba.config.THREADING_LAYER = "workqueue"

from tunnel.aero.kernels._compiled_lift import case_lift, lift_scratch
from tunnel.aero.kernels._compiled_newton import wrap_angle

TWO_PI = 2.0 * math.pi


@njit(cache=True, error_model="numpy")
def _residual_numpy_order(
    g, alpha, vfix, A, cdir, nrm, sec, rows, n_half, h, scale, vref, pairs, singles,
    shift, has_shift, lift, c, out, work, lift_known,
):  # fmt: skip
    """`Evaluator.residual` of case c at (g, alpha): F1, F2, the flow and the velocity into
    ``out`` (f1, f2, uc, un, vn, cl, dcl, gamma (n,) and V (n, 3)); returns the max-norm
    ``max(max |F1|, max |F2|)`` of `lifting_line._norm`, NaN if any part is NaN (numpy's max).
    ``lift_known``: ``out``'s cl and dcl already hold the lift at ``alpha`` (`case_lift`'s, a
    function of the angles alone), which is then not evaluated again."""
    f1, f2, uc, un, vn, cl, dcl, gamma, V = out
    n = g.shape[0]
    for j in range(n):
        gamma[j] = g[j] * scale[j]
    n_pairs = pairs.shape[0]
    n_singles = singles.shape[0]
    for i in range(n):
        for k in range(3):
            s = 0.0
            for p in range(n_pairs):
                left, right = pairs[p, 0], pairs[p, 1]
                s += A[i, left, k] * gamma[left] + A[i, right, k] * gamma[right]
            if n_singles:
                t = 0.0
                for q in range(n_singles):
                    j = singles[q]
                    t += A[i, j, k] * gamma[j]
                s = s + t
            V[i, k] = vfix[i, k] + s
    if not lift_known:
        case_lift(lift, c, sec, rows, n_half, h, alpha, cl, dcl, work)
    m1 = -math.inf
    m2 = -math.inf
    nan = False
    for i in range(n):
        uc[i] = -(V[i, 0] * cdir[i, 0] + V[i, 1] * cdir[i, 1] + V[i, 2] * cdir[i, 2])
        un[i] = V[i, 0] * nrm[i, 0] + V[i, 1] * nrm[i, 1] + V[i, 2] * nrm[i, 2]
        vn[i] = math.sqrt(uc[i] * uc[i] + un[i] * un[i])
        f1[i] = g[i] - vn[i] * cl[i] / vref
        a = alpha[i] - cl[i] / TWO_PI - math.atan2(un[i], uc[i])
        if has_shift:
            a = a - shift[i]
        f2[i] = wrap_angle(a)
        a1, a2 = abs(f1[i]), abs(f2[i])
        nan = nan or a1 != a1 or a2 != a2
        m1 = max(m1, a1)
        m2 = max(m2, a2)
    if nan:
        return math.nan
    return max(m1, m2)


@njit(cache=True, nogil=True, error_model="numpy")
def relax_batch(
    g,
    alpha,
    vfix,
    A,
    cdir,
    nrm,
    sec,
    rows,
    n_half,
    h,
    scale,
    vref,
    pairs,
    singles,
    chord,
    shift,
    has_shift,
    lift,
    which,
    n_iter,
    omega,
    iterations,
    g_out,
    alpha_out,
    flow_out,
    V_out,
    res_out,
):
    """`tunnel.aero.lifting_line._relax` of the cases ``which`` (indices into the case axis of
    g, alpha (C, n), vfix (C, n, 3), A (C, n, n, 3), scale (C, n), vref (C,), shift (C, n)):
    each case from its own (g, alpha), sweep after sweep, until the sweep that starts within
    1e-3 of its solution or ``n_iter`` sweeps, its ``iterations`` counted; then its residual
    at the state reached.  Row k of the outputs is case which[k]: g_out, alpha_out (K, n),
    flow_out (K, 8, n: f1, f2, uc, un, vn, cl, dcl, gamma), V_out (K, n, 3), res_out (K,)."""
    n = g.shape[1]
    work = lift_scratch(n)
    a_new = np.empty(n)
    a_lift = np.empty(n)
    for k in range(which.shape[0]):
        c = which[k]
        gs, als = g_out[k], alpha_out[k]
        for j in range(n):
            gs[j] = g[c, j]
            als[j] = alpha[c, j]
        flow = flow_out[k]
        out = (flow[0], flow[1], flow[2], flow[3], flow[4], flow[5], flow[6], flow[7], V_out[k])
        uc, un, vn, cl, dcl, gamma = flow[2], flow[3], flow[4], flow[5], flow[6], flow[7]
        stopped = False
        # the flow's cl, dcl hold the lift at als (the last sweep's, at its new angles); False,
        # typed as a run-time bool: a literal False would have numba compile the residual for
        # it too, a second signature of the same code (1.7 s of a first run)
        known = n < 0
        for sweep in range(n_iter + 1):  # the residual at each state, the last one the result's
            worst = _residual_numpy_order(
                gs, als, vfix[c], A[c], cdir, nrm, sec, rows, n_half, h, scale[c], vref[c], pairs, singles,
                shift[c], has_shift, lift, c, out, work, known,
            )  # fmt: skip
            if stopped or sweep == n_iter:
                res_out[k] = worst
                break
            known = True
            for j in range(n):
                a = math.atan2(un[j], uc[j]) + gamma[j] / (math.pi * chord[j] * vn[j])
                if has_shift:
                    a = a + shift[c, j]
                a_new[j] = a
                finite = math.isfinite(a)
                known = known and finite
                a_lift[j] = a if finite else 0.0
            # the residual's cl, dcl are not read again: the sweep's lift takes their place, and
            # with every new angle finite it is the next residual's (the same function of the
            # same angles, so the same bits), which then does not evaluate it again
            case_lift(lift, c, sec, rows, n_half, h, a_lift, cl, dcl, work)
            for j in range(n):
                gs[j] = gs[j] + omega * (vn[j] * cl[j] / vref[c] - gs[j])
                als[j] = a_new[j]
            iterations[c] += 1
            stopped = worst <= 1e-3  # the sweep started within 1e-3: the next state is the result

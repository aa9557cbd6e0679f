"""Compiled (numba) Newton iteration of the lifting line, case by case (`tunnel.aero.kernels._compiled`).

The same residual, analytic Jacobian, mirror-adapted basis, line search and
Levenberg-Marquardt fallback as `tunnel.aero.lifting_line`, with the section lift of every
stall model and separation option (`tunnel.aero.kernels._compiled_lift`: the ``lift`` tuple
each function below takes, and the case ``c`` its per-case arrays are read at).

What a model does not use is not compiled: the table's lift is ``lift`` None, the smoothing
of the regularised model is reached through overloads chosen on the type of its arrays
(None for the other models), so the paper model's Newton has none of that code.  The
products and solves are `tunnel.aero.kernels._compiled_linalg`'s (numba's BLAS and LAPACK
entries, the same bits as ``np.dot`` and ``np.linalg.solve`` there).  ``newton_case``, the
Jacobian and the influence dots are inlined in numba's IR (one call site each); the small
helpers are plain functions, typed once per signature (an inlined call is typed at every
call site) and left to LLVM to inline.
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

from tunnel.aero.kernels._compiled_lift import (
    case_lift,
    lift_coupled,
    lift_matrix,
    lift_mu,
    lift_mu_given,
    lift_scratch,
    section_d2,
)
from tunnel.aero.kernels._compiled_linalg import gram, in_basis, mat_t_vec, mat_vec, solve

TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _negated(x):
    """-x in place (numpy's negation, bit for bit), returned."""
    for j in range(x.shape[0]):
        x[j] = -x[j]
    return x


@njit(cache=True)
def _put(dst, src):
    """``dst[:] = src`` for 1-d arrays of one length, element by element (numba's slice
    assignment brings its shape check, whose error message alone costs seconds of compile)."""
    for j in range(src.shape[0]):
        dst[j] = src[j]


@njit(cache=True)
def _put3(dst, src):
    """``dst[:, :] = src`` for (n, 3) arrays, element by element (as `_put`)."""
    for j in range(src.shape[0]):
        for k in range(3):
            dst[j, k] = src[j, k]


@njit(cache=True)
def _stall_slope(reg, i, alpha, cl, dcl, d2):
    """The regularised model's post-stall slope m and dm/dalpha at panel i
    (`tunnel.aero.stall_model.stall_slope`); ``reg[i]`` = c^2, alpha_stall_pos, cl there,
    alpha_stall_neg, cl there."""
    r = alpha - TWO_PI * np.rint(alpha / TWO_PI)
    sec = 0.0
    dsec = 0.0
    if r > reg[i, 1]:
        da = r - reg[i, 1]
        sec = (cl - reg[i, 2]) / da
        dsec = (dcl - sec) / da
    elif r < reg[i, 3]:
        da = r - reg[i, 3]
        sec = (cl - reg[i, 4]) / da
        dsec = (dcl - sec) / da
    if -dcl >= -sec:
        m = -dcl
        dm = -d2
    else:
        m = -sec
        dm = -dsec
    if m > 0.0:
        return m, dm
    return 0.0, 0.0


@njit(cache=True)
def _second_difference(gamma, nbr, nbc, i):
    """The regularised model's spanwise second difference of Gamma at panel i
    (`lifting_line._Evaluator._second_difference`)."""
    left = gamma[nbr[i, 0]] - gamma[i] if nbr[i, 0] >= 0 else 0.0
    right = gamma[nbr[i, 1]] - gamma[i] if nbr[i, 1] >= 0 else 0.0
    return nbc[i, 0] * left + nbc[i, 1] * right


@njit(cache=True)
def _wrap(a):
    """`tunnel.aero.lifting_line._wrap`: odd in floating point, (a + pi) mod 2 pi - pi for |a| < 4 - pi."""
    if a < 0.0:
        return -((-a + math.pi) % TWO_PI - math.pi)
    return (a + math.pi) % TWO_PI - math.pi


#: `_wrap` for the other kernel modules (the relaxation's, `tunnel.aero.kernels._compiled_relax`).
wrap_angle = _wrap


# ---------------------------------------------------------------------------- the regularised model's smoothing
# Compiled only where the smoothing's arrays are given: the other models pass ``reg``, ``nbr`` and
# ``nbc`` None (`tunnel.aero.lifting_line.smoothing_kernel_arguments`), and the overloads below
# are then nothing.


@njit(cache=True)
def _smoothed_residual(f, g, alpha, cl, dcl, gamma, scale, vref, uc, un, vn, shift, kreg, reg, nbr, nbc, lift, c):
    """The regularised stall model's smoothing in the residual ``f`` of case c, only past the
    stall, in F1 and in the panel's own induced angle in F2 (`lifting_line.Evaluator._smoothed`);
    with memory its coefficient is the step's (`Evaluator.step_coefficient`)."""
    n = g.shape[0]
    for i in range(n):
        if lift_mu_given(lift):
            mu = lift_mu(lift, c, i)
        else:
            m, _ = _stall_slope(reg, i, alpha[i], cl[i], dcl[i], 0.0)
            mu = kreg * reg[i, 0] * m
        if mu > 0.0:
            t = mu * _second_difference(gamma, nbr, nbc, i) / scale[i]
            f[i] = f[i] - t
            f[n + i] = _wrap(
                alpha[i] - (cl[i] / TWO_PI + t * vref / (TWO_PI * vn[i])) - math.atan2(un[i], uc[i]) - shift[i]
            )


@njit(cache=True)
def _smoothed_jacobian(
    J, ac, an, scale, vref, uc, un, vn, cl, dcl, alpha, gamma, sec, rows, n_half, h, kreg, reg, nbr, nbc, lift, c
):
    """The regularised stall model's smoothing in the Jacobian ``J`` of case c
    (`lifting_line.Evaluator._smoothing_jacobian`; with memory the step's coefficient, derivative 0)."""
    n = uc.shape[0]
    for i in range(n):
        if lift_mu_given(lift):
            mu = lift_mu(lift, c, i)
            dm = 0.0
        else:
            d2 = section_d2(rows, n_half, h, sec[i], alpha[i])
            m, dm = _stall_slope(reg, i, alpha[i], cl[i], dcl[i], d2)
            mu = kreg * reg[i, 0] * m
        if mu > 0.0:
            q = vref / (TWO_PI * vn[i])
            D = _second_difference(gamma, nbr, nbc, i)
            t = mu * D / scale[i]
            for j in range(n):
                dvn = (uc[i] * ac[i, j] + un[i] * an[i, j]) / vn[i] * scale[j]
                J[n + i, j] = J[n + i, j] + (t * q / vn[i]) * dvn
            for side in range(2):
                j = nbr[i, side]
                if j >= 0:
                    J[i, j] = J[i, j] - mu * nbc[i, side] * scale[j] / scale[i]
                    J[n + i, j] = J[n + i, j] - q * mu * nbc[i, side] * scale[j] / scale[i]
            J[i, i] = J[i, i] + mu * (nbc[i, 0] + nbc[i, 1])
            J[n + i, i] = J[n + i, i] + q * mu * (nbc[i, 0] + nbc[i, 1])
            dmu = dm if lift_mu_given(lift) else kreg * reg[i, 0] * dm
            J[i, n + i] = J[i, n + i] - dmu * D / scale[i]
            J[n + i, n + i] = J[n + i, n + i] - q * dmu * D / scale[i]


def smoothed_residual(f, g, alpha, cl, dcl, gamma, scale, vref, uc, un, vn, shift, kreg, reg, nbr, nbc, lift, c):
    """`_smoothed_residual`, nothing where ``reg`` is None; compiled code only."""
    raise NotImplementedError("compiled code only")


@overload(smoothed_residual)
def _ol_smoothed_residual(f, g, alpha, cl, dcl, gamma, scale, vref, uc, un, vn, shift, kreg, reg, nbr, nbc, lift, c):
    if isinstance(reg, types.NoneType):
        return lambda f, g, alpha, cl, dcl, gamma, scale, vref, uc, un, vn, shift, kreg, reg, nbr, nbc, lift, c: None

    def impl(f, g, alpha, cl, dcl, gamma, scale, vref, uc, un, vn, shift, kreg, reg, nbr, nbc, lift, c):
        _smoothed_residual(f, g, alpha, cl, dcl, gamma, scale, vref, uc, un, vn, shift, kreg, reg, nbr, nbc, lift, c)

    return impl


def smoothed_jacobian(
    J, ac, an, scale, vref, uc, un, vn, cl, dcl, alpha, gamma, sec, rows, n_half, h, kreg, reg, nbr, nbc, lift, c
):
    """`_smoothed_jacobian`, nothing where ``reg`` is None; compiled code only."""
    raise NotImplementedError("compiled code only")


@overload(smoothed_jacobian)
def _ol_smoothed_jacobian(
    J, ac, an, scale, vref, uc, un, vn, cl, dcl, alpha, gamma, sec, rows, n_half, h, kreg, reg, nbr, nbc, lift, c
):
    if isinstance(reg, types.NoneType):

        def nothing(
            J,
            ac,
            an,
            scale,
            vref,
            uc,
            un,
            vn,
            cl,
            dcl,
            alpha,
            gamma,
            sec,
            rows,
            n_half,
            h,
            kreg,
            reg,
            nbr,
            nbc,
            lift,
            c,
        ):
            return None

        return nothing

    def impl(
        J, ac, an, scale, vref, uc, un, vn, cl, dcl, alpha, gamma, sec, rows, n_half, h, kreg, reg, nbr, nbc, lift, c
    ):
        _smoothed_jacobian(
            J,
            ac,
            an,
            scale,
            vref,
            uc,
            un,
            vn,
            cl,
            dcl,
            alpha,
            gamma,
            sec,
            rows,
            n_half,
            h,
            kreg,
            reg,
            nbr,
            nbc,
            lift,
            c,
        )

    return impl


@njit(cache=True)
def _residual(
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
    f,
    V,
    uc,
    un,
    vn,
    cl,
    dcl,
    gamma,
    kreg,
    reg,
    nbr,
    nbc,
    shift,
    lift,
    c,
    work,
):
    """The residual (F1 then F2 into ``f``) of case c at (g, alpha), the velocity and the
    lift on the way, and its max-norm (inf if any part is not finite)."""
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
    case_lift(lift, c, sec, rows, n_half, h, alpha, cl, dcl, work)
    for i in range(n):
        uc[i] = -(V[i, 0] * cdir[i, 0] + V[i, 1] * cdir[i, 1] + V[i, 2] * cdir[i, 2])
        un[i] = V[i, 0] * nrm[i, 0] + V[i, 1] * nrm[i, 1] + V[i, 2] * nrm[i, 2]
        vn[i] = math.sqrt(uc[i] * uc[i] + un[i] * un[i])
        f[i] = g[i] - vn[i] * cl[i] / vref
        f[n + i] = _wrap(alpha[i] - cl[i] / TWO_PI - math.atan2(un[i], uc[i]) - shift[i])
    if kreg > 0.0:
        # the regularised stall model's smoothing (nothing compiled for the other models)
        smoothed_residual(f, g, alpha, cl, dcl, gamma, scale, vref, uc, un, vn, shift, kreg, reg, nbr, nbc, lift, c)
    for m in range(2 * n):
        a = abs(f[m])
        if not a <= worst:
            worst = a if a == a else np.inf
    return worst


@njit(cache=True, inline="always")
def _influence_dots(A, cdir, nrm, ac, an):
    """d uc_i / d Gamma_j and d un_i / d Gamma_j (the same for every Newton iteration of a step)."""
    n = ac.shape[0]
    for i in range(n):
        for j in range(n):
            ac[i, j] = -(A[i, j, 0] * cdir[i, 0] + A[i, j, 1] * cdir[i, 1] + A[i, j, 2] * cdir[i, 2])
            an[i, j] = A[i, j, 0] * nrm[i, 0] + A[i, j, 1] * nrm[i, 1] + A[i, j, 2] * nrm[i, 2]


@njit(cache=True, inline="always")
def _jacobian(
    ac,
    an,
    scale,
    vref,
    uc,
    un,
    vn,
    cl,
    dcl,
    J,
    kreg,
    reg,
    nbr,
    nbc,
    alpha,
    gamma,
    sec,
    rows,
    n_half,
    h,
    lift,
    c,
    work,
    Dm,
):
    """The Jacobian of case c (`lifting_line.Evaluator.jacobian`); ``Dm``: (n, n) scratch for
    the lift's angle derivatives where it couples the panels (the spread model)."""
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
    if kreg > 0.0:
        # the regularised stall model's smoothing (nothing compiled for the other models)
        smoothed_jacobian(
            J,
            ac,
            an,
            scale,
            vref,
            uc,
            un,
            vn,
            cl,
            dcl,
            alpha,
            gamma,
            sec,
            rows,
            n_half,
            h,
            kreg,
            reg,
            nbr,
            nbc,
            lift,
            c,
        )
    if lift_coupled(lift):
        # the spread lift depends on every panel's angle (`Evaluator.jacobian`)
        lift_matrix(lift, c, sec, rows, n_half, h, alpha, Dm, work)
        for i in range(n):
            for j in range(n):
                J[i, n + j] = (-vn[i]) * Dm[i, j] / vref
                J[n + i, n + j] = (1.0 if i == j else 0.0) - Dm[i, j] / TWO_PI


@njit(cache=True, inline="always")
def newton_case(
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
    B,
    Binv,
    basis,
    tol,
    budget,
    V,
    cl,
    dcl,
    gamma,
    kreg,
    reg,
    nbr,
    nbc,
    shift,
    lift,
    c,
):
    """Damped Newton for one case, in place.  Returns (residual, iterations, stuck).

    A and vfix may have more rows than panels (the step's midpoints follow the
    control points); only the first n are read.  ``shift`` (n,): the control surfaces'
    angle offsets in F2 (zeros without them).  ``lift``: the lift model
    (`tunnel.aero.kernels._compiled_lift`), ``c`` the case's row in its per-case arrays."""
    n = g.shape[0]
    work = lift_scratch(n)
    Dm = np.empty((n, n)) if lift_coupled(lift) else np.empty((0, 0))
    f = np.empty(2 * n)
    uc = np.empty(n)
    un = np.empty(n)
    vn = np.empty(n)
    res = _residual(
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
        f,
        V,
        uc,
        un,
        vn,
        cl,
        dcl,
        gamma,
        kreg,
        reg,
        nbr,
        nbc,
        shift,
        lift,
        c,
        work,
    )
    if res <= tol:
        return res, 0, False
    ac = np.empty((n, n))
    an = np.empty((n, n))
    _influence_dots(A, cdir, nrm, ac, an)
    J = np.empty((2 * n, 2 * n))
    X = np.empty((2 * n, 2 * n))
    Jb = np.empty((2 * n, 2 * n))
    gt = np.empty(n)
    at = np.empty(n)
    ft = np.empty(2 * n)
    Vt = np.empty((n, 3))
    uct = np.empty(n)
    unt = np.empty(n)
    vnt = np.empty(n)
    clt = np.empty(n)
    dclt = np.empty(n)
    gamt = np.empty(n)
    its = 0
    mus = np.array([1e-6, 1e-4, 1e-2, 1e-1, 1.0, 10.0, 100.0])
    for _ in range(budget):
        if res <= tol:
            return res, its, False
        _jacobian(
            ac,
            an,
            scale,
            vref,
            uc,
            un,
            vn,
            cl,
            dcl,
            J,
            kreg,
            reg,
            nbr,
            nbc,
            alpha,
            gamma,
            sec,
            rows,
            n_half,
            h,
            lift,
            c,
            work,
            Dm,
        )
        Jb = in_basis(B, Binv, basis, J, X, Jb)
        rhs = _negated(mat_vec(B, f))
        step_b = solve(Jb, rhs)
        step = mat_vec(Binv, step_b)
        lam = 1.0
        accepted = False
        for _ls in range(12):
            for j in range(n):
                gt[j] = g[j] + lam * step[j]
                at[j] = alpha[j] + lam * step[n + j]
            nres = _residual(
                gt,
                at,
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
                ft,
                Vt,
                uct,
                unt,
                vnt,
                clt,
                dclt,
                gamt,
                kreg,
                reg,
                nbr,
                nbc,
                shift,
                lift,
                c,
                work,
            )
            if nres < res or nres <= tol:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            JtJ = gram(Jb)
            Jtf = mat_t_vec(Jb, rhs)
            sc = 0.0
            for m in range(2 * n):
                sc += JtJ[m, m]
            sc /= 2 * n
            for mu in mus:
                M = JtJ.copy()
                for m in range(2 * n):
                    M[m, m] += mu * sc
                st = mat_vec(Binv, solve(M, Jtf))
                for j in range(n):
                    gt[j] = g[j] + st[j]
                    at[j] = alpha[j] + st[n + j]
                nres = _residual(
                    gt,
                    at,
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
                    ft,
                    Vt,
                    uct,
                    unt,
                    vnt,
                    clt,
                    dclt,
                    gamt,
                    kreg,
                    reg,
                    nbr,
                    nbc,
                    shift,
                    lift,
                    c,
                    work,
                )
                if nres < res:
                    accepted = True
                    break
        its += 1
        if not accepted:
            return res, its, True
        _put(g, gt)
        _put(alpha, at)
        _put(f, ft)
        _put3(V, Vt)
        _put(uc, uct)
        _put(un, unt)
        _put(vn, vnt)
        _put(cl, clt)
        _put(dcl, dclt)
        _put(gamma, gamt)
        res = nres
    return res, its, False


@njit(cache=True, nogil=True)
def newton_batch_serial(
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
    B,
    Binv,
    basis,
    tol,
    budget,
    active,
    V,
    cl,
    dcl,
    gamma,
    res,
    iterations,
    stuck,
    kreg,
    reg,
    nbr,
    nbc,
    shift,
    lift,
):
    """`newton_case` for every active case (arrays with a leading case axis, updated in place),
    in one thread.

    Each case writes only its own rows, so calls on disjoint sets of active cases may run at
    once in several threads (the kernel releases the GIL; `tunnel.aero.kernels.in_threads`)
    with the results of one call on all of them.  The one compiled entry of the Newton
    iteration: the step's first pass (`tunnel.aero.influence.induce_fused`) and the fallbacks
    (`tunnel.aero.lifting_line`) call it."""
    for c in range(g.shape[0]):
        if not active[c]:
            continue
        r, it, st = newton_case(
            g[c],
            alpha[c],
            vfix[c],
            A[c],
            cdir,
            nrm,
            sec,
            rows,
            n_half,
            h,
            scale[c],
            vref[c],
            pairs,
            singles,
            B,
            Binv,
            basis,
            tol,
            budget,
            V[c],
            cl[c],
            dcl[c],
            gamma[c],
            kreg,
            reg,
            nbr,
            nbc,
            shift[c],
            lift,
            c,
        )
        res[c] = r
        iterations[c] += it
        stuck[c] = st


# ---------------------------------------------------------------------------- the velocity-component form
# `tunnel.aero.lifting_line.Evaluator.components`: the same equations written with the
# velocity's components along and across the direction theta = alpha - cl / (2 pi) the panel's
# flow takes at a solution, linear in the circulation (docs/theory.md section 2, "Narrow panels").


@njit(cache=True)
def _components(g, alpha, uc, un, cl, vref, shift, fc):
    """The component form of case's residual into ``fc`` (F1 then F2) from the velocity and lift
    of `_residual`, and its max-norm (inf if not finite)."""
    n = g.shape[0]
    worst = 0.0
    for i in range(n):
        th = alpha[i] - cl[i] / TWO_PI - shift[i]
        cs = math.cos(th)
        sn = math.sin(th)
        fc[i] = g[i] - (uc[i] * cs + un[i] * sn) * cl[i] / vref
        fc[n + i] = (uc[i] * sn - un[i] * cs) / vref
    for m in range(2 * n):
        a = abs(fc[m])
        if not a <= worst:
            worst = a if a == a else np.inf
    return worst


@njit(cache=True)
def _component_jacobian(ac, an, scale, vref, uc, un, cl, dcl, alpha, shift, J, coupled, Dm):
    """The Jacobian of `_components` (`Evaluator.component_jacobian`); ``coupled``: the lift's
    angle derivatives are the full ``Dm`` (the spread model), else the diagonal ``dcl``."""
    n = uc.shape[0]
    for i in range(n):
        th = alpha[i] - cl[i] / TWO_PI - shift[i]
        cs = math.cos(th)
        sn = math.sin(th)
        p = uc[i] * cs + un[i] * sn
        q = un[i] * cs - uc[i] * sn
        for j in range(n):
            J[i, j] = (1.0 if i == j else 0.0) - (cl[i] / vref) * ((cs * ac[i, j] + sn * an[i, j]) * scale[j])
            J[n + i, j] = (sn * ac[i, j] - cs * an[i, j]) * scale[j] / vref
            if coupled:
                d = Dm[i, j]
                dth = (1.0 if i == j else 0.0) - d / TWO_PI
                J[i, n + j] = -(q * dth * cl[i] + p * d) / vref
                J[n + i, n + j] = p * dth / vref
            else:
                J[i, n + j] = 0.0
                J[n + i, n + j] = 0.0
        if not coupled:
            dth = 1.0 - dcl[i] / TWO_PI
            J[i, n + i] = -(q * dth * cl[i] + p * dcl[i]) / vref
            J[n + i, n + i] = p * dth / vref


@njit(cache=True)
def newton_components_case(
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
    B,
    Binv,
    basis,
    tol,
    budget,
    V,
    cl,
    dcl,
    gamma,
    kreg,
    reg,
    nbr,
    nbc,
    shift,
    lift,
    c,
):
    """`newton_case` on the velocity-component form (`_components`), in place: the Newton
    step and its line search on that form, convergence on the residual of the paper's form
    (`_residual`, the tolerance's).  Returns (residual, iterations, failed): failed when a
    line search finds no decrease, or the component form is solved where the paper's is not
    (its spurious root, the flow reversed at a panel)."""
    n = g.shape[0]
    work = lift_scratch(n)
    coupled = lift_coupled(lift)
    Dm = np.empty((n, n)) if coupled else np.empty((0, 0))
    f = np.empty(2 * n)
    fc = np.empty(2 * n)
    uc = np.empty(n)
    un = np.empty(n)
    vn = np.empty(n)
    res = _residual(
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
        f,
        V,
        uc,
        un,
        vn,
        cl,
        dcl,
        gamma,
        kreg,
        reg,
        nbr,
        nbc,
        shift,
        lift,
        c,
        work,
    )
    if res <= tol:
        return res, 0, False
    rc = _components(g, alpha, uc, un, cl, vref, shift, fc)
    ac = np.empty((n, n))
    an = np.empty((n, n))
    _influence_dots(A, cdir, nrm, ac, an)
    J = np.empty((2 * n, 2 * n))
    X = np.empty((2 * n, 2 * n))
    Jb = np.empty((2 * n, 2 * n))
    gt = np.empty(n)
    at = np.empty(n)
    ft = np.empty(2 * n)
    fct = np.empty(2 * n)
    Vt = np.empty((n, 3))
    uct = np.empty(n)
    unt = np.empty(n)
    vnt = np.empty(n)
    clt = np.empty(n)
    dclt = np.empty(n)
    gamt = np.empty(n)
    its = 0
    for _ in range(budget):
        if coupled:
            lift_matrix(lift, c, sec, rows, n_half, h, alpha, Dm, work)
        _component_jacobian(ac, an, scale, vref, uc, un, cl, dcl, alpha, shift, J, coupled, Dm)
        Jb = in_basis(B, Binv, basis, J, X, Jb)
        rhs = _negated(mat_vec(B, fc))
        step = mat_vec(Binv, solve(Jb, rhs))
        lam = 1.0
        accepted = False
        for _ls in range(12):
            for j in range(n):
                gt[j] = g[j] + lam * step[j]
                at[j] = alpha[j] + lam * step[n + j]
            nres = _residual(
                gt,
                at,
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
                ft,
                Vt,
                uct,
                unt,
                vnt,
                clt,
                dclt,
                gamt,
                kreg,
                reg,
                nbr,
                nbc,
                shift,
                lift,
                c,
                work,
            )
            nrc = _components(gt, at, uct, unt, clt, vref, shift, fct)
            if nrc < rc or nres <= tol:
                accepted = True
                break
            lam *= 0.5
        its += 1
        if not accepted:
            return res, its, True
        _put(g, gt)
        _put(alpha, at)
        _put3(V, Vt)
        _put(uc, uct)
        _put(un, unt)
        _put(cl, clt)
        _put(dcl, dclt)
        _put(gamma, gamt)
        _put(fc, fct)
        res = nres
        rc = nrc
        if res <= tol:
            return res, its, False
        if rc <= tol:  # the component form's spurious root: the flow reversed at a panel
            return res, its, True
    return res, its, True


@njit(cache=True, nogil=True)
def newton_components_batch(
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
    B,
    Binv,
    basis,
    tol,
    budget,
    V,
    cl,
    dcl,
    gamma,
    res,
    iterations,
    kreg,
    reg,
    nbr,
    nbc,
    shift,
    lift,
):
    """`newton_components_case` for every case (arrays with a leading case axis, in place), in
    one thread: the stage runs on the few cases the first Newton pass leaves."""
    for c in range(g.shape[0]):
        r, it, _ = newton_components_case(
            g[c],
            alpha[c],
            vfix[c],
            A[c],
            cdir,
            nrm,
            sec,
            rows,
            n_half,
            h,
            scale[c],
            vref[c],
            pairs,
            singles,
            B,
            Binv,
            basis,
            tol,
            budget,
            V[c],
            cl[c],
            dcl[c],
            gamma[c],
            kreg,
            reg,
            nbr,
            nbc,
            shift[c],
            lift,
            c,
        )
        res[c] = r
        iterations[c] = it

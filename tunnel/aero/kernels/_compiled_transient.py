"""Compiled (numba) pseudo-transient continuation of the lifting line, case by case: the
transient branch rule's iteration (`tunnel.aero.lifting_line.transient`, docs/theory.md
section 2, "When the continued branch ends").

Each pseudo-step is the numpy reference's: the residual of `_compiled_newton` (F1, F2, the
velocity and the lift of every stall model and separation option, the ``lift`` tuple of
`tunnel.aero.kernels._compiled_lift`), F2' (the angle equation with the panel's own
bound-vortex angle counted from the circulation), the Newton Jacobian's F1 rows
(`_compiled_newton._jacobian`, the spread model's coupled lift and the regularised model's
smoothing included) with (c_i / c_mean) / dtau added on the circulation diagonal, the rows of
F2', one solve in the mirror-adapted basis (`_compiled_linalg`: the products and LAPACK's
dgesv as the Newton calls them), and the same time-accurate phase, switched evolution
relaxation and abandonment from the residual history, each case on its own.

Loaded only when the transient rule runs (`tunnel.aero.kernels.transient_kernels`), so the
default path neither imports nor compiles it.  A case whose matrix LAPACK finds singular is
flagged and left where it was (the numpy reference, which takes a least-squares step there,
solves it again: `tunnel.aero.lifting_line._transient_compiled`).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit
from numba.np.linalg import F_INT_nptype  # LAPACK's integer (int32, int64 in an ILP64 build)

# numba's own thread pool rather than GNU OpenMP: OpenMP does not survive a
# fork, and the batch runner's local workers are forked processes
numba.config.THREADING_LAYER = "workqueue"

from tunnel.aero.kernels import _cache
from tunnel.aero.kernels import _compiled_lift as lift_kernels
from tunnel.aero.kernels import _compiled_linalg as linalg
from tunnel.aero.kernels import _compiled_newton as newton

TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _solve_or_singular(a, b):
    """`_compiled_linalg.solve` (the same Fortran-ordered copy and LAPACK dgesv call, so the
    same bits) that says rather than raises: (x, singular).  A matrix or right-hand side that
    is not finite gives NaN (numpy's solve gives a non-finite step there too: the trial point
    is then refused)."""
    n = a.shape[0]
    x = np.empty(n)
    finite = True
    for i in range(n):
        for j in range(n):
            if not np.isfinite(a[i, j]):
                finite = False
        if not np.isfinite(b[i]):
            finite = False
    if not finite:
        x[:] = np.nan
        return x, False
    f = np.empty((n, n))  # column j of a in row j: a in Fortran order
    for i in range(n):
        for j in range(n):
            f[j, i] = a[i, j]
    for i in range(n):
        x[i] = b[i]
    ipiv = np.empty(n, dtype=F_INT_nptype)
    r = linalg._gesv(linalg._D, n, 1, f.ctypes, n, ipiv.ctypes, x.ctypes, n)
    if r < 0 or f.size + ipiv.size != n * n + n:
        linalg._FATAL()
    return x, r > 0


@njit(cache=True)
def _angle_residual(g, alpha, uc, un, vn, vref, shift, fa):
    """F2' of one case into ``fa`` (`lifting_line._transient_angle`: alpha - g v_ref / (2 pi |V_N|)
    - (atan2(V.n, -V.c) + shift), wrapped)."""
    for i in range(g.shape[0]):
        own = g[i] * vref / (TWO_PI * vn[i])
        fa[i] = newton._wrap(alpha[i] - own - (math.atan2(un[i], uc[i]) + shift[i]))


@njit(cache=True)
def _norm2(f, fa):
    """max(|f[:n]|, |fa|) (the norm of F1 and F2'), inf if any part is not finite."""
    n = fa.shape[0]
    worst = 0.0
    for m in range(n):
        a = abs(f[m])
        if not a <= worst:
            worst = a if a == a else np.inf
    for m in range(n):
        a = abs(fa[m])
        if not a <= worst:
            worst = a if a == a else np.inf
    return worst


@njit(cache=True)
def _angle_rows(J, ac, an, scale, vref, g, uc, un, vn):
    """The rows of F2' in ``J`` (`lifting_line._transient_rows`): d F2'_i / d g_j and the identity
    in the angles."""
    n = g.shape[0]
    for i in range(n):
        k = vref / (TWO_PI * vn[i])
        w = g[i] * k / vn[i]
        for j in range(n):
            dvn = (uc[i] * ac[i, j] + un[i] * an[i, j]) / vn[i] * scale[j]
            datan = (uc[i] * an[i, j] - un[i] * ac[i, j]) / (vn[i] * vn[i]) * scale[j]
            J[n + i, j] = w * dvn - datan
            J[n + i, n + j] = 1.0 if i == j else 0.0
        J[n + i, i] = J[n + i, i] - k


@njit(cache=True)
def transient_case(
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
    mass,
    step,
    switch,
    budget,
    patience,
    step_max,
    refuse,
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
    """The transient of one case from (g, alpha), in place (`lifting_line.transient`, the same
    iteration).  Returns (residual, pseudo-steps, singular): the model's residual (F1, F2) at
    the last accepted state, and whether a pseudo-step's matrix was singular (the case then
    stops where it was)."""
    n = g.shape[0]
    work = lift_kernels.lift_scratch(n)
    Dm = np.empty((n, n)) if lift_kernels.lift_coupled(lift) else np.empty((0, 0))
    f = np.empty(2 * n)
    fa = np.empty(n)
    uc = np.empty(n)
    un = np.empty(n)
    vn = np.empty(n)
    res = newton._residual(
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
    _angle_residual(g, alpha, uc, un, vn, vref, shift, fa)
    r = _norm2(f, fa)
    ac = np.empty((n, n))
    an = np.empty((n, n))
    newton._influence_dots(A, cdir, nrm, ac, an)
    J = np.empty((2 * n, 2 * n))
    Jb = np.empty((2 * n, 2 * n))
    X = np.empty((2 * n, 2 * n))
    F = np.empty(2 * n)
    gt = np.empty(n)
    at = np.empty(n)
    ft = np.empty(2 * n)
    fat = np.empty(n)
    Vt = np.empty((n, 3))
    uct = np.empty(n)
    unt = np.empty(n)
    vnt = np.empty(n)
    clt = np.empty(n)
    dclt = np.empty(n)
    gamt = np.empty(n)
    dtau = step
    least = res
    since = 0.0  # pseudo-time since the least residual
    tau = 0.0
    its = 0
    while tau < budget:
        newton._jacobian(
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
        _angle_rows(J, ac, an, scale, vref, g, uc, un, vn)
        for i in range(n):
            J[i, i] = J[i, i] + mass[i] / dtau
            F[i] = f[i]
            F[n + i] = fa[i]
        Jb = linalg.in_basis(B, Binv, basis, J, X, Jb)
        rhs = newton._negated(linalg.mat_vec(B, F))
        sb, singular = _solve_or_singular(Jb, rhs)
        if singular:
            return res, its, True
        st = linalg.mat_vec(Binv, sb)
        for j in range(n):
            gt[j] = g[j] + st[j]
            at[j] = alpha[j] + st[n + j]
        tres = newton._residual(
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
        _angle_residual(gt, at, uct, unt, vnt, vref, shift, fat)
        tr = _norm2(ft, fat)
        its += 1
        tau += step  # the budgets count steps at the time-accurate step
        since += step
        accurate = r > switch  # time-accurate: every finite step taken, dtau fixed
        ok = np.isfinite(tr) and (tr < refuse * r or accurate)
        growth = r / tr if ok else 0.25
        if ok:
            newton._put(g, gt)
            newton._put(alpha, at)
            newton._put(f, ft)
            newton._put(fa, fat)
            newton._put3(V, Vt)
            newton._put(uc, uct)
            newton._put(un, unt)
            newton._put(vn, vnt)
            newton._put(cl, clt)
            newton._put(dcl, dclt)
            newton._put(gamma, gamt)
            res = tres
            r = tr
        if accurate and ok:
            dtau = step
        else:  # np.clip's order: the lower bound, then the upper
            d = dtau * growth
            lo = 1e-3 * step
            dtau = step_max if d > step_max else (lo if d < lo else d)
        if ok and tres < least:
            least = tres
            since = 0.0
        if res <= tol or not since < patience:
            break
    return res, its, False


@njit(cache=True, nogil=True)
def transient_batch(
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
    mass,
    step,
    switch,
    budget,
    patience,
    step_max,
    refuse,
    active,
    V,
    cl,
    dcl,
    gamma,
    res,
    iterations,
    singular,
    kreg,
    reg,
    nbr,
    nbc,
    shift,
    lift,
):
    """`transient_case` for every active case (arrays with a leading case axis, updated in
    place), in one thread.  Each case writes only its own rows, so calls on disjoint sets of
    cases may run at once in several threads (the kernel releases the GIL,
    `tunnel.aero.kernels.in_threads`) with the results of one call."""
    for c in range(g.shape[0]):
        if not active[c]:
            continue
        r, it, bad = transient_case(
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
            mass,
            step,
            switch,
            budget,
            patience,
            step_max,
            refuse,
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
        singular[c] = bad


# a damaged cache file is a miss, a failed write a notice (`tunnel.aero.kernels._cache`)
_cache.install(value for value in list(globals().values()) if isinstance(value, numba.core.registry.CPUDispatcher))

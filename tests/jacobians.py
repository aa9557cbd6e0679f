"""The Newton Jacobian's reference: central differences of the lifting-line residual."""

from __future__ import annotations

import numpy as np


def central_differences(ev, g, alpha, h: float = 1e-6) -> np.ndarray:
    """d(F1, F2) / d(Gamma, alpha) of ``ev.residual`` (`tunnel.aero.lifting_line.Evaluator`) at
    circulations ``g`` and angles ``alpha`` (C, n), by central differences of step ``h`` in
    each unknown: (C, 2n, 2n), the columns in the order of ``ev.jacobian`` (the n
    circulations, then the n angles).  The error is truncation h^2 |F'''| / 6 plus
    round-off 1e-16 |F| / h."""
    n = g.shape[1]
    fd = np.empty((g.shape[0], 2 * n, 2 * n))
    for k in range(2 * n):
        dg, da = np.zeros_like(g), np.zeros_like(alpha)
        (dg if k < n else da)[:, k % n] = h
        p1, p2, _ = ev.residual(g + dg, alpha + da)
        m1, m2, _ = ev.residual(g - dg, alpha - da)
        fd[:, :, k] = np.concatenate([p1 - m1, p2 - m2], axis=1) / (2 * h)
    return fd


def compiled_residual_and_jacobian(ev, g, alpha):
    """The compiled kernels' residual (C, 2n) and Jacobian (C, 2n, 2n) of the system of ``ev``
    (`tunnel.aero.lifting_line.Evaluator`: any stall model, its memory and held stall sides)
    at circulations ``g`` and angles ``alpha``, case by case, with the lift tuple the compiled
    Newton takes (`tunnel.aero.lifting_line.lift_arguments`)."""
    from tunnel.aero import lifting_line
    from tunnel.aero.kernels import _compiled_lift as cl_
    from tunnel.aero.kernels import _compiled_newton as cm
    from tunnel.aero.stall_model import smoothing_arguments
    from tunnel.sections import tables as sec

    s = ev.s
    C, n = g.shape
    args = smoothing_arguments(s)
    shift = lifting_line.shift_argument(ev.shift, g.shape)
    lift = lifting_line.lift_arguments(s, ev.memory, ev.regime)
    F = np.empty((C, 2 * n))
    J = np.empty((C, 2 * n, 2 * n))
    for c in range(C):
        V, uc, un, vn, cl, dcl, gam = (np.empty((n, 3)),) + tuple(np.empty(n) for _ in range(6))
        work = cl_.lift_scratch(n)
        table = (s.section.astype(np.int64), s.sections.rows, sec.TABLE_POINTS, sec.TABLE_STEP)
        cm._residual(
            g[c].copy(),
            alpha[c].copy(),
            np.ascontiguousarray(ev.v_fixed[c]),
            np.ascontiguousarray(ev.A[c]),
            s.chord_dir,
            s.normal,
            *table,
            ev.scale[c].copy(),
            float(ev.v_ref[c]),
            s.pairs.astype(np.int64),
            s.singles.astype(np.int64),
            F[c],
            V,
            uc,
            un,
            vn,
            cl,
            dcl,
            gam,
            *args,
            shift[c],
            lift,
            c,
            work,
        )
        ac, an = np.empty((n, n)), np.empty((n, n))
        cm._influence_dots(np.ascontiguousarray(ev.A[c]), s.chord_dir, s.normal, ac, an)
        cm._jacobian(
            ac,
            an,
            ev.scale[c].copy(),
            float(ev.v_ref[c]),
            uc,
            un,
            vn,
            cl,
            dcl,
            J[c],
            *args,
            alpha[c].copy(),
            gam,
            *table,
            lift,
            c,
            work,
            np.empty((n, n)),
        )
    return F, J

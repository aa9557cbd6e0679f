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

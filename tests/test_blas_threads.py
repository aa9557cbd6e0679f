"""The numpy lifting-line solve gives the same bits whatever the BLAS thread count
(`tunnel.blas.one_blas_thread`, docs/theory.md section 9)."""

from __future__ import annotations

import numpy as np
import pytest

from tunnel.options import SolverOptions
from tests import test_regularised as reg

threadpoolctl = pytest.importorskip("threadpoolctl")


def _solve_with_blas_threads(threads, aero, ev, g, alpha):
    from tunnel import lifting_line

    with threadpoolctl.threadpool_limits(threads, user_api="blas"):
        return lifting_line.solve(aero.system, ev.v_fixed, ev.A, ev.v_ref, alpha, g * ev.scale)


def test_the_numpy_solve_does_not_depend_on_the_blas_threads(monkeypatch):
    """Three post-stall states of the spread model at 64 panels (angles 20-40 deg, random
    circulations), solved on the numpy path with the process's BLAS at one thread and at
    two: the same solution bit for bit.  The solve runs its BLAS on one thread; with the
    process's thread count instead, the two differed (measured: in the roll at 64 panels
    the case histories moved by 8.8e-4 in Cl)."""
    real = reg.build_model
    monkeypatch.setattr(reg, "build_model", lambda spec, opts, *a: real(
        spec, SolverOptions(stall_model="spread", wake_chords=2.0), *a))
    aero, ev, g, alpha = reg._post_stall_state(n_half=32, band=(20.0, 40.0))
    one = _solve_with_blas_threads(1, aero, ev, g, alpha)
    two = _solve_with_blas_threads(2, aero, ev, g, alpha)
    for name in ("circulation", "alpha_eff", "residual", "iterations", "converged"):
        assert np.array_equal(getattr(one, name), getattr(two, name)), name

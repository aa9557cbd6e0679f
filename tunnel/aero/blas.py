"""One BLAS thread for the lifting-line solve on the numpy path.

The numpy Newton solves batches of small dense systems (2n unknowns per case: the
Jacobian's change of basis, `numpy.linalg.solve`).  A threaded BLAS splits those
products and factorisations across threads, and its sums then depend on the thread
count at round-off, which a post-stall solve amplifies: the spread model's forced roll
at 64 panels gave case histories that differed by 8.8e-4 in Cl between one and two
OpenBLAS threads.  One thread gives the same bits whatever the environment sets, and on
the project's 2-core machine it is also faster there (docs/theory.md section 9).  The
compiled path calls LAPACK on one case at a time and was bitwise the same either way.
"""

from __future__ import annotations

from typing import Any

# The libraries the solve calls, loaded before the first call finds them: numpy's
# (`numpy.linalg`, the numpy path) and scipy's (its LAPACK, which the compiled path calls
# through numba).  Found once, they stay the ones the solve uses; a BLAS loaded later by
# other code is not the solve's.
import numpy.linalg
import scipy.linalg

_SOLVE_LIBRARIES = (numpy.linalg, scipy.linalg)

_controller = None


def one_blas_thread() -> Any:
    """A context in which the BLAS libraries of numpy and scipy (and any other loaded
    before the first call) run on one thread (`threadpoolctl`; found once, at the first
    call)."""
    global _controller
    if _controller is None:
        from threadpoolctl import ThreadpoolController

        _controller = ThreadpoolController()
    return _controller.limit(limits=1, user_api="blas")

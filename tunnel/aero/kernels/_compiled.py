"""Compiled (numba) inner loops of the solver; imported only when numba is present.

`newton_batch_serial` runs the damped Newton iteration of `tunnel.aero.lifting_line` for
every case of a batch in one compiled call: the same residual, the same
analytic Jacobian, the same mirror-adapted basis, the same backtracking line
search and Levenberg-Marquardt fallback, case by case.  What it saves is the
interpreter: a residual of a 16-panel wing costs microseconds here against a
quarter of a millisecond of numpy dispatch.

Mirror exactness carries over: every panel sum adds each mirror pair first
(``A[i, l] G[l] + A[i, r] G[r]``) and then the pair sums in a fixed order;
all other operations are elementwise in a fixed order; the linear solve is
done in the mirror-adapted basis (LAPACK through numba's own entry,
`tunnel.aero.kernels._compiled_linalg`), as in the numpy path.  ``fastmath`` is off (no reassociation, no contraction).

`step_induction` is the step's geometry and induction in one call, and
`newton_batch_serial` its first Newton pass and the fallbacks' (the one entry point of the
Newton iteration, so that numba optimises its code once).  Both release the GIL (``nogil``):
the package shares a step among threads by calling them on disjoint cases or points
(`tunnel.aero.kernels.in_threads`), each of which writes only its own rows.

The kernels live in six modules, this one gathers them (`tunnel.aero.kernels` loads it):
`tunnel.aero.kernels._compiled_lift` (the section lookup and lift of every stall model),
`tunnel.aero.kernels._compiled_newton` (the Newton iteration),
`tunnel.aero.kernels._compiled_relax` (the relaxation fallback),
(and, loaded apart only when the stated branch rule runs, `tunnel.aero.kernels._compiled_transient`,
its pseudo-steps: `tunnel.aero.kernels.transient_kernels`),
`tunnel.aero.kernels._compiled_linalg` (its products and solves: numba's BLAS and LAPACK entries),
`tunnel.aero.kernels._compiled_induction` (ring and wake induction) and
`tunnel.aero.kernels._compiled_step` (step geometry, section evaluation, the step's induction,
the solved step's loads).
"""

from __future__ import annotations

import os
from pathlib import Path

import numba
import numpy as np

from tunnel.aero.kernels import _cache

# numba's own thread pool rather than GNU OpenMP: OpenMP does not survive a
# fork, and the batch runner's local workers are forked processes
numba.config.THREADING_LAYER = "workqueue"


def _cache_dir(here: Path | None = None) -> str:
    """The on-disk cache of the kernels beside them, named by a hash of their sources.

    numba keys a cached function on its own file only, so a kernel that calls into
    another module (the Newton iteration into the lift) would keep the old
    callee after that module changed.  One directory per state of all the kernel
    sources makes every change of any of them compile everything afresh.  Where it
    cannot be written, `tunnel.aero.kernels._cache.choose_directory` takes the user's own
    cache directory instead."""
    here = Path(__file__).resolve().parent if here is None else here
    return str(here / "__pycache__" / f"numba-{_cache.source_digest(here)}")


if not os.environ.get("NUMBA_CACHE_DIR"):  # a user's own choice stands
    numba.config.CACHE_DIR, _where = _cache.choose_directory(Path(__file__).resolve().parent)
    _cache.set_location(numba.config.CACHE_DIR, _where)

from tunnel.aero.kernels import (
    _compiled_induction,
    _compiled_lift,
    _compiled_linalg,
    _compiled_newton,
    _compiled_relax,
    _compiled_step,
)
from tunnel.aero.kernels._compiled_induction import ring_field, segment, wake_velocity_sum
from tunnel.aero.kernels._compiled_lift import section_at
from tunnel.aero.kernels._compiled_newton import newton_batch_serial, newton_case, newton_components_batch
from tunnel.aero.kernels._compiled_relax import relax_batch
from tunnel.aero.kernels._compiled_step import (
    kirchhoff_static,
    panel_loads,
    rotate_back,
    section_eval,
    section_eval_panels,
    step_geometry,
    step_induction,
    step_lines_size,
)

# a damaged cache file is a miss, a failed write a notice (`tunnel.aero.kernels._cache`): every
# kernel module's dispatchers
_MODULES = (_compiled_induction, _compiled_lift, _compiled_linalg, _compiled_newton, _compiled_relax, _compiled_step)
_cache.install(
    value
    for module in _MODULES
    for value in vars(module).values()
    if isinstance(value, numba.core.registry.CPUDispatcher)
)


def compile_basis_change(basis, basis_inv, nonzeros) -> None:
    """The Newton's change of basis (`_compiled_linalg.in_basis`, with the products it calls)
    compiled in this process for the types the Newton passes it, by calling it once on the
    lifting line's mirror basis.  A first run calls it while a child compiles the Newton
    (`tunnel.aero.kernels.compile_beside`): each kernel signature is compiled by one process (the
    cache's lock, `_cache`), so the child, which reaches it after the residual, loads it instead
    of compiling it, and the run's process, whose induction compiles in less time than the
    child's Newton, takes that share of the child's work."""
    m = basis.shape[0]
    _compiled_linalg.in_basis(basis, basis_inv, nonzeros, np.eye(m), np.empty((m, m)), np.empty((m, m)))


#: The kernels the package calls (`tunnel.aero.kernels`, `tunnel.aero.step`, ...), from their modules.
__all__ = [
    "compile_basis_change",
    "kirchhoff_static",
    "newton_batch_serial",
    "newton_case",
    "newton_components_batch",
    "panel_loads",
    "relax_batch",
    "ring_field",
    "rotate_back",
    "section_at",
    "section_eval",
    "section_eval_panels",
    "segment",
    "step_geometry",
    "step_induction",
    "step_lines_size",
    "wake_velocity_sum",
]

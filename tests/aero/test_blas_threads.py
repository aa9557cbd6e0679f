"""The numpy lifting-line solve gives the same bits whatever the BLAS thread count
(`tunnel.aero.blas.one_blas_thread`, docs/theory.md section 9)."""

from __future__ import annotations

import numpy as np
import pytest

from tests import stall_states as reg
from tunnel.aero.options import SolverOptions

threadpoolctl = pytest.importorskip("threadpoolctl")


def _solve_with_blas_threads(threads, aero, ev, g, alpha):
    from tunnel.aero import lifting_line

    with threadpoolctl.threadpool_limits(threads, user_api="blas"):
        return lifting_line.solve(aero.system, ev.v_fixed, ev.A, ev.v_ref, alpha, g * ev.scale)


def test_the_numpy_solve_does_not_depend_on_the_blas_threads(monkeypatch):
    """Three post-stall states of the spread model at 64 panels (angles 20-40 deg, random
    circulations), solved on the numpy path with the process's BLAS at one thread and at
    two: the same solution bit for bit.  The solve runs its BLAS on one thread; with the
    process's thread count instead, the two differed (measured: in the roll at 64 panels
    the case histories moved by 8.8e-4 in Cl)."""
    real = reg.build_model
    monkeypatch.setattr(
        reg, "build_model", lambda spec, opts, *a: real(spec, SolverOptions(stall_model="spread", wake_chords=2.0), *a)
    )
    aero, ev, g, alpha = reg.post_stall_state(n_half=32, band=(20.0, 40.0))
    one = _solve_with_blas_threads(1, aero, ev, g, alpha)
    two = _solve_with_blas_threads(2, aero, ev, g, alpha)
    for name in ("circulation", "alpha_eff", "residual", "iterations", "converged"):
        assert np.array_equal(getattr(one, name), getattr(two, name)), name


def _blas_in_fresh_process(code):
    import json
    import os
    import subprocess
    import sys

    env = dict(os.environ, OPENBLAS_NUM_THREADS="2")
    code += (
        "import json, threadpoolctl\n"
        "print(json.dumps({l['filepath']: l['num_threads'] for l in threadpoolctl.threadpool_info()\n"
        "                  if l['user_api'] == 'blas'}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.splitlines()[-1])


def test_the_limit_holds_for_numpy_and_scipy_whatever_was_imported_first():
    """A fresh process imports `tunnel.aero.blas` before numpy or scipy and enters the limit:
    the BLAS libraries a fresh scan then finds are those numpy and scipy load (compared
    with a process that imports just those two), and every one runs on one thread.  The
    libraries are found once, at the first call, so those the solve calls must be loaded
    by then; before the fix the first call found none and limited nothing."""
    theirs = _blas_in_fresh_process("import numpy.linalg, scipy.linalg\n")
    ours = _blas_in_fresh_process(
        "from tunnel.aero.blas import one_blas_thread\nctx = one_blas_thread()\nctx.__enter__()\n"
    )
    assert theirs and set(ours) == set(theirs), (ours, theirs)
    assert all(n == 1 for n in ours.values()), ours


_LOW_LEVEL_RUN = """
import json, sys
{first}
import numpy as np
from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import StaticParameters, run_static
from tunnel.aero import kernels
assert kernels.compiled() is not None
run = run_static(load_specimen(sys.argv[1]), StaticParameters(alpha_deg=np.array([4.0, 18.0])), SolverOptions())
package = "scipy.linalg" in sys.modules
import scipy.linalg
from scipy.linalg import cython_blas, cython_lapack
assert cython_lapack is sys.modules["scipy.linalg.cython_lapack"]
assert cython_blas is sys.modules["scipy.linalg.cython_blas"]
assert scipy.linalg.solve([[2.0]], [4.0])[0] == 2.0
print(json.dumps([package, run.reduction["CL"].tolist(), run.reduction["Cm"].tolist()]))
"""


def _low_level_run(first: str) -> list:
    import json
    import subprocess
    import sys

    from tests.conftest import SPECIMENS

    code = _LOW_LEVEL_RUN.format(first=first)
    out = subprocess.run(
        [sys.executable, "-c", code, str(SPECIMENS / "basic_wing.toml")], capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.splitlines()[-1])


def test_the_kernels_run_on_scipys_lapack_without_its_linalg_package():
    """The compiled solve calls scipy's BLAS and LAPACK for Cython through numba; `tunnel.aero.blas`
    loads those two modules alone (`load_low_level`), not ``scipy.linalg``'s package (0.2-0.3 s of
    a command's start-up).  A static sweep through the stall in a fresh process: the package
    never imported, the results the same bits as in a process that imported it first, and a
    later ``import scipy.linalg`` works, finding the same two modules."""
    ours = _low_level_run("")
    theirs = _low_level_run("import scipy.linalg")
    assert ours[0] is False and theirs[0] is True
    assert ours[1:] == theirs[1:]


def test_a_scipy_of_another_layout_falls_back_to_its_package():
    """Where the two extension files are not where `load_low_level` looks (another layout of
    scipy), the package is imported as usual, and its two modules are the libraries the solve
    finds."""
    import subprocess
    import sys

    code = (
        "import sys, scipy\n"
        "scipy.__file__ = '/nonexistent/scipy/__init__.py'\n"
        "from tunnel.aero import blas\n"
        "low = [sys.modules[name] for name in blas.LOW_LEVEL]\n"
        "print('scipy.linalg' in sys.modules, list(blas._SOLVE_LIBRARIES[1:]) == low)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "True"], out

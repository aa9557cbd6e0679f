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

import importlib.machinery
import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy.linalg

#: scipy's BLAS and LAPACK for Cython: the routines numba's compiled ``np.dot`` and
#: ``np.linalg.solve`` call (numba's runtime imports these two modules at a kernel's first
#: call into them), on scipy's OpenBLAS, which they load.
LOW_LEVEL = ("scipy.linalg.cython_blas", "scipy.linalg.cython_lapack")


def load_low_level() -> tuple[ModuleType, ...]:
    """The modules `LOW_LEVEL`, each loaded from its extension file alone where it is not
    loaded yet, without ``scipy.linalg``'s package, whose import (its array-API layer pulls
    numpy.f2py and numpy.testing) cost a command 0.2-0.3 s of start-up for a kernel that needs
    only these two.  Registered under their own names, they are the modules numba's runtime and
    a later ``import scipy.linalg`` find (Python takes a loaded module from ``sys.modules``
    without importing its parent).  Where scipy's layout is not the expected one: the package
    imported as usual."""
    found = []
    try:
        import scipy

        here = Path(scipy.__file__).parent / "linalg"
        for name in LOW_LEVEL:
            module = sys.modules.get(name)
            if module is None:
                stem = name.rsplit(".", 1)[1]
                path = next(
                    here / f"{stem}{suffix}"
                    for suffix in importlib.machinery.EXTENSION_SUFFIXES
                    if (here / f"{stem}{suffix}").is_file()
                )
                loader = importlib.machinery.ExtensionFileLoader(name, str(path))
                spec = importlib.util.spec_from_file_location(name, path, loader=loader)
                if spec is None:
                    raise ImportError(name)
                module = importlib.util.module_from_spec(spec)
                loader.exec_module(module)
                sys.modules[name] = module
            found.append(module)
    except (ImportError, OSError, StopIteration):
        import scipy.linalg.cython_blas
        import scipy.linalg.cython_lapack  # noqa: F401

        return tuple(sys.modules[name] for name in LOW_LEVEL)
    return tuple(found)


# The libraries the solve calls, loaded before the first call finds them: numpy's
# (`numpy.linalg`, the numpy path) and scipy's (its LAPACK, which the compiled path calls
# through numba).  Found once, they stay the ones the solve uses; a BLAS loaded later by
# other code is not the solve's.
_SOLVE_LIBRARIES = (numpy.linalg, *load_low_level())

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

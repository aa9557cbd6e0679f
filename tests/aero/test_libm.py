"""The numpy reference's C-library functions (`tunnel.aero.libm`).

Reference: the C library itself, one element at a time (Python's ``math``), and the compiled
kernels' own calls of it (numba lowers ``math.atan2``, ``math.exp`` and ``math.expm1`` to
the same library).  Equality is bit for bit: that is the module's whole purpose (numpy's
own ufuncs round differently in the last bit on hosts with AVX-512).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tunnel.aero import kernels, libm


def _arguments():
    rng = np.random.default_rng(29)
    y = np.concatenate([rng.normal(size=3493), [0.0, -0.0, 1.0, -1.0, np.inf, -np.inf, np.nan]])
    x = np.concatenate([rng.normal(size=3493) + 1.0, [-0.0, 0.0, -np.inf, np.inf, 1.0, -1.0, 1.0]])
    h = np.concatenate([rng.uniform(-5.0, 5.0, 3493), [0.0, -0.0, np.inf, -np.inf, np.nan, 800.0, -800.0]])
    return y.reshape(-1, 7), x.reshape(-1, 7), h.reshape(-1, 7)


@pytest.fixture(autouse=True)
def _overflow_as_numpy_reports_it():
    # exp(800) overflows: numpy's ``exp`` warns so, and so do these (the callers silence it)
    with np.errstate(over="ignore"):
        yield


def _same_bits(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


def test_libm_is_the_c_librarys_element_by_element():
    y, x, h = _arguments()
    atan2 = np.array([math.atan2(p, q) for p, q in zip(y.ravel(), x.ravel())]).reshape(y.shape)
    assert _same_bits(libm.atan2(y, x), atan2)
    exp = [math.inf if v > 709.0 else math.exp(v) for v in h.ravel()]
    expm1 = [math.inf if v > 709.0 else math.expm1(v) for v in h.ravel()]
    assert _same_bits(libm.exp(h), np.reshape(exp, h.shape))
    assert _same_bits(libm.expm1(h), np.reshape(expm1, h.shape))
    # numpy's answers where they are exact: overflow to +inf, and the shapes of 0-d arguments
    assert libm.exp(np.float64(800.0)) == np.inf and libm.expm1(np.float64(800.0)) == np.inf
    assert libm.atan2(np.float64(1.0), np.float64(0.0)).shape == ()


@pytest.mark.skipif(not kernels.AVAILABLE, reason="numba not installed")
def test_libm_is_the_compiled_kernels_own():
    import numba

    @numba.njit
    def compiled(y, x, h, out):
        for i in range(y.size):
            out[0, i] = math.atan2(y[i], x[i])
            if h[i] > 709.0:
                out[1, i] = math.inf
                out[2, i] = math.inf
            else:
                out[1, i] = math.exp(h[i])
                out[2, i] = math.expm1(h[i])

    y, x, h = (a.ravel() for a in _arguments())
    out = np.empty((3, y.size))
    compiled(y, x, h, out)
    assert _same_bits(libm.atan2(y, x), out[0])
    assert _same_bits(libm.exp(h), out[1])
    assert _same_bits(libm.expm1(h), out[2])

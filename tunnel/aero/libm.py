"""The C library's elementwise functions for the numpy reference wherever a compiled twin exists.

The compiled kernels (`tunnel.aero.kernels`) call the C library's ``atan2``, ``exp`` and
``expm1`` one element at a time.  numpy's ufuncs of the same names are the C library's on
most hosts, but where the processor has AVX-512 numpy dispatches its own vectorised
routines, which round differently in the last bit (measured on one such host: 4 to 11 % of
random arguments).  A one-bit change in the angle residual is enough for a 400-sweep
relaxation to end elsewhere, so the numpy reference takes these functions from the C
library itself (through Python's ``math``, the same library the kernels call): the two paths
then agree bit for bit on every host, and the numpy path gives the same bits on every host
with the same C library.

They cost about 0.1 us an element (a Python call each), against numpy's 2 ns; they are
used on the numpy reference's per-section arrays only, never on the induction's.
"""

from __future__ import annotations

import math

import numpy as np

_ATAN2 = np.frompyfunc(math.atan2, 2, 1)


def _exp_scalar(x: float) -> float:
    """math.exp, with +inf (numpy's answer) where the result overflows."""
    try:
        return math.exp(x)
    except OverflowError:
        return math.inf


def _expm1_scalar(x: float) -> float:
    """math.expm1, with +inf (numpy's answer) where the result overflows."""
    try:
        return math.expm1(x)
    except OverflowError:
        return math.inf


_EXP = np.frompyfunc(_exp_scalar, 1, 1)
_EXPM1 = np.frompyfunc(_expm1_scalar, 1, 1)


def atan2(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The C library's atan2(y, x) elementwise, broadcast as numpy's ``arctan2``."""
    return np.asarray(_ATAN2(y, x), dtype=float)


def exp(x: np.ndarray) -> np.ndarray:
    """The C library's exp(x) elementwise (+inf where it overflows, as numpy's ``exp``)."""
    return np.asarray(_EXP(x), dtype=float)


def expm1(x: np.ndarray) -> np.ndarray:
    """The C library's expm1(x) elementwise (+inf where it overflows, as numpy's ``expm1``)."""
    return np.asarray(_EXPM1(x), dtype=float)

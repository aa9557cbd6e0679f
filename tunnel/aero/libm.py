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

They cost about 0.1 us an element (a Python call each), against numpy's 2 ns, and are used on
per-section arrays only, never on the induction's: the numpy reference's residual, transient and
relaxation, and on both paths the separation memory's state update (`dynamic_stall.lag_step`,
whose weights must be the compiled lift's): 0.34 ms a step for 21 cases of the 47-panel
airplane, about 1 % of its spread + memory step.
"""

from __future__ import annotations

import math

import numpy as np

_ATAN2 = np.frompyfunc(math.atan2, 2, 1)


def _inf_on_overflow(function):
    """``function`` of one float, with +inf (numpy's answer) where the result overflows."""

    def scalar(x: float) -> float:
        try:
            return function(x)
        except OverflowError:
            return math.inf

    return scalar


_EXP = np.frompyfunc(_inf_on_overflow(math.exp), 1, 1)
_EXPM1 = np.frompyfunc(_inf_on_overflow(math.expm1), 1, 1)


def atan2(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The C library's atan2(y, x) elementwise, broadcast as numpy's ``arctan2``."""
    return np.asarray(_ATAN2(y, x), dtype=float)


def exp(x: np.ndarray) -> np.ndarray:
    """The C library's exp(x) elementwise (+inf where it overflows, as numpy's ``exp``)."""
    return np.asarray(_EXP(x), dtype=float)


def expm1(x: np.ndarray) -> np.ndarray:
    """The C library's expm1(x) elementwise (+inf where it overflows, as numpy's ``expm1``)."""
    return np.asarray(_EXPM1(x), dtype=float)

"""The Newton iteration's linear algebra (`tunnel.aero.kernels._compiled`): numba's own BLAS and
LAPACK entries, called as numba's ``np.dot`` and ``np.linalg.solve`` call them.

numba's ``np.linalg.solve`` and ``np.dot`` bring, with every kernel that uses them, the
compilation of their generic checks, layout dispatch and error messages (shapes formatted
into strings), a fifth of the Newton kernel's compilation.  The functions below do the one
case the Newton uses: square C-ordered float64 matrices of the size 2n >= 2 and vectors of
their length.  They call the same entries of numba's helper library (``numba_xxgemm``,
``numba_xxgemv``, ``numba_xgesv``: scipy's BLAS and LAPACK, ``numba/_lapack.c``) with the
same arguments as numba's code (``numba/np/linalg.py``: ``call_xxgemm``, ``call_xxgemv``,
``solve_impl``), operand order, transposition flags, leading dimensions and the
Fortran-ordered copy of the solve's matrix included, so the products and solutions are the
same bits.  A matrix or right-hand side that is not finite, or a singular matrix, raises
``np.linalg.LinAlgError`` as ``np.linalg.solve`` does (the callers catch it).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, types
from numba.np.linalg import F_INT_nbtype, F_INT_nptype  # LAPACK's integer (int32, int64 in an ILP64 build)

# numba's own thread pool rather than GNU OpenMP: OpenMP does not survive a
# fork, and the batch runner's local workers are forked processes
numba.config.THREADING_LAYER = "workqueue"

_F64P = types.CPointer(types.float64)

#: ``numba_xxgemm(kind, transa, transb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc)``: c = alpha op(a) op(b) + beta c
_gemm = types.ExternalFunction(
    "numba_xxgemm",
    types.intc(
        types.char,
        types.char,
        types.char,
        types.intp,
        types.intp,
        types.intp,
        _F64P,
        _F64P,
        types.intp,
        _F64P,
        types.intp,
        _F64P,
        _F64P,
        types.intp,
    ),
)

#: ``numba_xxgemv(kind, trans, m, n, alpha, a, lda, x, beta, y)``: y = alpha op(a) x + beta y
_gemv = types.ExternalFunction(
    "numba_xxgemv",
    types.intc(types.char, types.char, types.intp, types.intp, _F64P, _F64P, types.intp, _F64P, _F64P, _F64P),
)

#: ``numba_xgesv(kind, n, nrhs, a, lda, ipiv, b, ldb)``: LAPACK's dgesv (LU with partial pivoting)
_gesv = types.ExternalFunction(
    "numba_xgesv",
    types.intc(types.char, types.intp, types.intp, _F64P, types.intp, types.CPointer(F_INT_nbtype), _F64P, types.intp),
)

_FATAL = types.ExternalFunction("numba_fatal_error", types.intc())

_D = ord("d")
_N = ord("n")
_T = ord("t")


@njit(cache=True, inline="always")
def _c_order(a):
    """Raise unless ``a`` is C-ordered (the layout the BLAS calls below are written for)."""
    if not a.flags.c_contiguous:
        raise ValueError("the Newton's linear algebra takes C-ordered arrays")


# Each function below reads its scratch arrays' sizes after the foreign call, so they live
# until it has returned (their ``.ctypes`` hold a reference too).  alpha = 1 and beta = 0 are
# numba's values (``make_constant_slot``); a non-zero return of a BLAS entry aborts, as in numba.


@njit(cache=True)
def mat_mat(x, y):
    """``np.dot(x, y)`` of C-ordered (m, k) and (k, n) float64 matrices, m, n >= 2: a new C-ordered
    (m, n) array, by numba's call (``call_xxgemm``: C^T = Y^T X^T in BLAS's column order)."""
    _c_order(x)
    _c_order(y)
    m, k = x.shape
    n = y.shape[1]
    out = np.empty((m, n))
    if k == 0:
        out[:] = 0.0
        return out
    alpha, beta = np.ones(1), np.zeros(1)
    r = _gemm(_D, _N, _N, n, m, k, alpha.ctypes, y.ctypes, n, x.ctypes, k, beta.ctypes, out.ctypes, n)
    if r != 0 or alpha.size + beta.size != 2:
        _FATAL()
    return out


@njit(cache=True)
def gram(x):
    """``np.dot(x.T, x)`` of a C-ordered (m, m) float64 matrix, m >= 2: numba types ``x.T`` as an
    F-ordered array, which ``call_xxgemm`` passes transposed with its leading dimension m."""
    _c_order(x)
    m = x.shape[0]
    out = np.empty((m, m))
    alpha, beta = np.ones(1), np.zeros(1)
    r = _gemm(_D, _N, _T, m, m, m, alpha.ctypes, x.ctypes, m, x.ctypes, m, beta.ctypes, out.ctypes, m)
    if r != 0 or alpha.size + beta.size != 2:
        _FATAL()
    return out


@njit(cache=True)
def mat_vec(a, v):
    """``np.dot(a, v)`` of a C-ordered (m, k) float64 matrix and a (k,) vector, m >= 2: numba's
    ``call_xxgemv`` of a C matrix (transposed, its rows BLAS's columns)."""
    _c_order(a)
    _c_order(v)
    m, k = a.shape
    out = np.empty(m)
    if k == 0:
        out[:] = 0.0
        return out
    alpha, beta = np.ones(1), np.zeros(1)
    r = _gemv(_D, _T, k, m, alpha.ctypes, a.ctypes, k, v.ctypes, beta.ctypes, out.ctypes)
    if r != 0 or alpha.size + beta.size != 2:
        _FATAL()
    return out


@njit(cache=True)
def mat_t_vec(a, v):
    """``np.dot(a.T, v)`` of a C-ordered (m, m) float64 matrix and an (m,) vector: numba's
    ``call_xxgemv`` of the F-ordered ``a.T`` (not transposed, leading dimension m)."""
    _c_order(a)
    _c_order(v)
    m = a.shape[0]
    out = np.empty(m)
    alpha, beta = np.ones(1), np.zeros(1)
    r = _gemv(_D, _N, m, m, alpha.ctypes, a.ctypes, m, v.ctypes, beta.ctypes, out.ctypes)
    if r != 0 or alpha.size + beta.size != 2:
        _FATAL()
    return out


@njit(cache=True)
def solve(a, b):
    """``np.linalg.solve(a, b)`` of a C-ordered (n, n) float64 matrix and an (n,) vector: the same
    checks (finite entries, else ``LinAlgError``), a Fortran-ordered copy of ``a`` and a copy
    of ``b`` for LAPACK's dgesv, ``LinAlgError`` where it finds the matrix singular."""
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            if not np.isfinite(a[i, j]):
                raise np.linalg.LinAlgError("Array must not contain infs or NaNs.")
    for i in range(n):
        if not np.isfinite(b[i]):
            raise np.linalg.LinAlgError("Array must not contain infs or NaNs.")
    f = np.empty((n, n))  # column j of a in row j: a in Fortran order
    for i in range(n):
        for j in range(n):
            f[j, i] = a[i, j]
    x = np.empty(n)
    for i in range(n):
        x[i] = b[i]
    if n == 0:
        return x
    ipiv = np.empty(n, dtype=F_INT_nptype)
    r = _gesv(_D, n, 1, f.ctypes, n, ipiv.ctypes, x.ctypes, n)
    if r < 0 or f.size + ipiv.size != n * n + n:
        _FATAL()
    if r > 0:
        raise np.linalg.LinAlgError("Matrix is singular to machine precision.")
    return x


@njit(cache=True)
def basis_product(J, rows_b, vals_b, cols_i, vals_i, X, out):
    """``B @ J @ Binv`` into ``out`` from the nonzeros of the mirror-adapted basis (``X``: scratch
    of J's shape): each row of B, ``rows_b[i]`` (two columns, -1: none) with ``vals_b[i]``, and
    each column of Binv, ``cols_i[j]`` with ``vals_i[j]`` (`tunnel.aero.lifting_line.
    PanelSystem.basis_nonzeros`).  Where those are at most two per row and column and each +-1 or +-1/2,
    every product is exact and every entry one rounding of the sum of at most two of them,
    added onto +0 as the BLAS's accumulators start (a zero entry is +0 there whatever the
    signs of the zero products): `mat_mat` twice, bit for bit, in O(n^2) operations rather
    than O(n^3).  (A product with a subnormal J entry could round; the Jacobian's entries are
    far from that range.)"""
    m = J.shape[0]
    for i in range(m):
        k0 = rows_b[i, 0]
        k1 = rows_b[i, 1]
        v0 = vals_b[i, 0]
        v1 = vals_b[i, 1]
        for j in range(m):
            x = 0.0 + v0 * J[k0, j]
            if k1 >= 0:
                x = x + v1 * J[k1, j]
            X[i, j] = x
    for j in range(m):
        k0 = cols_i[j, 0]
        k1 = cols_i[j, 1]
        v0 = vals_i[j, 0]
        v1 = vals_i[j, 1]
        for i in range(m):
            x = 0.0 + X[i, k0] * v0
            if k1 >= 0:
                x = x + X[i, k1] * v1
            out[i, j] = x


@njit(cache=True)
def in_basis(B, Binv, basis, J, X, out):
    """``B @ J @ Binv``: `basis_product` into ``out`` where ``basis`` (`tunnel.aero.lifting_line.
    PanelSystem.basis_nonzeros`: whether it qualifies, then the nonzeros) allows, else `mat_mat` twice (a new
    array); the same bits either way."""
    sparse, rows_b, vals_b, cols_i, vals_i = basis
    if sparse:
        basis_product(J, rows_b, vals_b, cols_i, vals_i, X, out)
        return out
    return mat_mat(mat_mat(B, J), Binv)

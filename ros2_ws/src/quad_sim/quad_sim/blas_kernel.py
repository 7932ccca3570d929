"""numpy's own BLAS, callable from compiled (Numba) kernels: matrix products bit for bit numpy's ``@``.

The per-sample cores (the detector's observer, the controllers' state-space updates)
multiply small matrices by vectors. Written with numpy, each product is ``A @ x``, which
numpy hands to its bundled OpenBLAS (``cblas_dgemv``, ``cblas_ddot``), whose kernels
sum in a CPU-specific order (vector lanes, fused multiply-adds). A compiled kernel
reproduces numpy's result exactly only by calling the very same BLAS function with the
same arguments; this module binds that function for Numba:

- :data:`DGEMV` / :data:`DDOT`: the library's ``cblas_dgemv`` / ``cblas_ddot`` as Numba
  external functions (by symbol name, so kernels that call them can be cached);
- :func:`gemv_call`: the ``dgemv`` arguments numpy passes for ``A @ x`` (or ``x @ A``)
  with this matrix's memory layout, or None when numpy would not call ``dgemv`` at all
  (a dimension below 2: numpy then uses ``ddot`` or its own loop);
- :data:`AVAILABLE`: False when numpy's BLAS cannot be bound (another numpy build) or
  does not reproduce ``@`` in the self-check run at import; the cores then run their
  readable numpy code, which gives the same numbers, only slower.

How numpy calls it (``numpy/_core/src/umath/matmul.c.src``, ``gemv``): for
``A @ x`` with ``A`` of shape (m, n), ``cblas_dgemv(order, CblasTrans, n, m, 1.0, A,
lda, x, 1, 0.0, y, 1)``, ``order = CblasColMajor, lda = n`` for a C-contiguous ``A`` and
``CblasRowMajor, lda = m`` for a Fortran-ordered one; ``x @ A`` is the same call on
``A``'s transpose; a 1-D ``x @ y`` is ``0.0 + cblas_ddot(n, x, 1, y, 1)``. The self-check
compares every form against numpy on random data, so a numpy whose ``@`` works
otherwise switches the kernels off instead of changing a flight.
"""

from __future__ import annotations

import ctypes
import glob
import os
from typing import Any

import llvmlite.binding as llvm
import numpy as np
from numba import njit, types
from numpy.typing import NDArray

#: CBLAS enums (cblas.h).
COL_MAJOR, ROW_MAJOR, TRANS = 102, 101, 112

_SYMBOLS = {"dgemv": "quadft_numpy_cblas_dgemv", "ddot": "quadft_numpy_cblas_ddot"}
# numpy's wheels bundle scipy-openblas with 64-bit integers and these symbol names.
_LIBRARY_GLOB = os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs", "libscipy_openblas64_*.so*")
_EXPORTS = {"dgemv": "scipy_cblas_dgemv64_", "ddot": "scipy_cblas_ddot64_"}


def _bind() -> bool:
    """Register numpy's cblas_dgemv / cblas_ddot under :data:`_SYMBOLS` for LLVM; False if not found."""
    libraries = glob.glob(_LIBRARY_GLOB)
    if len(libraries) != 1:
        return False
    try:
        library = ctypes.CDLL(libraries[0])  # already loaded by numpy: the same handle
        addresses = {name: ctypes.cast(getattr(library, export), ctypes.c_void_p).value for name, export in _EXPORTS.items()}
    except (OSError, AttributeError):
        return False
    for name, address in addresses.items():
        llvm.add_symbol(_SYMBOLS[name], address)
    return True


_I, _L, _D, _P = types.intc, types.int64, types.float64, types.voidptr
#: ``cblas_dgemv(order, trans, m, n, alpha, a, lda, x, incx, beta, y, incy)`` (64-bit integers).
# Any: called only inside compiled kernels, where numba types the call; numba's stubs type a
# Python-level call of a Type as building a signature.
DGEMV: Any = types.ExternalFunction(_SYMBOLS["dgemv"], types.void(_I, _I, _L, _L, _D, _P, _L, _P, _L, _D, _P, _L))
#: ``cblas_ddot(n, x, incx, y, incy) -> float``.
DDOT: Any = types.ExternalFunction(_SYMBOLS["ddot"], types.float64(_L, _P, _L, _P, _L))


def gemv_call(matrix: np.ndarray, *, transposed: bool = False) -> np.ndarray | None:
    """The ``cblas_dgemv`` arguments numpy passes for ``matrix @ x`` (``x @ matrix`` if `transposed`), or None.

    A kernel computes the product as numpy does with
    ``DGEMV(call[0], TRANS, call[1], call[2], 1.0, matrix.ctypes, call[3], x.ctypes, 1, 0.0, out.ctypes, 1)``.

    Parameters
    ----------
    matrix : numpy.ndarray
        2-D float64, shape (m, n).
    transposed : bool
        The product ``x @ matrix`` (x of m entries) instead of ``matrix @ x`` (x of n).

    Returns
    -------
    numpy.ndarray of int64, shape (4,), or None
        ``(order, M, N, lda)``; None for anything numpy multiplies without ``dgemv``
        (a dimension below 2, another dtype, non-contiguous strides): use numpy then.
    """
    if not (isinstance(matrix, np.ndarray) and matrix.dtype == np.float64 and matrix.ndim == 2 and min(matrix.shape) >= 2):
        return None
    m, n = matrix.shape
    if matrix.flags.c_contiguous:
        order, lda = (ROW_MAJOR, n) if transposed else (COL_MAJOR, n)
    elif matrix.flags.f_contiguous:
        order, lda = (COL_MAJOR, m) if transposed else (ROW_MAJOR, m)
    else:
        return None
    rows, cols = (m, n) if transposed else (n, m)
    return np.array([order, rows, cols, lda], dtype=np.int64)


@njit(cache=True)
def gemv(call: NDArray[np.int64], a: NDArray[np.float64], x: NDArray[np.float64], out: NDArray[np.float64]) -> None:  # pragma: no cover - compiled
    """``out = a @ x`` (or ``x @ a``) as numpy computes it, `call` from :func:`gemv_call` (the form kernels inline)."""
    DGEMV(call[0], TRANS, call[1], call[2], 1.0, a.ctypes, call[3], x.ctypes, 1, 0.0, out.ctypes, 1)


@njit(cache=True)
def dot(x: NDArray[np.float64], y: NDArray[np.float64]) -> float:  # pragma: no cover - compiled
    """``x @ y`` of two 1-D arrays as numpy computes it (numpy adds the BLAS sum to 0.0)."""
    product: float = 0.0 + DDOT(x.shape[0], x.ctypes, 1, y.ctypes, 1)
    return product


def _reproduces_numpy() -> bool:
    """Every product form against numpy on random data, C and Fortran layouts (the import-time self-check)."""
    rng = np.random.default_rng(20261216)
    for m, n in ((2, 2), (4, 3), (3, 4), (9, 9), (20, 12)):
        for _ in range(8):
            a = rng.standard_normal((m, n)) * 10.0 ** rng.integers(-3, 4)
            x, w = rng.standard_normal(n), rng.standard_normal(m)
            for layout in (a, np.asfortranarray(a)):
                out, back = np.empty(m), np.empty(n)
                call, call_transposed = gemv_call(layout), gemv_call(layout, transposed=True)
                if call is None or call_transposed is None:
                    return False
                gemv(call, layout, x, out)
                gemv(call_transposed, layout, w, back)
                if not (np.array_equal(out, layout @ x) and np.array_equal(back, w @ layout)):
                    return False
            if dot(x, x) != x @ x:
                return False
    return True


#: True when the kernels may call numpy's BLAS: bound, and bit for bit numpy's ``@``.
AVAILABLE = _bind() and _reproduces_numpy()

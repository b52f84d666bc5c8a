"""Dense linear algebra for the engine's small matrices (n <= 8), as plain loops.

numba's np.linalg and ``@`` are general and slow to compile (they bring
LAPACK/BLAS wrappers, shape checks and error strings); the engine only needs
2 x 2 to 6 x 6 systems, which Gaussian elimination with partial pivoting
solves exactly as well.
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, nogil=True, inline="always", no_cpython_wrapper=True)
def solve(A, B):
    """Solve A X = B for X (A n x n, B n x m); returns (X, det A).  det = 0: singular, X undefined.

    A and B are not modified.
    """
    n = A.shape[0]
    m = B.shape[1]
    a = np.empty((n, n))
    x = np.empty((n, m))
    for i in range(n):
        for j in range(n):
            a[i, j] = A[i, j]
        for j in range(m):
            x[i, j] = B[i, j]
    det = 1.0
    for k in range(n):
        piv = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                piv = i
        if big == 0.0:
            return x, 0.0
        if piv != k:
            det = -det
            for j in range(n):
                a[k, j], a[piv, j] = a[piv, j], a[k, j]
            for j in range(m):
                x[k, j], x[piv, j] = x[piv, j], x[k, j]
        det *= a[k, k]
        for i in range(k + 1, n):
            f = a[i, k] / a[k, k]
            if f != 0.0:
                for j in range(k, n):
                    a[i, j] -= f * a[k, j]
                for j in range(m):
                    x[i, j] -= f * x[k, j]
    for k in range(n - 1, -1, -1):
        for j in range(m):
            s = x[k, j]
            for i in range(k + 1, n):
                s -= a[k, i] * x[i, j]
            x[k, j] = s / a[k, k]
    return x, det


@nb.njit(cache=True, nogil=True, inline="always", no_cpython_wrapper=True)
def solve_vec(A, b):
    """Solve A x = b for a vector b; returns (x, det A)."""
    n = b.shape[0]
    B = np.empty((n, 1))
    for i in range(n):
        B[i, 0] = b[i]
    X, det = solve(A, B)
    x = np.empty(n)
    for i in range(n):
        x[i] = X[i, 0]
    return x, det


@nb.njit(cache=True, nogil=True, inline="always", no_cpython_wrapper=True)
def matmul(A, B):
    """A B for 2-D arrays."""
    n, k = A.shape
    m = B.shape[1]
    out = np.zeros((n, m))
    for i in range(n):
        for j in range(m):
            s = 0.0
            for q in range(k):
                s += A[i, q] * B[q, j]
            out[i, j] = s
    return out


@nb.njit(cache=True, nogil=True, inline="always", no_cpython_wrapper=True)
def matvec(A, v):
    """A v."""
    n, k = A.shape
    out = np.zeros(n)
    for i in range(n):
        s = 0.0
        for q in range(k):
            s += A[i, q] * v[q]
        out[i] = s
    return out


@nb.njit(cache=True, nogil=True, inline="always", no_cpython_wrapper=True)
def transpose(A):
    n, m = A.shape
    out = np.empty((m, n))
    for i in range(n):
        for j in range(m):
            out[j, i] = A[i, j]
    return out


@nb.njit(cache=True, nogil=True, inline="always", no_cpython_wrapper=True)
def dot(u, v):
    s = 0.0
    for i in range(u.shape[0]):
        s += u[i] * v[i]
    return s


@nb.njit(cache=True, nogil=True, inline="always")
def put_row(A, i, v):
    """A[i, :] = v (loops: no broadcasting checks to compile)."""
    for j in range(v.shape[0]):
        A[i, j] = v[j]


@nb.njit(cache=True, nogil=True, inline="always")
def put(dst, start, v):
    """dst[start : start + len(v)] = v."""
    for j in range(v.shape[0]):
        dst[start + j] = v[j]


@nb.njit(cache=True, nogil=True, inline="always")
def fill(dst, value):
    for j in range(dst.shape[0]):
        dst[j] = value


@nb.njit(cache=True, nogil=True, inline="always")
def fill_block(A, w, r0, r1, c0, value):
    """A[i * w + j] = value for rows r0 <= i < r1 and columns c0 <= j < w of a row-major matrix of width w."""
    for i in range(r0, r1):
        for j in range(c0, w):
            A[i * w + j] = value

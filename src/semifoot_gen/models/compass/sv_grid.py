"""sigma1, sigma2 of N on an R x alpha grid: the compiled loop behind sv_sweep.

What depends on R (and the other parameters) alone is computed once per row:
the coefficients of the impact blocks as polynomials in cos(alpha)
(generated ``impact_block_coeffs``); what depends on alpha alone once per
column (cos alpha).  Each point then costs Horner's rule on the block entries,
the 2 x 2 algebra of N = Mpre - B^T A^+ B and the closed-form eigenvalues,
with no branch: the pseudo-inverse of a singular A (massless legs) and the
s1 = 0 case are selected arithmetically, so LLVM vectorises the loop (packed
vdivpd / vsqrtpd / vfmadd on this machine; ``tests/test_sv_grid.py`` checks the
assembly).  Tiles of a row run in parallel over the cores (numba prange).

The arithmetic is the per-point route's (``two_link``: impact_singular_values)
operation for operation, so both give the same bits; that route branches where
this one selects.  The helpers are inlined by numba (``inline="always"``):
one compiled loop, and no separate compilation of each helper.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from semifoot_gen.impact.algebra import n_from_entries
from semifoot_gen.models.compass.kernels import K

TILE = 2048  # alpha points per parallel work item
N_ENTRIES = 12  # rows of impact_block_coeffs: entry [k, i, j] of [Mpre, A, B] is row 4 k + 2 i + j
if K.N_BLOCK_COEFFS != 3:
    raise ImportError("models/compass/sv_grid.py evaluates blocks quadratic in cos(alpha); generated/compass.py has "
                      f"N_BLOCK_COEFFS = {K.N_BLOCK_COEFFS}: adapt poly() and sv_tile()")


@intrinsic
def fma(typingctx, x, y, z):
    """x * y + z rounded once (llvm.fma: one vfmadd, scalar or packed)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen


@nb.njit(inline="always")
def coeff_row(kc, r):
    """Row r of the coefficients kc as a tuple (k0, k1, k2)."""
    return kc[r, 0], kc[r, 1], kc[r, 2]


@nb.njit(inline="always")
def poly(k, c):
    """k0 + k1 c + k2 c^2 by Horner's rule with fused multiply-adds."""
    return fma(fma(k[2], c, k[1]), c, k[0])


@nb.njit(cache=True)
def block_coefficients(Rs, p):
    """impact_block_coeffs at every R of Rs (the other parameters from p): shape (len(Rs), 12, 3)."""
    out = np.empty((Rs.shape[0], N_ENTRIES, K.N_BLOCK_COEFFS))
    q = p.copy()
    for i in range(Rs.shape[0]):
        q[K.P_R] = Rs[i]
        K.impact_block_coeffs(q, out[i])
    return out


@nb.njit(inline="always", error_model="numpy")
def pinv_select(a11, a12, a22):
    """two_link.sym2_pinv without branches: both inverses computed, the right one selected."""
    tr = a11 + a22
    det = a11 * a22 - a12 * a12
    tt = tr * tr
    regular = det > 1e-12 * tt
    inv = 1.0 / (det if regular else tt)
    inv = inv if (regular or tr > 0.0) else 0.0  # A = 0: A^+ = 0
    return (a22 if regular else a11) * inv, (-a12 if regular else a12) * inv, (a11 if regular else a22) * inv


@nb.njit(inline="always", error_model="numpy")
def eig_select(n11, n12, n22):
    """two_link.sym2_eigvals without branches."""
    mean = 0.5 * (n11 + n22)
    d = 0.5 * (n11 - n22)
    r = math.sqrt(d * d + n12 * n12)
    s1 = mean + r
    q = (n11 * n22 - n12 * n12) / s1
    return s1, (q if s1 > 0.0 else mean - r)


@nb.njit(cache=True, error_model="numpy")
def sv_tile(kc, c, s1, s2):
    """s1[j], s2[j] at cos(alpha) = c[j], block coefficients kc of one R; returns how many are not finite.

    The loop starts at 0 (callers pass slices): a start LLVM cannot prove
    non-negative keeps numba's negative-index wrap-around, and the vectoriser
    then gathers and scatters instead of loading and storing.

    A[1, 0] is not read (A is symmetric; sym2_pinv reads A[0, 0], A[0, 1], A[1, 1]).
    """
    m00, m01, m10, m11 = coeff_row(kc, 0), coeff_row(kc, 1), coeff_row(kc, 2), coeff_row(kc, 3)
    a11, a12, a22 = coeff_row(kc, 4), coeff_row(kc, 5), coeff_row(kc, 7)
    b00, b01, b10, b11 = coeff_row(kc, 8), coeff_row(kc, 9), coeff_row(kc, 10), coeff_row(kc, 11)
    bad = 0
    for j in range(c.shape[0]):
        x = c[j]
        i11, i12, i22 = pinv_select(poly(a11, x), poly(a12, x), poly(a22, x))
        n11, n12, n22 = n_from_entries(poly(m00, x), poly(m01, x), poly(m10, x), poly(m11, x), i11, i12, i22,
                                       poly(b00, x), poly(b01, x), poly(b10, x), poly(b11, x))
        v1, v2 = eig_select(n11, n12, n22)
        s1[j] = v1
        s2[j] = v2
        bad += 0 if (v1 - v1) + (v2 - v2) == 0.0 else 1  # x - x is 0 for finite x, NaN otherwise
    return bad


@nb.njit(cache=True, parallel=True)
def sv_grid(Rs, alphas, p, s1, s2):
    """Fill s1, s2 (shape (len(Rs), len(alphas))) with sigma1, sigma2 of N; returns how many are not finite.

    p: the parameter vector, its R replaced by each Rs[i].  Work items are
    tiles of TILE alphas of one row, so short grids use every core too.
    """
    c = np.empty(alphas.shape[0])
    for j in range(alphas.shape[0]):
        c[j] = math.cos(alphas[j])
    kc = block_coefficients(Rs, p)
    na = alphas.shape[0]
    tiles = (na + TILE - 1) // TILE
    bad = 0
    for t in nb.prange(Rs.shape[0] * tiles):
        i = t // tiles
        j0 = (t - i * tiles) * TILE
        j1 = min(j0 + TILE, na)
        bad += sv_tile(kc[i], c[j0:j1], s1[i, j0:j1], s2[i, j0:j1])
    return bad

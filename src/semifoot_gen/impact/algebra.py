"""Impact algebra every model shares: the heel-strike result, 2 x 2 symmetric algebra of N (Sec. IV), jump-row placement.

N = Mpre - B^T A^+ B (eq. 20 by the null-space route) and its eigenvalues in
closed form (eq. 29); the models' impact modules and the compass grid sweep
(models/compass/sv_grid.py) call these, so every route does the same arithmetic.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np


class HeelStrike(NamedTuple):
    """Result of :func:`heel_strike` (legs already swapped, eq. 15)."""

    theta: np.ndarray  # post-impact [theta1+, theta2+] = [theta2-, theta1-] [rad]
    dtheta: np.ndarray  # post-impact rates [rad/s]
    energy_change: float  # Delta E_hs of eq. (12) [J], <= 0
    impulse: np.ndarray  # lambda_I of eq. (13) [N s]: hip X, hip Z, contact X, contact Z


@nb.njit(cache=True, nogil=True, inline="always")
def place_rows(D, w, Jh, rows, cols, p0):
    """Jh's rows into a model's jump matrix D (row-major, width w), for each (r, row) of ``rows``.

    D[r, cols[j]] = Jh[row, j] (the state columns [theta1, theta2, dtheta1,
    dtheta2] in the model's order) and, when w > p0 and Jh has them,
    D[r, p0 + k] = Jh[row, 4 + k] (the impact parameters' columns); a row
    that Jh does not have (heel_strike_jac's energy row) is left alone.
    """
    for r, row in rows:
        if row < Jh.shape[0]:
            for j in range(4):
                D[r * w + cols[j]] = Jh[row, j]
            if w > p0:
                for k in range(Jh.shape[1] - 4):
                    D[r * w + p0 + k] = Jh[row, 4 + k]


@nb.njit(cache=True)
def sym2_pinv(a11, a12, a22):
    """Inverse of a symmetric PSD 2 x 2 matrix, or its pseudo-inverse when it is singular.

    Singular A arises for massless legs (McGeer's wheel): B lies in range(A)
    then, so B^T A^+ B is still the right projection.  (sv_grid.pinv_select is
    the same arithmetic without branches.)
    """
    tr = a11 + a22
    det = a11 * a22 - a12 * a12
    tt = tr * tr
    if det > 1e-12 * tt:
        inv = 1.0 / det
        return a22 * inv, -a12 * inv, a11 * inv
    if tr > 0.0:
        s = 1.0 / tt  # rank one: A^+ = A / tr^2
        return a11 * s, a12 * s, a22 * s
    return 0.0, 0.0, 0.0


@nb.njit(inline="always")
def n_from_entries(m00, m01, m10, m11, i11, i12, i22, b00, b01, b10, b11):
    """(N11, N12, N22) of N = Mpre - B^T A^+ B from the entries of Mpre and B and A^+ = [[i11, i12], [i12, i22]]."""
    c00 = i11 * b00 + i12 * b10  # C = A^+ B
    c01 = i11 * b01 + i12 * b11
    c10 = i12 * b00 + i22 * b10
    c11 = i12 * b01 + i22 * b11
    n11 = m00 - (b00 * c00 + b10 * c10)
    n12 = 0.5 * (m01 + m10) - 0.5 * (b00 * c01 + b10 * c11 + b01 * c00 + b11 * c10)
    n22 = m11 - (b01 * c01 + b11 * c11)
    return n11, n12, n22


@nb.njit(cache=True)
def n_from_blocks(blk):
    """(N11, N12, N22) of N = Mpre - B^T A^+ B from blk = [Mpre, A, B]."""
    i11, i12, i22 = sym2_pinv(blk[1, 0, 0], blk[1, 0, 1], blk[1, 1, 1])
    M, B = blk[0], blk[2]
    return n_from_entries(M[0, 0], M[0, 1], M[1, 0], M[1, 1], i11, i12, i22, B[0, 0], B[0, 1], B[1, 0], B[1, 1])


@nb.njit(cache=True)
def sym2_eigvals(n11, n12, n22):
    """Eigenvalues sigma1 >= sigma2 of a symmetric 2 x 2 matrix, closed form (eq. 29)."""
    mean = 0.5 * (n11 + n22)
    d = 0.5 * (n11 - n22)
    r = math.sqrt(d * d + n12 * n12)
    s1 = mean + r
    # det / s1 avoids the cancellation of mean - r when sigma2 << sigma1.
    s2 = (n11 * n22 - n12 * n12) / s1 if s1 > 0.0 else mean - r
    return s1, s2


def trailing_foot_velocity(params, theta_minus, dtheta_plus, kernels) -> np.ndarray:
    """Velocity (X, Z) [m/s] of the trailing foot centre just after heel-strike, dq+ = H+ w+ (stance frame).

    theta_minus: pre-impact [theta1, theta2]; dtheta_plus: post-impact rates with the legs swapped (Impacts);
    kernels: the generated module whose post_impact_basis H+(q) the params belong to (q of eq. 9).
    """
    Hp = np.empty((6, 2))
    kernels.post_impact_basis(np.ascontiguousarray(theta_minus, dtype=np.float64), params.vector(), Hp)
    w = np.asarray(dtheta_plus, float)[::-1]  # extended order: old stance leg (now swing), landing leg
    return (Hp @ w)[[kernels.Q_X1, kernels.Q_Z1]]

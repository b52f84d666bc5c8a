"""Lyapunov exponents of a map from its Jacobians along an orbit (Benettin's QR method), and distinct orbit points.

For an orbit x_0, x_1, ... of the step map P with Jacobians J_k = DP(x_k),
the exponents are the growth rates per step of the volumes spanned by 1, 2,
... tangent vectors: with Q_0 = I and J_k Q_k = Q_{k+1} R_k (QR, diag R_k >= 0),

    lambda_i = (1 / K) sum_k log R_k[i, i]          [1/step].

On a period-n orbit they tend to (1 / n) log |mu_i| of the multipliers of
P^n (a period-1 gait: log |mu_i| of its Floquet multipliers); the error of K
steps is O(1 / K).  The start Q_0 = I is not aligned with the orbit's
Lyapunov vectors, which biases the first steps (upwards for a non-normal
J): the first ``align`` steps only turn Q and are left out of the average.
The QR steps are compiled (hybrid/orbit_walk.py: qr_log_growth).
An exactly zero singular direction (a model whose section keeps a coordinate
that the impact fixes) gives -inf.
"""

from __future__ import annotations

import numpy as np

from semifoot_gen.errors import InputError
from semifoot_gen.hybrid.orbit_walk import qr_log_growth


def lyapunov_spectrum(jacobians, align: int = 0) -> np.ndarray:
    """The Lyapunov exponents [1/step], largest first, of the product of ``jacobians`` (K, d, d), in order.

    The average runs over the last K - ``align`` steps (the first ``align`` align Q).  NaN (all d) when
    K <= align or a Jacobian is not finite.
    """
    J = np.asarray(jacobians, float)
    if J.ndim != 3 or J.shape[1] != J.shape[2]:
        raise InputError(f"jacobians must have shape (K, d, d); got {J.shape}")
    d = J.shape[1]
    if not (isinstance(align, int) and 0 <= align):
        raise InputError(f"align={align!r} must be an integer >= 0")
    if J.shape[0] <= align or not np.all(np.isfinite(J)):
        return np.full(d, np.nan)
    acc = qr_log_growth(np.ascontiguousarray(J), int(align))
    return np.sort(acc / (J.shape[0] - align))[::-1]


def distinct_points(points, tol: float) -> int:
    """How many points of ``points`` (K, d) are apart by more than ``tol`` (max norm) from every earlier one.

    Greedy clustering in the order given: a periodic orbit of period n
    converged to within ``tol`` gives n.  0 for no finite points.
    """
    P = np.asarray(points, float)
    P = P[np.all(np.isfinite(P), axis=1)]
    reps = []
    for x in P:
        if not reps or np.min(np.max(np.abs(np.asarray(reps) - x), axis=1)) > tol:
            reps.append(x)
    return len(reps)

"""Many one-step walks in one compiled call: the step map of a batch of (full state, ground) rows.

The terrain chain and the robustness maps evaluate the step map at thousands
of states, each with its own engine vector p and controller vector c (a
per-step ground: analysis/terrain.py).  One call here walks every row, so the
Python dispatch of the walk loop is paid once per batch, not once per step.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid.loop import walk


@nb.njit(cache=True, nogil=True)
def step_batch(rhs, guard, check, reset, fjac, jjac, Y0, P, C, opts, n_aux):
    """(status (N,), Y1 (N, n), T1 (N,)): one step from each row Y0[i] with P[i], C[i].

    Y1[i] is the state just after the step-ending reset and T1[i] the step's duration [s] (NaN where
    status[i] != WALKED or no step completed).  fjac, jjac: the engine's null derivatives (no columns).
    """
    N, n = Y0.shape
    status = np.empty(N, np.int64)
    Y1 = np.full((N, n), np.nan)
    T1 = np.full(N, np.nan)
    W0 = np.zeros((n, 0))
    one = np.int64(1)
    rec = n_aux < 0
    for i in range(N):
        st, k, T, Y, MS, EV, W, DEV = walk(rhs, guard, check, reset, fjac, jjac, Y0[i].copy(), W0, 0, P[i].copy(),
                                           C[i].copy(), one, opts, n_aux, rec)
        if st == L.WALKED and k < 1:
            st = L.FAILED
        status[i] = st
        if st == L.WALKED:
            r = EV.shape[0] - 1
            for j in range(n):
                Y1[i, j] = EV[r, L.EV_Y + n + j]
            T1[i] = EV[r, L.EV_T]
    return status, Y1, T1

"""Crossing an event with the derivatives: the saltation step of the variational walk.

The walk loop carries W = dy/d[x0, z] (n x m: d state columns, then
m - d parameter columns, z = [p, c]) beside the state.  At an event of the
mode with guard g and reset Delta, at the pre-event state y- with
f- = f(y-), the phase's duration tau moves by

    dtau = -(g_y W + g_z) / (g_y . f-)          (g_z on the parameter columns),

the state at the event by Wc = W + f- dtau, and across the jump

    W+ = Delta_y Wc + Delta_z,    d(aux0) = E_y Wc + E_z

(the model's jump_jac gives g_y, g_z, Delta_y, Delta_z and the energy
change's E_y, E_z).  Delta_y (I - f- g_y / (g_y . f-)) is the saltation
matrix in its section-to-section form: each phase restarts at its event, so
the classical term (f+ - Delta_y f-) g_y / (g_y . f-) of a fixed-time
saltation matrix is not needed; it would be annihilated at the next event
(the flow carries f+ to the next event's f-, which its projection removes).  A guard
gradient of zero marks an event whose time does not move with the state
(dtau = 0).

state_only_flow, state_only_jump and state_only_section fill with NaN what a
model's state-only derivative functions do not compute (hybrid/layout.py).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import small as SM

GRAZING = -1000  # the event's guard is crossed tangentially (g_y . f- = 0): no derivative


def _null_flow_jac(mode, t, y, p, c, J):
    return L.ABORT_SINGULAR


def _null_jump_jac(mode, t, y, p, c, G, D):
    return -1


def _null_section_jac(x, y, p, F, S):
    return -1


@nb.njit(cache=True, nogil=True, inline="always")
def state_only_flow(F, n):
    """A state-only flow_jac given parameter columns (F wider than n (n + 1)) makes all of J NaN: none computed."""
    for k in range(n if F.shape[0] > n * (n + 1) else F.shape[0], F.shape[0]):
        F[k] = math.nan


@nb.njit(cache=True, nogil=True, inline="always")
def state_only_jump(G, D, n):
    """What a state-only jump_jac does not compute, made NaN: D's energy row; all of D if given parameter columns."""
    w = G.shape[0]
    for k in range(n * w if w == n else 0, D.shape[0]):
        D[k] = math.nan


@nb.njit(cache=True, nogil=True, inline="always")
def state_only_section(F, S, n, d):
    """The parameter columns of a state-only section_jac's F and S made NaN (where it does not compute them)."""
    SM.fill_block(F, F.shape[0] // n, 0, n, d, math.nan)
    SM.fill_block(S, S.shape[0] // d, 0, d, n, math.nan)


# stand-ins for models or runs without derivatives (never called when W has no columns)
NULL_FLOW_JAC = nb.cfunc(L.FLOW_JAC_SIG, cache=True)(_null_flow_jac)
NULL_JUMP_JAC = nb.cfunc(L.JUMP_JAC_SIG, cache=True)(_null_jump_jac)
NULL_SECTION_JAC = nb.cfunc(L.SECTION_JAC_SIG, cache=True)(_null_section_jac)
NULLS = (NULL_FLOW_JAC, NULL_JUMP_JAC, NULL_SECTION_JAC)


@nb.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def cross(jjac, rhs, mode, t, ya, p, c, nv, d, instant, ya_new, dev):
    """W+ into ya_new[nv:] from the pre-event augmented state ya; dev = [Wc (nv rows); dtau; d aux0] (nv + 2, m).

    ya_new[:nv] must hold the reset's state already.  Returns 0 or the
    jump_jac code (< 0), or GRAZING.
    """
    m = (ya.shape[0] - nv) // nv
    nz = m - d
    w = nv + nz
    G = np.zeros(w)
    D = np.empty((nv + 1) * w)
    code = jjac(mode, t, ya[:nv], p, c, G, D)
    if code != 0:
        return code
    for j in range(m):
        dev[nv, j] = 0.0
    if not instant and mode != L.ENTRY:
        f = np.empty(nv)
        code = rhs(mode, t, ya[:nv], p, c, f)
        if code != 0:
            return -code
        den = 0.0
        nonzero = False
        for k in range(nv):
            den += G[k] * f[k]
            nonzero = nonzero or G[k] != 0.0
        if nonzero:
            if den == 0.0:
                return GRAZING
            for j in range(m):
                acc = G[nv + j - d] if j >= d else 0.0
                for k in range(nv):
                    acc += G[k] * ya[nv + k * m + j]
                dev[nv, j] = -acc / den
        for i in range(nv):
            for j in range(m):
                dev[i, j] = ya[nv + i * m + j] + f[i] * dev[nv, j]
    else:
        for i in range(nv):
            for j in range(m):
                dev[i, j] = ya[nv + i * m + j]
    for i in range(nv + 1):
        row = i * w
        for j in range(m):
            acc = D[row + nv + j - d] if j >= d else 0.0
            for k in range(nv):
                acc += D[row + k] * dev[k, j]
            if i < nv:
                ya_new[nv + i * m + j] = acc
            else:
                dev[nv + 1, j] = acc
    return 0

"""The convex-foot model's contacts and heel-strike guard gradient, shared by its exact derivatives (jac.py).

A sole parameter c (the contact s(c) on the sole) is free (theta - gamma, code
FREE) or clamped at an end (HEEL_END: psi_heel, TOE_END: psi_toe), as
impact.py: clamp picks it; chain_contact and chain_contact_p carry a
derivative in c into the theta and the parameter columns.  reduced_grad and
reduced_grad_p are the gradient of the heel-strike guard (the reduced
clearance of impact.py) in theta and in p: the state-only
derivatives use only the first (no parameter kernel is compiled for them).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen.models.convex.kernels import K
from semifoot_gen.hybrid import small as SM
from semifoot_gen.models.convex.flow import HEEL, NP, TOE

FREE, HEEL_END, TOE_END = 0, 1, 2


@nb.njit(cache=True, nogil=True)
def clamp_code(x, lo, hi):
    """FREE, HEEL_END or TOE_END: which value IC.clamp(x, lo, hi) takes."""
    if x < lo:
        return HEEL_END
    if x > hi:
        return TOE_END
    return FREE


@nb.njit(cache=True, nogil=True)
def mode_code(mode):
    """The stance contact of a mode as a clamp code (rolling: theta1 - gamma)."""
    if mode == TOE:
        return TOE_END
    if mode == HEEL:
        return HEEL_END
    return FREE


@nb.njit(cache=True, nogil=True)
def landing_code(th, p):
    """The landing leg's contact as a clamp code (clamp(theta2 - gamma, psi_heel, psi_toe))."""
    return clamp_code(th[1] - p[K.P_GAMMA], p[K.P_PSI_HEEL], p[K.P_PSI_TOE])


@nb.njit(cache=True, nogil=True)
def chain_contact(out, o, v, code, th_col):
    """out[o + th_col] += v d(sole parameter)/d theta: v for a free contact (theta - gamma), nothing at a clamped end."""
    if code == FREE:
        out[o + th_col] += v


@nb.njit(cache=True, nogil=True)
def chain_contact_p(out, o, v, code, base):
    """out[o + base + k] += v d(sole parameter)/d p_k: -v at gamma (free contact), v at psi_heel or psi_toe (clamped)."""
    if code == FREE:
        out[o + base + K.P_GAMMA] -= v
    else:
        out[o + base + (K.P_PSI_HEEL if code == HEEL_END else K.P_PSI_TOE)] += v


@nb.njit(cache=True, nogil=True)
def contact_value(code, th, p):
    """The sole parameter [rad] of a leg at angle th whose contact has clamp code ``code``."""
    if code == HEEL_END:
        return p[K.P_PSI_HEEL]
    if code == TOE_END:
        return p[K.P_PSI_TOE]
    return th - p[K.P_GAMMA]


@nb.njit(cache=True, nogil=True)
def reduced_grad(th, k1, k2, p, g, raw):
    """g[:2] = d/d[theta1, theta2] of the reduced clearance (IC.reduced_clearance) with contact codes k1, k2.

    raw (4) is left holding the kernel clearance_grad (for reduced_grad_p).
    All of g (2 + NP) NaN at theta1 = theta2, where the reduced clearance is not defined.
    """
    s = 2.0 * math.sin(0.5 * (th[0] - th[1]))
    if s == 0.0:
        SM.fill(g, math.nan)
        return
    c1 = contact_value(k1, th[0], p)
    c2 = contact_value(k2, th[1], p)
    K.clearance_grad(th, c1, c2, p, raw)
    g[0] = raw[0]
    g[1] = raw[1]
    chain_contact(g, 0, raw[2], k1, 0)
    chain_contact(g, 0, raw[3], k2, 1)
    ds = math.cos(0.5 * (th[0] - th[1]))
    cl = K.swing_point_clearance(th, c1, c2, p)
    g[0] = g[0] / s - cl * ds / (s * s)
    g[1] = g[1] / s + cl * ds / (s * s)


@nb.njit(cache=True, nogil=True)
def reduced_grad_p(th, k1, k2, p, g, raw):
    """g[2:] = d/d p (NP) of the reduced clearance, after reduced_grad(th, k1, k2, p, g, raw)."""
    s = 2.0 * math.sin(0.5 * (th[0] - th[1]))
    if s == 0.0:
        return
    gp = np.empty(NP)
    K.clearance_grad_p(th, contact_value(k1, th[0], p), contact_value(k2, th[1], p), p, gp)
    SM.put(g, 2, gp)
    chain_contact_p(g, 0, raw[2], k1, 2)
    chain_contact_p(g, 0, raw[3], k2, 2)
    for j in range(NP):
        g[2 + j] /= s

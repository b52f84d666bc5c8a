"""The paper's printed closed forms, transcribed as printed (for comparison only).

Nothing in the runtime computes with these: the derived forms live in
generated/compass.py (n_r_eq_l, n_alpha0) and come from derive/models/compass/.
Tests and the claims report hold the two against each other and against the
numeric N of eq. (20).  Table I notation: b = l - a; the formulas assume
point-mass legs (I = 0).
"""

from __future__ import annotations

import numpy as np


def N_R_eq_l(params, alpha):
    """N_{R=l} = N_1 / N_2, eqs. (34)-(36), as printed [kg m^2].

    N_1 = 2 m b^2 l^2 (m_H + m - m cos 2 alpha)                       (35)
    N_2 = 2 m_H l^2 + 3 m l^2 + 2 m b^2 - 4 m b l cos alpha - m l^2 cos 2 alpha   (36)
    """
    mH, m, l, b = params.m_H, params.m, params.l, params.b
    alpha = np.asarray(alpha, dtype=float)
    N1 = 2 * m * b**2 * l**2 * (mH + m - m * np.cos(2 * alpha))
    N2 = 2 * mH * l**2 + 3 * m * l**2 + 2 * m * b**2 - 4 * m * b * l * np.cos(alpha) - m * l**2 * np.cos(2 * alpha)
    return N1 / N2


def N_alpha0(params) -> float:
    """N_{alpha=0} = m_H m b^2 l^2 / (m_H l^2 + m a^2), eq. (40), as printed [kg m^2]."""
    mH, m, l, a, b = params.m_H, params.m, params.l, params.a, params.b
    return mH * m * b**2 * l**2 / (mH * l**2 + m * a**2)


def M_i(params, theta):
    """The leg block M_i(q_i) of M-bar printed below eq. (10), with the kneed I term [kg, kg m, kg m^2]."""
    mH, m, l, a, R, I = params.m_H, params.m, params.l, params.a, params.R, params.I
    k = mH / 2 * (l - R) + m * (a - R)
    M11 = mH / 2 + m
    M33 = mH / 2 * (l - R) ** 2 + m * (a - R) ** 2 + I
    return np.array(
        [[M11, 0.0, k * np.cos(theta)], [0.0, M11, -k * np.sin(theta)], [k * np.cos(theta), -k * np.sin(theta), M33]]
    )


def J_I(params, theta1, theta2):
    """J_I of eq. (28) as printed (level ground) [-, m]."""
    l, R = params.l, params.R
    c1, s1, c2, s2 = np.cos(theta1), np.sin(theta1), np.cos(theta2), np.sin(theta2)
    return np.array(
        [
            [1, 0, (l - R) * c1, -1, 0, -(l - R) * c2],
            [0, 1, -(l - R) * s1, 0, -1, (l - R) * s2],
            [0, 0, 0, 1, 0, -R],
            [0, 0, 0, 0, 1, 0],
        ],
        dtype=float,
    )


def H(params, theta1, theta2):
    """H of eq. (17) as printed (level ground) [m, -]."""
    l, R = params.l, params.R
    return np.array(
        [
            [R, 0],
            [0, 0],
            [1, 0],
            [R + (l - R) * np.cos(theta1), -(l - R) * np.cos(theta2)],
            [-(l - R) * np.sin(theta1), (l - R) * np.sin(theta2)],
            [0, 1],
        ],
        dtype=float,
    )

"""Heel-strike of the convex-foot biped: the paper's route at the actual configuration, N and its sweeps.

The impact is eqs. (10)-(15) with the convex kernels (derive/models/convex/):
lambda_I = X_I^-1 J_I dq^-, X_I = J_I Mbar^-1 J_I^T, dq^- = H dtheta^-.  The
stance leg turns about its contact s(c1), c1 = clamp(theta1 - gamma,
psi_heel, psi_toe) (rolling on the sole, or pivoting on an end), and the
landing leg's contact is s(c2), c2 = clamp(theta2 - gamma, ...): on the sole,
or on the heel / toe end as a point.  The pivot kernels at c = theta - gamma
equal the rolling ones (the contact is the instantaneous centre either way),
so one code path serves every case.

Contact codes (aux[5] of a heel-strike event, Events.impulse[:, 4]):
CONTACT_SOLE 0, CONTACT_HEEL 1 (landed on the heel end), CONTACT_TOE 2.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from semifoot_gen import _checks
from semifoot_gen.models.convex.kernels import K
from semifoot_gen.errors import InputError
from semifoot_gen.hybrid import small as SM
from semifoot_gen.impact.algebra import HeelStrike, n_from_blocks, sym2_eigvals

HALF_PI = 0.5 * math.pi
CONTACT_SOLE, CONTACT_HEEL, CONTACT_TOE = 0, 1, 2
CONTACT_NAMES = ("sole", "heel", "toe")


@nb.njit(cache=True, nogil=True)
def clamp(x, lo, hi):
    return min(hi, max(lo, x))


@nb.njit(cache=True, nogil=True)
def contact_code(psi, p):
    """CONTACT_* of a leg touching at tilt psi = theta - gamma [rad]."""
    if psi <= p[K.P_PSI_HEEL] and p[K.P_PSI_HEEL] > -HALF_PI:
        return CONTACT_HEEL
    if psi >= p[K.P_PSI_TOE] and p[K.P_PSI_TOE] < HALF_PI:
        return CONTACT_TOE
    return CONTACT_SOLE


@nb.njit(cache=True, nogil=True)
def impact_solve(th, dth, c1, p):
    """Eqs. (10)-(15) at th, the stance leg turning about s(c1): (Mbar, J_I, dq-, dq+, lambda_I) in extended coordinates."""
    c2 = clamp(th[1] - p[K.P_GAMMA], p[K.P_PSI_HEEL], p[K.P_PSI_TOE])
    Mb = np.empty((6, 6))
    J = np.empty((4, 6))
    H = np.empty((6, 2))
    K.ext_mass_matrix(th, p, Mb)
    K.impact_jacobian_pivot(th, c2, p, J)
    K.pre_impact_map_pivot(th, c1, p, H)
    dq = SM.matvec(H, dth)
    MinvJT, _ = SM.solve(Mb, SM.transpose(J))
    X = SM.matmul(J, MinvJT)
    lam, _ = SM.solve_vec(X, SM.matvec(J, dq))
    dqp = dq - SM.matvec(MinvJT, lam)
    return Mb, J, dq, dqp, lam


@nb.njit(cache=True, nogil=True)
def impact_core(th, dth, c1, p):
    """Eqs. (10)-(15) at th, the stance leg turning about s(c1); returns (dtheta+ swapped, Delta E [J], lambda_I [N s])."""
    Mb, _, dq, dqp, lam = impact_solve(th, dth, c1, p)
    dE = 0.5 * SM.dot(dqp, SM.matvec(Mb, dqp)) - 0.5 * SM.dot(dq, SM.matvec(Mb, dq))
    out = np.empty(2)
    out[0] = dqp[5]
    out[1] = dqp[2]
    return out, dE, lam


N_STATE_COLS = 6  # impact_core_jac's columns before p: theta1, theta2, dtheta1, dtheta2, c1, c2


@nb.njit(cache=True, nogil=True, inline="always")
def impact_kkt(th, dth, c1, p):
    """(the KKT matrix [[Mbar, J_I^T], [J_I, 0]] (10 x 10), J_I dq-, c2, dq+, lambda) of the impact at th."""
    Mb, J, dq, dqp, lam = impact_solve(th, dth, c1, p)
    c2 = clamp(th[1] - p[K.P_GAMMA], p[K.P_PSI_HEEL], p[K.P_PSI_TOE])
    A = np.zeros((10, 10))
    for i in range(6):
        for j in range(6):
            A[i, j] = Mb[i, j]
        for j in range(4):
            A[i, 6 + j] = J[j, i]
            A[6 + j, i] = J[j, i]
    return A, SM.matvec(J, dq), c2, dqp, lam


@nb.njit(cache=True, nogil=True)
def kkt_columns(A, R, D, c0):
    """D[:2, c0 + j] = d(dtheta+ swapped)/dx_j from the residual partials R (10 x k): d[dq+; lambda] = -A^-1 dR.

    Returns (X = d[dq+; lambda]/dx (10 x k), det A).
    """
    X, det = SM.solve(A, -R)
    for j in range(R.shape[1]):
        D[0, c0 + j] = X[5, j]
        D[1, c0 + j] = X[2, j]
    return X, det


@nb.njit(cache=True, nogil=True)
def impact_core_jac(th, dth, c1, p, D):
    """D (2 x 6) = d(dtheta+ swapped)/d[theta1, theta2, dtheta1, dtheta2, c1, c2] of impact_core (no parameter kernel).

    c2 = clamp(theta2 - gamma, psi_heel, psi_toe) is a column of its own (the
    caller chains it).  Exact: the KKT system of the impact, K [dq+; lambda] =
    [Mbar dq-; 0], differentiated at the solution with the kernel impact_jac:
    d[dq+; lambda] = -K^-1 dR.  Returns det K (0: singular, D undefined).
    """
    A, _, c2, dqp, lam = impact_kkt(th, dth, c1, p)
    R = np.empty((10, N_STATE_COLS))
    K.impact_jac(th, dth, c1, c2, dqp, lam, p, R)
    return kkt_columns(A, R, D, 0)[1]


@nb.njit(cache=True, nogil=True)
def impact_core_jac_wide(th, dth, c1, p, D):
    """D (3 x 19) = d[dtheta+ swapped (2); Delta E]/d[theta1, theta2, dtheta1, dtheta2, c1, c2, p (13)] of impact_core.

    impact_core_jac's columns, then the parameters' (kernel impact_jac_p) and
    the energy change's row: d Delta E = -1/2 (d(lambda^T J_I dq-) + (J_I dq-)^T d lambda)
    (kernel impact_energy_grad).  Returns det K (0: singular, D undefined).
    """
    A, Jdq, c2, dqp, lam = impact_kkt(th, dth, c1, p)
    R = np.empty((10, N_STATE_COLS))
    K.impact_jac(th, dth, c1, c2, dqp, lam, p, R)
    Rp = np.empty((10, K.N_PARAMS))
    K.impact_jac_p(th, dth, c1, c2, dqp, lam, p, Rp)
    e = np.empty(N_STATE_COLS + K.N_PARAMS)
    K.impact_energy_grad(th, dth, c1, c2, dqp, lam, p, e)
    X, det = kkt_columns(A, R, D, 0)
    Xp, _ = kkt_columns(A, Rp, D, N_STATE_COLS)
    for j in range(e.shape[0]):
        s = e[j]
        for k in range(4):
            s += Jdq[k] * (X[6 + k, j] if j < N_STATE_COLS else Xp[6 + k, j - N_STATE_COLS])
        D[2, j] = -0.5 * s
    return det


@nb.njit(cache=True, nogil=True)
def reduced_clearance(th, c1, p):
    """swing_clearance_finite / (2 sin(theta_H / 2)) [m]: the heel-strike guard without the theta_H = 0 root.

    Offset arcs: sqrt(e^2 + (l - rho0)^2) sin(delta - (psi1 + psi2) / 2), smooth in theta.
    """
    s = 2.0 * math.sin(0.5 * (th[0] - th[1]))
    if s == 0.0:
        return math.nan
    return K.swing_clearance_finite(th, c1, p) / s


@nb.njit(cache=True, nogil=True)
def solve_theta2(th1, p):
    """theta2 [rad] on the guard for a given theta1 (post-impact, theta2 > theta1): closed form, then Newton.

    Offset arcs: theta1 + theta2 = 2 gamma + 2 delta exactly; otherwise up to 12
    Newton steps (finite-difference slope) on the reduced clearance from there.
    """
    gam = p[K.P_GAMMA]
    delta = math.atan2(p[K.P_E], p[K.P_L] - p[K.P_RHO0])
    th = np.empty(2)
    th[0] = th1
    th[1] = 2.0 * gam + 2.0 * delta - th1
    c1 = clamp(th1 - gam, p[K.P_PSI_HEEL], p[K.P_PSI_TOE])
    for _ in range(12):
        r = reduced_clearance(th, c1, p)
        if abs(r) < 1e-15:
            break
        h = 1e-7
        th[1] += h
        dr = (reduced_clearance(th, c1, p) - r) / h
        th[1] -= h
        if dr == 0.0 or not math.isfinite(dr):
            break
        th[1] -= r / dr
    return th[1]


@nb.njit(cache=True, nogil=True)
def strike_angles(alpha, p, out):
    """Heel-strike angles [theta1, theta2] with theta1 - theta2 = 2 alpha on the guard (closed form for offset arcs)."""
    K.offset_arc_heel_strike(alpha, p, out)
    if p[K.P_RHO1] == 0.0 and p[K.P_RHO2] == 0.0 and p[K.P_PSI_HEEL] <= -HALF_PI and p[K.P_PSI_TOE] >= HALF_PI:
        return
    gam = p[K.P_GAMMA]
    s = out[0] - alpha  # mean angle (theta1 + theta2) / 2
    th = np.empty(2)
    for _ in range(30):
        th[0], th[1] = s + alpha, s - alpha
        c1 = clamp(th[0] - gam, p[K.P_PSI_HEEL], p[K.P_PSI_TOE])
        r = reduced_clearance(th, c1, p)
        if abs(r) < 1e-15:
            break
        h = 1e-7
        th[0], th[1] = s + h + alpha, s + h - alpha
        dr = (reduced_clearance(th, clamp(th[0] - gam, p[K.P_PSI_HEEL], p[K.P_PSI_TOE]), p) - r) / h
        if dr == 0.0 or not math.isfinite(dr):
            break
        s -= r / dr
    out[0], out[1] = s + alpha, s - alpha


@nb.njit(cache=True, nogil=True)
def n_at_alpha(alpha, p, blk, th):
    """(N11, N12, N22) [kg m^2] at the heel-strike configuration of half inter-leg angle alpha (p with gamma = 0)."""
    strike_angles(alpha, p, th)
    gam = p[K.P_GAMMA]
    if not (abs(th[0] - gam) < HALF_PI and abs(th[1] - gam) < HALF_PI):
        return math.nan, math.nan, math.nan  # no heel-strike configuration (e.g. rho0 = l with e != 0)
    c1 = clamp(th[0] - p[K.P_GAMMA], p[K.P_PSI_HEEL], p[K.P_PSI_TOE])
    c2 = clamp(th[1] - p[K.P_GAMMA], p[K.P_PSI_HEEL], p[K.P_PSI_TOE])
    K.impact_blocks_pivot(th, c1, c2, p, blk)
    return n_from_blocks(blk)


@nb.njit(cache=True)
def _n_many(alphas, P, out, sv):
    """N (out[i]) and (sigma1, sigma2) (sv[i]) for parameter rows P[i] and alphas[i]."""
    blk = np.empty((3, 2, 2))
    th = np.empty(2)
    for i in range(alphas.shape[0]):
        n11, n12, n22 = n_at_alpha(alphas[i], P[i], blk, th)
        out[i, 0, 0], out[i, 0, 1], out[i, 1, 0], out[i, 1, 1] = n11, n12, n12, n22
        sv[i, 0], sv[i, 1] = sym2_eigvals(n11, n12, n22)


# ------------------------------------------------------------------ API
def heel_strike(params, theta, dtheta) -> HeelStrike:
    """Inelastic heel-strike at pre-impact angles theta [rad] and rates dtheta [rad/s]; legs swapped.

    The stance leg turns about s(clamp(theta1 - gamma)), the landing leg touches
    at s(clamp(theta2 - gamma)) (the sole, or its heel / toe end as a point).
    """
    th, _ = _checks.rows(theta, 2, "theta")
    dth, _ = _checks.rows(dtheta, 2, "dtheta")
    if th.shape[0] != 1 or dth.shape[0] != 1:
        raise InputError(f"heel_strike takes one state: theta and dtheta of shape (2,); got {np.shape(theta)}, {np.shape(dtheta)}")
    if params.m == 0.0 and params.I == 0.0:
        raise InputError("heel_strike needs massive legs (m > 0 or I > 0): the post-impact leg rates are undetermined otherwise")
    p = params.vector()
    c1 = min(params.psi_toe, max(params.psi_heel, th[0][0] - params.gamma))
    dthp, dE, lam = impact_core(np.ascontiguousarray(th[0]), np.ascontiguousarray(dth[0]), c1, p)
    return HeelStrike(th[0][::-1].copy(), dthp, float(dE), lam)


def _rows(params, alpha):
    al = _checks.angles(alpha, "alpha", 0.0, HALF_PI)
    P = np.repeat(params.replace(gamma=0.0).vector()[None, :], al.size, axis=0)
    return al, np.ascontiguousarray(al.reshape(-1), dtype=np.float64), P


def _evaluate(alphas, P):
    out = np.empty((alphas.size, 2, 2))
    sv = np.empty((alphas.size, 2))
    _n_many(alphas, np.ascontiguousarray(P), out, sv)
    return out, sv


def impact_matrix(params, alpha):
    """N(alpha) [kg m^2] at the heel-strike configuration with half inter-leg angle alpha (0 <= alpha < pi/2 rad).

    The configuration solves the guard with theta1 - theta2 = 2 alpha on level
    ground (offset arcs: theta = delta +- alpha, tan delta = e / (l - rho0)).
    Delta E = -1/2 dtheta^T N dtheta.  Shape (2, 2) or alpha.shape + (2, 2).  NaN where the guard has no
    configuration with both legs above the ground's horizontal (e.g. rho0 = l with e != 0: delta = +-pi/2).
    """
    al, flat, P = _rows(params, alpha)
    out, _ = _evaluate(flat, P)
    return out.reshape(al.shape + (2, 2))


def impact_singular_values(params, alpha):
    """(sigma1, sigma2) of N(alpha) [kg m^2]; floats for a float alpha, arrays otherwise."""
    al, flat, P = _rows(params, alpha)
    _, sv = _evaluate(flat, P)
    if al.ndim == 0:
        return float(sv[0, 0]), float(sv[0, 1])
    return sv[:, 0].reshape(al.shape), sv[:, 1].reshape(al.shape)


def strike_configuration(params, alpha) -> np.ndarray:
    """[theta1, theta2] [rad] of the heel-strike with half inter-leg angle alpha on the params' slope."""
    _checks.angles(alpha, "alpha", 0.0, HALF_PI)
    out = np.empty(2)
    strike_angles(float(alpha), params.vector(), out)
    return out


def sv_sweep(params, R, alpha):
    """sigma1, sigma2 [kg m^2] over rho0 (the paper's R) [m] x alpha [rad], shape (len(R), len(alpha)) (Fig. 6 axes)."""
    from semifoot_gen.analysis.shape import shape_sweep

    s = shape_sweep(params, {"rho0": R, "alpha": alpha})
    return s["sigma1"], s["sigma2"]


def heel_strike_contacts(traj) -> np.ndarray:
    """Which contact each heel-strike of a convex-foot run used: "sole", "heel" (end) or "toe" (end)."""
    hs = traj.events.of("heel_strike")
    if hs.impulse.shape[1] < 5:
        raise InputError("heel_strike_contacts needs a run of the convex model (its heel-strikes record the contact)")
    return np.array([CONTACT_NAMES[int(c)] for c in hs.impulse[:, 4]], dtype=str)

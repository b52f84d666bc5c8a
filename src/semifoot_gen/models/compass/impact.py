"""Inelastic heel-strike of the two-link model (Sec. III) and the singular values of N (Sec. IV).

Every function here takes the parameters of the two-link impact model
(CompassParams; a model's ``impact_model`` gives them, e.g. the locked kneed
biped); the public, model-generic entry points are in semifoot_gen.impact.

Two derivations of the same impact are kept side by side:

* the paper's route, eqs. (10)-(15): impulse lambda_I = X_I^-1 J_I dq^-,
  X_I = J_I Mbar^-1 J_I^T, used by :func:`heel_strike`;
* the null-space route (derive/models/compass/: impact_blocks): the post-impact
  velocity is the Mbar-orthogonal projection of dq^- onto range(H+), used by
  :func:`impact_matrix`, :func:`impact_singular_values` and :func:`sv_sweep`;
  the blocks are evaluated from their coefficients in cos(alpha)
  (impact_block_coeffs), per point here and over a whole grid in
  :mod:`semifoot_gen.models.compass.sv_grid` (same arithmetic, same bits).

The tests hold one against the other.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from semifoot_gen import _checks
from semifoot_gen.models.compass.kernels import K
from semifoot_gen.errors import InputError
from semifoot_gen.hybrid import small as SM
from semifoot_gen.impact.algebra import (  # noqa: F401  (place_rows: the models' jump rows)
    HeelStrike, n_from_blocks, place_rows, sym2_eigvals, sym2_pinv, trailing_foot_velocity,
)
from semifoot_gen.models.compass.sv_grid import N_ENTRIES, coeff_row, poly, sv_grid

HALF_PI = 0.5 * math.pi


# ------------------------------------------------------------------ numba cores
@nb.njit(cache=True, nogil=True)
def heel_strike_core(th, dth, p):
    """Eqs. (10)-(15) at leg angles th; returns (dtheta+, Delta E_hs, lambda_I).

    Needs Mbar invertible (m > 0 or I > 0).  Small dense algebra as loops
    (hybrid/small.py): this runs inside every compiled step.
    """
    Mb = np.empty((6, 6))
    J = np.empty((4, 6))
    H = np.empty((6, 2))
    K.ext_mass_matrix(th, p, Mb)
    K.impact_jacobian(th, p, J)
    K.pre_impact_map(th, p, H)
    dq = SM.matvec(H, dth)
    MinvJT, _ = SM.solve(Mb, SM.transpose(J))
    X = SM.matmul(J, MinvJT)
    lam, _ = SM.solve_vec(X, SM.matvec(J, dq))
    dqp = dq - SM.matvec(MinvJT, lam)
    dE = 0.5 * SM.dot(dqp, SM.matvec(Mb, dqp)) - 0.5 * SM.dot(dq, SM.matvec(Mb, dq))
    out = np.empty(2)
    out[0] = dqp[K.Q_TH2]  # the legs swap (eq. 15): the landing leg is the new stance leg
    out[1] = dqp[K.Q_TH1]
    return out, dE, lam


@nb.njit(cache=True, nogil=True, inline="always")
def _heel_strike_solution(th, dth, p):
    """(blocks [Mpre, A, B], A^-1 as (a00, a01, a10, a11), w+) of the null-space heel-strike A w+ = B dtheta^- at th."""
    blk = np.empty((3, 2, 2))
    K.heel_strike_blocks(th, p, blk)
    A, B = blk[1], blk[2]
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    ai = (A[1, 1] / det, -A[0, 1] / det, -A[1, 0] / det, A[0, 0] / det)
    bd0 = B[0, 0] * dth[0] + B[0, 1] * dth[1]
    bd1 = B[1, 0] * dth[0] + B[1, 1] * dth[1]
    w = np.empty(2)
    w[0] = ai[0] * bd0 + ai[1] * bd1
    w[1] = ai[2] * bd0 + ai[3] * bd1
    return blk, ai, w


@nb.njit(cache=True, nogil=True, inline="always")
def _rate_rows(J, ai, R, c0, ncols, sign):
    """J[row, c0 + j] = sign (A^-1 R)[leg, j] on the swapped rows (row 0 is the landing leg 2's rate)."""
    for row, leg in ((0, 1), (1, 0)):
        a0, a1 = (ai[2], ai[3]) if leg == 1 else (ai[0], ai[1])
        for j in range(ncols):
            J[row, c0 + j] = sign * (a0 * R[0, j] + a1 * R[1, j])


@nb.njit(cache=True, nogil=True, inline="always")
def _state_jacobian(th, dth, p, blk, ai, w, J):
    """J[:2, :4] = d[dtheta1+, dtheta2+]/d[theta1, theta2, dtheta1, dtheta2] (generated heel_strike_residual_jacobian).

    dw+/d theta = -A^-1 dr/d theta, dw+/d dtheta^- = A^-1 B.
    """
    Rj = np.empty((2, 2))
    K.heel_strike_residual_jacobian(th, dth, w, p, Rj)
    _rate_rows(J, ai, Rj, 0, 2, -1.0)
    _rate_rows(J, ai, blk[2], 2, 2, 1.0)


@nb.njit(cache=True, nogil=True, inline="always")
def _swapped_and_energy(blk, w, dth):
    """(dtheta+ in the swapped order of eq. (15), Delta E_hs = 1/2 w+^T A w+ - 1/2 dtheta^T Mpre dtheta)."""
    Mp, A = blk[0], blk[1]
    wa = w[0] * (A[0, 0] * w[0] + A[0, 1] * w[1]) + w[1] * (A[1, 0] * w[0] + A[1, 1] * w[1])
    dm = dth[0] * (Mp[0, 0] * dth[0] + Mp[0, 1] * dth[1]) + dth[1] * (Mp[1, 0] * dth[0] + Mp[1, 1] * dth[1])
    out = np.empty(2)
    out[0], out[1] = w[1], w[0]
    return out, 0.5 * (wa - dm)


@nb.njit(cache=True, nogil=True)
def heel_strike_jac(th, dth, p):
    """The heel-strike map and its exact Jacobian in the state at leg angles th, by the null-space route.

    Returns (dtheta+ (2,), Delta E_hs [J], J (2, 4)) with
    J = d[dtheta1+, dtheta2+]/d[theta1, theta2, dtheta1, dtheta2]: what the
    Newton solver's exact step Jacobian needs (no parameter kernel is
    compiled).  dtheta+ is in the swapped order of eq. (15), as
    heel_strike_core returns it.  A w+ = B dtheta^- (generated
    heel_strike_blocks) gives w+; its derivatives come from the generated
    residual partials (derive/models/compass/: heel_strike_partials).
    """
    blk, ai, w = _heel_strike_solution(th, dth, p)
    J = np.empty((2, 4))
    _state_jacobian(th, dth, p, blk, ai, w, J)
    out, dE = _swapped_and_energy(blk, w, dth)
    return out, dE, J


@nb.njit(cache=True, nogil=True)
def heel_strike_jac_wide(th, dth, p):
    """heel_strike_jac with the energy change's row and the parameter columns, for sensitivities.

    Returns (dtheta+ (2,), Delta E_hs [J], J (3, 4 + N_PARAMS)) with
    J = d[dtheta1+, dtheta2+, Delta E_hs]/d[theta1, theta2, dtheta1, dtheta2, p];
    J[:2, :4] is heel_strike_jac's.
    """
    blk, ai, w = _heel_strike_solution(th, dth, p)
    Mp, B = blk[0], blk[2]
    npar = K.N_PARAMS
    J = np.empty((3, 4 + npar))
    _state_jacobian(th, dth, p, blk, ai, w, J)
    Rp = np.empty((2, npar))
    K.heel_strike_residual_parameter_jacobian(th, dth, w, p, Rp)
    _rate_rows(J, ai, Rp, 4, npar, -1.0)
    Eg = np.empty(2 + npar)
    K.heel_strike_energy_gradient(th, dth, w, p, Eg)
    for j in range(2 + npar):
        J[2, j if j < 2 else j + 2] = Eg[j]
    for j in range(2):
        J[2, 2 + j] = w[0] * B[0, j] + w[1] * B[1, j] - (Mp[j, 0] * dth[0] + Mp[j, 1] * dth[1])
    out, dE = _swapped_and_energy(blk, w, dth)
    return out, dE, J


@nb.njit(cache=True)
def blocks_at(c_alpha, kc, blk):
    """impact_blocks at cos(alpha) = c_alpha from their coefficients kc (generated impact_block_coeffs)."""
    for r in range(N_ENTRIES):
        blk[r // 4, (r // 2) % 2, r % 2] = poly(coeff_row(kc, r), c_alpha)


@nb.njit(cache=True)
def _n_alpha(alpha, kc, blk):
    blocks_at(math.cos(alpha), kc, blk)
    return n_from_blocks(blk)


@nb.njit(cache=True)
def _coeffs(p):
    kc = np.empty((N_ENTRIES, K.N_BLOCK_COEFFS))
    K.impact_block_coeffs(p, kc)
    return kc


@nb.njit(cache=True)
def _n_many(alphas, p, out):
    blk = np.empty((3, 2, 2))
    kc = _coeffs(p)
    for i in range(alphas.shape[0]):
        n11, n12, n22 = _n_alpha(alphas[i], kc, blk)
        out[i, 0, 0] = n11
        out[i, 0, 1] = n12
        out[i, 1, 0] = n12
        out[i, 1, 1] = n22


@nb.njit(cache=True)
def _sv_many(alphas, p, out):
    blk = np.empty((3, 2, 2))
    kc = _coeffs(p)
    for i in range(alphas.shape[0]):
        out[i, 0], out[i, 1] = sym2_eigvals(*_n_alpha(alphas[i], kc, blk))


# ------------------------------------------------------------------ two-link API
def heel_strike(params, theta, dtheta) -> HeelStrike:
    """Inelastic heel-strike of eqs. (10)-(15) at pre-impact angles and rates.

    theta = [theta1-, theta2-] (rad; on level ground usually [alpha, -alpha]),
    dtheta = [dtheta1-, dtheta2-] (rad/s).  The legs swap: the returned
    angles are [theta2-, theta1-]; each angle must lie in (gamma - pi/2,
    gamma + pi/2) (InputError naming the index).  Kneed parameters use their locked
    two-link model (see :class:`semifoot_gen.KneedParams`).
    """
    th, _ = _checks.rows(theta, 2, "theta")
    dth, _ = _checks.rows(dtheta, 2, "dtheta")
    if th.shape[0] != 1 or dth.shape[0] != 1:
        raise InputError(f"heel_strike takes one state: theta and dtheta of shape (2,); got {np.shape(theta)}, {np.shape(dtheta)}")
    _checks.leg_angles(th[0], params.gamma, "theta")
    if params.m == 0.0 and params.I == 0.0:
        raise InputError(
            "heel_strike needs massive legs (m > 0 or I > 0): with massless legs (McGeer's synthetic wheel) "
            "the post-impact leg velocities are undetermined; impact_matrix gives the dissipation"
        )
    dthp, dE, lam = heel_strike_core(th[0], dth[0], params.vector())
    return HeelStrike(th[0][::-1].copy(), dthp, float(dE), lam)


def impact_matrix(params, alpha):
    """N(alpha) of eq. (20) [kg m^2]: Delta E_hs = -1/2 dtheta^T N dtheta (eq. 21).

    alpha (rad, half inter-leg angle, 0 <= alpha < pi/2) may be a float or an
    array; the result has shape (2, 2) or alpha.shape + (2, 2).  On a slope the
    impact configuration is theta = (gamma + alpha, gamma - alpha); N does not
    depend on gamma.
    """
    p = params.vector()
    al = _checks.angles(alpha, "alpha", 0.0, HALF_PI)
    flat = np.ascontiguousarray(al.reshape(-1))
    out = np.empty((flat.size, 2, 2))
    _n_many(flat, p, out)
    return out.reshape(al.shape + (2, 2))


def impact_singular_values(params, alpha):
    """(sigma1, sigma2) of N(alpha), eq. (29), in closed form for the symmetric 2 x 2 [kg m^2].

    N is symmetric positive semi-definite, so its singular values are its
    eigenvalues (docs/paper-notes.md, note 7).  Floats for a float alpha, arrays otherwise.
    """
    p = params.vector()
    al = _checks.angles(alpha, "alpha", 0.0, HALF_PI)
    flat = np.ascontiguousarray(al.reshape(-1))
    out = np.empty((flat.size, 2))
    _sv_many(flat, p, out)
    if al.ndim == 0:
        return float(out[0, 0]), float(out[0, 1])
    return out[:, 0].reshape(al.shape), out[:, 1].reshape(al.shape)


def sv_sweep(params, R, alpha, R_max=None):
    """sigma1, sigma2 of N on the grid R x alpha (Fig. 6), in parallel over the cores.

    R: 1-D array of foot radii in [0, l] m; alpha: 1-D array in [0, pi/2) rad.
    Returns two arrays of shape (len(R), len(alpha)).  Every other parameter
    comes from ``params``.
    """
    hp = params
    R_max = hp.l if R_max is None else R_max
    Rs = np.ascontiguousarray(_checks.angles(R, "R", 0.0, R_max, hi_open=False), dtype=np.float64)
    al = np.ascontiguousarray(_checks.angles(alpha, "alpha", 0.0, HALF_PI), dtype=np.float64)
    if Rs.ndim != 1 or al.ndim != 1:
        raise InputError(f"R and alpha must be 1-D arrays; got shapes {Rs.shape} and {al.shape}")
    s1 = np.empty((Rs.size, al.size))
    s2 = np.empty_like(s1)
    if sv_grid(Rs, al, hp.vector(), s1, s2):
        i, j = np.argwhere(~(np.isfinite(s1) & np.isfinite(s2)))[0]
        raise FloatingPointError(f"sv_sweep: non-finite singular value at R[{i}]={Rs[i]}, alpha[{j}]={al[j]}")
    return s1, s2


def closed_form_R_eq_l(params, alpha):
    """Derived N_{R=l}(alpha) of eqs. (33)-(36) [kg m^2] (evaluated with R = l).

    With I = 0 the point-mass-leg form is used, in which the factor m cancels
    (finite for McGeer's massless legs); with I > 0 the general form.
    """
    hp = params
    al = _checks.angles(alpha, "alpha", 0.0, HALF_PI)
    p = hp.replace(R=hp.l).vector()
    kernel = K.n_r_eq_l_point_legs if hp.I == 0.0 else K.n_r_eq_l
    return np.vectorize(lambda x: kernel(x, p), otypes=[float])(al)[()]


def closed_form_alpha0(params) -> float:
    """Derived N_{alpha=0} of eqs. (39)-(40) [kg m^2] (point-mass-leg form when I = 0)."""
    hp = params
    kernel = K.n_alpha0_point_legs if hp.I == 0.0 else K.n_alpha0
    return float(kernel(hp.vector()))


def capabilities(impact_model, R_max) -> dict:
    """The impact capabilities of a model whose heel-strike is the two-link model ``impact_model(params)``.

    R_max(params): the largest foot radius the model allows (sweeps check R
    against it before any work).
    """

    def sweep(params, R, alpha):
        return sv_sweep(impact_model(params), R, alpha, R_max=R_max(params))

    return {
        "impact_matrix": lambda params, alpha: impact_matrix(impact_model(params), alpha),
        "impact_singular_values": lambda params, alpha: impact_singular_values(impact_model(params), alpha),
        "sv_sweep": sweep,
        "closed_form_R_eq_l": lambda params, alpha: closed_form_R_eq_l(impact_model(params), alpha),
        "closed_form_alpha0": lambda params: closed_form_alpha0(impact_model(params)),
        "trailing_foot_velocity": lambda params, th, dthp: trailing_foot_velocity(impact_model(params), th, dthp, K),
    }

"""Heel-strike (Sec. III) and N(alpha) (Sec. IV) against independent references."""

import numpy as np
import pytest
from hypothesis import given, strategies as st

from conftest import compass_params
from semifoot_gen import (
    CompassParams, InputError, heel_strike, impact_matrix, impact_singular_values, sv_sweep,
)
from semifoot_gen.reporting import printed
from semifoot_gen.models.compass.kernels import K as K
from semifoot_gen.impact import closed_form_alpha0, closed_form_R_eq_l


# ----------------------------------------------------------------- references
def paper_route_N(p, th1, th2):
    """Eq. (20) with numpy: N = H^T J^T (J Mbar^-1 J^T)^-1 J H from the M-bar, J_I, H kernels."""
    v = p.vector()
    th = np.array([th1, th2])
    Mb, J, H = np.empty((6, 6)), np.empty((4, 6)), np.empty((6, 2))
    K.ext_mass_matrix(th, v, Mb)
    K.impact_jacobian(th, v, J)
    K.pre_impact_map(th, v, H)
    X = J @ np.linalg.solve(Mb, J.T)
    return H.T @ J.T @ np.linalg.solve(X, J @ H), (Mb, J, H)


def _u(t):
    return np.array([np.sin(t), np.cos(t)])


def _du(t):
    return np.array([np.cos(t), -np.sin(t)])


def _cross(r, v):
    return r[0] * v[1] - r[1] * v[0]


def momentum_route(p, th, dth):
    """A third derivation, by hand: conservation of angular momentum (Goswami et al. 1996 method).

    The impulse acts at the new contact point P and at the hip, so (i) the whole
    robot's angular momentum about P and (ii) the trailing leg's about the hip
    are conserved.  Positions and velocities are written here from the model
    description (Fig. 1), not taken from the derivation.
    """
    mH, m, l, a, b, R, I, gam = p.m_H, p.m, p.l, p.a, p.b, p.R, p.I, p.gamma
    t_dir, n_dir = np.array([np.cos(gam), -np.sin(gam)]), np.array([np.sin(gam), np.cos(gam)])
    c1 = R * th[0] * t_dir + R * n_dir
    hip = c1 + (l - R) * _u(th[0])
    c2 = hip - (l - R) * _u(th[1])
    P = c2 - R * n_dir
    pos = {"hip": hip, "m1": c1 + (a - R) * _u(th[0]), "m2": hip - b * _u(th[1])}

    def pre(w):  # leg 1 rolls
        vh = R * w[0] * t_dir + (l - R) * w[0] * _du(th[0])
        return {"hip": vh, "m1": R * w[0] * t_dir + (a - R) * w[0] * _du(th[0]), "m2": vh - b * w[1] * _du(th[1])}, w

    def post(w):  # w = [dtheta1+, dtheta2+]: leg 2 now rolls with angle th[1]
        vh = R * w[0] * t_dir + (l - R) * w[0] * _du(th[1])
        v = {"hip": vh, "m2": R * w[0] * t_dir + (a - R) * w[0] * _du(th[1]), "m1": vh - b * w[1] * _du(th[0])}
        return v, np.array([w[1], w[0]])  # leg rates in (leg 1, leg 2) order

    def moments(state):
        v, w = state
        whole = mH * _cross(pos["hip"] - P, v["hip"]) + sum(
            m * _cross(pos[k] - P, v[k]) for k in ("m1", "m2")
        ) - I * (w[0] + w[1])  # a leg's counter-clockwise rate is -dtheta
        trailing = m * _cross(pos["m1"] - hip, v["m1"]) - I * w[0]
        return np.array([whole, trailing])

    target = moments(pre(np.asarray(dth)))
    A = np.column_stack([moments(post(e)) for e in np.eye(2)])
    return np.linalg.solve(A, target)


# ----------------------------------------------------------------- agreement of derivations
@given(compass_params(), st.floats(0.05, 0.6), st.integers(0, 10**6))
def test_paper_route_equals_momentum_route(p, alpha, seed):
    th = np.array([p.gamma + alpha, p.gamma - alpha])
    dth = np.random.default_rng(seed).uniform(-2, 2, 2)
    hs = heel_strike(p, th, dth)
    np.testing.assert_allclose(hs.dtheta, momentum_route(p, th, dth), rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(hs.theta, th[::-1])


@given(compass_params(), st.floats(0.0, 0.7))
def test_nullspace_N_equals_paper_route_N(p, alpha):
    """impact_matrix (null-space route, level-ground kernel) vs eq. (20) on the slope of p."""
    N_paper, _ = paper_route_N(p, p.gamma + alpha, p.gamma - alpha)
    np.testing.assert_allclose(impact_matrix(p, alpha), N_paper, rtol=1e-10, atol=1e-10 * np.abs(N_paper).max())


@given(compass_params(), st.floats(0.02, 0.7), st.integers(0, 10**6))
def test_energy_eq12_equals_eq21(p, alpha, seed):
    th = np.array([p.gamma + alpha, p.gamma - alpha])
    dth = np.random.default_rng(seed).uniform(-2, 2, 2)
    hs = heel_strike(p, th, dth)
    N = impact_matrix(p, alpha)
    assert hs.energy_change <= 1e-12 * (1 + dth @ dth)
    assert hs.energy_change == pytest.approx(-0.5 * dth @ N @ dth, rel=1e-9, abs=1e-11)


@given(compass_params(), st.floats(0.02, 0.7), st.integers(0, 10**6))
def test_post_impact_velocity_satisfies_constraints(p, alpha, seed):
    """Eq. (11): J_I dq+ = 0, with dq+ from eq. (14) and lambda_I from eq. (13)."""
    th = np.array([p.gamma + alpha, p.gamma - alpha])
    dth = np.random.default_rng(seed).uniform(-2, 2, 2)
    _, (Mb, J, H) = paper_route_N(p, *th)
    hs = heel_strike(p, th, dth)
    dq_minus = H @ dth
    dq_plus = dq_minus - np.linalg.solve(Mb, J.T @ hs.impulse)
    scale = np.abs(dq_minus).max() + 1
    np.testing.assert_allclose(J @ dq_plus, 0, atol=1e-11 * scale)
    np.testing.assert_allclose([dq_plus[5], dq_plus[2]], hs.dtheta, rtol=1e-12, atol=1e-12 * scale)


# ----------------------------------------------------------------- structure of N
@given(compass_params(), st.floats(0.0, 1.2))
def test_N_symmetric_positive_semidefinite(p, alpha):
    N = impact_matrix(p, alpha)
    assert N[0, 1] == N[1, 0]
    ev = np.linalg.eigvalsh(N)
    assert ev.min() >= -1e-12 * max(ev.max(), 1e-300)
    s1, s2 = impact_singular_values(p, alpha)
    np.testing.assert_allclose([s1, s2], ev[::-1], rtol=1e-9, atol=1e-12 * ev.max())


@given(compass_params(R=1.0), st.floats(0.01, 1.2))
def test_R_eq_l_closed_forms(p, alpha):
    """Eqs. (33)-(36): derived N_{R=l} vs numeric N (both with I) and, for I = 0, vs the printed form."""
    N = impact_matrix(p, alpha)
    c = closed_form_R_eq_l(p, alpha)
    np.testing.assert_allclose(N, c * np.array([[1, -1], [-1, 1]]), rtol=1e-10, atol=1e-12 * abs(c))
    s1, s2 = impact_singular_values(p, alpha)
    assert s1 == pytest.approx(2 * c, rel=1e-10)  # "2 N_{R=l} = sigma1"
    assert abs(s2) <= 1e-12 * s1
    p0 = p.replace(I=0.0)
    assert closed_form_R_eq_l(p0, alpha) == pytest.approx(printed.N_R_eq_l(p0, alpha), rel=1e-10)
    assert impact_matrix(p0, alpha)[0, 0] == pytest.approx(printed.N_R_eq_l(p0, alpha), rel=1e-10)


@given(compass_params())
def test_alpha0_closed_forms(p):
    """Eqs. (39)-(40): N(0) = N_{alpha=0} [[1,-1],[-1,1]]; derived vs numeric vs printed (I = 0)."""
    N = impact_matrix(p, 0.0)
    c = closed_form_alpha0(p)
    np.testing.assert_allclose(N, c * np.array([[1, -1], [-1, 1]]), rtol=1e-10, atol=1e-12 * abs(c))
    p0 = p.replace(I=0.0)
    assert closed_form_alpha0(p0) == pytest.approx(printed.N_alpha0(p0), rel=1e-10)
    assert impact_matrix(p0, 0.0)[0, 0] == pytest.approx(printed.N_alpha0(p0), rel=1e-10)


def test_sigma2_vanishes_as_alpha_goes_to_zero(table1):
    p = table1.replace(R=0.3)
    s2 = [impact_singular_values(p, a)[1] for a in (1e-1, 1e-2, 1e-3)]
    s1 = impact_singular_values(p, 1e-3)[0]
    assert s2[0] > s2[1] > s2[2] > 0
    assert s2[2] < 1e-5 * s1  # sigma2 = O(alpha^2)
    assert abs(impact_singular_values(p, 0.0)[1]) <= 1e-12 * s1


def test_zero_dissipation_on_equal_rates(table1):
    """Eqs. (37)-(38): at R = l, Delta E_hs = 0 iff dtheta1- = dtheta2-."""
    p = table1.replace(R=1.0)
    hs = heel_strike(p, [0.3, -0.3], [1.2, 1.2])
    assert abs(hs.energy_change) < 1e-12
    assert heel_strike(p, [0.3, -0.3], [1.2, 0.2]).energy_change < -0.1


def test_mcgeer_synthetic_wheel_dissipates_nothing():
    """McGeer (1990): massless legs, R = l: N is the zero matrix (eq. 35 has the factor m)."""
    p = CompassParams(m=0.0, R=1.0)
    for alpha in (0.0, 0.1, 0.4, 0.9):
        np.testing.assert_allclose(impact_matrix(p, alpha), 0.0, atol=1e-12 * p.m_H * p.l**2)
    assert closed_form_R_eq_l(p, 0.3) == 0.0
    with pytest.raises(InputError, match="massless legs"):
        heel_strike(p, [0.3, -0.3], [1.0, 0.5])


def test_massless_legs_with_small_feet_still_dissipate():
    """m = 0, R < l: only the hip mass, whose velocity component along the new leg is lost."""
    p = CompassParams(m=0.0, R=0.0)
    alpha = 0.3
    # hip speed v = l dth1 perpendicular to leg 1; new leg 2 is at 2 alpha: kept v cos(2 alpha).
    dth1 = 1.0
    expected = 0.5 * p.m_H * (p.l * dth1) ** 2 * (1 - np.cos(2 * alpha) ** 2)
    N = impact_matrix(p, alpha)
    assert 0.5 * N[0, 0] * dth1**2 == pytest.approx(expected, rel=1e-12)


def test_point_feet_impact_equals_goswami(table1):
    """R = 0: the classical compass-gait impact, Goswami et al. (1996) Q- dth- = Q+ dth+.

    Q matrices transcribed for this project's convention (stance first, angles
    positive with the hip ahead of the lower end), a = b = 0.5, level ground.
    """
    mH, m, l, a, b = table1.m_H, table1.m, table1.l, table1.a, table1.b
    alpha = 0.25
    c = np.cos(2 * alpha)
    # (ii) trailing leg about the hip: m b^2 dth2+ - m l b c dth1+ = -m a b dth1-  (pre/post: stance/swing)
    # (i) whole robot about the new contact point
    Qm = np.array([[(mH * l**2 + 2 * m * a * l) * c - m * a * b, -m * a * b], [-m * a * b, 0.0]])
    Qp = np.array(
        [[mH * l**2 + m * a**2 + m * l * (l - b * c), m * b * (b - l * c)], [-m * b * l * c, m * b**2]]
    )
    dth = np.array([1.1, 0.4])
    expected = np.linalg.solve(Qp, Qm @ dth)
    hs = heel_strike(table1, [alpha, -alpha], dth)
    np.testing.assert_allclose(hs.dtheta, expected, rtol=1e-12)


# ----------------------------------------------------------------- printed matrices
@given(compass_params(gamma=0.0), st.floats(-0.6, 0.6), st.floats(-0.6, 0.6))
def test_derived_matrices_equal_printed_ones(p, t1, t2):
    _, (Mb, J, H) = paper_route_N(p, t1, t2)
    np.testing.assert_allclose(Mb[:3, :3], printed.M_i(p, t1), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(Mb[3:, 3:], printed.M_i(p, t2), rtol=1e-13, atol=1e-13)
    np.testing.assert_array_equal(Mb[:3, 3:], 0.0)
    np.testing.assert_allclose(J, printed.J_I(p, t1, t2), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(H, printed.H(p, t1, t2), rtol=1e-13, atol=1e-13)


# ----------------------------------------------------------------- sweeps and input errors
def test_sv_sweep_equals_pointwise(table1):
    R = np.linspace(0, 1, 5)
    al = np.linspace(0, 0.6, 4)
    s1, s2 = sv_sweep(table1, R=R, alpha=al)
    assert s1.shape == (5, 4)
    for i, r in enumerate(R):
        a1, a2 = impact_singular_values(table1.replace(R=r), al)
        np.testing.assert_array_equal(s1[i], a1)
        np.testing.assert_array_equal(s2[i], a2)


def test_array_alpha_shapes(table1):
    al = np.linspace(0.1, 0.5, 6).reshape(2, 3)
    assert impact_matrix(table1, al).shape == (2, 3, 2, 2)
    s1, s2 = impact_singular_values(table1, al)
    assert s1.shape == (2, 3)


@pytest.mark.parametrize(
    "call, msg",
    [
        (lambda p: sv_sweep(p, R=[0.0, 1.5], alpha=[0.1]), r"R=1.5 at index \(1,\)"),
        (lambda p: sv_sweep(p, R=[[0.1]], alpha=[0.1]), "1-D"),
        (lambda p: impact_matrix(p, np.nan), "alpha is not finite"),
        (lambda p: impact_matrix(p, 2.0), r"alpha=2.0"),
        (lambda p: heel_strike(p, [0.2, -0.2], [np.inf, 0.0]), "dtheta is not finite"),
        (lambda p: heel_strike(p, [[0.2, -0.2]] * 2, [[0.0, 0.0]] * 2), "one state"),
        (lambda p: heel_strike(p, [0.2], [0.0, 0.0]), r"theta must have shape \(2,\)"),
    ],
)
def test_bad_input_is_a_clear_error(table1, call, msg):
    with pytest.raises(InputError, match=msg):
        call(table1)


def test_non_params_argument():
    with pytest.raises(TypeError, match="CompassParams"):
        impact_matrix({"R": 0.1}, 0.2)


def test_sv_sweep_checks_R_against_the_model():
    from semifoot_gen import InputError, KneedParams

    with pytest.raises(InputError, match=r"R=0.6 at index \(1,\) is outside \[0.0, 0.5\]"):
        sv_sweep(KneedParams(), R=[0.1, 0.6], alpha=[0.2])

"""Stance dynamics of eq. (1) against hand-written references."""

import functools

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, strategies as st

from conftest import compass_params, rng_state
from derive.models import compass as dc
from semifoot_gen import CompassParams, InputError, bias, com_x, com_x_dot, energy, gravity, mass_matrix


def classical_compass(p, th, dth):
    """Point-foot compass gait (Goswami, Thuilot & Espiau 1996) in this project's convention.

    Written by hand from the textbook Lagrangian, on level ground, I = 0.
    """
    mH, m, l, a, b, g = p.m_H, p.m, p.l, p.a, p.b, p.g
    c = np.cos(th[0] - th[1])
    s = np.sin(th[0] - th[1])
    M = np.array([[(mH + m) * l**2 + m * a**2, -m * l * b * c], [-m * l * b * c, m * b**2]])
    Cdth = np.array([-m * l * b * s * dth[1] ** 2, m * l * b * s * dth[0] ** 2])
    G = np.array([-(mH * l + m * a + m * l) * g * np.sin(th[0]), m * b * g * np.sin(th[1])])
    return M, Cdth, G


@pytest.mark.parametrize("seed", range(5))
def test_point_feet_equal_classical_compass(seed, table1):
    th, dth = rng_state(seed)
    M, Cdth, G = classical_compass(table1, th, dth)
    np.testing.assert_allclose(mass_matrix(table1, th), M, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(gravity(table1, th), G, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(bias(table1, th, dth), Cdth + G, rtol=1e-12, atol=1e-12)


@given(compass_params(gamma=0.0, I=0.0), st.integers(0, 10**6))
def test_gravity_is_flat_foot_plus_rolling_term(p, seed):
    """Sec. II-C: g(theta) = g_flat(theta) + [M R g sin th1, 0] (eq. 8, compass version)."""
    th, dth = rng_state(seed)
    _, _, G_flat = classical_compass(p, th, dth)
    expected = G_flat + np.array([p.M * p.R * p.g * np.sin(th[0]), 0.0])
    np.testing.assert_allclose(gravity(p, th), expected, rtol=1e-12, atol=1e-12 * p.M * p.g * p.l)


def test_mass_matrix_linearises_to_flat_foot(table1):
    """M(0) with R > 0 equals the flat-foot M(0): the R-terms vanish at theta = 0 to first order."""
    p = table1.replace(R=0.4)
    M_flat, _, _ = classical_compass(table1, np.zeros(2), np.zeros(2))
    np.testing.assert_allclose(mass_matrix(p, [0.0, 0.0]), M_flat, rtol=1e-13)
    # but not at theta != 0: the paper's equivalence is only for the linearised system
    assert not np.allclose(mass_matrix(p, [0.3, -0.3]), classical_compass(p, [0.3, -0.3], [0, 0])[0])


@functools.cache
def _energy_gradient():
    """d E / d[theta, dtheta] from the derivation's Lagrangian (sympy, lambdified once)."""
    L = dc.lagrangian_terms()
    syms = [dc.th1, dc.th2, dc.dth1, dc.dth2] + dc.PARAMS
    return sp.lambdify(syms, [sp.diff(L["E"], s) for s in syms[:4]], "math")


def _energy_rate(p, th, dth, u):
    """dE/dt along eq. (1) using the symbolic gradient of E (derive) and the kernels' acceleration."""
    dE = np.array(_energy_gradient()(*th, *dth, *p.vector()))
    S = np.array([1.0, -1.0])
    ddth = np.linalg.solve(mass_matrix(p, th), S * u - bias(p, th, dth))
    return dE[:2] @ dth + dE[2:] @ ddth


@pytest.mark.parametrize("seed", range(4))
def test_energy_rate_is_hip_power(seed):
    """Sec. II-A: dE/dt = dtheta_H u_H; with u_H = 0 on level ground, dE/dt = 0."""
    r = np.random.default_rng(seed)
    p = CompassParams(R=r.uniform(0, 1), gamma=r.uniform(-0.1, 0.1), I=r.uniform(0, 0.2))
    th, dth = rng_state(seed)
    u = r.uniform(-5, 5)
    scale = abs(energy(p, th, dth)) + 1.0
    assert abs(_energy_rate(p, th, dth, 0.0)) < 1e-11 * scale
    assert _energy_rate(p, th, dth, u) == pytest.approx((dth[0] - dth[1]) * u, abs=1e-11 * scale)


@given(compass_params(gamma=0.0), st.integers(0, 10**6))
def test_com_matches_eqs_5_and_6(p, seed):
    th, dth = rng_state(seed)
    t1, t2 = th
    mH, m, l, a, b, R, M = p.m_H, p.m, p.l, p.a, p.b, p.R, p.M
    Xg = R * (t1 - np.sin(t1)) + ((mH * l + m * a + m * l) * np.sin(t1) - m * b * np.sin(t2)) / M
    dXg = R * dth[0] * (1 - np.cos(t1)) + (
        (mH * l + m * a + m * l) * dth[0] * np.cos(t1) - m * b * dth[1] * np.cos(t2)
    ) / M
    assert com_x(p, th) == pytest.approx(Xg, rel=1e-12, abs=1e-12)
    assert com_x_dot(p, th, dth) == pytest.approx(dXg, rel=1e-12, abs=1e-12)


def test_batched_rows_equal_single_calls(table1):
    th = np.random.default_rng(1).uniform(-0.5, 0.5, (7, 2))
    dth = np.random.default_rng(2).uniform(-2, 2, (7, 2))
    E = energy(table1, th, dth)
    assert E.shape == (7,)
    assert E[3] == energy(table1, th[3], dth[3])
    assert mass_matrix(table1, th).shape == (7, 2, 2)


@pytest.mark.parametrize(
    "theta, msg",
    [([0.1, 0.2, 0.3], r"shape \(2,\) or \(N, 2\)"), ([0.1, np.nan], "not finite at index"), ("abc", "numeric")],
)
def test_bad_state_is_a_clear_error(table1, theta, msg):
    with pytest.raises(InputError, match=msg):
        energy(table1, theta, [0.0, 0.0])


def test_contact_force_at_rest_is_the_weight():
    """Standing still on a slope gamma: F = M g, split into -M g sin(gamma) along and M g cos(gamma) normal."""
    from semifoot_gen import contact_force

    p = CompassParams(R=0.3, gamma=0.1)
    F = contact_force(p, [0.05, -0.1], [0.0, 0.0], [0.0, 0.0])
    np.testing.assert_allclose(F, [-p.M * p.g * np.sin(p.gamma), p.M * p.g * np.cos(p.gamma)], rtol=1e-13)


@given(compass_params(), st.integers(0, 10**6))
def test_contact_force_is_newton_on_the_mass_points(p, seed):
    """F = M (a_com + g z), a_com by central differences of the `points` kernel along theta(t) = th + dth t + ddth t^2 / 2."""
    from semifoot_gen import contact_force, points

    r = np.random.default_rng(seed)
    th, dth, ddth = r.uniform(-0.5, 0.5, 2), r.uniform(-2, 2, 2), r.uniform(-5, 5, 2)
    h = 1e-4

    def com(t):
        P = points(p, th + dth * t + 0.5 * ddth * t * t)
        return (p.m_H * P[1] + p.m * P[2] + p.m * P[3]) / p.M

    a = (com(h) - 2 * com(0.0) + com(-h)) / h**2
    F = p.M * (a + np.array([0.0, p.g]))
    t_dir, n_dir = np.array([np.cos(p.gamma), -np.sin(p.gamma)]), np.array([np.sin(p.gamma), np.cos(p.gamma)])
    scale = p.M * (p.g + 50 * p.l)
    np.testing.assert_allclose(contact_force(p, th, dth, ddth), [F @ t_dir, F @ n_dir], atol=1e-5 * scale)


def test_acceleration_solves_eq_1(table1):
    from semifoot_gen import acceleration

    th, dth = np.array([0.2, -0.3]), np.array([1.0, 0.4])
    dd = acceleration(table1, th, dth, 2.0)
    np.testing.assert_allclose(mass_matrix(table1, th) @ dd + bias(table1, th, dth), [2.0, -2.0], atol=1e-12)

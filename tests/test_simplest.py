"""The simplest walking model (Garcia, Chatterjee, Ruina & Coleman 1998) with feet of radius R.

References: Garcia et al., "The simplest walking model: stability, complexity,
and scaling", J. Biomech. Eng. 120 (1998): the equations of motion (their eqs.
for theta'' and phi''), the heel-strike condition phi = 2 theta and the
impact (theta+ = -theta-, theta'+ = cos(2 theta) theta'-, phi+ = -2 theta,
phi'+ = cos(2 theta) (1 - cos 2 theta) theta'-), and the fixed points at
gamma = 0.009 (long-period, stable: theta* = 0.20031090049483,
theta'* = -0.19983247291764; short-period, unstable: theta* = 0.19393736960624,
theta'* = -0.20386692731962).  Garcia's angles: theta = gamma - theta1 (stance
leg from the slope normal), phi = theta2 - theta1 (between the legs).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import semifoot_gen as sg
from semifoot_gen.analysis.gait import solver
from semifoot_gen.models.registry import model_named

MODEL = model_named("simplest")
K = MODEL.kernels
P = sg.SimplestParams
GAMMA = 0.009
LONG = (0.20031090049483, -0.19983247291764)
SHORT = (0.19393736960624, -0.20386692731962)
# The published digits hold to about 1e-10: our fixed points (residual < 1e-15, unchanged at rtol 1e-13 and
# h_max 0.01, and equal to a scipy solve_ivp shooting of the same kernels) differ from them by 5e-11 (long
# period) and 2.1e-10 (short period), the integration tolerance of the paper's computation.
PUBLISHED_TOL = 3e-10


def garcia(state, gamma):
    """(theta, theta', phi, phi') of a toolchain state [theta1, theta2, dtheta1, dtheta2]."""
    th1, th2, w1, w2 = state
    return gamma - th1, -w1, th2 - th1, w2 - w1


def toolchain(theta, dtheta, phi, dphi, gamma):
    return np.array([gamma - theta, gamma - theta + phi, -dtheta, -dtheta + dphi])


def garcia_rhs(theta, dtheta, phi, dphi, gamma):
    """Garcia's theta'' and phi''."""
    ddtheta = math.sin(theta - gamma)
    return ddtheta, ddtheta + dtheta**2 * math.sin(phi) - math.cos(theta - gamma) * math.sin(phi)


# ------------------------------------------------------------------ the derivation (SymPy)
@pytest.fixture(scope="module")
def derivation():
    pytest.importorskip("sympy")
    from derive.models import simplest as D

    return D


def test_derived_equations_are_garcias(derivation):
    """R = 0, g = l = 1: the leading order in m/M of the compass is theta'' = sin(theta - gamma),
    phi'' = theta'' + theta'^2 sin phi - cos(theta - gamma) sin phi (symbolically)."""
    import sympy as sp

    D = derivation
    th, ph, w, wp, gam = sp.symbols("theta phi dtheta dphi gamma", real=True)
    to_garcia = {D.th1: gam - th, D.th2: gam - th + ph, D.dth1: -w, D.dth2: -w + wp,
                 D.R: 0, D.g: 1, D.l: 1, D.gamma: gam}
    acc = D.accelerations().subs(to_garcia)
    ddtheta, ddphi = -acc[0], acc[1] - acc[0]  # theta = gamma - theta1, phi = theta2 - theta1
    assert sp.simplify(ddtheta - sp.sin(th - gam)) == 0
    assert sp.simplify(ddphi - (sp.sin(th - gam) + w**2 * sp.sin(ph) - sp.cos(th - gam) * sp.sin(ph))) == 0
    # heel-strike guard 2 gamma - theta1 - theta2 = 2 theta - phi: Garcia's phi = 2 theta
    assert sp.simplify((2 * D.gamma - D.th1 - D.th2).subs(to_garcia) - (2 * th - ph)) == 0


def test_derived_impact_is_garcias(derivation):
    """R = 0, on the guard (theta1 = gamma - theta, theta2 = gamma + theta): theta'+ = cos(2 theta) theta'-,
    phi'+ = cos(2 theta) (1 - cos 2 theta) theta'-, the swing rate before the impact irrelevant."""
    import sympy as sp

    D = derivation
    th, w, v = sp.symbols("theta dtheta v", real=True)
    hs = D.heel_strike().subs({D.R: 0, D.th1: D.gamma - th, D.th2: D.gamma + th, D.dth1: -w, D.dth2: v})
    dtheta_plus = -hs[0]  # new stance leg: theta'+ = -dtheta1+
    dphi_plus = hs[1] - hs[0]  # phi' = dtheta2 - dtheta1
    c = sp.cos(2 * th)
    assert sp.simplify(dtheta_plus - c * w) == 0
    assert sp.simplify(dphi_plus - c * (1 - c) * w) == 0
    # energy lost: the hip's kinetic energy change, M l^2 / 2 (cos^2 2 theta - 1) theta'^2
    assert sp.simplify(hs[2] - D.M * D.l**2 / 2 * (c**2 - 1) * w**2) == 0


def test_block_limit_is_the_limit_of_the_full_impact(derivation):
    """The leading-order balance (module docstring of derive/models/simplest.py) is lim A^-1 B as m/M -> 0."""
    import sympy as sp

    D = derivation
    _, A, B = D.compass_impact_blocks()
    imp = D.leading_order_impact()
    rng = np.random.default_rng(3)
    for _ in range(3):
        vals = {D.th1: rng.uniform(-0.4, -0.1), D.th2: rng.uniform(0.1, 0.4), D.dth1: rng.uniform(0.1, 1),
                D.dth2: rng.uniform(-1, 1), D.R: rng.uniform(0, 0.8), D.l: 1.0, D.gamma: rng.uniform(0, 0.1),
                D.M: rng.uniform(0.5, 2), D.beta: 1e-9}
        An = np.array(A.subs(vals).evalf(30), float)
        Bn = np.array(B.subs(vals).evalf(30), float)
        w = np.linalg.solve(An, Bn @ np.array([vals[D.dth1], vals[D.dth2]]))
        want = [float(imp["w1"].subs(vals)), float(imp["w2"].subs(vals))]
        np.testing.assert_allclose(w, want, rtol=1e-6, atol=1e-8)


# ------------------------------------------------------------------ the generated kernels
def test_kernels_equal_garcias_equations_and_impact():
    rng = np.random.default_rng(7)
    p = P(R=0.0).vector()
    for _ in range(20):
        theta, dtheta, phi, dphi = rng.uniform(-0.5, 0.5), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)
        y = toolchain(theta, dtheta, phi, dphi, GAMMA)
        dd = np.empty(2)
        K.accel(y[:2].copy(), y[2:].copy(), p, dd)
        want = garcia_rhs(theta, dtheta, phi, dphi, GAMMA)
        assert -dd[0] == pytest.approx(want[0], abs=1e-13)
        assert dd[1] - dd[0] == pytest.approx(want[1], abs=1e-13)
    # Garcia's impact from the public heel_strike: theta+ = -theta-, phi+ = -2 theta-, rates as above
    theta, dtheta = -0.2, -0.21
    y = toolchain(theta, dtheta, 2 * theta, 0.3, GAMMA)
    hs = sg.heel_strike(P(), y[:2], y[2:])
    th_p, w_p, ph_p, dph_p = garcia(np.concatenate([hs.theta, hs.dtheta]), GAMMA)
    c = math.cos(2 * theta)
    assert (th_p, ph_p) == pytest.approx((-theta, -2 * theta), abs=1e-15)
    assert (w_p, dph_p) == pytest.approx((c * dtheta, c * (1 - c) * dtheta), abs=1e-14)


# ------------------------------------------------------------------ Garcia's gaits
def test_long_period_gait_at_gamma_0009():
    g = sg.find_gait(P(gamma=GAMMA), sg.Passive())
    assert g.converged and g.stable, g.reason
    theta, dtheta, phi, _ = garcia(g.state, GAMMA)
    assert (theta, dtheta) == pytest.approx(LONG, abs=PUBLISHED_TOL)
    assert phi == pytest.approx(2 * theta, abs=1e-15)  # Garcia: phi+ = -2 theta- = 2 theta+
    assert g.period == pytest.approx(3.8824637, abs=1e-6)
    assert g.energy_loss == pytest.approx(g.energy_input, rel=1e-8)


def test_short_period_gait_is_unstable_and_found_on_request():
    params = P(gamma=GAMMA)
    g = sg.find_gait(params, sg.Passive(), prefer="unstable")
    assert g.converged and not g.stable, g.reason
    assert garcia(g.state, GAMMA)[:2] == pytest.approx(SHORT, abs=PUBLISHED_TOL)
    assert g.period == pytest.approx(3.0961059, abs=1e-6) and g.max_multiplier > 1.0
    # from a guess in Garcia's variables (the post-impact swing rate from the point-foot impact)
    c = math.cos(2 * SHORT[0])
    guess = toolchain(SHORT[0], SHORT[1], -2 * SHORT[0], c * (1 - c) * SHORT[1] / c, GAMMA)
    h = sg.find_gait(params, sg.Passive(), guess)
    assert h.converged and not h.stable and np.allclose(h.state, g.state, atol=1e-10)


@pytest.mark.parametrize("gamma", [0.002, 0.005, 0.009, 0.012, 0.015])
def test_defaults_find_the_stable_long_period_gait(gamma):
    g = sg.find_gait(P(gamma=gamma), sg.Passive())
    assert g.converged and g.stable, g.reason
    assert 3.8 < g.period < 3.95  # the long-period family (the short-period one steps in about 3.1)
    theta = garcia(g.state, gamma)[0]
    assert theta / gamma ** (1 / 3) == pytest.approx(0.96, abs=0.02)  # Garcia's gamma^(1/3) scaling


# ------------------------------------------------------------------ round feet (new)
# The long-period gait at gamma = 0.009 followed in R: (theta1+, dtheta1+, dtheta2+, period, max |multiplier|).
ROUND_FEET = {
    0.1: (-0.2101573929, 0.2129000078, 0.1908506214, 3.6257550, 0.5915),
    0.3: (-0.2577124802, 0.2505498944, 0.2080521367, 3.1173259, 0.5999),
}


@pytest.mark.parametrize("R", sorted(ROUND_FEET))
def test_round_feet_walk_stably(R):
    g = sg.find_gait(P(gamma=GAMMA, R=R), sg.Passive())
    assert g.converged and g.stable, g.reason
    th1, w1, w2, T, mu = ROUND_FEET[R]
    np.testing.assert_allclose(g.state[[0, 2, 3]], [th1, w1, w2], atol=1e-9)
    assert g.period == pytest.approx(T, abs=1e-6) and g.max_multiplier == pytest.approx(mu, abs=1e-4)
    # the same gait by continuation from Garcia's point feet
    fam = sg.continuation(P(gamma=GAMMA), sg.Passive(), "R", np.linspace(0.0, R, 7))
    assert fam.converged.all() and np.allclose(fam.states[-1], g.state, atol=1e-9)


@pytest.mark.parametrize("R", [0.0, 0.3])
def test_energy_is_conserved_in_stance_and_lost_at_heel_strike(R):
    params = P(gamma=GAMMA, R=R)
    g = sg.find_gait(params, sg.Passive())
    tr = sg.simulate(params, sg.Passive(), g.state, steps=2)
    assert tr.ok
    for s in range(2):
        E = tr.E[tr.step == s]
        assert np.ptp(E) < 1e-10 * abs(E).max()
    # 1/2 w^T N w of the pre-impact rates is the heel-strike loss (N of rank one)
    N = sg.impact_matrix(params, g.alpha)
    w = g.pre_impact[2:]
    assert 0.5 * w @ N @ w == pytest.approx(g.heel_strike_loss, rel=1e-9)
    assert sg.impact_singular_values(params, g.alpha)[1] == 0.0


@pytest.mark.parametrize("R", [0.0, 0.3])
def test_exact_monodromy_matches_central_differences(R):
    params = P(gamma=GAMMA, R=R)
    g = sg.find_gait(params, sg.Passive())
    x = MODEL.section_point(g.state, MODEL.engine_vector(params, params))
    st, J = solver(params, sg.Passive()).jacobian(x)
    st_fd, J_fd = solver(params, sg.Passive(), jacobian="central", fd_step=1e-6).jacobian(x)
    assert st == st_fd == 0
    np.testing.assert_allclose(J, J_fd, atol=2e-7)
    np.testing.assert_allclose(J, g.jacobian, atol=1e-12)


def test_parameter_sensitivities_match_finite_differences():
    """The wide variational functions: d(theta1*)/d gamma and d(theta1*)/dR against re-solved gaits."""
    params = P(gamma=GAMMA, R=0.1)
    g = sg.find_gait(params, sg.Passive(), sensitivities=["gamma", "R"])
    for k, (name, h) in enumerate((("gamma", 1e-6), ("R", 1e-6))):
        up = sg.find_gait(params.replace(**{name: getattr(params, name) + h}), sg.Passive(), g)
        dn = sg.find_gait(params.replace(**{name: getattr(params, name) - h}), sg.Passive(), g)
        fd = (up.state - dn.state) / (2 * h)
        np.testing.assert_allclose(g.sensitivities.state[:, k], fd, rtol=1e-5, atol=1e-6)
        assert g.sensitivities.period[k] == pytest.approx((up.period - dn.period) / (2 * h), rel=1e-5)


# ------------------------------------------------------------------ what the model is not
def test_passive_only():
    with pytest.raises(sg.CapabilityError, match="the simplest model does not walk with UVPDW"):
        sg.find_gait(P(gamma=0.0), sg.UVPDW(phi=0.01))


def test_parameters_are_validated():
    with pytest.raises(sg.ParameterError) as exc:
        P(R=1.0, M=0.0, m=1.0)
    assert "unknown field m" in str(exc.value)
    with pytest.raises(sg.ParameterError, match=r"R=1.0 must lie in \[0, l=1.0\)"):
        P(R=1.0)
    with pytest.raises(sg.ParameterError, match="M=0.0 must be > 0"):
        P(M=0.0)
    assert P.units()["R"] == "m" and P().replace(R=0.2).R == 0.2

"""Kneed biped with semicircular feet (Sec. II-C, Fig. 2): dynamics, knee-strike, heel-strike.

Reference values come from
* an independent point-mass model written here in numpy (positions from the
  conventions of docs/paper-notes.md, velocities by complex-step differentiation),
  giving T, V, E, M, angular momenta;
* eq. (8) of the paper, with the factor g restored (docs/paper-notes.md, note 5);
* the compass model (derive/models/compass/, generated/compass.py), a separate
  derivation, for the knee-locked reduction;
* closed forms worked out by hand in the docstrings (default parameters);
* the theory of plastic impacts: Delta E = -1/2 (dq+ - dq-)^T M (dq+ - dq-)
  (Carnot's theorem) for an impact whose impulse is workless on the post-impact motion.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

import semifoot_gen as sg
from semifoot_gen import KneedParams, ParameterError
from semifoot_gen.errors import InputError

# ---------------------------------------------------------------- independent model


def _unit(t):
    return np.array([np.sin(t), np.cos(t)])


def positions(p: KneedParams, th):
    """Landmarks from the model description (works for complex th, for complex-step derivatives)."""
    th1, th2, th3 = th
    T = np.array([math.cos(p.gamma), -math.sin(p.gamma)])
    N = np.array([math.sin(p.gamma), math.cos(p.gamma)])
    c1 = p.R * th1 * T + p.R * N
    hip = c1 + (p.l1 - p.R) * _unit(th1)
    knee = hip - p.l2 * _unit(th2)
    return {
        "contact": c1 - p.R * N,
        "c1": c1,
        "hip": hip,
        "knee": knee,
        "c3": knee - (p.l3 - p.R) * _unit(th3),
        "p1": c1 + (p.a1 - p.R) * _unit(th1),
        "p2": hip - p.b2 * _unit(th2),
        "p3": knee - p.b3 * _unit(th3),
    }


def jacobians(p, th, h=1e-30):
    """d(position)/d(theta) of every landmark, by complex step (exact to rounding)."""
    out = {}
    for k in range(3):
        tc = np.array(th, dtype=complex)
        tc[k] += 1j * h
        for name, v in positions(p, tc).items():
            out.setdefault(name, np.zeros((2, 3)))[:, k] = v.imag / h
    return out


MASSES = ("hip", "p1", "p2", "p3")


def _mass(p, name):
    return {"hip": p.m_H, "p1": p.m1, "p2": p.m2, "p3": p.m3}[name]


def ref_mass_matrix(p, th):
    J = jacobians(p, th)
    M = sum(_mass(p, n) * J[n].T @ J[n] for n in MASSES)
    M[0, 0] += p.I1
    return M


def ref_energy(p, th, dth):
    """T + V, for complex arguments too (heights over the slope line through the origin)."""
    th = np.asarray(th)
    dth = np.asarray(dth)
    J = jacobians(p, th.real)
    # T is quadratic in dth with the real M; complex dth handled by the bilinear form.
    M = sum(_mass(p, n) * J[n].T @ J[n] for n in MASSES)
    M[0, 0] += p.I1
    T = 0.5 * dth @ M @ dth
    P = positions(p, th)
    V = p.g * sum(_mass(p, n) * P[n][1] for n in MASSES)
    return T + V


def ref_V(p, th):
    P = positions(p, th)
    return p.g * sum(_mass(p, n) * P[n][1] for n in MASSES)


def cross(r, v):
    return r[0] * v[1] - r[1] * v[0]  # counter-clockwise positive


def ang_mom(p, th, dth, about, names, inertia_on_stance):
    """Angular momentum [kg m^2/s] of the given point masses about the point `about`.

    A link angle grows clockwise (top towards +X), so a link's own spin adds
    -I dtheta (counter-clockwise positive).
    """
    P = positions(p, th)
    J = jacobians(p, th)
    L = sum(_mass(p, n) * cross(P[n] - about, J[n] @ dth) for n in names)
    return L - (p.I1 * dth[0] if inertia_on_stance else 0.0)


# ---------------------------------------------------------------- strategies
@st.composite
def kneed_params(draw, R=None, gamma=None):
    l2 = draw(st.floats(0.2, 1.0))
    l3 = draw(st.floats(0.2, 1.0))
    return KneedParams(
        m_H=draw(st.floats(0.5, 20.0)),
        m2=draw(st.floats(0.0, 10.0)),
        m3=draw(st.floats(0.2, 10.0)),
        l2=l2,
        l3=l3,
        b2=l2 * draw(st.floats(0.0, 1.0)),
        b3=l3 * draw(st.floats(0.05, 0.95)),  # b3 = l3 with m2 = 0 puts the CoM at the lower end (invalid)
        R=l3 * draw(st.floats(0.0, 1.0)) if R is None else R,
        g=draw(st.floats(1.0, 20.0)),
        gamma=draw(st.floats(-0.3, 0.3)) if gamma is None else gamma,
    )


def rand_state(seed, scale_th=0.6, scale_dth=2.0):
    r = np.random.default_rng(seed)
    return r.uniform(-scale_th, scale_th, 3), r.uniform(-scale_dth, scale_dth, 3)


seeds = st.integers(0, 2**32 - 1)


# ---------------------------------------------------------------- parameters
def test_default_parameters_closed_form():
    """Defaults: m2 = 3.5 kg at 0.75 m and m3 = 1.5 kg at 0.25 m from the lower end.

    a1 = (3.5 * 0.75 + 1.5 * 0.25) / 5 = 0.6 m; I1 = 3.5 * 1.5 / 5 * 0.5^2 = 0.2625 kg m^2.
    """
    p = KneedParams()
    assert (p.m_H, p.m1, p.l1) == (10.0, 5.0, 1.0)
    assert p.a1 == pytest.approx(0.6, rel=1e-15)
    assert p.I1 == pytest.approx(0.2625, rel=1e-15)
    hp = p.heel_strike_params()
    assert (hp.m_H, hp.m, hp.l, hp.R, hp.g, hp.gamma) == (10.0, 5.0, 1.0, 0.0, 9.81, 0.0)
    assert hp.a == pytest.approx(0.6, rel=1e-15) and hp.I == pytest.approx(0.2625, rel=1e-15)


def test_parameter_error_lists_every_problem():
    with pytest.raises(ParameterError) as e:
        KneedParams(m_H=-1.0, m3=0.0, b2=0.7, R=0.6, gamma=1.0)
    msg = str(e.value)
    for field in ("m_H=-1.0", "m3=0.0", "b2=0.7", "R=0.6", "gamma=1.0"):
        assert field in msg, msg
    with pytest.raises(ParameterError, match="m2='x' is not a number.*l2=nan is not finite"):
        KneedParams(m2="x", l2=float("nan"))
    with pytest.raises(ParameterError, match="b3"):
        KneedParams(b3=0.0)
    with pytest.raises(ParameterError, match="a1"):
        KneedParams(m2=0.0, b3=0.5)  # the leg's centre of mass at its lower end
    assert isinstance(KneedParams().replace(R=0.4), KneedParams)
    with pytest.raises(ParameterError, match="R=0.9"):
        KneedParams().replace(R=0.9)


def test_wrong_parameter_type_and_shapes():
    p = KneedParams()
    with pytest.raises(sg.CapabilityError, match="compass model has no 'knee_strike'"):
        sg.knee_strike(sg.CompassParams(), [0, 0, 0], [0, 0, 0])
    with pytest.raises(InputError, match=r"shape \(3,\)"):
        sg.knee_strike(p, [0.1, 0.2], [0, 0])
    with pytest.raises(InputError, match="not finite"):
        sg.knee_strike(p, [0.1, 0.2, 0.2], [0, np.nan, 0])
    with pytest.raises(InputError, match="knee extended"):
        sg.knee_strike(p, [0.1, 0.2, 0.3], [0, 0, 0])
    with pytest.raises(InputError, match="knee locked"):
        sg.heel_strike(p, [0.2, -0.2, -0.1], [1, 0, 0])
    with pytest.raises(InputError, match="knee locked"):
        sg.heel_strike(p, [0.2, -0.2, -0.2], [1, 0, 0.5])
    with pytest.raises(InputError, match=r"shape \(3,\)"):
        sg.mass_matrix(p, [0.1, 0.2])


# ---------------------------------------------------------------- stance dynamics
@given(kneed_params(), seeds)
def test_mass_matrix_and_energy_match_point_mass_model(p, seed):
    th, dth = rand_state(seed)
    M = sg.mass_matrix(p, th)
    np.testing.assert_allclose(M, ref_mass_matrix(p, th), rtol=1e-12, atol=1e-12 * np.abs(M).max())
    E = sg.energy(p, th, dth)
    assert E == pytest.approx(float(ref_energy(p, th, dth)), rel=1e-12, abs=1e-12 * p.M * p.g * p.l1)


@given(kneed_params(), seeds)
def test_gravity_is_gradient_of_potential(p, seed):
    th, _ = rand_state(seed)
    h = 1e-30
    ref = np.array([ref_V(p, th + 1j * h * np.eye(3)[k]).imag / h for k in range(3)])
    np.testing.assert_allclose(sg.gravity(p, th), ref, rtol=1e-11, atol=1e-11 * p.M * p.g * p.l1)


@given(kneed_params(gamma=0.0), seeds)
def test_gravity_is_eq8_on_level_ground(p, seed):
    """g(theta) = g [-(m_H l1 + m1 a1 + m2 l1 + m3 l1) s1, (m2 b2 + m3 l2) s2, m3 b3 s3] + [M R g s1, 0, 0]."""
    th, _ = rand_state(seed, scale_th=1.2)
    s1, s2, s3 = np.sin(th)
    flat = p.g * np.array(
        [-(p.m_H * p.l1 + p.m1 * p.a1 + p.m2 * p.l1 + p.m3 * p.l1) * s1, (p.m2 * p.b2 + p.m3 * p.l2) * s2, p.m3 * p.b3 * s3]
    )
    ref = flat + np.array([p.M * p.R * p.g * s1, 0.0, 0.0])
    np.testing.assert_allclose(sg.gravity(p, th), ref, rtol=1e-12, atol=1e-12 * p.M * p.g * p.l1)


@given(kneed_params(), seeds, st.floats(-50.0, 50.0))
def test_energy_balance_along_vector_field(p, seed, u):
    """dE/dt = dtheta_H u_H (Sec. II-A) with ddtheta = M^-1 (S u - C dtheta - g) from the kernels.

    dE/dt from the point masses: sum m v . a + I1 dth1 ddth1 + dV/dt, with v = J dth (complex step),
    a = J ddth + dJ/dt dth (4th-order central difference of J(theta + s dth) dth, h = 1e-3).
    """
    th, dth = rand_state(seed)
    S = np.array([1.0, -1.0, 0.0])
    ddth = np.linalg.solve(sg.mass_matrix(p, th), S * u - sg.bias(p, th, dth))
    h = 1e-3
    Js = [jacobians(p, th + k * h * dth) for k in (-2, -1, 1, 2)]
    J = jacobians(p, th)
    power = p.I1 * dth[0] * ddth[0]
    for n in MASSES:
        vs = [Jk[n] @ dth for Jk in Js]
        jdot_dth = (vs[0] - 8 * vs[1] + 8 * vs[2] - vs[3]) / (12 * h)
        v = J[n] @ dth
        power += _mass(p, n) * v @ (J[n] @ ddth + jdot_dth)
    power += ref_V(p, th + 1j * 1e-30 * dth).imag / 1e-30
    scale = p.M * p.l1**2 * (1 + np.abs(dth).max()) * (p.g + np.abs(dth).max() ** 2) + abs(u) * np.abs(dth).max()
    assert power == pytest.approx((dth[0] - dth[1]) * u, abs=1e-9 * scale)


@pytest.mark.parametrize("R", [0.1, 0.4])
def test_linearisation_matches_flat_foot_model(R):
    """The paper: M and C dtheta equal the flat-foot (R = 0) ones "in the meaning of a linearized system".

    True: M(0), dM/dtheta(0) (= 0 for both) and the linear part of C dtheta (zero) coincide,
    so the linearised models differ only in g, by M R g theta1 in the first row.
    Not true beyond that: M differs at second order in theta and C dtheta at first order in
    theta (times dtheta^2); both differences are checked to be nonzero.
    """
    p = KneedParams(R=R)
    f = KneedParams(R=0.0)
    z = np.zeros(3)
    np.testing.assert_allclose(sg.mass_matrix(p, z), sg.mass_matrix(f, z), rtol=1e-14, atol=1e-14)
    eps = 1e-5
    for k in range(3):
        e = eps * np.eye(3)[k]
        for q in (p, f):
            dM = (sg.mass_matrix(q, e) - sg.mass_matrix(q, -e)) / (2 * eps)
            np.testing.assert_allclose(dM, 0.0, atol=1e-9)
    # C(theta, dtheta) dtheta = bias - g is quadratic in dtheta: zero Jacobian at the origin.
    for q in (p, f):
        cd = sg.bias(q, z, z + 1e-4) - sg.gravity(q, z)
        assert np.abs(cd).max() < 1e-7
    # linearised gravity: dg/dtheta(0) differs by exactly diag(M R g, 0, 0)
    dg = np.array([(sg.gravity(p, eps * np.eye(3)[k]) - sg.gravity(p, -eps * np.eye(3)[k])) / (2 * eps) for k in range(3)]).T
    dgf = np.array([(sg.gravity(f, eps * np.eye(3)[k]) - sg.gravity(f, -eps * np.eye(3)[k])) / (2 * eps) for k in range(3)]).T
    np.testing.assert_allclose(dg - dgf, np.diag([p.M * R * p.g, 0, 0]), atol=1e-6)
    # the claim's limit: away from the origin M and C dtheta do depend on R
    th, dth = np.array([0.3, -0.3, 0.1]), np.array([1.0, -2.0, 1.0])
    assert np.abs(sg.mass_matrix(p, th) - sg.mass_matrix(f, th)).max() > 1e-3
    cdp = sg.bias(p, th, dth) - sg.gravity(p, th)
    cdf = sg.bias(f, th, dth) - sg.gravity(f, th)
    assert np.abs(cdp - cdf).max() > 1e-2


# ---------------------------------------------------------------- knee locked = compass
@given(kneed_params(), seeds)
def test_locked_knee_reduces_to_compass_with_leg_inertia(p, seed):
    """With th3 = th2: S^T M S, S^T (C dth + g), E, X_g, dX_g, clearance equal the compass model's
    (generated/compass.py, a separate derivation) for m = m1, l = l1, a = a1, I = I1."""
    th2, w = rand_state(seed)
    th2, w = th2[:2], w[:2]
    th = np.array([th2[0], th2[1], th2[1]])
    dth = np.array([w[0], w[1], w[1]])
    S = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 1.0]])
    c = p.heel_strike_params()
    sc = p.M * p.l1**2
    np.testing.assert_allclose(S.T @ sg.mass_matrix(p, th) @ S, sg.mass_matrix(c, th2), rtol=1e-12, atol=1e-12 * sc)
    np.testing.assert_allclose(S.T @ sg.bias(p, th, dth), sg.bias(c, th2, w), rtol=1e-11, atol=1e-11 * sc * (p.g + 4))
    assert sg.energy(p, th, dth) == pytest.approx(sg.energy(c, th2, w), rel=1e-12, abs=1e-12 * sc * p.g)
    assert sg.com_x(p, th) == pytest.approx(sg.com_x(c, th2), rel=1e-12, abs=1e-12)
    assert sg.com_x_dot(p, th, dth) == pytest.approx(sg.com_x_dot(c, th2, w), rel=1e-12, abs=1e-12)
    from semifoot_gen.models.compass.kernels import K as KC
    from semifoot_gen.models.kneed.kernels import K as KK

    assert KK.swing_clearance(th, p.vector()) == pytest.approx(KC.swing_clearance(th2, c.vector()), abs=1e-12)
    pk, pc = sg.points(p, th), sg.points(c, th2)
    np.testing.assert_allclose(pk[[0, 1, 3]], pc[[0, 1, 4]], atol=1e-12)  # stance foot, hip, swing foot centre
    locked = sg.mass_matrix(p, th)
    KK.locked_mass_matrix(th, p.vector(), out := np.empty((2, 2)))
    np.testing.assert_allclose(out, S.T @ locked @ S, rtol=1e-12, atol=1e-12 * sc)


def test_points_and_clearance_match_independent_geometry():
    p = KneedParams(R=0.4, gamma=0.07)
    for seed in range(10):
        th, _ = rand_state(seed)
        P = positions(p, th)
        got = sg.points(p, th)
        ref = np.array([P["c1"], P["hip"], P["knee"], P["c3"], P["p1"], P["p2"], P["p3"], P["c1"] + (p.l3 - p.R) * _unit(th[0])])
        np.testing.assert_allclose(got, ref, atol=1e-14)
        n = np.array([math.sin(p.gamma), math.cos(p.gamma)])
        from semifoot_gen.models.kneed.kernels import K as KK

        assert KK.swing_clearance(th, p.vector()) == pytest.approx(n @ P["c3"] - p.R, abs=1e-14)
        # CoM from the masses
        xg = sum(_mass(p, k) * P[k][0] for k in MASSES) / p.M
        assert sg.com_x(p, th) == pytest.approx(xg, abs=1e-14)


# ---------------------------------------------------------------- knee-strike
@given(kneed_params(), seeds)
def test_knee_strike_conserves_momenta_and_dissipates(p, seed):
    th, dth = rand_state(seed)
    th[2] = th[1]
    ks = sg.knee_strike(p, th, dth)
    post = ks.dtheta
    assert post[2] == post[1]
    scale = p.M * p.l1**2 * (1 + np.abs(dth).max())
    # angular momentum of the robot about the stance contact point (the only external impulse acts there)
    P = positions(p, th)
    La = ang_mom(p, th, dth, P["contact"], MASSES, True)
    Lb = ang_mom(p, th, post, P["contact"], MASSES, True)
    assert Lb == pytest.approx(La, abs=1e-11 * scale)
    # angular momentum of the swing leg about the hip (the hip impulse has no moment there)
    Sa = ang_mom(p, th, dth, P["hip"], ("p2", "p3"), False)
    Sb = ang_mom(p, th, post, P["hip"], ("p2", "p3"), False)
    assert Sb == pytest.approx(Sa, abs=1e-11 * scale)
    # energy: never created; Carnot: lost energy = kinetic energy of the velocity jump
    M = ref_mass_matrix(p, th)
    jump = post - dth
    assert ks.energy_change <= 1e-12 * scale
    assert ks.energy_change == pytest.approx(-0.5 * jump @ M @ jump, abs=1e-11 * scale)
    assert ks.energy_change == pytest.approx(sg.energy(p, th, post) - sg.energy(p, th, dth), abs=1e-10 * scale * p.g)
    # the knee impulse is the only generalized impulse: M jump = [0, -1, 1] lambda
    np.testing.assert_allclose(M @ jump, np.array([0.0, -1.0, 1.0]) * ks.impulse, atol=1e-11 * scale)


def test_knee_strike_with_locked_rates_is_identity():
    p = KneedParams(R=0.4)
    ks = sg.knee_strike(p, [0.1, -0.3, -0.3], [0.8, -1.2, -1.2])
    np.testing.assert_allclose(ks.dtheta, [0.8, -1.2, -1.2], rtol=1e-13)
    assert abs(ks.energy_change) < 1e-13


# ---------------------------------------------------------------- heel-strike
@given(kneed_params(gamma=0.0), seeds, st.floats(0.05, 0.5))
def test_kneed_heel_strike_conserves_momenta_and_dissipates(p, seed, alpha):
    """Level ground, theta- = (alpha, -alpha, -alpha): angular momentum of the whole robot about the new
    contact point, and of the rear leg about the hip, are conserved (computed on the kneed point masses)."""
    _, d = rand_state(seed)
    th = np.array([alpha, -alpha, -alpha])
    dth = np.array([d[0], d[1], d[1]])
    hs = sg.heel_strike(p, th, dth)
    np.testing.assert_array_equal(hs.theta, [-alpha, alpha, alpha])
    assert hs.dtheta[2] == hs.dtheta[1]
    scale = p.M * p.l1**2 * (1 + np.abs(dth).max())
    pre = positions(p, th)
    new_contact = pre["c3"] - p.R * np.array([0.0, 1.0])
    La = ang_mom(p, th, dth, new_contact, MASSES, True)
    # after the swap the old stance leg is the swing leg; positions are the same points
    post_pos = positions(p, hs.theta)
    shift = pre["hip"] - post_pos["hip"]  # the post frame's origin is the new contact point at theta1 = 0
    Lb = ang_mom(p, hs.theta, hs.dtheta, post_pos["contact"], MASSES, True)
    np.testing.assert_allclose(post_pos["contact"] + shift, new_contact, atol=1e-12)
    assert Lb == pytest.approx(La, abs=1e-11 * scale)
    Ra = ang_mom(p, th, dth, pre["hip"], ("p1",), True)  # old stance leg: m1 and I1
    Rb = ang_mom(p, hs.theta, hs.dtheta, post_pos["hip"], ("p2", "p3"), False)
    assert Rb == pytest.approx(Ra, abs=1e-11 * scale)
    assert hs.energy_change <= 1e-12 * scale
    E_pre, E_post = sg.energy(p, th, dth), sg.energy(p, hs.theta, hs.dtheta)
    assert E_post - E_pre == pytest.approx(hs.energy_change, abs=1e-10 * scale * p.g)


def test_impact_functions_accept_kneed_params():
    """N(alpha) of the kneed model is the two-link model's with I in M_i33 (Sec. III)."""
    p = KneedParams(R=0.4)
    c = p.heel_strike_params()
    al = np.linspace(0.05, 0.5, 7)
    np.testing.assert_array_equal(sg.impact_matrix(p, al), sg.impact_matrix(c, al))
    s1, s2 = sg.impact_singular_values(p, al)
    assert np.all(s1 >= s2) and np.all(s2 >= -1e-12)
    Rs = np.array([0.0, 0.2, 0.4])
    a, b = sg.sv_sweep(p, Rs, al)
    # point by point: the singular values of the kneed model's own impact_matrix at each (R, alpha)
    ref = np.array([[np.linalg.svd(sg.impact_matrix(p.replace(R=r), x), compute_uv=False) for x in al] for r in Rs])
    np.testing.assert_allclose(a, ref[..., 0], rtol=1e-12, atol=0)
    np.testing.assert_allclose(b, ref[..., 1], rtol=0, atol=1e-12 * ref[..., 0].max())
    with pytest.raises(InputError):
        sg.sv_sweep(p, np.array([0.0, 1.5]), al)  # R above l1
    # Delta E = -1/2 dth^T N dth (eq. 21) for the kneed heel-strike on level ground
    for alpha in (0.1, 0.3):
        d = np.array([1.1, 0.4])
        hs = sg.heel_strike(p, [alpha, -alpha, -alpha], [d[0], d[1], d[1]])
        assert hs.energy_change == pytest.approx(-0.5 * d @ sg.impact_matrix(p, alpha) @ d, rel=1e-11)


# ---------------------------------------------------------------- generated vs lambdify
@pytest.fixture(scope="module")
def lambdified():
    sp = pytest.importorskip("sympy")
    from derive.models import kneed as D

    L = D.lagrangian_terms()
    args = [list(D.TH), list(D.DTH), D.PARAMS]
    P = L["points"]
    pts = sp.Matrix([[P[k][0], P[k][1]] for k in D.POINT_KEYS])
    exprs = dict(M=L["M"], bias=L["C_dth"] + L["g"], g=L["g"], E=L["E"], Xg=L["Xg"], dXg=L["dXg"], pts=pts, clr=D.swing_clearance())
    return {k: sp.lambdify(args, v, modules="numpy") for k, v in exprs.items()}


def test_generated_kernels_equal_lambdify(lambdified):
    from semifoot_gen.models.kneed.kernels import K as KK

    for i, p in enumerate([KneedParams(), KneedParams(R=0.4, gamma=0.1, m2=2.0, m3=3.0, b2=0.1, b3=0.4, l2=0.45, l3=0.6)]):
        v = p.vector()
        for seed in range(10):
            th, dth = rand_state(100 * i + seed)
            f = lambda k: np.array(lambdified[k](th, dth, v), dtype=float)  # noqa: E731
            np.testing.assert_allclose(sg.mass_matrix(p, th), f("M"), rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(sg.bias(p, th, dth), f("bias").ravel(), rtol=1e-12, atol=1e-11)
            np.testing.assert_allclose(sg.gravity(p, th), f("g").ravel(), rtol=1e-12, atol=1e-11)
            assert sg.energy(p, th, dth) == pytest.approx(float(f("E")), rel=1e-12)
            assert sg.com_x(p, th) == pytest.approx(float(f("Xg")), rel=1e-12, abs=1e-14)
            assert sg.com_x_dot(p, th, dth) == pytest.approx(float(f("dXg")), rel=1e-12, abs=1e-14)
            np.testing.assert_allclose(sg.points(p, th), f("pts"), rtol=1e-12, atol=1e-14)
            assert KK.swing_clearance(th, v) == pytest.approx(float(f("clr")), rel=1e-12, abs=1e-14)


# ---------------------------------------------------------------- walking: gaits, events, statuses
@pytest.fixture(scope="module")
def fig3_gait():
    from semifoot_gen.controllers import UVPDW
    from semifoot_gen.analysis.gait import find_gait

    p = KneedParams(R=0.4)
    return p, UVPDW(phi=0.015), find_gait(p, UVPDW(phi=0.015))


def test_kneed_uvpdw_gait_fixed_point(fig3_gait):
    p, ctl, g = fig3_gait
    assert g.converged, g.reason
    assert g.residual < 1e-10
    assert g.state.shape == (6,) and g.state[2] == g.state[1] and g.state[5] == g.state[4]
    # eq. (2) over one step of a steady gait: M g tan(phi) (X_g advance) = knee-strike + heel-strike losses
    assert abs(g.balance_residual) < 1e-8 * g.energy_loss
    assert g.stable and g.period > 0 and g.speed > 0



def test_kneed_gait_splits_knee_and_heel_strike_losses(fig3_gait):
    """Gait.knee_strike_loss is the knee-strike's share of energy_loss; the rest is the heel-strike's,
    which equals -1/2 dth^T N dth of the two-link model (eq. 21) at the pre-impact state."""
    from semifoot_gen import impact_matrix
    from semifoot_gen.analysis.simulate import simulate

    p, ctl, g = fig3_gait
    tr = simulate(p, ctl, g.state, steps=1)
    assert g.knee_strike_loss == pytest.approx(-tr.events.of("knee_strike").energy_change[0], rel=1e-9)
    w = tr.impacts.dtheta_minus[0]
    heel = 0.5 * w @ impact_matrix(p, float(tr.impacts.alpha[0])) @ w
    assert g.energy_loss - g.knee_strike_loss == pytest.approx(heel, rel=1e-8)
    assert 0 < g.knee_strike_loss < g.energy_loss


def test_kneed_walk_energy_in_every_phase(fig3_gait):
    """dE/dt = M g tan(phi) dX_g/dt (eq. 2, the UVPDW law) inside each phase; impacts only lose energy."""
    from semifoot_gen.analysis.simulate import simulate

    p, ctl, g = fig3_gait
    tr = simulate(p, ctl, g.state, steps=2)
    assert tr.ok and tr.steps == 2
    k = p.M * p.g * math.tan(ctl.phi)
    for s in range(2):
        for ph in (0, 1):
            sel = (tr.step == s) & (tr.phase == ph)
            assert sel.sum() > 5
            lhs = tr.E[sel] - tr.E[sel][0]
            rhs = k * (tr.X_g[sel] - tr.X_g[sel][0])
            np.testing.assert_allclose(lhs, rhs, atol=1e-8, err_msg=f"step {s} phase {ph}")
    imp = tr.impacts
    knee = tr.events.of("knee_strike")
    assert np.all(knee.energy_change < 0) and np.all(imp.energy_change < 0)
    # E jumps by the knee-strike loss between the free-knee end and the locked start
    for s in range(2):
        i = np.flatnonzero((tr.step == s) & (tr.phase == 0))[-1]
        assert tr.E[i + 1] - tr.E[i] == pytest.approx(knee.energy_change[s], abs=1e-10)
        assert tr.theta[i, 2] - tr.theta[i, 1] == pytest.approx(0.0, abs=1e-10)  # knee-strike at th3 = th2
    # the swing sole stays above ground for the default mass split
    assert tr.scuffs == 0 and tr.min_clearance > 0


def test_heavy_shank_scuffs_and_is_reported():
    """Fig. 4: with m3 = 2.5 kg the UVPDW gait dips the sole below the ground: reported, not passed through."""
    from semifoot_gen.controllers import UVPDW
    from semifoot_gen.analysis.gait import find_gait as find_kneed_gait
    from semifoot_gen.errors import WalkingError
    from semifoot_gen.analysis.simulate import simulate

    p = KneedParams(R=0.4, m2=2.5, m3=2.5)
    g = find_kneed_gait(p, UVPDW(phi=0.015), allow_scuff=True)
    assert g.converged and g.residual < 1e-10
    with pytest.raises(WalkingError, match="scuffed"):
        simulate(p, UVPDW(phi=0.015), g.state, steps=1)
    tr = simulate(p, UVPDW(phi=0.015), g.state, steps=1, check=False)
    assert tr.status == "foot_scuffs" and tr.clearance[-1] < 0
    strict = find_kneed_gait(p, UVPDW(phi=0.015), g)
    assert not strict.converged and "foot_scuffs" in strict.status


def test_other_statuses():
    from semifoot_gen.controllers import UVPDW
    from semifoot_gen.analysis.simulate import simulate as simulate_kneed

    ctl = UVPDW(phi=0.015)
    p = KneedParams(R=0.4)
    assert simulate_kneed(p, ctl, [-0.2, 0.2, 0.2, 0.8, 1.0, 1.0], steps=1, check=False).status == "fell"
    assert simulate_kneed(p, ctl, [-0.2, 0.2, 0.2, 0.5, 0.5, 0.5], steps=1, check=False).status == "singular"
    heavy = KneedParams(R=0.4, m2=0.5, m3=4.5)
    tr = simulate_kneed(heavy, ctl, [-0.3, 0.3, 0.3, 1.0, 0.7, 0.7], steps=1, check=False)
    assert tr.status == "foot_scuffs"  # the heavy shank drags the sole through the ground first
    tr = simulate_kneed(heavy, ctl, [-0.3, 0.3, 0.3, 1.0, 0.7, 0.7], steps=1, check=False, allow_scuff=True)
    assert tr.status == "knee_never_extends" and tr.scuffs > 0  # then lands ahead with the knee bent
    with pytest.raises(InputError, match="hyperextended"):
        simulate_kneed(p, ctl, [-0.2, 0.2, 0.1, 1.0, 0.0, 0.0])
    with pytest.raises(InputError, match=r"\(6,\)"):
        simulate_kneed(p, ctl, [-0.2, 0.2, 1.0, 0.0])

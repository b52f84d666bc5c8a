"""Convex-foot biped (derive/models/convex/): the generated kernels against the compass
model, against an independent numpy derivation (tests/convex_reference.py) and against physics."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

import convex_reference as ref
from semifoot_gen import CompassParams
from semifoot_gen.models.compass.kernels import K as KC
from semifoot_gen.models.convex.kernels import K as K
from semifoot_gen.models.convex.params import ConvexFootParams
from semifoot_gen.errors import ParameterError

SHAPES = {
    "mass_matrix": (2, 2), "bias": (2,), "gravity": (2,), "points": (K.N_POINTS, 2), "contact_force": (2,),
    "ext_mass_matrix": (6, 6), "impact_jacobian": (4, 6), "pre_impact_map": (6, 2), "post_impact_basis": (6, 2),
    "impact_blocks": (3, 2, 2), "impact_blocks_at": (3, 2, 2), "sole_guards": (2,), "sole_point": (4,),
    "offset_arc_heel_strike": (2,),
}


def call(mod, name, *args):
    """Run a generated kernel, allocating its output if it fills one."""
    shape = SHAPES.get(name.removesuffix("_pivot"))
    if name == "points" and mod is KC:
        shape = (KC.N_POINTS, 2)
    if shape is None:
        return mod.__dict__[name](*[np.asarray(a, dtype=float) if np.ndim(a) else float(a) for a in args])
    out = np.empty(shape)
    mod.__dict__[name](*[np.asarray(a, dtype=float) if np.ndim(a) else float(a) for a in args], out)
    return out


def close(a, b, tol=1e-12):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    np.testing.assert_allclose(a, b, rtol=tol, atol=tol * max(1.0, np.abs(b).max()))


def draw(rng, kind):
    """Random valid parameters: 'compass' (e = rho1 = rho2 = 0), 'offset' (rho1 = rho2 = 0), 'curved'."""
    while True:
        l = rng.uniform(0.6, 1.5)
        base = dict(
            m_H=rng.uniform(1, 20), m=rng.uniform(0.2, 10), l=l, a=l * rng.uniform(0.1, 0.9),
            g=rng.uniform(5, 15), gamma=rng.uniform(-0.2, 0.2), I=rng.uniform(0, 0.5),
        )
        if kind == "compass":
            return ConvexFootParams(**base, rho0=l * rng.uniform(0, 1))
        if kind == "offset":
            return ConvexFootParams(**base, e=l * rng.uniform(-0.15, 0.15), rho0=l * rng.uniform(0.05, 0.8))
        try:
            return ConvexFootParams(
                **base, e=l * rng.uniform(-0.1, 0.1), rho0=l * rng.uniform(0.2, 0.6), rho1=l * rng.uniform(-0.2, 0.2),
                rho2=l * rng.uniform(-0.1, 0.3), psi_heel=-1.0, psi_toe=1.0,
            )
        except ParameterError:
            continue


def as_compass(p):
    return CompassParams(m_H=p.m_H, m=p.m, l=p.l, a=p.a, R=p.rho0, g=p.g, gamma=p.gamma, I=p.I)


def peak_tilt(p):
    """Tilt psi* of the highest hip (h'(psi*) = 0), from the reference geometry."""
    return minimize_scalar(lambda x: -ref.hip_height(p, x), bounds=(-0.7, 0.7), method="bounded",
                           options={"xatol": 1e-12}).x


def landing_tilt(p, psi1):
    """Swing tilt psi2 < psi1 at which the swing sole touches the slope (reference geometry, brentq)."""
    h1 = ref.hip_height(p, psi1)
    return brentq(lambda x: h1 - ref.hip_height(p, x), psi1 - 3 * (psi1 - peak_tilt(p)) - 0.3, psi1 - 1e-3,
                  xtol=1e-15, rtol=1e-15)


def guard_configuration(p, alpha):
    """(theta1, theta2) on the heel-strike guard with the stance tilt alpha past the peak, solved numerically."""
    psi1 = peak_tilt(p) + alpha
    return np.array([psi1, landing_tilt(p, psi1)]) + p.gamma


def kernel_impact(p, th, dth, c1=None, c2=None):
    """Post-impact leg rates by the extended-coordinate route (impulse lambda = X^-1 J dq^-)."""
    v = p.vector()
    Mb = call(K, "ext_mass_matrix", th, v)
    J = call(K, "impact_jacobian", th, v) if c2 is None else call(K, "impact_jacobian_pivot", th, c2, v)
    H = call(K, "pre_impact_map", th, v) if c1 is None else call(K, "pre_impact_map_pivot", th, c1, v)
    dq = H @ dth
    lam = np.linalg.solve(J @ np.linalg.solve(Mb, J.T), J @ dq)
    dq_plus = dq - np.linalg.solve(Mb, J.T @ lam)
    return dq_plus[[2, 5]], J @ dq_plus


def block_impact(p, th, dth, c1=None, c2=None):
    """(w+, N) by the null-space blocks."""
    v = p.vector()
    if c1 is None and c2 is None:
        Mpre, A, B = call(K, "impact_blocks_at", th, v)
    else:
        c1 = th[0] - p.gamma if c1 is None else c1
        c2 = th[1] - p.gamma if c2 is None else c2
        out = np.empty((3, 2, 2))
        K.impact_blocks_pivot(np.asarray(th, float), c1, c2, v, out)
        Mpre, A, B = out
    return np.linalg.solve(A, B @ dth), Mpre - B.T @ np.linalg.solve(A, B)


# ----------------------------------------------------------------- (a) the compass special case
@pytest.mark.parametrize("seed", range(12))
def test_compass_special_case(seed):
    rng = np.random.default_rng(seed)
    p = draw(rng, "compass")
    pc, v, vc = as_compass(p), p.vector(), as_compass(p).vector()
    th = p.gamma + rng.uniform(-0.6, 0.6, 2)
    dth, ddth = rng.uniform(-2, 2, 2), rng.uniform(-5, 5, 2)
    for name, args in [
        ("mass_matrix", (th,)), ("bias", (th, dth)), ("gravity", (th,)), ("energy", (th, dth)),
        ("com_x", (th,)), ("com_x_dot", (th, dth)), ("com_z", (th,)), ("contact_force", (th, dth, ddth)),
        ("swing_clearance", (th,)), ("ext_mass_matrix", (th,)), ("impact_jacobian", (th,)),
        ("pre_impact_map", (th,)), ("post_impact_basis", (th,)),
    ]:
        try:
            close(call(K, name, *args, v), call(KC, name, *args, vc))
        except AssertionError as exc:
            raise AssertionError(f"kernel {name}, seed {seed}") from exc
    P, Pc = call(K, "points", th, v), call(KC, "points", th, vc)
    for row in ("hip", "stance_mass", "swing_mass"):
        close(P[getattr(K, "PT_" + row.upper())], Pc[getattr(KC, "PT_" + row.upper())])
    n_dir = np.array([math.sin(p.gamma), math.cos(p.gamma)])
    close(P[K.PT_STANCE_CENTRE], Pc[KC.PT_STANCE_FOOT])  # the compass rows are the foot circle centres
    close(P[K.PT_SWING_CENTRE], Pc[KC.PT_SWING_FOOT])
    close(P[K.PT_STANCE_REF], Pc[KC.PT_STANCE_FOOT])
    close(P[K.PT_SWING_REF], Pc[KC.PT_SWING_FOOT])
    close(P[K.PT_STANCE_FOOT], Pc[KC.PT_STANCE_FOOT] - p.rho0 * n_dir)
    close(P[K.PT_SWING_FOOT], Pc[KC.PT_SWING_FOOT] - p.rho0 * n_dir)


@pytest.mark.parametrize("seed", range(8))
def test_compass_special_case_N(seed):
    """N on level ground at (alpha, -alpha) (compass impact_blocks) and, by rotation invariance, on the slope."""
    rng = np.random.default_rng(100 + seed)
    p = draw(rng, "compass")
    alpha = rng.uniform(0.02, 0.6)
    Mpre, A, B = call(KC, "impact_blocks", math.cos(alpha), as_compass(p).vector())
    N_compass = Mpre - B.T @ np.linalg.solve(A, B)
    level = p.replace(gamma=0.0)
    close(np.array(call(K, "impact_blocks_at", [alpha, -alpha], level.vector())), np.array([Mpre, A, B]))
    _, N = block_impact(p, np.array([p.gamma + alpha, p.gamma - alpha]), np.zeros(2))
    close(N, N_compass, 1e-11)


def test_defaults_are_compass_table1():
    p, c = ConvexFootParams(), CompassParams()
    for f in ("m_H", "m", "l", "a", "g", "gamma", "I"):
        assert getattr(p, f) == getattr(c, f)
    assert p.rho0 == c.R and p.M == c.M and p.b == c.b
    assert (p.e, p.rho1, p.rho2, p.psi_heel, p.psi_toe) == (0.0, 0.0, 0.0, -math.pi / 2, math.pi / 2)


# ----------------------------------------------------------------- (b) impact: independent derivation
@pytest.mark.parametrize("kind", ["offset", "curved"])
@pytest.mark.parametrize("seed", range(6))
def test_impact_against_angular_momentum_on_the_guard(kind, seed):
    rng = np.random.default_rng(200 + seed)
    p = draw(rng, kind)
    th = guard_configuration(p, rng.uniform(0.08, 0.35))
    assert abs(ref.clearance(p, th)) < 1e-12
    dth = rng.uniform(-2, 2, 2)
    w_ref = ref.momentum_route(p, th, dth)
    w_ext, J_dq = kernel_impact(p, th, dth)
    w_blk, N = block_impact(p, th, dth)
    close(w_ext, w_ref, 1e-10)
    close(w_blk, w_ref, 1e-10)
    assert np.abs(J_dq).max() < 1e-10
    # energy lost: -1/2 dth^T N dth, from the reference velocities before and after
    G = ref.geometry(p, th)
    dE = ref.post_impact_energy(p, th, w_ref) - ref.kinetic_energy(p, G, dth)
    assert dE <= 1e-12 * (1 + dth @ dth)
    assert dE == pytest.approx(-0.5 * dth @ N @ dth, rel=1e-9, abs=1e-11)


@pytest.mark.parametrize("seed", range(6))
def test_blocks_equal_general_route_on_slope(seed):
    """impact_blocks_at is derived on level ground in psi; check it against M-bar, H, H+ at gamma != 0."""
    rng = np.random.default_rng(300 + seed)
    p = draw(rng, "curved")
    th = p.gamma + rng.uniform(-0.5, 0.5, 2)
    v = p.vector()
    Mb, H, Hp = (call(K, n, th, v) for n in ("ext_mass_matrix", "pre_impact_map", "post_impact_basis"))
    close(np.array(call(K, "impact_blocks_at", th, v)), np.array([H.T @ Mb @ H, Hp.T @ Mb @ Hp, Hp.T @ Mb @ H]), 1e-11)
    close(call(K, "mass_matrix", th, v), H.T @ Mb @ H, 1e-11)
    assert np.abs(call(K, "impact_jacobian", th, v) @ Hp).max() < 1e-12


def test_offset_arc_heel_strike_closed_form():
    for seed in range(10):
        rng = np.random.default_rng(400 + seed)
        p = draw(rng, "offset")
        alpha = rng.uniform(0.05, 0.4)
        th = call(K, "offset_arc_heel_strike", alpha, p.vector())
        delta = math.atan(p.e / (p.l - p.rho0))
        close(th, [p.gamma + delta + alpha, p.gamma + delta - alpha])
        assert abs(ref.clearance(p, th)) < 1e-12
        assert abs(call(K, "swing_clearance", th, p.vector())) < 1e-12
        assert landing_tilt(p, th[0] - p.gamma) == pytest.approx(th[1] - p.gamma, abs=1e-12)  # numerical root


# ----------------------------------------------------------------- (c) physics of the stance flow
@pytest.mark.parametrize("kind", ["offset", "curved"])
@pytest.mark.parametrize("seed", range(3))
def test_mass_matrix_and_gravity_against_reference(kind, seed):
    rng = np.random.default_rng(500 + seed)
    p = draw(rng, kind)
    v = p.vector()
    th = p.gamma + rng.uniform(-0.5, 0.5, 2)
    close(call(K, "mass_matrix", th, v), ref.mass_matrix(p, th), 1e-10)
    h = 1e-6
    grad = [(ref.potential(p, th + h * e) - ref.potential(p, th - h * e)) / (2 * h) for e in np.eye(2)]
    close(call(K, "gravity", th, v), grad, 1e-7)
    c1 = th[0] - p.gamma + 0.2 * rng.uniform(-1, 1)
    close(call(K, "mass_matrix_pivot", th, c1, v), ref.mass_matrix(p, th, c1), 1e-10)
    grad = [(ref.potential(p, th + h * e, c1) - ref.potential(p, th - h * e, c1)) / (2 * h) for e in np.eye(2)]
    close(call(K, "gravity_pivot", th, c1, v), grad, 1e-7)


def _flow(p, c1=None):
    v = p.vector()

    def rhs(t, x):
        th, dth = x[:2], x[2:]
        if c1 is None:
            M, b = call(K, "mass_matrix", th, v), call(K, "bias", th, dth, v)
        else:
            M, b = call(K, "mass_matrix_pivot", th, c1, v), call(K, "bias_pivot", th, dth, c1, v)
        return np.concatenate([dth, np.linalg.solve(M, -b)])

    return rhs


@pytest.mark.parametrize("mode", ["rolling", "pivot"])
@pytest.mark.parametrize("gamma", [0.0, 0.08])
def test_energy_conserved_along_passive_flow(mode, gamma):
    p = ConvexFootParams(e=0.05, rho0=0.35, rho1=0.1, rho2=0.2, psi_heel=-1.0, psi_toe=1.0, I=0.1, gamma=gamma)
    c1 = 0.3 if mode == "pivot" else None
    x0 = np.array([gamma - 0.15, gamma + 0.2, 0.9, -0.6])
    sol = solve_ivp(_flow(p, c1), (0, 0.6), x0, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    v = p.vector()
    energy = (lambda x: K.energy(x[:2], x[2:], v)) if c1 is None else (lambda x: K.energy_pivot(x[:2], x[2:], c1, v))
    E = [energy(sol.sol(t)) for t in np.linspace(0, 0.6, 25)]
    assert np.ptp(E) < 1e-9 * abs(E[0]) + 1e-9
    assert np.ptp(sol.y[0]) > 0.1  # it moved


def test_energy_rate_is_zero_at_random_states():
    """dE/dt = dE/dtheta dtheta + dE/d(dtheta) ddtheta = 0 for ddtheta = -M^-1 bias (central differences)."""
    rng = np.random.default_rng(7)
    for _ in range(10):
        p = draw(rng, "curved")
        v = p.vector()
        x = np.concatenate([p.gamma + rng.uniform(-0.5, 0.5, 2), rng.uniform(-2, 2, 2)])
        xd = _flow(p)(0, x)
        h = 1e-6
        dE = (K.energy((x + h * xd)[:2], (x + h * xd)[2:], v) - K.energy((x - h * xd)[:2], (x - h * xd)[2:], v)) / (2 * h)
        assert abs(dE) < 1e-6 * (1 + abs(K.energy(x[:2], x[2:], v)))


@pytest.mark.parametrize("mode", ["rolling", "pivot"])
def test_contact_force_is_momentum_rate_plus_weight(mode):
    """F = M_total (a_com + g z-hat), a_com by a second time difference of the reference CoM along
    theta(t) = theta + t dtheta + t^2/2 ddtheta (any ddtheta: the kernel takes it as an argument)."""
    rng = np.random.default_rng(21)
    for _ in range(3):
        p = draw(rng, "curved")
        v = p.vector()
        th, dth, ddth = p.gamma + rng.uniform(-0.4, 0.4, 2), rng.uniform(-2, 2, 2), rng.uniform(-5, 5, 2)
        c1 = None if mode == "rolling" else th[0] - p.gamma + 0.15

        def com(t):
            G = ref.geometry(p, th + t * dth + 0.5 * t * t * ddth, c1)
            return (p.m_H * G.hip + p.m * (G.m1 + G.m2)) / p.M

        h = 1e-4
        acc = (com(h) - 2 * com(0) + com(-h)) / h**2
        F = p.M * (acc + [0, p.g])
        t_dir, n_dir = ref.slope(p)
        got = call(K, "contact_force", th, dth, ddth, v) if c1 is None else call(
            K, "contact_force_pivot", th, dth, ddth, c1, v)
        close(got, [t_dir @ F, n_dir @ F], 1e-6)


def test_kernels_equal_lambdify_of_their_expressions():
    """Each generated kernel against sympy.lambdify of the expression it was emitted from."""
    import sympy as sp

    from derive.models.convex.kernels import build

    rng = np.random.default_rng(5)
    for k in build():
        fn, lambdified = getattr(K, k.name), None
        for _ in range(3):
            vals, args = {}, []
            for a in k.args:
                if a.is_scalar:
                    x = rng.uniform(0.05, 0.7)
                    vals[a.symbols] = x
                elif a.name == "p":
                    x = draw(rng, "curved").vector()
                    vals.update(zip(a.symbols, x))
                else:
                    x = rng.uniform(-0.8, 0.8, len(a.symbols))
                    vals.update(zip(a.symbols, x))
                args.append(x)
            syms = list(vals)  # the same symbols in the same order for every draw: lambdify once
            lambdified = lambdified or sp.lambdify(syms, k.expr, "numpy")
            want = np.array(lambdified(*[vals[q] for q in syms]), dtype=float)
            if isinstance(k.expr, (list, tuple, sp.MatrixBase)):
                got = np.empty(want.shape if not isinstance(k.expr, sp.MatrixBase) or k.expr.shape[1] > 1
                               else (k.expr.shape[0],))
                fn(*args, got)
                want = want.reshape(got.shape)
            else:
                got = fn(*args)
            np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11, err_msg=k.name)


# ----------------------------------------------------------------- (d) geometry and guards
def test_sole_point_closed_form_equals_quadrature():
    p = ConvexFootParams(e=0.07, rho0=0.3, rho1=-0.12, rho2=0.25, psi_heel=-1.2, psi_toe=1.2)
    for psi in np.linspace(-1.2, 1.2, 13):
        sf, sd, s = ref.sole(p, psi)
        close(call(K, "sole_point", psi, p.vector()), [sf, sd, s, ref.rho(p, psi)], 1e-12)


@pytest.mark.parametrize("kind", ["offset", "curved"])
def test_points_against_reference_geometry(kind):
    rng = np.random.default_rng(11)
    for _ in range(4):
        p = draw(rng, kind)
        v = p.vector()
        th = p.gamma + rng.uniform(-0.5, 0.5, 2)
        G = ref.geometry(p, th)
        P = call(K, "points", th, v)
        close(P[[K.PT_STANCE_FOOT, K.PT_HIP, K.PT_STANCE_MASS, K.PT_SWING_MASS, K.PT_SWING_FOOT]],
              [G.contact1, G.hip, G.m1, G.m2, G.foot2], 1e-11)
        n_dir = ref.slope(p)[1]
        close(P[K.PT_STANCE_CENTRE], G.contact1 + ref.rho(p, th[0] - p.gamma) * n_dir, 1e-11)
        d1, f1 = ref.frame(th[0])
        d2, f2 = ref.frame(th[1])
        close(P[K.PT_STANCE_REF], G.hip + (p.l - p.rho0) * d1 + p.e * f1, 1e-11)
        close(P[K.PT_SWING_REF], G.hip + (p.l - p.rho0) * d2 + p.e * f2, 1e-11)
        assert abs(n_dir @ G.contact1) < 1e-13  # the contact point is on the slope
        c1 = th[0] - p.gamma - 0.1
        Gp = ref.geometry(p, th, c1)
        Pp = call(K, "points_pivot", th, c1, v)
        close(Pp[[K.PT_STANCE_FOOT, K.PT_HIP, K.PT_SWING_FOOT]], [Gp.contact1, Gp.hip, Gp.foot2], 1e-11)
        close(call(K, "points_pivot", th, th[0] - p.gamma, v), P, 1e-12)


def test_rolling_without_slip():
    """The stance sole's material contact point is at rest; the contact advances by rho dpsi along the slope."""
    p = ConvexFootParams(e=0.05, rho0=0.3, rho1=0.1, rho2=0.15, gamma=0.05, psi_heel=-1.0, psi_toe=1.0)
    v = p.vector()
    th, h = np.array([0.25, -0.1]), 1e-5
    sf, sd, _, rho = call(K, "sole_point", th[0] - p.gamma, v)

    def material(t1):
        d, f = ref.frame(t1)
        return call(K, "points", [t1, th[1]], v)[K.PT_HIP] + sf * f + sd * d

    vel = (material(th[0] + h) - material(th[0] - h)) / (2 * h)
    assert np.abs(vel).max() < 1e-9
    adv = (call(K, "points", th + [h, 0], v)[0] - call(K, "points", th - [h, 0], v)[0]) / (2 * h)
    close(adv, rho * ref.slope(p)[0], 1e-8)
    # pivot mode: the pivot s(c1) does not move
    c1 = 0.4
    sf, sd, _, _ = call(K, "sole_point", c1, v)

    def pivot_point(t1):
        d, f = ref.frame(t1)
        return call(K, "points_pivot", [t1, th[1]], c1, v)[K.PT_HIP] + sf * f + sd * d

    assert np.abs(pivot_point(th[0] + 0.3) - pivot_point(th[0])).max() < 1e-13


def test_guard_sign_and_offset_section():
    p = ConvexFootParams(e=0.08, rho0=0.4, gamma=0.03)
    v = p.vector()
    delta = math.atan(p.e / (p.l - p.rho0))
    mid = p.gamma + delta + np.array([0.02, -0.1])  # swing leg ahead, stance near the peak: foot in the air
    assert call(K, "swing_clearance", mid, v) > 1e-3
    assert call(K, "swing_clearance", p.gamma + delta + np.array([0.2, -0.1]), v) < 0  # past the guard
    for a in (0.1, 0.3):
        th = np.array([p.gamma + a, p.gamma - a])  # the compass section theta1 + theta2 = 2 gamma
        assert call(K, "swing_clearance", th, v) == pytest.approx(2 * p.e * math.sin(a), rel=1e-12)
    pc = draw(np.random.default_rng(3), "curved")
    th = guard_configuration(pc, 0.2)
    assert abs(call(K, "swing_clearance", th, pc.vector())) < 1e-12


def test_finite_sole_clearance_and_guards():
    p = ConvexFootParams(e=0.03, rho0=0.3, rho1=0.05, psi_heel=-0.25, psi_toe=0.3, gamma=0.02)
    v = p.vector()
    th = np.array([p.gamma + 0.1, p.gamma - 0.15])  # swing tilt inside the sole
    c1 = th[0] - p.gamma
    assert call(K, "swing_clearance_finite", th, c1, v) == pytest.approx(call(K, "swing_clearance", th, v), abs=1e-14)
    th = np.array([p.gamma + 0.35, p.gamma - 0.4])  # swing tilt beyond the heel end: the heel end is lowest
    cl = call(K, "swing_clearance_finite", th, p.psi_toe, v)
    assert cl == pytest.approx(ref.clearance(p, th, p.psi_toe, p.psi_heel), abs=1e-12)
    assert cl == pytest.approx(call(K, "swing_point_clearance", th, p.psi_toe, p.psi_heel, v), abs=1e-14)
    others = [ref.clearance(p, th, p.psi_toe, c) for c in np.linspace(p.psi_heel, p.psi_toe, 30)]
    assert cl <= min(others) + 1e-12
    close(call(K, "sole_guards", th, v), [0.35 - p.psi_heel, p.psi_toe - 0.35])


# ----------------------------------------------------------------- finite soles: pivot modes and end landings
def test_pivot_kernels_equal_rolling_at_the_switch():
    rng = np.random.default_rng(12)
    p = draw(rng, "curved")
    v = p.vector()
    th, dth = p.gamma + np.array([0.3, -0.2]), rng.uniform(-2, 2, 2)
    c1 = th[0] - p.gamma
    for name, args in [("mass_matrix", (th,)), ("gravity", (th,)), ("energy", (th, dth)), ("com_x", (th,)),
                       ("com_x_dot", (th, dth)), ("com_z", (th,)), ("points", (th,))]:
        close(call(K, name + "_pivot", *args, c1, v), call(K, name, *args, v), 1e-12)
    c2 = th[1] - p.gamma
    close(call(K, "impact_jacobian_pivot", th, c2, v), call(K, "impact_jacobian", th, v))
    close(call(K, "pre_impact_map_pivot", th, c1, v), call(K, "pre_impact_map", th, v))
    close(call(K, "post_impact_basis_pivot", th, c2, v), call(K, "post_impact_basis", th, v))
    out = np.empty((3, 2, 2))
    K.impact_blocks_pivot(th, c1, c2, v, out)
    close(out, call(K, "impact_blocks_at", th, v), 1e-11)


def test_end_landing_impact_against_angular_momentum():
    """Stance leg pivoting on its toe, swing leg landing on its heel end (outside its sole)."""
    p = ConvexFootParams(e=0.03, rho0=0.3, rho1=0.05, rho2=0.1, psi_heel=-0.15, psi_toe=0.2, gamma=0.04, I=0.05)
    v = p.vector()
    c1, c2 = p.psi_toe, p.psi_heel
    t1 = p.gamma + 0.3  # past the toe: pivoting
    t2 = brentq(lambda t: ref.clearance(p, [t1, t], c1, c2), p.gamma - 0.7, p.gamma + c2, xtol=1e-15)
    th = np.array([t1, t2])
    assert th[1] - p.gamma < p.psi_heel
    assert abs(call(K, "swing_clearance_finite", th, c1, v)) < 1e-12
    dth = np.array([1.1, 0.4])
    w_ref = ref.momentum_route(p, th, dth, c1, c2)
    w_ext, J_dq = kernel_impact(p, th, dth, c1, c2)
    w_blk, N = block_impact(p, th, dth, c1, c2)
    close(w_ext, w_ref, 1e-10)
    close(w_blk, w_ref, 1e-10)
    dE = ref.post_impact_energy(p, th, w_ref, c1, c2) - ref.kinetic_energy(p, ref.geometry(p, th, c1, c2), dth)
    assert dE == pytest.approx(-0.5 * dth @ N @ dth, rel=1e-9, abs=1e-11)
    Hp = call(K, "post_impact_basis_pivot", th, c2, v)
    assert np.abs(call(K, "impact_jacobian_pivot", th, c2, v) @ Hp).max() < 1e-12


# ----------------------------------------------------------------- (e) ConvexFootParams
def test_params_vector_order_and_properties():
    p = ConvexFootParams(m_H=11, m=4, l=0.9, a=0.4, e=0.02, rho0=0.3, rho1=0.01, rho2=0.02, psi_heel=-0.6,
                         psi_toe=0.7, g=9.7, gamma=0.01, I=0.03)
    assert K.PARAM_FIELDS == ("m_H", "m", "l", "a", "e", "rho0", "rho1", "rho2", "psi_heel", "psi_toe", "g", "gamma", "I")
    np.testing.assert_array_equal(p.vector(), [11, 4, 0.9, 0.4, 0.02, 0.3, 0.01, 0.02, -0.6, 0.7, 9.7, 0.01, 0.03])
    assert p.vector().dtype == np.float64
    assert p.M == 19 and p.b == pytest.approx(0.5)
    assert p.replace(e=0.01).e == 0.01 and p.as_dict()["rho2"] == 0.02


def test_params_list_every_problem():
    with pytest.raises(ParameterError) as exc:
        ConvexFootParams(m_H=0, m=-1, l=1, a=1.2, e=1.5, rho0=-0.1, psi_heel=0.1, psi_toe=-0.1, g=0, gamma=1, I=-1)
    msg = str(exc.value)
    for name in ("m_H=", "m=", "a=", "e=", "rho0=", "psi_heel=", "psi_toe=", "g=", "gamma=", "I="):
        assert name in msg, name
    with pytest.raises(ParameterError, match="not a number"):
        ConvexFootParams(e="x")
    with pytest.raises(ParameterError, match="not finite"):
        ConvexFootParams(rho1=math.inf)


@pytest.mark.parametrize("kw", [
    dict(rho0=0.1, rho1=1.0, psi_heel=-0.5),  # rho(-0.5) = -0.4
    dict(rho0=0.1, rho1=-1.0, psi_toe=0.5),
    dict(rho0=0.2, rho2=-1.0),  # negative at the ends of [-pi/2, pi/2]
    dict(rho0=0.0, rho2=0.5),  # zero at psi = 0: not strictly convex
    dict(rho0=0.05, rho1=0.5, rho2=1.0, psi_heel=-0.9, psi_toe=0.9),  # vertex -0.25 inside: rho = -0.0125
])
def test_params_convexity(kw):
    with pytest.raises(ParameterError, match="not convex"):
        ConvexFootParams(**kw)


def test_params_convexity_accepts():
    ConvexFootParams(rho0=0.05, rho1=0.5, rho2=1.0, psi_heel=-0.05, psi_toe=0.9)  # vertex outside the sole
    ConvexFootParams(e=0.2)  # point foot ahead of the axis
    ConvexFootParams(rho0=1.0)  # McGeer's wheel: the sole reaches the hip's height at psi = +-pi/2
    with pytest.raises(ParameterError, match="above the hip"):
        ConvexFootParams(rho0=0.9, rho2=0.5)

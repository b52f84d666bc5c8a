"""The simplest walking model (Garcia, Chatterjee, Ruina & Coleman 1998) with feet of radius R.

Derived, not typed: the walker is the compass biped of derive/models/compass/
with hip mass M, point masses m = beta M at the foot circle centres (a = R),
no leg inertia (I = 0), and its equations are the LEADING ORDER in
beta = m / M -> 0.  R = 0 is Garcia's point-foot walker; R > 0 (the feet roll
on the slope without slipping, as the compass's do) is new.

Conventions are the toolchain's (derive/mechanics.py): theta1 the stance
leg, theta2 the swing leg, both from the true vertical, positive when the hip
is ahead (downhill, +X) of the leg's lower end.  Garcia's angles (theta from
the slope normal, phi between the legs) are theta = gamma - theta1,
phi = theta2 - theta1 (tests/test_simplest.py converts).

Stance and swing (``leading_order_equations``).  The compass Lagrangian
L(beta) = T - V is expanded by ``sympy.series`` in beta: L = L0 + beta L1 +
O(beta^2).  L0 (the hip mass) depends on theta1 only, so the theta2 row of
its Euler-Lagrange equations vanishes identically; the stance equation is the
theta1 row of order beta^0, and the swing equation is the theta2 row of order
beta^1 (the whole theta2 equation divided by beta, beta -> 0): the massless
swing leg is driven by the hip's motion and gravity on its foot mass.  Time
is in the units sqrt(l / g) when g = l = 1.

Heel-strike (``leading_order_impact``).  The compass's extended-coordinate
impact (each leg a free body, hips joined, the landing foot rolling; the
post-impact rates w+ = (leg 1: old stance, new swing; leg 2: landing, new
stance) solve A(beta) w+ = B(beta) dtheta^-, derive/models/compass/:
impact_blocks) is linear in the masses, A = A0 + beta A1, B = B0 + beta B1.
At order beta^0 only the hip mass counts: A0 and B0 have a zero first row
(leg 1's rate moves no O(1) mass), and the second row is the conservation of
the hip's angular momentum about the landing contact,
A0[1, 1] w2+ = B0[1, 0] dtheta1^-.  The first row at order beta^1 then fixes
the massless leg's rate, A1[0, 0] w1+ + A1[0, 1] w2+ = B1[0, :] dtheta^-:
its foot mass keeps its velocity across the leg (the only impulse on it runs
along the massless leg).  This is lim A^-1 B as beta -> 0 (the limit exists
because det A0 = 0 with adj(A0) B0 = 0; tests/test_simplest.py checks it
against the limit of the full solve).  With R = 0 it is Garcia's impact,
theta+ = -theta-, theta'+ = cos(2 theta) theta'-,
phi'+ = cos(2 theta) (1 - cos 2 theta) theta'-.  The energy change is the hip's
kinetic energy change (the swing leg's is O(beta)); the ground's impulse on
the landing foot is the hip's momentum change.
"""

from __future__ import annotations

import functools

import sympy as sp

from derive.mechanics import christoffel, contact_force, gamma, kinetic_energy, vel
from derive.models import compass as C

th1, th2, dth1, dth2 = C.th1, C.th2, C.dth1, C.dth2
TH, DTH = C.TH, C.DTH
ddth1, ddth2 = C.ddth1, C.ddth2
DDTH = C.DDTH
l, R, g = C.l, C.R, C.g
M = sp.Symbol("M", positive=True)
beta = sp.Symbol("beta", positive=True)
alpha = sp.Symbol("alpha", real=True)
wp1, wp2 = sp.symbols("wp1 wp2", real=True)
WP = sp.Matrix([wp1, wp2])  # post-impact rates in the state's (swapped) order
PARAMS = [gamma, R, l, g, M]  # the kernels' p, in the order of SimplestParams' fields
XP = [th1, th2, dth1, dth2] + PARAMS  # the columns of every derivative kernel
# the compass walker whose leading order in beta this model is: foot masses at the foot centres, no leg inertia
COMPASS_LIMIT = {C.mH: M, C.m: beta * M, C.a: R, C.I: 0}


def _simp(e):
    """A cheap normal form: trigonometric products collected, one fraction."""
    return sp.factor_terms(sp.cancel(sp.trigsimp(sp.expand(e))))


def stance_points():
    """Foot centres and hip of the compass stance (derive/models/compass/: stance_points) with a = R."""
    P = C.stance_points(th1, th2)
    return {k: P[k].subs(COMPASS_LIMIT) for k in ("c1", "hip", "c2")}


def compass_lagrangian():
    """L(beta) = T - V of the compass walker with hip mass M and foot masses beta M at the foot centres."""
    P = C.stance_points(th1, th2)
    masses = [(mi.subs(COMPASS_LIMIT), P[k].subs(COMPASS_LIMIT)) for mi, k in ((C.mH, "hip"), (C.m, "m1"), (C.m, "m2"))]
    T = kinetic_energy(masses, TH, DTH) + (C.I * (dth1**2 + dth2**2) / 2).subs(COMPASS_LIMIT)
    V = g * sum(mi * p[1] for mi, p in masses)
    return T - V


def euler_lagrange_terms(Lk):
    """(M_k, C_k dtheta, g_k) of the Euler-Lagrange equations M_k ddtheta + C_k dtheta + g_k = 0 of one order L_k."""
    Mk = sp.Matrix(2, 2, lambda i, j: sp.diff(Lk, DTH[i], DTH[j])).applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
    Vk = -Lk.subs({dth1: 0, dth2: 0})
    if sp.trigsimp(sp.expand(Lk - (DTH.T * Mk * DTH)[0] / 2 + Vk)) != 0:  # T_k = 1/2 dtheta^T M_k dtheta, V_k free of the rates
        raise AssertionError("L_k is not T_k - V_k with T_k quadratic in the rates")
    Ck = christoffel(Mk, TH, DTH).applyfunc(_simp)
    gk = sp.Matrix([sp.diff(Vk, q) for q in TH]).applyfunc(_simp)
    return Mk, Ck, gk, Vk


@functools.lru_cache(maxsize=None)
def leading_order_equations():
    """The leading-order stance and swing equations, residuals r_stance, r_swing (= 0) in ddtheta.

    r_stance: theta1 row at order beta^0 [kg m^2 / s^2]; r_swing: theta2 row
    at order beta^1, i.e. the theta2 equation over beta as beta -> 0 (its
    order-beta^0 part vanishes identically, which is checked).  Also returns
    the order-0 terms (the hip: energy, CoM, contact force).
    """
    Lag = compass_lagrangian()
    series = sp.expand(sp.series(Lag, beta, 0, 2).removeO())
    L0, L1 = series.coeff(beta, 0), series.coeff(beta, 1)
    M0, C0, g0, V0 = euler_lagrange_terms(L0)
    M1, C1, g1, _ = euler_lagrange_terms(L1)
    if (M0[0, 1], M0[1, 0], M0[1, 1], C0[1], g0[1]) != (0, 0, 0, 0, 0):
        raise AssertionError("the order-beta^0 Lagrangian is not the hip's alone (theta1 only)")
    r_stance = M0[0, 0] * ddth1 + C0[0] + g0[0]
    r_swing = M1[1, 0] * ddth1 + M1[1, 1] * ddth2 + C1[1] + g1[1]
    return dict(r_stance=r_stance, r_swing=r_swing, M0=M0, V0=V0, M1=M1)


@functools.lru_cache(maxsize=None)
def accelerations():
    """ddtheta = (ddtheta1, ddtheta2) of the leading-order equations, explicit (ddtheta1 substituted into the swing)."""
    eq = leading_order_equations()
    dd1 = _simp(sp.solve(eq["r_stance"], ddth1)[0])
    dd2 = sp.solve(eq["r_swing"], ddth2)[0]
    return sp.Matrix([dd1, sp.factor_terms(sp.together(dd2.subs(ddth1, dd1)))])


def energy():
    """E = 1/2 dtheta^T M0 dtheta + V0: the hip's energy (the O(1) part of the compass energy) [J]."""
    eq = leading_order_equations()
    return _simp((DTH.T * eq["M0"] * DTH)[0] / 2 + eq["V0"])


def swing_clearance():
    """Height of the swing foot circle's lowest point over the slope [m] (compass: swing_clearance, a = R)."""
    return C.swing_clearance()


# ---------------------------------------------------------------- heel-strike
def _orders(X):
    """(X0, X1): the coefficients of beta^0 and beta^1 of a matrix linear in beta."""
    X = X.applyfunc(sp.expand)
    if any(sp.expand(e - e.coeff(beta, 0) - beta * e.coeff(beta, 1)) != 0 for e in X):
        raise AssertionError("impact block not linear in beta")
    return tuple(X.applyfunc(lambda e, k=k: sp.trigsimp(e.coeff(beta, k))) for k in (0, 1))


@functools.lru_cache(maxsize=None)
def compass_impact_blocks():
    """[Mpre, A, B](beta) of the compass's null-space heel-strike at the leading-order walker (A w+ = B dtheta^-)."""
    Mbar = C.extended_mass_matrix().subs(COMPASS_LIMIT)
    return C.impact_blocks(Mbar, C.pre_impact_map(), C.post_impact_basis())


@functools.lru_cache(maxsize=None)
def leading_order_impact():
    """Post-impact extended rates (w1+, w2+) and the energy change at leading order in beta (module docstring).

    Returns dict(w1=, w2=, dE=, A0=, A1=, B0=, B1=) with w1, w2 linear in dtheta^-.
    """
    Mpre, A, B = compass_impact_blocks()
    (Mp0, _), (A0, A1), (B0, B1) = _orders(Mpre), _orders(A), _orders(B)
    if (A0[0, 0], A0[0, 1], A0[1, 0], B0[0, 0], B0[0, 1], B0[1, 1]) != (0, 0, 0, 0, 0, 0):
        raise AssertionError("order-0 impact blocks are not the hip's angular momentum about the landing contact")
    w2 = sp.simplify(B0[1, 0] / A0[1, 1]) * dth1
    w1 = sp.simplify((B1[0, 0] * dth1 + B1[0, 1] * dth2 - A1[0, 1] * w2) / A1[0, 0])
    dE = (A0[1, 1] * w2**2 - (DTH.T * Mp0 * DTH)[0]) / 2
    return dict(w1=w1, w2=w2, dE=dE, A0=A0, A1=A1, B0=B0, B1=B1)


def hip_velocity(stance_angle, stance_rate):
    """World velocity of the hip while the leg at stance_angle rolls (the stance frame's axes)."""
    hip = C.stance_points(th1, th2)["hip"].subs(COMPASS_LIMIT)
    v = vel(hip, TH, DTH).subs(dth2, 0)
    return v.subs({th1: stance_angle, dth1: stance_rate}, simultaneous=True)


def heel_strike():
    """[dtheta1+, dtheta2+, Delta E, lambda_x, lambda_z] at pre-impact th, dth (legs swapped, as the state is).

    lambda = -(the ground's impulse on the landing foot) = -M (v_hip+ - v_hip-),
    the sign of the compass's lambda_I contact rows (the impulsive force is -J^T lambda).
    """
    imp = leading_order_impact()
    dv = hip_velocity(th2, imp["w2"]) - hip_velocity(th1, dth1)
    lam = (-M * dv).applyfunc(sp.together)
    return sp.Matrix([imp["w2"], imp["w1"], imp["dE"], lam[0], lam[1]])


def trailing_foot_velocity():
    """Velocity (X, Z) [m/s] of the trailing foot centre just after heel-strike, from the pre-impact angles th
    and the post-impact rates w+ = [wp1 (new stance: the landing leg th2), wp2 (new swing: the old stance leg th1)]."""
    P = C.stance_points(th2, th1)  # the landing leg (th2) rolls; the trailing foot is the new swing foot
    return vel(P["c2"].subs(COMPASS_LIMIT), sp.Matrix([th2, th1]), WP)


def level_impact_matrix():
    """N(alpha) with Delta E = -1/2 dtheta^T N dtheta at the heel-strike configuration theta = (gamma + alpha, gamma - alpha).

    It does not depend on gamma (checked): energy and constraints are invariant under rotation.
    """
    dE = leading_order_impact()["dE"]
    N = -sp.hessian(dE, DTH)
    N = N.subs({th1: gamma + alpha, th2: gamma - alpha}).applyfunc(lambda e: sp.factor(sp.simplify(e)))
    if any(sp.diff(e, gamma) != 0 for e in N):
        raise AssertionError("N(alpha) depends on gamma")
    return N


# ---------------------------------------------------------------- kernels
TITLE = "The simplest walking model (Garcia et al. 1998) with semicircular feet: leading order in m/M of the compass."
POINT_KEYS = ("c1", "hip", "c2")
HS_NAMES = ("dtheta1_plus", "dtheta2_plus", "delta_e", "contact_x", "contact_z")


def layout() -> dict:
    """Parameter, state and landmark layouts of generated/simplest.py (field names of SimplestParams)."""
    from derive.codegen import layout as make

    fields = ("gamma", "R", "l", "g", "M")
    units = ("rad", "m", "m", "m/s^2", "kg")
    state = [("theta1", "rad"), ("theta2", "rad"), ("dtheta1", "rad/s"), ("dtheta2", "rad/s")]
    out = make(list(zip(fields, units)), state, ("stance_foot", "hip", "swing_foot"))
    # rows of the heel_strike kernel's output (its Jacobians have the first three)
    out["HS_NAMES"] = HS_NAMES
    out.update({f"HS_{n.upper()}": i for i, n in enumerate(HS_NAMES)})
    out["N_HS_JAC"] = 3
    # the reset's impulse record aux[1:]: the ground's impulse on the landing foot, negated (stance-frame X, Z)
    out["IMPULSE_NAMES"] = ("contact_x", "contact_z")
    return out


def kernels():
    """Every kernel of generated/simplest.py, in file order."""
    from derive.codegen import Arg, Kernel

    th = Arg("th", [th1, th2], "rad: stance angle, swing angle (from the vertical)")
    dth = Arg("dth", [dth1, dth2], "rad/s")
    ddth = Arg("ddth", [ddth1, ddth2], "rad/s^2")
    p = Arg("p", PARAMS, "rad, m, m, m/s^2, kg")
    al = Arg("alpha", alpha, "rad, half inter-leg angle at heel-strike")

    return _stance_kernels(th, dth, ddth, p) + _heel_strike_kernels(th, dth, p, al)


def _stance_kernels(th, dth, ddth, p):
    """The flow, its derivatives, energy, landmarks, contact force and clearance."""
    from derive.codegen import Kernel

    acc = accelerations()
    E = energy()
    P = stance_points()
    hip = P["hip"]
    dX = vel(sp.Matrix([hip[0]]), TH, DTH)[0]
    pts = sp.Matrix([[P[k][0], P[k][1]] for k in POINT_KEYS])
    F = contact_force([(M, hip)], TH, DTH, DDTH, g)
    return [
        Kernel(
            "accel",
            "ddtheta (2) of the leading-order stance (theta1) and massless-swing (theta2) equations [rad/s^2].",
            [th, dth, p],
            acc,
            notes=["derive/models/simplest.py: the theta1 row of the order-beta^0 and the theta2 row of the",
                   "order-beta^1 Euler-Lagrange equations of the compass walker with foot masses beta M."],
        ),
        Kernel("accel_jacobian", "d ddtheta/d[theta (2), dtheta (2)] (2 x 4).", [th, dth, p], acc.jacobian(XP[:4])),
        Kernel("accel_parameter_jacobian", "d ddtheta/d p (5), in the order of p (2 x 5).", [th, dth, p],
               acc.jacobian(PARAMS)),
        Kernel("energy", "Energy of the hip mass (the order-1 energy) E = T + V [J]; V = 0 at Z = 0.", [th, dth, p], E),
        Kernel("com_x", "CoM X at leading order: the hip's [m] (origin: the contact point at theta1 = 0).", [th, p], hip[0]),
        Kernel("com_x_dot", "CoM X-velocity at leading order: the hip's [m/s].", [th, dth, p], dX),
        Kernel("com_z", "CoM height at leading order: the hip's [m].", [th, p], hip[1]),
        Kernel(
            "points",
            "Positions [m] (rows: stance foot centre, hip, swing foot centre; columns X, Z); the foot masses sit at the foot centres.",
            [th, p],
            pts,
        ),
        Kernel(
            "contact_force",
            "Ground reaction on the stance foot at leading order, M (a_hip + g) [N]: [along the slope (downhill), normal].",
            [th, dth, ddth, p],
            F,
        ),
        Kernel(
            "swing_clearance",
            "Height [m] of the swing foot circle's lowest point over the slope; heel-strike where it is 0.",
            [th, p],
            swing_clearance(),
        ),
    ]


def _heel_strike_kernels(th, dth, p, al):
    """The guard, the leading-order heel-strike and its derivatives, the trailing foot, N(alpha)."""
    from derive.codegen import Arg, Kernel

    guard = 2 * gamma - th1 - th2
    hs = heel_strike()
    hs_jac = hs[:3, :].jacobian(XP)
    N = level_impact_matrix()
    return [
        Kernel(
            "heel_strike_guard",
            "The heel-strike guard 2 gamma - theta1 - theta2 [rad] (Garcia's phi - 2 theta = 0).",
            [th, p],
            guard,
        ),
        Kernel("heel_strike_guard_gradient", "d(2 gamma - theta1 - theta2)/d theta (2).", [th, p],
               sp.Matrix([guard]).jacobian([th1, th2]).T),
        Kernel("heel_strike_guard_parameter_gradient", "d(2 gamma - theta1 - theta2)/d p (5).", [th, p],
               sp.Matrix([guard]).jacobian(PARAMS).T),
        Kernel(
            "heel_strike",
            "Leading-order heel-strike at pre-impact th, dth: [dtheta1+, dtheta2+ (legs swapped), Delta E [J], lambda_x, lambda_z [N s]].",
            [th, dth, p],
            hs,
            notes=["lambda = -M (v_hip+ - v_hip-): minus the ground's impulse on the landing foot (stance-frame X, Z).",
                   "The new swing rate does not depend on dtheta2^- (the swing leg is massless)."],
        ),
        Kernel("heel_strike_jacobian", "d[dtheta1+, dtheta2+, Delta E]/d[theta (2), dtheta (2)] (3 x 4).", [th, dth, p],
               hs_jac[:, :4]),
        Kernel("heel_strike_parameter_jacobian", "d[dtheta1+, dtheta2+, Delta E]/d p (5) (3 x 5).", [th, dth, p],
               hs_jac[:, 4:]),
        Kernel(
            "trailing_foot_velocity",
            "Velocity (X, Z) [m/s] of the trailing foot centre just after heel-strike (it leaves the ground if its normal part > 0).",
            [th, Arg("wp", [wp1, wp2], "rad/s: post-impact rates [new stance, new swing] (legs swapped)"), p],
            trailing_foot_velocity(),
            notes=["th: the pre-impact angles [theta1-, theta2-]; the landing leg theta2- rolls at wp1."],
        ),
        Kernel(
            "impact_matrix",
            "N(alpha) [kg m^2]: Delta E = -1/2 dtheta^T N dtheta at theta = (gamma + alpha, gamma - alpha) (2 x 2).",
            [al, p],
            N,
            notes=["Rank one: only the stance rate carries O(1) kinetic energy.", "Derived form:", "  " + sp.sstr(N[0, 0])],
        ),
    ]

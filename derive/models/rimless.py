"""The rimless wheel (McGeer 1990; Byl and Tedrake's metastable walker) with arc-ended spokes.

n spokes of length l at the half inter-spoke angle alpha = pi / n, a hub mass
M with inertia I about the hub, on a slope gamma (derive/mechanics.py:
downhill towards +X).  Each spoke ends in an arc of radius R (0 <= R <= l)
whose centre lies on the spoke at l - R from the hub; the arc spans the
angles within alpha of its spoke, so R = l is a round wheel of radius l and
R = 0 the classic point-spoke wheel.

One degree of freedom in stance: theta, the stance spoke's angle from the
true vertical, positive when the hub is ahead (+X) of the spoke's lower end
(the compass model's leg convention, derive/models/compass/).  The stance
arc rolls on the slope without slip: its centre moves R dtheta along it.
The next spoke ahead has the angle theta - 2 alpha; its arc touches the
slope when theta = gamma + alpha (``clearance`` factors as
2 (l - R) sin(alpha) sin(guard), checked below).  There it becomes the
stance spoke, theta+ = theta- - 2 alpha, and the rate jumps: the impulse acts
at the new contact point, so the angular momentum about that point is the
same before and after (inelastic, no slip, no bounce).  Nothing of the jump
is typed: impact_terms() takes both angular momenta from the positions and
solves for the post-impact rate.
"""

from __future__ import annotations

import functools

import sympy as sp

from derive.mechanics import N_DIR, T_DIR, christoffel, com, contact_force, gamma, kinetic_energy, unit, vel

th, dth, ddth = sp.symbols("theta dtheta ddtheta", real=True)
n, l, M, I, R, g = sp.symbols("n l M I R g", real=True)
PARAMS = [n, l, M, I, R, g, gamma]
alpha = sp.pi / n  # half the angle between neighbouring spokes
TH, DTH, DDTH = sp.Matrix([th]), sp.Matrix([dth]), sp.Matrix([ddth])
XP = [th, dth] + PARAMS  # the columns of the derivative kernels: [theta, dtheta, p]


def points(t):
    """Landmarks with the spoke of angle t rolling; origin: its contact point at t = 0."""
    c1 = R * t * T_DIR + R * N_DIR  # the stance arc's centre (rolling: moves R dt along the slope)
    hub = c1 + (l - R) * unit(t)
    c2 = hub - (l - R) * unit(t - 2 * alpha)  # the next spoke's arc centre
    return dict(stance_contact=c1 - R * N_DIR, hub=hub, next_contact=c2 - R * N_DIR, stance_centre=c1, next_centre=c2)


POINT_KEYS = ("stance_contact", "hub", "next_contact", "stance_centre", "next_centre")


def _simp(e):
    """A light simplification (expand, then trigsimp): the kernels' CSE does the rest, and derive stays fast."""
    return sp.trigsimp(sp.expand(e))


_CHECK_POINTS = [
    {th: sp.Rational(3, 10), n: 7, l: sp.Rational(11, 10), M: 2, I: sp.Rational(1, 5), R: sp.Rational(2, 5), g: 9,
     gamma: sp.Rational(1, 20), dth: sp.Rational(13, 10)},
    {th: -sp.Rational(1, 7), n: 4, l: 1, M: sp.Rational(1, 3), I: 0, R: 0, g: 1, gamma: -sp.Rational(1, 9),
     dth: -sp.Rational(1, 2)},
    {th: sp.Rational(1, 2), n: 12, l: 2, M: 5, I: 1, R: 2, g: 10, gamma: sp.Rational(1, 5), dth: 3},
]


def _vanishes(e) -> bool:
    """e = 0 at a few rational points, to 30 digits (an identity check that needs no symbolic simplification)."""
    return all(abs(sp.N(sp.sympify(e).subs(pt), 30)) < 1e-25 for pt in _CHECK_POINTS)


@functools.lru_cache(maxsize=None)
def stance_terms():
    """m(theta), bias C + g, E, CoM, its velocity and the contact force of the rolling wheel."""
    P = points(th)
    masses = [(M, P["hub"])]
    T = kinetic_energy(masses, TH, DTH) + I * dth**2 / 2
    V = g * M * P["hub"][1]
    m_th = sp.Matrix([[_simp(sp.diff(T, dth, dth))]])
    grav = sp.Matrix([_simp(sp.diff(V, th))])
    C_dth = christoffel(m_th, TH, DTH).applyfunc(_simp)
    acc = -(C_dth[0] + grav[0]) / m_th[0, 0]
    Xg, Zg = com(masses)
    dXg = (sp.Matrix([Xg]).jacobian(TH) * DTH)[0]
    return dict(M=m_th, C_dth=C_dth, g=grav, acc=acc, E=(m_th[0, 0] * dth**2 / 2 + V), Xg=Xg, Zg=Zg, dXg=dXg,
                points=P, contact_force=contact_force(masses, TH, DTH, DDTH, g))


def clearance_and_guard():
    """Height of the next spoke's arc over the slope, and the guard alpha + gamma - theta.

    The clearance is 2 (l - R) sin(alpha) sin(guard): it is positive before the
    strike, zero on it (and identically zero for the round wheel, R = l, whose
    guard is the switch of arcs at the same angle).
    """
    P = points(th)
    clear = _simp((N_DIR.T * P["next_centre"])[0] - R)
    guard = alpha + gamma - th
    if not _vanishes(clear - 2 * (l - R) * sp.sin(alpha) * sp.sin(guard)):
        raise AssertionError(f"the clearance {clear} does not factor as 2 (l - R) sin(alpha) sin(guard)")
    return clear, guard


def _angular_momentum(hub, v_hub, contact, rate):
    """Clockwise angular momentum about the point contact of the wheel (hub mass M, inertia I) turning at rate.

    theta grows clockwise (the hub moves downhill, +X), so the body's
    counter-clockwise angular velocity is -rate.
    """
    r = hub - contact
    return -M * (r[0] * v_hub[1] - r[1] * v_hub[0]) + I * rate


@functools.lru_cache(maxsize=None)
def impact_terms():
    """(A, B, Mpre): A w+ = B w- at the strike of the pre-impact angle theta (= th), with Mpre the stance inertia.

    Before: the old spoke rolls at w-; the hub moves as points(th) says.  After:
    the new spoke, at theta+ = th - 2 alpha, rolls at w+; the hub is where it
    was.  The ground's impulse acts at the new contact point, so the angular
    momentum about it is conserved: L-(w-) = L+(w+), both linear in the rate.
    """
    w_m, w_p = sp.symbols("w_m w_p", real=True)
    P = points(th)
    contact = P["next_contact"]
    v_before = vel(P["hub"], TH, sp.Matrix([w_m]))
    phi = sp.Symbol("phi", real=True)
    after = points(phi)
    v_after = vel(after["hub"], sp.Matrix([phi]), sp.Matrix([w_p])).subs(phi, th - 2 * alpha)
    hub_after = after["hub"].subs(phi, th - 2 * alpha)
    # the hub position does not jump; as a check, the two frames put it at the same place relative to the new contact
    new_contact_after = after["stance_contact"].subs(phi, th - 2 * alpha)
    shift = (P["hub"] - contact) - (hub_after - new_contact_after)
    if not all(_vanishes(e) for e in shift):
        raise AssertionError(f"hub relative to the new contact differs between the frames: {shift}")
    L_before = _angular_momentum(P["hub"], v_before, contact, w_m)
    L_after = _angular_momentum(P["hub"], v_after, contact, w_p)
    A = _simp(sp.diff(L_after, w_p))
    B = _simp(sp.diff(L_before, w_m))
    m_new = stance_terms()["M"][0, 0].subs(th, th - 2 * alpha)
    if not _vanishes(A - m_new):
        raise AssertionError("A is not the stance inertia of the new spoke (rolling about its contact)")
    Mpre = stance_terms()["M"][0, 0]
    return A, B, Mpre, shift


@functools.lru_cache(maxsize=None)
def impact_map():
    """(ratio = w+ / w-, 2 Delta E / w-^2) of the strike at the pre-impact angle theta = th."""
    A, B, Mpre, _ = impact_terms()
    ratio = B / A
    loss = B**2 / A - Mpre  # 2 Delta E / w-^2 (<= 0)
    return ratio, loss


def impulse():
    """The ground's impulse on the wheel at the strike [N s] per unit pre-impact rate w-: (X, Z).

    Linear momentum: M (v_hub+ - v_hub-), the old contact exerting none (it lifts off).
    """
    ratio, _ = impact_map()
    phi = sp.Symbol("phi", real=True)
    v_after = vel(points(phi)["hub"], sp.Matrix([phi]), sp.Matrix([ratio])).subs(phi, th - 2 * alpha)
    v_before = vel(points(th)["hub"], TH, sp.Matrix([1]))
    return M * (v_after - v_before)


def trailing_velocity():
    """Velocity (X, Z) [m/s] of the old spoke's arc centre just after the strike, per unit post-impact rate w+.

    In the new stance frame (angle phi = th - 2 alpha) the old spoke has the angle phi + 2 alpha.
    """
    phi = sp.Symbol("phi", real=True)
    c_old = points(phi)["hub"] - (l - R) * unit(phi + 2 * alpha)
    return vel(c_old, sp.Matrix([phi]), sp.Matrix([1])).subs(phi, th - 2 * alpha)


# ---------------------------------------------------------------- kernels
TITLE = "Rimless wheel with arc-ended spokes: rolling stance, spoke-strike and their exact derivatives."


def layout() -> dict:
    """Parameter, state and landmark layouts of generated/rimless.py (field names of RimlessParams)."""
    from derive.codegen import layout as make

    fields = ("n", "l", "M", "I", "R", "g", "gamma")
    units = ("", "m", "kg", "kg m^2", "m", "m/s^2", "rad")
    state = [("theta", "rad"), ("dtheta", "rad/s")]
    out = make(list(zip(fields, units)), state, POINT_KEYS)
    # the strike's impulse record aux[1:] (as the compass model's lambda: the ground's impulse on the wheel is -lambda)
    out["IMPULSE_NAMES"] = ("contact_x", "contact_z")
    out.update({f"L_{n.upper()}": i for i, n in enumerate(out["IMPULSE_NAMES"])})
    return out


def kernels():
    """Every kernel of generated/rimless.py, in file order."""
    from derive.codegen import Arg, Kernel

    a_th = Arg("th", [th], "rad: stance spoke angle from the vertical")
    a_dth = Arg("dth", [dth], "rad/s")
    a_ddth = Arg("ddth", [ddth], "rad/s^2")
    p = Arg("p", PARAMS, "-, m, kg, kg m^2, m, m/s^2, rad")
    s_th = Arg("theta", th, "rad: stance spoke angle from the vertical")
    s_dth = Arg("dtheta", dth, "rad/s")

    S = stance_terms()
    P = S["points"]
    pts = sp.Matrix([[P[k][0], P[k][1]] for k in POINT_KEYS])
    clear, guard = clearance_and_guard()
    ratio, loss = impact_map()
    acc = S["acc"]
    dE = loss * dth**2 / 2
    post = sp.solve(guard, th)[0] - 2 * alpha  # the new spoke's angle just after the strike
    cols_p = PARAMS

    def grad(e, cols):
        return sp.Matrix([[sp.diff(e, c) for c in cols]]).T

    return [
        Kernel("mass_matrix", "Inertia m(theta) of the rolling wheel about its contact (1 x 1) [kg m^2].", [a_th, p], S["M"]),
        Kernel("bias", "C(theta, dtheta) dtheta + g(theta) of m ddtheta + C dtheta + g = 0 [N m].", [a_th, a_dth, p],
               S["C_dth"] + S["g"]),
        Kernel("gravity", "Gravity term g(theta) [N m].", [a_th, p], S["g"]),
        Kernel("acceleration", "ddtheta of the rolling wheel [rad/s^2] (the one equation of motion solved).",
               [s_th, s_dth, p], acc),
        Kernel("acceleration_jacobian", "d ddtheta/d[theta, dtheta] (2).", [s_th, s_dth, p], grad(acc, [th, dth])),
        Kernel("acceleration_parameter_jacobian", "d ddtheta/d p (7), in the order of p.", [s_th, s_dth, p],
               grad(acc, cols_p)),
        Kernel("energy", "Total mechanical energy E = T + V [J]; V = 0 at height Z = 0 (the contact at theta = 0).",
               [a_th, a_dth, p], S["E"]),
        Kernel("com_x", "CoM (hub) X-position [m] (origin: contact point at theta = 0).", [a_th, p], S["Xg"]),
        Kernel("com_x_dot", "CoM X-velocity [m/s].", [a_th, a_dth, p], S["dXg"]),
        Kernel("com_z", "CoM (hub) height [m].", [a_th, p], S["Zg"]),
        Kernel("points", "Positions [m] (rows: stance contact, hub, next spoke's contact (its arc's lowest point), "
               "stance arc centre, next arc centre; columns X, Z).", [a_th, p], pts),
        Kernel("contact_force", "Ground reaction on the stance arc [N]: [along the slope (downhill), normal to it].",
               [a_th, a_dth, a_ddth, p], S["contact_force"]),
        Kernel("clearance", "Height [m] of the next spoke's arc over the slope: 2 (l - R) sin(alpha) sin(guard).",
               [s_th, p], clear),
        Kernel("strike_guard", "The spoke-strike guard alpha + gamma - theta [rad], alpha = pi / n.", [s_th, p], guard),
        Kernel("strike_guard_parameter_gradient", "d(alpha + gamma - theta)/d p (7); d/d theta is -1.", [s_th, p],
               grad(guard, cols_p)),
        Kernel("next_angle", "theta+ = theta- - 2 alpha: the angle of the new stance spoke [rad].", [s_th, p],
               th - 2 * alpha),
        Kernel("next_angle_parameter_gradient", "d theta+/d p (7); d theta+/d theta- is 1.", [s_th, p],
               grad(th - 2 * alpha, cols_p)),
        Kernel("section_angle", "The post-strike angle gamma - alpha [rad] (the Poincaré section).", [p], post),
        Kernel("section_angle_parameter_gradient", "d(gamma - alpha)/d p (7).", [p], grad(post, cols_p)),
        Kernel("strike_ratio", "w+ / w- of the spoke-strike at the pre-impact angle theta (angular momentum about "
               "the new contact conserved).", [s_th, p], ratio,
               notes=["Derived form:", "  " + sp.sstr(ratio)]),
        Kernel("strike_ratio_gradient", "d(w+ / w-)/d theta.", [s_th, p], sp.diff(ratio, th)),
        Kernel("strike_ratio_parameter_gradient", "d(w+ / w-)/d p (7).", [s_th, p], grad(ratio, cols_p)),
        Kernel("strike_energy_change", "Delta E of the strike [J] (<= 0) at the pre-impact theta, dtheta.",
               [s_th, s_dth, p], dE, notes=["Derived form of 2 Delta E / dtheta^2:", "  " + sp.sstr(loss)]),
        Kernel("strike_energy_gradient", "d Delta E/d[theta, dtheta] (2).", [s_th, s_dth, p], grad(dE, [th, dth])),
        Kernel("strike_energy_parameter_gradient", "d Delta E/d p (7).", [s_th, s_dth, p], grad(dE, cols_p)),
        Kernel("strike_impulse", "The ground's impulse (X, Z) on the wheel at the strike [N s] per unit pre-impact "
               "rate, at the pre-impact angle theta.", [a_th, p], impulse()),
        Kernel("trailing_velocity", "Velocity (X, Z) [m/s] of the old spoke's arc centre just after the strike, per "
               "unit post-impact rate, at the pre-impact angle theta.", [a_th, p], trailing_velocity()),
    ]

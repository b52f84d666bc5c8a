"""Kneed biped with semicircular feet (Asano & Luo, Sec. II-C, Fig. 2) and its knee-strike.

Three links, four point masses: the stance leg (knee locked, one link of
length l1 = l2 + l3, mass m1 at a1 from its lower end, moment of inertia I1
about that mass), the swing thigh (length l2, mass m2 at b2 from the hip) and
the swing shank (length l3, mass m3 at b3 from the knee), hip mass m_H.  Each
shank carries a semicircular foot of radius R centred on the shank at R from
its lower end; the stance foot rolls on the slope without slip.

Conventions as in derive/models/compass/ (docs/paper-notes.md): angles from the true
vertical, positive when the upper end of a link is ahead (+X) of its lower
end; theta = [th1 stance leg, th2 swing thigh, th3 swing shank]; the ground
is inclined by gamma, downhill towards +X.  Everything is derived from
point-mass positions; nothing is copied from the paper's printed eq. (8).

Thigh and shank are point masses (eq. 8).  The stance leg's I1 exists so that
the stance leg can equal the locked swing leg: with m1 = m2 + m3, a1 its
centre of mass and I1 = m2 m3 / (m2 + m3) (l2 - b2 + b3)^2, the model with
th3 = th2 is the compass model of derive/models/compass/ with m = m1, l = l1,
a = a1, I = I1 (tests check it).
"""

from __future__ import annotations

import sympy as sp

from derive.mechanics import N_DIR, T_DIR, christoffel, com, contact_force, gamma, kinetic_energy, unit

th1, th2, th3 = sp.symbols("th1 th2 th3", real=True)
dth1, dth2, dth3 = sp.symbols("dth1 dth2 dth3", real=True)
mH, m1, m2, m3 = sp.symbols("mH m1 m2 m3", real=True)
l2, l3, a1, b2, b3, R, g, I1 = sp.symbols("l2 l3 a1 b2 b3 R g I1", real=True)

TH = sp.Matrix([th1, th2, th3])
DTH = sp.Matrix([dth1, dth2, dth3])
DDTH = sp.Matrix(sp.symbols("ddth1 ddth2 ddth3", real=True))
PARAMS = [mH, m1, m2, m3, l2, l3, a1, b2, b3, R, g, gamma, I1]
PARAM_UNITS = "kg, kg, kg, kg, m, m, m, m, m, m, m/s^2, rad, kg m^2"
l1 = l2 + l3
M_TOTAL = mH + m1 + m2 + m3

POINT_NAMES = (
    "stance foot centre",
    "hip",
    "swing knee",
    "swing foot centre",
    "stance-leg mass m1",
    "thigh mass m2",
    "shank mass m3",
    "stance knee",
)


def stance_points(t1, t2, t3):
    """Landmarks of Fig. 2 with the stance foot (leg of t1) rolling; origin: contact at t1 = 0."""
    c1 = R * t1 * T_DIR + R * N_DIR
    hip = c1 + (l1 - R) * unit(t1)
    knee = hip - l2 * unit(t2)
    return {
        "c1": c1,
        "hip": hip,
        "knee": knee,
        "c3": knee - (l3 - R) * unit(t3),
        "p1": c1 + (a1 - R) * unit(t1),
        "p2": hip - b2 * unit(t2),
        "p3": knee - b3 * unit(t3),
        "knee1": c1 + (l3 - R) * unit(t1),
    }


POINT_KEYS = ("c1", "hip", "knee", "c3", "p1", "p2", "p3", "knee1")


def _masses(P):
    return [(mH, P["hip"]), (m1, P["p1"]), (m2, P["p2"]), (m3, P["p3"])]


def lagrangian_terms():
    """M(theta), C(theta, dtheta) dtheta, g(theta), E, X_g, dX_g of eq. (7)."""
    P = stance_points(th1, th2, th3)
    masses = _masses(P)
    T = kinetic_energy(masses, TH, DTH)
    T += I1 * dth1**2 / 2
    V = g * sum(mi * p[1] for mi, p in masses)
    M = sp.Matrix(3, 3, lambda i, j: sp.trigsimp(sp.expand(sp.diff(T, DTH[i], DTH[j]))))
    C_dth = christoffel(M, TH, DTH).applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
    grav = sp.Matrix([sp.trigsimp(sp.expand(sp.diff(V, q))) for q in TH])
    E = (DTH.T * M * DTH)[0] / 2 + V
    Xg, Zg = com(masses)
    dXg = (sp.Matrix([Xg]).jacobian(TH) * DTH)[0]
    return dict(M=M, C_dth=C_dth, g=grav, E=E, V=V, Xg=Xg, Zg=Zg, dXg=dXg, points=P)


def swing_clearance():
    """Height [m] of the lowest point of the swing foot circle over the slope line.

    The swing foot is the circle of radius R centred at c3 on the shank; the
    slope line is {x : n.x = 0} (the stance foot touches it).  For R = 0 it is
    the height of the shank's lower end.
    """
    P = stance_points(th1, th2, th3)
    return sp.trigsimp(sp.expand((N_DIR.T * P["c3"])[0] - R))


# ---------------------------------------------------------------- knee-strike
KNEE_LOCK = sp.Matrix([[1, 0], [0, 1], [0, 1]])  # dtheta = KNEE_LOCK [dth1, dth2] with th3 = th2


def knee_strike_blocks(M):
    """(A, B) of the knee-strike: A w+ = B dtheta^-, A = S^T M S, B = S^T M.

    The knee impulse is J_k^T lambda and S^T J_k^T = 0, so S^T M (S w+ - dtheta^-) = 0:
    the generalized momenta S^T M dtheta conjugate to the locked motion are conserved.
    """
    S = KNEE_LOCK
    return (S.T * M * S).applyfunc(lambda e: sp.trigsimp(sp.expand(e))), (S.T * M).applyfunc(sp.expand)


# ---------------------------------------------------------------- derivatives
XP = [th1, th2, th3, dth1, dth2, dth3] + PARAMS  # the columns of the flow's derivative kernels: [theta, dtheta, p]
DTHP = sp.Matrix(sp.symbols("dthp1 dthp2 dthp3", real=True))  # post-impact rates S_k w+, held fixed in the partials


def eom_jacobian(L):
    """d r / d[theta, dtheta, p] of the residual r = M(theta) ddtheta + C dtheta + g of eq. (7), ddtheta held fixed.

    M ddtheta = S u_H - C dtheta - g gives the free flow's derivative by one
    solve, d ddtheta = M^-1 (S du - dr); the locked flow (ddtheta = S_k w')
    differentiates S_k^T (M S_k w' + C dtheta + g - S u_H) = 0 the same way.
    """
    r = L["M"] * DDTH + L["C_dth"] + L["g"]
    return r.jacobian(XP)


def knee_strike_partials(M):
    """Partials of the knee-strike residual (2 x (3 + len(p))) and energy change (3 + len(p)) at fixed (dtheta+, dtheta^-).

    r = S_k^T M(theta) (dtheta+ - dtheta^-) = 0 with dtheta+ = S_k w+ defines w+
    (knee_strike_blocks), so dw+/d[theta, p] = -A^-1 dr/d[theta, p] and
    dw+/d dtheta^- = A^-1 S_k^T M.  The energy change
    Delta E = 1/2 dtheta+^T M dtheta+ - 1/2 dtheta^-T M dtheta^- has the total
    derivative (A dw+ = -dr substituted) of Phi = -1/2 v^T M v, v = dtheta+ - dtheta^-,
    at fixed rates; d Delta E/d dtheta^- = v^T M (runtime).  Columns [theta, p].
    """
    v = DTHP - DTH
    cols = [th1, th2, th3] + PARAMS
    r = KNEE_LOCK.T * M * v
    phi = -(v.T * M * v)[0] / 2
    return r.jacobian(cols), sp.Matrix([phi]).jacobian(cols).T


# ---------------------------------------------------------------- kernels
TITLE = "Kneed biped with semicircular feet (Fig. 2): stance dynamics, foot clearance and knee-strike kernels."


def layout() -> dict:
    """Parameter, state and landmark layouts of generated/kneed.py (field names of KneedParams).

    m1, a1 and I1 are derived properties of KneedParams (the locked swing leg).
    """
    from derive.codegen import layout as make

    fields = ("m_H", "m1", "m2", "m3", "l2", "l3", "a1", "b2", "b3", "R", "g", "gamma", "I1")
    state = [("theta1", "rad"), ("theta2", "rad"), ("theta3", "rad"),
             ("dtheta1", "rad/s"), ("dtheta2", "rad/s"), ("dtheta3", "rad/s")]
    points = ("stance_foot", "hip", "swing_knee", "swing_foot", "stance_mass", "thigh_mass", "shank_mass", "stance_knee")
    return make(list(zip(fields, PARAM_UNITS.split(", "))), state, points)


def kernels():
    """Every kernel of generated/kneed.py, in file order."""
    L = lagrangian_terms()
    return _stance_kernels(L) + _knee_strike_kernels(L)


def _args():
    from derive.codegen import Arg

    return (Arg("th", [th1, th2, th3], "rad: stance leg, swing thigh, swing shank"), Arg("dth", [dth1, dth2, dth3], "rad/s"),
            Arg("ddth", list(DDTH), "rad/s^2"), Arg("p", PARAMS, PARAM_UNITS),
            Arg("dthp", list(DTHP), "rad/s: post-impact rates S_k w+ (knee locked)"))


def _stance_kernels(L):
    """Stance dynamics (eq. 7), CoM, landmarks, contact force, clearance."""
    from derive.codegen import Kernel

    th, dth, ddth, p, _ = _args()
    P = L["points"]
    pts = sp.Matrix([[P[k][0], P[k][1]] for k in POINT_KEYS])
    rows = ", ".join(POINT_NAMES)
    eom = eom_jacobian(L)
    dXg = sp.Matrix([L["dXg"]])
    return [
        Kernel("mass_matrix", "Inertia matrix M(theta) of eq. (7) [kg m^2] (3 x 3).", [th, p], L["M"]),
        Kernel("bias", "C(theta, dtheta) dtheta + g(theta) of eq. (7) [N m].", [th, dth, p], L["C_dth"] + L["g"]),
        Kernel("gravity", "Gravity term g(theta) of eq. (7) [N m] (eq. 8 on level ground).", [th, p], L["g"]),
        Kernel(
            "energy",
            "Total mechanical energy E = T + V [J]; V = 0 at height Z = 0 (the contact point at theta1 = 0).",
            [th, dth, p],
            L["E"],
        ),
        Kernel("com_x", "CoM X-position X_g [m] (origin: contact point at theta1 = 0).", [th, p], L["Xg"]),
        Kernel("com_x_dot", "CoM X-velocity dX_g/dt [m/s] (eq. 4 uses it for UVPDW).", [th, dth, p], L["dXg"]),
        Kernel(
            "com_x_dot_jacobian",
            "d(dX_g/dt)/d[theta (3), dtheta (3)] [m/s per rad, per rad/s] (eq. 4 uses dX_g/dt for UVPDW).",
            [th, dth, p],
            dXg.jacobian(XP[:6]).T,
        ),
        Kernel(
            "com_x_dot_parameter_jacobian",
            "d(dX_g/dt)/d p (13), in the order of p.",
            [th, dth, p],
            dXg.jacobian(PARAMS).T,
        ),
        Kernel(
            "eom_jacobian",
            "d r/d[theta (3), dtheta (3)] of r = M(theta) ddtheta + C dtheta + g (eq. 7) at the given ddtheta (3 x 6).",
            [th, dth, ddth, p],
            eom[:, :6],
            notes=["The free flow's Jacobian follows by one solve: d ddtheta = M^-1 (S du - dr)."],
        ),
        Kernel(
            "eom_parameter_jacobian",
            "d r/d p (13) of r = M(theta) ddtheta + C dtheta + g (eq. 7) at the given ddtheta (3 x 13).",
            [th, dth, ddth, p],
            eom[:, 6:],
        ),
        Kernel("com_z", "CoM height Z_g [m] (origin as com_x).", [th, p], L["Zg"]),
        Kernel("points", f"Positions [m] (rows: {rows}; columns X, Z).", [th, p], pts),
        Kernel(
            "contact_force",
            "Ground reaction on the stance foot [N]: [along the slope (downhill), normal to it].",
            [th, dth, ddth, p],
            contact_force(_masses(P), TH, DTH, DDTH, g),
        ),
        Kernel(
            "swing_clearance",
            "Height [m] of the lowest point of the swing sole (foot circle on the shank) over the slope.",
            [th, p],
            swing_clearance(),
            notes=["With th3 = th2 it is zero on theta1 + theta2 = 2 gamma (the compass guard)."],
        ),
    ]


def _knee_strike_kernels(L):
    """The knee-strike: the lock map, the locked inertia, the residual's partials and the energy gradient."""
    from derive.codegen import Kernel

    th, dth, _, p, dthp = _args()
    A, _ = knee_strike_blocks(L["M"])
    ks_r, ks_e = knee_strike_partials(L["M"])
    return [
        Kernel(
            "knee_lock_map",
            "S_k of the knee-strike: dtheta = S_k [dth1, dth2] once the knee is locked (3 x 2).",
            [p],
            KNEE_LOCK,
            notes=["Knee-strike: S_k^T M S_k w+ = S_k^T M dtheta^- (derive/models/kneed.py: knee_strike_blocks)."],
        ),
        Kernel(
            "locked_mass_matrix",
            "S_k^T M(theta) S_k [kg m^2] (2 x 2): the knee-locked model's inertia matrix at th3 = th2.",
            [th, p],
            A,
        ),
        Kernel(
            "knee_strike_jacobian",
            "d(S_k^T M (dthp - dth))/d theta (3) of the knee-strike residual at fixed rates (2 x 3).",
            [th, dth, dthp, p],
            ks_r[:, :3],
            notes=[
                "dw+/d theta = -A^-1 (this), dw+/d dth = A^-1 S_k^T M, A = S_k^T M S_k\n"
                "(derive/models/kneed.py: knee_strike_partials)."
            ],
        ),
        Kernel(
            "knee_strike_parameter_jacobian",
            "d(S_k^T M (dthp - dth))/d p (13) of the knee-strike residual at fixed rates (2 x 13).",
            [th, dth, dthp, p],
            ks_r[:, 3:],
            notes=["dw+/d p = -A^-1 (this): the parameter columns, for sensitivities only."],
        ),
        Kernel(
            "knee_strike_energy_gradient",
            "d Phi/d[theta (3), p (13)], Phi = -1/2 (dthp - dth)^T M (dthp - dth): d(Delta E_ks)/d[theta, p] (16).",
            [th, dth, dthp, p],
            ks_e,
            notes=["d(Delta E_ks)/d dth = (dthp - dth)^T M (runtime); energy sensitivities only."],
        ),
    ]

"""The compass model script: TITLE, layout() and kernels() of generated/compass.py (mechanics.py derives)."""

from __future__ import annotations

import sympy as sp

from derive.mechanics import gamma
from derive.models.compass.mechanics import (
    BLOCK_DEGREE, LEVEL_IMPACT, PARAMS, Q, XP, I, R, _in_cos_alpha, alpha, block_coefficients, c_alpha, closed_form,
    ddth1, ddth2, dth1, dth2, eom_jacobian, extended_mass_matrix, general_impact_blocks, heel_strike_partials,
    impact_blocks, impact_jacobian, l, lagrangian_terms, nullspace_N, post_impact_basis, pre_impact_map,
    swing_clearance, th1, th2, w1p, w2p,
)

TITLE = "Compass-like biped with semicircular feet: stance dynamics and heel-strike kernels."
POINT_KEYS = ("c1", "hip", "m1", "m2", "c2")


def layout() -> dict:
    """Parameter, state and landmark layouts of generated/compass.py (field names of CompassParams)."""
    from derive.codegen import layout as make

    units = ("kg", "kg", "m", "m", "m", "m/s^2", "rad", "kg m^2")
    fields = ("m_H", "m", "l", "a", "R", "g", "gamma", "I")
    state = [("theta1", "rad"), ("theta2", "rad"), ("dtheta1", "rad/s"), ("dtheta2", "rad/s")]
    points = ("stance_foot", "hip", "stance_mass", "swing_mass", "swing_foot")
    out = make(list(zip(fields, units)), state, points)
    # the extended coordinates q of the heel-strike (eq. 9): each leg's foot centre and angle
    out["EXT_NAMES"] = tuple(str(q) for q in Q)
    out.update({f"Q_{str(q).upper()}": i for i, q in enumerate(Q)})
    # the rows of J_I (eq. 28) and so of the impulse lambda_I: hips joined, landing foot rolling
    out["IMPULSE_NAMES"] = ("hip_x", "hip_z", "contact_x", "contact_z")
    out.update({f"L_{n.upper()}": i for i, n in enumerate(out["IMPULSE_NAMES"])})
    # impact_block_coeffs: out[4 k + 2 i + j, d] multiplies cos(alpha)^d in impact_blocks[k, i, j]
    out["N_BLOCK_COEFFS"] = BLOCK_DEGREE + 1
    return out


def kernels():
    """Every kernel of generated/compass.py, in file order."""
    return _stance_kernels(lagrangian_terms()) + _impact_kernels() + _closed_form_kernels()


def _args():
    from derive.codegen import Arg

    return dict(
        th=Arg("th", [th1, th2], "rad: stance angle, swing angle"),
        dth=Arg("dth", [dth1, dth2], "rad/s"),
        ddth=Arg("ddth", [ddth1, ddth2], "rad/s^2"),
        p=Arg("p", PARAMS, "kg, kg, m, m, m, m/s^2, rad, kg m^2"),
        al=Arg("alpha", alpha, "rad, half inter-leg angle at heel-strike (eq. 19)"),
        ca=Arg("c_alpha", c_alpha, "cos(alpha), alpha the half inter-leg angle at heel-strike (eq. 19)"),
        wp=Arg("wp", [w1p, w2p], "rad/s: post-impact extended rates, leg 1, leg 2"),
    )


def _stance_kernels(L):
    """Stance dynamics (eq. 1), CoM, guard, landmarks, contact force, clearance."""
    from derive.codegen import Kernel
    a = _args()
    th, dth, ddth, p, al, ca, wp = (a[k] for k in ("th", "dth", "ddth", "p", "al", "ca", "wp"))
    P = L["points"]
    pts = sp.Matrix([[P[k][0], P[k][1]] for k in POINT_KEYS])
    eom = eom_jacobian(L)
    guard = 2 * gamma - th1 - th2
    return [
        Kernel("mass_matrix", "Inertia matrix M(theta) of eq. (1) [kg m^2].", [th, p], L["M"]),
        Kernel("bias", "C(theta, dtheta) dtheta + g(theta) of eq. (1) [N m].", [th, dth, p], L["C_dth"] + L["g"]),
        Kernel("gravity", "Gravity term g(theta) of eq. (1) [N m].", [th, p], L["g"]),
        Kernel("energy", "Total mechanical energy E = T + V [J]; V = 0 at height Z = 0 (the contact point at theta1 = 0).", [th, dth, p], L["E"]),
        Kernel("com_x", "CoM X-position X_g of eq. (5) [m] (origin: contact point at theta1 = 0).", [th, p], L["Xg"]),
        Kernel("com_x_dot", "CoM X-velocity dX_g/dt of eq. (6) [m/s].", [th, dth, p], L["dXg"]),
        Kernel("com_z", "CoM height Z_g [m] (origin as com_x).", [th, p], L["Zg"]),
        Kernel(
            "com_x_dot_jacobian",
            "d(dX_g/dt)/d[theta (2), dtheta (2)] of eq. (6) [m/s per rad, per rad/s].",
            [th, dth, p],
            sp.Matrix([L["dXg"]]).jacobian(XP[:4]).T,
        ),
        Kernel(
            "com_x_dot_parameter_jacobian",
            "d(dX_g/dt)/d p (8) of eq. (6), in the order of p.",
            [th, dth, p],
            sp.Matrix([L["dXg"]]).jacobian(PARAMS).T,
        ),
        Kernel(
            "eom_jacobian",
            "d r/d[theta (2), dtheta (2)] of r = M(theta) ddtheta + C dtheta + g (eq. 1) at the given ddtheta (2 x 4).",
            [th, dth, ddth, p],
            eom[:, :4],
            notes=["The flow's Jacobian follows by one solve: d ddtheta = M^-1 (S du - dr)."],
        ),
        Kernel(
            "eom_parameter_jacobian",
            "d r/d p (8) of r = M(theta) ddtheta + C dtheta + g (eq. 1) at the given ddtheta (2 x 8).",
            [th, dth, ddth, p],
            eom[:, 4:],
        ),
        Kernel(
            "heel_strike_guard",
            "The heel-strike guard 2 gamma - theta1 - theta2 [rad] (zero on the slope's heel-strike configuration).",
            [th, p],
            2 * gamma - th1 - th2,
        ),
        Kernel(
            "heel_strike_guard_gradient",
            "d(2 gamma - theta1 - theta2)/d theta (2).",
            [th, p],
            sp.Matrix([guard]).jacobian([th1, th2]).T,
        ),
        Kernel(
            "heel_strike_guard_parameter_gradient",
            "d(2 gamma - theta1 - theta2)/d p (8), in the order of p.",
            [th, p],
            sp.Matrix([guard]).jacobian(PARAMS).T,
        ),
        Kernel(
            "points",
            "Positions [m] (rows: stance foot centre, hip, stance-leg mass, swing-leg mass, swing foot centre; columns X, Z).",
            [th, p],
            pts,
        ),
        Kernel(
            "contact_force",
            "Ground reaction on the stance foot [N]: [along the slope (downhill), normal to it].",
            [th, dth, ddth, p],
            L["contact_force"],
        ),
        Kernel(
            "swing_clearance",
            "Height [m] of the swing foot circle's lowest point over the slope; heel-strike where it is 0.",
            [th, p],
            swing_clearance(),
            notes=["Zero on theta1 + theta2 = 2 gamma for R < l (derive/models/compass/: swing_clearance)."],
        ),
    ]


def _impact_kernels():
    """The heel-strike at any leg angles: M-bar, J_I, H, H+ (eqs. 10-28), null-space blocks and their partials."""
    from derive.codegen import Kernel

    a = _args()
    th, dth, ddth, p, al, ca, wp = (a[k] for k in ("th", "dth", "ddth", "p", "al", "ca", "wp"))
    Mbar, J, H, Hp = extended_mass_matrix(), impact_jacobian(), pre_impact_map(), post_impact_basis()
    hs_blocks = list(general_impact_blocks())
    hs_r, hs_e = heel_strike_partials()
    return [
        Kernel("ext_mass_matrix", "M-bar(q) of eq. (10) at leg angles th (6 x 6) [kg, kg m, kg m^2].", [th, p], Mbar),
        Kernel("impact_jacobian", "J_I(q) of eq. (28), generalised to the slope (4 x 6).", [th, p], J),
        Kernel("pre_impact_map", "H(q) of eq. (17): dq^- = H dtheta^-, leg 1 rolling (6 x 2).", [th, p], H),
        Kernel("post_impact_basis", "H+(q): dq^+ = H+ w^+, leg 2 rolling; J_I H+ = 0 (6 x 2).", [th, p], Hp),
        Kernel(
            "heel_strike_blocks",
            "[Mpre, A, B] of the null-space heel-strike at leg angles th: A w+ = B dtheta^-, Delta E = 1/2 w+^T A w+ - 1/2 dtheta^T Mpre dtheta.",
            [th, p],
            hs_blocks,
        ),
        Kernel(
            "heel_strike_residual_jacobian",
            "d(A w+ - B dtheta^-)/d theta (2) at fixed w+ = [w1p, w2p] and dtheta^- (2 x 2).",
            [th, dth, wp, p],
            hs_r[:, :2],
            notes=["dw+/d theta = -A^-1 (this); dw+/d dtheta^- = A^-1 B (derive/models/compass/)."],
        ),
        Kernel(
            "heel_strike_residual_parameter_jacobian",
            "d(A w+ - B dtheta^-)/d p (8) at fixed w+ = [w1p, w2p] and dtheta^- (2 x 8).",
            [th, dth, wp, p],
            hs_r[:, 2:],
            notes=["dw+/d p = -A^-1 (this): the parameter columns, for sensitivities only."],
        ),
        Kernel(
            "heel_strike_energy_gradient",
            "d(Delta E_hs)/d[theta (2), p (8)] [J per unit] at the solution w+ of A w+ = B dtheta^- (total derivative).",
            [th, dth, wp, p],
            hs_e,
            notes=["d(Delta E_hs)/d dtheta^- = w+^T B - dtheta^T Mpre (runtime); energy sensitivities only."],
        ),
    ]


def _closed_form_kernels():
    """N on level ground (eq. 20) as blocks and their cos(alpha) coefficients, closed forms (eqs. 33-40)."""
    from derive.codegen import Kernel

    a = _args()
    th, dth, ddth, p, al, ca, wp = (a[k] for k in ("th", "dth", "ddth", "p", "al", "ca", "wp"))
    Mbar, H, Hp = extended_mass_matrix(), pre_impact_map(), post_impact_basis()
    blocks = [B.subs(LEVEL_IMPACT).applyfunc(_in_cos_alpha) for B in impact_blocks(Mbar, H, Hp)]
    blocks_c = [B.subs(sp.cos(alpha), c_alpha) for B in blocks]
    coeffs = block_coefficients(blocks_c)
    N = nullspace_N(*blocks)
    N_Rl = closed_form(N, {R: l})
    N_a0 = closed_form(N, {alpha: 0})
    # Point-mass legs (I = 0, the paper's case): the factor m then cancels, so
    # these stay finite for McGeer's massless legs where the general forms are 0/0.
    N0 = N.subs(I, 0)
    N_Rl_pt = closed_form(N0, {R: l})
    N_a0_pt = closed_form(N0, {alpha: 0})
    return [
        Kernel(
            "impact_blocks",
            "Blocks [Mpre, A, B] of the null-space impact derivation at theta = (alpha, -alpha) on level ground.",
            [ca, p],
            blocks_c,
            notes=[
                "N = Mpre - B^T A^-1 B (eq. 20); w+ = A^-1 B dtheta^- in extended order.",
                "Level ground suffices: kinetic energy and constraints are invariant under",
                "rotation, so N on a slope gamma at theta = (gamma + alpha, gamma - alpha)",
                "is the same matrix (tests check this against the general route).",
            ],
        ),
        Kernel(
            "impact_block_coeffs",
            "impact_blocks as polynomials in cos(alpha): coefficients that depend on R and the other parameters only.",
            [p],
            coeffs,
            notes=[
                f"out[4 k + 2 i + j, d] multiplies cos(alpha)^d in impact_blocks[k, i, j], d = 0 .. {BLOCK_DEGREE}",
                "(N_BLOCK_COEFFS columns); a sweep over alpha at fixed R evaluates each entry by Horner's rule.",
            ],
        ),
        Kernel(
            "n_r_eq_l",
            "N_{R=l}(alpha) of eqs. (33)-(36), derived: N = N_{R=l} [[1, -1], [-1, 1]] at R = l.",
            [al, p],
            N_Rl,
            notes=["Derived form:", "  " + sp.sstr(N_Rl)],
        ),
        Kernel(
            "n_alpha0",
            "N_{alpha=0} of eqs. (39)-(40), derived: N = N_{alpha=0} [[1, -1], [-1, 1]] at alpha = 0.",
            [p],
            N_a0,
            notes=["Derived form:", "  " + sp.sstr(N_a0)],
        ),
        Kernel(
            "n_r_eq_l_point_legs",
            "N_{R=l}(alpha) for point-mass legs (I = 0, ignores p[7]), the setting of eqs. (35)-(36).",
            [al, p],
            N_Rl_pt,
            notes=["Derived form:", "  " + sp.sstr(N_Rl_pt)],
        ),
        Kernel(
            "n_alpha0_point_legs",
            "N_{alpha=0} for point-mass legs (I = 0, ignores p[7]), the setting of eq. (40).",
            [p],
            N_a0_pt,
            notes=["Derived form:", "  " + sp.sstr(N_a0_pt)],
        ),
    ]

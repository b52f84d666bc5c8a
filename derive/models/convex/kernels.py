"""Kernel list of generated/convex.py (the derivation is derive/models/convex/).

Kept outside derive/models/ because the driver treats every file there as a model.
"""

from __future__ import annotations

import sympy as sp

from derive.codegen import Arg, Kernel
from derive.models.convex import jac as convex_jac
from derive.models.convex.sole import arc, radius, sole_d, sole_f
from derive.models.convex import mechanics as C

_PSI = sp.Symbol("psi", real=True)
P_UNITS = "kg, kg, m, m, m, m, m/rad, m/rad^2, rad, rad, m/s^2, rad, kg m^2"
ORIGIN = (
    "Origin (X = Z = 0): where the stance contact point would be if the stance sole rolled to "
    "theta1 = 0 (the compass' contact point at theta1 = 0)."
)
PIVOT_NOTE = (
    "Pivot mode: the stance leg turns about its sole point s(c1) fixed on the ground\n"
    "(c1 = psi_toe once the rolling contact reached the toe end, psi_heel after a\n"
    "landing on the heel end).  At theta1 - gamma = c1 positions, rates, M, E, X_g\n"
    "equal the rolling kernels'; bias and contact force differ."
)


def _note(*lines):
    return "\n".join(lines)


def _th(ex):
    return ex.subs(C.TO_TH)


def _stance_kernels(L, pts, sfx, args, note):
    th, dth, ddth, p = args["th"], args["dth"], args["ddth"], args["p"]
    extra = [args["c1"]] if sfx else []
    notes = [ORIGIN] + ([note] if note else [])
    mode = "pivoting on s(c1)" if sfx else "rolling"
    spec = [
        ("mass_matrix", f"Inertia matrix M(theta) [kg m^2], stance leg {mode}.", [th], L["M"]),
        ("bias", f"C(theta, dtheta) dtheta + g(theta) [N m], stance leg {mode}.", [th, dth], L["bias"]),
        ("gravity", f"Gravity term g(theta) = dV/dtheta [N m], stance leg {mode}.", [th], L["g"]),
        (
            "energy",
            f"Total mechanical energy E = T + V [J], stance leg {mode}; V = 0 at height Z = 0.",
            [th, dth],
            L["E"],
        ),
        ("com_x", f"CoM X-position X_g [m], stance leg {mode}.", [th], L["Xg"]),
        ("com_x_dot", f"CoM X-velocity dX_g/dt [m/s], stance leg {mode}.", [th, dth], L["dXg"]),
        ("com_z", f"CoM height Z_g [m], stance leg {mode}.", [th], L["Zg"]),
        (
            "points",
            "Positions [m] (world X, Z; rows POINT_NAMES): stance contact point, hip, stance-leg mass, "
            "swing-leg mass, swing foot point s(clamp(theta2 - gamma, psi_heel, psi_toe)) (the point that "
            "touches at heel-strike), centres of curvature of both soles at those points, the legs' "
            f"extended-coordinate reference points (l - rho0) d + e f; stance leg {mode}.",
            [th],
            pts,
        ),
        (
            "contact_force",
            f"Ground reaction on the stance foot [N]: [along the slope (downhill), normal to it]; stance leg {mode}.",
            [th, dth, ddth],
            L["F"],
        ),
    ]
    out = []
    for name, doc, a, ex in spec:
        out.append(Kernel(name + sfx, doc, a + extra + [p], _th(ex), notes=list(notes)))
    return out


def _args():
    th = Arg("th", [C.th1, C.th2], "rad: stance angle, swing angle, from the true vertical")
    return dict(
        th=th,
        dth=Arg("dth", [C.dth1, C.dth2], "rad/s"),
        ddth=Arg("ddth", [C.ddth1, C.ddth2], "rad/s^2"),
        p=Arg("p", C.PARAMS, P_UNITS),
        c1=Arg("c1", C.c1, "rad: sole parameter of the stance leg's contact point s(c1)"),
    )


def _c2():
    return Arg("c2", C.c2, "rad: sole parameter of leg 2's (the landing leg's) contact point s(c2)")


def build():
    """Every kernel of generated/convex.py, in file order."""
    args = _args()
    ks = _stance_kernels(C.lagrangian_terms(), C.points_matrix(), "", args, None)
    ks += _sole_kernels(args)
    ks += _stance_kernels(C.lagrangian_terms(pivot=C.c1), C.points_matrix(pivot=C.c1), "_pivot", args, PIVOT_NOTE)
    ks += _impact_kernels(args)
    return ks + convex_jac.build(args)


def _sole_kernels(args):
    """Clearances, the sole guards and points, the offset arc's heel-strike angles."""
    th, p, c1a, c2a = args["th"], args["p"], args["c1"], _c2()
    psi = Arg("psi", _PSI, "rad: sole parameter (tangent angle)")
    al = Arg("alpha", C.alpha, "rad: half inter-leg angle at heel-strike")
    return [
        Kernel(
            "swing_clearance",
            "Height [m] of the swing sole's lowest point s(theta2 - gamma) over the slope, stance sole rolling; "
            "heel-strike where it is 0.",
            [th, p],
            _th(C.swing_clearance()),
            notes=[
                _note(
                    "clearance = h(psi1) - h(psi2), h(x) = l cos x + e sin x + int_0^x rho(u) sin(x - u) du.",
                    "Offset arc (rho1 = rho2 = 0): zero on theta1 + theta2 = 2 gamma + 2 delta,",
                    "tan delta = e / (l - rho0); not on theta1 + theta2 = 2 gamma once e != 0",
                    "(there it is 2 e sin(theta1 - gamma)).  Unbounded sole: see swing_clearance_finite.",
                )
            ],
        ),
        Kernel(
            "swing_point_clearance",
            "Height [m] over the slope of the swing leg's sole point s(c2), the stance leg standing on s(c1).",
            [th, c1a, c2a, p],
            _th(C.swing_point_clearance()),
            notes=["Rolling stance: c1 = theta1 - gamma; swing_clearance is c2 = theta2 - gamma."],
        ),
        Kernel(
            "swing_clearance_finite",
            "Height [m] of the finite swing sole's lowest point over the slope, the stance leg standing on s(c1); "
            "heel-strike guard of the finite sole.",
            [th, c1a, p],
            _th(C.swing_point_clearance().subs(C.c2, C.clamp_to_sole(C.psi2))),
            notes=[
                _note(
                    "The lowest point of a convex sole is s(theta2 - gamma) if that lies on the sole, else the",
                    "nearer end s(psi_heel) or s(psi_toe), i.e. s(clamp(theta2 - gamma, psi_heel, psi_toe)).",
                    "Rolling stance: c1 = theta1 - gamma; pivoting stance: c1 the pivot's sole parameter.",
                )
            ],
        ),
        Kernel(
            "sole_guards",
            "Stance contact on the sole: [theta1 - gamma - psi_heel, psi_toe - (theta1 - gamma)] [rad]; "
            "both > 0 while rolling.",
            [th, p],
            sp.Matrix([C.psi1 - C.psi_heel, C.psi_toe - C.psi1]).subs(C.TO_TH),
            notes=[
                _note(
                    "The stance contact is s(clamp(theta1 - gamma, psi_heel, psi_toe)): rolling <-> toe pivot",
                    "(c1 = psi_toe) where the second crosses 0, rolling <-> heel pivot (c1 = psi_heel) where",
                    "the first crosses 0.  No reset: angles and rates are continuous there.",
                )
            ],
        ),
        Kernel(
            "sole_point",
            "Sole point s(psi) in the leg frame and its arc length: [f-component (forward), d-component "
            "(down the axis from the hip), arc length from s(0), radius of curvature rho(psi)] [m].",
            [psi, p],
            sp.Matrix([sole_f(_PSI), sole_d(_PSI), arc(_PSI), radius(_PSI)]),
        ),
        Kernel(
            "offset_arc_heel_strike",
            "Heel-strike angles [theta1, theta2] [rad] of an offset arc (rho1 = rho2 = 0; ignores them) "
            "with half inter-leg angle alpha: gamma + delta +- alpha, delta = atan2(e, l - rho0).",
            [al, p],
            C.offset_arc_heel_strike(),
            notes=["Exact for rho1 = rho2 = 0 (derive/models/convex/: swing_clearance); rho0 <= l."],
        ),
    ]


def _impact_kernels(args):
    """M-bar, J_I, H, H+ and the null-space blocks, both legs rolling or on their sole ends."""
    th, p, c1a, c2a = args["th"], args["p"], args["c1"], _c2()
    Mbar = C.extended_mass_matrix()
    H, Hp = C._embedding(True), C._embedding(False)
    Hv, Hpv = C._embedding(True, pivot=C.c1), C._embedding(False, pivot=C.c2)
    blocks = [_th(B) for B in C.impact_blocks(C.level(Mbar), C.level(H), C.level(Hp))]
    blocks_v = [_th(B) for B in C.impact_blocks(C.level(Mbar), C.level(Hv), C.level(Hpv))]
    ref = "q = [x1, z1, theta1, x2, z2, theta2], (x_i, z_i) the body point (l - rho0) d + e f of leg i (world)."
    return [
        Kernel("ext_mass_matrix", "M-bar(q) (6 x 6) [kg, kg m, kg m^2]: each leg a free body with half the hip mass.", [th, p], Mbar, notes=[ref]),
        Kernel(
            "impact_jacobian",
            "J_I(q) (4 x 6) [1; m in the theta columns]: hips joined; leg 2's sole point s(theta2 - gamma) (its contact) at rest.",
            [th, p],
            C.impact_jacobian(),
            notes=[ref],
        ),
        Kernel("pre_impact_map", "H(q) (6 x 2) [m in the x, z rows; 1 in the theta rows]: dq^- = H dtheta^-, leg 1 rolling.", [th, p], _th(H), notes=[ref]),
        Kernel("post_impact_basis", "H+(q) (6 x 2) [m; 1]: dq^+ = H+ w^+, leg 2 rolling; J_I H+ = 0.", [th, p], _th(Hp), notes=[ref]),
        Kernel(
            "impact_blocks_at",
            "Blocks [Mpre, A, B] [kg m^2] of the null-space impact at theta, both legs rolling on their soles.",
            [th, p],
            blocks,
            notes=["N = Mpre - B^T A^-1 B; w+ = A^-1 B dtheta^- in extended order (leg 1, leg 2)."],
        ),
        Kernel(
            "impact_jacobian_pivot",
            "J_I(q) (4 x 6) [1; m in the theta columns]: hips joined; leg 2's body point s(c2) at rest (landing on the heel or toe end).",
            [th, c2a, p],
            C.impact_jacobian(landing=C.c2),
            notes=[ref, "At c2 = theta2 - gamma it equals impact_jacobian."],
        ),
        Kernel(
            "pre_impact_map_pivot",
            "H(q) (6 x 2) [m; 1]: dq^- = H dtheta^-, leg 1 pivoting on its sole point s(c1).",
            [th, c1a, p],
            _th(Hv),
            notes=[ref, "At c1 = theta1 - gamma it equals pre_impact_map (same instantaneous centre)."],
        ),
        Kernel(
            "post_impact_basis_pivot",
            "H+(q) (6 x 2) [m; 1]: dq^+ = H+ w^+, leg 2 pivoting on its sole point s(c2); impact_jacobian_pivot H+ = 0.",
            [th, c2a, p],
            _th(Hpv),
            notes=[ref],
        ),
        Kernel(
            "impact_blocks_pivot",
            "Blocks [Mpre, A, B] [kg m^2] of the null-space impact, leg 1 turning about s(c1), leg 2 landing on s(c2).",
            [th, c1a, c2a, p],
            blocks_v,
            notes=["At c1 = theta1 - gamma, c2 = theta2 - gamma it equals impact_blocks_at."],
        ),
    ]

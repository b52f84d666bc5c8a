"""Exact-derivative kernels of the convex-foot model (derive/models/convex/), for its variational equations.

Only partial derivatives of small residuals are emitted; the runtime
(src/semifoot_gen/models/convex/jac.py) combines them by the chain rule and
solves the linear systems, so M^-1 and the impact's inverse are never formed
symbolically:

* stance: r = M(theta) ddtheta + b(theta, dtheta) (the equations of motion
  M ddtheta + b = [u_H, -u_H], in d'Alembert form: stance_rows) and the CoM
  velocity dX_g of the UVPDW law, at a given ddtheta; d ddtheta/dx = M^-1 ([1, -1] du_H/dx - dr/dx);
* heel-strike guard: the gradient of swing_point_clearance (the finite sole's
  clearance with the contacts s(c1), s(c2) as arguments, so the runtime
  chains the clamps);
* impact: the KKT residual R = [Mbar (dq+ - H dtheta-) + J_I^T lambda; J_I dq+]
  of eqs. (10)-(15) and lambda^T J_I H dtheta- (= -2 Delta E at the solution)
  at given (dq+, lambda); d(dq+, lambda)/dx = -[[Mbar, J_I^T], [J_I, 0]]^-1 dR/dx.

Partials in the state (and the contacts' sole parameters c1, c2) and in the
parameters p are separate kernels (``*_p``), and so is the energy change's
gradient, so that the Newton solver's exact Jacobian (state columns only)
compiles none of the parameter kernels.
"""

from __future__ import annotations

import sympy as sp

from derive.codegen import Arg, Kernel
from derive.models.convex import mechanics as C

STATE = [C.th1, C.th2, C.dth1, C.dth2]
DQP = sp.symbols("dqp0:6", real=True)
LAM = sp.symbols("lam0:4", real=True)
STANCE_ROWS = "rows [r0, r1, dX_g]: r = M(theta) ddtheta + C(theta, dtheta) dtheta + g(theta) [N m], dX_g [m/s]"


def stance_rows(pivot=None):
    """[r (2); dX_g] of a stance mode, r = M ddtheta + C dtheta + g in d'Alembert form (functions of theta).

    r = sum_k m_k J_k^T (J_k ddpsi + dJ_k/dt dpsi + g z) + I ddpsi over the point
    masses (J_k = d r_k/dpsi, world frame) equals lagrangian_terms' M ddtheta + bias
    (checked in _check_rows) and differentiates into smaller expressions.
    """
    P = C.landmarks(C.psi1, C.psi2, pivot)
    masses = [(C.mH, P["hip"]), (C.m, P["m1"]), (C.m, P["m2"])]
    r = C.I * C.DDTH
    Xg = 0
    for mk, pk in masses:
        w = C.to_world(pk)
        Jk = w.jacobian(C.PSI)
        r += mk * Jk.T * (Jk * C.DDTH + (Jk * C.DTH).jacobian(C.PSI) * C.DTH + sp.Matrix([0, C.g]))
        Xg += mk * w[0] / (C.mH + 2 * C.m)
    return r.col_join(sp.Matrix([Xg]).jacobian(C.PSI) * C.DTH)


def _check_rows(rows, pivot):
    """rows equal M ddtheta + bias and dX_g of lagrangian_terms at a fixed rational point (a wrong form fails derive)."""
    L = C.lagrangian_terms(pivot)
    ref = (L["M"] * C.DDTH + L["bias"]).col_join(sp.Matrix([L["dXg"]]))
    syms = sorted(rows.free_symbols | ref.free_symbols, key=str)
    at = {s: sp.Rational(k + 3, 7 * (k + 5)) * (-1) ** k for k, s in enumerate(syms)}
    for a, b in zip(rows, ref):
        assert abs(sp.N((a - b).subs(at), 30)) < 1e-25, "stance_rows differ from lagrangian_terms"


def _stance(pivot, sfx, args):
    """d[r; dX_g]/d[theta, dtheta] and d[r; dX_g]/d[p(, c1)] of one stance mode."""
    th, dth, ddth, p = args["th"], args["dth"], args["ddth"], args["p"]
    extra = [args["c1"]] if sfx else []
    rows = stance_rows(pivot)
    _check_rows(rows, pivot)
    rows = rows.subs(C.TO_TH)
    mode = "pivoting on s(c1)" if sfx else "rolling"
    cols = C.PARAMS + ([C.c1] if sfx else [])
    pcols = "[p (13)" + (", c1]" if sfx else "]")
    return [
        Kernel(
            "stance_jac" + sfx,
            f"d[r; dX_g]/d[theta1, theta2, dtheta1, dtheta2] (3 x 4), stance leg {mode}; {STANCE_ROWS}.",
            [th, dth, ddth] + extra + [p],
            rows.jacobian(STATE),
            notes=["ddtheta is an argument (the actual accelerations): the runtime solves M d ddtheta = [1, -1] du_H - dr."],
        ),
        Kernel(
            "stance_jac_p" + sfx,
            f"d[r; dX_g]/d{pcols} (3 x {len(cols)}), stance leg {mode}; {STANCE_ROWS}.",
            [th, dth, ddth] + extra + [p],
            rows.jacobian(cols),
            notes=["Parameter columns in the order of p" + ("; the last column is d/dc1 (the pivot's sole parameter)." if sfx else ".")],
        ),
    ]


def _impact_rows():
    """[R (10); lambda^T J_I dq-] of the heel-strike at given dq+ = DQP, lambda = LAM (leg 1 on s(c1), leg 2 landing on s(c2)).

    Delta E = -1/2 lambda^T J_I dq- at the solution (dq- - dq+ = Mbar^-1 J_I^T lambda and J_I dq+ = 0).
    """
    Mb = C.extended_mass_matrix()
    J = C.impact_jacobian(landing=C.c2)
    H = C._embedding(True, pivot=C.c1).subs(C.TO_TH)
    dqp, lam = sp.Matrix(DQP), sp.Matrix(LAM)
    dqm = H * C.DTH
    return (Mb * (dqp - dqm) + J.T * lam).col_join(J * dqp).col_join(lam.T * J * dqm)


def build(args):
    """The derivative kernels, given the Args of derive/models/convex/kernels.py (th, dth, ddth, p, c1)."""
    th, dth, p, c1a = args["th"], args["dth"], args["p"], args["c1"]
    c2a = Arg("c2", C.c2, "rad: sole parameter of the landing leg's contact point s(c2)")
    ks = _stance(None, "", args) + _stance(C.c1, "_pivot", args)
    clear = sp.Matrix([C.swing_point_clearance().subs(C.TO_TH)])
    guard_note = "The heel-strike guard is swing_point_clearance / (2 sin(theta_H / 2)) with c2 = clamp(theta2 - gamma, psi_heel, psi_toe)."
    ks.append(
        Kernel(
            "clearance_grad",
            "Gradient of swing_point_clearance [m/rad] w.r.t. [theta1, theta2, c1, c2] (4).",
            [th, c1a, c2a, p],
            clear.jacobian([C.th1, C.th2, C.c1, C.c2]).T,
            notes=[guard_note],
        )
    )
    ks.append(
        Kernel(
            "clearance_grad_p",
            "Gradient of swing_point_clearance [1 per unit of p] w.r.t. p (13), at fixed c1, c2.",
            [th, c1a, c2a, p],
            clear.jacobian(C.PARAMS).T,
            notes=[guard_note, "The parameter columns, for sensitivities only (the clamps' c1, c2 columns are in clearance_grad)."],
        )
    )
    dqp = Arg("dqp", list(DQP), "post-impact extended rates dq+ [m/s, rad/s]")
    lam = Arg("lam", list(LAM), "impulse lambda_I [N s]")
    rows = _impact_rows()
    residual = rows[:10, :]
    kkt = "R = [Mbar (dq+ - dq-) + J_I^T lambda; J_I dq+], dq- = H dtheta-"
    solve = "R = 0 at the impact; d(dq+, lambda)/dx = -[[Mbar, J_I^T], [J_I, 0]]^-1 dR/dx."
    pivots = "H = pre_impact_map_pivot (leg 1 turning about s(c1)), J_I = impact_jacobian_pivot (leg 2 landing on s(c2))."
    impact_args = [th, dth, c1a, c2a, dqp, lam, p]
    ks.append(
        Kernel(
            "impact_jac",
            f"dR/d[theta1, theta2, dtheta1, dtheta2, c1, c2] (10 x 6) of the heel-strike at fixed (dq+, lambda): {kkt}.",
            impact_args,
            residual.jacobian(STATE + [C.c1, C.c2]),
            notes=[pivots, solve],
        )
    )
    ks.append(
        Kernel(
            "impact_jac_p",
            f"dR/d p (13) (10 x 13) of the heel-strike at fixed (dq+, lambda): {kkt}.",
            impact_args,
            residual.jacobian(C.PARAMS),
            notes=[pivots, solve, "The parameter columns, for sensitivities only."],
        )
    )
    ks.append(
        Kernel(
            "impact_energy_grad",
            "d(lambda^T J_I dq-)/d[theta1, theta2, dtheta1, dtheta2, c1, c2, p (13)] (19) at fixed (dq+, lambda), dq- = H dtheta-.",
            impact_args,
            rows[10, :].jacobian(STATE + [C.c1, C.c2] + C.PARAMS).T,
            notes=[
                pivots,
                "Delta E = -1/2 lambda^T J_I dq-, so d Delta E/dx = -1/2 (this + (J_I dq-)^T d lambda/dx); energy sensitivities only.",
            ],
        )
    )
    return ks

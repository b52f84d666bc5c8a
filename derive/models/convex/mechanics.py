"""Compass biped with general convex feet: offset arcs, variable curvature, finite soles.

Masses and lengths as the compass model (derive/models/compass/): hip point
mass m_H, leg point masses m on the leg axis at a from the leg's lower end, leg
inertia I about that mass, leg length l.  The sole is that of
derive/models/convex/sole.py: s(psi) = l d + e f + int_0^psi rho(u)(cos u f - sin u d) du
with rho = rho0 + rho1 psi + rho2 psi^2, psi the leg's tilt from the ground
normal (psi = theta - gamma), for psi in [psi_heel, psi_toe].

Modes of the stance leg.  Its contact point is always s(clamp(psi1, psi_heel,
psi_toe)), psi1 = theta1 - gamma (the lowest point of a convex sole), so the
mode follows from the configuration:
* rolling (kernels without suffix), psi_heel <= psi1 <= psi_toe: the contact is
  the sole point s(psi1) and advances along the slope by the arc length
  int rho dpsi;
* pivot (suffix _pivot, extra argument c1): the leg turns about its body point
  s(c1) fixed on the ground: c1 = psi_toe for psi1 > psi_toe (the rolling
  contact reached the toe end), c1 = psi_heel for psi1 < psi_heel (after a
  landing on the heel end, until the sole comes down onto the ground at
  psi1 = psi_heel and rolls).  A pivot with psi1 on the inner side of c1 would
  push the sole into the ground, so the leg rolls there.
Switches at psi1 = c1 are continuous in angles and rates (both modes turn the
leg about the same instantaneous centre there): no reset; sole_guards gives
them.  A heel-strike lands leg 2 on s(c2), c2 = clamp(theta2 - gamma,
psi_heel, psi_toe): impact_blocks_pivot(th, c1, c2) covers every combination
and equals impact_blocks_at when both contacts lie on the soles; afterwards
leg 2 is the stance leg in the mode its tilt gives.

Origin of positions (both modes): the contact point the stance sole would
have when rolled to theta1 = 0 (for the compass: the contact point at
theta1 = 0, eq. 5), so the contact point lies at arc(psi1) - arc(-gamma)
along the slope.  Extended impact coordinates q = [x1, z1, theta1, x2, z2,
theta2]: (x_i, z_i) is the body-fixed point (l - rho0) d + e f of leg i, the
centre of curvature of the sole at psi = 0 (the arc centre of an offset arc;
the foot circle centre of the compass), so that M-bar, J_I, H, H+ equal the
compass ones for e = rho1 = rho2 = 0.
"""

from __future__ import annotations

import sympy as sp

from derive.models.convex.sole import arc, e, hip_height, hip_run, l, offset_arc_height, radius, rho0, rho1, rho2, sole_d, sole_f
from derive.mechanics import N_DIR, T_DIR, christoffel, contact_force, gamma, kinetic_energy, unit

th1, th2, dth1, dth2, ddth1, ddth2 = sp.symbols("th1 th2 dth1 dth2 ddth1 ddth2", real=True)
psi1, psi2 = sp.symbols("psi1 psi2", real=True)  # leg tilts from the ground normal
c1, c2 = sp.symbols("c1 c2", real=True)  # sole parameters of the contact points of legs 1 and 2
mH, m, a, g, I = sp.symbols("mH m a g I", real=True)
psi_heel, psi_toe = sp.symbols("psi_heel psi_toe", real=True)
alpha = sp.Symbol("alpha", real=True)

PARAMS = [mH, m, l, a, e, rho0, rho1, rho2, psi_heel, psi_toe, g, gamma, I]
PSI = sp.Matrix([psi1, psi2])
DTH = sp.Matrix([dth1, dth2])
DDTH = sp.Matrix([ddth1, ddth2])
TO_TH = {psi1: th1 - gamma, psi2: th2 - gamma}
b = l - a


# ---------------------------------------------------------------- geometry (slope frame)
# Slope coordinates (t along the slope downhill, n along its normal); a leg tilted by psi has
# d = (-sin psi, -cos psi) and f = (cos psi, -sin psi) there.
def _d(x):
    return sp.Matrix([-sp.sin(x), -sp.cos(x)])


def _f(x):
    return sp.Matrix([sp.cos(x), -sp.sin(x)])


def to_world(v):
    return v[0] * T_DIR + v[1] * N_DIR


def body_point(hip, tilt, bf, bd):
    """The point hip + bf f + bd d of a leg tilted by `tilt`."""
    return hip + bf * _f(tilt) + bd * _d(tilt)


def centre_offsets(x):
    """Body coordinates (f, d) of the centre of curvature of the sole at s(x)."""
    return sole_f(x) - radius(x) * sp.sin(x), sole_d(x) - radius(x) * sp.cos(x)


def landmarks(ps, pw, pivot=None, swing_at=None):
    """Slope-frame positions; stance leg tilted by ps, swing leg by pw.

    pivot None: the stance sole rolls (contact s(ps)); else the stance leg
    turns about its body point s(pivot).  swing_at: sole parameter of the
    swing foot point (default pw, the swing sole's lowest point).
    """
    if pivot is None:
        contact = sp.Matrix([arc(ps) - arc(-gamma), 0])
        hip = sp.Matrix([hip_run(ps) - arc(-gamma), hip_height(ps)])
        centre = contact + sp.Matrix([0, radius(ps)])
    else:
        contact = sp.Matrix([arc(pivot) - arc(-gamma), 0])
        hip = body_point(contact, ps, -sole_f(pivot), -sole_d(pivot))
        centre = body_point(hip, ps, *centre_offsets(pivot))
    sw = pw if swing_at is None else swing_at
    return dict(
        contact=contact,
        hip=hip,
        m1=hip + b * _d(ps),
        m2=hip + b * _d(pw),
        swing=body_point(hip, pw, sole_f(sw), sole_d(sw)),
        centre1=centre,
        centre2=body_point(hip, pw, *centre_offsets(sw)),
        ref1=body_point(hip, ps, e, l - rho0),
        ref2=body_point(hip, pw, e, l - rho0),
    )


def standing_height(x, tilt):
    """Height [m] of the hip over the ground when a leg tilted by `tilt` stands on its sole point s(x)."""
    return sole_f(x) * sp.sin(tilt) + sole_d(x) * sp.cos(tilt)


# ---------------------------------------------------------------- stance dynamics
def lagrangian_terms(pivot=None):
    """M, C dtheta, g, E, X_g, Z_g, dX_g/dt, contact force; functions of psi (d/dpsi = d/dtheta)."""
    P = landmarks(psi1, psi2, pivot)
    masses = [(mH, P["hip"]), (m, P["m1"]), (m, P["m2"])]
    T = kinetic_energy(masses, PSI, DTH) + I * (dth1**2 + dth2**2) / 2
    world = [(mi, to_world(r)) for mi, r in masses]
    V = g * sum(mi * r[1] for mi, r in world)
    M = sp.Matrix(2, 2, lambda i, j: sp.diff(T, DTH[i], DTH[j]))
    grav = sp.Matrix([sp.diff(V, q) for q in PSI])
    Xg = sum(mi * r[0] for mi, r in world) / (mH + 2 * m)
    Zg = sum(mi * r[1] for mi, r in world) / (mH + 2 * m)
    return dict(
        M=M,
        bias=christoffel(M, PSI, DTH) + grav,
        g=grav,
        E=(DTH.T * M * DTH)[0] / 2 + V,
        Xg=Xg,
        Zg=Zg,
        dXg=(sp.Matrix([Xg]).jacobian(PSI) * DTH)[0],
        F=contact_force(world, PSI, DTH, DDTH, g),
    )


def clamp_to_sole(x):
    return sp.Min(sp.Max(x, psi_heel), psi_toe)


def points_matrix(pivot=None):
    """Rows POINT_NAMES (world X, Z)."""
    P = landmarks(psi1, psi2, pivot, swing_at=clamp_to_sole(psi2))
    keys = ("contact", "hip", "m1", "m2", "swing", "centre1", "centre2", "ref1", "ref2")
    return sp.Matrix([list(to_world(P[k]).T) for k in keys])


def swing_clearance():
    """Height [m] of the swing sole's lowest point s(psi2) over the slope, the stance sole rolling.

    Hip height over the ground standing on s(x) at tilt x is
    h(x) = l cos x + e sin x + int_0^x rho(u) sin(x - u) du, so the clearance is
    h(psi1) - h(psi2) (psi_i = theta_i - gamma).  For an offset arc
    (rho1 = rho2 = 0), h = rho0 + L cos(x - delta) with L = sqrt((l - rho0)^2 + e^2),
    tan delta = e / (l - rho0), and
        clearance = -2 L sin((psi1 - psi2)/2) sin((psi1 + psi2)/2 - delta),
    zero for psi1 != psi2 only on psi1 + psi2 = 2 delta, i.e.
        theta1 + theta2 = 2 gamma + 2 delta,
    not theta1 + theta2 = 2 gamma: there the clearance is 2 e sin(theta1 - gamma),
    nonzero once e != 0.  With rho1 != 0 (or e != 0) h is not even and the
    guard has no closed form; with e = rho1 = 0 it stays theta1 + theta2 = 2 gamma.
    """
    return hip_height(psi1) - hip_height(psi2)


def swing_point_clearance():
    """Height [m] over the slope of the swing leg's sole point s(c2), the stance leg standing on s(c1)."""
    return standing_height(c1, psi1) - standing_height(c2, psi2)


def offset_arc_heel_strike():
    """theta at heel-strike of an offset arc, half inter-leg angle alpha: gamma + delta +- alpha.

    h(delta + alpha) - h(delta - alpha) = 2 sin(alpha) (e cos delta - (l - rho0) sin delta) = 0
    for tan delta = e / (l - rho0) (checked below).
    """
    L, delta = offset_arc_height()
    D = sp.Symbol("delta", real=True)
    h = lambda x: rho0 + (l - rho0) * sp.cos(x) + e * sp.sin(x)  # noqa: E731  (offset_arc_height checks it)
    resid = sp.expand(sp.expand_trig(h(D + alpha) - h(D - alpha))).subs({sp.sin(D): e / L, sp.cos(D): (l - rho0) / L})
    assert sp.simplify(resid) == 0
    return sp.Matrix([gamma + delta + alpha, gamma + delta - alpha])


# ---------------------------------------------------------------- heel-strike (extended coordinates)
x1, z1, x2, z2 = sp.symbols("x1 z1 x2 z2", real=True)
dx1, dz1, dx2, dz2 = sp.symbols("dx1 dz1 dx2 dz2", real=True)
Q = sp.Matrix([x1, z1, th1, x2, z2, th2])
DQ = sp.Matrix([dx1, dz1, dth1, dx2, dz2, dth2])


def _f_world(t):
    return sp.Matrix([sp.cos(t), -sp.sin(t)])


def _ext_body_point(xi, zi, ti, bf, bd):
    """World position of the body point bf f + bd d (from the hip) of a free leg with reference point (xi, zi)."""
    # reference point = hip + (l - rho0) d + e f, d = -unit(t) in the world frame
    return sp.Matrix([xi, zi]) + (bf - e) * _f_world(ti) - (bd - (l - rho0)) * unit(ti)


def _trig_tidy(ex):
    ex = sp.expand(ex)
    for t in (th1, th2):
        ex = ex.subs(sp.sin(t) ** 2, 1 - sp.cos(t) ** 2)
    return sp.expand(ex)


def extended_mass_matrix():
    """M-bar(q): each leg a free body carrying half the hip mass, inertia I about its mass point."""
    T = 0
    for xi, zi, ti, dti in ((x1, z1, th1, dth1), (x2, z2, th2, dth2)):
        for mass, depth in ((mH / 2, 0), (m, b)):
            v = _ext_body_point(xi, zi, ti, 0, depth).jacobian(Q) * DQ
            T += mass * (v.T * v)[0] / 2
        T += I * dti**2 / 2
    return sp.Matrix(6, 6, lambda i, j: _trig_tidy(sp.diff(T, DQ[i], DQ[j])))


def impact_jacobian(landing=None):
    """J_I(q): hips joined; leg 2's body point s(landing) at rest (landing None: s(theta2 - gamma), rolling)."""
    hip1 = _ext_body_point(x1, z1, th1, 0, 0)
    hip2 = _ext_body_point(x2, z2, th2, 0, 0)
    cp = c2 if landing is None else landing
    foot = _ext_body_point(x2, z2, th2, sole_f(cp), sole_d(cp))
    J = (hip1 - hip2).jacobian(Q).col_join(foot.jacobian(Q))
    return J if landing is not None else J.subs(c2, th2 - gamma)


def _embedding(stance_first, pivot=None):
    """dq/dtheta along a stance motion: leg 1 (stance_first) or leg 2 on the ground."""
    ps, pw = (psi1, psi2) if stance_first else (psi2, psi1)
    P = landmarks(ps, pw, pivot)
    r1, r2 = (to_world(P[k]) for k in (("ref1", "ref2") if stance_first else ("ref2", "ref1")))
    q = sp.Matrix([r1[0], r1[1], psi1 + gamma, r2[0], r2[1], psi2 + gamma])
    return q.jacobian(PSI)


def impact_blocks(Mbar, H, Hp):
    """[Mpre, A, B] = [H^T Mbar H, H+^T Mbar H+, H+^T Mbar H]; N = Mpre - B^T A^-1 B (as compass.impact_blocks)."""
    return [H.T * Mbar * H, Hp.T * Mbar * Hp, Hp.T * Mbar * H]


def level(ex):
    """ex on level ground with theta = psi: the blocks are rotation invariant, so blocks(theta, gamma) = level(psi)."""
    return ex.subs({th1: psi1, th2: psi2}).subs(gamma, 0)

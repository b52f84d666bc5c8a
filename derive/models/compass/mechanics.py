"""Compass-like biped with semicircular feet (Asano & Luo, Fig. 1) and its heel-strike.

Everything is derived from positions of point masses; nothing is copied from
the paper's printed matrices.  Conventions (docs/paper-notes.md): angles from the true
vertical, positive when the hip is ahead of the leg's lower end; theta1 is the
stance leg.  The ground is inclined by gamma (downhill towards +X); the stance
foot centre rolls along the slope without slip.
"""

from __future__ import annotations

import functools

import sympy as sp

th1, th2, dth1, dth2 = sp.symbols("th1 th2 dth1 dth2", real=True)
from derive.mechanics import N_DIR, T_DIR, christoffel, com, contact_force, gamma, kinetic_energy, unit, vel

mH, m, l, a, R, g, I = sp.symbols("mH m l a R g I", real=True)
alpha = sp.Symbol("alpha", real=True)
c_alpha = sp.Symbol("c_alpha", real=True)  # cos(alpha): the impact blocks depend on alpha only through it

TH = sp.Matrix([th1, th2])
DTH = sp.Matrix([dth1, dth2])
ddth1, ddth2 = sp.symbols("ddth1 ddth2", real=True)
DDTH = sp.Matrix([ddth1, ddth2])
PARAMS = [mH, m, l, a, R, g, gamma, I]
b = l - a
M_TOTAL = mH + 2 * m

def stance_points(t1, t2):
    """Foot centres, hip and the two leg masses; stance foot (leg of t1) rolling.

    Origin: the contact point when t1 = 0 (eq. 5).
    """
    c1 = R * t1 * T_DIR + R * N_DIR
    hip = c1 + (l - R) * unit(t1)
    m1 = c1 + (a - R) * unit(t1)
    m2 = hip - b * unit(t2)
    c2 = hip - (l - R) * unit(t2)
    return dict(c1=c1, hip=hip, m1=m1, m2=m2, c2=c2)


# ---------------------------------------------------------------- stance dynamics
def lagrangian_terms():
    """M(theta), C(theta, dtheta) dtheta, g(theta), E, X_g, dX_g for eq. (1)."""
    P = stance_points(th1, th2)
    masses = [(mH, P["hip"]), (m, P["m1"]), (m, P["m2"])]
    T = kinetic_energy(masses, TH, DTH)
    T += I * (dth1**2 + dth2**2) / 2
    V = g * sum(mi * p[1] for mi, p in masses)
    M = sp.Matrix(2, 2, lambda i, j: sp.diff(T, DTH[i], DTH[j]))
    M = M.applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
    C_dth = christoffel(M, TH, DTH)
    grav = sp.Matrix([sp.diff(V, q) for q in TH])
    C_dth = C_dth.applyfunc(sp.simplify)
    grav = grav.applyfunc(sp.simplify)
    E = (DTH.T * M * DTH)[0] / 2 + V
    Xg, Zg = com(masses)
    dXg = sp.Matrix([Xg]).jacobian(TH) * DTH
    F = contact_force(masses, TH, DTH, DDTH, g)
    return dict(M=M, C_dth=C_dth, g=grav, E=E, V=V, Xg=Xg, Zg=Zg, dXg=dXg[0], points=P, contact_force=F)


def swing_clearance():
    """Height of the swing foot circle's lowest point over the slope [m].

    The stance foot touches the slope line {x : n.x = 0}; the swing foot circle
    touches it when n.c2 = R.  Zero on theta1 + theta2 = 2 gamma (for R < l).
    """
    P = stance_points(th1, th2)
    return sp.simplify((N_DIR.T * P["c2"])[0] - R)


# ---------------------------------------------------------------- heel-strike
x1, z1, x2, z2 = sp.symbols("x1 z1 x2 z2", real=True)
dx1, dz1, dx2, dz2 = sp.symbols("dx1 dz1 dx2 dz2", real=True)
Q = sp.Matrix([x1, z1, th1, x2, z2, th2])  # eq. (9)
DQ = sp.Matrix([dx1, dz1, dth1, dx2, dz2, dth2])


def extended_mass_matrix():
    """M-bar(q) of eq. (10): each leg a free body carrying half the hip mass.

    I is each leg's moment of inertia about its mass point (0 for the compass
    model, the kneed model's leg inertia otherwise).
    """
    T = 0
    for xi, zi, ti, dxi, dzi, dti in ((x1, z1, th1, dx1, dz1, dth1), (x2, z2, th2, dx2, dz2, dth2)):
        c = sp.Matrix([xi, zi])
        for mass, s in ((mH / 2, l - R), (m, a - R)):
            v = vel(c + s * unit(ti), Q, DQ)
            T += mass * (v.T * v)[0] / 2
        T += I * dti**2 / 2
    return sp.Matrix(6, 6, lambda i, j: sp.simplify(sp.diff(T, DQ[i], DQ[j])))


def impact_jacobian():
    """J_I(q) of eqs. (22)-(28): hips joined, leg 2's foot rolls on the slope."""
    hip1 = sp.Matrix([x1, z1]) + (l - R) * unit(th1)
    hip2 = sp.Matrix([x2, z2]) + (l - R) * unit(th2)
    J_hip = (hip1 - hip2).jacobian(Q)
    # Rolling of the new stance foot: its centre moves R dtheta2 along the slope.
    J_roll = sp.Matrix([[0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0]]) - sp.Matrix(
        [[0, 0, 0, 0, 0, R * T_DIR[0]], [0, 0, 0, 0, 0, R * T_DIR[1]]]
    )
    return J_hip.col_join(J_roll)


def _embedding(stance_first: bool):
    """q(theta) for leg 1 (stance_first) or leg 2 rolling; H = dq/dtheta."""
    if stance_first:
        P = stance_points(th1, th2)
        c1, c2 = P["c1"], P["c2"]
    else:
        P = stance_points(th2, th1)
        c2, c1 = P["c1"], P["c2"]
    q = sp.Matrix([c1[0], c1[1], th1, c2[0], c2[1], th2])
    return q.jacobian(TH)


def pre_impact_map():
    """H(q) of eq. (17): dq^- = H dtheta^-, leg 1 rolling (theta-dependent)."""
    return _embedding(True).applyfunc(sp.simplify)


def post_impact_basis():
    """H+(q): dq^+ = H+ [dtheta1, dtheta2] with leg 2 rolling; J_I H+ = 0."""
    return _embedding(False).applyfunc(sp.simplify)


def impact_blocks(Mbar, H, Hp):
    """The three 2 x 2 blocks of the second (null-space) derivation of the impact.

    The post-impact velocity lies in range(H+) and the impulse J_I^T lambda is
    M-bar-orthogonal to it (H+^T J_I^T = 0, because J_I H+ = 0), so
    H+^T Mbar (dq+ - dq-) = 0:
        A w+ = B dtheta^-,  A = H+^T Mbar H+,  B = H+^T Mbar H,
    with w+ the extended angle rates (leg 1, leg 2) after impact.  The energy
    lost is 1/2 dtheta^T N dtheta with N = Mpre - B^T A^-1 B, Mpre = H^T Mbar H.
    Only a 2 x 2 inverse is needed, unlike X_I = J_I Mbar^-1 J_I^T (4 x 4).
    """
    Mpre = (H.T * Mbar * H).applyfunc(sp.expand)
    A = (Hp.T * Mbar * Hp).applyfunc(sp.expand)
    B = (Hp.T * Mbar * H).applyfunc(sp.expand)
    return Mpre, A, B


def nullspace_N(Mpre, A, B):
    """N = Mpre - B^T A^-1 B (unsimplified rational expression)."""
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    adj = sp.Matrix([[A[1, 1], -A[0, 1]], [-A[1, 0], A[0, 0]]])
    return Mpre - B.T * adj * B / det


LEVEL_IMPACT = {gamma: 0, th1: alpha, th2: -alpha}  # eq. (19) on level ground


BLOCK_DEGREE = 2  # the impact blocks are quadratic in cos(alpha) (checked by block_coefficients)


def block_coefficients(blocks):
    """The blocks [Mpre, A, B] (polynomials in c_alpha) as a 12 x (BLOCK_DEGREE + 1) coefficient matrix.

    Row 4 k + 2 i + j holds the coefficients of c_alpha^0, c_alpha^1, ... of
    blocks[k][i, j]; they depend on R and the other parameters only, so a sweep
    over alpha evaluates each entry by Horner's rule.  Raises if an entry is
    not such a polynomial or does not equal the sum of its terms.
    """
    rows = []
    for B in blocks:
        for e in B:
            poly = sp.Poly(e, c_alpha)
            if poly.degree() > BLOCK_DEGREE:
                raise AssertionError(f"impact block entry of degree {poly.degree()} in c_alpha: {e}")
            coeffs = [poly.coeff_monomial(c_alpha**d) for d in range(BLOCK_DEGREE + 1)]
            if sp.expand(sum(k * c_alpha**d for d, k in enumerate(coeffs)) - e) != 0:
                raise AssertionError(f"impact block entry is not the sum of its coefficients: {e}")
            rows.append(coeffs)
    return sp.Matrix(rows)


ONES = sp.Matrix([[1, -1], [-1, 1]])


def _in_cos_alpha(e):
    """e as a polynomial in cos(alpha) (sin^2 = 1 - cos^2): fewer operations in the kernel."""
    c = sp.cos(alpha)
    e = sp.expand(sp.expand_trig(e)).subs(sp.sin(alpha) ** 2, 1 - c**2)
    return sp.collect(sp.expand(e), c)


def closed_form(N, sub):
    """Scalar c with N.subs(sub) = c [[1, -1], [-1, 1]] (eqs. 33 and 39).

    Raises if N does not take that form after the substitution.
    """
    Ns = N.subs(sub)
    c = sp.factor(sp.cancel(Ns[0, 0]).subs(sp.sin(alpha) ** 2, 1 - sp.cos(alpha) ** 2))
    resid = (Ns - c * ONES).applyfunc(lambda e: sp.cancel(sp.expand(e)))
    if resid != sp.zeros(2, 2):
        raise AssertionError(f"N{sub} is not a multiple of [[1,-1],[-1,1]]: residual {resid}")
    return c


# ---------------------------------------------------------------- derivatives
XP = [th1, th2, dth1, dth2] + PARAMS  # the columns of every derivative kernel: [theta, dtheta, p]
w1p, w2p = sp.symbols("w1p w2p", real=True)
WP = sp.Matrix([w1p, w2p])  # post-impact extended rates (leg 1, leg 2), held fixed in the partials


def eom_jacobian(L):
    """d r / d[theta, dtheta, p] of the residual r = M(theta) ddtheta + C dtheta + g of eq. (1), ddtheta held fixed.

    With M ddtheta = S u - C dtheta - g this gives the flow's derivative by one
    solve: d ddtheta = M^-1 (S du - dr) (the runtime's chain rule).
    """
    r = L["M"] * DDTH + L["C_dth"] + L["g"]
    return r.jacobian(XP)


@functools.lru_cache(maxsize=None)
def general_impact_blocks():
    """[Mpre, A, B] of the null-space impact at any leg angles: A w+ = B dtheta^-, simplified (smaller kernels)."""
    blocks = impact_blocks(extended_mass_matrix(), pre_impact_map(), post_impact_basis())
    return tuple(X.applyfunc(lambda e: sp.trigsimp(sp.simplify(e))) for X in blocks)


def heel_strike_partials():
    """Partial derivatives of the heel-strike residual and energy change at fixed (w+, dtheta^-).

    r = A(theta) w+ - B(theta) dtheta^- = 0 defines w+; dw+/d[theta, p] = -A^-1 dr/d[theta, p]
    and dw+/d dtheta^- = A^-1 B.  The energy change Delta E = 1/2 w+^T A w+ - 1/2 dtheta^T Mpre dtheta
    has the total derivative (A dw+ = -dr substituted) of
    Phi = -1/2 w+^T A w+ + w+^T B dtheta - 1/2 dtheta^T Mpre dtheta at fixed w+, dtheta.
    Columns [theta, p]; kernels() emits the theta and the p columns of r as two kernels, so the
    Newton solver's exact Jacobian (state columns only) compiles no parameter kernel.
    """
    Mpre, A, B = general_impact_blocks()
    cols = [th1, th2] + PARAMS
    r = A * WP - B * DTH
    phi = (-(WP.T * A * WP)[0] / 2 + (WP.T * B * DTH)[0] - (DTH.T * Mpre * DTH)[0] / 2)
    return r.jacobian(cols), sp.Matrix([phi]).jacobian(cols).T

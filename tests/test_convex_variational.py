"""Exact derivatives of the convex-foot model (models/_convex_jac.py) against central differences.

Every Jacobian of ``MODEL.wide_variational`` (flow_jac_wide, jump_jac_wide,
section_jac_wide) is compared with central differences of the model's plain functions (rhs, guard,
reset, to_full, to_section, run as Python with numpy arrays) in the state, the
engine vector p (the model's parameters, then the impact parameters) and the
controller vector c, at random states of every mode and every event kind, for
several foot shapes and the passive, UVPDW and constant-torque controllers.
A derivative passes when it agrees to 1e-7 (relative; entries near zero
against 1e-2 of the row's scale) with the differences at one of the steps
1e-5, 1e-6 (relative to the variable's magnitude); a wrong derivative fails at
both (test_checker_rejects).  The state-only variants (``MODEL.variational``,
what Newton uses) are compared in the state columns with the same differences
and with the wide ones (to round-off); what they do not compute is NaN.
"""

from __future__ import annotations

import zlib

import numba as nb
import numpy as np
import pytest

from semifoot_gen.models.convex.kernels import K as K
from semifoot_gen.models.convex.params import ConvexFootParams
from semifoot_gen.hybrid import layout as L
from semifoot_gen.models.convex import model as CV
from semifoot_gen.models.registry import model_named

MODEL = model_named("convex")
RHS, GUARD, _, RESET, TO_FULL, TO_SECTION, _ = MODEL.flow
FLOW_JAC, JUMP_JAC, SECTION_JAC = MODEL.wide_variational
FLOW_JAC_S, JUMP_JAC_S, SECTION_JAC_S = MODEL.variational
N = MODEL.n_state
STEPS = (1e-5, 1e-6)
RTOL = 1e-7
MIN_ALPHA = 0.05

SHAPES = {
    "paper": ConvexFootParams(rho0=0.3, gamma=0.02, I=0.05),
    "offset_arc": ConvexFootParams(e=0.03, rho0=0.4, m=4.0),
    "finite_curved": ConvexFootParams(e=-0.02, rho0=0.25, rho1=0.05, rho2=0.2, psi_heel=-0.15, psi_toe=0.12,
                                      gamma=0.01, I=0.02),
    "finite_offset": ConvexFootParams(m_H=8.0, e=0.01, rho0=0.6, rho1=-0.1, psi_heel=-0.2, psi_toe=0.3, gamma=-0.01),
}
FINITE = ("finite_curved", "finite_offset")
CONTROLLERS = {
    "passive": np.array([L.KIND_PASSIVE, 0.0, 0.0, MIN_ALPHA]),
    "uvpdw": np.array([L.KIND_UVPDW, 20.0 * 9.81 * np.tan(0.02), 1e-3, MIN_ALPHA]),
    "torque": np.array([L.KIND_TORQUE, 1.7, 0.0, MIN_ALPHA]),
}


def engine_vector(par):
    """p with an impact half that differs from the model's half (so the two halves' columns are told apart)."""
    imp = par.replace(m_H=par.m_H * 1.1, a=par.a * 0.95, gamma=par.gamma + 0.004, I=par.I + 0.01)
    return MODEL.engine_vector(par, imp)


# ---------------------------------------------------------------- the checker
def central(fun, v0, skip=()):
    """Central differences of fun at v0 for each step of STEPS: list of (m x len(v0)) matrices."""
    out = []
    for h in STEPS:
        cols = []
        for j in range(v0.size):
            if j in skip:
                cols.append(np.zeros_like(fun(v0)))
                continue
            dv = np.zeros_like(v0)
            dv[j] = h * max(1.0, abs(v0[j]))
            cols.append((fun(v0 + dv) - fun(v0 - dv)) / (2.0 * dv[j]))
        out.append(np.array(cols).T)
    return out


def assert_jac(J, fds, what):
    scale = 1e-2 * np.maximum(1.0, np.abs(J).max(axis=1, keepdims=True))
    denom = np.maximum(np.abs(J), scale)
    err = np.min([np.abs(J - fd) / denom for fd in fds], axis=0)
    i, j = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() < RTOL, f"{what}: entry ({i}, {j}) = {J[i, j]!r}, differences {[fd[i, j] for fd in fds]}, rel. error {err.max():.2e}"


def assert_state_only(Js, J, fds, n, what):
    """The state-only variant's Js: the first n columns of J to round-off, and of the differences fds."""
    np.testing.assert_allclose(Js, J[:, :n], rtol=1e-12, atol=1e-12 * max(1.0, np.abs(J).max()), err_msg=what)
    assert_jac(Js, [fd[:, :n] for fd in fds], what + " (state-only)")


def split(v, n_p):
    return v[:-n_p - 4], v[-n_p - 4 : -4], v[-4:]


def skip_c(n_first, n_p):
    """Columns whose differences are not taken: the controller kind (a code; its column must be 0)."""
    return (n_first + n_p + L.C_KIND,)


# ---------------------------------------------------------------- states
def random_state(par, mode, rng):
    gam, lo, hi = par.gamma, par.psi_heel, par.psi_toe
    if mode == CV.ROLLING:
        psi1 = rng.uniform(max(lo, -0.45) + 0.01, min(hi, 0.45) - 0.01)
    elif mode == CV.TOE:
        psi1 = hi + rng.uniform(0.02, 0.2)
    else:
        psi1 = lo - rng.uniform(0.02, 0.2)
    w1 = rng.uniform(-1.5, 1.5)
    return np.array([gam + psi1, gam + rng.uniform(-0.6, 0.6), w1, w1 + rng.choice([-1, 1]) * rng.uniform(0.3, 1.5)])


def event_of(mode, y, p, c):
    """The reset's branch at y: 'switch', 'armed' or 'strike', with the margin to the other branches."""
    sw, sg = CV.switch_gap(mode, y, p), CV.strike_gap(mode, y, p, c)
    if sw < sg:
        return "switch", sg - sw
    if sg < -CV.BELOW_TOL:
        return "armed", min(sw - sg, -sg)
    armed = y[0] - y[1] > 2 * c[L.C_MIN_ALPHA] + 1e-3
    return ("strike" if armed else "unarmed"), min(sw - sg, sg + CV.BELOW_TOL)


def onto_gap(mode, y, p, c, target):
    """y with theta2 moved (armed: theta_H > 2 min_alpha) so that the heel-strike component equals target, or None."""
    if c[L.C_MIN_ALPHA] < 0:
        grid = y[0] + np.linspace(-1.0, 1.0, 400)
    else:
        grid = y[0] - np.linspace(2 * c[L.C_MIN_ALPHA] + 0.01, 1.0, 200)
    z = y.copy()

    def gap(th2):
        z[1] = th2
        return CV.strike_gap(mode, z, p, c) - target

    vals = [gap(t) for t in grid]
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if fa * fb < 0:
            for _ in range(60):
                m = 0.5 * (a + b)
                if gap(m) * fa > 0:
                    a, fa = m, gap(m)
                else:
                    b = m
            gap(0.5 * (a + b))
            return z
    return None


def armed_c(mode, ctrl):
    """The controller vector; in the heel-pivot mode armed everywhere (min_alpha = -1): its stance leg, tilted
    back, meets the guard only with the swing leg ahead, so that the impact derivative is tested there too."""
    c = CONTROLLERS[ctrl].copy()
    if mode == CV.HEEL:
        c[L.C_MIN_ALPHA] = -1.0
    return c


def states(par, mode, kind, count, seed, c):
    """count random states of a mode at which the mode's event would be `kind` (with a margin); strike and
    armed states near the heel-strike guard (reduced clearance 2e-3 ... 1e-2 m above or below)."""
    rng = np.random.default_rng(seed)
    p = engine_vector(par)
    found = []
    for _ in range(400):
        y = random_state(par, mode, rng)
        if kind in ("strike", "armed"):
            y = onto_gap(mode, y, p, c, rng.uniform(2e-3, 1e-2) * (1 if kind == "strike" else -1))
            if y is None:
                continue
        k, margin = event_of(mode, y, p, c)
        if k == kind and margin > 1e-3:
            found.append(y)
            if len(found) == count:
                return found
    raise AssertionError(f"no {kind} state in mode {mode} in 400 draws: the generator or the model's gaps are broken")


MODES = [(s, m) for s in SHAPES for m in (CV.ROLLING, CV.TOE, CV.HEEL) if m == CV.ROLLING or s in FINITE]
MODE_IDS = [f"{s}-{('rolling', 'toe', 'heel')[m]}" for s, m in MODES]
FINITE_MODES = [(s, m) for s, m in MODES if s in FINITE]


# ---------------------------------------------------------------- flow
@pytest.mark.parametrize("ctrl", sorted(CONTROLLERS))
@pytest.mark.parametrize("shape,mode", MODES, ids=MODE_IDS)
def test_flow_jac(shape, mode, ctrl):
    par = SHAPES[shape]
    p, c = engine_vector(par), CONTROLLERS[ctrl]
    rng = np.random.default_rng(zlib.crc32(f"{shape}{mode}{ctrl}".encode()))
    for _ in range(3):
        y = random_state(par, mode, rng)

        def f(v):
            dy = np.empty(N)
            assert RHS(mode, 0.0, *split(v, p.size), dy) == 0
            return dy

        v0 = np.concatenate([y, p, c])
        F = np.empty(N * (v0.size + 1))
        assert FLOW_JAC(mode, 0.0, y, p, c, F) == 0
        assert np.array_equal(F[:N], f(v0))
        J = F[N:].reshape(N, v0.size)
        fds = central(f, v0, skip_c(N, p.size))
        assert_jac(J, fds, f"flow_jac {shape} mode {mode} {ctrl} y={y}")
        assert np.all(J[:, N + p.size + L.C_KIND] == 0.0)
        Fn = np.empty(N * (N + 1))
        assert FLOW_JAC(mode, 0.0, y, p, c, Fn) == 0
        assert np.array_equal(Fn[:N], F[:N]) and np.array_equal(Fn[N:].reshape(N, N), J[:, :N])
        Fs, Fsw = np.empty(N * (N + 1)), np.empty(N * (v0.size + 1))
        assert FLOW_JAC_S(mode, 0.0, y, p, c, Fs) == 0 and FLOW_JAC_S(mode, 0.0, y, p, c, Fsw) == 0
        assert np.array_equal(Fs[:N], F[:N]) and np.all(np.isnan(Fsw[N:]))  # given parameter columns: all NaN
        assert_state_only(Fs[N:].reshape(N, N), J, fds, N, f"flow_jac {shape} mode {mode} {ctrl} y={y}")


def test_flow_jac_singular():
    """The UVPDW singularity is the rhs abort code."""
    par = SHAPES["paper"]
    y = np.array([0.1, -0.1, 0.5, 0.5])
    for fjac in (FLOW_JAC, FLOW_JAC_S):
        assert fjac(CV.ROLLING, 0.0, y, engine_vector(par), CONTROLLERS["uvpdw"], np.empty(20)) == L.ABORT_SINGULAR


# ---------------------------------------------------------------- events
def reset_fun(mode, n_p, expect):
    def f(v):
        y, p, c = split(v, n_p)
        y_new, aux = np.empty(N), np.zeros(MODEL.n_aux)
        code = RESET(mode, 0.0, y, p, c, y_new, aux)
        assert (code, aux[5]) == expect, "a difference step crossed into another branch of the reset"
        return np.append(y_new, aux[0])

    return f


def guard_fun(mode, n_p):
    return lambda v: np.array([GUARD(mode, 0.0, *split(v, n_p))])


def check_jump(mode, y, p, c, what):
    v0 = np.concatenate([y, p, c])
    w = v0.size
    G, D = np.empty(w), np.empty((N + 1) * w)
    assert JUMP_JAC(mode, 0.0, y, p, c, G, D) == 0
    D = D.reshape(N + 1, w)
    y_new, aux = np.empty(N), np.zeros(MODEL.n_aux)
    expect = (RESET(mode, 0.0, y, p, c, y_new, aux), aux[5])
    skip = skip_c(N, p.size)
    fds = central(reset_fun(mode, p.size, expect), v0, skip)
    assert_jac(D, fds, f"jump_jac D {what} y={y}")
    Gn, Dn = np.empty(N), np.empty((N + 1) * N)
    assert JUMP_JAC(mode, 0.0, y, p, c, Gn, Dn) == 0
    assert np.array_equal(Dn.reshape(N + 1, N), D[:, :N]) and np.array_equal(Gn, G[:N])
    Gs, Ds = np.empty(N), np.empty((N + 1) * N)
    assert JUMP_JAC_S(mode, 0.0, y, p, c, Gs, Ds) == 0
    Ds = Ds.reshape(N + 1, N)
    assert np.all(np.isnan(Ds[N]))  # the energy change's row: not computed by the state-only variant
    assert_state_only(Ds[:N], D[:N], [fd[:N] for fd in fds], N, f"jump_jac D {what} y={y}")
    np.testing.assert_allclose(Gs, G[:N], rtol=1e-12, atol=1e-12 * max(1.0, np.abs(G).max()))
    return G, v0


@pytest.mark.parametrize("ctrl", sorted(CONTROLLERS))
@pytest.mark.parametrize("shape,mode", MODES, ids=MODE_IDS)
def test_jump_jac_heel_strike(shape, mode, ctrl):
    par = SHAPES[shape]
    p, c = engine_vector(par), armed_c(mode, ctrl)
    for y in states(par, mode, "strike", 3, 11 + mode, c):
        G, v0 = check_jump(mode, y, p, c, f"heel-strike {shape} mode {mode}")
        assert_jac(G[None, :], central(guard_fun(mode, p.size), v0, skip_c(N, p.size)), f"jump_jac G {shape} y={y}")


@pytest.mark.parametrize("shape,mode", FINITE_MODES, ids=[f"{s}-{m}" for s, m in FINITE_MODES])
def test_jump_jac_switch(shape, mode):
    """Sole-end switches (finite soles): G of the active sole-end component, D the identity."""
    par = SHAPES[shape]
    p, c = engine_vector(par), CONTROLLERS["uvpdw"]
    for y in states(par, mode, "switch", 3, 5 + mode, c):
        G, v0 = check_jump(mode, y, p, c, f"switch {shape} mode {mode}")
        assert_jac(G[None, :], central(guard_fun(mode, p.size), v0, skip_c(N, p.size)), f"switch G {shape} y={y}")


@pytest.mark.parametrize("shape,mode", MODES, ids=MODE_IDS)
def test_jump_jac_guard_armed(shape, mode):
    """The guard jumped below zero at arming: G = 0 (the event time does not move), D the identity."""
    par = SHAPES[shape]
    p, c = engine_vector(par), armed_c(mode, "passive")
    for y in states(par, mode, "armed", 2, 3 + mode, c):
        G, _ = check_jump(mode, y, p, c, f"armed {shape} mode {mode}")
        assert np.all(G == 0.0)


@pytest.mark.parametrize("shape", ["paper", "offset_arc"])
def test_jump_jac_unarmed(shape):
    """Not armed (theta_H <= 2 min_alpha), the heel-strike component is the constant 1: G = 0; the reset (the
    impact, which reset computes there though no event reaches it) still differentiated.  (Unbounded soles:
    a finite sole's switch component is below 1 there.)"""
    par = SHAPES[shape]
    p, c = engine_vector(par), CONTROLLERS["uvpdw"]
    for y in states(par, CV.ROLLING, "unarmed", 2, 4, c):
        G, v0 = check_jump(CV.ROLLING, y, p, c, f"unarmed {shape}")
        assert np.all(G == 0.0)


@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_jump_jac_entry(shape):
    par = SHAPES[shape]
    p, c = engine_vector(par), CONTROLLERS["torque"]
    y = random_state(par, CV.ROLLING, np.random.default_rng(1))
    check_jump(L.ENTRY, y, p, c, f"entry {shape}")


# ---------------------------------------------------------------- section
@pytest.mark.parametrize("alpha", [0.1, 0.22, 0.3])
@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_section_jac(shape, alpha):
    """to_full (theta2 from the guard, implicit) and to_section, in the section point and p."""
    par = SHAPES[shape]
    p = engine_vector(par)
    th = MODEL.capability("strike_configuration")(par, alpha)
    x = np.array([th[1], 1.1, 0.4])
    y = MODEL.full_state(x, p)
    assert np.all(np.isfinite(y))
    d = x.size
    F, S = np.empty(N * (d + p.size)), np.empty(d * (N + p.size))
    assert SECTION_JAC(x, y, p, F, S) == 0
    F, S = F.reshape(N, d + p.size), S.reshape(d, N + p.size)

    def full(v):
        out = np.empty(N)
        assert TO_FULL(v[:d], v[d:], out) == 0
        return out

    def section(v):
        out = np.empty(d)
        assert TO_SECTION(v[:N], v[N:], out) == 0
        return out

    fdf, fds = central(full, np.concatenate([x, p])), central(section, np.concatenate([y, p]))
    assert_jac(F, fdf, f"section_jac F {shape} alpha={alpha}")
    assert_jac(S, fds, f"section_jac S {shape}")
    Fs, Ss = np.empty(N * (d + p.size)), np.empty(d * (N + p.size))  # the engine passes the wide size either way
    assert SECTION_JAC_S(x, y, p, Fs, Ss) == 0
    Fs, Ss = Fs.reshape(N, d + p.size), Ss.reshape(d, N + p.size)
    assert np.all(np.isnan(Fs[:, d:])) and np.all(np.isnan(Ss[:, N:]))
    assert_state_only(Fs[:, :d], F, fdf, d, f"section_jac F {shape} alpha={alpha}")
    assert_state_only(Ss[:, :N], S, fds, N, f"section_jac S {shape}")


def test_section_jac_degenerate():
    """theta1 = theta2 (theta_H = 0, where to_full's solve_theta2 lands for theta1 = gamma + delta): no derivative, code 1."""
    par = SHAPES["offset_arc"]
    p = engine_vector(par)
    x = np.array([par.gamma + np.arctan2(par.e, par.l - par.rho0), 1.0, 0.5])
    y = MODEL.full_state(x, p)
    F, S = np.empty(N * (3 + p.size)), np.empty(3 * (N + p.size))
    for sjac in (SECTION_JAC, SECTION_JAC_S):
        assert sjac(x, y, p, F, S) == 1
    assert nb.njit(cache=True)(MODEL.wide_variational.section_jac)(x, y, p, F, S) == 1


# ---------------------------------------------------------------- the checker can fail; the cfuncs compile
def test_checker_rejects():
    """A derivative off by 1e-5 (relative) in one entry fails at every step."""
    par = SHAPES["finite_curved"]
    p, c = engine_vector(par), CONTROLLERS["uvpdw"]
    y = random_state(par, CV.ROLLING, np.random.default_rng(7))
    v0 = np.concatenate([y, p, c])
    F = np.empty(N * (v0.size + 1))
    FLOW_JAC(CV.ROLLING, 0.0, y, p, c, F)
    J = F[N:].reshape(N, v0.size)

    def f(v):
        dy = np.empty(N)
        RHS(CV.ROLLING, 0.0, *split(v, p.size), dy)
        return dy

    fds = central(f, v0, skip_c(N, p.size))
    assert_jac(J, fds, "unperturbed")
    for col in (0, N + K.N_PARAMS + K.P_L):  # theta1, and the impact half's l (a zero column of the flow)
        bad = J.copy()
        bad[2, col] = bad[2, col] * (1 + 1e-5) if bad[2, col] != 0.0 else 1e-5 * np.abs(J[2]).max()
        with pytest.raises(AssertionError):
            assert_jac(bad, fds, "perturbed")


@nb.njit
def _call5(f, a, b, c, d, e):
    return f(a, b, c, d, e)


@nb.njit
def _call6(f, a, b, c, d, e, g):
    return f(a, b, c, d, e, g)


@nb.njit
def _call7(f, a, b, c, d, e, g, h):
    return f(a, b, c, d, e, g, h)


def test_jac_funcs_compile():
    """The three cfuncs of each variant compile with the signatures of hybrid/layout.py (the reference: layout's
    FLOW_JAC_SIG, JUMP_JAC_SIG, SECTION_JAC_SIG), and, called through those signatures from compiled code as the
    engine calls them, return the numbers of the plain functions they were compiled from."""
    par = SHAPES["finite_curved"]
    p, c = engine_vector(par), armed_c(CV.ROLLING, "uvpdw")
    y = random_state(par, CV.ROLLING, np.random.default_rng(7))
    ys = states(par, CV.ROLLING, "strike", 1, 2, c)[0]
    x = np.array([MODEL.capability("strike_configuration")(par, 0.22)[1], 1.1, 0.4])
    yx = MODEL.full_state(x, p)
    nw = N + p.size + c.size
    sigs = (L.FLOW_JAC_SIG, L.JUMP_JAC_SIG, L.SECTION_JAC_SIG)
    for cfuncs, plain in ((MODEL.jac_funcs, MODEL.variational), (MODEL.wide_jac_funcs, MODEL.wide_variational)):
        assert len(cfuncs) == 3
        for f, sig in zip(cfuncs, sigs):
            assert f._sig == sig, (f._sig, sig)
        calls = ((_call6, (CV.ROLLING, 0.0, y, p, c), (N * (nw + 1),)),
                 (_call7, (CV.ROLLING, 0.0, ys, p, c), (nw, (N + 1) * nw)),
                 (_call5, (x, yx, p), (N * (3 + p.size), 3 * (N + p.size))))
        for f, pf, (via, args, sizes) in zip(cfuncs, plain, calls):
            got, want = [np.full(k, np.nan) for k in sizes], [np.full(k, np.nan) for k in sizes]
            assert via(f, *args, *got) == pf(*args, *want) == 0
            for u, v in zip(got, want):
                np.testing.assert_array_equal(u, v)


@pytest.mark.parametrize("wide", [False, True], ids=["state_only", "wide"])
def test_compiled_equals_plain(wide):
    """The functions compiled by numba (as the cfuncs are) give the plain functions' numbers."""
    plain = MODEL.wide_variational if wide else MODEL.variational
    flow_jac, jump_jac, section_jac = plain
    fj, jj, sj = (nb.njit(cache=True)(f) for f in plain)
    par = SHAPES["finite_curved"]
    p, c = engine_vector(par), CONTROLLERS["uvpdw"]
    for mode in (CV.ROLLING, CV.TOE, CV.HEEL):
        y = random_state(par, mode, np.random.default_rng(mode))
        for w in (N, N + p.size + c.size):
            a, b = np.empty(N * (w + 1)), np.empty(N * (w + 1))
            assert fj(mode, 0.0, y, p, c, a) == flow_jac(mode, 0.0, y, p, c, b) == 0
            assert np.allclose(a, b, rtol=1e-13, atol=1e-13, equal_nan=True)
        for kind in ("strike", "switch"):
            y = states(par, mode, kind, 1, 2, armed_c(mode, "uvpdw"))[0]
            w = N + p.size + c.size
            out = [(np.empty(w), np.empty((N + 1) * w)) for _ in range(2)]
            assert jj(mode, 0.0, y, p, armed_c(mode, "uvpdw"), *out[0]) == jump_jac(mode, 0.0, y, p, armed_c(mode, "uvpdw"), *out[1]) == 0
            assert all(np.allclose(u, v, rtol=1e-13, atol=1e-13, equal_nan=True) for u, v in zip(*out))
    x = np.array([MODEL.capability("strike_configuration")(par, 0.22)[1], 1.1, 0.4])
    y = MODEL.full_state(x, p)
    out = [(np.empty(N * (3 + p.size)), np.empty(3 * (N + p.size))) for _ in range(2)]
    assert sj(x, y, p, *out[0]) == section_jac(x, y, p, *out[1]) == 0
    assert all(np.allclose(u, v, rtol=1e-13, atol=1e-13, equal_nan=True) for u, v in zip(*out))

"""Exact derivatives of the kneed model (models/_kneed_jac.py) against differences of its plain functions.

The references are the model's own rhs, guard, reset, to_full and to_section
(the functions the engine runs), differenced in every column of [y or x, p, c]:
Richardson-extrapolated central differences (h = 1e-3 and 5e-4, error O(h^4))
must agree to 1e-8 of each row's size, and a plain central difference at
h = 1e-6 to 1e-7.  Random parameter points (the impact half of p from a
different parameter set, so the two halves cannot be confused), random states
of both modes and the three controllers.  Of the controller vector only
C_GAIN is differentiable; every other column must be exactly 0.  The wide
functions (``wide_variational``) are checked in every column, the state-only
ones (``variational``, what Newton uses) in the state columns, which equal the
wide ones' to round-off; what they do not compute is NaN.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import pytest

from semifoot_gen import KneedParams
from semifoot_gen.models.kneed.kernels import K as K
from semifoot_gen.analysis.engine import prepare
from semifoot_gen.controllers import UVPDW, ConstantTorque, Passive
from semifoot_gen.hybrid import layout as L
from semifoot_gen.models.kneed import model as KM

MODEL = KM.MODEL
F = MODEL.flow
RHS, GUARD, RESET, TO_FULL, TO_SECTION = F.rhs, F.guard, F.reset, F.to_full, F.to_section
FLOW_JAC, JUMP_JAC, SECTION_JAC = MODEL.wide_variational
FLOW_JAC_S, JUMP_JAC_S, SECTION_JAC_S = MODEL.variational
N, NP = MODEL.n_state, K.N_PARAMS
FREE, LOCKED = KM.FREE, KM.LOCKED
TH1, TH2, TH3, W1, W2, W3 = KM.TH1, KM.TH2, KM.TH3, KM.W1, KM.W2, KM.W3
CONTROLLERS = ("passive", "uvpdw", "torque")


# ------------------------------------------------------------------ references
def _diff(f, v, cols, h):
    out = []
    for j in cols:
        hj = h * max(1.0, abs(v[j]))
        vp, vm = v.copy(), v.copy()
        vp[j] += hj
        vm[j] -= hj
        out.append((f(vp) - f(vm)) / (2.0 * hj))
    return np.array(out).T


def assert_derivative(exact, f, v, zero=()):
    """exact (rows x len(v)) == d f/d v; the columns ``zero`` (switches, thresholds) must be exactly 0."""
    cols = [j for j in range(v.size) if j not in zero]
    e = exact[:, cols]
    scale = np.maximum(1.0, np.abs(e).max(axis=1, keepdims=True))
    d1, d2 = _diff(f, v, cols, 1e-3), _diff(f, v, cols, 5e-4)
    rich = (4.0 * d2 - d1) / 3.0
    err = np.abs(rich - e) / scale
    i, j = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() < 1e-8, f"row {i}, column {cols[j]}: exact {e[i, j]!r}, Richardson {rich[i, j]!r}"
    fine = _diff(f, v, cols, 1e-6)
    assert np.max(np.abs(fine - e) / scale) < 1e-7
    assert np.all(exact[:, list(zero)] == 0.0)


def assert_state_only(exact_s, exact, f, v, n):
    """The state-only variant's matrix (state columns): equal to exact[:, :n] to round-off, and d f/d v[:n]."""
    np.testing.assert_allclose(exact_s, exact[:, :n], rtol=1e-12, atol=1e-12 * max(1.0, np.abs(exact).max()))
    assert_derivative(exact_s, lambda u: f(np.concatenate([u, v[n:]])), v[:n])


def test_the_reference_catches_a_small_error():
    f = lambda v: np.array([np.sin(v[0]) * v[1], v[1] ** 3])  # noqa: E731
    v = np.array([0.3, 1.2])
    exact = np.array([[np.cos(0.3) * 1.2, np.sin(0.3)], [0.0, 3 * 1.44]])
    assert_derivative(exact, f, v)
    exact[0, 1] *= 1.0 + 1e-6
    with pytest.raises(AssertionError):
        assert_derivative(exact, f, v)


# ------------------------------------------------------------------ sample points
def _params(rng, gamma):
    l2, l3 = rng.uniform(0.4, 0.6, 2)
    return KneedParams(m_H=rng.uniform(5, 15), m2=rng.uniform(2, 5), m3=rng.uniform(0.5, 2), l2=l2, l3=l3,
                       b2=rng.uniform(0.1, l2 - 0.05), b3=rng.uniform(0.1, l3 - 0.05), R=rng.uniform(0.05, 0.9 * l3),
                       g=rng.uniform(9, 10.5), gamma=gamma)


def engine(ctrl, seed):
    """(p, c) of a random parameter point: impact parameters from a second random point."""
    rng = np.random.default_rng(seed)
    gamma = {"passive": rng.uniform(0.01, 0.08), "uvpdw": 0.0, "torque": rng.uniform(-0.05, 0.05)}[ctrl]
    C = {"passive": Passive(), "uvpdw": UVPDW(phi=rng.uniform(0.01, 0.05)), "torque": ConstantTorque(rng.uniform(-2, 2))}[ctrl]
    eng = prepare(_params(rng, gamma), C, impact_params=_params(rng, gamma))
    return eng.p, eng.c, rng


def _zero_c(p, c):
    """Columns of [y, p, c] that are switches or thresholds."""
    return [N + p.size + i for i in range(c.size) if i != L.C_GAIN]


def _rates(rng, locked):
    while True:
        w = rng.normal(0.0, 1.0, 3)
        if locked:
            w[2] = w[1]
        if abs(w[0] - w[1]) > 0.3:  # away from the UVPDW singularity
            return w


def flow_state(rng, p, mode, straight):
    gam = p[K.P_GAMMA]
    th1, th2 = gam + rng.uniform(-0.35, 0.35, 2)
    th3 = th2 if straight else th2 + rng.uniform(0.0, 0.5)
    return np.concatenate([[th1, th2, th3], _rates(rng, straight)])


def _accepted(mode, y, p, c, spread=1e-2):
    """The reset accepts y and every state within ``spread`` in one coordinate (nothing flips inside the differences)."""
    yn, aux = np.empty(N), np.zeros(MODEL.n_aux)
    near = [y] + [y + s * spread * np.eye(N)[i] for i in range(N) for s in (-1.0, 1.0)]
    return all(RESET(mode, 0.0, u, p, c, yn, aux) >= 0 for u in near)


def jump_state(rng, p, c, mode, kind="event"):
    """A pre-event state of ``mode`` the reset accepts.

    FREE: at a knee-strike (kind "event": th3 ~ th2, knee extending), or the
    straight knee of a post-reset state (kind "instant": pushed into
    hyperextension, a zero-length phase; "straight": not pushed).
    LOCKED: straight swing knee near the heel-strike configuration (or anywhere, kind "any").
    """
    gam = p[K.P_GAMMA]
    dy = np.empty(N)
    for _ in range(5000):
        if mode == FREE:
            th1, th2 = gam + rng.uniform(-0.4, 0.4, 2)
            if kind == "event":
                th3 = th2 + rng.uniform(-1e-3, 1e-3)
                w = _rates(rng, False)
                w[2] = w[1] - rng.uniform(0.5, 2.0)
            else:
                th3, w = th2, _rates(rng, True)
        else:
            a = rng.uniform(0.1, 0.35) if kind != "any" else rng.uniform(-0.3, 0.3)
            th1, th2 = gam + a, gam - a + (0.0 if kind != "any" else rng.uniform(-0.2, 0.2))
            th3, w = th2, _rates(rng, True)
        y = np.concatenate([[th1, th2, th3], w])
        if kind in ("instant", "straight"):
            assert KM.accel(FREE, y, p, c, dy) == 0
            if (dy[W3] - dy[W2] < 0.0) != (kind == "instant"):
                continue
        if _accepted(mode, y, p, c):
            return y
    raise AssertionError(f"no {kind} state for mode {mode}")


# ------------------------------------------------------------------ flow
@pytest.mark.parametrize("ctrl", CONTROLLERS)
@pytest.mark.parametrize("mode", [FREE, LOCKED])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_flow_jacobian(ctrl, mode, seed):
    p, c, rng = engine(ctrl, seed)
    w = N + p.size + c.size
    for straight in (False, True):  # any state, and the locked phase's own states (th3 = th2, dth3 = dth2)
        y = flow_state(rng, p, mode, straight)
        FJ, FJw, FJs, f0 = np.empty(N + N * w), np.empty(N + N * N), np.empty(N + N * N), np.empty(N)
        assert FLOW_JAC(mode, 0.0, y, p, c, FJ) == 0
        assert FLOW_JAC(mode, 0.0, y, p, c, FJw) == 0
        assert FLOW_JAC_S(mode, 0.0, y, p, c, FJs) == 0
        assert RHS(mode, 0.0, y, p, c, f0) == 0
        J = FJ[N:].reshape(N, w)
        np.testing.assert_array_equal(FJw[N:].reshape(N, N), J[:, :N])
        for out in (FJ, FJw, FJs):  # F = [rhs, J]
            np.testing.assert_array_equal(out[:N], f0)

        def f(v):
            dy = np.empty(N)
            assert RHS(mode, 0.0, v[:N], v[N : N + p.size], v[N + p.size :], dy) == 0
            return dy

        assert_derivative(J, f, np.concatenate([y, p, c]), zero=_zero_c(p, c))
        assert_state_only(FJs[N:].reshape(N, N), J, f, np.concatenate([y, p, c]), N)
        assert np.all(J[:, N + NP : N + p.size] == 0.0)  # the impact parameters do not enter the flow
        gain = J[:, N + p.size + L.C_GAIN]
        assert (np.abs(gain).max() > 1e-3) == (ctrl != "passive")
        if mode == LOCKED:
            np.testing.assert_array_equal(J[W3], J[W2])


def test_flow_jacobian_reports_the_singular_controller():
    p, c, rng = engine("uvpdw", 3)
    y = flow_state(rng, p, FREE, False)
    y[W2] = y[W1] + 0.5 * c[L.C_SINGULAR]
    for fjac in (FLOW_JAC, FLOW_JAC_S):
        assert fjac(FREE, 0.0, y, p, c, np.empty(N + N * N)) == L.ABORT_SINGULAR


# ------------------------------------------------------------------ events
def _jump(mode, y, p, c):
    """(G, D) of the wide jump_jac and (Gs, Ds) of the state-only one (w = N; its energy row is NaN)."""
    w = N + p.size + c.size
    G, D = np.empty(w), np.empty((N + 1) * w)
    assert JUMP_JAC(mode, 0.0, y, p, c, G, D) == 0
    Gw, Dw = np.empty(N), np.empty((N + 1) * N)
    assert JUMP_JAC(mode, 0.0, y, p, c, Gw, Dw) == 0
    D = D.reshape(N + 1, w)
    np.testing.assert_array_equal(Gw, G[:N])
    np.testing.assert_array_equal(Dw.reshape(N + 1, N), D[:, :N])
    Gs, Ds = np.empty(N), np.empty((N + 1) * N)
    assert JUMP_JAC_S(mode, 0.0, y, p, c, Gs, Ds) == 0
    Ds = Ds.reshape(N + 1, N)
    assert np.all(np.isnan(Ds[N]))
    return G, D, Gs, Ds


def _check_jump(mode, y, p, c, instant=False):
    G, D, Gs, Ds = _jump(mode, y, p, c)
    v = np.concatenate([y, p, c])

    def reset(u):
        yn, aux = np.empty(N), np.zeros(MODEL.n_aux)
        assert RESET(mode, 0.0, u[:N], u[N : N + p.size], u[N + p.size :], yn, aux) >= 0
        return np.concatenate([yn, aux[:1]])

    def guard(u):
        return np.array([GUARD(mode, 0.0, u[:N], u[N : N + p.size], u[N + p.size :])])

    assert_derivative(D, reset, v, zero=_zero_c(p, c))
    assert_state_only(Ds[:N], D[:N], lambda u: reset(u)[:N], v, N)
    if instant:
        assert np.all(G == 0.0) and np.all(Gs == 0.0)  # a zero-length phase: the event time does not move with the state
    else:
        assert_derivative(G[None, :], guard, v, zero=_zero_c(p, c))
        assert_state_only(Gs[None, :], G[None, :], guard, v, N)
    return G, D


@pytest.mark.parametrize("ctrl", CONTROLLERS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_knee_strike_jacobian(ctrl, seed):
    p, c, rng = engine(ctrl, seed)
    for _ in range(2):
        G, D = _check_jump(FREE, jump_state(rng, p, c, FREE), p, c)
        assert np.all(D[:, TH3] == 0.0)  # the reset projects th3 onto th2
        assert np.abs(D[:, N : N + NP]).max() > 1e-3  # the kneed parameters move the post-impact rates
        assert np.all(D[:, N + NP :] == 0.0)  # the two-link impact parameters only serve the heel-strike


@pytest.mark.parametrize("ctrl", CONTROLLERS)
@pytest.mark.parametrize("seed", [0, 1])
def test_knee_strike_of_a_zero_length_phase(ctrl, seed):
    p, c, rng = engine(ctrl, seed)
    y = jump_state(rng, p, c, FREE, "instant")
    yn, aux = np.empty(N), np.zeros(MODEL.n_aux)
    assert RESET(L.ENTRY, 0.0, y, p, c, yn, aux) == FREE | L.INSTANT
    _, D = _check_jump(FREE, y, p, c, instant=True)
    # the rates are already locked: no energy is lost, to first order too (Delta E is quadratic in dtheta+ - dtheta-)
    np.testing.assert_allclose(D[N, :N], 0.0, atol=1e-12)
    y = jump_state(rng, p, c, FREE, "straight")
    assert RESET(L.ENTRY, 0.0, y, p, c, yn, aux) == FREE
    G, _ = _check_jump(FREE, y, p, c)
    assert G[TH3] == 1.0 and G[TH2] == -1.0


@pytest.mark.parametrize("ctrl", CONTROLLERS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_heel_strike_jacobian(ctrl, seed):
    p, c, rng = engine(ctrl, seed)
    for kind in ("event", "any"):
        G, D = _check_jump(LOCKED, jump_state(rng, p, c, LOCKED, kind), p, c)
        assert np.abs(D[:, N + NP : N + p.size]).max() > 1e-3  # the two-link impact parameters
        assert np.all(D[:, N : N + NP] == 0.0)  # the kneed parameters do not enter the heel-strike map
        assert np.all(D[:, [TH3, W3]] == 0.0)  # the swing knee is locked: th3, dth3 are not read
        assert G[N + K.P_GAMMA] == 2.0


@pytest.mark.parametrize("ctrl", CONTROLLERS)
def test_entry_jacobian(ctrl):
    p, c, rng = engine(ctrl, 4)
    y = jump_state(rng, p, c, FREE, "event")
    G, D, Gs, Ds = _jump(L.ENTRY, y, p, c)
    assert np.all(Gs == 0.0)
    np.testing.assert_array_equal(Ds[:N], np.eye(N))
    assert np.all(G == 0.0)
    np.testing.assert_array_equal(D[:N, :N], np.eye(N))
    assert np.all(D[N] == 0.0) and np.all(D[:, N:] == 0.0)

    def reset(u):
        yn, aux = np.empty(N), np.zeros(MODEL.n_aux)
        assert RESET(L.ENTRY, 0.0, u[:N], u[N : N + p.size], u[N + p.size :], yn, aux) >= 0
        return np.concatenate([yn, aux[:1]])

    assert_derivative(D, reset, np.concatenate([y, p, c]), zero=_zero_c(p, c))


# ------------------------------------------------------------------ section
@pytest.mark.parametrize("seed", [0, 1])
def test_section_jacobian(seed):
    p, c, rng = engine("passive", seed)
    d = MODEL.n_section
    x = np.array([p[K.P_GAMMA] - 0.25, 1.1, 0.1]) + rng.normal(0.0, 0.05, d)
    y = flow_state(rng, p, LOCKED, True)
    F, S = np.empty(N * (d + p.size)), np.empty(d * (N + p.size))
    assert SECTION_JAC(x, y, p, F, S) == 0
    F, S = F.reshape(N, d + p.size), S.reshape(d, N + p.size)

    def full(u):
        out = np.empty(N)
        assert TO_FULL(u[:d], u[d:], out) == 0
        return out

    def section(u):
        out = np.empty(d)
        assert TO_SECTION(u[:N], u[N:], out) == 0
        return out

    assert_derivative(F, full, np.concatenate([x, p]))
    assert_derivative(S, section, np.concatenate([y, p]))
    Fw, Sw = np.empty(N * d), np.empty(d * N)
    assert SECTION_JAC(x, y, p, Fw, Sw) == 0
    np.testing.assert_array_equal(Fw.reshape(N, d), F[:, :d])
    np.testing.assert_array_equal(Sw.reshape(d, N), S[:, :N])
    Fs, Ss = np.empty(N * (d + p.size)), np.empty(d * (N + p.size))  # the engine passes the wide size either way
    assert SECTION_JAC_S(x, y, p, Fs, Ss) == 0
    Fs, Ss = Fs.reshape(N, d + p.size), Ss.reshape(d, N + p.size)
    np.testing.assert_array_equal(Fs, F)  # one section_jac serves both variants: its parameter columns are constants
    np.testing.assert_array_equal(Ss, S)
    assert_state_only(Fs[:, :d], F, full, np.concatenate([x, p]), d)
    assert_state_only(Ss[:, :N], S, section, np.concatenate([y, p]), N)


# ------------------------------------------------------------------ compiled
@nb.njit
def _call_flow(f, mode, y, p, c, J):
    return f(mode, 0.0, y, p, c, J)


@nb.njit
def _call_jump(f, mode, y, p, c, G, D):
    return f(mode, 0.0, y, p, c, G, D)


@nb.njit
def _call_section(f, x, y, p, F, S):
    return f(x, y, p, F, S)


@pytest.mark.parametrize("wide", [False, True], ids=["state_only", "wide"])
def test_compiled_cfuncs_equal_the_plain_functions(wide):
    """The cfuncs the engine calls (HybridModel.jac_funcs, wide_jac_funcs) compute what the plain functions do."""
    p, c, rng = engine("uvpdw", 5)
    fj, jj, sj = MODEL.wide_jac_funcs if wide else MODEL.jac_funcs
    flow_jac, jump_jac, section_jac = MODEL.wide_variational if wide else MODEL.variational
    w = N + p.size + c.size
    for mode in (FREE, LOCKED):
        y = flow_state(rng, p, mode, mode == LOCKED)
        J1, J2 = np.empty(N + N * w), np.empty(N + N * w)
        assert _call_flow(fj, mode, y, p, c, J1) == flow_jac(mode, 0.0, y, p, c, J2) == 0
        np.testing.assert_allclose(J1, J2, rtol=1e-13, atol=1e-13)
    for mode, kind in ((L.ENTRY, "event"), (FREE, "event"), (FREE, "instant"), (LOCKED, "event")):
        y = jump_state(rng, p, c, FREE if mode == L.ENTRY else mode, kind)
        G1, D1, G2, D2 = np.empty(w), np.empty((N + 1) * w), np.empty(w), np.empty((N + 1) * w)
        assert _call_jump(jj, mode, y, p, c, G1, D1) == jump_jac(mode, 0.0, y, p, c, G2, D2) == 0
        np.testing.assert_allclose(G1, G2, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(D1, D2, rtol=1e-13, atol=1e-13)
    d = MODEL.n_section
    x, y = np.array([-0.2, 1.0, 0.1]), flow_state(rng, p, LOCKED, True)
    F1, S1, F2, S2 = np.empty(N * (d + p.size)), np.empty(d * (N + p.size)), np.empty(N * (d + p.size)), np.empty(d * (N + p.size))
    assert _call_section(sj, x, y, p, F1, S1) == section_jac(x, y, p, F2, S2) == 0
    np.testing.assert_array_equal(F1, F2)
    np.testing.assert_array_equal(S1, S2)

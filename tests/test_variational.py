"""The exact derivative functions of every model against central differences of its plain functions.

Independent route: the model's own rhs, guard, reset, to_full and to_section
(the functions the engine integrates), differenced at two step sizes; the
exact derivatives come from the derivation's kernels (derive/models/*.py)
and the chain rule in the model files.  Columns of the controller vector
other than C_GAIN are thresholds and switches: their derivative must be 0.
Both variants are checked: the wide functions (``wide_variational``) in every
column, the state-only ones (``variational``) in the state columns, which
equal the wide ones' to round-off; what the state-only ones do not compute
(parameter columns, the energy change's row) is NaN.
"""

from __future__ import annotations

import numpy as np
import pytest

from semifoot_gen.analysis.engine import prepare
from semifoot_gen.controllers import UVPDW, ConstantTorque, Passive
from semifoot_gen.hybrid import layout as L
from semifoot_gen.models.registry import models

VARIATIONAL = [m for m in models() if m.variational]
assert all(m.wide_variational for m in VARIATIONAL)


def _with(P, **values):
    """P with the given fields replaced where the model has them (R = 0.2 m: round feet, every R term counts)."""
    return P.replace(**{k: v for k, v in values.items() if hasattr(P, k)})


CONTROLLERS = {
    "passive": lambda P: (_with(P, gamma=0.05, R=0.2), Passive()),
    "uvpdw": lambda P: (_with(P, gamma=0.0, R=0.2), UVPDW(phi=0.02)),
    "torque": lambda P: (_with(P, gamma=0.02, R=0.2), ConstantTorque(0.7)),
}


# every model with every controller it walks with (a constant torque evaluates any model's flow)
CASES = [(m, c) for m in VARIATIONAL for c in sorted(CONTROLLERS) if c == "torque" or c in m.controllers]
CASE_IDS = [f"{m.name}-{c}" for m, c in CASES]


def _state(model, eng, rng):
    """A full state near the model's first guess, perturbed (away from every singular set)."""
    x = np.asarray(model.guesses(eng.params, eng.controller)[0], float)
    y = model.full_state(x, eng.p)
    y = y + rng.normal(scale=0.03, size=y.shape)
    return y


def _jump_state(model, eng, rng, mode):
    """A state as _state whose reset succeeds, also 1e-3 away in every coordinate (no refusal within the differences).

    A model's reset may refuse some states (the kneed knee-strike refuses a swing sole below the ground).
    """
    reset, n = model.flow.reset, model.n_state
    yn, aux = np.empty(n), np.zeros(model.n_aux)
    for _ in range(200):
        y = _state(model, eng, rng)
        near = [y] + [y + s * 1e-3 * np.eye(n)[i] for i in range(n) for s in (-1.0, 1.0)]
        if all(reset(mode, 0.0, u, eng.p, eng.c, yn, aux) >= 0 for u in near):
            return y
    raise AssertionError(f"no state near the first guess of {model.name} that mode {mode}'s reset accepts")


def _fd(f, v, h):
    cols = []
    for j in range(v.size):
        hj = h * max(1.0, abs(v[j]))
        vp, vm = v.copy(), v.copy()
        vp[j] += hj
        vm[j] -= hj
        cols.append((f(vp) - f(vm)) / (2 * hj))
    return np.array(cols).T


def _assert_close(exact, f, v, skip=()):
    """exact == d f / d v, by central differences at h = 1e-5 and 1e-6 (the finer must agree to 1e-7)."""
    keep = [j for j in range(v.size) if j not in skip]
    e = exact[:, keep]
    scale = max(1.0, np.abs(e).max())
    fine = _fd(lambda u: f(_put(v, keep, u)), v[keep], 1e-6)
    coarse = _fd(lambda u: f(_put(v, keep, u)), v[keep], 1e-5)
    assert np.abs(fine - e).max() < 1e-7 * scale, np.abs(fine - e).max()
    # and it is not an accident of one step size: the coarse difference is no closer than ~h^2 allows
    assert np.abs(coarse - e).max() < 1e-5 * scale
    if skip:
        assert np.all(exact[:, list(skip)] == 0.0)


def _put(v, keep, u):
    w = v.copy()
    w[keep] = u
    return w


def _state_only(exact_s, exact, f, v, n, rows=None):
    """The state-only variant's matrix (w = n): d f/d v[:n] by differences and exact[:, :n] to round-off."""
    rows = slice(None) if rows is None else rows
    wide = exact[rows, :n]
    np.testing.assert_allclose(exact_s[rows], wide, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(wide).max()))
    _assert_close(exact_s[rows], lambda u: f(np.concatenate([u, v[n:]]))[rows], v[:n])


def _skip_c(eng):
    """Columns of z = [y or x, p, c] that are not differentiable parameters (controller switches, thresholds)."""
    return [i for i in range(eng.c.size) if i != L.C_GAIN]


@pytest.mark.parametrize("model, ctrl", CASES, ids=CASE_IDS)
def test_flow_jacobian(model, ctrl):
    rng = np.random.default_rng(1)
    P, C = CONTROLLERS[ctrl](model.params_class())
    eng = prepare(P, C)
    rhs, fjac, fjac_s = model.flow.rhs, model.wide_variational.flow_jac, model.variational.flow_jac
    n, npz = model.n_state, eng.p.size
    for mode in range(len(model.modes)):
        y = _state(model, eng, rng)
        w = n + npz + eng.c.size
        FJ, FJn = np.empty(n + n * w), np.empty(n + n * w)
        assert fjac(mode, 0.0, y, eng.p, eng.c, FJ) == 0
        assert fjac_s(mode, 0.0, y, eng.p, eng.c, FJn) == 0
        J, Jn = FJ[n:].reshape(n, w), FJn[n:].reshape(n, w)
        FJs, FJw = np.empty(n + n * n), np.empty(n + n * n)
        assert fjac_s(mode, 0.0, y, eng.p, eng.c, FJs) == 0
        assert fjac(mode, 0.0, y, eng.p, eng.c, FJw) == 0
        np.testing.assert_array_equal(FJw[n:].reshape(n, n), J[:, :n])
        assert np.all(np.isnan(Jn))  # the state-only variant given parameter columns: visibly not computed
        f0 = np.empty(n)
        rhs(mode, 0.0, y, eng.p, eng.c, f0)
        for out in (FJ, FJn, FJs, FJw):
            np.testing.assert_array_equal(out[:n], f0)

        def f(v):
            dy = np.empty(n)
            assert rhs(mode, 0.0, v[:n], v[n : n + npz], v[n + npz :], dy) == 0
            return dy

        v = np.concatenate([y, eng.p, eng.c])
        _assert_close(J, f, v, skip=[n + npz + i for i in _skip_c(eng)])
        _state_only(FJs[n:].reshape(n, n), J, f, v, n)


@pytest.mark.parametrize("model, ctrl", CASES, ids=CASE_IDS)
def test_jump_jacobian(model, ctrl):
    rng = np.random.default_rng(2)
    P, C = CONTROLLERS[ctrl](model.params_class())
    eng = prepare(P, C)
    guard, reset, jjac, jjac_s = model.flow.guard, model.flow.reset, model.wide_variational.jump_jac, model.variational.jump_jac
    n, npz, nc = model.n_state, eng.p.size, eng.c.size
    w = n + npz + nc
    for mode in range(len(model.modes)):
        y = _jump_state(model, eng, rng, mode)
        G, D = np.empty(w), np.empty((n + 1) * w)
        assert jjac(mode, 0.0, y, eng.p, eng.c, G, D) == 0
        D = D.reshape(n + 1, w)
        Gs, Ds = np.empty(n), np.empty((n + 1) * n)
        assert jjac_s(mode, 0.0, y, eng.p, eng.c, Gs, Ds) == 0
        Ds = Ds.reshape(n + 1, n)
        assert np.all(np.isnan(Ds[n]))  # the energy change's row: not computed by the state-only variant
        Gn, Dn = np.empty(w), np.empty((n + 1) * w)
        assert jjac_s(mode, 0.0, y, eng.p, eng.c, Gn, Dn) == 0
        assert np.all(np.isnan(Dn))  # given parameter columns: visibly not computed
        skip = [n + npz + i for i in _skip_c(eng)]
        v = np.concatenate([y, eng.p, eng.c])

        def fr(u):
            yn, aux = np.empty(n), np.zeros(model.n_aux)
            assert reset(mode, 0.0, u[:n], u[n : n + npz], u[n + npz :], yn, aux) >= 0
            return np.concatenate([yn, aux[:1]])

        def fg(u):
            return np.array([guard(mode, 0.0, u[:n], u[n : n + npz], u[n + npz :])])

        _assert_close(D, fr, v, skip)
        _state_only(Ds, D, fr, v, n, rows=slice(0, n))
        # always compared: a guard gradient wrongly returned as zeros must meet the guard's differences
        # (where the guard is locally constant, both are zero)
        _assert_close(G[None, :], fg, v, skip)
        _state_only(Gs[None, :], G[None, :], fg, v, n)


@pytest.mark.parametrize("model", VARIATIONAL, ids=lambda m: m.name)
def test_section_jacobian(model):
    rng = np.random.default_rng(3)
    P, C = CONTROLLERS["passive"](model.params_class())
    eng = prepare(P, C)
    to_full, to_section, sjac, sjac_s = model.flow.to_full, model.flow.to_section, model.wide_variational.section_jac, model.variational.section_jac
    n, d, npz = model.n_state, model.n_section, eng.p.size
    x = np.asarray(model.guesses(eng.params, eng.controller)[0], float) + rng.normal(scale=0.01, size=d)
    y = model.full_state(x, eng.p)
    F, S = np.empty(n * (d + npz)), np.empty(d * (n + npz))
    assert sjac(x, y, eng.p, F, S) == 0
    Fs, Ss = np.empty(n * (d + npz)), np.empty(d * (n + npz))  # the engine passes the wide size either way
    assert sjac_s(x, y, eng.p, Fs, Ss) == 0
    Fs, Ss = Fs.reshape(n, d + npz), Ss.reshape(d, n + npz)
    # parameter columns: NaN where the state-only variant does not compute them, else the wide ones
    assert np.all(np.isnan(Fs[:, d:]) | (Fs[:, d:] == F.reshape(n, d + npz)[:, d:]))
    assert np.all(np.isnan(Ss[:, n:]) | (Ss[:, n:] == S.reshape(d, n + npz)[:, n:]))

    def ff(u):
        out = np.empty(n)
        assert to_full(u[:d], u[d:], out) == 0
        return out

    def fs(u):
        out = np.empty(d)
        assert to_section(u[:n], u[n:], out) == 0
        return out

    F, S = F.reshape(n, d + npz), S.reshape(d, n + npz)
    vf, vs = np.concatenate([x, eng.p]), np.concatenate([y, eng.p])
    _assert_close(F, ff, vf)
    _assert_close(S, fs, vs)
    _state_only(Fs[:, :d], F, ff, vf, d)
    _state_only(Ss[:, :n], S, fs, vs, n)

"""The kneed model's exact derivatives inside the engine: dP/d[x, p, c] of whole steps.

hybrid/newton.py: step_map_var integrates the variational equations with the
model's flow_jac and crosses the knee-strike and the heel-strike with its
jump_jac (hybrid/variational.py); the reference is Richardson-extrapolated
central differences of the step map P itself (h = 1e-3 and 5e-4, the step's
integration at rtol = 1e-12), in every column of x, of p (the impact half
from another parameter set) and C_GAIN.  The other columns of c must be 0.
"""

from __future__ import annotations

import numpy as np
import pytest

from semifoot_gen import KneedParams
from semifoot_gen.models.kneed.kernels import K as K
from semifoot_gen.analysis.gait import find_gait, solver
from semifoot_gen.controllers import UVPDW, ConstantTorque, Passive
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import newton as NW

FIG3 = KneedParams(R=0.4)


def _step_jacobian_matches(P, C, x, tol, instant=False):
    slv = solver(P, C, impact_params=P.replace(m2=3.0, b3=0.2), model_options={"allow_scuff": True})
    e, m = slv.eng, slv.model
    d, npar, nc = m.n_section, e.p.size, e.c.size
    st, xn, DP, EV, _ = slv.step(x, d + npar + nc)
    assert st == L.WALKED, m.status_name(st)
    assert tuple(EV[:, L.EV_MODE]) == (0, 1)  # knee-strike, heel-strike
    if instant:  # the free phase has zero length: the knee-strike at t = 0
        assert EV[0, L.EV_T] == 0.0

    def step(v):
        s, out, *_ = NW.step_map_var(*slv._args(), v[:d].copy(), v[d : d + npar].copy(), v[d + npar :].copy(),
                                     e.opts, m.n_state, m.n_aux, 0)
        assert s == L.WALKED, m.status_name(s)
        return out

    v = np.concatenate([x, e.p, e.c])
    cols = [j for j in range(v.size) if j < d + npar or j == d + npar + L.C_GAIN]

    def diff(h):
        out = []
        for j in cols:
            hj = h * max(1.0, abs(v[j]))
            vp, vm = v.copy(), v.copy()
            vp[j] += hj
            vm[j] -= hj
            out.append((step(vp) - step(vm)) / (2.0 * hj))
        return np.array(out).T

    rich = (4.0 * diff(5e-4) - diff(1e-3)) / 3.0
    exact = DP[:, cols]
    scale = np.maximum(1.0, np.abs(exact).max(axis=1, keepdims=True))
    assert np.max(np.abs(rich - exact) / scale) < tol
    assert np.all(DP[:, [d + npar + i for i in range(nc) if i != L.C_GAIN]] == 0.0)
    assert np.abs(DP[:, d + K.N_PARAMS : d + npar]).max() > 1e-3  # the two-link impact parameters move the step
    assert (np.abs(DP[:, d + npar + L.C_GAIN]).max() > 1e-4) == (C.name != "passive")


@pytest.fixture(scope="module")
def fig3_state():
    g = find_gait(FIG3, UVPDW(phi=0.015))
    assert g.converged, g.reason
    return g.state


@pytest.mark.parametrize("ctrl", ["uvpdw", "torque"])
def test_step_jacobian_of_the_fig3_gait(fig3_state, ctrl):
    """Free knee -> knee-strike -> locked knee -> heel-strike, at the Fig. 3 gait's state."""
    P, C = (FIG3, UVPDW(phi=0.015)) if ctrl == "uvpdw" else (FIG3, ConstantTorque(1.0))
    slv = solver(P, C)
    x = slv.model.section_point(fig3_state, slv.eng.p)
    _step_jacobian_matches(P, C, x, 1e-7)


@pytest.mark.parametrize("P, C, x", [
    (FIG3.replace(gamma=0.02), Passive(), [0.388, 1.263, -2.98]),
    (FIG3, UVPDW(phi=0.015), [0.348, 1.263, -2.98]),
    (FIG3, ConstantTorque(-3.0), [0.286, -1.866, 1.378]),
], ids=["passive", "uvpdw", "torque"])
def test_step_jacobian_with_a_zero_length_free_phase(P, C, x):
    """Start states whose straight knee is pushed into hyperextension: the knee-strike at once (jump_jac's G = 0)."""
    _step_jacobian_matches(P, C, np.array(x), 1e-8, instant=True)

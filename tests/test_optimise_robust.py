"""optimise_foot's robustness objectives (gsn, mfpt, basin): a deterministic function of the shape, family jumps
flagged, the optimum's GSN against finite-difference simulations, bad options named."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import step_time_gsn_by_differences
from semifoot_gen import UVPDW, ConvexFootParams, InputError, find_gait, optimise_foot
from semifoot_gen.analysis.optimise_robust import ShapeGaits, robust_options, robust_value

P = ConvexFootParams(rho0=0.4)
BOX = {"e": (-0.02, 0.04)}


@pytest.fixture(scope="module")
def shapes():
    return ShapeGaits(P, ["e"], [0.06], 0.01, robust_options(None), {})


def test_the_objective_depends_on_the_shape_only(shapes):
    """The same shape gives bit-identical gaits and GSN whatever was evaluated before it (no warm start from the
    previous evaluation: each gait is continued from the start's gait along the segment to the shape)."""
    x = [0.012]
    q, g1, why = shapes.gait(x)
    assert why is None
    v1 = robust_value("gsn", q, shapes.controller(), g1, shapes.opts)
    for other in ([0.027], [-0.018], [0.004]):
        shapes.gait(other)
    q, g2, _ = shapes.gait(x)
    np.testing.assert_array_equal(g1.state, g2.state)
    assert v1[1] is None and robust_value("gsn", q, shapes.controller(), g2, shapes.opts)[0] == v1[0]


def test_a_jump_to_another_gait_family_is_a_failed_evaluation(shapes):
    """Along e the UVPDW gait's period jumps by 11 % within one sub-step near e = 0.03 m (measured: 1.149 ->
    1.289 s, step length +2 %): that shape is refused with the reason, not scored on another family."""
    _, g, why = shapes.gait([0.033])
    assert g is None and "left the start's gait family" in why
    _, g, why = shapes.gait([0.02])
    assert why is None and g.converged


def test_gsn_optimum_beats_the_paper_foot_and_matches_finite_differences():
    """optimise_foot("gsn") on a small budget: no worse than the paper's foot (e = 0 is in the box), and the
    reported value is the GSN of that foot's gait by an independent route: central differences of terrain
    simulations (one slope step of +-1e-5 rad, 120 steps), summed as sqrt(sum_k dT_k^2)."""
    o = optimise_foot("gsn", P, BOX, maxiter=1, popsize=3)
    assert o.value <= o.paper_value and o.settings["robust"]["disturbance"] == "slope"
    ctrl = UVPDW(phi=0.01)
    p = o.params.replace(gamma=0.0)
    g = find_gait(p, ctrl, guess=ShapeGaits(P, ["e"], [0.06], 0.01, robust_options(None), {}).gait([o.x["e"]])[1])
    assert o.value == pytest.approx(step_time_gsn_by_differences(p, ctrl, g.state, 120), rel=1e-5)


def test_robust_options_are_checked():
    with pytest.raises(InputError, match="'nodez'"):
        optimise_foot("mfpt", P, BOX, robust={"nodez": 3})
    with pytest.raises(InputError, match="robust options apply"):
        optimise_foot("sigma1", P, BOX, robust={"sigma": 0.01})

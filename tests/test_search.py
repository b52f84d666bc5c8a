"""The default search (analysis/search.py): it says why it found no gait, and it still finds the gaits.

Three points have no gait: the stable UVPDW family of the
anchor (R = 0.3 m, phi = 0.02 rad) ends at the controller's singular set
before reaching them (arclength in R and phi ends with |dtheta_H| at the
threshold), and Newton from a dense grid of section points converges
nowhere there.  Timings are in bench/bench_search.py, not here.
"""

from __future__ import annotations

import pytest

from semifoot_gen import CompassParams, Passive, UVPDW, find_gait
from semifoot_gen.analysis import search as S
from semifoot_gen.analysis.gait import solver

NO_GAIT = [(CompassParams(R=0.0), UVPDW(phi=0.01)), (CompassParams(R=0.03), UVPDW(phi=0.01)),
           (CompassParams(R=0.1), UVPDW(phi=0.02))]


@pytest.mark.parametrize("params,ctrl", NO_GAIT, ids=["R0-phi0.01", "R0.03-phi0.01", "R0.1-phi0.02"])
def test_no_gait_reason_names_the_evidence(params, ctrl):
    g = find_gait(params, ctrl)
    assert not g.converged
    r = g.reason
    assert r.startswith("no gait: "), r
    assert "the walk from every one of the 5 guesses failed in its first" in r and "(singular)" in r, r
    assert "continuation ended" in r and "from R=0.3" in r and "the controller's singular set" in r, r
    assert "patient" not in r  # the evidence was conclusive: the slow pass did not run
    assert "closest miss: Newton did not converge" in r


def test_continuation_ends_where_the_family_meets_the_singular_set():
    """From the anchor (R = 0.3 m, phi = 0.02 rad) down in R the family ends near R = 0.211 m (arclength), before 0.1 m."""
    pa, ca = CompassParams(R=0.3), UVPDW(phi=0.02)
    kw = dict(tol=1e-11, settle_steps=0)
    target = solver(CompassParams(R=0.1), UVPDW(phi=0.02), **kw)
    g = S._continue(target, find_gait(pa, ca), pa, ca, kw, solver, "R=0.3")
    assert not g.converged and g.status == "continuation_ended"
    assert "singular set" in g.reason
    R_end = float(g.reason.split("at R=")[1].split(" ")[0])
    assert 0.2 < R_end < 0.22, g.reason


def test_passive_level_ground_reports_the_continuation_end():
    """No energy comes in on level ground: the gait of the 3-degree anchor does not reach gamma = 0."""
    g = find_gait(CompassParams(gamma=0.0, R=0.2), Passive())
    assert not g.converged
    assert "continuation ended" in g.reason and "from R=0, gamma=0.0523599" in g.reason, g.reason


def test_walk_search_reports_the_walks():
    g = find_gait(CompassParams(R=0.3), UVPDW(phi=0.3), search="walk")
    assert not g.converged and "failed in its first step (fell)" in g.reason, g.reason


@pytest.mark.parametrize("params,ctrl", [(CompassParams(R=0.1), UVPDW(phi=0.01)), (CompassParams(R=0.0), UVPDW(phi=0.005)),
                                         (CompassParams(R=0.6, gamma=0.0523598775598), Passive())])
def test_gaits_next_to_the_gaitless_points_are_found(params, ctrl):
    """Neighbours of the no-gait points (and an unstable passive gait) still come from the defaults."""
    g = find_gait(params, ctrl)
    assert g.converged, g.reason
    assert g.found_by.startswith("newton")


def test_inconclusive_evidence_runs_the_patient_pass(monkeypatch):
    """With a walk that does not fail early the search does not declare 'no gait': it runs the caller's halvings."""
    monkeypatch.setattr(S, "EARLY_STEPS", 0)
    g = find_gait(CompassParams(R=0.1), UVPDW(phi=0.02))
    assert not g.converged
    assert not g.reason.startswith("no gait") and "the patient Newton pass" in g.reason

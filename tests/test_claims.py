"""The claims report: verdicts come from computed numbers (change an input, the verdict moves)."""

from __future__ import annotations

import json
import types

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from semifoot_gen.reporting import claims
from semifoot_gen.reporting import outputs
from semifoot_gen.reporting import printed
from semifoot_gen.models.compass.params import CompassParams

R5 = np.linspace(0.0, 1.0, 11)
A5 = np.linspace(0.0, 0.6, 7)


def test_sigma1_monotonicity_verdict_follows_the_grid():
    # On the full R range sigma1 rises again near R = l (interior minimum): fails, with the minimiser per alpha.
    c = claims.check_sigma1_monotone(CompassParams(), R5, A5)
    assert c["verdict"] == "fails"
    rows = c["evidence"]["minimising_R_per_alpha"]
    assert len(rows) == A5.size
    assert all(r["R_min"] < 1.0 for r in rows if r["alpha"] > 0)
    # the counterexample is checked against the paper's own printed matrices (eqs. 10-20), numpy only
    cx = c["evidence"]["largest_counterexample"]
    assert cx["paper_route_sigma1_at_R_min"] < cx["paper_route_sigma1_at_R_eq_l"]
    # independent route: sigma1 of N = H^T J_I^T X_I^-1 J_I H (eq. 20) from the paper's printed M_i, J_I (28), H (17)
    # (printed.py, numpy only; not the generated kernels), minimised over R by scipy's bounded search
    P = CompassParams()
    for r in rows:
        a = r["alpha"]
        s1 = [_sigma1_printed(P.replace(R=R), a) for R in R5]
        assert r["sigma1_at_R_eq_l"] == pytest.approx(_sigma1_printed(P.replace(R=P.l), a), rel=1e-11)
        if a == 0.0:  # eq. (40): sigma1 = 2 N_{alpha=0} for every R, no minimiser to compare
            assert np.ptp(s1) < 1e-12 * s1[0]
            continue
        assert np.any(np.diff(s1) > 1e-9 * s1[0])  # the rise that makes the verdict "fails", by the printed route
        i = int(np.argmin(s1))
        ref = minimize_scalar(lambda R: _sigma1_printed(P.replace(R=R), a), bounds=(R5[i - 1], R5[min(i + 1, 10)]),
                              method="bounded", options={"xatol": 1e-10})
        assert r["sigma1_min"] == pytest.approx(ref.fun, rel=1e-11)
        assert abs(r["R_min"] - ref.x) < 1e-6  # a flat minimum: R is fixed to ~sqrt(eps) relative by the value
    # restricted to R <= 0.8 m, sigma1 does decrease with R: the verdict moves to holds
    R8 = np.linspace(0, 0.8, 9)
    c2 = claims.check_sigma1_monotone(CompassParams(), R8, A5)
    assert c2["verdict"] == "holds"
    for a in A5:  # and the printed route agrees: non-increasing in R on that grid for every alpha
        assert np.all(np.diff([_sigma1_printed(P.replace(R=R), a) for R in R8]) <= 1e-12)


def _sigma1_printed(p, a):
    """sigma1 of N(alpha) from the paper's printed matrices (eqs. 10-20, 28, 17) at theta1 = -theta2 = alpha."""
    Mb = np.zeros((6, 6))
    Mb[:3, :3], Mb[3:, 3:] = printed.M_i(p, a), printed.M_i(p, -a)
    J, H = printed.J_I(p, a, -a), printed.H(p, a, -a)
    N = H.T @ J.T @ np.linalg.solve(J @ np.linalg.solve(Mb, J.T), J @ H)
    return float(np.linalg.svd(N, compute_uv=False)[0])


def test_optimal_R_verdict_moves():
    assert claims.check_optimal_R_eq_l(CompassParams(), R5, A5)["verdict"] == "fails"
    # at alpha = 0 alone sigma1 is 2 N_{alpha=0} for every R (eq. 40 has no R), so R = l is (one) optimum
    assert claims.check_optimal_R_eq_l(CompassParams(), R5, np.array([0.0]))["verdict"] == "holds"


def test_sigma2_and_2N_and_psd_hold_on_table_I():
    for fn, kw in ((claims.check_sigma2_zero, dict(R=R5, alpha=A5)), (claims.check_sigma1_twice_N, dict(alpha=A5)),
                   (claims.check_N_psd, dict(R=R5, alpha=A5))):
        assert fn(CompassParams(), **kw)["verdict"] == "holds"


def test_mcgeer_wheel_verdict_moves_with_m():
    assert claims.check_mcgeer_wheel(CompassParams(m=0.0, R=1.0), A5)["verdict"] == "holds"
    assert claims.check_mcgeer_wheel(CompassParams(m=0.5, R=1.0), A5)["verdict"] == "fails"


def test_zero_dissipation_holds_for_the_family():
    c = claims.check_zero_dissipation(claims.parameter_family(2), np.array([0.1, 0.4]))
    assert c["verdict"] == "holds"
    # contrast recorded: off the lines equal rates dissipate
    assert all(r["dE_equal_rates_at_R_half_l_alpha_0.3"] < 0 for r in c["evidence"]["contrast_off_the_lines"])


def test_closed_forms_verdict_moves_with_a_wrong_transcription():
    fam = claims.parameter_family(2)
    assert claims.check_closed_forms(fam, A5)["verdict"] == "holds"
    # a transcription with a in place of b in eq. (35) (a typo the Table I case a = b would hide)
    wrong = types.SimpleNamespace(
        N_alpha0=printed.N_alpha0,
        N_R_eq_l=lambda p, al: printed.N_R_eq_l(p, al) * (p.a / p.b) ** 2,
    )
    c = claims.check_closed_forms(fam, A5, printed_module=wrong)
    assert c["verdict"] == "fails" and "counterexample" in c["evidence"]
    assert claims.check_closed_forms(fam[:1], A5, printed_module=wrong)["verdict"] == "holds"  # a = b hides it


def test_report_files(tmp_path):
    rep = claims.run_all(quick=True, progress=False,
                         only=["sigma2_zero_on_lines", "mcgeer_wheel", "sigma1_monotone_in_R"])
    md, js = claims.write_report(rep, tmp_path)
    data, meta = outputs.load_json(js)
    assert meta["kind"] == "claims" and "numpy" in meta["toolchain"]
    assert [c["id"] for c in data] == ["sigma1_monotone_in_R", "sigma2_zero_on_lines", "mcgeer_wheel"]
    for c in data:
        assert set(c) >= {"id", "statement", "verdict", "check", "evidence", "inputs"}
        assert "params" in c["inputs"]
    text = md.read_text()
    assert "Fig. 6" in text and "**fails**" in text and "**holds**" in text


def test_uvpdw_needs_R_verdict_moves_with_phi():
    # phi = 0.015: no stable gait at R = 0 on this grid, one at R = 0.2 -> holds
    c = claims.check_uvpdw_needs_R(CompassParams(), phis=(0.015,), R_values=np.array([0.0, 0.1, 0.2]))
    assert c["verdict"] == "holds"
    row = c["evidence"]["rows"][0]
    assert row["smallest_R_stable"] is not None and 0.1 <= row["smallest_R_stable"] <= 0.2
    # phi = 0.005: continuation in R reaches a stable gait with point feet -> fails, with the perturbed run
    c = claims.check_uvpdw_needs_R(CompassParams(), phis=(0.005,), R_values=np.array([0.0, 0.05]))
    assert c["verdict"] == "fails"
    run = c["evidence"]["rows"][0]["R0_perturbed_run"]
    assert run["status"] == "walked" and run["deviation"] < 1e-6


def test_rterm_verdict_moves_with_threshold():
    kw = dict(params=CompassParams(), R_values=np.array([0.2, 0.3]))
    c = claims.check_rterm_small(threshold=0.05, **kw)
    assert c["verdict"] == "holds"
    rows = [r for r in c["evidence"]["rows"] if r["gait"]]
    # the closed form R [theta1 - sin theta1] (the exact integral of the R-term R dtheta1 (1 - cos theta1)) against an
    # independent quadrature: Simpson's rule over the gait's stance phase sampled <= 1 ms apart (error << 1e-8)
    from scipy.integrate import simpson

    from semifoot_gen import UVPDW, find_gait, simulate

    for r in rows:
        p = CompassParams(R=r["R"])
        g = find_gait(p, UVPDW(phi=0.015))
        assert g.alpha == pytest.approx(r["alpha"], rel=1e-9)
        tr = simulate(p, UVPDW(phi=0.015), g.state, steps=1, h_max=1e-3)
        s = tr.step == 0
        th1, w1 = tr.theta[s, 0], tr.dtheta[s, 0]
        ref = simpson(p.R * w1 * (1 - np.cos(th1)), x=tr.t[s])
        assert r["R_term_advance"] == pytest.approx(ref, rel=1e-8)
        # the report's own trapezoid over the integrator's steps (<= 0.05 s) is evidence only: its O(h^2) error is
        # measured at 0.41 % here (R = 0.2, 0.3 m), held below 1 % (was 2 %; the closed form is held above at 1e-8)
        assert abs(r["R_term_advance_numeric"] - ref) < 1e-2 * abs(ref)
    tiny = min(abs(r["share"]) for r in rows) * 0.5
    assert claims.check_rterm_small(threshold=tiny, **kw)["verdict"] == "fails"


def _split_by_hand(P, phi, R_ref, R):
    """The speed split from independent runs of the four walkers, each found on its own by find_gait (not speed.py's
    continuation): stance dynamics with one radius, the heel-strike map (impact_params) with the other.  The parts
    average the two orders of switching the effects on; returns (v0, gain, heel-strike part, stance part)."""
    from semifoot_gen import UVPDW, find_gait

    def v(stance, impact):
        g = find_gait(P.replace(R=stance), UVPDW(phi=phi), impact_params=P.replace(R=impact))
        assert g.converged, g.reason
        return g.speed

    v0, v_full, v_stance, v_coll = v(R_ref, R_ref), v(R, R), v(R, R_ref), v(R_ref, R)
    return v0, v_full - v0, 0.5 * ((v_coll - v0) + (v_full - v_stance)), 0.5 * ((v_stance - v0) + (v_full - v_coll))


def test_speed_split_is_exact_and_verdict_moves():
    """The split's parts against independent runs of the split walkers, and the verdict against the claim's statement
    (speed rises; heel-strike share <= 1/2: fails, >= holds_share: holds, qualified between) with that share."""
    P, phi = CompassParams(), 0.015
    for (R_ref, R), expect in (((0.3, 0.4), "qualified"), ((0.2, 0.3), "fails")):
        kw = dict(R_values=np.array([R_ref, R]))
        c = claims.check_speed_rises_with_R(P, phi, holds_share=0.9, **kw)
        rows = [r for r in c["evidence"]["split"]["rows"] if "gain" in r]
        assert len(rows) == 1
        row = rows[0]
        v0, gain, hs_part, st_part = _split_by_hand(P, phi, R_ref, R)
        assert gain > 0 and row["gain"] == pytest.approx(gain, rel=1e-8)
        assert row["heel_strike_part"] == pytest.approx(hs_part, rel=1e-7)
        assert row["stance_part"] == pytest.approx(st_part, rel=1e-7)
        share = hs_part / gain
        assert row["heel_strike_share"] == pytest.approx(share, rel=1e-7)
        # measured by hand: share 0.617 from R = 0.3 to 0.4 m, 0.488 from 0.2 to 0.3 m (the paper's claim fails there)
        assert ("fails" if share <= 0.5 else ("holds" if share >= 0.9 else "qualified")) == expect
        assert c["verdict"] == expect
        if expect == "qualified":  # the threshold moved across the share, both ways
            assert claims.check_speed_rises_with_R(P, phi, holds_share=share * 0.99, **kw)["verdict"] == "holds"
            assert claims.check_speed_rises_with_R(P, phi, holds_share=share * 1.01, **kw)["verdict"] == "qualified"


def test_round_feet_flip_verdict_follows_the_rows():
    """The verdict comes from the flip slopes alone: rising with R holds; a later radius whose gait ends in a fall
    before the last flip (the Table I compass at R = 0.6 m) does not count as a delay."""
    from semifoot_gen.reporting.claims.cascade_claims import _delays

    rows = [{"gamma_flip": f} for f in (0.07, 0.08, 0.09)]
    assert _delays(rows)
    assert not _delays([{"gamma_flip": f} for f in (0.07, 0.09, 0.08)])
    late = rows + [{"gamma_flip": float("nan"), "fell": True, "end_value": 0.085}]
    assert not _delays(late)
    late[-1]["end_value"] = 0.095
    assert _delays(late)


def test_round_feet_flip_claim_on_two_radii():
    """Point feet: the simplest walker's first flip at Garcia et al.'s gamma = 0.0151 (1998, 3 digits); R = 0.3 m
    moves both models' flips to steeper slopes."""
    c = claims.check_round_feet_flip(R_values=[0.0, 0.3], fall_R=())
    assert c["verdict"] == "holds", c["evidence"]["summary"]
    rows = {k: v["rows"] for k, v in c["evidence"].items() if isinstance(v, dict)}
    (simplest,) = [r for k, r in rows.items() if k == "simplest"]
    assert abs(simplest[0]["gamma_flip"] - 0.0151) < 5e-5
    for r in rows.values():
        assert r[1]["gamma_flip"] > r[0]["gamma_flip"] and r[0]["stable_below"]


def test_robust_vs_R_verdict_follows_the_numbers():
    """robust_verdict on hand-made tables: each measure's most robust R (smallest GSN, largest MFPT and basin) against
    the grid R nearest the sigma1 minimiser; the verdict moves when a best R moves off it, and an unstable gait
    (GSN inf) or a missing one (nan) never counts as the best."""
    from semifoot_gen.reporting.claims.robust_claims import robust_verdict

    R = np.array([0.5, 0.7, 0.9, 1.0])
    low_09, low_07 = np.array([4.0, 3.0, 2.0, 2.5]), np.array([4.0, 2.0, 3.0, np.inf])
    high_09, high_05 = np.array([1.0, 2.0, 9.0, np.nan]), np.array([9.0, 2.0, 3.0, np.nan])
    senses = {"g": "min", "m": "max"}
    assert robust_verdict(R, {"a": {"g": low_09, "m": high_09}}, 0.889, senses)[0] == "holds"
    verdict, best = robust_verdict(R, {"a": {"g": low_09, "m": high_05}}, 0.889, senses)
    assert verdict == "qualified" and best == {"a/g": 0.9, "a/m": 0.5}
    verdict, best = robust_verdict(R, {"a": {"g": low_07, "m": high_05}}, 0.889, senses)
    assert verdict == "fails" and best == {"a/g": 0.7, "a/m": 0.5}
    # a minimised measure read as maximised picks the other end: the sense matters
    assert robust_verdict(R, {"a": {"g": low_09}}, 0.889, {"g": "max"})[1] == {"a/g": 0.5}
    assert robust_verdict(R, {"a": {"g": np.full(4, np.nan)}}, 0.889, senses)[0] == "unavailable"


def test_robust_foot_verdict_follows_the_numbers():
    from semifoot_gen.reporting.claims.robust_claims import foot_verdict

    paper = {"gsn": 8.0, "mfpt": 30.0, "basin": 0.01}
    assert foot_verdict({"gsn": 6.0, "mfpt": 40.0, "basin": 0.02}, paper) == (
        "holds", {"gsn": "better", "mfpt": "better", "basin": "better"})
    verdict, cmp = foot_verdict({"gsn": 6.0, "mfpt": 20.0, "basin": 0.02}, paper)
    assert verdict == "qualified" and cmp["mfpt"] == "worse"
    assert foot_verdict({"gsn": 9.0, "mfpt": 40.0, "basin": 0.02}, paper)[0] == "fails"
    assert foot_verdict({"gsn": 6.0, "mfpt": float("nan"), "basin": 0.02}, paper)[1]["mfpt"] == "n/a"


def test_robust_vs_R_claim_on_one_radius_and_its_figure(tmp_path):
    """The claim on a one-point grid (quick inputs): its table's GSN (UVPDW, slope step, R = 0.3 m) against central
    differences of terrain simulations (an independent route: no variational equations), and the figure drawn from
    the evidence."""
    from conftest import step_time_gsn_by_differences
    from semifoot_gen import UVPDW, find_gait
    from semifoot_gen.reporting.figures.robust import robust_vs_R_figure

    c = claims.run_one("beyond_robust_vs_R_uvpdw", quick=True)
    assert c["verdict"] in ("holds", "qualified", "fails"), c["evidence"]
    assert c["inputs"]["R"] == [0.3] and np.all(np.isfinite(c["evidence"]["table"]["gsn_slope"]))
    p, ctrl = CompassParams(R=0.3), UVPDW(phi=0.01)
    g = find_gait(p, ctrl)
    fd = step_time_gsn_by_differences(p, ctrl, g.state, 60)
    assert c["evidence"]["table"]["gsn_slope"][0] == pytest.approx(fd, rel=1e-5)
    files = robust_vs_R_figure([c], tmp_path / "r")
    assert all(f.stat().st_size > 1000 for f in files)

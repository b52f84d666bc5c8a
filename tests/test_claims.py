"""The claims report: verdicts come from computed numbers (change an input, the verdict moves)."""

from __future__ import annotations

import json
import types

import numpy as np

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
    # restricted to R <= 0.8 m, sigma1 does decrease with R: the verdict moves to holds
    c2 = claims.check_sigma1_monotone(CompassParams(), np.linspace(0, 0.8, 9), A5)
    assert c2["verdict"] == "holds"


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
    # the exact integral R [theta1 - sin theta1] agrees with integrating the sampled R-term
    for r in rows:
        assert abs(r["R_term_advance"] - r["R_term_advance_numeric"]) < 0.02 * abs(r["R_term_advance"])
    tiny = min(abs(r["share"]) for r in rows) * 0.5
    assert claims.check_rterm_small(threshold=tiny, **kw)["verdict"] == "fails"


def test_speed_split_is_exact_and_verdict_moves():
    c = claims.check_speed_rises_with_R(CompassParams(), R_values=np.array([0.2, 0.3]), holds_share=0.9)
    rows = [r for r in c["evidence"]["split"]["rows"] if "gain" in r]
    assert rows
    for r in rows:
        assert abs(r["heel_strike_part"] + r["stance_part"] - r["gain"]) < 1e-12
    share = rows[-1]["heel_strike_share"]
    # the verdict is a function of the share and the threshold
    expect = "fails" if share <= 0.5 else ("holds" if share >= 0.9 else "qualified")
    assert c["verdict"] == expect
    if share > 0.5:
        c2 = claims.check_speed_rises_with_R(CompassParams(), R_values=np.array([0.2, 0.3]), holds_share=share * 0.99)
        assert c2["verdict"] == "holds"

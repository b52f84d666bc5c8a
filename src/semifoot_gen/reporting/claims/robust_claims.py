"""Beyond the paper: robustness against the foot radius, and the most robust convex foot.

``beyond_robust_vs_R_passive``, ``beyond_robust_vs_R_uvpdw`` (one claim per case, so the report pool runs them
side by side): the Table I compass's gaits against R, passive on gamma = 3 deg and UVPDW at
phi = 0.01 rad, each case's family followed in R by continuation from its smallest R (so every R is on the
same gait family; find_gait's own search can land on another, e.g. an unstable passive gait at
R = 0.6 m), with four robustness measures per gait:

* the gait sensitivity norm (analysis/gsn.py, step-time indicator) to a slope and to a height disturbance
  (smaller is more robust; an unstable gait's is infinite);
* the MFPT [steps] on height terrain N(0, (5 mm)^2) (analysis/mfpt.py; one 30-cell mesh, 4 nodes: a coarse
  chain, tens of % from a converged one, the price of a claim that runs in seconds), larger is more robust;
* the basin area on the (theta1, dtheta1) slice of fixed half-widths 0.1 rad x 0.4 rad/s (analysis/basin.py;
  9 x 9 cells, 25 steps), larger is more robust;

and whether the R minimising sigma1 of N (at each gait's own heel-strike half inter-leg angle; about 0.9 m)
is the most robust R of the grid by each measure (``robust_verdict``).

``beyond_robust_foot``: the convex foot (rho0, e) minimising the GSN of the UVPDW gait at phi = 0.01
(optimise_foot "gsn", slope disturbance) beside the paper's foot (R = rho0 = 0.4 m): is it more robust by the
MFPT on N(0, (0.02 rad)^2) slope terrain and the basin area too (``foot_verdict``)?  Verdicts come from the numbers; the tests feed the verdict functions tables.
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.reporting.claims.base import claim

GAMMA = math.radians(3.0)
PHI = 0.01
CASES = ("passive", "uvpdw")
MEASURES = {"gsn_slope": "min", "gsn_height": "min", "mfpt": "max", "basin": "max"}
SIGMA_H = 0.005  # height terrain std [m]
CHAIN = dict(mesh=(30,), nodes=4, box_walks=30, box_steps=15, bisections=8)
BASIN = dict(plane=("theta1", "dtheta1"), grid=(9, 9), half_widths=(0.1, 0.4), max_steps=25)
FOOT_MEASURES = {"gsn": "min", "mfpt": "max", "basin": "max"}
FOOT_OPTIONS = dict(mesh=30, nodes=4, box_walks=30, grid=9, max_steps=25)  # optimise_robust options of the foot claim
SUBSTEP, JUMP = 0.025, 0.25  # continuation sub-step in R [m] and the largest relative change of the period per sub-step


def case_walker(params, case):
    """(params on the case's ground, controller): passive on GAMMA, or UVPDW at PHI on level ground."""
    from semifoot_gen import UVPDW, Passive

    return (params.replace(gamma=GAMMA), Passive()) if case == "passive" else (params.replace(gamma=0.0), UVPDW(phi=PHI))


def family(params, case, R):
    """The case's gaits over the grid R [m] (ascending), continued from the first found: [Gait or None], note.

    Between grid points the gait is continued in sub-steps of SUBSTEP; a sub-step whose Newton fails, or whose
    period changes by more than JUMP (relative: Newton fell onto another family), ends the family."""
    from semifoot_gen import find_gait

    p, ctrl = case_walker(params, case)
    out, g, r_g, note = [], None, None, ""
    for r in map(float, R):
        if g is None and not note:
            h = find_gait(p.replace(R=r), ctrl)
            g, r_g = (h, r) if h.converged else (None, None)
        elif g is not None:
            for s in np.linspace(r_g, r, max(1, math.ceil(abs(r - r_g) / SUBSTEP - 1e-9)) + 1)[1:]:
                h = find_gait(p.replace(R=float(s)), ctrl, guess=g)
                if not h.converged or abs(h.period / g.period - 1) > JUMP:
                    why = h.reason if not h.converged else f"period {g.period:.4g} -> {h.period:.4g} s"
                    note, g = f"the family ends between R = {r_g:.4g} and {s:.4g} m ({why})", None
                    break
                g, r_g = h, float(s)
        out.append(g)
    return out, note


def measures(params, case, gait, R):
    """{measure: value} of one gait (nan for a measure whose computation failed, inf for an unstable GSN)."""
    from semifoot_gen.analysis.basin import basin
    from semifoot_gen.analysis.gsn import gait_sensitivity_norm
    from semifoot_gen.analysis.mfpt import mfpt
    from semifoot_gen.analysis.terrain import height_terrain
    from semifoot_gen.errors import WalkingError

    p, ctrl = case_walker(params, case)
    p = p.replace(R=float(R))
    out = {}
    for dist in ("slope", "height"):
        try:
            out[f"gsn_{dist}"] = gait_sensitivity_norm(p, ctrl, gait, disturbance=dist).gsn
        except WalkingError:
            out[f"gsn_{dist}"] = math.inf
    try:
        out["mfpt"] = mfpt(p, ctrl, height_terrain(SIGMA_H), gait=gait, **CHAIN).mfpt
    except WalkingError:
        out["mfpt"] = math.nan
    out["basin"] = basin(p, ctrl, gait, **BASIN).area
    return out


def robust_table(params, R, cases=CASES):
    """({case: {measure: values over R}}, {case: heel-strike half inter-leg angles over R [rad]}, {case: note})."""
    tables, alphas, notes = {}, {}, {}
    for case in cases:
        gaits, notes[case] = family(params, case, R)
        t = {m: np.full(len(R), np.nan) for m in MEASURES}
        a = np.full(len(R), np.nan)
        for k, g in enumerate(gaits):
            if g is None:
                continue
            a[k] = g.alpha
            for m, v in measures(params, case, g, R[k]).items():
                t[m][k] = v
        tables[case], alphas[case] = t, a
    return tables, alphas, notes


def best_R(R, values, sense):
    """The grid R of the most robust finite value (sense "min" or "max"), None if there is none."""
    v = np.asarray(values, float)
    ok = np.isfinite(v)
    if not ok.any():
        return None
    v = np.where(ok, v, np.inf if sense == "min" else -np.inf)
    return float(R[np.argmin(v) if sense == "min" else np.argmax(v)])


def robust_verdict(R, tables, R_sigma1, senses=MEASURES):
    """'holds' if every measure of every case is most robust at the grid R nearest R_sigma1, 'fails' if none
    is, 'qualified' otherwise, 'unavailable' without numbers; (verdict, {case/measure: best R})."""
    R = np.asarray(R, float)
    nearest = float(R[np.argmin(np.abs(R - R_sigma1))])
    best = {f"{c}/{m}": best_R(R, t[m], senses[m]) for c, t in tables.items() for m in t}
    hits = [b == nearest for b in best.values() if b is not None]
    if not hits:
        return "unavailable", best
    return ("holds" if all(hits) else "fails" if not any(hits) else "qualified"), best


def check_robust_vs_R(params=None, R=None, case="passive"):
    """The claim beyond_robust_vs_R_<case> (module docstring) on the grid R [m] (default 0.1 .. 1.0 l)."""
    from semifoot_gen import CompassParams
    from semifoot_gen.reporting.claims.impact_claims import sigma1_minimisers

    params = params or CompassParams()
    cid = f"beyond_robust_vs_R_{case}"
    R = np.round(np.linspace(0.1, 0.9, 5) * params.l, 12) if R is None else np.asarray(R, float)
    tables, alphas, notes = robust_table(params, R, (case,))
    al = alphas[case][np.isfinite(alphas[case])]
    walker = "passive on 3 deg" if case == "passive" else "UVPDW at phi = 0.01"
    statement = (f"Beyond the paper: the foot radius that minimises sigma1 of N (R about 0.9 l) is also the most robust "
                 f"(GSN to slope and height steps, MFPT on height terrain, basin area; compass of Table I {walker}).")
    if al.size == 0:
        return claim(cid, statement, "unavailable", "", {"summary": "no gait on the R grid", "notes": notes},
                     {"R": R.tolist()})
    Rs = np.ravel(sigma1_minimisers(params, np.linspace(0.0, params.l, 201), al)[0])
    R_s1 = float(np.median(Rs))
    verdict, best = robust_verdict(R, tables, R_s1)
    last = float(R[np.isfinite(alphas[case])][-1])
    summary = (f"{walker}: sigma1 of N is smallest at R = {Rs.min():.3g}-{Rs.max():.3g} m (median {R_s1:.3g}) at the "
               f"gaits' half inter-leg angles {al.min():.3g}-{al.max():.3g} rad, but the gait family ends before it "
               f"(last gait at R = {last:.3g} m; {notes[case]}); most robust at "
               + ", ".join(f"{k.split('/')[1]}: R = {v}" for k, v in best.items()))
    return claim(cid, statement, verdict,
                 "The gait family continued in R over the grid; GSN (step time) from the exact linearised step "
                 f"map, MFPT from a 30-cell, 4-node Markov chain on N(0, ({1000 * SIGMA_H:g} mm)^2) height terrain, basin area "
                 "on a fixed (theta1, dtheta1) slice; holds if every measure is best at the grid R nearest the sigma1 "
                 "minimiser (grid + bounded search at the gaits' own alphas).",
                 {"summary": summary, "R_sigma1": R_s1, "R_sigma1_range": [float(Rs.min()), float(Rs.max())],
                  "best_R": best, "last_gait_R": last, "note": notes[case], "alpha": alphas[case].tolist(),
                  "table": {m: v.tolist() for m, v in tables[case].items()}},
                 {"R": R.tolist(), "case": case, "gamma": GAMMA, "phi": PHI, "sigma_height": SIGMA_H, "chain": CHAIN,
                  "basin": BASIN})


def foot_verdict(opt, paper, senses=FOOT_MEASURES):
    """From {measure: value} of the GSN-optimal foot and the paper's: 'fails' if its GSN is not below the
    paper's, 'holds' if every other measure is at least as robust, 'qualified' otherwise; (verdict, {measure:
    'better' | 'worse' | 'n/a'})."""
    cmp = {}
    for m, sense in senses.items():
        a, b = opt.get(m, math.nan), paper.get(m, math.nan)
        if not (math.isfinite(a) and math.isfinite(b)):
            cmp[m] = "n/a"
        else:
            cmp[m] = "better" if (a <= b if sense == "min" else a >= b) else "worse"
    if cmp.get("gsn") != "better":
        return "fails", cmp
    return ("holds" if all(v == "better" for k, v in cmp.items() if k != "gsn" and v != "n/a") else "qualified"), cmp


def foot_measures(params):
    """{gsn, mfpt, basin} of the convex foot's UVPDW gait at PHI (optimise_robust's defaults: slope terrain)."""
    from semifoot_gen.analysis.optimise_robust import ShapeGaits, robust_options, robust_value

    opts = robust_options(FOOT_OPTIONS)
    sg = ShapeGaits(params, [], [], PHI, opts, {})
    q, g, why = sg.gait([])
    if why is not None:
        return {m: math.nan for m in FOOT_MEASURES}, why
    out = {m: robust_value(m, q, sg.controller(), g, opts)[0] for m in FOOT_MEASURES}
    return out, None


def check_robust_foot(quick=False):
    """beyond_robust_foot: optimise_foot("gsn") over (e, rho0) beside the paper's foot (module docstring)."""
    from semifoot_gen import ConvexFootParams
    from semifoot_gen.analysis.optimise import optimise_foot

    paper = ConvexFootParams(rho0=0.4)
    budget = dict(maxiter=1, popsize=2) if quick else dict(maxiter=1, popsize=3)
    box = {"e": (-0.02, 0.04), "rho0": (0.3, 0.6)}
    o = optimise_foot("gsn", paper, box, phi=PHI, robust=FOOT_OPTIONS, **budget)
    best, why_b = foot_measures(o.params)
    base, why_p = foot_measures(paper)
    verdict, cmp = foot_verdict(best, base)
    shape = ", ".join(f"{k} = {v:.4g} m" for k, v in o.x.items())
    summary = (f"the GSN-optimal foot ({shape}) against the paper's (R = 0.4 m): GSN {best['gsn']:.4g} vs "
               f"{base['gsn']:.4g}, MFPT {best['mfpt']:.4g} vs {base['mfpt']:.4g} steps, basin area {best['basin']:.3g} "
               f"vs {base['basin']:.3g} ({o.n_evaluations} evaluations, {len(o.failures)} refused)")
    return claim("beyond_robust_foot",
                 "Beyond the paper: the convex foot with the smallest gait sensitivity norm (UVPDW, phi = 0.01) is also "
                 "more robust than the paper's foot by the MFPT on rough slopes and by the basin area.",
                 verdict,
                 "optimise_foot('gsn') over e and rho0 (differential evolution; every gait continued from the paper's "
                 "foot's); MFPT on N(0, (0.02 rad)^2) slope terrain (30-cell, 4-node chain) and basin area on a fixed "
                 "(theta1, dtheta1) slice for both feet.",
                 {"summary": summary, "optimum": o.x, "optimal": best, "paper": base, "compare": cmp,
                  "evaluations": o.n_evaluations, "refused": [[s, r] for s, r in o.failures][:10],
                  "why": [w for w in (why_b, why_p) if w]},
                 {"bounds": {k: list(v) for k, v in box.items()}, "phi": PHI, "quick": quick, **budget})

"""Beyond the paper: is the radius that minimises sigma1 of N also the most robust by the gait sensitivity norm?

``check_gsn_vs_R`` computes the GSN (analysis/gsn.py: exact linearised step map) of the Table I walker's
gaits against R, passive on gamma = 3 deg and UVPDW at phi = 0.01 rad, for slope and height disturbances
with the step-time indicator, and the R of the grid minimising sigma1 of N at the gaits' own heel-strike
half inter-leg angle.  ``gsn_verdict`` turns those numbers into the verdict (tests feed it numbers).
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.reporting.claims.base import claim

GAMMA = math.radians(3.0)
PHI = 0.01
CASES = (("passive", "slope"), ("passive", "height"), ("uvpdw", "slope"), ("uvpdw", "height"))


def gsn_table(params, R):
    """({case: GSN per R (nan where no gait, inf where unstable)}, mean heel-strike half inter-leg angle [rad]) on the grid R [m]."""
    from semifoot_gen import UVPDW, Passive, find_gait
    from semifoot_gen.analysis.gsn import gait_sensitivity_norm
    from semifoot_gen.errors import WalkingError

    out = {f"{c}/{d}": np.full(len(R), np.nan) for c, d in CASES}
    alphas = []
    for k, r in enumerate(R):
        for cname, ctrl, p in (("passive", Passive(), params.replace(R=float(r), gamma=GAMMA)),
                               ("uvpdw", UVPDW(phi=PHI), params.replace(R=float(r)))):
            g = find_gait(p, ctrl)
            if not g.converged:
                continue
            alphas.append(abs(float(g.state[0] - g.state[1])) / 2)
            for dist in ("slope", "height"):
                try:
                    out[f"{cname}/{dist}"][k] = gait_sensitivity_norm(p, ctrl, g, disturbance=dist).gsn
                except WalkingError:  # an unstable gait: its GSN is infinite
                    out[f"{cname}/{dist}"][k] = np.inf
    return out, float(np.mean(alphas)) if alphas else float("nan")


def gsn_verdict(R, table, R_sigma1):
    """'holds' if in every case the GSN-minimising grid R is the grid point nearest R_sigma1, 'fails' if in
    none, 'qualified' otherwise; (verdict, {case: argmin R})."""
    R = np.asarray(R, float)
    nearest = float(R[np.argmin(np.abs(R - R_sigma1))])
    best = {}
    for c, v in table.items():
        v = np.where(np.isfinite(v), v, np.inf)
        best[c] = float(R[np.argmin(v)]) if np.any(np.isfinite(v)) else None
    hits = [b == nearest for b in best.values() if b is not None]
    if not hits:
        return "unavailable", best
    return ("holds" if all(hits) else "fails" if not any(hits) else "qualified"), best


def check_gsn_vs_R(params=None, R=None):
    from semifoot_gen import CompassParams
    from semifoot_gen.reporting.claims.impact_claims import sigma1_minimisers

    params = params or CompassParams()
    R = np.linspace(0.1, 1.0, 10) * params.l if R is None else np.asarray(R, float)
    table, alpha = gsn_table(params, R)
    R_s1 = float(np.ravel(sigma1_minimisers(params, R, np.array([alpha]))[0])[0])
    verdict, best = gsn_verdict(R, table, R_s1)
    summary = (f"sigma1 of N is smallest at R = {R_s1:.3g} m (alpha = {alpha:.3g} rad); the GSN (step time) is "
               "smallest at " + ", ".join(f"{c}: R = {b}" for c, b in best.items()))
    return claim("beyond_gsn_vs_R",
                 "Beyond the paper: the foot radius that minimises sigma1 of N is also the most robust by the gait "
                 "sensitivity norm (step time; slope and height disturbances; passive on 3 deg and UVPDW phi = 0.01).",
                 verdict,
                 "GSN from the exact linearised step map on the R grid; sigma1 minimiser on the same grid at the gaits' "
                 "mean heel-strike half inter-leg angle; holds if every case's GSN minimiser is the grid R nearest it.",
                 {"summary": summary, "R_sigma1": R_s1, "alpha": alpha, "gsn_argmin_R": best,
                  "gsn": {c: v.tolist() for c, v in table.items()}},
                 {"R": R.tolist(), "gamma": GAMMA, "phi": PHI})

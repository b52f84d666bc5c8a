"""Claims about walking: the R-term of dX_g, the speed gain with R, UVPDW with point feet."""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.analysis.contact import contact_check
from semifoot_gen.analysis.gait import find_gait
from semifoot_gen.analysis.simulate import simulate
from semifoot_gen.reporting.claims.base import claim, grid
from semifoot_gen.controllers import UVPDW
from semifoot_gen.errors import InputError
from semifoot_gen.reporting.outputs import params_record
from semifoot_gen import CompassParams


# ------------------------------------------------------------------ walking


# ------------------------------------------------------------------ walking
def find_gait_robust(params, phi, guesses=(), impact_params=None):
    """find_gait from each guess in turn (Gait or state), then from the default guesses; a Gait or None."""
    ctrl = UVPDW(phi=phi)
    kw = {} if impact_params is None else {"impact_params": impact_params}
    for gs in [g for g in guesses if g is not None] + [None]:
        try:
            g = find_gait(params, ctrl, guess=gs, **kw)
        except Exception:  # noqa: BLE001  (a failed search is a data point: no gait here)
            continue
        if g.converged:
            return g
    return None


def gait_family(params, phi, R_values, progress=False):
    """UVPDW gaits at virtual slope phi over R_values (gaitmap.continuation in R).

    Returns a list (same order as R_values) of Gait or None (no gait found from the
    previous gait nor from the default guesses).
    """
    from semifoot_gen.analysis.continuation import continuation

    fam = continuation(params, UVPDW(phi=phi), "R", grid(R_values, "R_values"))
    return [g if g.converged else None for g in fam.gaits]


def _stable(g):
    return g is not None and bool(g.converged) and float(np.max(np.abs(g.multipliers))) < 1.0


def check_rterm_small(params=None, phi=0.015, R_values=None, threshold=0.05) -> dict:
    """Share of the CoM advance per stance phase owed to the R-term of eq. (6), along UVPDW gaits."""
    sid = "rterm_of_dXg_small"
    statement = ("\"the first term [R dtheta_1 (1 - cos theta_1)] is almost 0 if theta_1 is sufficiently small. This implies that the "
                 "foot radius R does not directly affect the walking speed during the stance phase\" (Sec. II-B, eq. 6)")
    params = params or CompassParams()
    R_values = np.linspace(0.1, 0.9, 9) if R_values is None else grid(R_values, "R_values")
    gaits = gait_family(params, phi, R_values)
    rows = []
    for r, g in zip(R_values, gaits):
        if g is None:
            rows.append({"R": float(r), "gait": False})
            continue
        p = params.replace(R=float(r))
        th1_0, th1_1 = float(np.asarray(g.state)[0]), float(g.alpha)
        # exact integral of the R-term over the stance phase: R (theta1 - sin theta1) from theta1+ to theta1- = alpha
        dx_R = p.R * ((th1_1 - math.sin(th1_1)) - (th1_0 - math.sin(th1_0)))
        tr = simulate(p, UVPDW(phi=phi), np.asarray(g.state), steps=1)
        t, th, dth = tr.t, tr.theta, tr.dtheta
        keep = np.asarray(tr.step) == 0
        t, th, dth = t[keep], th[keep], dth[keep]
        rterm = p.R * dth[:, 0] * (1 - np.cos(th[:, 0]))
        from semifoot_gen.analysis.dynamics import com_x_dot

        xd = com_x_dot(p, th, dth)
        dx_total = float(_trapezoid(xd, t))
        dx_R_num = float(_trapezoid(rterm, t))
        rows.append({"R": float(r), "gait": True, "alpha": th1_1, "theta1_plus": th1_0,
                     "stance_CoM_advance": dx_total, "R_term_advance": dx_R, "R_term_advance_numeric": dx_R_num,
                     "share": dx_R / dx_total, "peak_R_term_over_peak_dXg": float(np.abs(rterm).max() / np.abs(xd).max())})
    have = [x for x in rows if x["gait"]]
    if not have:
        return claim(sid, statement, "unavailable", "R-term along gaits", {"summary": "no UVPDW gait found on the R grid", "rows": rows},
                     {"params": params_record(params), "phi": phi, "R": R_values})
    share = max(abs(x["share"]) for x in have)
    small = [x for x in have if abs(x["share"]) <= threshold]
    big = [x for x in have if abs(x["share"]) > threshold]
    verdict = "holds" if not big else ("qualified" if small else "fails")
    return claim(
        sid, statement, verdict,
        f"along the UVPDW gait (phi = {phi} rad) at each R: the CoM advance during stance owed to the R-term, "
        f"R [(theta1 - sin theta1)] over the stance phase (and numerically integrated), over the whole stance advance; "
        f"'small' means a share <= {threshold:g}",
        {"max_share": share, "threshold": threshold, "rows": rows,
         "summary": f"the R-term carries {100 * min(abs(x['share']) for x in have):.2f} % to {100 * share:.2f} % of the stance CoM "
                    f"advance over {len(have)} gaits (R = {have[0]['R']:.2f} to {have[-1]['R']:.2f} m)"
                    + ("" if not big else f"; above {100 * threshold:g} % for R >= {min(x['R'] for x in big):.2f} m "
                       f"(alpha >= {min(x['alpha'] for x in big):.3f} rad), where theta1 is no longer small")},
        {"params": params_record(params), "phi": phi, "R": R_values},
    )


def _trapezoid(y, x):
    y, x = np.asarray(y, float), np.asarray(x, float)
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def speed_split(params, phi, R_ref, R_values, progress=False):
    """Heel-strike vs stance share of the UVPDW speed gain from R_ref to each R.

    The four gait families of :func:`semifoot_gen.analysis.speed.speed_decomposition`
    (stance dynamics with one foot radius, heel-strike map with another):
    v(R_ref, R_ref), v(R, R) (the real walker), v(R stance, R_ref impact)
    ("stance only") and v(R_ref stance, R impact) ("heel-strike only").  The
    gain splits exactly into a heel-strike and a stance part by averaging the
    two orders of switching the effects on (SpeedDecomposition.collision_part).
    None if there is no gait at R_ref.
    """
    from semifoot_gen.controllers import UVPDW
    from semifoot_gen.analysis.speed import speed_decomposition

    try:
        d = speed_decomposition(params, UVPDW(phi=phi), R_values, R_ref=float(R_ref))
    except InputError:
        return None
    rows = []
    for i, r in enumerate(d.R):
        row = {"R": float(r)}
        for name, v in (("full", d.speed_full), ("stance_only", d.speed_stance), ("heel_strike_only", d.speed_collision)):
            row[f"speed_{name}"] = float(v[i]) if np.isfinite(v[i]) else None
        gain = d.speed_full[i] - d.speed_base
        if None not in row.values() and gain != 0:
            row.update(gain=float(gain), heel_strike_part=float(d.collision_part[i]), stance_part=float(d.stance_part[i]),
                       heel_strike_share=float(d.collision_part[i] / gain),
                       heel_strike_first_order=float(d.share_collision[i]), stance_first_order=float(d.share_stance[i]))
        rows.append(row)
    return {"R_ref": float(R_ref), "speed_ref": float(d.speed_base), "rows": rows}


def check_speed_rises_with_R(params=None, phi=0.015, R_values=None, holds_share=0.9) -> dict:
    """Speed over R along UVPDW gaits, and the heel-strike share of the gain (speed_split).

    Verdict: fails if the speed does not rise with R or the heel-strike share is <= 1/2
    somewhere; holds if it rises and the heel-strike share is >= holds_share at every R;
    qualified in between (the speed gain comes mostly, not only, from the heel-strike).
    """
    sid = "speed_rises_with_R"
    statement = ("\"increasing walking speed is achieved not by the rolling effect during stance phase but by the effect of reducing "
                 "mechanical energy dissipation by heelstrike\" (Abstract; Sec. II-B after eq. 6)")
    params = params or CompassParams()
    R_values = np.round(np.arange(0.0, 0.701, 0.05), 10) if R_values is None else grid(R_values, "R_values")
    gaits = gait_family(params, phi, R_values)
    rows = []
    for r, g in zip(R_values, gaits):
        if g is None:
            rows.append({"R": float(r), "gait": False})
            continue
        row = {"R": float(r), "gait": True, "stable": _stable(g), "speed": float(g.speed), "period": float(g.period),
               "step_length": float(g.step_length), "alpha": float(g.alpha), "energy_loss": float(g.energy_loss)}
        row["loss_fraction_of_pre_impact_KE"] = float(g.loss_fraction)  # |dE_hs| / pre-impact kinetic energy
        rows.append(row)
    have = [x for x in rows if x["gait"]]
    if len(have) < 2:
        return claim(sid, statement, "unavailable", "speed over R", {"summary": "fewer than two gaits on the R grid", "rows": rows},
                     {"params": params_record(params), "phi": phi, "R": R_values})
    v = np.array([x["speed"] for x in have])
    rising = bool(np.all(np.diff(v) > 0))
    ev = {"rows": rows, "speed_monotone_increasing": rising, "speed_range": [float(v.min()), float(v.max())],
          "holds_share": holds_share}
    split = speed_split(params, phi, have[0]["R"], [x["R"] for x in have[1:]])
    ev["split"] = split
    shares = [] if split is None else [x["heel_strike_share"] for x in split["rows"] if x.get("heel_strike_share") is not None]
    if not rising or not shares or min(shares) <= 0.5:
        verdict = "fails"
    elif min(shares) >= holds_share:
        verdict = "holds"
    else:
        verdict = "qualified"
    last = None if split is None else next((x for x in reversed(split["rows"]) if x.get("heel_strike_share") is not None), None)
    ev["summary"] = (f"UVPDW speed at phi = {phi} rad rises {'monotonically' if rising else 'NOT monotonically'} from {v[0]:.4g} m/s "
                     f"(R = {have[0]['R']:.2f} m) to {v[-1]:.4g} m/s (R = {have[-1]['R']:.2f} m)")
    if last is not None:
        ev["summary"] += (f"; of the gain from R = {split['R_ref']:.2f} to {last['R']:.2f} m ({last['gain']:.3g} m/s) the heel-strike "
                          f"accounts for {100 * last['heel_strike_share']:.0f} % and the stance phase for "
                          f"{100 * (1 - last['heel_strike_share']):.0f} % (heel-strike share over R: {min(shares):.2f} to {max(shares):.2f})")
    return claim(
        sid, statement, verdict,
        f"UVPDW gaits at phi = {phi} rad over R (continuation): speed, period, step length, |dE_hs| per step, the fraction "
        "of the pre-impact kinetic energy lost; then the speed gain from the smallest R with a gait split into heel-strike "
        "and stance parts with counterfactual walkers whose heel-strike map uses another foot radius than their stance "
        f"(claims.speed_split, speed.speed_decomposition); holds if the heel-strike share is >= {holds_share} everywhere, qualified if > 1/2",
        ev, {"params": params_record(params), "phi": phi, "R": R_values},
    )


def smallest_stable_R(params, phi, R_values, tol=1e-5):
    """The stable UVPDW branch at virtual slope phi, followed down in R by pseudo-arclength (analysis/arclength.py).

    The branch starts at the largest R of R_values with a stable gait and is followed towards R = 0 until it
    ends (its smooth family stops: the singular set of eq. 4, a fall) or loses stability (a multiplier leaves
    the unit circle; the crossing is then bisected to ``tol`` [m]).  Reaching R = 0 stable, the point-foot gait
    itself is solved from the branch's last gait.  ``smallest_R_stable`` is the smallest R of the stable part,
    ``resolution`` [m] its uncertainty, ``ended`` why the branch stopped.
    """
    from semifoot_gen.analysis.arclength import arclength

    ctrl = UVPDW(phi=phi)
    out = {"phi": float(phi), "method": "pseudo-arclength continuation in R, down from a stable gait"}
    start = None
    for r in sorted((float(x) for x in R_values), reverse=True):
        g = find_gait_robust(params.replace(R=r), phi)
        if _stable(g):
            start = (r, g)
            break
    if start is None:
        out["smallest_R_stable"] = None
        out["start"] = "no stable gait at any R of the grid"
        return out
    r0, g0 = start
    out["start_R"] = r0
    r, g, res, ended = r0, g0, 0.0, "start at R = 0"
    if r0 > 0.0:
        b = arclength(params.replace(R=r0), ctrl, "R", guess=g0, direction=-1.0, ds=0.02, ds_max=0.05, n_points=400,
                      bounds=(0.0, r0))
        Rs = np.asarray(b.values, float)
        stable = [_stable(x) for x in b.gaits]
        k = next((i for i, s_ in enumerate(stable) if not s_), None)
        out["branch"] = {"points": int(Rs.size), "ended": b.ended, "folds": list(b.folds), "R_min": float(Rs.min()),
                         "max_abs_multiplier": [float(np.max(np.abs(x.multipliers))) for x in b.gaits]}
        if k is None:  # stable to where the branch stops
            r, g = float(Rs[-1]), b.gaits[-1]
            res = float(abs(Rs[-1] - Rs[-2])) if Rs.size > 1 else 0.0
            ended = {"bounds": "reached R = 0", "ds_min": "the branch ends (its smooth gait family stops)",
                     "n_points": "point budget"}.get(b.ended, b.ended)
        else:
            r, g, res = _bisect_stability(params, phi, float(Rs[k - 1]), b.gaits[k - 1], float(Rs[k]), tol)
            ended = "loses stability (a multiplier leaves the unit circle)"
        if r < tol:
            g_0 = find_gait_robust(params.replace(R=0.0), phi, [g])
            if _stable(g_0):
                r, g, res = 0.0, g_0, 0.0
    out["smallest_R_stable"] = r
    out["resolution"] = res
    out["ended"] = ended
    out["gait_at_smallest_R"] = {"state": np.asarray(g.state, float), "alpha": float(g.alpha), "speed": float(g.speed),
                                 "period": float(g.period), "multipliers": np.asarray(g.multipliers), "residual": float(g.residual)}
    out["_gait"] = g
    return out


def _bisect_stability(params, phi, r_stable, g_stable, r_unstable, tol):
    """(R, gait, resolution) of the last stable gait after bisecting [r_unstable, r_stable] on stability to tol."""
    while abs(r_stable - r_unstable) > tol:
        mid = 0.5 * (r_stable + r_unstable)
        g = find_gait_robust(params.replace(R=mid), phi, [g_stable])
        if _stable(g):
            r_stable, g_stable = mid, g
        else:
            r_unstable = mid
    return r_stable, g_stable, abs(r_stable - r_unstable)


def _perturbed_run(params, phi, gait, steps=60, delta=(0.002, -0.002, 0.01, -0.01)):
    """Simulate from the gait's state plus delta: does the walker return to the gait?"""
    tr = simulate(params, UVPDW(phi=phi), np.asarray(gait.state) + np.asarray(delta), steps=steps, check=False)
    al = np.asarray(tr.impacts.theta_minus)
    a_last = float(0.5 * (al[-1, 0] - al[-1, 1])) if al.size else float("nan")
    return {"perturbation": list(delta), "steps": steps, "status": tr.status, "steps_walked": int(tr.steps),
            "alpha_last_impact": a_last, "alpha_gait": float(gait.alpha), "deviation": abs(a_last - float(gait.alpha))}


def check_uvpdw_needs_R(params=None, phis=(0.005, 0.01, 0.015, 0.02, 0.03), R_values=None) -> dict:
    """Verdict: holds if no phi has a stable gait at R = 0 and some phi has one at R > 0."""
    sid = "uvpdw_needs_R"
    statement = ("\"VPDW on level ground is impossible by hip-joint actuation only, whereas in the case with semicircular feet it "
                 "becomes possible because the rolling effect dramatically increases the stable domain\" (Sec. II-B, eq. 4)")
    params = params or CompassParams()
    R_values = np.round(np.arange(0.0, 0.501, 0.05), 10) if R_values is None else grid(R_values, "R_values")
    rows = []
    for phi in phis:
        row = smallest_stable_R(params, phi, R_values)
        if R_values[0] == 0.0:
            g0 = find_gait(params.replace(R=0.0), UVPDW(phi=phi))
            row["R0_search"] = {"converged": bool(g0.converged), "status": g0.status,
                                "stable": _stable(g0), "reason": g0.reason}
        rows.append(row)
    for r in rows:
        r["stable_at_R0"] = bool(r.get("R0_search", {}).get("stable") or r["smallest_R_stable"] == 0.0)
        if r["stable_at_R0"] and r.get("gait_at_smallest_R") and r["smallest_R_stable"] == 0.0:
            g = r.pop("_gait")
            r["R0_perturbed_run"] = _perturbed_run(params.replace(R=0.0), r["phi"], g)
            cc = contact_check(params.replace(R=0.0), UVPDW(phi=r["phi"]), g)
            r["R0_contact"] = {**cc._asdict(), "ok": cc.ok}
            r["stable_at_R0"] = cc.ok  # a gait the ground cannot carry is no counterexample
        r.pop("_gait", None)
    at0 = [r["stable_at_R0"] for r in rows]
    some = [r["smallest_R_stable"] for r in rows if r["smallest_R_stable"] is not None]
    verdict = "fails" if any(at0) or not some else "holds"
    cex = next((r for r in rows if r["stable_at_R0"]), None)
    summ = ", ".join(f"phi = {r['phi']}: {'none' if r['smallest_R_stable'] is None else format(r['smallest_R_stable'], '.4f') + ' m'}"
                     for r in rows)
    return claim(
        sid, statement, verdict,
        "for each virtual slope phi: the stable period-1 UVPDW gait at the largest R of the grid that has one, followed "
        "down in R by pseudo-arclength continuation to where its branch ends or loses stability (bisected to 1e-5 m); "
        "stable = every Floquet multiplier inside the unit circle; at R = 0 also a search from the default guesses (a "
        "search that finds nothing is evidence, not proof, that no gait exists)",
        {"rows": rows, "stable_gait_at_R0": any(at0),
         "summary": f"smallest R with a stable gait: {summ}"
         + ("" if cex is None else
            f"; counterexample: a stable UVPDW gait with point feet (R = 0) at phi = {cex['phi']} rad, alpha = "
            f"{cex['gait_at_smallest_R']['alpha']:.4f} rad, speed {cex['gait_at_smallest_R']['speed']:.4f} m/s, max |multiplier| "
            f"{np.max(np.abs(cex['gait_at_smallest_R']['multipliers'])):.3f}"
            + (f"; a run from a perturbed state walks {cex['R0_perturbed_run']['steps_walked']} steps back to it "
               f"(|alpha - alpha*| = {cex['R0_perturbed_run']['deviation']:.1e} rad)" if "R0_perturbed_run" in cex else "")
            + (f"; the ground pushes throughout (normal force >= {cex['R0_contact']['min_normal_force']:.1f} N, "
               f"landing impulse {cex['R0_contact']['normal_impulse']:.2f} N s, friction needed "
               f"{cex['R0_contact']['max_friction_ratio']:.2f}) and the trailing foot lifts off at "
               f"{cex['R0_contact']['trailing_lift_speed']:.3f} m/s" if "R0_contact" in cex else "")
            + "; the larger phi, the larger the smallest stable R")},
        {"params": params_record(params), "phi": list(phis), "R": R_values},
    )


# ------------------------------------------------------------------ the report

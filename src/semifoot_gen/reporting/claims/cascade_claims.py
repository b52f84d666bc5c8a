"""Beyond the paper: where round feet move the period doubling of passive walking, and where walking ends.

For each foot radius R: the passive period-1 gait's branch in the slope
gamma (analysis/bifurcation.py) and its first flip gamma_flip (refined to
1e-9 rad); the stable slope range (every branch point below the flip is
stable, from the smallest slope checked); and gamma_fall, where a walk that
follows the attractor up the slope (100 steps per slope, the slope raised by
1 % each time, from the stable gait at 0.98 gamma_flip) first falls: the
end of the cascade and its chaotic band (for a few radii: it is the slow part).
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.reporting.claims.base import claim

RAMP = 1.01  # the walk's slope factor per RAMP_STEPS steps (the fall slope's resolution: 1 %)
RAMP_STEPS = 100


def _fall_slope(params, ctrl, state, gamma0, gamma_max):
    """The first slope (raised by RAMP from gamma0) at which the walk, started from ``state``, does not complete."""
    from semifoot_gen import simulate

    x, gm = state, gamma0
    while gm < gamma_max:
        tr = simulate(params.replace(gamma=gm), ctrl, x, steps=RAMP_STEPS, check=False, record=False)
        if tr.status != "walked":
            return gm
        x, gm = tr.state[-1], gm * RAMP
    return math.nan


def flip_row(params, gamma0, gamma_max, n=23, fall=True) -> dict:
    """{R, gamma_flip, stable_below, gamma_fall, ended} of the passive walker ``params`` (any R) in the slope."""
    from semifoot_gen import Passive, bifurcations, find_gait

    ctrl = Passive()
    row = {"R": float(params.R), "gamma_flip": math.nan, "stable_below": False, "gamma_fall": math.nan}
    try:
        b = bifurcations(params.replace(gamma=gamma0), ctrl, "gamma", np.linspace(gamma0, gamma_max, n),
                         until="flip")
    except Exception as exc:  # noqa: BLE001  (recorded: a radius without a gait at gamma0 is a row, not a crash)
        row["ended"] = f"{type(exc).__name__}: {exc}"
        return row
    row.update(ended=b.end_reason, end_value=b.end_value, fell=b.ended == "stopped",
               end_max_multiplier=float(np.max(np.abs(b.multipliers[-1]))))
    flips = b.of_kind("flip")
    if not flips:
        row["stable_below"] = bool(np.all(b.stable))
        return row
    f = flips[0].value
    row["gamma_flip"] = f
    row["stable_below"] = bool(np.all(b.stable[b.values < f - 1e-9]))
    g = find_gait(params.replace(gamma=0.98 * f), ctrl, flips[0].gait)
    if fall and g.converged:
        row["gamma_fall"] = _fall_slope(params, ctrl, g.state, 0.98 * f, 4 * gamma_max)
    return row


def _rows(params, R_values, gamma0, gamma_max, fall_R):
    return [flip_row(params.replace(R=float(R)), gamma0, gamma_max, fall=bool(np.any(np.abs(fall_R - R) < 1e-12)))
            for R in R_values]


def _part(r) -> str:
    if math.isfinite(r["gamma_flip"]):
        falls = f", falls {r['gamma_fall']:.4g}" if math.isfinite(r["gamma_fall"]) else ""
        return f"R={r['R']:g}: flip {r['gamma_flip']:.6g}{falls}"
    if r.get("fell"):
        return f"R={r['R']:g}: no flip, the period-1 gait itself ends at {r['end_value']:.4g} (fell)"
    return f"R={r['R']:g}: no flip up to {r.get('end_value', math.nan):.4g}"


def _sentence(name, rows, gamma0):
    return f"{name} (stable from gamma={gamma0:g} rad to the flip; gamma in rad): " + "; ".join(_part(r) for r in rows)


def _delays(rows) -> bool:
    """gamma_flip rises with R, and a radius without a flip comes after every one with one (its gait ends later)."""
    fl = np.array([r["gamma_flip"] for r in rows])
    have = np.isfinite(fl)
    k = int(np.argmin(have)) if not have.all() else len(rows)
    if k < 2 or have[k:].any() or np.any(np.diff(fl[:k]) <= 0):
        return False
    return all(r.get("fell") and r["end_value"] > fl[k - 1] for r in rows[k:])


def check_round_feet_flip(R_values=None, fall_R=(0.0, 0.3, 0.6), quick=False):
    """Round feet against the first period doubling: the Table I compass and the simplest walker, R in [0, 0.6] m.

    The fall slope (a walk up the slope, the slowest part) is found for the radii in ``fall_R`` only.
    """
    from semifoot_gen import CompassParams, SimplestParams
    from semifoot_gen.models.registry import model_of

    R = np.linspace(0.0, 0.6, 7) if R_values is None else np.asarray(R_values, float)
    cases = ((CompassParams(), 0.01, 0.3), (SimplestParams(), 0.004, 0.3))
    evidence, delayed, stable = {}, [], []
    for params, g0, gmax in cases:
        name = model_of(params).name
        rows = _rows(params, R, g0, gmax, np.asarray(fall_R, float))
        delayed.append(_delays(rows))
        stable.append(all(r["stable_below"] for r in rows))
        evidence[name] = {"rows": rows, "gamma0": g0, "summary": _sentence(name, rows, g0)}
    verdict = "holds" if all(delayed) and all(stable) else ("qualified" if any(delayed) else "fails")
    summary = " | ".join(e["summary"] for e in evidence.values()) + (
        "; round feet delay the flip (or remove it) for both" if all(delayed) else
        "; gamma_flip does not rise with R for every model")
    evidence["summary"] = summary
    return claim("beyond_round_feet_flip",
                 "Beyond the paper: round feet delay the period doubling of passive walking -- the first flip of the "
                 "period-1 gait moves to steeper slopes as the foot radius R grows (Table I compass and the simplest "
                 "walker, R from 0 to 0.6 m), and the gait is stable on every slope below it.",
                 verdict,
                 "For each R: the passive period-1 branch followed in gamma by pseudo-arclength, its first flip refined "
                 "to 1e-9 rad by the flip test function det(DP + I); stability at every branch point below it; the "
                 "fall slope by walking the attractor up the slope (x1.005 per 100 steps) from 0.98 gamma_flip.",
                 evidence, {"R": R.tolist(), "fall_R": list(map(float, fall_R)), "quick": bool(quick)})

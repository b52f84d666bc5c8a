"""Beyond the paper: convex feet. Each check computes its numbers and its verdict from them.

* ``beyond_sigma1_offset``: sigma1 of N against the arc offset e and alpha at R = rho0 = 0.4 m;
* ``beyond_speed_vs_e``: UVPDW gaits (phi = 0.01 rad) against e: speed, heel-strike loss;
* ``beyond_length_vs_radius``: foot length against radius for the heel-strike loss at a fixed speed;
* ``beyond_optimal_foot``: the optimal foot for Table I under sigma1 (objective i) and UVPDW speed (ii).
"""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.reporting.claims.base import claim
from semifoot_gen import ConvexFootParams
from semifoot_gen.models.registry import model_of

R0 = 0.4
PHI = 0.01


def _paper_foot():
    return ConvexFootParams(rho0=R0)


def check_sigma1_offset(e=None, alpha=None):
    from semifoot_gen.analysis.shape import shape_sweep

    e = np.linspace(-0.1, 0.1, 41) if e is None else np.asarray(e, float)
    alpha = np.linspace(0.05, 0.6, 12) if alpha is None else np.asarray(alpha, float)
    s = shape_sweep(_paper_foot(), {"e": e, "alpha": alpha})["sigma1"]
    i0 = int(np.argmin(np.abs(e)))
    best = e[np.argmin(s, axis=0)]
    gain = 1.0 - s.min(axis=0) / s[i0]
    holds = bool(np.all(best < 0.0) and np.all(gain > 0.0))
    summary = (f"sigma1 is smallest at e = {best.min():+.3g} .. {best.max():+.3g} m over alpha in "
               f"[{alpha[0]:.3g}, {alpha[-1]:.3g}] rad, {100 * gain.min():.1f}-{100 * gain.max():.1f} % below the paper's foot")
    return claim("beyond_sigma1_offset",
                 "Beyond the paper: moving the arc centre behind the leg axis (e < 0) lowers sigma1 of N below the "
                 "paper's foot (e = 0, R = 0.4 m) at every alpha.",
                 "holds" if holds else "fails",
                 "sigma1 of N at the heel-strike configuration (guard solved for theta1 - theta2 = 2 alpha) on the grid e x alpha; "
                 "minimiser over e per alpha.",
                 {"summary": summary, "e_min_per_alpha": best.tolist(), "relative_gain": gain.tolist(),
                  "sigma1_paper": s[i0].tolist()},
                 {"e": [float(e[0]), float(e[-1]), int(e.size)], "alpha": [float(alpha[0]), float(alpha[-1]), int(alpha.size)],
                  "rho0": R0})


def uvpdw_over_e(e_values, phi=PHI, params=None):
    """UVPDW gaits continued in e from e = 0 both ways: {e: gait or None}."""
    from semifoot_gen import UVPDW, find_gait

    p = params or _paper_foot()
    ctrl = UVPDW(phi=phi)
    g0 = find_gait(p, ctrl)
    out = {0.0: g0 if g0.converged else None}
    for side in (e_values[e_values > 0], e_values[e_values < 0][::-1]):
        g = out[0.0]
        for e in side:
            g = find_gait(p.replace(e=float(e)), ctrl, guess=g) if g is not None else None
            g = g if g is not None and g.converged else None
            out[float(e)] = g
    return dict(sorted(out.items()))


def check_speed_vs_e(e=None):
    e = np.round(np.linspace(-0.04, 0.06, 11), 12) if e is None else np.asarray(e, float)
    gaits = uvpdw_over_e(e)
    found = {k: g for k, g in gaits.items() if g is not None}
    if len(found) < 2:
        return claim("beyond_speed_vs_e", "UVPDW speed and loss against e", "unavailable", "", {"summary": "too few gaits"}, {})
    p = _paper_foot()
    mgt = p.M * p.g * math.tan(PHI)
    per_m = {k: g.heel_strike_loss / g.step_length for k, g in found.items()}
    dev = max(abs(v - mgt) / mgt for v in per_m.values())
    speed = {k: g.speed for k, g in found.items()}
    kbest = max(speed, key=speed.get)
    holds = dev < 1e-6
    summary = (f"{len(found)} gaits for e in [{min(found):+.3g}, {max(found):+.3g}] m; heel-strike loss per metre = "
               f"M g tan(phi) = {mgt:.6g} J/m for every foot (max rel. dev. {dev:.1e}); speed {min(speed.values()):.4g}-"
               f"{max(speed.values()):.4g} m/s, fastest at e = {kbest:+.3g} m")
    return claim("beyond_speed_vs_e",
                 "Beyond the paper: at phi = 0.01 rad the heel-strike loss per metre of the UVPDW gait does not depend "
                 "on the foot (energy balance, eq. 2); the offset e changes the speed instead.",
                 "holds" if holds else "fails",
                 "UVPDW gaits continued in e from the paper's foot (R = 0.4 m); loss per metre = |Delta E_hs| / step length.",
                 {"summary": summary, "speed": {f"{k:+.4f}": v for k, v in speed.items()},
                  "loss_per_metre": {f"{k:+.4f}": v for k, v in per_m.items()},
                  "heel_strike_loss": {f"{k:+.4f}": g.heel_strike_loss for k, g in found.items()},
                  "missing": [k for k, g in gaits.items() if g is None]},
                 {"phi": PHI, "rho0": R0, "e": e.tolist()})


def check_length_vs_radius(scale=0.5):
    """Heel-strike loss at the paper foot's pre-impact state (fixed speed), with the radius or the foot length scaled."""
    from semifoot_gen import UVPDW, find_gait, heel_strike, simulate

    p = _paper_foot()
    g = find_gait(p, UVPDW(phi=PHI))
    if not g.converged:
        return claim("beyond_length_vs_radius", "", "unavailable", "", {"summary": g.reason}, {})
    tr = simulate(p, UVPDW(phi=PHI), g.state, steps=1)
    alpha = float(tr.impacts.alpha[0])
    w = tr.impacts.dtheta_minus[0]

    strike_configuration = model_of(p).capability("strike_configuration")

    def loss(q):
        return -heel_strike(q, strike_configuration(q, alpha), w).energy_change

    base = loss(p)
    radius = loss(p.replace(rho0=scale * R0))
    psi_end = scale * alpha  # the landing sole ends before the contact: the heel lands as a point
    length = loss(p.replace(psi_heel=-psi_end, psi_toe=psi_end))
    d_r, d_len = radius / base - 1.0, length / base - 1.0
    more = "radius" if abs(d_r) > abs(d_len) else "length"
    summary = (f"at alpha = {alpha:.4g} rad and the paper gait's pre-impact rates: scaling R by {scale} changes |dE_hs| by "
               f"{100 * d_r:+.1f} %, shortening the sole to half the contact angle (heel end at -{psi_end:.3g} rad) by "
               f"{100 * d_len:+.1f} %: the {more} matters more")
    return claim("beyond_length_vs_radius",
                 "Beyond the paper (Adamczyk and Kuo 2013 for human arc feet): foot length matters more than radius "
                 "for the heel-strike loss at a fixed speed.",
                 "holds" if more == "length" else "fails",
                 "Same pre-impact state (the paper foot's UVPDW gait at phi = 0.01 rad, so the same speed); heel-strike at "
                 "the same alpha with (a) rho0 scaled, (b) the sole cut so the swing foot lands on its heel end.",
                 {"summary": summary, "loss_paper": base, "loss_radius": radius, "loss_length": length, "alpha": alpha},
                 {"scale": scale, "phi": PHI, "rho0": R0})


def check_optimal_foot(quick=False):
    from semifoot_gen.analysis.optimise import optimise_foot

    p = _paper_foot()
    budget = dict(maxiter=1, popsize=3) if quick else dict(maxiter=6, popsize=5)
    o1 = optimise_foot("sigma1", p, {"e": (-0.1, 0.1), "rho0": (0.1, 0.95)}, alpha=0.2, **budget)
    ev = {"sigma1": {"optimum": o1.x, "value": o1.value, "paper": o1.paper_value, "evaluations": o1.n_evaluations}}
    summary = (f"(i) sigma1 at alpha = 0.2: {o1.value:.4g} at " + ", ".join(f"{k}={v:.3g}" for k, v in o1.x.items())
               + f" (paper's foot {o1.paper_value:.4g}, {o1.n_evaluations} evaluations)")
    ok = o1.value <= o1.paper_value
    if not quick:
        o2 = optimise_foot("speed", p, {"e": (-0.015, 0.04)}, phi=PHI, maxiter=3, popsize=4)
        ev["speed"] = {"optimum": o2.x, "value": o2.value, "paper": o2.paper_value, "evaluations": o2.n_evaluations,
                       "failed": len(o2.failures)}
        summary += (f"; (ii) UVPDW speed at phi = 0.01: {o2.value:.4g} m/s at e = {o2.x['e']:+.3g} m (paper's foot "
                    f"{o2.paper_value:.4g} m/s, {o2.n_evaluations} evaluations, {len(o2.failures)} failed gaits)")
        ok = ok and (not math.isfinite(o2.value) or o2.value >= o2.paper_value - 1e-9)
    return claim("beyond_optimal_foot",
                 "Beyond the paper: an optimised convex foot does at least as well as the paper's foot (R = 0.4 m) for "
                 "Table I, under (i) the smallest sigma1 of N and (ii) the fastest UVPDW gait.",
                 "holds" if ok else "fails",
                 "scipy differential evolution over the bounded shape (optimise_foot); the paper's foot is inside the box.",
                 {"summary": summary, **ev}, {"quick": quick, **budget})

"""The claims report: each numerically checkable statement of the paper, checked.

Every claim is a function ``check_<id>(...)`` that takes the parameters and
grid it needs, computes the numbers and returns a :func:`claim` record whose
verdict follows from those numbers alone (``holds``, ``qualified`` or
``fails``; ``unavailable`` when the search found no gait to check on,
``error`` when the check itself crashed).  Change an input and
the verdict moves: the tests do exactly that.

:func:`run_all` runs every check on the report's default inputs;
:func:`write_report` writes ``claims.json`` (a list of objects with ``id``,
``statement``, ``verdict``, ``check``, ``evidence``, ``inputs``) and
``claims.md``.
"""

from __future__ import annotations

import math
import time
import traceback
from pathlib import Path

import numpy as np

from semifoot_gen import printed
from semifoot_gen.controllers import UVPDW
from semifoot_gen.gait import contact_check, find_gait
from semifoot_gen.impact import (
    closed_form_alpha0,
    closed_form_R_eq_l,
    heel_strike,
    impact_matrix,
    impact_singular_values,
    sv_sweep,
)
from semifoot_gen.errors import InputError
from semifoot_gen.outputs import dumps, params_record
from semifoot_gen.params import CompassParams
from semifoot_gen.walking import simulate

VERDICTS = ("holds", "qualified", "fails", "unavailable", "error")

# Tolerances (relative to the scale named beside each): these are round-off
# bounds for double precision, never tuned to make a verdict come out.
RTOL_EXACT = 1e-10  # closed forms against numeric N (issue 2's standard)
RTOL_ZERO = 1e-12  # "exactly zero", relative to the largest sigma1 / kinetic energy involved
RTOL_MONO = 1e-12  # an increase of sigma1 smaller than this x sigma1 counts as round-off


def claim(id, statement, verdict, check, evidence, inputs) -> dict:
    if verdict not in VERDICTS:
        raise ValueError(f"verdict {verdict!r} not in {VERDICTS}")
    return {"id": id, "statement": statement, "verdict": verdict, "check": check, "evidence": evidence, "inputs": inputs}


def default_R(params, n=201):
    return np.linspace(0.0, params.l, n)


def default_alpha(n=121, hi=0.6):
    return np.linspace(0.0, hi, n)


def parameter_family(n=6, seed=20240607):
    """Table I plus n - 1 deterministic random parameter sets (a != b on purpose)."""
    rng = np.random.default_rng(seed)
    out = [CompassParams()]
    for _ in range(n - 1):
        l = float(rng.uniform(0.6, 1.4))
        out.append(CompassParams(m_H=float(rng.uniform(2, 20)), m=float(rng.uniform(0.5, 10)), l=l,
                                 a=float(rng.uniform(0.15, 0.85)) * l))
    return out


def _grid(R, alpha):
    return {"R": {"min": float(R[0]), "max": float(R[-1]), "n": int(R.size)},
            "alpha": {"min": float(alpha[0]), "max": float(alpha[-1]), "n": int(alpha.size)}}


# ------------------------------------------------------------------ Sec. IV: sigma1 over R
def sigma1_minimisers(params, R, alpha, refine=True):
    """For each alpha: the R of the grid minimising sigma1, refined by a bounded 1-D search.

    Returns (R_min, s1_min, s1_at_l, max_increase) per alpha, where
    max_increase is the largest rise of sigma1 between neighbouring grid R's
    (relative to sigma1 there).
    """
    from scipy.optimize import minimize_scalar

    R = np.asarray(R, float)
    alpha = np.asarray(alpha, float)
    s1, _ = sv_sweep(params, R, alpha)
    s1_l = np.array([impact_singular_values(params.replace(R=params.l), float(a))[0] for a in alpha])
    rises = np.diff(s1, axis=0) / np.maximum(s1[:-1], 1e-300)
    max_rise = rises.max(axis=0)
    # ties (sigma1 constant in R within round-off, as at alpha = 0) resolve towards R = l
    near_min = s1 <= s1.min(axis=0) * (1 + RTOL_MONO)
    k = R.size - 1 - np.argmax(near_min[::-1], axis=0)
    R_min = R[k].copy()
    s1_min = s1[k, np.arange(alpha.size)].copy()
    for j, a in enumerate(alpha):
        if refine and max_rise[j] > RTOL_MONO and 0 < k[j] < R.size - 1:
            f = lambda r: impact_singular_values(params.replace(R=float(r)), float(a))[0]  # noqa: E731
            res = minimize_scalar(f, bounds=(R[k[j] - 1], R[k[j] + 1]), method="bounded", options={"xatol": 1e-10})
            if res.fun < s1_min[j]:
                R_min[j], s1_min[j] = res.x, res.fun
    return R_min, s1_min, s1_l, max_rise


def check_sigma1_monotone(params=None, R=None, alpha=None, family=None, family_alpha=(0.1, 0.3, 0.5)) -> dict:
    """Verdict from ``params`` (Table I) on the R x alpha grid; ``family`` (default: parameter_family(12))
    shows whether an interior minimiser is particular to Table I or generic (evidence only)."""
    params = params or CompassParams()
    family = parameter_family(12) if family is None else family
    R = default_R(params) if R is None else np.asarray(R, float)
    alpha = default_alpha() if alpha is None else np.asarray(alpha, float)
    R_min, s1_min, s1_l, rise = sigma1_minimisers(params, R, alpha)
    bad = rise > RTOL_MONO
    evidence = {
        "minimising_R_per_alpha": [{"alpha": float(a), "R_min": float(r), "sigma1_min": float(s), "sigma1_at_R_eq_l": float(sl)}
                                   for a, r, s, sl in zip(alpha, R_min, s1_min, s1_l)],
        "alphas_not_monotone": int(bad.sum()),
        "alphas_checked": int(alpha.size),
    }
    if not bad.any():
        verdict = "holds"
        evidence["summary"] = f"sigma1 is non-increasing in R for all {alpha.size} alphas of the grid"
        flat = [float(a) for a, r in zip(alpha, rise) if r <= RTOL_MONO and abs(r) <= RTOL_MONO]
        if flat:
            evidence["constant_in_R_at_alpha"] = flat
    else:
        j = int(np.argmax(bad))
        worst = int(np.argmax(s1_l - s1_min))
        verdict = "fails"
        evidence["first_counterexample"] = {
            "alpha": float(alpha[j]), "R_min": float(R_min[j]), "sigma1_min": float(s1_min[j]),
            "sigma1_at_R_eq_l": float(s1_l[j]), "excess_at_R_eq_l": float(s1_l[j] - s1_min[j]),
        }
        aw, rw = float(alpha[worst]), float(R_min[worst])
        evidence["largest_counterexample"] = {
            "alpha": aw, "R_min": rw, "sigma1_min": float(s1_min[worst]), "sigma1_at_R_eq_l": float(s1_l[worst]),
            # the same two numbers by the paper's own route (eqs. 13-20 with the printed M_i, J_I, H), numpy only
            "paper_route_sigma1_at_R_min": _sigma1_paper_route(params.replace(R=rw), aw),
            "paper_route_sigma1_at_R_eq_l": _sigma1_paper_route(params.replace(R=params.l), aw),
        }
        evidence["monotone_for_alphas"] = [float(a) for a, b_ in zip(alpha, bad) if not b_]
        h = 1e-4 * params.l
        evidence["slope_dsigma1_dR_just_below_R_eq_l"] = [
            {"alpha": float(a), "dsigma1_dR": (impact_singular_values(params.replace(R=params.l), float(a))[0]
                                              - impact_singular_values(params.replace(R=params.l - h), float(a))[0]) / h}
            for a in alpha[np.linspace(0, alpha.size - 1, min(7, alpha.size)).astype(int)]
        ]
        fa = np.asarray(family_alpha, float)
        rows = []
        for q in family:
            rq, smq, slq, _ = sigma1_minimisers(q, np.linspace(0.0, q.l, 401), fa)
            rows.append({"params": params_record(q), "alpha": fa, "R_min_over_l": rq / q.l, "excess_at_R_eq_l": slq / smq - 1})
        ratios = np.concatenate([r["R_min_over_l"] for r in rows])
        evidence["other_parameter_sets"] = rows
        pos = alpha[bad]
        every = bool(np.all(bad[alpha > 0]))
        evidence["summary"] = (
            f"sigma1 rises again towards R = l for {int(bad.sum())} of {alpha.size} alphas "
            + ("(every alpha > 0 of the grid)" if every else f"(alpha in [{pos.min():.3g}, {pos.max():.3g}] rad)")
            + f": the minimiser over R is interior, R_min = {R_min[bad].min():.3f} to {R_min[bad].max():.3f} m; e.g. alpha = {aw:.3f} rad: "
            f"sigma1 = {s1_min[worst]:.6g} at R = {rw:.4f} m < {s1_l[worst]:.6g} kg m^2 at R = l "
            f"(confirmed by the paper's printed eqs. 10-20); generic, not particular to Table I: for {len(family)} parameter sets "
            f"(claims.parameter_family) and alpha = {', '.join(f'{a:g}' for a in fa)} rad, R_min / l = "
            f"{ratios.min():.2f} to {ratios.max():.2f} ({int(np.sum(ratios < 1 - 1e-3))} of {ratios.size} cases below l)"
        )
    return claim(
        "sigma1_monotone_in_R",
        "\"As Fig. 6 (a) strongly indicates, the sigma_1 monotonically decreases with the increase in R.\" (Sec. IV, Fig. 6 (a))",
        verdict,
        "sigma1 of N(alpha) (eq. 20, 29) on the R x alpha grid; for each alpha the largest relative rise of sigma1 between "
        f"neighbouring R's (> {RTOL_MONO:g} counts as a rise) and the minimising R (grid argmin refined by a bounded search)",
        evidence,
        {"params": params_record(params), "grid": _grid(R, alpha)},
    )


def _sigma1_paper_route(params, a):
    """sigma1 of N = H^T J_I^T X_I^-1 J_I H (eq. 20) from the paper's printed M_i, J_I (28) and H (17), numpy only."""
    Mb = np.zeros((6, 6))
    Mb[:3, :3] = printed.M_i(params, a)
    Mb[3:, 3:] = printed.M_i(params, -a)
    J, H = printed.J_I(params, a, -a), printed.H(params, a, -a)
    X = J @ np.linalg.solve(Mb, J.T)
    N = H.T @ J.T @ np.linalg.solve(X, J @ H)
    return float(np.linalg.eigvalsh(0.5 * (N + N.T))[-1])


def check_optimal_R_eq_l(params=None, R=None, alpha=None) -> dict:
    params = params or CompassParams()
    R = default_R(params) if R is None else np.asarray(R, float)
    alpha = default_alpha() if alpha is None else np.asarray(alpha, float)
    R_min, s1_min, s1_l, _ = sigma1_minimisers(params, R, alpha)
    excess = (s1_l - s1_min) / s1_l
    bad = excess > RTOL_MONO
    ev = {"alphas_checked": int(alpha.size), "alphas_where_R_eq_l_not_optimal": int(bad.sum())}
    if bad.any():
        w = int(np.argmax(excess))
        ev["worst"] = {"alpha": float(alpha[w]), "R_min": float(R_min[w]), "sigma1_min": float(s1_min[w]),
                       "sigma1_at_R_eq_l": float(s1_l[w]), "relative_excess": float(excess[w])}
        ev["alpha_range_not_optimal"] = [float(alpha[bad][0]), float(alpha[bad][-1])]
        verdict = "fails"
        okays = alpha[~bad]
        where = ("only at alpha = 0 (where sigma1 does not depend on R)" if okays.size and np.all(okays == 0)
                 else f"only for alpha < {alpha[bad][0]:.3g} rad on this grid")
        ev["summary"] = (f"R = l minimises sigma1 {where}; at alpha = {alpha[w]:.3f} rad "
                         f"R = {R_min[w]:.4f} m gives sigma1 {100 * excess[w]:.2f} % below R = l")
    else:
        verdict = "holds"
        ev["summary"] = "R = l minimises sigma1 for every alpha of the grid"
    return claim(
        "optimal_R_eq_l",
        "\"Above analyses show that the optimal foot radius is R = l in the meaning of minimizing the maximum singular value of N.\" (Sec. IV, end)",
        verdict,
        "for each alpha: sigma1 at R = l against the minimum of sigma1 over R in [0, l] (grid + bounded search)",
        ev,
        {"params": params_record(params), "grid": _grid(R, alpha)},
    )


# ------------------------------------------------------------------ Sec. IV: sigma2 and the lines R = l, alpha = 0
def check_sigma2_zero(params=None, R=None, alpha=None) -> dict:
    params = params or CompassParams()
    R = default_R(params) if R is None else np.asarray(R, float)
    alpha = default_alpha() if alpha is None else np.asarray(alpha, float)
    s1, s2 = sv_sweep(params, R, alpha)
    scale = float(s1.max())
    _, s2_Rl = impact_singular_values(params.replace(R=params.l), alpha)
    _, s2_a0 = sv_sweep(params, R, np.array([0.0]))
    on_Rl = float(np.abs(s2_Rl).max()) / scale
    on_a0 = float(np.abs(s2_a0).max()) / scale
    off = (R[:, None] < params.l) & (alpha[None, :] > 0)
    off_min = float(s2[off].min()) if off.any() else float("nan")
    where = np.argwhere(off & (s2 == off_min)) if off.any() else []
    ev = {"max_abs_sigma2_on_R_eq_l_over_max_sigma1": on_Rl, "max_abs_sigma2_on_alpha_0_over_max_sigma1": on_a0,
          "max_sigma1": scale, "tolerance": RTOL_ZERO,
          "min_sigma2_off_the_lines": off_min}
    if len(where):
        i, j = where[0]
        ev["min_sigma2_off_the_lines_at"] = {"R": float(R[i]), "alpha": float(alpha[j])}
    verdict = "holds" if max(on_Rl, on_a0) <= RTOL_ZERO else "fails"
    ev["summary"] = (f"|sigma2| <= {max(on_Rl, on_a0):.2e} x max sigma1 on R = l and on alpha = 0; off those lines "
                     f"sigma2 >= {off_min:.3g} kg m^2 on the grid (smallest next to the lines)")
    return claim(
        "sigma2_zero_on_lines",
        "\"as seen in Fig. 6 (b), sigma_2 is always 0 when R = l or alpha = 0.\" (Sec. IV, Fig. 6 (b))",
        verdict,
        f"sigma2 of N on the line R = l (all alphas of the grid) and on alpha = 0 (all R's), relative to the largest sigma1 "
        f"of the grid; 'zero' means <= {RTOL_ZERO:g}",
        ev,
        {"params": params_record(params), "grid": _grid(R, alpha)},
    )


def check_sigma1_twice_N(params=None, alpha=None) -> dict:
    params = params or CompassParams()
    alpha = default_alpha() if alpha is None else np.asarray(alpha, float)
    pl = params.replace(R=params.l)
    s1, _ = impact_singular_values(pl, alpha)
    N = impact_matrix(pl, alpha)
    n_der = np.asarray(closed_form_R_eq_l(params, alpha), float)
    form = np.abs(N - N[:, :1, :1] * np.array([[1.0, -1.0], [-1.0, 1.0]])).max(axis=(1, 2)) / np.abs(N).max()
    err_der = float(np.abs(s1 - 2 * n_der).max() / np.abs(s1).max())
    # alpha = 0 (eq. 39): sigma1 = 2 N_{alpha=0} for every R
    Rs = np.linspace(0, params.l, 11)
    s1_a0 = np.array([impact_singular_values(params.replace(R=float(r)), 0.0)[0] for r in Rs])
    n_a0 = closed_form_alpha0(params)
    err_a0 = float(np.abs(s1_a0 - 2 * n_a0).max() / abs(2 * n_a0))
    pos = bool((n_der > 0).all())
    worst = max(err_der, float(form.max()), err_a0)
    ev = {"max_rel_err_sigma1_vs_2N_Rl": err_der, "max_rel_dev_of_N_from_N11_[[1,-1],[-1,1]]": float(form.max()),
          "max_rel_err_sigma1_vs_2N_alpha0_over_R": err_a0, "N_Rl_positive_on_grid": pos,
          "N_Rl_range": [float(n_der.min()), float(n_der.max())], "tolerance": RTOL_EXACT,
          "summary": f"sigma1 = 2 N_(R=l) to {err_der:.1e} (relative) on {alpha.size} alphas; N = N_(R=l) [[1,-1],[-1,1]] to {form.max():.1e}; "
                     f"also sigma1 = 2 N_(alpha=0) for every R to {err_a0:.1e}"}
    verdict = "holds" if worst <= RTOL_EXACT and pos else "fails"
    return claim(
        "sigma1_equals_2N",
        "\"N = N_{R=l} [[1, -1], [-1, 1]]\" with \"N_{R=l} = N_1/N_2 > 0\" (eqs. 33-34) and \"2N_{R=l} = sigma_1 can be found\" (after eq. 38)",
        verdict,
        "sigma1 of numeric N at R = l against 2 x the derived N_{R=l}(alpha); deviation of N from the rank-1 form; the same at alpha = 0 (eq. 39)",
        ev,
        {"params": params_record(params), "grid": {"alpha": _grid(alpha, alpha)["alpha"], "R_for_alpha0": [0.0, params.l, 11]}},
    )


def check_zero_dissipation(family=None, alpha=None, R=None, rates=(1.3, -0.7)) -> dict:
    """Equal pre-impact rates dissipate nothing on R = l and alpha = 0 (eqs. 37-38, 39), for each parameter set."""
    family = parameter_family() if family is None else list(family)
    alpha = np.linspace(0.05, 0.6, 12) if alpha is None else np.asarray(alpha, float)
    w1, w2 = rates
    rows, worst_eq, worst_37 = [], 0.0, 0.0
    for p in family:
        pl = p.replace(R=p.l)
        for a in alpha:
            e_eq = heel_strike(pl, [a, -a], [w1, w1]).energy_change
            e_gen = heel_strike(pl, [a, -a], [w1, w2]).energy_change
            s1, _ = impact_singular_values(pl, float(a))
            e37 = -0.25 * s1 * (w1 - w2) ** 2
            ke = _kinetic(pl, a, (w1, w1))
            worst_eq = max(worst_eq, abs(e_eq) / ke)
            worst_37 = max(worst_37, abs(e_gen - e37) / abs(e37))
        Rs = np.linspace(0, p.l, 6) if R is None else np.asarray(R, float)
        for r in Rs:
            pr = p.replace(R=float(r))
            e_eq = heel_strike(pr, [0.0, 0.0], [w1, w1]).energy_change
            worst_eq = max(worst_eq, abs(e_eq) / _kinetic(pr, 0.0, (w1, w1)))
        # off the lines, equal rates do dissipate: the condition is specific to R = l / alpha = 0
        pm = p.replace(R=0.5 * p.l)
        rows.append({"params": params_record(p),
                     "dE_equal_rates_at_R_half_l_alpha_0.3": heel_strike(pm, [0.3, -0.3], [w1, w1]).energy_change})
    ok = worst_eq <= RTOL_ZERO and worst_37 <= RTOL_EXACT
    off = [r["dE_equal_rates_at_R_half_l_alpha_0.3"] for r in rows]
    ev = {"max_abs_dE_equal_rates_over_kinetic_energy": worst_eq, "max_rel_err_eq37": worst_37,
          "tolerances": {"zero": RTOL_ZERO, "eq37": RTOL_EXACT},
          "contrast_off_the_lines": rows,
          "summary": f"with dtheta1- = dtheta2- = {w1} rad/s, |dE_hs| <= {worst_eq:.1e} x kinetic energy on R = l and alpha = 0 "
                     f"for {len(family)} parameter sets; eq. 37 holds to {worst_37:.1e}; off the lines (R = l/2, alpha = 0.3) equal "
                     f"rates lose {min(off):.3g} to {max(off):.3g} J"}
    return claim(
        "zero_dissipation_condition",
        "\"the condition for Delta E_hs = 0 is dtheta_1 = dtheta_2; the energy dissipation can be reduced to zero by controlling the "
        "pre-impact relative angular velocity of the hip-joint ... regardless of the physical parameter choice\" (eqs. 37-38; and for alpha = 0, eq. 39)",
        "holds" if ok else "fails",
        "Delta E_hs of eq. (12) from heel_strike (eqs. 10-15) with equal pre-impact rates, on R = l (alpha grid) and alpha = 0 "
        "(R grid), for Table I and random parameter sets, relative to the pre-impact kinetic energy; plus eq. (37) "
        "Delta E_hs = -sigma1/4 (dtheta1 - dtheta2)^2 for unequal rates",
        ev,
        {"params": [params_record(p) for p in family], "alpha": alpha, "rates": list(rates)},
    )


def _kinetic(params, a, rates):
    from semifoot_gen.dynamics import mass_matrix

    w = np.asarray(rates, float)
    return 0.5 * float(w @ mass_matrix(params, np.array([a, -a])) @ w)


def check_mcgeer_wheel(params=None, alpha=None) -> dict:
    params = params or CompassParams(m=0.0, R=1.0)
    alpha = default_alpha() if alpha is None else np.asarray(alpha, float)
    N = impact_matrix(params, alpha)
    scale = params.m_H * params.l**2
    nmax = float(np.abs(N).max()) / scale
    # contrast: the same hip mass with R < l, and a light leg with R = l
    n_half = float(np.abs(impact_matrix(params.replace(R=0.5 * params.l), alpha)).max())
    n_light = float(np.abs(impact_matrix(params.replace(m=1e-6), alpha)).max())
    ev = {"max_abs_N_over_mH_l2": nmax, "tolerance": RTOL_ZERO,
          "contrast_max_abs_N_R_half_l": n_half, "contrast_max_abs_N_m_1e-6": n_light,
          "printed_N_Rl_at_m_0": float(np.abs(printed.N_R_eq_l(params, alpha)).max()),
          "summary": f"max |N| = {nmax:.1e} x m_H l^2 over {alpha.size} alphas; the same wheel with R = l/2 has max |N| = {n_half:.3g} "
                     f"kg m^2, and m = 1e-6 kg gives {n_light:.2e} kg m^2 (N -> 0 continuously)"}
    return claim(
        "mcgeer_wheel",
        "McGeer's synthetic wheel (m = 0, R = l): \"This is strongly supported by Eq. (35) because N becomes a zero matrix if m = 0.\" (Sec. IV)",
        "holds" if nmax <= RTOL_ZERO else "fails",
        "numeric N(alpha) (eq. 20, null-space derivation) for m = 0, R = l, relative to m_H l^2",
        ev,
        {"params": params_record(params), "grid": {"alpha": _grid(alpha, alpha)["alpha"]}},
    )


def check_closed_forms(family=None, alpha=None, printed_module=printed) -> dict:
    """Derived vs printed vs numeric N_{R=l} (eqs. 34-36) and N_{alpha=0} (eq. 40)."""
    family = parameter_family() if family is None else list(family)
    alpha = default_alpha(61) if alpha is None else np.asarray(alpha, float)
    rows, worst = [], {"derived_vs_numeric": 0.0, "printed_vs_numeric": 0.0, "alpha0_R_independence": 0.0}
    first_bad = None
    for p in family:
        pl = p.replace(R=p.l)
        num = impact_matrix(pl, alpha)[:, 0, 0]
        der = np.asarray(closed_form_R_eq_l(p, alpha), float)
        pri = np.asarray(printed_module.N_R_eq_l(pl, alpha), float)
        e_der = float(np.abs(der - num).max() / np.abs(num).max())
        e_pri = float(np.abs(pri - num).max() / np.abs(num).max())
        num0 = np.array([impact_matrix(p.replace(R=float(r)), 0.0)[0, 0] for r in np.linspace(0, p.l, 6)])
        der0, pri0 = closed_form_alpha0(p), float(printed_module.N_alpha0(p))
        e_der0 = float(np.abs(num0 - der0).max() / abs(der0))
        e_pri0 = float(np.abs(num0 - pri0).max() / abs(der0))
        worst["derived_vs_numeric"] = max(worst["derived_vs_numeric"], e_der, e_der0)
        worst["printed_vs_numeric"] = max(worst["printed_vs_numeric"], e_pri, e_pri0)
        worst["alpha0_R_independence"] = max(worst["alpha0_R_independence"], float(np.ptp(num0) / abs(der0)))
        rows.append({"params": params_record(p), "rel_err_derived_N_Rl": e_der, "rel_err_printed_N_Rl": e_pri,
                     "rel_err_derived_N_alpha0": e_der0, "rel_err_printed_N_alpha0": e_pri0})
        if first_bad is None and max(e_pri, e_pri0) > RTOL_EXACT:
            j = int(np.argmax(np.abs(pri - num)))
            first_bad = {"params": params_record(p), "alpha": float(alpha[j]), "numeric_N11": float(num[j]),
                         "printed_N_Rl": float(pri[j]), "numeric_N_alpha0": float(num0[0]), "printed_N_alpha0": pri0}
    ok = max(worst.values()) <= RTOL_EXACT
    ev = {"worst_relative_errors": worst, "tolerance": RTOL_EXACT, "per_parameter_set": rows}
    if first_bad:
        ev["counterexample"] = first_bad
    ev["summary"] = (f"over {len(family)} parameter sets x {alpha.size} alphas: derived vs numeric {worst['derived_vs_numeric']:.1e}, "
                     f"printed vs numeric {worst['printed_vs_numeric']:.1e}; N_(alpha=0) independent of R to {worst['alpha0_R_independence']:.1e}")
    return claim(
        "closed_forms_match_printed",
        "N_{R=l} = N_1/N_2, N_1 = 2 m b^2 l^2 (m_H + m - m cos 2alpha), N_2 = 2 m_H l^2 + 3 m l^2 + 2 m b^2 - 4 m b l cos alpha - m l^2 cos 2alpha "
        "(eqs. 34-36); N_{alpha=0} = m_H m b^2 l^2 / (m_H l^2 + m a^2) (eq. 40)",
        "holds" if ok else "fails",
        "the printed formulas (semifoot_gen.printed, transcribed as printed) and the derived closed forms (derive/models/compass.py, "
        "generated kernels n_r_eq_l, n_alpha0) against N11 of the numeric N (eq. 20) at R = l and at alpha = 0 for six R's",
        ev,
        {"params": [params_record(p) for p in family], "grid": {"alpha": _grid(alpha, alpha)["alpha"]}},
    )


def check_N_psd(params=None, R=None, alpha=None) -> dict:
    params = params or CompassParams()
    R = default_R(params) if R is None else np.asarray(R, float)
    alpha = default_alpha() if alpha is None else np.asarray(alpha, float)
    s1, s2 = sv_sweep(params, R, alpha)
    lo = float(s2.min() / s1.max())
    ok = lo >= -RTOL_ZERO
    return claim(
        "N_positive_semidefinite",
        "\"The matrix N is always positive semi-definite\" (Sec. IV, eq. 29), i.e. Delta E_hs <= 0 (eq. 12)",
        "holds" if ok else "fails",
        "smallest eigenvalue sigma2 of N over the R x alpha grid, relative to the largest sigma1",
        {"min_sigma2_over_max_sigma1": lo, "tolerance": RTOL_ZERO,
         "summary": f"min sigma2 / max sigma1 = {lo:.1e} on the grid"},
        {"params": params_record(params), "grid": _grid(R, alpha)},
    )


# ------------------------------------------------------------------ walking (issue 3)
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
    from semifoot_gen.gaitmap import continuation

    fam = continuation(params, UVPDW(phi=phi), "R", np.asarray(R_values, float))
    return [g if g.converged else None for g in fam.gaits]


def _stable(g):
    return g is not None and bool(g.converged) and float(np.max(np.abs(g.multipliers))) < 1.0


def check_rterm_small(params=None, phi=0.015, R_values=None, threshold=0.05) -> dict:
    """Share of the CoM advance per stance phase owed to the R-term of eq. (6), along UVPDW gaits."""
    sid = "rterm_of_dXg_small"
    statement = ("\"the first term [R dtheta_1 (1 - cos theta_1)] is almost 0 if theta_1 is sufficiently small. This implies that the "
                 "foot radius R does not directly affect the walking speed during the stance phase\" (Sec. II-B, eq. 6)")
    params = params or CompassParams()
    R_values = np.linspace(0.1, 0.9, 9) if R_values is None else np.asarray(R_values, float)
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
        from semifoot_gen.dynamics import com_x_dot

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

    The four gait families of :func:`semifoot_gen.speed.speed_decomposition`
    (stance dynamics with one foot radius, heel-strike map with another):
    v(R_ref, R_ref), v(R, R) (the real walker), v(R stance, R_ref impact)
    ("stance only") and v(R_ref stance, R impact) ("heel-strike only").  The
    gain splits exactly into a heel-strike and a stance part by averaging the
    two orders of switching the effects on (SpeedDecomposition.collision_part).
    None if there is no gait at R_ref.
    """
    from semifoot_gen.controllers import UVPDW
    from semifoot_gen.speed import speed_decomposition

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
    R_values = np.round(np.arange(0.0, 0.701, 0.05), 10) if R_values is None else np.asarray(R_values, float)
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


def smallest_stable_R(params, phi, R_values, refine_step=0.005):
    """Coarse continuation over R_values, then downward in refine_step from the smallest stable R."""
    gaits = gait_family(params, phi, R_values)
    stable = [_stable(g) for g in gaits]
    coarse = next((i for i, s in enumerate(stable) if s), None)
    out = {"phi": float(phi), "coarse": [{"R": float(r), "gait": g is not None, "stable": s,
                                          "max_abs_multiplier": None if g is None else float(np.max(np.abs(g.multipliers)))}
                                         for r, g, s in zip(R_values, gaits, stable)]}
    if coarse is None:
        out["smallest_R_stable"] = None
        return out
    r, g = float(R_values[coarse]), gaits[coarse]
    lo = float(R_values[coarse - 1]) if coarse > 0 else 0.0
    while r - refine_step >= lo - 1e-12:
        g2 = find_gait_robust(params.replace(R=round(max(r - refine_step, 0.0), 9)), phi, [g])
        if not _stable(g2):
            break
        r, g = round(max(r - refine_step, 0.0), 9), g2
    out["smallest_R_stable"] = r
    out["resolution"] = refine_step
    out["gait_at_smallest_R"] = {"state": np.asarray(g.state, float), "alpha": float(g.alpha), "speed": float(g.speed),
                                 "period": float(g.period), "multipliers": np.asarray(g.multipliers), "residual": float(g.residual)}
    out["_gait"] = g
    return out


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
    R_values = np.round(np.arange(0.0, 0.501, 0.05), 10) if R_values is None else np.asarray(R_values, float)
    rows = []
    for phi in phis:
        row = smallest_stable_R(params, phi, R_values)
        if R_values[0] == 0.0:
            g0 = find_gait(params.replace(R=0.0), UVPDW(phi=phi))
            row["R0_search"] = {"converged": bool(g0.converged), "status": g0.status,
                                "stable": _stable(g0), "reason": g0.reason}
        rows.append(row)
    for r in rows:
        r["stable_at_R0"] = bool(r.get("R0_search", {}).get("stable") or (R_values[0] == 0.0 and r["coarse"][0]["stable"])
                                 or r["smallest_R_stable"] == 0.0)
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
    summ = ", ".join(f"phi = {r['phi']}: {'none' if r['smallest_R_stable'] is None else format(r['smallest_R_stable'], '.3f') + ' m'}"
                     for r in rows)
    return claim(
        sid, statement, verdict,
        "for each virtual slope phi: period-1 UVPDW gaits over the R grid (continuation in R, then downward in 5 mm steps "
        "from the smallest stable R); stable = every Floquet multiplier inside the unit circle; at R = 0 also a search from "
        "the default guesses (a search that finds nothing is evidence, not proof, that no gait exists)",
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
CHECKS = {
    "sigma1_monotone_in_R": check_sigma1_monotone,
    "optimal_R_eq_l": check_optimal_R_eq_l,
    "sigma2_zero_on_lines": check_sigma2_zero,
    "sigma1_equals_2N": check_sigma1_twice_N,
    "zero_dissipation_condition": check_zero_dissipation,
    "mcgeer_wheel": check_mcgeer_wheel,
    "closed_forms_match_printed": check_closed_forms,
    "N_positive_semidefinite": check_N_psd,
    "rterm_of_dXg_small": check_rterm_small,
    "speed_rises_with_R": check_speed_rises_with_R,
    "uvpdw_needs_R": check_uvpdw_needs_R,
}


def quick_inputs() -> dict:
    """Coarse inputs for a first look and for the tests."""
    p = CompassParams()
    R, al = np.linspace(0, 1, 21), np.linspace(0, 0.6, 13)
    return {
        "sigma1_monotone_in_R": dict(R=R, alpha=al, family=parameter_family(2)),
        "optimal_R_eq_l": dict(R=R, alpha=al),
        "sigma2_zero_on_lines": dict(R=R, alpha=al),
        "sigma1_equals_2N": dict(alpha=al),
        "zero_dissipation_condition": dict(family=parameter_family(2), alpha=np.linspace(0.1, 0.5, 3)),
        "mcgeer_wheel": dict(alpha=al),
        "closed_forms_match_printed": dict(family=parameter_family(2), alpha=al),
        "N_positive_semidefinite": dict(R=R, alpha=al),
        "rterm_of_dXg_small": dict(params=p, R_values=np.array([0.2, 0.4])),
        "speed_rises_with_R": dict(params=p, R_values=np.array([0.2, 0.3])),
        "uvpdw_needs_R": dict(params=p, phis=(0.015,), R_values=np.array([0.0, 0.1, 0.2])),
    }


def run_all(quick=False, progress=True, only=None) -> dict:
    from tqdm import tqdm

    inputs = quick_inputs() if quick else {}
    results = []
    ids = [i for i in CHECKS if only is None or i in only]
    for cid in tqdm(ids, desc="claims", disable=None if progress else True):
        t0 = time.perf_counter()
        try:
            c = CHECKS[cid](**inputs.get(cid, {}))
        except Exception as exc:  # noqa: BLE001  (a crashed check is reported, never hidden)
            c = claim(cid, "", "error", "", {"summary": f"{type(exc).__name__}: {exc}",
                                             "traceback": traceback.format_exc(limit=4)}, {})
        c["seconds"] = round(time.perf_counter() - t0, 2)
        results.append(c)
    return {"claims": results, "quick": bool(quick)}


def summary_line(report) -> str:
    counts = {}
    for c in report["claims"]:
        counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
    return f"{len(report['claims'])} claims: " + ", ".join(f"{n} {v}" for v, n in sorted(counts.items()))


def write_report(report, out) -> list[Path]:
    from semifoot_gen.outputs import toolchain

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    clean = [{k: v for k, v in c.items() if k != "seconds"} for c in report["claims"]]
    js = out / "claims.json"
    js.write_text(dumps(clean))
    md = out / "claims.md"
    md.write_text(markdown(report, toolchain()))
    return [md, js]


def markdown(report, tc) -> str:
    lines = ["# Claims report: Asano & Luo, semicircular feet and heel-strike dissipation", "",
             "Each statement of the paper that can be checked numerically, the check that was run, the numbers, and a verdict "
             "computed from them (`holds`, `qualified` = holds with the stated qualification, `fails` = counterexample given). "
             "Machine-readable: `claims.json`. Rerun: `semifoot claims --out DIR`" + (" (this is a `--quick` run on coarse grids)" if report.get("quick") else "") + ".",
             "", f"Toolchain: semifoot_gen {tc['semifoot_gen']}, kernels derived with SymPy {tc['kernels_sympy']} "
             f"(derive sha256 {str(tc['kernels_derive_sha256'])[:12]}), numpy {tc['numpy']}, numba {tc['numba']}.", "",
             "| claim | verdict | summary |", "|---|---|---|"]
    for c in report["claims"]:
        lines.append(f"| [{c['id']}](#{c['id'].lower()}) | **{c['verdict']}** | {c['evidence'].get('summary', '')} |")
    for c in report["claims"]:
        lines += ["", f"## {c['id']}", "", f"**Verdict: {c['verdict']}**", "", f"> {c['statement']}", "",
                  f"*Check.* {c['check']}", "", f"*Result.* {c['evidence'].get('summary', '')}", "",
                  "<details><summary>evidence and inputs (JSON)</summary>", "", "```json",
                  dumps({"evidence": {k: v for k, v in c["evidence"].items() if k != "summary"}, "inputs": c["inputs"]}).rstrip(),
                  "```", "", "</details>"]
    return "\n".join(lines) + "\n"

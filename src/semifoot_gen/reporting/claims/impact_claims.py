"""Claims of Sec. IV: the singular values of N over R and alpha, closed forms, McGeer's wheel."""

from __future__ import annotations


import numpy as np

from semifoot_gen import _checks
from semifoot_gen.reporting import printed
from semifoot_gen.errors import InputError
from semifoot_gen.reporting.claims.base import (RTOL_EXACT, RTOL_MONO, RTOL_ZERO, _grid, alpha_grid, claim, default_R, default_alpha,
                                      grid, parameter_family)
from semifoot_gen.impact import (
    closed_form_alpha0,
    closed_form_R_eq_l,
    heel_strike,
    impact_matrix,
    impact_singular_values,
    sv_sweep,
)
from semifoot_gen.reporting.outputs import params_record
from semifoot_gen import CompassParams


# ------------------------------------------------------------------ Sec. IV: sigma1 over R


# ------------------------------------------------------------------ Sec. IV: sigma1 over R
def sigma1_minimisers(params, R, alpha, refine=True):
    """For each alpha: the R of the grid minimising sigma1, refined by a bounded 1-D search.

    Returns (R_min, s1_min, s1_at_l, max_increase) per alpha, where
    max_increase is the largest rise of sigma1 between neighbouring grid R's
    (relative to sigma1 there).
    """
    from scipy.optimize import minimize_scalar

    R = grid(R, "R")
    alpha = alpha_grid(alpha)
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
    R = default_R(params) if R is None else grid(R, "R")
    alpha = default_alpha() if alpha is None else alpha_grid(alpha)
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
        fa = alpha_grid(family_alpha)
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
    R = default_R(params) if R is None else grid(R, "R")
    alpha = default_alpha() if alpha is None else alpha_grid(alpha)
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
    R = default_R(params) if R is None else grid(R, "R")
    alpha = default_alpha() if alpha is None else alpha_grid(alpha)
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
    alpha = default_alpha() if alpha is None else alpha_grid(alpha)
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
    alpha = np.linspace(0.05, 0.6, 12) if alpha is None else alpha_grid(alpha)
    w1, w2 = _rates(rates)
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
        Rs = np.linspace(0, p.l, 6) if R is None else grid(R, "R")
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


def _rates(rates) -> np.ndarray:
    """Two finite pre-impact rates [rad/s] (InputError for bools, strings, other shapes)."""
    arr, single = _checks.rows(rates, 2, "rates")
    if not single:
        raise InputError(f"rates must be two numbers [rad/s]; got shape {np.shape(rates)}")
    return arr[0]


def _kinetic(params, a, rates):
    from semifoot_gen.analysis.dynamics import mass_matrix

    w = _rates(rates)
    return 0.5 * float(w @ mass_matrix(params, np.array([a, -a])) @ w)


def check_mcgeer_wheel(params=None, alpha=None) -> dict:
    params = params or CompassParams(m=0.0, R=1.0)
    alpha = default_alpha() if alpha is None else alpha_grid(alpha)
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
    alpha = default_alpha(61) if alpha is None else alpha_grid(alpha)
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
        "the printed formulas (semifoot_gen.reporting.printed, transcribed as printed) and the derived closed forms (derive/models/compass/, "
        "generated kernels n_r_eq_l, n_alpha0) against N11 of the numeric N (eq. 20) at R = l and at alpha = 0 for six R's",
        ev,
        {"params": [params_record(p) for p in family], "grid": {"alpha": _grid(alpha, alpha)["alpha"]}},
    )


def check_N_psd(params=None, R=None, alpha=None) -> dict:
    params = params or CompassParams()
    R = default_R(params) if R is None else grid(R, "R")
    alpha = default_alpha() if alpha is None else alpha_grid(alpha)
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



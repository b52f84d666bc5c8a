"""``semifoot paper --out DIR`` (and ``make run``): the paper reproduced and audited into one folder.

    DIR/README.md            index: what each file is, the claims and their verdicts
    DIR/claims.md, .json     the claims report (semifoot_gen.reporting.claims)
    DIR/figures/*.png, .pdf  Fig. 6 (a), (b), sigma1 cuts, compass UVPDW gait figures, Figs. 3 and 4
    DIR/data/*.npz           the arrays behind the figures, with parameters and toolchain inside
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from semifoot_gen.reporting import claims
from semifoot_gen.reporting import figures
from semifoot_gen.reporting import outputs
from semifoot_gen import KneedParams
from semifoot_gen import CompassParams


def _fig6(out, quick, tc) -> list:
    params = CompassParams()
    if quick:
        R, al = np.linspace(0, 1, 21), np.linspace(0, 0.6, 13)
    else:
        R, al = np.linspace(0, 1, 201), np.linspace(0, 0.6, 121)
    d6 = figures.fig6_data(params, R, al)
    outputs.save_npz(out / "data" / "fig6_singular_values.npz", d6,
                     outputs.provenance(params, kind="fig6", grid={"R": R, "alpha": al}, options={"quick": bool(quick)},
                                        note="sigma1, sigma2 [kg m^2] of N (eq. 20); rows R [m], columns alpha [rad]"))
    made = [("data/fig6_singular_values.npz", "sigma1, sigma2 over R x alpha (Fig. 6), minimising R per alpha")]
    return made + [(str(f.relative_to(out)), _describe(f.name)) for f in figures.plot_fig6(d6, out / "figures", params)]


def _gaits(out, quick, tc) -> list:
    """The compass UVPDW gaits against R, and four steps of one of them."""
    params = CompassParams()
    Rg = np.linspace(0.1, 0.5, 3) if quick else np.round(np.arange(0.0, 0.801, 0.02), 10)
    fam = figures.gait_family_data(params, 0.015, Rg, progress=False)
    outputs.save_npz(out / "data" / "uvpdw_gaits_vs_R.npz", fam,
                     outputs.provenance(params, kind="uvpdw_gait_family", grid={"R": Rg}, options={"quick": bool(quick)},
                                        controller="UVPDW(phi=0.015)", phi=0.015))
    made = [("data/uvpdw_gaits_vs_R.npz", "compass UVPDW gaits (phi = 0.015 rad) against R: speed, period, |dE_hs|, multipliers")]
    for f in figures.plot_gait_metrics(fam, out / "figures" / "gait_vs_R", title="Compass UVPDW gaits against R (phi = 0.015 rad, Table I)"):
        made.append((str(f.relative_to(out)), _describe(f.name)))
    k = figures.pick_gait(fam)
    if k is not None:
        pk = params.replace(R=float(fam["R"][k]))
        traj = figures.gait_trajectory_data(pk, 0.015, fam["state"][k])
        outputs.save_npz(out / "data" / "uvpdw_trajectory.npz", traj,
                         outputs.provenance(pk, kind="uvpdw_trajectory", options={"quick": bool(quick)},
                                            controller="UVPDW(phi=0.015)", phi=0.015))
        made.append(("data/uvpdw_trajectory.npz", f"four steps of the UVPDW gait at R = {pk.R:g} m"))
        for f in figures.plot_stick(traj, out / "figures" / "gait_stick") + figures.plot_phase(traj, out / "figures" / "gait_phase"):
            made.append((str(f.relative_to(out)), _describe(f.name)))
    return made


def _kneed(out, quick, tc) -> list:
    kmeta = {"params": outputs.params_record(KneedParams(R=0.4)), "toolchain": tc, "phi": 0.015}
    return [(str(Path(f).resolve().relative_to(out.resolve())), _describe(Path(f).name))
            for f in figures.kneed_figures(out / "figures", out / "data", kmeta)]


def reproduce(out, quick=False, progress=True, workers=None) -> Path:
    """Every figure, its data and the claims report into ``out``, the independent parts in ``workers`` processes.

    workers: default one per core (reporting/tasks.py); 1 runs everything in this process.  The claims start
    first (the slowest first), then the figures; the convex-foot figures follow from the claims.
    """
    from semifoot_gen.reporting.tasks import run_tasks

    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    (out / "data").mkdir(parents=True, exist_ok=True)
    tc = outputs.toolchain()
    t0 = time.perf_counter()
    ctasks = claims.claim_tasks(quick)
    figs = [(name, fn, {"out": out, "quick": bool(quick), "tc": tc}) for name, fn in
            (("figures:gaits", _gaits), ("figures:kneed", _kneed), ("figures:fig6", _fig6))]
    results = run_tasks(ctasks[:1] + figs + ctasks[1:], workers=workers, progress=progress, desc="paper")
    made = [m for name, _, _ in figs for m in results[name]]
    report = claims.collect(results, quick)
    claims.write_report(report, out)
    made += [("claims.md", "the claims report"), ("claims.json", "the same, for programs")]

    # beyond the paper: convex feet, from the beyond_* claims
    from semifoot_gen.reporting.figures.beyond import beyond_figures

    for f in beyond_figures(report, out / "figures", quick=quick):
        made.append((str(f.relative_to(out)), _describe(f.name)))

    index = out / "README.md"
    outputs.save_text(index, _index(report, made, tc, quick))
    if progress:
        print(f"paper: {len(made)} files in {time.perf_counter() - t0:.1f} s; {claims.summary_line(report)}")
    return index


_DESCR = {
    "fig6a": "Fig. 6 (a): sigma1 of N over R and alpha, contours, minimiser over R (dashed)",
    "fig6b": "Fig. 6 (b): sigma2 of N over R and alpha, contours",
    "fig6a_cuts": "sigma1 against R at fixed alpha near R = l: the interior minimum",
    "gait_vs_R": "compass UVPDW: walking speed, step period, |dE_hs| per step, max |multiplier| against R",
    "gait_stick": "compass UVPDW: stick diagram",
    "gait_phase": "compass UVPDW: phase portrait",
    "fig3": "Fig. 3: kneed UVPDW stick diagram (phi = 0.015 rad, R = 0.4 m)",
    "fig4": "Fig. 4: foot clearance for nine values of m3",
    "beyond_sigma1_offset": "beyond the paper: sigma1 of N over the arc offset e and alpha (convex foot, R = 0.4 m)",
    "beyond_speed_vs_e": "beyond the paper: UVPDW speed and heel-strike loss against e (phi = 0.01 rad)",
    "beyond_optimal_soles": "beyond the paper: the optimal soles (min sigma1; fastest UVPDW) beside the paper's foot",
    "beyond_flip_vs_R": "beyond the paper: the passive gait's first period doubling (and fall) slope against R",
    "beyond_robust_vs_R": "beyond the paper: GSN, MFPT and basin area against R (compass, passive 3 deg and UVPDW)",
    "beyond_robust_foot": "beyond the paper: the convex foot of least GSN beside the paper's foot, with MFPT and basin",
    "fig3.npz": "Fig. 3 data: the kneed gait (state, period, speed, multipliers) and three steps of it",
    "fig4.npz": "Fig. 4 data: per m3, time / period s_i and clearance_i [m]; min clearance, scuffs",
}


def _describe(name):
    return _DESCR.get(Path(name).name, _DESCR.get(Path(name).stem, ""))


def _index(report, made, tc, quick) -> str:
    lines = ["# semifoot paper: output", "",
             "Asano & Luo, *The Effect of Semicircular Feet on Energy Dissipation by Heel-strike in Dynamic Biped Locomotion*, "
             "reproduced by semifoot_gen " + tc["semifoot_gen"] + (" (quick run: coarse grids)" if quick else "") + ".",
             "Parameters: Table I (m_H = 10 kg, m = 5 kg, l = 1 m, a = b = 0.5 m, g = 9.81 m/s^2) unless a file says otherwise; "
             "every .npz records its parameters and the toolchain in its `provenance` member "
             "(`json.loads(str(np.load(f)['provenance']))`).", "",
             "## Claims", "", f"{claims.summary_line(report)}; details in [claims.md](claims.md).", "",
             "| claim | verdict | summary |", "|---|---|---|"]
    for c in report["claims"]:
        lines.append(f"| {c['id']} | **{c['verdict']}**{' (quick grid)' if c.get('quick_grid') else ''} | "
                     f"{c['evidence'].get('summary', '')} |")
    beyond = [c for c in report["claims"] if c["id"].startswith("beyond_")]
    if beyond:
        lines += ["", "## Beyond the paper (convex feet)", ""]
        lines += [f"- **{c['id']}** ({c['verdict']}): {c['evidence'].get('summary', '')}" for c in beyond]
    lines += ["", "## Files", "", "| file | what |", "|---|---|"]
    lines += [f"| [{f}]({f}) | {d} |" for f, d in made]
    return "\n".join(lines) + "\n"

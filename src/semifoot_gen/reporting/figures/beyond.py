"""Figures of the "beyond the paper" section: sigma1 over e x alpha, UVPDW speed and loss against e, soles."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from semifoot_gen.reporting.figures.common import _plt, save
from semifoot_gen.models.registry import model_of


def sigma1_offset_data(e, alpha, rho0=0.4) -> dict:
    from semifoot_gen import ConvexFootParams
    from semifoot_gen.analysis.shape import shape_sweep

    return shape_sweep(ConvexFootParams(rho0=rho0), {"e": np.asarray(e, float), "alpha": np.asarray(alpha, float)})


def plot_sigma1_offset(data, stem) -> list:
    """Contours of sigma1 [kg m^2] over e [m] x alpha [rad], with the minimiser over e per alpha."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.0, 3.8))
    E, A = np.meshgrid(data["e"], data["alpha"], indexing="ij")
    cs = ax.contourf(A, E, data["sigma1"], levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="sigma1 of N [kg m^2]")
    ax.plot(data["alpha"], data["e"][np.argmin(data["sigma1"], axis=0)], "w--", lw=1.2, label="min over e")
    ax.axhline(0.0, color="w", lw=0.6)
    ax.set_xlabel("alpha [rad]")
    ax.set_ylabel("arc offset e [m]")
    ax.set_title("convex foot, offset arc, rho0 = 0.4 m", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return save(fig, stem)


def plot_speed_vs_e(evidence, stem) -> list:
    """UVPDW speed [m/s] and heel-strike loss per step [J] against e [m] (claims evidence of beyond_speed_vs_e)."""
    plt = _plt()
    e = np.array([float(k) for k in evidence["speed"]])
    v = np.array(list(evidence["speed"].values()))
    loss = np.array(list(evidence["heel_strike_loss"].values()))
    fig, ax = plt.subplots(figsize=(5.0, 3.4))
    ax.plot(e, v, "o-", color="C0")
    ax.set_xlabel("arc offset e [m]")
    ax.set_ylabel("speed [m/s]", color="C0")
    ax2 = ax.twinx()
    ax2.plot(e, loss, "s--", color="C3")
    ax2.set_ylabel("|dE_hs| per step [J]", color="C3")
    ax.set_title("UVPDW gaits, phi = 0.01 rad, rho0 = 0.4 m", fontsize=9)
    return save(fig, stem)


def beyond_figures(report, out_dir, quick=False) -> list[Path]:
    """The section's figures from the claims report (and a sigma1 sweep)."""
    from semifoot_gen import ConvexFootParams

    out_dir = Path(out_dir)
    by_id = {c["id"]: c for c in report["claims"]}
    n = (9, 7) if quick else (41, 23)
    files = plot_sigma1_offset(sigma1_offset_data(np.linspace(-0.1, 0.1, n[0]), np.linspace(0.05, 0.6, n[1])),
                               out_dir / "beyond_sigma1_offset")
    c = by_id.get("beyond_speed_vs_e")
    if c is not None and "speed" in c["evidence"]:
        files += plot_speed_vs_e(c["evidence"], out_dir / "beyond_speed_vs_e")
    c = by_id.get("beyond_optimal_foot")
    if c is not None and "sigma1" in c["evidence"]:
        paper = ConvexFootParams(rho0=0.4)
        best = paper.replace(**c["evidence"]["sigma1"]["optimum"])
        feet = [("paper (R = 0.4 m)", paper), ("min sigma1 (alpha = 0.2)", best)]
        if "speed" in c["evidence"]:
            feet.append(("fastest UVPDW (phi = 0.01)", paper.replace(**c["evidence"]["speed"]["optimum"])))
        files += model_of(paper).capability("foot_shape").plot(feet, out_dir / "beyond_optimal_soles")
    c = by_id.get("beyond_round_feet_flip")
    if c is not None and c["verdict"] not in ("error", "unavailable"):
        from semifoot_gen.reporting.figures.bifurcation import flip_vs_R_figure

        files += flip_vs_R_figure(c["evidence"], out_dir / "beyond_flip_vs_R")
    return files + robust_figures(by_id, out_dir)


def robust_figures(by_id, out_dir) -> list[Path]:
    """The robustness claims' figures (reporting/figures/robust.py), from their evidence."""
    from semifoot_gen.reporting.figures.robust import robust_foot_figure, robust_vs_R_figure

    files = []
    cases = [by_id[k] for k in ("beyond_robust_vs_R_passive", "beyond_robust_vs_R_uvpdw")
             if k in by_id and "table" in by_id[k]["evidence"]]
    if cases:
        files += robust_vs_R_figure(cases, out_dir / "beyond_robust_vs_R")
    c = by_id.get("beyond_robust_foot")
    if c is not None and "optimum" in c["evidence"]:
        files += robust_foot_figure(c["evidence"], out_dir / "beyond_robust_foot")
    return files

"""Figures of the robustness claims: GSN, MFPT and basin area against R (compass), the most robust convex foot."""

from __future__ import annotations

import numpy as np

from semifoot_gen.reporting.figures.common import _plt, save

PANELS = (("gsn_slope", "GSN, slope step [s/rad]", True), ("gsn_height", "GSN, height step [s/m]", True),
          ("mfpt", "MFPT, 5 mm height terrain [steps]", True), ("basin", "basin area (theta1, dtheta1) [rad^2/s]", False))


def robust_vs_R_figure(claims, stem) -> list:
    """Four panels against R [m], one line per case, from the beyond_robust_vs_R_* claims' evidence (a list);
    the grey band is the range of R minimising sigma1 of N at the gaits' half inter-leg angles."""
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(8.0, 6.0), sharex=True)
    for c in claims:
        ev, R = c["evidence"], np.asarray(c["inputs"]["R"], float)
        label = "passive, 3 deg" if c["inputs"]["case"] == "passive" else "UVPDW, phi = 0.01"
        for ax, (m, name, log) in zip(axes.flat, PANELS):
            v = np.asarray(ev["table"][m], float)
            ax.plot(R, np.where(np.isfinite(v), v, np.nan), "o-", label=label)
            ax.set_ylabel(name, fontsize=8)
            if log:
                ax.set_yscale("log")
            lo, hi = ev["R_sigma1_range"]
            ax.axvspan(lo, hi, color="0.85", zorder=0)
    for ax in axes[1]:
        ax.set_xlabel("foot radius R [m]")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Table I compass: robustness against R (grey: R minimising sigma1 of N)", fontsize=9)
    return save(fig, stem)


def robust_foot_figure(evidence, stem) -> list:
    """The GSN-optimal convex sole beside the paper's, titled with the three measures of each."""
    from semifoot_gen import ConvexFootParams
    from semifoot_gen.models.registry import model_of

    paper = ConvexFootParams(rho0=0.4)
    best = paper.replace(**evidence["optimum"])
    a, b = evidence["optimal"], evidence["paper"]
    title = (f"GSN {a['gsn']:.3g} vs {b['gsn']:.3g}; MFPT {a['mfpt']:.3g} vs {b['mfpt']:.3g}; "
             f"basin {a['basin']:.3g} vs {b['basin']:.3g}")
    return model_of(paper).capability("foot_shape").plot(
        [("paper (R = 0.4 m)", paper), ("min GSN (UVPDW, phi = 0.01)", best)], stem, title=title)

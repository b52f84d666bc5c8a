"""The paper's figures: data functions return arrays, plot functions draw them.

    data = fig6_data(CompassParams())          # sigma1, sigma2 over R x alpha
    plot_fig6(data, "out/figures")             # fig6a.{png,pdf}, fig6b.{png,pdf}

figures.sweep: Fig. 6; figures.gait: gaits of any model (metrics against R,
stick diagram, limit cycle); figures.kneed: Figs. 3 and 4 of the kneed
biped.  matplotlib runs with the Agg backend; PDFs carry no creation date,
so the files are reproducible.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from semifoot_gen.reporting.figures.common import save
from semifoot_gen.reporting.figures.gait import (
    gait_family_data, gait_trajectory_data, pick_gait, plot_gait_metrics, plot_phase, plot_stick, world_points,
)
from semifoot_gen.reporting.figures.sweep import fig6_data, plot_fig6, plot_sigma1_cuts
from semifoot_gen import CompassParams


def kneed_figures(out_dir, data_dir=None, meta=None) -> list[Path]:
    """Fig. 3 (kneed UVPDW stick diagram) and Fig. 4 (foot clearance); their arrays into data_dir if given."""
    from semifoot_gen.reporting import outputs
    from semifoot_gen.reporting.figures import kneed as fk

    written = []
    for data_fn, arrays_fn, plot_fn, stem in ((fk.fig3_data, fk.fig3_arrays, fk.plot_fig3, "fig3"),
                                             (fk.fig4_data, fk.fig4_arrays, fk.plot_fig4, "fig4")):
        data = data_fn()
        written += [Path(x) for x in plot_fn(data, Path(out_dir) / stem)]
        if data_dir is not None:
            written.append(outputs.save_npz(Path(data_dir) / f"{stem}.npz", arrays_fn(data), {**(meta or {}), "kind": stem}))
    return written


def all_figures(out, quick=False, progress=True) -> list[Path]:
    """Every figure into ``out`` (a folder); returns the files written."""
    out = Path(out)
    params = CompassParams()
    written = []
    if quick:
        d6 = fig6_data(params, np.linspace(0, 1, 21), np.linspace(0, 0.6, 13))
    else:
        d6 = fig6_data(params)
    written += plot_fig6(d6, out, params)
    R = np.linspace(0.1, 0.5, 3) if quick else None
    fam = gait_family_data(params, 0.015, R, progress=progress)
    written += plot_gait_metrics(fam, out / "gait_vs_R", title="Compass UVPDW gaits against R (phi = 0.015 rad, Table I)")
    k = pick_gait(fam)
    if k is not None:
        traj = gait_trajectory_data(params.replace(R=float(fam["R"][k])), 0.015, fam["state"][k])
        written += plot_stick(traj, out / "gait_stick")
        written += plot_phase(traj, out / "gait_phase")
    written += kneed_figures(out)
    return written


__all__ = ["all_figures", "fig6_data", "gait_family_data", "gait_trajectory_data", "kneed_figures", "pick_gait",
           "plot_fig6", "plot_gait_metrics", "plot_phase", "plot_sigma1_cuts", "plot_stick", "save", "world_points"]

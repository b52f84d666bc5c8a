"""The paper's figures: data functions return arrays, plot functions draw them.

    data = fig6_data(CompassParams())          # sigma1, sigma2 over R x alpha
    plot_fig6(data, "out/figures")             # fig6a.{png,pdf}, fig6b.{png,pdf}

Compass UVPDW gait (issue 3): :func:`gait_family_data` (speed, step period,
|Delta E_hs| per step ... against R), :func:`gait_trajectory_data` (a few
steps of one gait), :func:`plot_stick`, :func:`plot_phase`,
:func:`plot_gait_metrics`.  Figs. 3 and 4 of the kneed biped (issue 4) come
from the kneed module's data functions when they exist.

matplotlib runs with the Agg backend; PDFs carry no creation date, so the
files are reproducible.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from semifoot_gen.params import CompassParams


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def save(fig, stem) -> list[Path]:
    """stem.png (150 dpi) and stem.pdf, without timestamps."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    png, pdf = stem.with_suffix(".png"), stem.with_suffix(".pdf")
    fig.savefig(png, dpi=150, bbox_inches="tight", metadata={"Software": None})
    fig.savefig(pdf, bbox_inches="tight", metadata={"CreationDate": None, "Creator": None, "Producer": None})
    _plt().close(fig)
    return [png, pdf]


# ------------------------------------------------------------------ Fig. 6
def fig6_data(params=None, R=None, alpha=None) -> dict:
    """sigma1, sigma2 [kg m^2] of N on R [m] x alpha [rad] (rows R), and the minimising R of sigma1 per alpha."""
    from semifoot_gen.impact import sv_sweep

    params = params or CompassParams()
    R = np.linspace(0.0, params.l, 201) if R is None else np.asarray(R, float)
    alpha = np.linspace(0.0, 0.6, 121) if alpha is None else np.asarray(alpha, float)
    s1, s2 = sv_sweep(params, R, alpha)
    near = s1 <= s1.min(axis=0) * (1 + 1e-12)
    k = R.size - 1 - np.argmax(near[::-1], axis=0)
    return {"R": R, "alpha": alpha, "sigma1": s1, "sigma2": s2, "R_min_sigma1": R[k]}


def plot_fig6(data, out_dir, params=None) -> list[Path]:
    plt = _plt()
    params = params or CompassParams()
    R, al = data["R"], data["alpha"]
    written = []
    title_p = f"Table I: m_H={params.m_H:g} kg, m={params.m:g} kg, l={params.l:g} m, a=b={params.a:g} m" if params.a == params.b else \
        f"m_H={params.m_H:g} kg, m={params.m:g} kg, l={params.l:g} m, a={params.a:g} m"
    for tag, key, label in (("a", "sigma1", r"$\sigma_1$"), ("b", "sigma2", r"$\sigma_2$")):
        Z = data[key]
        fig, ax = plt.subplots(figsize=(6.4, 4.8), constrained_layout=True)
        im = ax.pcolormesh(R, al, Z.T, shading="auto", cmap="viridis")
        cs = ax.contour(R, al, Z.T, levels=np.linspace(Z.max() / 15, Z.max(), 14), colors="w", linewidths=0.6)
        ax.clabel(cs, fontsize=7, fmt="%.2f")
        fig.colorbar(im, ax=ax, label=label + r" [kg m$^2$]")
        if key == "sigma1":
            ax.plot(data["R_min_sigma1"][al > 0], al[al > 0], "r--", lw=1.2, label=r"argmin$_R\,\sigma_1$")
            ax.legend(loc="upper left", fontsize=8)
        ax.set_xlabel("foot radius R [m]")
        ax.set_ylabel(r"half inter-leg angle $\alpha$ [rad]")
        ax.set_title(f"Fig. 6 ({tag}): {label} of N\n{title_p}", fontsize=9)
        written += save(fig, Path(out_dir) / f"fig6{tag}")
    written += plot_sigma1_cuts(data, Path(out_dir) / "fig6a_cuts")
    return written


def plot_sigma1_cuts(data, stem, alphas=(0.1, 0.2, 0.3, 0.4, 0.5, 0.6)) -> list[Path]:
    """sigma1 against R at fixed alpha, near R = l: the interior minimum that Fig. 6 (a) hides."""
    plt = _plt()
    R, al, s1 = data["R"], data["alpha"], data["sigma1"]
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    sel = R >= 0.6 * R[-1]
    for a in alphas:
        j = int(np.argmin(np.abs(al - a)))
        ax.plot(R[sel], s1[sel, j], label=rf"$\alpha$ = {al[j]:.2f} rad")
        k = int(np.argmin(s1[:, j]))
        ax.plot(R[k], s1[k, j], "k.", ms=5)
    ax.set_xlabel("foot radius R [m]")
    ax.set_ylabel(r"$\sigma_1$ [kg m$^2$]")
    ax.set_title(r"$\sigma_1$ against R near R = l (dots: minimum over R)", fontsize=9)
    ax.legend(fontsize=7)
    return save(fig, stem)


# ------------------------------------------------------------------ compass UVPDW gait (issue 3)
def gait_family_data(params=None, phi=0.015, R=None, progress=False) -> dict:
    """UVPDW gaits over R at virtual slope phi (continuation in R): arrays of the Gait metrics (NaN where no gait)."""
    from semifoot_gen.claims import gait_family

    params = params or CompassParams()
    R = np.linspace(0.0, 0.9, 19) if R is None else np.asarray(R, float)
    gaits = gait_family(params, phi, R, progress=progress)
    nan = np.full(R.size, np.nan)
    out = {"R": R, "phi": np.array(phi), "exists": np.array([g is not None for g in gaits])}
    for key in ("speed", "period", "step_length", "alpha", "energy_loss", "residual"):
        out[key] = np.array([float(getattr(g, key)) if g is not None else np.nan for g in gaits]) if gaits else nan
    out["max_abs_multiplier"] = np.array([float(np.max(np.abs(g.multipliers))) if g is not None else np.nan for g in gaits])
    out["state"] = np.array([np.asarray(g.state, float) if g is not None else np.full(4, np.nan) for g in gaits]).reshape(R.size, 4)
    return out


def gait_trajectory_data(params, phi, state, steps=4) -> dict:
    """``steps`` steps of UVPDW from ``state`` (post-impact), with world-frame stick points per sample."""
    from semifoot_gen.controllers import UVPDW
    from semifoot_gen.dynamics import points
    from semifoot_gen.walking import frame_offsets, simulate

    tr = simulate(params, UVPDW(phi=phi), np.asarray(state, float), steps=steps)
    P = points(params, tr.theta)  # (N, 5, 2) in each stance frame
    off = frame_offsets(params, tr.impacts.theta_minus)
    Pw = P + off[np.minimum(tr.step, off.shape[0] - 1)][:, None, :]
    return {"t": tr.t, "theta": tr.theta, "dtheta": tr.dtheta, "u_H": tr.u_H, "E": tr.E, "X_g": tr.X_g,
            "step": tr.step, "points": Pw, "R": np.array(params.R), "phi": np.array(phi),
            "impact_t": tr.impacts.t, "impact_energy_change": tr.impacts.energy_change}


def plot_stick(traj, stem, params=None, every=0.2) -> list[Path]:
    """Stick diagram: legs every ``every`` seconds, foot circles at the samples drawn, CoM-free for clarity."""
    plt = _plt()
    t, P = traj["t"], traj["points"]
    R = float(traj["R"])
    fig, ax = plt.subplots(figsize=(9, 3.2), constrained_layout=True)
    nxt = t[0]
    for i in range(t.size):
        if t[i] + 1e-12 < nxt:
            continue
        nxt = t[i] + every
        c1, hip, _, _, c2 = P[i]
        col = plt.cm.viridis(t[i] / max(t[-1], 1e-12))
        for c in (c1, c2):
            ax.plot([c[0], hip[0]], [c[1], hip[1]], color=col, lw=0.9)
            if R > 0:
                th = np.linspace(np.pi, 2 * np.pi, 30)
                ax.plot(c[0] + R * np.cos(th), c[1] + R * np.sin(th), color=col, lw=0.4)
        ax.plot(*hip, "o", color=col, ms=2.5)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Z [m]")
    ax.set_title(f"Compass UVPDW, R = {R:g} m, phi = {float(traj['phi']):g} rad: stick diagram (colour: time)", fontsize=9)
    return save(fig, stem)


def plot_phase(traj, stem) -> list[Path]:
    plt = _plt()
    th, dth = traj["theta"], traj["dtheta"]
    fig, ax = plt.subplots(figsize=(5.2, 4.2), constrained_layout=True)
    ax.plot(th[:, 0], dth[:, 0], lw=0.9, label=r"stance leg $\theta_1$")
    ax.plot(th[:, 1], dth[:, 1], lw=0.9, label=r"swing leg $\theta_2$")
    ax.set_xlabel(r"$\theta$ [rad]")
    ax.set_ylabel(r"$\dot\theta$ [rad/s]")
    ax.legend(fontsize=8)
    ax.set_title(f"Compass UVPDW limit cycle, R = {float(traj['R']):g} m, phi = {float(traj['phi']):g} rad", fontsize=9)
    return save(fig, stem)


def plot_gait_metrics(fam, stem) -> list[Path]:
    plt = _plt()
    R = fam["R"]
    stable = fam["max_abs_multiplier"] < 1
    fig, axs = plt.subplots(1, 4, figsize=(13, 3.2), constrained_layout=True)
    for ax, key, lab in zip(axs, ("speed", "period", "energy_loss", "max_abs_multiplier"),
                            ("walking speed [m/s]", "step period [s]", r"$|\Delta E_{hs}|$ per step [J]", "max |Floquet multiplier|")):
        ax.plot(R, fam[key], "-", color="0.6", lw=0.8)
        ax.plot(R[stable], fam[key][stable], "o", ms=3.5, label="stable")
        ax.plot(R[~stable & fam["exists"]], fam[key][~stable & fam["exists"]], "x", ms=4, label="unstable")
        ax.set_xlabel("foot radius R [m]")
        ax.set_ylabel(lab)
    axs[3].axhline(1.0, color="k", lw=0.6)
    axs[0].legend(fontsize=8)
    fig.suptitle(f"Compass UVPDW gaits against R (phi = {float(fam['phi']):g} rad, Table I)", fontsize=10)
    return save(fig, stem)


# ------------------------------------------------------------------ Figs. 3 and 4 (issue 4)
def kneed_figures(out_dir, data_dir=None, meta=None) -> list[Path]:
    """Fig. 3 (kneed UVPDW stick diagram) and Fig. 4 (foot clearance); their arrays into data_dir if given."""
    from semifoot_gen import figures_kneed as fk
    from semifoot_gen import outputs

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
    written += plot_gait_metrics(fam, out / "gait_vs_R")
    k = _pick_gait(fam)
    if k is not None:
        traj = gait_trajectory_data(params.replace(R=float(fam["R"][k])), 0.015, fam["state"][k])
        written += plot_stick(traj, out / "gait_stick")
        written += plot_phase(traj, out / "gait_phase")
    written += kneed_figures(out)
    return written


def _pick_gait(fam, R_pref=0.3):
    ok = np.flatnonzero(fam["exists"])
    if ok.size == 0:
        return None
    stable = ok[fam["max_abs_multiplier"][ok] < 1]
    pool = stable if stable.size else ok
    return int(pool[np.argmin(np.abs(fam["R"][pool] - R_pref))])

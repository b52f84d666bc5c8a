"""Fig. 6: sigma1 and sigma2 of N over R x alpha, and sigma1 against R near R = l."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from semifoot_gen.reporting.figures.common import _plt, save
from semifoot_gen import CompassParams


# ------------------------------------------------------------------ Fig. 6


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

"""The figure of `semifoot bifurcation`: multipliers and the flip test function along branches, events marked."""

from __future__ import annotations

import numpy as np

from semifoot_gen.reporting.figures.common import _plt, save

_MARK = {"fold": ("tab:green", "s"), "flip": ("tab:red", "o"), "torus": ("tab:purple", "D")}


def branch_figure(branches, stem) -> list:
    """stem.png/.pdf: Re(mu) of D(P^n) (top) and sign(psi_flip) log10(1 + |psi_flip|) (bottom) against the parameter."""
    plt = _plt()
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for b in branches:
        mu = b.multipliers
        for j in range(mu.shape[1]):
            ax.plot(b.values, mu[:, j].real, ".-", ms=3, lw=0.8, label=f"period {b.period}" if j == 0 else None)
        psi = b.tests[:, 1]
        bx.plot(b.values, np.sign(psi) * np.log10(1 + np.abs(psi)), ".-", ms=3, lw=0.8, label=f"period {b.period}")
        for e in b.events:
            colour, marker = _MARK[e.kind]
            for a in (ax, bx):
                a.axvline(e.value, color=colour, ls="--", lw=0.7)
            ax.plot([e.value], [e.critical.real], marker, color=colour, label=f"{e.kind} ({e.period})")
    for y in (-1.0, 1.0):
        ax.axhline(y, color="grey", lw=0.6)
    bx.axhline(0.0, color="grey", lw=0.6)
    name = branches[0].parameter
    ax.set(ylabel="Re(multiplier of P^n)", title=f"{branches[0].model}: branches in {name}")
    bx.set(xlabel=name, ylabel="flip test function\nsign(psi) log10(1 + |psi|)")
    ax.legend(fontsize=7, ncol=2)
    return save(fig, stem)


def flip_vs_R_figure(evidence, stem) -> list:
    """stem.png/.pdf: the first flip slope gamma_flip (and the fall slope, where walked) against the foot radius R."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    for k, (name, ev) in enumerate((n, e) for n, e in evidence.items() if isinstance(e, dict) and "rows" in e):
        rows = ev["rows"]
        R = np.array([r["R"] for r in rows])
        colour = f"C{k}"
        ax.plot(R, [r["gamma_flip"] for r in rows], "o-", color=colour, label=f"{name}: first flip")
        ax.plot(R, [r["gamma_fall"] for r in rows], "v", color=colour, mfc="none", label=f"{name}: walk falls")
        ends = [(r["R"], r["end_value"]) for r in rows if r.get("fell") and not np.isfinite(r["gamma_flip"])]
        if ends:
            ax.plot(*zip(*ends), "x", color=colour, ms=9, label=f"{name}: period-1 gait ends (fall), no flip")
    ax.set(xlabel="foot radius R [m]", ylabel="slope gamma [rad]",
           title="Passive walking: first period doubling against foot radius")
    ax.legend(fontsize=7)
    return save(fig, stem)

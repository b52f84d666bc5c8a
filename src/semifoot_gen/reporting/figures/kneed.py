"""Figs. 3 and 4 of the paper (kneed biped): data functions that return arrays, and matplotlib plots.

    from semifoot_gen.reporting.figures.kneed import fig3_data, plot_fig3, fig4_data, plot_fig4
    d = fig3_data()            # the kneed UVPDW gait, phi = 0.015 rad, R = 0.4 m
    plot_fig3(d, "out/fig3")   # writes out/fig3.png and out/fig3.pdf

One command: ``python -m semifoot_gen.reporting.figures.kneed OUT_DIR`` (both figures).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from semifoot_gen.analysis.gait import find_gait
from semifoot_gen.analysis.simulate import simulate
from semifoot_gen.controllers import UVPDW
from semifoot_gen.reporting.figures.common import _plt, save
from semifoot_gen.reporting.figures.gait import world_points
from semifoot_gen import KneedParams
from semifoot_gen.models.registry import model_of

PHI = 0.015  # rad, Fig. 3
R_FIG3 = 0.4  # m, Fig. 3
M3_FIG4 = np.linspace(0.5, 4.5, 9)  # kg, nine shank masses with m2 + m3 = 5 kg


def fig3_data(params: KneedParams | None = None, phi: float = PHI, steps: int = 3) -> dict:
    """The kneed UVPDW gait (default KneedParams with R = 0.4 m) and ``steps`` steps of it.

    Returns dict(params, gait, t, theta, points (N, 8, 2) world [m], step, phase, clearance [m]).
    Raises RuntimeError if no gait is found.
    """
    p = KneedParams(R=R_FIG3) if params is None else params
    gait = find_gait(p, UVPDW(phi=phi))
    if not gait.converged:
        raise RuntimeError(f"fig3_data: no kneed UVPDW gait for {p}: {gait.reason}")
    tr = simulate(p, UVPDW(phi=phi), gait.state, steps=steps, h_max=0.01)
    return dict(params=p, phi=phi, gait=gait, t=tr.t, theta=tr.theta, points=world_points(p, tr), step=tr.step,
                phase=tr.phase, clearance=tr.clearance)


def fig4_data(m3=None, total: float = 5.0, R: float = R_FIG3, phi: float = PHI, base: KneedParams | None = None) -> dict:
    """Swing-sole clearance over one step of the UVPDW gait for each shank mass m3 (m2 = total - m3).

    Gaits are searched with allow_scuff=True (a gait that dips the foot below
    the ground is still a fixed point of the map; Fig. 4 shows where the
    clearance is lost) and continued from the previous m3.  Returns
    dict(m3, rows) with one dict per m3: converged, reason, s (time / period),
    theta1 [rad], clearance [m], min_clearance [m], scuffs (samples below
    ground), stable, max_multiplier.
    """
    m3s = M3_FIG4 if m3 is None else np.asarray(m3, dtype=float)
    base = KneedParams(R=R) if base is None else base.replace(R=R)
    rows, prev = [], None
    for v in m3s:
        p = base.replace(m2=total - float(v), m3=float(v))
        g = find_gait(p, UVPDW(phi=phi), prev, allow_scuff=True) if prev is not None else None
        if g is None or not g.converged:
            g = find_gait(p, UVPDW(phi=phi), allow_scuff=True)
        if not g.converged:
            rows.append(dict(m3=float(v), converged=False, reason=g.reason))
            continue
        prev = g
        tr = simulate(p, UVPDW(phi=phi), g.state, steps=1, allow_scuff=True, h_max=0.005)
        rows.append(dict(m3=float(v), converged=True, reason="", s=tr.t / g.period, theta1=tr.theta[:, 0],
                         clearance=tr.clearance, phase=tr.phase, min_clearance=tr.min_clearance, scuffs=tr.scuffs,
                         stable=g.stable, max_multiplier=g.max_multiplier))
    return dict(m3=m3s, total=total, R=R, phi=phi, rows=rows)


def fig3_arrays(data: dict) -> dict:
    """The arrays of :func:`fig3_data` for an .npz file (the gait as its state and metrics)."""
    g = data["gait"]
    keep = ("t", "theta", "points", "step", "phase", "clearance")
    return {**{k: np.asarray(data[k]) for k in keep}, "gait_state": np.asarray(g.state), "gait_period": g.period,
            "gait_speed": g.speed, "gait_alpha": g.alpha, "gait_multipliers": np.asarray(g.multipliers)}


def fig4_arrays(data: dict) -> dict:
    """The arrays of :func:`fig4_data` for an .npz file: one s_i / clearance_i pair per m3[i]."""
    rows = data["rows"]
    out = {"m3": np.asarray(data["m3"]), "converged": np.array([r["converged"] for r in rows]),
           "min_clearance": np.array([r.get("min_clearance", np.nan) for r in rows]),
           "scuffs": np.array([r.get("scuffs", -1) for r in rows])}
    for i, r in enumerate(rows):
        if r["converged"]:
            out[f"s_{i}"], out[f"clearance_{i}"] = np.asarray(r["s"]), np.asarray(r["clearance"])
    return out


def plot_fig3(data: dict, stem) -> list[Path]:
    """Stick diagram: stance leg, swing thigh and shank, semicircular feet (faint), every ~150 ms."""
    plt = _plt()
    p = data["params"]
    P, t = data["points"], data["t"]
    fig, ax = plt.subplots(figsize=(11, 3.4))
    keep = np.searchsorted(t, np.arange(t[0], t[-1], 0.15))
    ang = np.linspace(0, np.pi, 25)
    at = {n: model_of(p).point_index(n) for n in ("stance_foot", "hip", "swing_knee", "swing_foot", "stance_knee")}
    for i in keep:
        q = P[i]
        c1, hip, knee = q[at["stance_foot"]], q[at["hip"]], q[at["swing_knee"]]
        c3, knee1 = q[at["swing_foot"]], q[at["stance_knee"]]
        col = "tab:blue" if data["phase"][i] == 0 else "tab:gray"
        ax.plot([c1[0], knee1[0], hip[0]], [c1[1], knee1[1], hip[1]], color="k", lw=1.0)
        ax.plot([hip[0], knee[0], c3[0]], [hip[1], knee[1], c3[1]], color=col, lw=1.0)
        for c, d, fc in ((c1, hip - c1, "k"), (c3, knee - c3, col)):
            u = d / np.linalg.norm(d)
            a = np.arctan2(-u[1], -u[0]) - np.pi / 2 + ang  # the half circle below the foot centre, along the leg
            ax.plot(c[0] + p.R * np.cos(a), c[1] + p.R * np.sin(a), color=fc, lw=0.5, alpha=0.35)
        ax.plot(*hip, "o", color="k", ms=2.5)
    ax.axhline(0.0, color="k", lw=1.0)
    ax.set_aspect("equal")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Z [m]")
    g = data["gait"]
    ax.set_title(f"Kneed UVPDW, phi = {data['phi']} rad, R = {p.R} m: speed {g.speed:.3f} m/s, "
                 f"alpha {g.alpha:.3f} rad, max |multiplier| {g.max_multiplier:.3f} (blue: knee free)", fontsize=9)
    return save(fig, stem)


def plot_fig4(data: dict, stem) -> list[Path]:
    """Clearance [mm] of the swing sole against the step phase for each m3."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    cmap = plt.get_cmap("viridis")
    n = len(data["rows"])
    for k, r in enumerate(data["rows"]):
        if not r["converged"]:
            ax.plot([], [], color="r", label=f"m3 = {r['m3']:.1f} kg: no gait")
            continue
        lab = f"m3 = {r['m3']:.1f} kg" + (" (scuffs)" if r["scuffs"] else "")
        ax.plot(r["s"], 1000 * r["clearance"], color=cmap(k / max(n - 1, 1)), lw=1.0, label=lab)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("time / step period")
    ax.set_ylabel("swing sole clearance [mm]")
    ax.set_title(f"Fig. 4: foot clearance, m2 + m3 = {data['total']} kg, R = {data['R']} m, phi = {data['phi']} rad", fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    return save(fig, stem)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0] if argv else "out")
    files = plot_fig3(fig3_data(), out / "fig3") + plot_fig4(fig4_data(), out / "fig4")
    print("\n".join(map(str, files)))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Figures of the gaits of any registered model: metrics against R, a stick diagram, the limit cycle."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from semifoot_gen.reporting.figures.common import _plt, save
from semifoot_gen.models.registry import default_name, model_of

METRICS = ("speed", "period", "step_length", "alpha", "energy_loss", "residual")


def gait_family_data(params, phi=0.015, R=None, progress=False) -> dict:
    """UVPDW gaits over R at virtual slope phi (continuation in R): arrays of the Gait metrics (NaN where no gait)."""
    from semifoot_gen.analysis.continuation import continuation
    from semifoot_gen.controllers import UVPDW

    model = model_of(params)
    R = np.linspace(0.0, 0.9, 19) if R is None else np.asarray(R, float)
    fam = continuation(params, UVPDW(phi=phi), "R", R, progress=progress)
    out = {"R": R, "phi": np.array(phi), "exists": fam.converged}
    for key in METRICS:
        out[key] = fam.array(key)
    out["max_abs_multiplier"] = fam.array("max_multiplier")
    out["state"] = np.array([g.state if g.converged else np.full(model.n_state, np.nan) for g in fam.gaits])
    return out


def world_points(params, traj) -> np.ndarray:
    """(N, n_points, 2) landmark positions in the world frame [m] (rows: the kernels' POINT_NAMES)."""
    from semifoot_gen.analysis.dynamics import points

    P = points(params, traj.theta)
    return P + traj.offsets[np.minimum(traj.step, traj.offsets.shape[0] - 1)][:, None, :]


def gait_trajectory_data(params, phi, state, steps=4, controller=None, **sim_kw) -> dict:
    """``steps`` steps from the post-impact ``state`` (UVPDW(phi) by default), with world-frame landmarks per sample."""
    from semifoot_gen.analysis.simulate import simulate
    from semifoot_gen.controllers import UVPDW

    model = model_of(params)
    ctrl = UVPDW(phi=phi) if controller is None else controller
    tr = simulate(params, ctrl, np.asarray(state, float), steps=steps, **sim_kw)
    return {"t": tr.t, "theta": tr.theta, "dtheta": tr.dtheta, "u_H": tr.u_H, "E": tr.E, "X_g": tr.X_g,
            "step": tr.step, "phase": tr.phase, "clearance": tr.clearance, "points": world_points(params, tr),
            "R": np.array(params.R), "phi": np.array(phi), "model": model.name,
            "impact_t": tr.impacts.t, "impact_energy_change": tr.impacts.energy_change}


def plot_stick(traj, stem, params=None, every=0.2, title=None) -> list[Path]:
    """Stick diagram of any model: its links every ``every`` seconds, foot circles of radius R (colour: time)."""
    from semifoot_gen.models.registry import model_named

    plt = _plt()
    model = model_named(str(traj.get("model", default_name())))
    K = model.kernels
    idx = {name: i for i, name in enumerate(K.POINT_NAMES)}
    t, P = traj["t"], traj["points"]
    R = float(traj["R"])
    fig, ax = plt.subplots(figsize=(9, 3.2), constrained_layout=True)
    nxt = t[0]
    arc = np.linspace(np.pi, 2 * np.pi, 30)
    for i in range(t.size):
        if t[i] + 1e-12 < nxt:
            continue
        nxt = t[i] + every
        col = plt.cm.viridis(t[i] / max(t[-1], 1e-12))
        for a, b in model.links:
            pa, pb = P[i, idx[a]], P[i, idx[b]]
            ax.plot([pa[0], pb[0]], [pa[1], pb[1]], color=col, lw=0.9)
        if R > 0:
            for foot in ("stance_foot", "swing_foot"):
                c = P[i, idx[foot]]
                ax.plot(c[0] + R * np.cos(arc), c[1] + R * np.sin(arc), color=col, lw=0.4)
        ax.plot(*P[i, idx["hip"]], "o", color=col, ms=2.5)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Z [m]")
    ax.set_title(title or f"{model.name} UVPDW, R = {R:g} m, phi = {float(traj['phi']):g} rad: stick diagram (colour: time)",
                 fontsize=9)
    return save(fig, stem)


def plot_phase(traj, stem) -> list[Path]:
    """The limit cycle in (theta, dtheta) of the stance and swing legs."""
    plt = _plt()
    th, dth = traj["theta"], traj["dtheta"]
    fig, ax = plt.subplots(figsize=(5.2, 4.2), constrained_layout=True)
    ax.plot(th[:, 0], dth[:, 0], lw=0.9, label=r"stance leg $\theta_1$")
    ax.plot(th[:, 1], dth[:, 1], lw=0.9, label=r"swing leg $\theta_2$")
    ax.set_xlabel(r"$\theta$ [rad]")
    ax.set_ylabel(r"$\dot\theta$ [rad/s]")
    ax.legend(fontsize=8)
    ax.set_title(f"{traj.get('model', default_name())} UVPDW limit cycle, R = {float(traj['R']):g} m, "
                 f"phi = {float(traj['phi']):g} rad", fontsize=9)
    return save(fig, stem)


def plot_gait_metrics(fam, stem, title=None) -> list[Path]:
    """Speed, period, loss and max |multiplier| against R (stable: dots, unstable: crosses)."""
    plt = _plt()
    R = fam["R"]
    stable = fam["max_abs_multiplier"] < 1
    fig, axs = plt.subplots(1, 4, figsize=(13, 3.2), constrained_layout=True)
    for ax, key, lab in zip(axs, ("speed", "period", "energy_loss", "max_abs_multiplier"),
                            ("walking speed [m/s]", "step period [s]", r"$|\Delta E|$ per step [J]", "max |Floquet multiplier|")):
        ax.plot(R, fam[key], "-", color="0.6", lw=0.8)
        ax.plot(R[stable], fam[key][stable], "o", ms=3.5, label="stable")
        ax.plot(R[~stable & fam["exists"]], fam[key][~stable & fam["exists"]], "x", ms=4, label="unstable")
        ax.set_xlabel("foot radius R [m]")
        ax.set_ylabel(lab)
    axs[3].axhline(1.0, color="k", lw=0.6)
    axs[0].legend(fontsize=8)
    fig.suptitle(title or f"UVPDW gaits against R (phi = {float(fam['phi']):g} rad)", fontsize=10)
    return save(fig, stem)


def pick_gait(fam, R_pref=0.3):
    """Index of the stable gait nearest R_pref (any gait if none is stable; None if none exists)."""
    ok = np.flatnonzero(fam["exists"])
    if ok.size == 0:
        return None
    stable = ok[fam["max_abs_multiplier"][ok] < 1]
    pool = stable if stable.size else ok
    return int(pool[np.argmin(np.abs(fam["R"][pool] - R_pref))])

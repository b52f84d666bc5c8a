"""The first figure a user makes of a CLI result (`--plot PATH`): any registered model, one file each.

- a gait: its stick diagram (the model's drawing every ``every`` seconds) and its phase portrait;
- a sweep of N: contours of sigma1 and sigma2 over the two swept axes;
- a gait map: existence and stability, and max |multiplier|, over R x phi.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def _figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path) -> Path:
    from semifoot_gen.reporting.outputs import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, metadata={"Software": None} if path.suffix.lower() == ".png" else None)
    return path


def gait_figure(traj, path, every: float = 0.12, title: str = "") -> Path:
    """Stick diagram (poses every ``every`` s, colour: time) and phase portrait (theta_i, dtheta_i) of a walk."""
    from matplotlib import colormaps

    from semifoot_gen.models.registry import model_of
    from semifoot_gen.reporting.animation import build_frames, frame_times

    params = traj.params
    model = model_of(params)
    frames = build_frames(traj, params, frame_times(traj.t, 1.0 / every))
    idx = {n: i for i, n in enumerate(model.kernels.POINT_NAMES)}
    fig = _figure((12, 4.2))
    ax, bx = fig.subplots(1, 2, width_ratios=(2.2, 1))
    cmap = colormaps["viridis"]
    sides = model.drawing.sides if model.drawing is not None else (-1,) * len(model.links)
    for k in range(frames.t.size):
        col = cmap(k / max(frames.t.size - 1, 1))
        P = frames.points[k]
        for (a, b), side in zip(model.links, sides):
            if side is not None:
                ax.plot(*np.array([P[idx[a]], P[idx[b]]]).T, color=col, lw=1.0)
        for _, poly in frames.outlines[k]:
            ax.plot(poly[:, 0], poly[:, 1], color=col, lw=0.5)
    x = np.array([frames.points[:, :, 0].min() - 0.2, frames.points[:, :, 0].max() + 0.2])
    ax.plot(x, -np.tan(float(params.gamma)) * x, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Z [m]")
    ax.set_title(title or f"{model.name}, {traj.controller.describe()}: stick diagram (colour: time), {traj.steps} steps",
                 fontsize=9)
    for i, name in enumerate(model.state_names[: model.n_dof]):
        bx.plot(traj.theta[:, i], traj.dtheta[:, i], lw=0.9, label=name)
    bx.set_xlabel(r"$\theta$ [rad]")
    bx.set_ylabel(r"$\dot\theta$ [rad/s]")
    bx.legend(fontsize=8)
    bx.set_title("phase portrait (legs swap at each heel-strike)", fontsize=9)
    return _save(fig, path)


def sweep_figure(data: dict, x: str, y: str, path, title: str = "") -> Path:
    """Filled contours of sigma1 and sigma2 [kg m^2] of N over data[x] (rows) x data[y] (columns)."""
    fig = _figure((11, 4.2))
    X, Y = np.meshgrid(np.asarray(data[x], float), np.asarray(data[y], float), indexing="ij")
    for ax, key in zip(fig.subplots(1, 2), ("sigma1", "sigma2")):
        Z = np.asarray(data[key], float)
        if min(Z.shape) < 2:  # a single line: contours need a grid
            ax.plot(X.ravel() if X.shape[0] > 1 else Y.ravel(), Z.ravel())
            ax.set_xlabel(x if X.shape[0] > 1 else y)
            ax.set_ylabel(f"{key} [kg m^2]")
        else:
            cs = ax.contourf(X, Y, Z, levels=16, cmap="viridis")
            ax.contour(X, Y, Z, levels=cs.levels[::3], colors="k", linewidths=0.4)
            fig.colorbar(cs, ax=ax, label=f"{key} [kg m^2]")
            ax.set_xlabel(x)
            ax.set_ylabel(y)
        ax.set_title(key + (" (the largest singular value of N)" if key == "sigma1" else ""), fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def stability_figure(x, y, exists, stable, max_multiplier, path, xlabel="R [m]", ylabel="phi [rad]",
                     title: str = "") -> Path:
    """Stability map over x (rows of the arrays) x y: none / unstable / stable, and max |multiplier|."""
    from matplotlib.colors import ListedColormap

    fig = _figure((11, 4.2))
    kind = np.where(np.asarray(stable, bool), 2, np.where(np.asarray(exists, bool), 1, 0)).T
    a, b = fig.subplots(1, 2)
    im = a.pcolormesh(x, y, kind, shading="nearest", cmap=ListedColormap(["#dddddd", "#f4a261", "#2a9d8f"]),
                      vmin=-0.5, vmax=2.5)
    fig.colorbar(im, ax=a).set_ticks([0, 1, 2], labels=["no gait", "unstable", "stable"])
    a.set_title("gait exists / stable", fontsize=9)
    m = np.ma.masked_invalid(np.asarray(max_multiplier, float).T)
    im = b.pcolormesh(x, y, m, shading="nearest", cmap="viridis")
    fig.colorbar(im, ax=b, label="max |Floquet multiplier|")
    if m.count() and m.min() < 1 < m.max():
        b.contour(x, y, m.filled(np.nan), levels=[1.0], colors="w", linewidths=1.2)
    b.set_title("max |multiplier| (white: 1)", fontsize=9)
    for ax in (a, b):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)

"""Sole shapes of convex feet drawn in the leg frame: the optimal foot beside the paper's."""

from __future__ import annotations


import numpy as np

from semifoot_gen.reporting.figures.common import _plt, save


def sole_curve(params, n: int = 181) -> np.ndarray:
    """(n, 2) sole points s(psi) [m] over [psi_heel, psi_toe] in the leg frame: (forward f, up = -d), hip at 0."""
    from semifoot_gen.models.convex.kernels import K

    p = params.vector()
    lo, hi = max(params.psi_heel, -1.2), min(params.psi_toe, 1.2)
    out = np.empty((n, 2))
    buf = np.empty(4)
    for i, psi in enumerate(np.linspace(lo, hi, n)):
        K.sole_point(float(psi), p, buf)
        out[i] = buf[0], -buf[1]
    return out


def plot_soles(feet, stem, title: str = "") -> list:
    """feet: [(label, ConvexFootParams)]; draws each sole (and the leg axis, hip at the top) side by side."""
    plt = _plt()
    fig, axes = plt.subplots(1, len(feet), figsize=(3.0 * len(feet), 3.6), sharey=True, squeeze=False)
    for ax, (label, p) in zip(axes[0], feet):
        c = sole_curve(p)
        ax.plot([0.0, 0.0], [0.0, -p.l], color="0.6", lw=1.0, ls="--", label="leg axis")
        ax.plot([0.0, p.e], [-p.l, -p.l], color="0.6", lw=0.8)
        ax.plot(c[:, 0], c[:, 1], color="C0", lw=2.0, label="sole")
        ax.plot([0.0], [0.0], "ko", ms=5)
        ax.set_title(f"{label}\ne={p.e:.3g} m, rho0={p.rho0:.3g} m\nrho1={p.rho1:.3g}, rho2={p.rho2:.3g}, "
                     f"psi_toe={p.psi_toe:.3g}", fontsize=8)
        ax.set_aspect("equal")
        ax.set_xlim(-0.5, 0.5)
        ax.set_ylim(-p.l - 0.1, 0.05)
        ax.set_xlabel("forward f [m]")
    axes[0][0].set_ylabel("up (-d) [m], hip at 0")
    if title:
        fig.suptitle(title, fontsize=9, y=1.06)
    return save(fig, stem)




def sole_outlines(theta, points, params, names) -> list:
    """Both legs (hip to the leg's end l d) and their soles at their true shape, in the frame of ``points``.

    The links of the model end at the sole point that touches, not at the leg's end, so the legs are drawn here
    (models/drawing.py Drawing.outlines).
    """
    from semifoot_gen.models.drawing import STANCE, SWING, leg_frame

    c = sole_curve(params, 61)
    hip = points[names.index("hip")]
    out = []
    for side, angle in ((STANCE, theta[0]), (SWING, theta[1])):
        d, f = leg_frame(float(angle))
        curve = hip + c[:, :1] * f - c[:, 1:] * d
        out.append((side, np.vstack([hip, hip + params.l * d])))
        out.append((side, np.vstack([curve, curve[:1]])))
    return out

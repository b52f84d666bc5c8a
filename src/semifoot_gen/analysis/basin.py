"""Basins of attraction by cell mapping on a slice of the Poincaré section (Schwab and Wisse 2001).

A slice through the gait's fixed point x* along one or two section
coordinates (``plane``: names or indices of ``model.section_names``; the other
coordinates stay at x*) is gridded; every cell centre walks, all cells in one
compiled batch per step (hybrid/batch.py), until it falls, reaches a known
gait (within ``tol`` of x*, or of any state of ``gait.states`` for a period-n
gait; relative to each coordinate's scale) or runs out of ``max_steps``.

Outcomes: 0 fell, 1 reached the gait, 2 step limit.  The basin area is the
reaching cells' count times the cell area (units of the two coordinates); the
largest inscribed disc is the distance from x* to the nearest cell centre that
does not reach the gait, in coordinates scaled by the slice's half-widths
(1 = the slice's edge).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from semifoot_gen.analysis.engine import full_state, prepare
from semifoot_gen.errors import InputError
from semifoot_gen.hybrid import layout as L
from semifoot_gen.hybrid import variational as V
from semifoot_gen.hybrid.batch import step_batch

FELL, REACHED, LIMIT = 0, 1, 2


@dataclasses.dataclass(frozen=True)
class Basin:
    """A basin slice: axes, outcome and steps per cell, area, inscribed disc (module docstring)."""

    plane: tuple  # names of the sliced coordinates
    axes: tuple  # the grid values of each
    outcome: np.ndarray  # (n1[, n2]) FELL / REACHED / LIMIT
    steps: np.ndarray  # steps walked by each cell
    fixed_point: np.ndarray  # x*
    area: float
    disc_radius: float  # scaled (1 = the slice's half-width)
    half_widths: np.ndarray
    indices: tuple  # section indices of the plane's coordinates

    def cell_state(self, index) -> np.ndarray:
        """The section point of the cell at ``index`` (a tuple of grid indices)."""
        x = self.fixed_point.copy()
        for k, (name_i, ax) in enumerate(zip(self.indices, self.axes)):
            x[name_i] = ax[index[k]]
        return x

    def plot(self, path):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5, 4))
        if self.outcome.ndim == 2:
            ax.pcolormesh(self.axes[1], self.axes[0], self.outcome, shading="nearest", cmap="viridis", vmin=0, vmax=2)
            ax.set_xlabel(self.plane[1]), ax.set_ylabel(self.plane[0])
            ax.plot(self.fixed_point[self.indices[1]], self.fixed_point[self.indices[0]], "r+", ms=12)
        else:
            ax.plot(self.axes[0], self.outcome, ".")
            ax.set_xlabel(self.plane[0]), ax.set_ylabel("outcome (0 fell, 1 gait, 2 limit)")
        ax.set_title(f"basin: area {self.area:.3g}, disc {self.disc_radius:.3g}")
        fig.savefig(path, dpi=120, bbox_inches="tight")
        plt.close(fig)
        return path


def basin(params, controller, gait, plane=(0, 1), grid=(41, 41), *, half_widths=None, tol: float = 1e-6,
          max_steps: int = 200, rtol: float = 1e-10, atol: float = 1e-12, min_alpha: float = 0.01) -> Basin:
    """The basin slice of ``gait`` (module docstring); ``half_widths`` default 0.5 |x*_i| (0.1 where x*_i = 0)."""
    eng = prepare(params, controller, rtol=rtol, atol=atol, min_alpha=min_alpha)
    model = eng.model
    names = model.section_names
    plane = (plane,) if isinstance(plane, (str, int)) else tuple(plane)
    plane = plane[: model.n_section]
    try:
        idx = [names.index(p) if isinstance(p, str) else int(p) for p in plane]
    except ValueError:
        raise InputError(f"plane={plane!r}: coordinates of the {model.name} section are {', '.join(names)}") from None
    if len(set(idx)) != len(idx) or not all(0 <= i < len(names) for i in idx):
        raise InputError(f"plane={plane!r} must name distinct coordinates of {', '.join(names)}")
    grid = tuple(int(g) for g in np.atleast_1d(grid))[: len(idx)]
    if len(grid) != len(idx) or min(grid) < 2:
        raise InputError(f"grid={grid!r} needs one size >= 2 per plane coordinate")
    xs = model.section_point(full_state(model, gait.state), eng.p)
    targets = np.atleast_2d(getattr(gait, "states", gait.state[None]))
    targets = np.array([model.section_point(full_state(model, s), eng.p) for s in targets])
    hw = np.array([0.5 * abs(xs[i]) or 0.1 for i in idx]) if half_widths is None else np.asarray(half_widths, float)
    axes = tuple(np.linspace(xs[i] - h, xs[i] + h, n) for i, h, n in zip(idx, hw, grid))
    mesh = np.meshgrid(*axes, indexing="ij")
    X = np.tile(xs, (mesh[0].size, 1))
    for k, i in enumerate(idx):
        X[:, i] = mesh[k].ravel()
    scale = np.maximum(np.abs(xs), 1e-3)
    outcome, steps = _walk_cells(eng, X, targets, scale, tol, max_steps)
    outcome, steps = outcome.reshape(grid), steps.reshape(grid)
    cell = np.prod([ax[1] - ax[0] for ax in axes])
    scaled = np.stack([(m - xs[i]) / h for m, i, h in zip(mesh, idx, hw)], axis=-1)
    dist = np.linalg.norm(scaled, axis=-1)
    out = dist[outcome != REACHED]
    b = Basin(tuple(names[i] for i in idx), axes, outcome, steps, xs, float(np.sum(outcome == REACHED) * cell),
              float(out.min()) if out.size else float("inf"), hw, tuple(idx))
    return b


def _walk_cells(eng, X, targets, scale, tol, max_steps):
    model = eng.model
    N = X.shape[0]
    outcome = np.full(N, LIMIT)
    steps = np.zeros(N, np.int64)
    Y = np.array([model.full_state(x, eng.p) for x in X])
    live = np.flatnonzero(np.all(np.isfinite(Y), axis=1))
    outcome[np.setdiff1d(np.arange(N), live)] = FELL
    P = np.tile(eng.p, (N, 1))
    C = np.tile(eng.c, (N, 1))
    for _ in range(int(max_steps)):
        if live.size == 0:
            break
        st, Y1, _ = step_batch(*eng.funcs, V.NULL_FLOW_JAC, V.NULL_JUMP_JAC, np.ascontiguousarray(Y[live]), P[live],
                               C[live], eng.opts, model.n_aux)
        ok = st == L.WALKED
        outcome[live[~ok]] = FELL
        live, Y1 = live[ok], Y1[ok]
        steps[live] += 1
        x1 = np.array([model.section_point(y, eng.p) for y in Y1]).reshape(-1, model.n_section)
        near = np.min(np.max(np.abs(x1[:, None, :] - targets[None]) / scale, axis=2), axis=1) < tol
        outcome[live[near]] = REACHED
        live, Y = live[~near], Y
        Y[live] = Y1[~near]
    return outcome, steps

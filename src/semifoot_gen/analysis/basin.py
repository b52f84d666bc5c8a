"""Basins of attraction by cell mapping on a slice of the Poincaré section (Schwab and Wisse 2001).

A slice through the gait's fixed point x* along one or two section
coordinates (``plane``: names or indices of ``model.section_names``; the other
coordinates stay at x*) is gridded; every cell centre walks, all cells in one
compiled batch per step (hybrid/batch.py), until it falls, reaches a known
gait (within ``tol`` of x*, or of any state of ``gait.states`` for a period-n
gait; relative to each coordinate's scale) or runs out of ``max_steps``.

Outcomes: 0 fell, 1 reached the gait, 2 step limit, 3 failed (the walk of
that cell raised; its ``status`` says why, and the sweep goes on).  The basin area is the
reaching cells' count times the cell area (units of the two coordinates); the
largest inscribed disc is the distance from x* to the nearest cell centre that
does not reach the gait, in coordinates scaled by the slice's half-widths
(1 = the slice's edge).

The cells walk in this process (``store=None``) or on the atlas engine
(``store=`` a Zarr directory: chunks of cells on Dask, resumable, a store of
another slice refused with the differences); both give the same numbers.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from semifoot_gen.analysis.basin_walk import FAILED, FELL, LIMIT, REACHED, walk_cells
from semifoot_gen.analysis.engine import full_state, prepare
from semifoot_gen.errors import InputError

__all__ = ["Basin", "basin", "FELL", "REACHED", "LIMIT", "FAILED"]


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
    status: np.ndarray | None = None  # per cell: "fell", "reached the gait", "step limit" or "error: ..."
    store: str | None = None  # the Zarr store of the cells (atlas engine), None if walked in process

    @property
    def failed(self) -> int:
        """Cells whose walk raised (outcome FAILED)."""
        return int(np.sum(self.outcome == FAILED))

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
            ax.pcolormesh(self.axes[1], self.axes[0], np.where(self.outcome == FAILED, np.nan, self.outcome),
                          shading="nearest", cmap="viridis", vmin=0, vmax=2)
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
          max_steps: int = 200, rtol: float = 1e-10, atol: float = 1e-12, min_alpha: float = 0.01, store=None,
          chunk=None, client=None, scheduler=None, workers=None, progress: bool = False) -> Basin:
    """The basin slice of ``gait`` (module docstring); ``half_widths`` default 0.5 |x*_i| (0.1 where x*_i = 0).

    ``store=None``: the cells walk in this process (``workers`` threads, default 1, chunks of ``chunk``
    cells); ``store=PATH``: on the atlas engine (a Zarr directory, chunked and resumable), on ``client`` /
    ``scheduler`` / an embedded LocalCluster of ``workers`` processes (default one per core).
    """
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
    walk = (targets, scale, float(tol), int(max_steps), dict(rtol=rtol, atol=atol, min_alpha=min_alpha),
            {"plane": [names[i] for i in idx], "grid": list(grid), "half_widths": [float(h) for h in hw]})
    how = dict(store=store, chunk=chunk, client=client, scheduler=scheduler, workers=workers, progress=progress)
    cells = _cells(eng, params, controller, X, walk, **how)
    outcome, steps = cells["outcome"].reshape(grid), cells["steps"].reshape(grid)
    cell = np.prod([ax[1] - ax[0] for ax in axes])
    scaled = np.stack([(m - xs[i]) / h for m, i, h in zip(mesh, idx, hw)], axis=-1)
    dist = np.linalg.norm(scaled, axis=-1)
    out = dist[outcome != REACHED]
    return Basin(tuple(names[i] for i in idx), axes, outcome, steps, xs, float(np.sum(outcome == REACHED) * cell),
                 float(out.min()) if out.size else float("inf"), hw, tuple(idx), cells["status"].reshape(grid),
                 None if store is None else str(store))


def _cells(eng, params, controller, X, walk, *, store, chunk, client, scheduler, workers, progress) -> dict:
    """{outcome, steps, status} of the cells X: walked in this process or on the atlas engine (``store``)."""
    from semifoot_gen.analysis.chunked import in_process
    import semifoot_gen.atlases.basin_points as worker

    targets, scale, tol, max_steps, engine_kw, slice_ = walk
    if store is None:
        if client is not None or scheduler is not None:
            raise InputError("client= / scheduler= run on the atlas engine: give store= (a directory) as well")
        return in_process(lambda a, _: walk_cells(eng, a, targets, scale, tol, max_steps), X, np.zeros(len(X)),
                          workers, worker.DEFAULT_CHUNK if chunk is None else chunk)
    import semifoot_gen.atlases.engine as engine
    from semifoot_gen.atlases.rows import make_row_spec, read_rows
    from semifoot_gen.atlases.store import store_path

    problem = {**slice_, "targets": targets.tolist(), "scale": scale.tolist(), "tol": tol, "max_steps": max_steps,
               "engine": {k: float(v) for k, v in engine_kw.items()}}
    spec = make_row_spec(params, controller, "basin_cells", problem, {"cells": X}, chunk, worker.DEFAULT_CHUNK)
    path = store_path(store)
    engine.run(spec, path, client=client, scheduler=scheduler, workers=workers, progress=progress, worker=worker)
    return read_rows(path, ("outcome", "steps", "status"))

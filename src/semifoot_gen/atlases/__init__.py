"""Gait atlases: gaits over 1-4 parameter axes, chunked into a Zarr store, computed on Dask, resumable.

    from semifoot_gen import CompassParams, UVPDW, atlas, atlas_plot
    ds = atlas(CompassParams(), UVPDW(phi=0.015), {"R": (0, 0.9, 10), "phi": (0.005, 0.03, 6)}, "atlas.zarr")
    ds.speed.sel(R=0.3, method="nearest")
    atlas_plot(ds, x="phi", y="R", out="atlas.png")

Modules: spec (axes, grid, chunking, fingerprint), store (Zarr layout,
markers, resume), points (one chunk on a worker), engine (Dask), plot.
"""

from __future__ import annotations

import dataclasses

from semifoot_gen.atlases.plot import atlas_plot
from semifoot_gen.atlases.spec import FIND_DEFAULTS, make_spec
from semifoot_gen.atlases.store import chunks_done, open_atlas, store_path

__all__ = ["atlas", "atlas_plot", "open_atlas", "chunks_done", "ATLAS_FIND_DEFAULTS", "warm_cluster"]
ATLAS_FIND_DEFAULTS = FIND_DEFAULTS


def atlas(params, controller, axes: dict, store, *, chunk=None, client=None, scheduler=None, workers=None,
          progress: bool = True, **find_kw):
    """Gaits of ``params`` under ``controller`` on the grid ``axes``, stored in the Zarr directory ``store``.

    axes       {name: values or (start, stop, num)}, 1 to 4 fields of the parameter dataclass (R, m_H,
               a, gamma, ...) or of the controller (phi); the first varies slowest, the last is the
               continuation axis inside a chunk.
    store      a directory path; created if absent, resumed if it holds this atlas (only chunks not yet
               complete are computed), refused with the differences if it holds another one.
    chunk      points per chunk (default 256: whole lines along the last axis first) or one size per axis.
    client     a dask.distributed Client; or ``scheduler`` an address ("tcp://host:8786"); default an
               embedded LocalCluster with ``workers`` processes (default: one per core), closed at the end.
    progress   tqdm bar of points (done and rate) and the cluster's dashboard address on stderr.
    find_kw    find_gait options (defaults ATLAS_FIND_DEFAULTS = gait_map's).

    Returns the store opened as an xarray Dataset: per point state, period, speed, step_length,
    alpha, energy_loss, balance_residual, multipliers_real / _imag, max_multiplier, residual,
    exists, stable and status (why there is no gait); axes as coordinates; units, parameters,
    model, controller and versions as attributes.  Every point is recorded; a point's failure is
    its status, never an exception.  Bad axes or options raise InputError / ParameterError.
    """
    import semifoot_gen.atlases.engine as engine

    spec = make_spec(params, controller, axes, chunk, find_kw)
    path = store_path(store)
    engine.run(spec, path, client=client, scheduler=scheduler, workers=workers, progress=progress)
    return open_atlas(path)


def warm_cluster(client, params, controller) -> dict:
    """Compile (or load numba's cache) on every worker of ``client`` now; the slowest worker's seconds."""
    import semifoot_gen.atlases.engine as engine

    first = dataclasses.fields(params)[0].name
    spec = make_spec(params, controller, {first: [getattr(params, first)]}, None, {})
    return engine.warm_workers(client, spec)

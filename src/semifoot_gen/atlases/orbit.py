"""Orbit diagrams: the attractor of the step map along one parameter axis, with its Lyapunov exponents.

    from semifoot_gen import Passive, SimplestParams, orbit_diagram, orbit_plot
    ds = orbit_diagram(SimplestParams(), Passive(), "gamma", (0.010, 0.0192, 93), transient=300, keep=64)
    orbit_plot(ds, out="orbit.png")

In process (``store=None``: chunks on threads, the result in memory) or on
the atlas engine (``store=`` a Zarr directory: chunked, resumable, on Dask).
"""

from __future__ import annotations

import concurrent.futures
import time

from semifoot_gen.atlases.orbit_spec import DEFAULT_CHUNK, make_orbit_spec

__all__ = ["orbit_diagram", "open_orbit", "DEFAULT_CHUNK"]


def orbit_diagram(params, controller, name, values, *, transient: int = 200, keep: int = 100, start=None,
                  store=None, chunk=None, client=None, scheduler=None, workers=None, progress: bool = True,
                  kick: float = 1e-4, distinct_tol: float = 1e-6, **find_kw):
    """Walk the step map along ``values`` of the field ``name``; the last ``keep`` steps at each value.

    name        a field of the parameters (gamma, R, m_H, a, ...) or of the controller (phi)
    values      a list of values, walked in the order given, or a (start, stop, num) range (inclusive)
    transient   steps discarded at each value before the kept ones (>= 0)
    keep        kept steps per value (>= 1): post-impact states, step periods, exact step Jacobians
    start       a state, section point or Gait to start each chunk's first value from (default: the
                period-1 gait there when stable, else the end of a ramp in from the nearest preceding
                value with a stable one, at most 20 intermediate values of ``transient`` steps each; the
                axis's first value, or a ramp that fell, from the gait displaced by ``kick`` [rad, rad/s]
                along its leading eigenvector; analysis/orbit_start.py).  Inside a chunk each value starts
                where the previous one ended (analysis/orbit.py: the rule after a failure)
    chunk       values per chunk (default 50): contiguous runs of the axis, each started afresh; a chunk's
                start does not depend on it, the numbers do (the transients; docs/guide/orbit-diagram.md)
    store       None: computed in this process, ``workers`` threads (default 1), returned in memory;
                a directory path: the atlas engine (created, or resumed: only the chunks not yet complete
                are computed; a store of other settings is refused), on ``client`` / ``scheduler`` / an
                embedded LocalCluster of ``workers`` processes (default one per core)
    distinct_tol  max-norm distance [rad, rad/s] within which kept section points count as one
    find_kw     find_gait options: the integration tolerances of the walk (rtol, atol, t_max, h_max, model
                options) and the search of the start gaits (defaults ATLAS_FIND_DEFAULTS)

    Returns an xarray Dataset over the axis: ``state`` (value, step, component), ``period`` (value, step)
    [s], ``lyapunov`` (value, exponent) [1/step] and ``max_lyapunov``, ``distinct`` (the number of distinct
    kept points), ``status`` ("walked" or why not), ``start``, ``steps`` walked and ``start_state``.  A value
    that fails is recorded with its reason, never raised.  Bad input raises InputError / ParameterError.
    """
    spec = make_orbit_spec(params, controller, name, values, transient=transient, keep=keep, start=start,
                           chunk=chunk, kick=kick, distinct_tol=distinct_tol, find_kw=find_kw)
    if store is None:
        return _in_process(spec, workers, progress, client, scheduler)
    import semifoot_gen.atlases.engine as engine
    import semifoot_gen.atlases.orbit_points as worker
    from semifoot_gen.atlases.store import store_path

    path = store_path(store)
    engine.run(spec, path, client=client, scheduler=scheduler, workers=workers, progress=progress, worker=worker)
    return open_orbit(path)


def open_orbit(store):
    """The orbit diagram in ``store`` as an xarray Dataset (InputError if it is not one)."""
    from semifoot_gen.atlases.store import open_atlas, read_fingerprint, store_path
    from semifoot_gen.errors import InputError

    path = store_path(store)
    fp = read_fingerprint(path)
    if fp is None:
        raise InputError(f"no orbit-diagram store at {path}")
    if fp.get("kind") != "orbit_diagram":
        raise InputError(f"{path} is a gait atlas, not an orbit diagram (open it with open_atlas)")
    return open_atlas(path)


def _in_process(spec, workers, progress, client, scheduler):
    import semifoot_gen.atlases.orbit_points as worker
    from semifoot_gen.errors import InputError

    if client is not None or scheduler is not None:
        raise InputError("client= / scheduler= run on the atlas engine: give store= (a directory) as well")
    n = 1 if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InputError(f"workers={workers!r} must be an integer >= 1")
    from tqdm import tqdm

    t0 = time.perf_counter()
    sizes = worker.warm(spec)
    ds, _ = worker.template(spec, sizes, worker.attributes(spec), lazy=False)
    with concurrent.futures.ThreadPoolExecutor(n) as pool, \
            tqdm(total=spec.size, desc="orbit", unit="value", disable=None if progress else True) as bar:
        futs = [pool.submit(worker.run_chunk, spec, idx, sizes) for idx in spec.chunks()]
        try:
            for fut in concurrent.futures.as_completed(futs):
                res = fut.result()
                region = spec.slices(res["index"])[0]
                for k, arr in res["arrays"].items():
                    ds[k].values[region] = arr
                ds["chunk_writes"].values[res["index"]] += 1
                bar.update(res["points"])
        finally:
            for f in futs:
                f.cancel()
    ds.attrs["seconds"] = time.perf_counter() - t0
    return ds

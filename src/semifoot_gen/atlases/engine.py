"""The atlas engine: Dask distributed, one task per chunk; the client writes each finished chunk.

Workers only compute (they need no access to the store, so a cluster
without a shared file system works as well); the client writes a chunk's
arrays and then its marker as soon as the chunk's result arrives.  A worker
left running after its client was killed can therefore never write.

By default the engine starts an embedded ``LocalCluster`` with one worker
process per core (``processes=True, threads_per_worker=1``); ``scheduler=``
(an address) or ``client=`` (a ``dask.distributed.Client``) use an existing
cluster.  Before the chunks, every worker runs one find_gait at the first
grid point (numba compiles or loads its cache once per worker process).
"""

from __future__ import annotations

import importlib.util
import logging
import os
import sys
import time

from semifoot_gen import InputError, ParameterError

import semifoot_gen.atlases.points as points
import semifoot_gen.atlases.store as store
from semifoot_gen.atlases.meta import attributes
from semifoot_gen.atlases.spec import AtlasSpec


def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def connect(client=None, scheduler=None, workers=None):
    """(client, cleanup): the given client, a client of ``scheduler``, or an embedded LocalCluster."""
    if client is not None:
        if scheduler is not None or workers is not None:
            raise InputError("give client= or scheduler= / workers=, not both")
        return client, lambda: None
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        if workers is not None:
            raise InputError("workers= sizes the embedded cluster; an existing cluster (scheduler=) has its own")
        try:
            c = Client(scheduler, timeout=30)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the Dask scheduler {scheduler}: {' '.join(str(exc).split())}") from None
        return c, c.close
    n = default_workers() if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InputError(f"workers={workers!r} must be an integer >= 1")
    import dask

    # the workers' statistical profiler samples every stack each 10 ms, taking the GIL from find_gait's Newton loop
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        cluster = LocalCluster(n_workers=n, processes=True, threads_per_worker=1, dashboard_address=":0",
                               silence_logs=logging.ERROR)
    c = Client(cluster)

    def cleanup():
        c.close()
        cluster.close()

    return c, cleanup


def describe(client) -> str:
    """'N workers at ADDRESS; dashboard URL' (or why there is no dashboard)."""
    info = client.scheduler_info()
    n = len(info.get("workers", {}))
    if "dashboard" in info.get("services", {}):
        dash = "dashboard " + client.dashboard_link
        if importlib.util.find_spec("bokeh") is None:
            dash += " (its plots need bokeh here: pip install bokeh)"
    else:
        dash = "no dashboard"
    return f"{n} worker{'s' if n != 1 else ''} at {info.get('address', '?')}; {dash}"


def warm_workers(client, spec: AtlasSpec, worker=points) -> dict:
    """Run ``worker.warm`` (default points.warm) once on every worker (in its task thread); the model's array sizes."""
    addrs = sorted(client.scheduler_info().get("workers", {}))
    if not addrs:
        client.wait_for_workers(1, timeout=120)
        addrs = sorted(client.scheduler_info()["workers"])
    futs = [client.submit(worker.warm, spec, workers=[a], allow_other_workers=False, pure=False, key=f"atlas-warm-{a}")
            for a in addrs]
    try:
        results = client.gather(futs)
    except (InputError, ParameterError, TypeError) as exc:
        raise InputError(f"find_gait options {spec.find_kw}: {' '.join(str(exc).split())}") from None
    return {"state": results[0]["state"], "multiplier": results[0]["multiplier"],
            "seconds": max(r["seconds"] for r in results), "workers": len(addrs)}


def run_chunks(client, spec: AtlasSpec, group, todo: list, progress: bool, done_points: int, worker=points) -> int:
    """Compute the chunks ``todo`` (``worker.run_chunk``) on the cluster and write each as it arrives; the points computed."""
    from dask.distributed import as_completed
    from tqdm import tqdm

    sizes = getattr(worker, "sizes_of", store.sizes_of)(group)
    arrays = store.open_arrays(group)
    label = getattr(worker, "LABEL", "atlas")
    futs = [client.submit(worker.run_chunk, spec, idx, sizes, pure=False, key=f"{label}-chunk-{'-'.join(map(str, idx))}")
            for idx in todo]
    computed = 0
    try:
        with tqdm(total=spec.size, initial=done_points, desc=label, unit="pt", disable=None if progress else True,
                  smoothing=0.1, dynamic_ncols=True) as bar:
            for fut in as_completed(futs):
                try:
                    res = fut.result()
                except Exception as exc:  # noqa: BLE001  (not a point failure: the chunk code itself)
                    raise RuntimeError(f"{label} chunk {fut.key} failed on its worker: {type(exc).__name__}: {exc}") from exc
                store.write_chunk(arrays, spec, res["index"], res["arrays"])
                computed += res["points"]
                bar.update(res["points"])
    finally:
        client.cancel([f for f in futs if not f.done()])
    return computed


def run(spec: AtlasSpec, path, *, client=None, scheduler=None, workers=None, progress=True, attrs=None,
        worker=points) -> dict:
    """Fill the store at ``path`` (created if absent); returns what was done (chunks, points, seconds).

    ``worker``: the module that computes a chunk where it runs (default points, the gait atlas): its
    ``warm(spec)``, ``run_chunk(spec, index, sizes)``, ``template`` (the store's layout, store.create) and
    ``attributes(spec)``; another kind of store (the orbit diagram) brings its own.
    """
    label = getattr(worker, "LABEL", "atlas")
    stored = store.read_fingerprint(path)
    if stored is not None:
        store.refuse_if_different(path, stored, spec)
        group = store.open_group(path)
        if not store.pending(group, spec):
            return {"chunks": 0, "points": 0, "seconds": 0.0, "already": len(spec.chunks())}
    client, cleanup = connect(client, scheduler, workers)
    try:
        if progress:
            print(f"{label}: {describe(client)}", file=sys.stderr, flush=True)
        sizes = warm_workers(client, spec, worker)
        if stored is None:
            attrs = attrs if attrs is not None else getattr(worker, "attributes", attributes)(spec)
            store.create(path, spec, sizes, attrs, getattr(worker, "template", None))
        group = store.open_group(path)
        with store.lock(path):
            todo = store.pending(group, spec)
            already = len(spec.chunks()) - len(todo)
            if progress and already:
                print(f"{label}: {already} of {len(spec.chunks())} chunks already in {path}; computing {len(todo)}",
                      file=sys.stderr, flush=True)
            t0 = time.perf_counter()
            done_points = spec.size - sum(_points(spec, idx) for idx in todo)
            n = run_chunks(client, spec, group, todo, progress, done_points, worker)
            return {"chunks": len(todo), "points": n, "seconds": time.perf_counter() - t0, "already": already,
                    "warm_seconds": sizes["seconds"]}
    finally:
        cleanup()


def _points(spec: AtlasSpec, idx) -> int:
    n = 1
    for s in spec.slices(idx):
        n *= s.stop - s.start
    return n

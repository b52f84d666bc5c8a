"""The atlas engine: Dask distributed, one task per chunk; the client writes each finished chunk.

Workers only compute (they need no access to the store, so a cluster
without a shared file system works as well); the client writes a chunk's
arrays and then its marker as soon as the chunk's result arrives.  A worker
left running after its client was killed can therefore never write.

What is computed is a *worker module* (``worker=``; default atlases/points.py, the gait atlas), which
defines the whole protocol (every worker module defines all six):

``LABEL``                          str: the name in progress lines, task keys and messages
``warm(spec) -> dict``             compile (or load numba's cache) where it runs; the array sizes the
                                   store needs (``sizes``, e.g. {"state": n, ...}) and ``"seconds"``.
                                   Bad options raise InputError / ParameterError here, before any chunk
``run_chunk(spec, index, sizes)``  -> {"index", "arrays" {name: array of the chunk's region}, "points",
                                   "seconds"}: one chunk, where it runs; a point's failure is data (a
                                   status), never an exception
``sizes_of(group) -> dict``        the sizes, read back from an existing store's zarr group
``template(spec, sizes, attrs)``   -> (xarray Dataset, encoding) of the empty store (store.create)
``attributes(spec) -> dict``       the store's attrs (provenance: parameters, options, versions)

The spec (atlases/spec.py ``AtlasSpec`` or a subclass) gives the chunking (``chunks()``, ``slices``,
``size``) and the ``fingerprint()`` that decides whether a store is resumed or refused.  Worker
modules: atlases/points.py (gait atlas), atlases/orbit_points.py (orbit diagram),
atlases/chain_points.py (MFPT transition rows), atlases/basin_points.py (basin cells).

By default the engine starts an embedded ``LocalCluster`` with one worker
process per core (``processes=True, threads_per_worker=1``); ``scheduler=``
(an address) or ``client=`` (a ``dask.distributed.Client``) use an existing
cluster.  Before the chunks, every worker runs ``worker.warm`` (numba compiles or loads its cache once
per worker process).
"""

from __future__ import annotations

import contextlib
import importlib.util
import logging
import os
import sys
import time

from pathlib import Path

from semifoot_gen import InputError, ParameterError
from semifoot_gen._liveness import Watch
from semifoot_gen.errors import WorkerError
from semifoot_gen.reporting.outputs import probe_writable

import semifoot_gen.atlases.points as points
import semifoot_gen.atlases.store as store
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
        return client, lambda fast=False: None
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        if workers is not None:
            raise InputError("workers= sizes the embedded cluster; an existing cluster (scheduler=) has its own")
        try:
            c = Client(scheduler, timeout=30)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the Dask scheduler {scheduler}: {' '.join(str(exc).split())}") from None
        return c, lambda fast=False: c.close()
    n = default_workers() if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InputError(f"workers={workers!r} must be an integer >= 1")
    import dask

    # the workers' statistical profiler samples every stack each 10 ms, taking the GIL from find_gait's Newton loop
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        # CRITICAL: a worker death is reported once, by the run (WorkerError), not also by the scheduler's log
        cluster = LocalCluster(n_workers=n, processes=True, threads_per_worker=1, dashboard_address=":0",
                               silence_logs=logging.CRITICAL)
    c = Client(cluster)

    def cleanup(fast: bool = False):
        if fast:
            _kill_workers(cluster)
        c.close()
        cluster.close(timeout=2 if fast else None)

    return c, cleanup


def _kill_workers(cluster) -> None:
    """SIGKILL the embedded cluster's worker processes, their nannies told not to restart them.

    A graceful close waits for the running tasks (minutes for a slow point); after Ctrl-C or SIGTERM the
    chunks in flight are lost anyway (the client writes finished chunks only), so the workers go at once.
    """
    import signal

    from distributed.core import Status

    # the cancelled gathers and closing comms would log tracebacks ("Task exception was never retrieved")
    for name in ("asyncio", "distributed", "tornado"):
        logging.getLogger(name).setLevel(logging.CRITICAL)
    for nanny in list(getattr(cluster, "workers", {}).values()):
        try:
            nanny.status = Status.closing_gracefully  # the nanny then closes on the worker's exit instead of restarting it
            pid = nanny.process.process.pid
        except AttributeError:
            continue
        if pid:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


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


def warm_workers(client, spec: AtlasSpec, progress: bool = False, worker=points) -> dict:
    """Run ``worker.warm`` (default points.warm) once on every worker (in its task thread); its array sizes
    (the first worker's), the slowest worker's ``seconds`` and the number of ``workers``."""
    addrs = sorted(client.scheduler_info().get("workers", {}))
    if not addrs:
        client.wait_for_workers(1, timeout=120)
        addrs = sorted(client.scheduler_info()["workers"])
    # other workers allowed: a worker that dies while compiling is replaced under a new address
    futs = [client.submit(worker.warm, spec, workers=[a], allow_other_workers=True, pure=False, key=f"atlas-warm-{a}")
            for a in addrs]
    watch = Watch(worker.LABEL, enabled=progress)
    try:
        results = [_result(f) for f in _as_they_finish(client, futs, watch, "numba compiling (or loading its cache) "
                                                       "on every worker before the first chunk")]
    except (InputError, ParameterError, TypeError) as exc:
        what = f"find_gait options {spec.find_kw}" if spec.find_kw else f"{worker.LABEL} warm-up"
        raise InputError(f"{what}: {' '.join(str(exc).split())}") from None
    return {**results[0], "seconds": max(r["seconds"] for r in results), "workers": len(addrs)}


def _result(fut):
    """The future's result; a task that killed its workers too often (KilledWorker) is a WorkerError."""
    from distributed.scheduler import KilledWorker

    try:
        return fut.result()
    except KilledWorker as exc:
        raise WorkerError(f"{fut.key}: the worker processes running it died, more often than Dask retries "
                          "(distributed.scheduler.allowed-failures); finished chunks are in the store, rerun to resume"
                          ) from None


def _as_they_finish(client, futs, watch, what: str):
    """Yield the futures as they finish, polling (Ctrl-C / SIGTERM are handled at once); liveness lines on ``watch``.

    WorkerError once no worker has been alive for ``watch.seconds`` (the cluster lost every worker).
    """
    from dask.distributed import as_completed

    ac = as_completed(futs)
    n0 = max(1, len(client.scheduler_info().get("workers", {})))
    none_since = None
    while not ac.is_empty():
        batch = ac.next_batch(block=False)
        for fut in batch:
            watch.tick()
            yield fut
        if batch:
            continue
        time.sleep(0.1)
        alive = len(client.scheduler_info().get("workers", {}))
        none_since = None if alive else (none_since or time.monotonic())
        if none_since is not None and time.monotonic() - none_since > watch.seconds:
            raise WorkerError(f"every Dask worker is gone (none for {watch.seconds:.0f} s); finished chunks are in "
                              "the store, rerun to resume")
        watch.check(lambda: _waiting(client, what, alive, n0))


def _waiting(client, what: str, alive: int, n0: int) -> str:
    """What the run waits for: its tasks per worker, and dead workers."""
    running = sum(len(v) for v in client.processing().values())
    text = f"{what}: {running} task{'s' if running != 1 else ''} running on {alive} worker{'s' if alive != 1 else ''}"
    if alive < n0:
        text += f"; {n0 - alive} of {n0} workers died (their tasks are retried on the others and restarted workers)"
    return text + " (a slow point is bounded by point_timeout)"


def run_chunks(client, spec: AtlasSpec, group, todo: list, progress: bool, done_points: int, path: Path,
               worker=points) -> int:
    """Compute the chunks ``todo`` (``worker.run_chunk``) on the cluster and write each as it arrives; the points computed."""
    from tqdm import tqdm

    sizes = worker.sizes_of(group)
    arrays = store.open_arrays(group)
    label = worker.LABEL
    futs = [client.submit(worker.run_chunk, spec, idx, sizes, pure=False, key=f"{label}-chunk-{'-'.join(map(str, idx))}")
            for idx in todo]
    computed = 0
    watch = Watch(label, enabled=progress)
    try:
        with tqdm(total=spec.size, initial=done_points, desc=label, unit="pt", disable=None if progress else True,
                  smoothing=0.1, dynamic_ncols=True) as bar:
            for fut in _as_they_finish(client, futs, watch, "chunks"):
                try:
                    res = _result(fut)
                except WorkerError:
                    raise
                except Exception as exc:  # noqa: BLE001  (not a point failure: the chunk code itself)
                    raise RuntimeError(f"{label} chunk {fut.key} failed on its worker: {type(exc).__name__}: {exc}") from exc
                store.write_chunk(arrays, spec, res["index"], res["arrays"], path)
                computed += res["points"]
                bar.update(res["points"])
    finally:
        client.cancel([f for f in futs if not f.done()])
    return computed


def run(spec: AtlasSpec, path, *, client=None, scheduler=None, workers=None, progress=True, attrs=None,
        worker=points) -> dict:
    """Fill the store at ``path`` (created if absent); returns what was done (chunks, points, seconds).

    The store's lock is taken first: a second run on the same store refuses at once, naming the first.
    ``worker``: the module that computes a chunk where it runs (default points, the gait atlas), with the
    protocol of the module docstring; another kind of store (orbit diagram, MFPT rows, basin) brings its own.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    probe_writable(path.parent)  # a read-only folder or a full disk: OutputError before the cluster starts
    with store.lock(path):
        stored = store.read_fingerprint(path)
        if stored is not None:
            store.refuse_if_different(path, stored, spec)
            if not store.pending(store.open_group(path), spec, path):
                return {"chunks": 0, "points": 0, "seconds": 0.0, "already": len(spec.chunks())}
        client, cleanup = connect(client, scheduler, workers)
        try:
            result = _fill(client, spec, path, stored, progress, attrs, worker)
        except BaseException:
            # the workers are SIGKILLed first; a close that then times out (a loaded machine) must not hide why we stop
            with contextlib.suppress(Exception):
                cleanup(fast=True)
            raise
        cleanup()
        return result


def _fill(client, spec: AtlasSpec, path: Path, stored, progress: bool, attrs, worker=points) -> dict:
    label = worker.LABEL
    if progress:
        print(f"{label}: {describe(client)}", file=sys.stderr, flush=True)
    sizes = warm_workers(client, spec, progress, worker)
    if stored is None:
        attrs = attrs if attrs is not None else worker.attributes(spec)
        store.create(path, spec, sizes, attrs, worker.template)
    group = store.open_group(path)
    todo = store.pending(group, spec, path, say=lambda text: print(f"{label}: {text}", file=sys.stderr, flush=True))
    already = len(spec.chunks()) - len(todo)
    if progress and already:
        print(f"{label}: {already} of {len(spec.chunks())} chunks already in {path}; computing {len(todo)}",
              file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    done_points = spec.size - sum(_points(spec, idx) for idx in todo)
    n = run_chunks(client, spec, group, todo, progress, done_points, path, worker)
    return {"chunks": len(todo), "points": n, "seconds": time.perf_counter() - t0, "already": already,
            "warm_seconds": sizes["seconds"]}


def _points(spec: AtlasSpec, idx) -> int:
    n = 1
    for s in spec.slices(idx):
        n *= s.stop - s.start
    return n

"""Robustness benchmarks: the rimless wheel's MFPT to 1 %, the compass's terrain-chain rows in-process vs Dask.

* rimless wheel (n=8, hub point mass) on slopes N(0.12, 0.05^2): `mfpt(...)` at its default mesh study, the
  relative error against a much finer chain (mesh 3200, 128 nodes), and the Monte Carlo runs a 1 % standard
  error would need (from the chain's own answer and the sample's spread);  target: < 10 s to 1 %.
* compass (Table I, R=0.3 m, passive on 3 deg) on height terrain N(0, (5 mm)^2): the transition rows of
  CELLS cells x 20 equal-probability nodes (one step-map evaluation each, boundaries bisected), in this process
  and on a Dask LocalCluster of 2 single-threaded worker processes (chunks of 250 cells, each worker builds
  its chain once);  target: the Dask rate per worker >= 90 % of the in-process rate.  CELLS defaults to
  10^4 (SEMIFOOT_BENCH_CELLS to change it).  The chain's rows here are the rows a mesh of the reachable set
  would have (sample states); the Dask path is dask.distributed directly, not yet the atlas engine.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from bench_common import machine, table

CELLS = int(os.environ.get("SEMIFOOT_BENCH_CELLS", "10000"))
CHUNK = 250
_CHAIN = {}


def _chain():
    if "c" not in _CHAIN:
        from semifoot_gen import CompassParams, Passive
        from semifoot_gen.analysis.terrain import height_terrain
        from semifoot_gen.analysis.terrain_chain import StepMapChain

        _CHAIN["c"] = StepMapChain(CompassParams(gamma=math.radians(3.0), R=0.3), Passive(), height_terrain(0.005),
                                   nodes=20, box_walks=40, box_steps=10)
    return _CHAIN["c"]


def rows_of(start, stop):
    """The chain rows of cells start..stop (sample states, cycled), as the number of evaluations done."""
    c = _chain()
    idx = np.arange(start, stop) % len(c.sample)
    Y = np.array([c.sample[i][0] for i in idx])
    before = c.evaluations
    c.rows(Y)
    return c.evaluations - before


def rimless():
    from semifoot_gen import Passive, RimlessParams
    from semifoot_gen.analysis.mfpt import mfpt
    from semifoot_gen.analysis.terrain import slope_terrain

    p, T = RimlessParams(gamma=0.12), slope_terrain(0.05)
    mfpt(p, Passive(), T)  # imports, first use
    t = time.perf_counter()
    r = mfpt(p, Passive(), T)
    dt = time.perf_counter() - t
    ref = mfpt(p, Passive(), T, mesh=(3200,), nodes=128).mfpt
    from semifoot_gen.models.rimless import terrain as RT

    steps, _ = RT.monte_carlo(p, T, 2000, 10**6, np.random.default_rng(0))
    runs_1pc = int(math.ceil((steps.std() / (0.01 * steps.mean())) ** 2))
    return [["rimless MFPT (default mesh study)", f"{dt:.3f} s", f"{r.mfpt:.5g}", f"{abs(r.mfpt / ref - 1):.1e}",
             f"< 10 s: {'yes' if dt < 10 and abs(r.mfpt / ref - 1) < 0.01 else 'NO'}"],
            ["Monte Carlo to 1 % SE", "-", f"{steps.mean():.5g}", "-", f"needs {runs_1pc} runs"]]


def compass():
    rows_of(0, 20)  # compile / load, build the chain
    t = time.perf_counter()
    n_in = rows_of(0, CELLS)
    t_in = time.perf_counter() - t
    from dask.distributed import Client, LocalCluster

    import dask

    with dask.config.set({"distributed.worker.profile.enabled": False}):
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    import bench_robust as by_name  # the workers import the task by name (this script's globals hold a chain)

    try:
        client.run(by_name.rows_of, 0, 20)
        t = time.perf_counter()
        futs = client.map(by_name.rows_of, range(0, CELLS, CHUNK), [min(s + CHUNK, CELLS) for s in range(0, CELLS, CHUNK)])
        n_dask = sum(client.gather(futs))
        t_dask = time.perf_counter() - t
    finally:
        client.close()
        cluster.close()
    r_in, r_dask = n_in / t_in, n_dask / t_dask
    return [[f"compass rows, {CELLS} cells x 20 nodes, in-process", f"{t_in:.1f} s", f"{r_in:.0f} steps/s", "-", "-"],
            [f"same on Dask, 2 workers", f"{t_dask:.1f} s", f"{r_dask:.0f} steps/s", f"{r_dask / r_in:.2f} x in-process",
             f"per worker {r_dask / 2 / r_in:.2f} (target >= 0.90)"]]


if __name__ == "__main__":
    print(machine())
    rows = rimless() + compass()
    print(table(["benchmark", "time", "value / rate", "error / ratio", "target"], rows))

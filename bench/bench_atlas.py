"""Benchmark of gait atlases: atlas on a local Dask cluster against the in-process gait_map.

Same 2-D grid (R x phi, UVPDW, Table I), same find_gait options, measured in
one run and interleaved (gait_map, atlas, three times; best of each):

* gait_map in this process, rows on 2 threads (its default);
* atlas on an embedded LocalCluster of 2 worker processes (1 thread each),
  one row per chunk (the same seeding as gait_map), the cluster started and
  warmed before the clock starts (its start-up is reported apart).

Also measured: the client's cost of writing one 256-point chunk into the
store, which bounds how many workers one client can feed.

    python bench/bench_atlas.py [--n N]    (N x N grid, default 30)
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench_common import machine, table

OPTS = dict(rtol=1e-10, atol=1e-12, tol=1e-9, settle_steps=10)  # gait_map's defaults
GOAL = 0.90
REPEAT = 3


def grid(n):
    return np.linspace(0.0, 0.95, n), np.linspace(0.005, 0.06, n)


def run_gait_map(R, phi):
    from semifoot_gen import CompassParams, gait_map

    t = time.perf_counter()
    m = gait_map(CompassParams(), R, phi, progress=False, workers=2, **OPTS)
    return time.perf_counter() - t, m


def run_atlas(client, R, phi, folder: Path, k: int):
    from semifoot_gen import UVPDW, CompassParams, atlas

    store = folder / f"bench{k}.zarr"
    t = time.perf_counter()
    ds = atlas(CompassParams(), UVPDW(phi=0.015), {"R": R, "phi": phi}, store, chunk=(1, phi.size), client=client,
               progress=False, **OPTS)
    secs = time.perf_counter() - t
    ds = ds.load()
    shutil.rmtree(store)
    return secs, ds


def write_cost(folder: Path) -> float:
    """Seconds for the client to write one 256-point chunk (every variable, its digest, then the marker)."""
    from semifoot_gen import CompassParams, UVPDW
    from semifoot_gen.atlases import store
    from semifoot_gen.atlases.points import _empty
    from semifoot_gen.atlases.spec import make_spec

    spec = make_spec(CompassParams(), UVPDW(phi=0.015), {"R": np.linspace(0, 0.9, 16), "phi": np.linspace(0.005, 0.06, 256)},
                     (1, 256), {})
    sizes = {"state": 4, "multiplier": 3}
    path = folder / "write.zarr"
    store.create(path, spec, sizes, {"axis_units": {}})
    t = time.perf_counter()
    arrays = store.open_arrays(store.open_group(path))
    values = _empty((1, 256), sizes)
    for i in range(16):
        store.write_chunk(arrays, spec, (i, 0), values, path)
    return (time.perf_counter() - t) / 16


def main(n=30):
    from semifoot_gen import CompassParams, UVPDW, find_gait, warm_cluster
    from semifoot_gen.atlases.engine import connect

    print(machine())
    R, phi = grid(n)
    find_gait(CompassParams(R=0.3), UVPDW(phi=0.02), **OPTS)  # compile / load the cache in this process
    t = time.perf_counter()
    client, close = connect(workers=2)  # atlas's own embedded cluster
    start = time.perf_counter() - t
    warm = warm_cluster(client, CompassParams(R=0.3), UVPDW(phi=0.02))["seconds"]
    folder = Path(tempfile.mkdtemp(prefix="bench_atlas_"))
    try:
        tm, ta = [], []
        for k in range(REPEAT):
            s, m = run_gait_map(R, phi)
            tm.append(s)
            s, ds = run_atlas(client, R, phi, folder, k)
            ta.append(s)
        same = bool(np.array_equal(ds.status.values, m.status) and np.array_equal(ds.speed.values, m.speed, equal_nan=True))
        wc = write_cost(folder)
    finally:
        close()
        shutil.rmtree(folder, ignore_errors=True)
    pts = R.size * phi.size
    rm, ra = pts / min(tm), pts / min(ta)
    rows = [
        [f"gait_map, in process, 2 threads", f"{min(tm):.2f} s", f"{rm:.1f}", "1.00"],
        [f"atlas, LocalCluster 2 processes", f"{min(ta):.2f} s", f"{ra:.1f}", f"{ra / rm:.2f}"],
    ]
    print(f"\n{n} x {n} grid (R 0-0.95 m, phi 0.005-0.06 rad, UVPDW, Table I), {int(m.exists.sum())} gaits; "
          f"best of {REPEAT} interleaved runs; identical results: {same}")
    print(table(["method", "time", "points/s", "relative"], rows))
    print(f"\ncluster start-up {start:.1f} s, warm-up (numba cache load) {warm:.1f} s, not in the times above")
    print(f"client write of one 256-point chunk: {wc * 1e3:.1f} ms "
          f"(one client keeps up with {256 / wc:.0f} points/s, about {256 / wc / (ra / 2):.0f} workers at this rate)")
    proj2 = 1e6 / ra
    print(f"projection, 1e6 points: {proj2 / 3600:.2f} h on these 2 cores; "
          f"{1e6 / (ra / 2 * 64) / 60:.1f} min on 64 workers of this speed (linear; see README for the assumptions)")
    ok = ra >= GOAL * rm
    print(f"goal atlas >= {GOAL:.0%} of gait_map: {'met' if ok else 'NOT met'} ({ra / rm:.0%})")
    return 0 if same else 1


if __name__ == "__main__":
    n = int(sys.argv[sys.argv.index("--n") + 1]) if "--n" in sys.argv else 30
    sys.exit(main(n))

"""Benchmark of orbit diagrams: orbit_diagram on 2 Dask workers against the same call in process.

The simplest walker (Garcia et al. 1998), slopes gamma from 0.010 to 0.0195 rad (period 1, the
doubling cascade, the chaotic band and the falls), ``keep`` = 200 kept steps per value after
``transient`` = 100, chunks of 50 values:

* in process (``store=None``, the chunks on 2 threads; the kernels release the GIL), the baseline;
  on every ``every``-th value (default 1: all of them; a sample keeps the mix of regimes) with
  chunks of 50 // every values, so that it has as many chunks to share between its threads;
* the atlas engine (``store=``, an embedded LocalCluster of 2 worker processes, 1 thread each, the
  cluster started and warmed before the clock starts) on all ``n`` values.

The rate is steps walked per second (transient and kept steps, every start and fallback included),
measured in the same run, interleaved, best of ``repeat`` of each.  Goal: the Dask rate >= 90 % of the in-process rate.

    python bench/bench_orbit.py [--n 1000] [--keep 200] [--every 1] [--repeat 2]
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench_common import machine, table

GOAL = 0.90
TRANSIENT = 100
CHUNK = 50


def _arg(name, default):
    return int(sys.argv[sys.argv.index(name) + 1]) if name in sys.argv else default


def run(values, keep, chunk=CHUNK, **kw):
    from semifoot_gen import Passive, SimplestParams, orbit_diagram

    t = time.perf_counter()
    ds = orbit_diagram(SimplestParams(), Passive(), "gamma", values, transient=TRANSIENT, keep=keep, chunk=chunk,
                       progress=False, **kw)
    secs = time.perf_counter() - t
    ds = ds.load()
    return secs, int(ds.steps.values.sum()), ds


def main(n=1000, keep=200, every=1, repeat=2):
    from semifoot_gen import Passive, SimplestParams, orbit_diagram
    from semifoot_gen.atlases.engine import connect

    print(machine())
    print("load average (1, 5, 15 min) at the start: " + ", ".join(f"{v:.1f}" for v in os.getloadavg()), flush=True)
    values = np.linspace(0.010, 0.0195, n)
    orbit_diagram(SimplestParams(), Passive(), "gamma", [0.012], transient=1, keep=1, progress=False)  # compile here
    t = time.perf_counter()
    client, close = connect(workers=2)
    start = time.perf_counter() - t
    folder = Path(tempfile.mkdtemp(prefix="bench_orbit_"))
    try:
        import semifoot_gen.atlases.engine as engine
        import semifoot_gen.atlases.orbit_points as worker
        from semifoot_gen.atlases.orbit_spec import make_orbit_spec

        spec = make_orbit_spec(SimplestParams(), Passive(), "gamma", values[:1], transient=1, keep=1)
        warm = engine.warm_workers(client, spec, worker=worker)["seconds"]
        ti, td = [], []
        for k in range(repeat):  # interleaved, best of each: the machine's load drifts between runs
            si, ni, _ = run(values[::every], keep, max(1, CHUNK // every), workers=2)
            ti.append(si)
            print(f"round {k + 1}: in process {si:.1f} s ({ni / si:.0f} steps/s)", end="", flush=True)
            sd, nd, ds = run(values, keep, store=folder / f"orbit{k}.zarr", client=client)
            td.append(sd)
            print(f", Dask {sd:.1f} s ({nd / sd:.0f} steps/s); load average {os.getloadavg()[0]:.1f}", flush=True)
        si, sd = min(ti), min(td)
    finally:
        close()
        shutil.rmtree(folder, ignore_errors=True)
    ri, rd = ni / si, nd / sd
    walked = ds.status.values == "walked"
    lam = ds.max_lyapunov.values
    rows = [[f"in process, 2 threads, {values[::every].size} values", f"{si:.1f} s", f"{ni}", f"{ri:.0f}", "1.00"],
            [f"LocalCluster 2 processes, {n} values", f"{sd:.1f} s", f"{nd}", f"{rd:.0f}", f"{rd / ri:.2f}"]]
    print(f"\norbit diagram of the simplest walker, gamma 0.010-0.0195 rad, transient {TRANSIENT}, keep {keep}, "
          f"chunks of {CHUNK}: {int(walked.sum())} of {n} values walked, {int(np.sum(walked & (lam > 0)))} chaotic "
          "(largest Lyapunov exponent > 0)")
    print(table(["method", "best time", "steps", "steps/s", "relative"], rows))
    print(f"all times [s]: in process {', '.join(f'{t:.1f}' for t in ti)}; Dask {', '.join(f'{t:.1f}' for t in td)}")
    print(f"\ncluster start-up {start:.1f} s, warm-up {warm:.1f} s, not in the times above")
    ok = rd >= GOAL * ri
    print(f"goal Dask >= {GOAL:.0%} of the in-process rate: {'met' if ok else 'NOT met'} ({rd / ri:.0%})")
    return 0


if __name__ == "__main__":
    sys.exit(main(_arg("--n", 1000), _arg("--keep", 200), _arg("--every", 1), _arg("--repeat", 2)))

"""Robustness benchmarks: the rimless wheel's MFPT to 1 %, the compass's MFPT transition matrix on the atlas engine.

* rimless wheel (n=8, hub point mass) on slopes N(0.12, 0.05^2): `mfpt(...)` at its default mesh study, the
  relative error against a much finer chain (mesh 3200, 128 nodes), and the Monte Carlo runs a 1 % standard
  error would need (from the chain's own answer and the sample's spread);  target: < 10 s to 1 %.
* compass (Table I, R=0.3 m, passive on 3 deg) on height terrain N(0, (5 mm)^2): the user's call
  ``mfpt(p, Passive(), height_terrain(0.005), mesh=(CELLS // 20,), nodes=20, ...)``, whose transition
  matrix has about CELLS mesh states x 20 equal-probability nodes (one step-map evaluation per state and
  node, plus the doomed-image probes and the bisected boundaries), timed whole (chain set-up, mesh,
  rows, assembly and solve):
    - in process, 1 thread and 2 threads (``workers=2``: chunks of 250 states on threads; the step map's
      kernels release the GIL, the rows' Python between them does not), the baseline is the faster
      (``--no-single``: 2 threads only);
    - on the atlas engine (``store=``, a LocalCluster of 2 single-threaded worker processes, started and
      warmed, i.e. compiled and with the chain problem built, before the clock), the same numbers.
  Rate = the transition matrix's nominal evaluations (states x nodes) per second of the whole call;
  target: the engine's rate >= 90 % of the in-process rate.  Interleaved, best of REPEAT.
  CELLS defaults to 10^4 (``--cells N`` or SEMIFOOT_BENCH_CELLS to change it); it asks mesh=(CELLS // 20,),
  and images that fall leave fewer states (10^4 asks 500 per layer and gives ~7700; --cells 13000 gives ~10^4).

    python bench/bench_robust.py [--cells 10000] [--repeat 1] [--skip-rimless] [--no-single]
"""

from __future__ import annotations

import math
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench_common import machine, table

NODES = 20
GOAL = 0.90


def _arg(name, default):
    return int(sys.argv[sys.argv.index(name) + 1]) if name in sys.argv else default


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


def _compass_call(cells, **kw):
    from semifoot_gen import CompassParams, Passive
    from semifoot_gen.analysis.mfpt import mfpt
    from semifoot_gen.analysis.terrain import height_terrain

    t = time.perf_counter()
    r = mfpt(CompassParams(gamma=math.radians(3.0), R=0.3), Passive(), height_terrain(0.005),
             mesh=(max(2, cells // NODES),), nodes=NODES, **kw)
    return time.perf_counter() - t, r


def compass(cells, repeat, single=True):
    from semifoot_gen.atlases.engine import connect

    _compass_call(2 * NODES)  # compile / load numba's cache here
    t = time.perf_counter()
    client, close = connect(workers=2)
    start = time.perf_counter() - t
    folder = Path(tempfile.mkdtemp(prefix="bench_robust_"))
    try:
        t = time.perf_counter()
        _compass_call(2 * NODES, store=folder / "warm.zarr", client=client)  # every worker compiles, builds the chain
        warm = time.perf_counter() - t
        t1, t2, td = [], [], []
        for k in range(repeat):  # interleaved, best of each: the machine's load drifts between runs
            if single:
                s, r1 = _compass_call(cells)
                t1.append(s)
            s, r2 = _compass_call(cells, workers=2)
            t2.append(s)
            s, rd = _compass_call(cells, store=folder / f"rows{k}.zarr", client=client)
            td.append(s)
    finally:
        close()
        shutil.rmtree(folder, ignore_errors=True)
    same = rd.mfpt == r2.mfpt and np.array_equal(rd.qsd, r2.qsd) and (not single or rd.mfpt == r1.mfpt)
    n = rd.evaluations
    s2, sd = min(t2), min(td)
    s1 = min(t1) if single else float("inf")
    base = min(s1, s2)
    rows = [[f"compass MFPT, {n // NODES} states x {NODES} nodes, in process 1 thread", f"{s1:.1f} s",
             f"{n / s1:.0f} /s", f"{base / s1:.2f}", "-"]] if single else []
    rows += [[f"{'same, ' if single else f'compass MFPT, {n // NODES} states x {NODES} nodes, '}in process 2 threads "
              "(workers=2)", f"{s2:.1f} s", f"{n / s2:.0f} /s", f"{base / s2:.2f}", "-"],
            ["same, atlas engine (store=), 2 Dask worker processes", f"{sd:.1f} s", f"{n / sd:.0f} /s",
             f"{base / sd:.2f}", f">= {GOAL:.2f}: {'met' if base / sd >= GOAL else 'NOT met'}"]]
    notes = (f"MFPT {rd.mfpt:.6g} steps; engine == in process exactly: {same}; all times [s]: 1 thread "
             f"{', '.join(f'{x:.1f}' for x in t1) or 'not run'}; 2 threads {', '.join(f'{x:.1f}' for x in t2)}; engine "
             f"{', '.join(f'{x:.1f}' for x in td)}; cluster start-up {start:.1f} s and warm-up {warm:.1f} s not timed; "
             f"per evaluation (nominal, whole call) {1e6 * s2 / n:.0f} us on 2 threads, {2e6 * sd / n:.0f} core-us on "
             "the engine")
    return rows, notes


def main():
    print(machine())
    print(f"load average before: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    cells = _arg("--cells", int(os.environ.get("SEMIFOOT_BENCH_CELLS", "10000")))
    rows = [] if "--skip-rimless" in sys.argv else rimless()
    crow, notes = compass(cells, _arg("--repeat", 1), "--no-single" not in sys.argv)
    print(table(["benchmark", "time", "value / rate", "error / ratio", "target"], rows + crow))
    print(notes)
    print(f"load average after: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

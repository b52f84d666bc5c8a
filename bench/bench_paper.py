"""Benchmark: the main job, `semifoot paper --out DIR`, warm and cold, on every core and on one.

Each run is one `semifoot paper` process, exactly what `make run` runs.
Warm: numba's cache filled first (`semifoot warm`), then the paper on every
core (the default) and, as the baseline measured in the same run, with
``-j 1`` (one worker: the claims and figures one after another in one
process, what the paper did before it used every core).  Cold: an empty
NUMBA_CACHE_DIR, every core (the first use compiles the engine and the
models, side by side).  The verdicts of the runs must agree.

    python bench/bench_paper.py [--quick]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_common import machine, table


def paper(out: Path, cache: str, *extra) -> tuple[float, dict]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "semifoot_gen.cli", "paper", "-q", "--out", str(out), *extra], env=env,
                   check=True, capture_output=True, text=True)
    secs = time.perf_counter() - t0
    claims = json.loads((out / "claims.json").read_text())["data"]
    return secs, {c["id"]: (c["verdict"], c.get("seconds")) for c in claims}


def main():
    quick = ["--quick"] if "--quick" in sys.argv else []
    print(machine())
    with tempfile.TemporaryDirectory() as warm_cache, tempfile.TemporaryDirectory() as cold_cache, \
            tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        env = dict(os.environ, NUMBA_CACHE_DIR=warm_cache)
        subprocess.run([sys.executable, "-m", "semifoot_gen.cli", "warm"], env=env, check=True, capture_output=True)
        t_all, v_all = paper(tmp / "all", warm_cache, *quick)
        t_one, v_one = paper(tmp / "one", warm_cache, "-j", "1", *quick)
        t_cold, v_cold = paper(tmp / "cold", cold_cache, *quick)
    same = {k: v[0] for k, v in v_all.items()} == {k: v[0] for k, v in v_one.items()} == {k: v[0] for k, v in v_cold.items()}
    print(f"semifoot paper{' --quick' if quick else ''}: the same verdicts in every run: {same}")
    print(table(["run", "wall time", "against -j 1 (warm)"],
                [[f"warm, every core ({os.cpu_count()})", f"{t_all:.1f} s", f"{t_one / t_all:.2f}x faster"],
                 ["warm, -j 1 (baseline)", f"{t_one:.1f} s", "1x"],
                 [f"cold (empty numba cache), every core", f"{t_cold:.1f} s", f"{t_one / t_cold:.2f}x"]]))
    slow = sorted(v_all.items(), key=lambda kv: -(kv[1][1] or 0))[:5]
    print("slowest claims (warm, every core): " + ", ".join(f"{k} {s:.1f} s" for k, (_, s) in slow))


if __name__ == "__main__":
    main()

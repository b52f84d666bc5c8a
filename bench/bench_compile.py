"""Benchmark: compilation with an empty numba cache, and the first gaits with a warm one.

In a fresh NUMBA_CACHE_DIR, one process imports the package, compiles each
model's functions (importing its module), then finds the first compass and
the first kneed gait (the engine compiles once, with the first gait); a
second process repeats it with the now warm cache.  Baseline, measured in
the same run: the same two gaits with the toolchain before the hybrid core
(commit BASELINE, its own kernels), also with an empty cache.

    python bench/bench_compile.py
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from bench_common import machine, table

BASELINE = "4919f39"  # the last commit with the two hand-copied walkers
PREVIOUS = "83c95c2"  # before the first use compiled the engine and the model side by side
ROOT = Path(__file__).resolve().parent.parent

# exactly the user's first calls: no guess, the default search
OURS = """
import json, time
t0 = time.perf_counter()
from semifoot_gen import CompassParams, KneedParams, UVPDW, find_gait
t1 = time.perf_counter()
g = find_gait(CompassParams(R=0.3), UVPDW(phi=0.01))
t2 = time.perf_counter()
k = find_gait(KneedParams(R=0.4), UVPDW(phi=0.015))
t3 = time.perf_counter()
assert g.converged and k.converged
import time as _t
def _best(fn, n):
    b = 1e9
    for _ in range(n):
        t = _t.perf_counter(); fn(); b = min(b, _t.perf_counter() - t)
    return b
from semifoot_gen import simulate
p, c = CompassParams(R=0.3), UVPDW(phi=0.02)
g2 = find_gait(p, c)
y = g2.state.copy(); y[0] -= 0.01; y[1] += 0.01; y[2] *= 1.02; y[3] *= 0.98
step = _best(lambda: simulate(p, c, g2.state, steps=1, rtol=1e-10, atol=1e-12), 30)
fixed = _best(lambda: find_gait(p, c, guess=y, rtol=1e-10, atol=1e-12, tol=1e-9), 10)
print(json.dumps(dict(imports=t1 - t0, compass_gait=t2 - t1, kneed_gait=t3 - t2, total=t3 - t0, step=step, fixed=fixed)))
"""

OLD = """
import json, time
t0 = time.perf_counter()
from semifoot_gen import CompassParams, KneedParams, UVPDW, find_gait
g = find_gait(CompassParams(R=0.3), UVPDW(phi=0.01))
t1 = time.perf_counter()
k = find_gait(KneedParams(R=0.4), UVPDW(phi=0.015))
t2 = time.perf_counter()
assert g.converged and k.converged
import time as _t
def _best(fn, n):
    b = 1e9
    for _ in range(n):
        t = _t.perf_counter(); fn(); b = min(b, _t.perf_counter() - t)
    return b
from semifoot_gen import simulate
p, c = CompassParams(R=0.3), UVPDW(phi=0.02)
g2 = find_gait(p, c)
y = g2.state.copy(); y[0] -= 0.01; y[1] += 0.01; y[2] *= 1.02; y[3] *= 0.98
step = _best(lambda: simulate(p, c, g2.state, steps=1, rtol=1e-10, atol=1e-12), 30)
fixed = _best(lambda: find_gait(p, c, guess=y, rtol=1e-10, atol=1e-12, tol=1e-9), 10)
print(json.dumps(dict(compass_gait=t1 - t0, kneed_gait=t2 - t1, total=t2 - t0, step=step, fixed=fixed)))
"""


def run(code, cache, pythonpath=None):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True, cwd=cache)
    return json.loads(out.stdout.strip().splitlines()[-1])


def baseline_tree(tmp, commit=BASELINE) -> str | None:
    """The commit's src/ and generated/ unpacked into tmp (None outside a git checkout)."""
    arch = Path(tmp) / "base.tar"
    r = subprocess.run(["git", "archive", "-o", str(arch), commit, "src", "generated"], cwd=ROOT, capture_output=True)
    if r.returncode != 0:
        return None
    with tarfile.open(arch) as t:
        t.extractall(Path(tmp) / "base", filter="data")
    (Path(tmp) / "base" / "src" / "semifoot_gen" / "generated").symlink_to(Path(tmp) / "base" / "generated")
    return str(Path(tmp) / "base" / "src")


def warm_up(cache) -> float:
    """Wall time [s] of `semifoot warm` for the two benchmark models into an empty cache (one worker per core)."""
    import time

    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "semifoot_gen.cli", "warm", "--model", "compass", "--model", "kneed"],
                   env=env, capture_output=True, text=True, check=True, cwd=cache)
    return time.perf_counter() - t0


def main():
    print(machine())
    with tempfile.TemporaryDirectory() as c1, tempfile.TemporaryDirectory() as c2, tempfile.TemporaryDirectory() as tb, \
            tempfile.TemporaryDirectory() as c3, tempfile.TemporaryDirectory() as c4, tempfile.TemporaryDirectory() as tp:
        cold = run(OURS, c1)
        warm = run(OURS, c1)
        ahead = warm_up(c3)
        after = run(OURS, c3)
        prev_src = baseline_tree(tp, PREVIOUS)
        prev = run(OLD, c4, prev_src) if prev_src else None
        src = baseline_tree(tb)
        old = run(OLD, c2, src) if src else None
        old_warm = run(OLD, c2, src) if src else None
    rows = [[k, f"{cold[k]:.2f} s", f"{warm[k]:.2f} s", f"{prev[k]:.2f} s" if prev and k in prev else "-",
             f"{old[k]:.2f} s" if old and k in old else "-"]
            for k in ("imports", "compass_gait", "kneed_gait", "total")]
    print("the user's first calls, no guess: find_gait(CompassParams(R=0.3), UVPDW(phi=0.01)), then "
          "find_gait(KneedParams(R=0.4), UVPDW(phi=0.015)); one process each, empty numba cache (cold) or warm")
    print(table(["stage", "cold", "warm", f"previous {PREVIOUS}, cold", f"baseline {BASELINE}, cold"], rows))
    print(f"semifoot warm (engine, compass, kneed; {os.cpu_count()} processes) into an empty cache: {ahead:.1f} s; "
          f"then import + both first gaits: {after['total']:.2f} s")
    if prev:
        print(f"cold, against {PREVIOUS} in this run: compass first gait {prev['compass_gait'] / cold['compass_gait']:.2f}x, "
              f"kneed first gait {prev['kneed_gait'] / max(cold['kneed_gait'], 1e-9):.2f}x, total {prev['total'] / cold['total']:.2f}x "
              "(targets on the README's machine: compass <= 25 s, kneed <= 10 s more; warm <= 2 s in all)")
    if old:
        rows = [[name, f"{warm[k] * 1e3:.3f} ms", f"{old_warm[k] * 1e3:.3f} ms", f"{old_warm[k] / warm[k]:.2f}"]
                for name, k in (("one UVPDW step (simulate, steps=1)", "step"), ("fixed point + multipliers", "fixed"))]
        print("warm, best of 30 / 10 (Table I, R = 0.3 m, phi = 0.02 rad, rtol 1e-10):")
        print(table(["task", "hybrid core", f"baseline {BASELINE}", "baseline / core"], rows))


if __name__ == "__main__":
    main()

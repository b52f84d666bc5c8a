"""Benchmark of sv_sweep: throughput against three baselines measured in the same run.

(o)  the previous sv_sweep (copied below: one row per prange iteration, the
     CSE-form impact_blocks kernel and branching 2 x 2 algebra per point, a
     separate isfinite pass), on the same 2000 x 5000 grid, timed in turn
     with sv_sweep, round after round, so that both see the same machine load;
(i)  sympy.lambdify of M-bar, J_I and H, evaluated on the whole grid with
     numpy broadcasting, N from batched numpy.linalg.solve, then batched
     numpy.linalg.eigvalsh: the fastest way most people would write it;
(ii) per-point numpy.linalg on the matrices of Sec. III (eqs. 13, 20, 29).
Also (in the same rounds): sv_sweep on one thread, its compiled loop alone
(into arrays already written once, so without the page faults of fresh
output) and the memory bound (allocate and write the two outputs); the floating-point
operations per point counted from the loop's LLVM IR, and the first import +
call with an empty numba cache (compile) and with a warm cache.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import tempfile
from collections import Counter

import numba as nb
import numpy as np

from bench_common import best_of, machine, table
from semifoot_gen.models.compass.kernels import K as K

NR, NA = 2000, 5000  # the large grid: 10^7 points, 160 MB of output


# ---------------------------------------------------------------- (o) the previous sv_sweep, verbatim
@nb.njit
def _old_sym2_pinv(a11, a12, a22):
    tr = a11 + a22
    det = a11 * a22 - a12 * a12
    if det > 1e-12 * tr * tr:
        return a22 / det, -a12 / det, a11 / det
    if tr > 0.0:
        s = 1.0 / (tr * tr)
        return a11 * s, a12 * s, a22 * s
    return 0.0, 0.0, 0.0


@nb.njit
def _old_n_from_blocks(blk):
    i11, i12, i22 = _old_sym2_pinv(blk[1, 0, 0], blk[1, 0, 1], blk[1, 1, 1])
    B = blk[2]
    c00 = i11 * B[0, 0] + i12 * B[1, 0]
    c01 = i11 * B[0, 1] + i12 * B[1, 1]
    c10 = i12 * B[0, 0] + i22 * B[1, 0]
    c11 = i12 * B[0, 1] + i22 * B[1, 1]
    n11 = blk[0, 0, 0] - (B[0, 0] * c00 + B[1, 0] * c10)
    n12 = 0.5 * (blk[0, 0, 1] + blk[0, 1, 0]) - 0.5 * (B[0, 0] * c01 + B[1, 0] * c11 + B[0, 1] * c00 + B[1, 1] * c10)
    n22 = blk[0, 1, 1] - (B[0, 1] * c01 + B[1, 1] * c11)
    return n11, n12, n22


@nb.njit
def _old_sym2_eigvals(n11, n12, n22):
    mean = 0.5 * (n11 + n22)
    d = 0.5 * (n11 - n22)
    r = math.sqrt(d * d + n12 * n12)
    s1 = mean + r
    s2 = (n11 * n22 - n12 * n12) / s1 if s1 > 0.0 else mean - r
    return s1, s2


@nb.njit(parallel=True)
def _old_sv_grid(Rs, alphas, p, s1, s2):
    cos_a = np.cos(alphas)
    for i in nb.prange(Rs.shape[0]):
        q = p.copy()
        q[K.P_R] = Rs[i]
        blk = np.empty((3, 2, 2))
        for j in range(alphas.shape[0]):
            K.impact_blocks(cos_a[j], q, blk)
            s1[i, j], s2[i, j] = _old_sym2_eigvals(*_old_n_from_blocks(blk))


@nb.njit(parallel=True)
def _fill(s1, s2, v):
    for i in nb.prange(s1.shape[0]):
        for j in range(s1.shape[1]):
            s1[i, j] = v
            s2[i, j] = v


def write_only(R, alpha):
    """The memory roofline of sv_sweep: allocate its two outputs and write a constant into them (2 threads)."""
    s1, s2 = np.empty((R.size, alpha.size)), np.empty((R.size, alpha.size))
    _fill(s1, s2, 1.0)
    return s1, s2


def old_sv_sweep(params, R, alpha):
    """The previous wrapper's work after its input checks: allocate, fill, check every value."""
    s1 = np.empty((R.size, alpha.size))
    s2 = np.empty_like(s1)
    _old_sv_grid(R, alpha, params.vector(), s1, s2)
    bad = ~(np.isfinite(s1) & np.isfinite(s2))
    if bad.any():
        raise FloatingPointError("non-finite singular value")
    return s1, s2


def baselines():
    import sympy as sp

    from derive.models import compass as dc

    syms = [dc.th1, dc.th2] + dc.PARAMS
    Mbar, J, H = dc.extended_mass_matrix(), dc.impact_jacobian(), dc.pre_impact_map()
    f = {name: sp.lambdify(syms, list(X), "numpy") for name, X in (("Mbar", Mbar), ("J", J), ("H", H))}

    def as_batch(entries, shape, n):
        # lambdify returns a list mixing scalars and arrays; broadcast them.
        out = np.empty((n,) + shape)
        for k, e in enumerate(entries):
            out[:, k // shape[1], k % shape[1]] = e
        return out

    def lambdify_numpy(params, R, alpha):
        RR, AA = np.meshgrid(R, alpha, indexing="ij")
        r, a = RR.ravel(), AA.ravel()
        n = r.size
        v = params.vector()
        args = [a, -a, v[0], v[1], v[2], v[3], r, v[5], v[6], v[7]]
        Mb = as_batch(f["Mbar"](*args), (6, 6), n)
        JJ = as_batch(f["J"](*args), (4, 6), n)
        HH = as_batch(f["H"](*args), (6, 2), n)
        JT = np.swapaxes(JJ, 1, 2)
        X = JJ @ np.linalg.solve(Mb, JT)
        JH = JJ @ HH
        N = np.swapaxes(JH, 1, 2) @ np.linalg.solve(X, JH)
        ev = np.linalg.eigvalsh(N)
        return ev[:, 1].reshape(RR.shape), ev[:, 0].reshape(RR.shape)

    fM, fJ, fH = (sp.lambdify(syms, X, "numpy") for X in (Mbar, J, H))

    def per_point(params, R, alpha):
        v = params.vector()
        s1 = np.empty((len(R), len(alpha)))
        s2 = np.empty_like(s1)
        for i, r in enumerate(R):
            for j, al in enumerate(alpha):
                args = (al, -al, v[0], v[1], v[2], v[3], r, v[5], v[6], v[7])
                Mb, JJ, HH = np.array(fM(*args)), np.array(fJ(*args)), np.array(fH(*args))
                X = JJ @ np.linalg.inv(Mb) @ JJ.T
                N = HH.T @ JJ.T @ np.linalg.inv(X) @ JJ @ HH
                sv = np.linalg.svd(N, compute_uv=False)
                s1[i, j], s2[i, j] = sv[0], sv[1]
        return s1, s2

    return lambdify_numpy, per_point


def import_cost():
    """First import + call with an empty numba cache and again with the warm one; and the previous loop's first call."""
    code = (
        "import time; t = time.perf_counter(); import semifoot_gen as s; import numpy as np; "
        "s.sv_sweep(s.CompassParams(), R=np.linspace(0, 1, 3), alpha=np.linspace(0, .5, 3)); "
        "print(time.perf_counter() - t)"
    )
    old = (
        "import time; t = time.perf_counter(); import semifoot_gen as s; import numpy as np; import bench_impact as b; "
        "b.old_sv_sweep(s.CompassParams(), np.linspace(0, 1, 3), np.linspace(0, .5, 3)); print(time.perf_counter() - t)"
    )

    def run(src, env):
        return float(subprocess.run([sys.executable, "-c", src], env=env, capture_output=True, text=True, check=True).stdout)

    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold, warm = run(code, env), run(code, env)
    with tempfile.TemporaryDirectory() as cache:
        here = os.path.dirname(os.path.abspath(__file__))
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=os.pathsep.join([here, os.environ.get("PYTHONPATH", "")]))
        cold_old = run(old, env)
    return cold, warm, cold_old


def loop_ops():
    """Operations per point of sv_grid's inner loop, counted in the LLVM IR of its vector body.

    Each instruction on <W x double> counts W operations; the body handles
    `step` points (W lanes x the interleave), read from its induction step.
    """
    from semifoot_gen.models.compass import sv_grid as SG

    fresh = nb.njit(error_model="numpy")(SG.sv_tile.py_func)  # cached code cannot be inspected
    fresh(np.ones((SG.N_ENTRIES, K.N_BLOCK_COEFFS)), np.ones(8), np.empty(8), np.empty(8))
    ir = fresh.inspect_llvm(fresh.signatures[0])
    body = ir[ir.index("\nvector.body:"):]
    body = body[: body.index("\nmiddle.block:")]
    step = int(re.search(r"%index\.next = add nuw i64 %index, (\d+)", body).group(1))
    ops = Counter()
    for line in body.splitlines():
        m = re.search(r"= (fadd|fsub|fmul|fdiv|fneg|fcmp \w+|select <\d+ x i1> %[\w.]+,) <(\d+) x double>", line)
        m = m or re.search(r"= tail call <(\d+) x double> @llvm\.(fma|sqrt)\.v\d+f64", line)
        if m:
            op, width = (m.group(1), m.group(2)) if not m.group(1).isdigit() else (m.group(2), m.group(1))
            ops[op.split()[0].rstrip(",")] += int(width)
    per_point = {k: v / step for k, v in ops.items()}
    flops = sum(per_point.get(k, 0) for k in ("fadd", "fsub", "fmul", "fdiv", "sqrt")) + 2 * per_point.get("fma", 0)
    width = max(int(w) for w in re.findall(r"<(\d+) x double>", body))
    return per_point, flops, width, step


def cpu_ghz() -> float:
    try:
        with open("/proc/cpuinfo") as f:
            return float(next(line.split(":")[1] for line in f if line.startswith("cpu MHz"))) / 1e3
    except (OSError, StopIteration, ValueError):
        return float("nan")


def rounds(p, R, alpha, repeat=7):
    """Best points/s of six variants timed in turn, round after round, so that all see the same machine load.

    sv_sweep (2 threads), the previous sv_sweep (2 threads), sv_sweep on one
    thread, sv_sweep's compiled loop alone into arrays already written (no
    page faults of fresh output) on 2 threads and on 1, and only allocating
    and writing the output (16 bytes per point); also the per-round ratios
    previous / new.
    """
    from semifoot_gen import sv_sweep
    from semifoot_gen.models.compass import sv_grid as SG

    s1, s2 = np.empty((R.size, alpha.size)), np.empty((R.size, alpha.size))
    SG.sv_grid(R, alpha, p.vector(), s1, s2)
    threads = nb.get_num_threads()

    def one_thread(fn):
        nb.set_num_threads(1)
        try:
            fn()
        finally:
            nb.set_num_threads(threads)

    def loop():
        SG.sv_grid(R, alpha, p.vector(), s1, s2)

    write_only(R[:2], alpha)
    variants = {
        "new": lambda: sv_sweep(p, R=R, alpha=alpha),
        "old": lambda: old_sv_sweep(p, R, alpha),
        "one": lambda: one_thread(lambda: sv_sweep(p, R=R, alpha=alpha)),
        "loop": loop,
        "loop1": lambda: one_thread(loop),
        "write": lambda: write_only(R, alpha),
    }
    times = {k: [] for k in variants}
    for _ in range(repeat):
        for k, fn in variants.items():
            times[k].append(best_of(fn, 1))
    ratios = sorted(o / n for n, o in zip(times["new"], times["old"]))
    return {k: R.size * alpha.size / min(v) for k, v in times.items()}, ratios


def main():
    from semifoot_gen import CompassParams, sv_sweep

    p = CompassParams()
    R = np.linspace(0.0, 1.0, NR)
    alpha = np.linspace(0.0, 0.6, NA)
    sv_sweep(p, R=R[:2], alpha=alpha[:2])  # compile outside the timing
    old_sv_sweep(p, R[:2], alpha[:2])
    load0 = os.getloadavg()[0]
    rate, ratios = rounds(p, R, alpha)
    ours, old, one, loop, loop1, write = (rate[k] for k in ("new", "old", "one", "loop", "loop1", "write"))
    s1, s2 = sv_sweep(p, R=R, alpha=alpha)
    o1, o2 = old_sv_sweep(p, R, alpha)
    err_old = max(np.abs(s1 - o1).max(), np.abs(s2 - o2).max()) / np.abs(o1).max()
    del s1, s2, o1, o2

    lam_np, per_point = baselines()
    rows_l, al_l = 101, alpha[::5]  # a slice of the grid keeps the baseline's memory modest
    t_l = best_of(lambda: lam_np(p, R[:rows_l], al_l), 2)
    lam = rows_l * al_l.size / t_l
    pp_R, pp_a = R[::400][:5], alpha[::250][:20]
    t_pp = best_of(lambda: per_point(p, pp_R, pp_a), 2)
    pp = pp_R.size * pp_a.size / t_pp
    s1, s2 = sv_sweep(p, R=R[:rows_l], alpha=al_l)
    l1, l2 = lam_np(p, R[:rows_l], al_l)
    err = max(np.abs(s1 - l1).max(), np.abs(s2 - l2).max()) / np.abs(s1).max()

    cold, warm, cold_old = import_cost()
    report(p, locals())


def report(p, r):
    per_point, flops, width, step = loop_ops()
    ghz, cores = cpu_ghz(), os.cpu_count()
    ours, one = r["ours"], r["one"]
    print(machine())
    print(f"load average before the timing: {r['load0']:.2f} (other processes share the {cores} cores)")
    print(f"sv_sweep on a {NR} x {NA} (R, alpha) grid, Table I parameters; max |difference| / max sigma1: "
          f"{r['err_old']:.1e} to (o), {r['err']:.1e} to (i)\n")
    ratios = r["ratios"]
    print(table(
        ["method", "points/s", "sv_sweep is"],
        [
            ["semifoot_gen.sv_sweep (numba, 2 threads)", f"{ours:.3g}", "1x (target 1e8 points/s)"],
            ["(o) previous sv_sweep, same grid, timed in turn", f"{r['old']:.3g}",
             f"{ours / r['old']:.1f}x faster (per-round ratios {ratios[0]:.1f}-{ratios[-1]:.1f}, "
             f"median {ratios[len(ratios) // 2]:.1f})"],
            ["(i) lambdify + batched numpy (solve, eigvalsh)", f"{r['lam']:.3g}", f"{ours / r['lam']:.0f}x faster (target 50x)"],
            ["(ii) per-point numpy.linalg (Sec. III matrices)", f"{r['pp']:.3g}", f"{ours / r['pp']:.0f}x faster (target 1000x)"],
            ["sv_sweep on 1 thread", f"{one:.3g}", f"{ours / one:.2f}x the 1-thread rate"],
            ["its compiled loop alone (2 threads, output pages already mapped)", f"{r['loop']:.3g}", ""],
            ["its compiled loop alone on 1 thread", f"{r['loop1']:.3g}", f"{ghz * 1e9 / r['loop1']:.1f} cycles per point"],
            ["only allocating and writing the two outputs (16 B/point, 2 threads)", f"{r['write']:.3g}",
             f"sv_sweep reaches {ours / r['write']:.0%} of this memory bound"],
        ],
    ))
    counted = ", ".join(f"{k} {v:g}" for k, v in sorted(per_point.items()))
    print(f"\ninner loop (LLVM IR of the vector body, {width} doubles per vector, {step} points per iteration), "
          f"per point: {counted}")
    peak = cores * ghz * 2 * width * 2
    print(f"flops per point (add, sub, mul, div, sqrt = 1, fma = 2): {flops:g}; at {ours:.3g} points/s: "
          f"{flops * ours / 1e9:.1f} GFLOP/s; peak for {width}-wide FMA on {cores} cores x {ghz:.2f} GHz x 2 FMA units: "
          f"{peak:.1f} GFLOP/s ({flops * ours / 1e9 / peak:.0%}); the loop alone on one core: "
          f"{flops * r['loop1'] / 1e9:.1f} GFLOP/s of that core's {peak / cores:.1f}")
    print(f"\nfirst import + call, empty numba cache (compile): {r['cold']:.1f} s (the previous loop: {r['cold_old']:.1f} s); "
          f"warm cache: {r['warm']:.2f} s")


if __name__ == "__main__":
    main()

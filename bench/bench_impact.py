"""Benchmark of sv_sweep: throughput against two baselines measured in the same run.

(i)  sympy.lambdify of M-bar, J_I and H, evaluated on the whole grid with
     numpy broadcasting, N from batched numpy.linalg.solve, then batched
     numpy.linalg.eigvalsh: the fastest way most people would write it;
(ii) per-point numpy.linalg on the matrices of Sec. III (eqs. 13, 20, 29).
Also the cost of the first import + call with an empty numba cache (compile)
and with a warm cache.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

import numpy as np

from bench_common import best_of, machine, table

NR, NA = 1001, 1000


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
    code = (
        "import time; t = time.perf_counter(); import semifoot_gen as s; import numpy as np; "
        "s.sv_sweep(s.CompassParams(), R=np.linspace(0, 1, 3), alpha=np.linspace(0, .5, 3)); "
        "print(time.perf_counter() - t)"
    )
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
        warm = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
    return cold, warm


def main():
    from semifoot_gen import CompassParams, sv_sweep

    p = CompassParams()
    R = np.linspace(0.0, 1.0, NR)
    alpha = np.linspace(0.0, 0.6, NA)
    sv_sweep(p, R=R[:2], alpha=alpha[:2])  # compile outside the timing
    t_ours = best_of(lambda: sv_sweep(p, R=R, alpha=alpha), 5)
    ours = NR * NA / t_ours

    lam_np, per_point = baselines()
    rows_l = 101  # a slice of the grid keeps the baseline's memory modest
    t_l = best_of(lambda: lam_np(p, R[:rows_l], alpha), 2)
    lam = rows_l * NA / t_l
    pp_R, pp_a = R[::100][:5], alpha[::50][:20]
    t_pp = best_of(lambda: per_point(p, pp_R, pp_a), 2)
    pp = pp_R.size * pp_a.size / t_pp

    # same numbers from all three
    s1, s2 = sv_sweep(p, R=R[:rows_l], alpha=alpha)
    l1, l2 = lam_np(p, R[:rows_l], alpha)
    err = max(np.abs(s1 - l1).max(), np.abs(s2 - l2).max()) / np.abs(s1).max()

    cold, warm = import_cost()
    print(machine())
    print(f"sv_sweep on a {NR} x {NA} (R, alpha) grid, Table I parameters; max relative difference to baseline (i): {err:.1e}\n")
    print(table(
        ["method", "points/s", "ours is"],
        [
            ["semifoot_gen.sv_sweep (numba, 2 threads)", f"{ours:.3g}", "1x"],
            ["(i) lambdify + batched numpy (solve, eigvalsh)", f"{lam:.3g}", f"{ours / lam:.0f}x faster (target 50x)"],
            ["(ii) per-point numpy.linalg (Sec. III matrices)", f"{pp:.3g}", f"{ours / pp:.0f}x faster (target 1000x)"],
        ],
    ))
    print(f"\nfull grid: {t_ours * 1e3:.0f} ms; first import + call, empty numba cache (compile): {cold:.1f} s; warm cache: {warm:.2f} s")


if __name__ == "__main__":
    main()

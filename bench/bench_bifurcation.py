"""Benchmark: locating one flip of the Table I compass (passive, point feet) in slope to 1e-9 rad.

The user's call: ``bifurcations(CompassParams(gamma=0.05), Passive(), "gamma", linspace(0.05, 0.1, 6),
until="flip")`` (pseudo-arclength with the exact step Jacobians, the flip test function det(DP + I) refined
in the parameter: Newton at fixed slope with dP/dx, inverse interpolation of the test function).  Baseline, in the same run: bisection of [0.05, 0.1] rad on the sign of (mu + 1) of the most
negative multiplier, each midpoint's gait by Newton (central differences, from the last gait) and its
multipliers by central differences of whole steps, until the bracket is below 1e-9 rad.  Best of REPEAT,
warm (compiled code loaded first).

    python bench/bench_bifurcation.py
"""

from __future__ import annotations

import time

import numpy as np

from bench_common import best_of, machine, table

REPEAT = 3
TOL = 1e-9  # rad
TARGET = 10.0  # x faster than the baseline


def bisection(lo, hi, guess):
    """(flip slope, gaits solved): bisection on finite-difference multipliers."""
    from semifoot_gen import CompassParams, Passive, find_gait, floquet_multipliers

    n, g = 0, guess
    while hi - lo > TOL:
        mid = 0.5 * (lo + hi)
        p = CompassParams(gamma=mid)
        g = find_gait(p, Passive(), g, jacobian="central")
        mu = floquet_multipliers(p, Passive(), g.state, jacobian="central")
        n += 1
        if np.min(mu.real) + 1 > 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi), n


def main():
    from semifoot_gen import CompassParams, Passive, bifurcations, find_gait

    values = np.linspace(0.05, 0.1, 6)
    t = time.perf_counter()
    guess = find_gait(CompassParams(gamma=0.05), Passive())
    call = lambda: bifurcations(CompassParams(gamma=0.05), Passive(), "gamma", values, until="flip")  # noqa: E731
    b = call()
    bisection(0.05, 0.1, guess)
    first = time.perf_counter() - t
    t_new = best_of(call, REPEAT)
    t_old = best_of(lambda: bisection(0.05, 0.1, guess), REPEAT)
    (flip,) = b.of_kind("flip")
    ref, n = bisection(0.05, 0.1, guess)
    ratio = t_old / t_new
    print(machine())
    print(f"first calls (compile/load) {first:.1f} s; best of {REPEAT}, warm")
    print(table(["route", "flip gamma [rad]", "accuracy", "time", "ratio"],
                [["bifurcations(until='flip')", f"{flip.value:.12f}", f"{flip.accuracy:.1e} (last move), "
                  f"|mu+1| = {abs(flip.critical + 1):.1e}", f"{t_new:.3f} s", f"{ratio:.1f}x"],
                 ["bisection on central-difference multipliers", f"{ref:.12f}", f"bracket {TOL:g} ({n} gaits)",
                  f"{t_old:.3f} s", "1x"]]))
    print(f"the two flips differ by {abs(flip.value - ref):.1e} rad; target >= {TARGET:g}x: "
          f"{'met' if ratio >= TARGET else 'NOT met'} ({ratio:.1f}x)")


if __name__ == "__main__":
    main()

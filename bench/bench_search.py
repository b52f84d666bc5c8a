"""Benchmark of a default search that finds nothing: warm find_gait at points without a gait.

The three points of the issue (UVPDW, Table I), plus passive walking on level
ground; each timed with today's search and, in the same run, with the search
before the fail-fast rule (bench/legacy_search.py, the same Solver); best of
``REPEAT``.  Also a point with a gait, to show that it is still found at once.

    python bench/bench_search.py
"""

from __future__ import annotations

import time

from bench_common import best_of, machine, table

REPEAT = 3
TARGET = 0.5  # s, warm, a point with no gait (the target)


def main():
    import legacy_search

    from semifoot_gen import CompassParams, Passive, UVPDW, find_gait
    from semifoot_gen.analysis import search as S

    t = time.perf_counter()
    find_gait(CompassParams(R=0.3), UVPDW(phi=0.02))  # loads the compiled code
    first = time.perf_counter() - t
    cases = [("R=0, UVPDW(phi=0.01)", CompassParams(R=0.0), UVPDW(phi=0.01)),
             ("R=0.03, UVPDW(phi=0.01)", CompassParams(R=0.03), UVPDW(phi=0.01)),
             ("R=0.1, UVPDW(phi=0.02)", CompassParams(R=0.1), UVPDW(phi=0.02)),
             ("R=0.2, passive, level ground", CompassParams(R=0.2, gamma=0.0), Passive()),
             ("R=0.3, UVPDW(phi=0.02) (has a gait)", CompassParams(R=0.3), UVPDW(phi=0.02))]
    new_search = S.default_search
    rows, worst = [], 0.0
    for name, p, c in cases:
        g = find_gait(p, c)
        t_new = best_of(lambda: find_gait(p, c), REPEAT)
        S.default_search = legacy_search.default_search
        try:
            g_old = find_gait(p, c)
            t_old = best_of(lambda: find_gait(p, c), REPEAT)
        finally:
            S.default_search = new_search
        if not g.converged and "has a gait" not in name:
            worst = max(worst, t_new)
        rows.append([name, "gait" if g.converged else "no gait", f"{t_new:.3f} s", f"{t_old:.2f} s",
                     "gait" if g_old.converged else "no gait", f"{t_old / t_new:.0f}x"])
    print(machine())
    print(f"warm find_gait with the default search (best of {REPEAT}); first call in this process {first:.2f} s")
    print(table(["point", "today", "time", "before (same run)", "before", "speed-up"], rows))
    print(f"slowest search that finds no gait: {worst:.3f} s (target <= {TARGET} s: {'met' if worst <= TARGET else 'NOT met'})")
    for name, p, c in cases[:3]:
        print(f"  {name}: {find_gait(p, c).reason}")


if __name__ == "__main__":
    main()

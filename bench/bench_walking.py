"""Benchmark of the walking code: one step and one gait search against the usual way.

Baseline, measured in the same run: SymPy derives M, C dtheta + g, dX_g/dt
and the heel-strike matrices (derive/models/compass/), ``sympy.lambdify`` turns
them into numpy functions, ``scipy.integrate.solve_ivp`` (DOP853, same
rtol/atol) integrates with a terminal event, the impact is eqs. (13)-(15)
with numpy.linalg, and the fixed point is ``scipy.optimize.fsolve`` on the
step map plus a central-difference Jacobian for the multipliers (what
find_gait also returns).  Case: UVPDW, phi = 0.02, R = 0.3, Table I.

    python bench/bench_walking.py [--map N]   (N x N gait map, default 100; 0 skips it)
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from bench_common import best_of, machine, table

RTOL, ATOL = 1e-10, 1e-12
PHI, R = 0.02, 0.3


def baseline():
    import sympy as sp
    from scipy.integrate import solve_ivp
    from scipy.optimize import fsolve

    from derive.models import compass as dc

    L = dc.lagrangian_terms()
    syms = [dc.th1, dc.th2, dc.dth1, dc.dth2] + dc.PARAMS
    fM = sp.lambdify(syms, L["M"], "numpy")
    fb = sp.lambdify(syms, L["C_dth"] + L["g"], "numpy")
    fX = sp.lambdify(syms, L["dXg"], "numpy")
    s2 = [dc.th1, dc.th2] + dc.PARAMS
    fMb = sp.lambdify(s2, dc.extended_mass_matrix(), "numpy")
    fJ = sp.lambdify(s2, dc.impact_jacobian(), "numpy")
    fH = sp.lambdify(s2, dc.pre_impact_map(), "numpy")

    from semifoot_gen import CompassParams

    prm = CompassParams(R=R)
    pv = list(prm.vector())
    Mgt = prm.M * prm.g * math.tan(PHI)

    def rhs(t, y):
        args = list(y) + pv
        M = np.array(fM(*args), float)
        b = np.array(fb(*args), float).ravel()
        u = Mgt * float(fX(*args)) / (y[2] - y[3])
        acc = np.linalg.solve(M, np.array([u, -u]) - b)
        return [y[2], y[3], acc[0], acc[1]]

    def ev(t, y):
        return (2 * pv[6] - y[0] - y[1]) if y[0] - y[1] > 0.02 else 1.0

    ev.terminal, ev.direction = True, -1

    def impact(y):
        a = [y[0], y[1]] + pv
        Mb, J, H = np.array(fMb(*a), float), np.array(fJ(*a), float), np.array(fH(*a), float)
        dq = H @ y[2:]
        MiJT = np.linalg.solve(Mb, J.T)
        lam = np.linalg.solve(J @ MiJT, J @ dq)
        dqp = dq - MiJT @ lam
        return np.array([y[1], y[0], dqp[5], dqp[2]])

    def step(x):
        y0 = [x[0], -x[0], x[1], x[2]]
        sol = solve_ivp(rhs, (0, 10), y0, method="DOP853", rtol=RTOL, atol=ATOL, events=ev)
        yp = impact(sol.y_events[0][0])
        return np.array([yp[0], yp[2], yp[3]])

    def gait(x0):
        xs = fsolve(lambda x: step(x) - x, x0, xtol=1e-10)
        J = np.empty((3, 3))
        for j in range(3):
            e = np.zeros(3)
            e[j] = 1e-6
            J[:, j] = (step(xs + e) - step(xs - e)) / 2e-6
        return xs, np.linalg.eigvals(J)

    return step, gait


def main():
    nmap = 100
    if "--map" in sys.argv:
        nmap = int(sys.argv[sys.argv.index("--map") + 1])
    print(machine())
    from semifoot_gen import UVPDW, CompassParams, find_gait, simulate
    from semifoot_gen.analysis.gaitmap import gait_map

    p = CompassParams(R=R)
    ctrl = UVPDW(phi=PHI)
    t0 = time.perf_counter()
    g = find_gait(p, ctrl)  # also loads/compiles the numba code
    first = time.perf_counter() - t0
    x_guess = np.array([g.state[0] - 0.01, g.state[2] * 1.02, g.state[3] * 0.98])
    y_guess = np.array([x_guess[0], -x_guess[0], x_guess[1], x_guess[2]])

    ours_step = best_of(lambda: simulate(p, ctrl, g.state, steps=1, rtol=RTOL, atol=ATOL), 20)
    ours_gait = best_of(lambda: find_gait(p, ctrl, guess=y_guess, rtol=RTOL, atol=ATOL, tol=1e-9), 5)
    fd_gait = best_of(lambda: find_gait(p, ctrl, guess=y_guess, rtol=RTOL, atol=ATOL, tol=1e-9, jacobian="forward"), 5)
    ours_default = best_of(lambda: find_gait(p, ctrl), 5)
    fd_default = best_of(lambda: find_gait(p, ctrl, jacobian="forward"), 5)
    step, gait = baseline()
    base_step = best_of(lambda: step(np.array([g.state[0], g.state[2], g.state[3]])), 3)
    xs, mult = gait(x_guess)
    base_gait = best_of(lambda: gait(x_guess), 1)
    g2 = find_gait(p, ctrl, guess=y_guess, rtol=RTOL, atol=ATOL, tol=1e-9)
    agree = np.max(np.abs(np.array([g2.state[0], g2.state[2], g2.state[3]]) - xs))
    rows = [
        ["one step (stance + heel-strike)", f"{ours_step * 1e3:.3f} ms", f"{base_step * 1e3:.1f} ms", f"{base_step / ours_step:.0f}x"],
        ["fixed point + multipliers (exact Jacobian)", f"{ours_gait * 1e3:.2f} ms", f"{base_gait * 1e3:.0f} ms", f"{base_gait / ours_gait:.0f}x"],
    ]
    print(f"UVPDW phi={PHI}, R={R} m, Table I; rtol={RTOL}, atol={ATOL}; first find_gait in this process {first:.2f} s")
    print(table(["task", "semifoot_gen (numba)", "solve_ivp + lambdify", "speed-up"], rows))
    rows = [
        ["from a nearby guess", f"{ours_gait * 1e3:.2f} ms", f"{fd_gait * 1e3:.2f} ms", f"{fd_gait / ours_gait:.2f}x"],
        ["from the default start (no guess)", f"{ours_default * 1e3:.2f} ms", f"{fd_default * 1e3:.2f} ms",
         f"{fd_default / ours_default:.2f}x"],
    ]
    print("fixed point + multipliers: exact Jacobian (variational equations) vs this toolchain's finite differences")
    print(table(["start", "exact (default)", "forward differences + central multipliers", "speed-up"], rows))
    print(f"fixed points agree to {agree:.1e}; max |multiplier| ours {g2.max_multiplier:.6f}, baseline {np.max(np.abs(mult)):.6f}")
    if nmap:
        Rg = np.linspace(0.0, 0.95, nmap)
        phig = np.linspace(0.005, 0.06, nmap)
        m = gait_map(CompassParams(), Rg, phig, progress=True, workers=2)
        print(f"gait map {nmap} x {nmap} (R 0..0.95 m x phi 0.005..0.06 rad, UVPDW, 2 threads): {m.seconds:.1f} s, "
              f"{1e3 * m.seconds / nmap**2:.2f} ms/point; gaits at {int(m.exists.sum())} points, stable at {int(m.stable.sum())}")


if __name__ == "__main__":
    main()

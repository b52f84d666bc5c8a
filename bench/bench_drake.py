"""Peer benchmark: the passive compass gait here and in Drake (pydrake.examples.CompassGait).

The same walker: Table I compass with point feet (R = 0) on the slope
0.0525 rad, which are Drake's default CompassGaitParams (checked below).
Both describe the state the same way: Drake's (stance, swing, stancedot,
swingdot) are angles from the vertical, positive leaning downhill, stance
leg first, heel-strike on stance + swing = 2 slope (Drake: drake/examples/compass_gait/
compass_gait.cc), which is this toolchain's (theta1, theta2, dtheta1,
dtheta2) (docs/paper-notes.md, models/compass/model.py).  So the state
passes over unchanged; the right-hand sides are compared below too.

1. Walking.  From the fixed point found here, 60 steps:
   - here: ``simulate(CompassParams(gamma=0.0525), Passive(), state, steps=60,
     rtol=...)`` (DOP853, atol 1e-12, h_max 0.05 s: the defaults);
   - Drake: ``CompassGait`` in its ``Simulator`` with ``runge_kutta5``
     (ResetIntegratorFromFlags, max step 0.1 s: SimulatorConfig's default),
     integrator target accuracy and the context's accuracy (which sets the
     witness isolation window) both at the tolerance; AdvanceTo(60.5 periods),
     so the run holds 60 heel-strikes and ends mid-step.
   Time per step is the best of REPEAT runs' CPU time (process_time; the two
   interleaved, as the machine is shared) over the steps walked (60 here,
   60.5 for Drake; the wall-clock ratio is printed too).  The error is that
   of the distance walked along the slope after 60 heel-strikes (here: |offsets[-1]|; Drake: the stance
   toe position), each against its own run at the tightest tolerance.  The
   ratio "at equal error" interpolates Drake's time per step (log-log, between
   its rows) at each of this toolchain's errors.
2. Finding the gait.  Drake has no fixed-point solver, so it walks from a
   start until successive heel-strike states agree to 1e-10 (max abs), at
   accuracies 1e-10, 1e-11 and 1e-12; the ratio takes the loosest whose end
   lies within 1e-10 of the fixed point.  Here ``find_gait`` (Newton, exact Jacobian) from the
   same start, and from its defaults (no guess).  Drake's time is that of a
   plain AdvanceTo to the converged heel-strike; the steps are counted in a
   first run with a Python monitor, which is not timed.

    python bench/bench_drake.py        (needs: pip install -e '.[bench]')
"""

from __future__ import annotations

import math
import subprocess
import sys
import time
from importlib.metadata import version

import numpy as np

try:
    from pydrake.examples import CompassGait, CompassGaitParams
    from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
    from pydrake.systems.framework import EventStatus
except ImportError:
    print("bench_drake: skipped (pydrake not importable; pip install -e '.[bench]')")
    sys.exit(0)

from bench_common import machine, table

STEPS = 60
TOLS = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]
REPEAT = 5
SLOPE = 0.0525
CONVERGED = 1e-10
DRAKE_MAX_STEP = 0.1  # SimulatorConfig's default max_step_size


def cpu() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "lscpu unavailable"
    f = dict(line.split(":", 1) for line in out.splitlines() if ":" in line)
    f = {k.strip(): v.strip() for k, v in f.items()}
    cores = int(f.get("Core(s) per socket", 0) or 0) * int(f.get("Socket(s)", 1) or 1)
    return (f"lscpu: {f.get('Model name', '?')} (family {f.get('CPU family', '?')}, model {f.get('Model', '?')}), "
            f"{f.get('CPU(s)', '?')} CPUs, {cores} cores")


class Drake:
    """One CompassGait Simulator with runge_kutta5, reset for every run."""

    def __init__(self):
        self.plant = CompassGait()
        self.sim = Simulator(self.plant)
        self.integ = ResetIntegratorFromFlags(self.sim, "runge_kutta5", DRAKE_MAX_STEP)
        self.ctx = self.sim.get_mutable_context()

    def reset(self, x0, acc):
        self.integ.set_target_accuracy(acc)
        self.ctx.SetAccuracy(acc)  # the witness (heel-strike) isolation window is 0.01 x this
        self.ctx.SetTime(0.0)
        self.ctx.SetContinuousState(np.asarray(x0, float))
        self.ctx.SetDiscreteState(0, [0.0])  # stance toe position along the ramp
        self.sim.clear_monitor()
        self.sim.Initialize()

    def toe(self) -> float:
        return self.ctx.get_discrete_state(0).GetAtIndex(0)

    def state(self) -> np.ndarray:
        return self.ctx.get_continuous_state_vector().CopyToVector()

    def run(self, x0, acc, t_end) -> float:
        """Walk to t_end; the distance walked along the ramp."""
        self.reset(x0, acc)
        self.sim.AdvanceTo(t_end)
        return self.toe()

    def heel_strikes(self, x0, acc, t_end, until=None):
        """Times and pre-impact states of the heel-strikes up to t_end (a monitor; not for timing).

        The simulator ends a step at the isolated witness time and applies the
        collision at the start of the next step, so the pre-impact state is the
        one the monitor saw just before the toe position changed.  ``until``:
        stop once successive pre-impact states agree to this (max abs).
        """
        self.reset(x0, acc)
        rec = {"toe": 0.0, "prev": (0.0, np.asarray(x0, float)), "t": [], "x": []}

        def monitor(ctx):
            toe = self.toe()
            if toe != rec["toe"]:
                rec["toe"] = toe
                rec["t"].append(rec["prev"][0])
                rec["x"].append(rec["prev"][1])
                if until is not None and len(rec["x"]) > 1 and np.max(np.abs(rec["x"][-1] - rec["x"][-2])) < until:
                    return EventStatus.ReachedTermination(self.plant, "converged")
            rec["prev"] = (ctx.get_time(), self.state())
            return EventStatus.Succeeded()

        self.sim.set_monitor(monitor)
        self.sim.AdvanceTo(t_end)
        self.sim.clear_monitor()
        return np.array(rec["t"]), np.array(rec["x"])


def timed(a, b, repeat):
    """Best (wall, CPU) seconds of ``repeat`` calls of a and of b, interleaved (the machine is shared)."""
    best = {a: [math.inf, math.inf], b: [math.inf, math.inf]}
    for _ in range(repeat):
        for fn in (a, b):
            w, c = time.perf_counter(), time.process_time()
            fn()
            w, c = time.perf_counter() - w, time.process_time() - c
            best[fn] = [min(best[fn][0], w), min(best[fn][1], c)]
    return best[a], best[b]


def drake_at(e, errs, times):
    """Drake's time per step at error e: log-log between its bracketing rows (exact=True), or, below its smallest
    error, its time at that error as a lower bound (exact=False); None above its largest error."""
    pts = sorted((a, b) for a, b in zip(errs, times) if a > 0)
    if not pts or e > pts[-1][0]:
        return None, True
    if e < pts[0][0]:
        return pts[0][1], False
    for (e0, t0), (e1, t1) in zip(pts, pts[1:]):
        if e0 <= e <= e1:
            w = (math.log(e) - math.log(e0)) / (math.log(e1) - math.log(e0)) if e1 > e0 else 0.0
            return math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0))), True
    return pts[0][1], True


def main() -> int:
    from semifoot_gen import CompassParams, Passive, find_gait, simulate
    from semifoot_gen.analysis.dynamics import acceleration
    from semifoot_gen.models.compass.model import guesses

    print(machine())
    print(cpu())
    print(f"drake {version('drake')} (PyPI wheel), integrator runge_kutta5; semifoot_gen {version('semifoot_gen')}")

    # ---- the same walker
    dp = CompassGaitParams()
    prm = CompassParams(gamma=SLOPE)
    pairs = [("mass_hip", dp.mass_hip(), "m_H", prm.m_H), ("mass_leg", dp.mass_leg(), "m", prm.m),
             ("length_leg", dp.length_leg(), "l", prm.l), ("center_of_mass_leg", dp.center_of_mass_leg(), "b", prm.b),
             ("gravity", dp.gravity(), "g", prm.g), ("slope", dp.slope(), "gamma", prm.gamma)]
    print("Drake's default CompassGaitParams against Table I (R = 0, gamma = 0.0525):")
    print(table(["Drake", "value", "here", "value", "equal"], [[a, b, c, d, b == d] for a, b, c, d in pairs]))
    if not all(b == d for _, b, _, d in pairs):
        print("the parameters differ: the comparison below is not of the same walker")
        return 1

    drake = Drake()
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(20):
        y = np.concatenate([rng.uniform(-0.4, 0.4, 2), rng.uniform(-2, 2, 2)])
        drake.ctx.SetContinuousState(y)
        dd = drake.plant.EvalTimeDerivatives(drake.ctx).CopyToVector()
        ours = acceleration(prm, y[:2], y[2:])
        worst = max(worst, float(np.max(np.abs(dd[2:] - ours) / (1 + np.abs(ours)))))
    print(f"stance dynamics, Drake's xdot against acceleration() at 20 random states: max rel. difference {worst:.1e}")

    # ---- the gait and the same start
    find_gait(prm, Passive())  # compiles (or loads) the engine
    gait = find_gait(prm, Passive())
    x0, T = np.asarray(gait.state, float), gait.period
    print(f"fixed point here (post-impact theta1, theta2, dtheta1, dtheta2): {np.array2string(x0, precision=10)}, "
          f"period {T:.10f} s, residual {gait.residual:.1e}, |multipliers| "
          f"{np.array2string(np.abs(gait.multipliers), precision=3)}")

    # ---- both walk the same gait: period and heel-strike state at the tightest tolerance
    tight = TOLS[-1]
    tr = simulate(prm, Passive(), x0, steps=STEPS, rtol=tight)
    ts, xs = drake.heel_strikes(x0, tight, (STEPS + 0.5) * T)
    ours_hs = np.concatenate([tr.impacts.theta_minus[-1], tr.impacts.dtheta_minus[-1]])
    print(f"\nthe same gait ({STEPS} steps from the fixed point, tolerance {tight:g}); "
          "heel-strike = last pre-impact state (theta1, theta2, dtheta1, dtheta2):")
    rows = [["here", f"{np.mean(np.diff(tr.impacts.t)):.10f}", np.array2string(ours_hs, precision=10),
             tr.impacts.t.size],
            ["Drake", f"{np.mean(np.diff(ts)):.10f}", np.array2string(xs[-1], precision=10), ts.size]]
    print(table(["", "period [s]", "state at the 60th heel-strike", "heel-strikes"], rows))
    print(f"max |difference| of the heel-strike states: {np.max(np.abs(xs[-1] - ours_hs)):.1e}; "
          f"of the periods {abs(np.mean(np.diff(ts)) - np.mean(np.diff(tr.impacts.t))):.1e} s")

    # ---- walking: time per step against the error of the distance walked
    def ours_run(rtol):
        return simulate(prm, Passive(), x0, steps=STEPS, rtol=rtol)

    ours_d, ours_t, drake_d, drake_t, wall, nsteps = [], [], [], [], [], []
    t_end = (STEPS + 0.5) * T
    for tol in TOLS:
        tr = ours_run(tol)  # also the warm-up
        ours_d.append(float(np.hypot(*tr.offsets[-1])))
        drake_d.append(drake.run(x0, tol, t_end))
        # integrator steps per walking step: Drake's counter (witness isolation included); here the samples (one per
        # accepted step, plus the reset's)
        nsteps.append((drake.integ.get_num_steps_taken() / (STEPS + 0.5), tr.t.size / STEPS))
        o, d = timed(lambda: ours_run(tol), lambda: drake.run(x0, tol, t_end), REPEAT)
        ours_t.append(o[1] / STEPS)
        drake_t.append(d[1] / (STEPS + 0.5))
        wall.append((d[0] / (STEPS + 0.5)) / (o[0] / STEPS))
    ours_e = [abs(d - ours_d[-1]) for d in ours_d]
    drake_e = [abs(d - drake_d[-1]) for d in drake_d]
    rows, equal = [], []
    for i, tol in enumerate(TOLS):
        if i == len(TOLS) - 1:
            eq = "reference"
        else:
            at, exact = drake_at(ours_e[i], drake_e[:-1], drake_t[:-1])
            if at is None:
                eq = "-"
            else:
                equal.append((at / ours_t[i], exact))
                eq = f"{'' if exact else '>= '}{at / ours_t[i]:.1f}x"
        rows.append([f"{tol:g}", f"{drake_t[i] * 1e3:.3f}", f"{drake_e[i]:.1e}", f"{nsteps[i][0]:.0f}",
                     f"{ours_t[i] * 1e3:.3f}", f"{ours_e[i]:.1e}", f"{nsteps[i][1]:.0f}", f"{drake_t[i] / ours_t[i]:.1f}x",
                     eq])
    print(f"\nwalking {STEPS} steps: CPU time per step [ms] (process_time, best of {REPEAT}, the two interleaved) and "
          f"error of the distance walked [m], each against its own run at {tight:g}")
    print(table(["tolerance", "Drake ms/step", "Drake error", "Drake h/step", "here ms/step", "here error",
                 "here h/step", "ratio, same tol", "ratio at equal error"], rows))
    print("h/step: integrator steps per walking step (Drake: RK5 steps, witness isolation included; here: DOP853 "
          "steps, capped at h_max = 0.05 s, which is why the error hardly moves from 1e-6 to 1e-10)")
    same = [d / o for d, o in zip(drake_t, ours_t)]
    print(f"distance walked at {tight:g}: {ours_d[-1]:.12f} m here, {drake_d[-1]:.12f} m Drake "
          f"(they differ by {abs(ours_d[-1] - drake_d[-1]):.1e} m: errors below that are each tool's "
          f"self-consistency, not checked against the other)")
    print(f"per step, Drake's time over this toolchain's: {min(same):.1f}x to {max(same):.1f}x at the same tolerance "
          f"(median {float(np.median(same)):.1f}x); at equal error "
          + (f"{min(r for r, _ in equal):.1f}x to {max(r for r, _ in equal):.1f}x" if equal else "-")
          + f" (goal >= 10x: {'met' if equal and min(r for r, _ in equal) >= 10 else 'not met'}); "
          f"in wall-clock time (best of {REPEAT}) {min(wall):.1f}x to {max(wall):.1f}x at the same tolerance")

    # ---- finding the gait: to the fixed point to 1e-10
    sec = guesses(prm, Passive())[0]  # (theta1+, dtheta1+, dtheta2+) on the section theta1 + theta2 = 2 gamma
    start = np.array([sec[0], 2 * prm.gamma - sec[0], sec[1], sec[2]])
    print(f"\nfinding the gait from the start {np.array2string(start, precision=4)} "
          "(this toolchain's first default guess, post-impact)")
    g1 = find_gait(prm, Passive(), guess=start)
    newton, default = timed(lambda: find_gait(prm, Passive(), guess=start), lambda: find_gait(prm, Passive()), REPEAT)
    ms = lambda wc: f"{wc[1] * 1e3:.1f} ({wc[0] * 1e3:.1f})"  # noqa: E731
    rows = [["here: find_gait(guess=start)", ms(newton), f"{g1.iterations} Newton iterations",
             f"{g1.residual:.1e}", f"{np.max(np.abs(np.asarray(g1.state) - x0)):.1e}"],
            ["here: find_gait() (defaults)", ms(default), gait.found_by, f"{gait.residual:.1e}", "0"]]
    best = None
    for acc in (1e-10, 1e-11, 1e-12):
        ts, xs = drake.heel_strikes(start, acc, 200 * T, until=CONVERGED)
        if not (xs.shape[0] > 1 and np.max(np.abs(xs[-1] - xs[-2])) < CONVERGED):
            rows.append([f"Drake: walk, accuracy {acc:g}", "-", f"not converged in {xs.shape[0]} heel-strikes", "-",
                         "-"])
            continue
        t_conv = ts[-1]
        _, walk = timed(lambda: None, lambda: drake.run(start, acc, t_conv), REPEAT)
        off = float(np.max(np.abs(_post_impact(xs[-1], prm) - x0)))
        rows.append([f"Drake: walk, accuracy {acc:g}", ms(walk), f"{xs.shape[0]} heel-strikes, {t_conv:.2f} s simulated",
                     f"{np.max(np.abs(xs[-1] - xs[-2])):.1e}", f"{off:.1e}"])
        if off <= CONVERGED and best is None:
            best = (acc, walk)
    if best:
        ratio = (f"{best[1][1] / newton[1]:.0f}x (wall {best[1][0] / newton[0]:.0f}x), Drake at its loosest accuracy "
                 f"that lands within {CONVERGED:g} of the fixed point ({best[0]:g})")
    else:
        ratio = "n/a (Drake did not reach the fixed point to 1e-10)"
    print(table(["", "CPU (wall) [ms]", "work", "|P(x) - x| or successive diff.", "max |x - x*| (post-impact)"], rows))
    print(f"Drake's walk to the fixed point over find_gait from the same start: {ratio}")
    return 0


def _post_impact(pre, prm):
    """Post-impact state of the pre-impact state pre (this toolchain's heel-strike map, legs swapped)."""
    from semifoot_gen import heel_strike

    hs = heel_strike(prm, pre[:2], pre[2:])
    return np.concatenate([hs.theta, hs.dtheta])


if __name__ == "__main__":
    sys.exit(main())

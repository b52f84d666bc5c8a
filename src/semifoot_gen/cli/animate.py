"""`semifoot animate`: find a gait (or start from a given state), walk it and write the walk as a GIF or an MP4."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from semifoot_gen.cli import args as A
from semifoot_gen.cli.args import CLIError


def _inputs(args):
    """(params, controller, start state or None), every problem reported at once."""
    from semifoot_gen.cli.compute import _controller_name
    from semifoot_gen.controllers import UVPDW, Passive
    from semifoot_gen.errors import InputError, ParameterError

    problems = A.output_file_problems(args.out, (".gif", ".mp4"))
    params = None
    try:
        params = A.build_params(args.model, args.params, args.sets)
    except (CLIError, ParameterError) as exc:
        problems.append(str(exc))
    ctrl = None
    if _controller_name(args) == "passive":
        ctrl = Passive()
        if args.phi is not None:
            problems.append(f"--phi {args.phi} has no meaning for --controller passive (give -p gamma=RAD)")
    else:
        try:
            ctrl = UVPDW(phi=0.015 if args.phi is None else args.phi)
        except (InputError, ParameterError) as exc:
            problems.append(str(exc))
    if params is not None and ctrl is not None:
        try:
            ctrl.check(params)
        except (InputError, ParameterError) as exc:
            problems.append(str(exc))
    if args.steps < 1:
        problems.append(f"--steps {args.steps} must be >= 1")
    if not args.fps > 0:
        problems.append(f"--fps {args.fps} must be > 0 (frames per second)")
    state = None
    if args.state is not None:
        try:
            state = np.array([float(v) for v in args.state.split(",")])
        except ValueError:
            problems.append(f"--state {args.state!r}: expected a comma list of numbers (the full state, rad and rad/s)")
    A.fail_if(problems)
    return params, ctrl, state


def cmd_animate(args) -> int:
    """Walk ``--steps`` steps from the gait (or ``--state``) and write ``-o`` (.gif or .mp4)."""
    from semifoot_gen.analysis.gait import find_gait
    from semifoot_gen.analysis.simulate import simulate
    from semifoot_gen.reporting.animation import animate

    params, ctrl, state = _inputs(args)
    note = "from --state"
    if state is None:
        gait = find_gait(params, ctrl)
        if not gait.converged:
            print(f"animate: no gait found ({gait.reason}); give a start with --state", flush=True)
            return A.EXIT_FAILED
        state, note = gait.state, f"from the gait (period {float(gait.period):.4g} s)"
    traj = simulate(params, ctrl, state, steps=args.steps, check=False)
    path = animate(traj, args.out, fps=args.fps, trail=args.trail, speed=args.speed)
    print(f"animate ({repr(ctrl)}): {traj.message} {note}; wrote {path}")
    return A.EXIT_OK


def register(sub) -> None:
    """Add `semifoot animate` to the `semifoot` subparsers ``sub``."""
    p = sub.add_parser("animate", help="walk a gait and write it as an animation (.gif or .mp4)",
                       description="Finds the period-1 gait (UVPDW on level ground with virtual slope phi [rad], or "
                       "passive on the slope gamma of the parameters), walks --steps steps from it (or from --state) "
                       "and draws the walker from its landmarks: links, feet at their true shape, the ground, the hip "
                       "torque or the energy, the step counter.  A fall is drawn up to where it happens.",
                       epilog=A.UNITS, formatter_class=argparse.RawDescriptionHelpFormatter)
    A.add_model_arg(p)
    p.add_argument("--params", metavar="FILE.toml", type=Path, help="parameters from a TOML file")
    p.add_argument("-p", "--set", metavar="NAME=VALUE", action="append", default=[], dest="sets",
                   help="set one parameter, e.g. -p R=0.3 (repeatable)")
    p.add_argument("--controller", choices=("uvpdw", "passive"), default=None,
                   help="default uvpdw for a model with a hip to drive, else passive")
    p.add_argument("--phi", type=float, default=None, help="virtual slope of UVPDW [rad]; default 0.015")
    p.add_argument("--steps", type=int, default=6, help="steps to walk (default 6)")
    p.add_argument("--state", metavar="X1,X2,...", help="start from this full state (rad, rad/s) instead of the gait")
    p.add_argument("--fps", type=float, default=25.0, help="frames per second (default 25)")
    p.add_argument("--speed", type=float, default=1.0, help="simulated seconds per second of film (default 1)")
    p.add_argument("--trail", type=float, default=1.0, help="seconds of the hip's path drawn behind it (default 1)")
    p.add_argument("-o", "--out", type=Path, required=True, help="output file, .gif or .mp4")
    p.set_defaults(func=cmd_animate)

"""`semifoot bifurcation`: a period-n gait branch in one parameter, its folds, flips and tori (JSON and a figure)."""

from __future__ import annotations

import argparse
from pathlib import Path

from semifoot_gen.cli import args as A



def _inputs(args):
    """(params, controller, axis name, values), every problem with the command line reported at once."""
    from semifoot_gen.cli import compute
    from semifoot_gen.cli.shape import _axes
    from semifoot_gen.controllers import UVPDW, Passive

    problems = A.output_file_problems(args.out, (".json",))
    axes = _axes([args.axis], problems)
    if args.period < 1:
        problems.append(f"--period {args.period}: must be an integer >= 1")
    if args.cascade is not None and not 1 <= args.cascade <= 12:
        problems.append(f"--cascade {args.cascade}: the number of flips must lie in [1, 12]")
    params = compute._gather(problems, A.build_params, args.model, args.params, args.sets)
    name = next(iter(axes), None)
    if name is not None and axes[name].size < 2:
        problems.append(f"--axis {args.axis!r}: give at least two values (START:STOP:NUM with NUM >= 2)")
    ctrl_name = args.controller if args.controller is not None else compute.default_controller(args.model)
    if ctrl_name == "passive":
        ctrl = Passive()
        if args.phi is not None:
            problems.append(f"--phi {args.phi} has no meaning for --controller passive (give the slope as -p gamma=RAD)")
    else:
        ctrl = compute._gather(problems, UVPDW, phi=0.015 if args.phi is None else args.phi)
    A.fail_if(problems)
    return params, ctrl, name, axes[name]


def cmd_bifurcation(args) -> int:
    from semifoot_gen.analysis.bifurcation import bifurcations
    from semifoot_gen.analysis.cascade import cascade
    from semifoot_gen.reporting import outputs
    from semifoot_gen.reporting.figures.bifurcation import branch_figure

    params, ctrl, name, values = _inputs(args)
    if args.cascade is not None:
        result = cascade(params, ctrl, name, values, levels=args.cascade)
        branches, data = result.branches, {"cascade": result.as_dict()}
    else:
        br = bifurcations(params, ctrl, name, values, period=args.period)
        branches, data = (br,), {}
    data["branches"] = [b.as_dict() for b in branches]
    meta = outputs.provenance(params, kind="bifurcation", grid={name: values}, controller=repr(ctrl),
                              options={"period": args.period, "cascade": args.cascade})
    path = outputs.save_json(args.out, data, meta)
    figs = branch_figure(branches, args.out.with_suffix(""))
    if not args.quiet:
        for b in branches:
            ev = ", ".join(f"{e.kind} at {name}={e.value:.10g}" for e in b.events) or "no events"
            print(f"period-{b.period} branch: {len(b.values)} points, {ev}; {b.end_reason}")
        if args.cascade is not None:
            print(f"cascade: flips at {result.values.tolist()}, interval ratios {result.ratios.tolist()}; "
                  f"{result.ended}")
        print(f"wrote {path} and {', '.join(str(f) for f in figs)}")
    return A.EXIT_OK


def register(sub) -> None:
    """Add `bifurcation` to the `semifoot` subparsers ``sub``."""
    p = sub.add_parser("bifurcation", help="follow a period-n gait branch in one parameter: folds, flips, tori",
                       description="Follows the period-n gait (a fixed point of the n-step map) by pseudo-arclength "
                       "in one parameter (any field of the parameters or the controller) over --axis, and locates "
                       "each fold (a multiplier through +1), flip (through -1) and torus (a complex pair through "
                       "|mu| = 1), refined to 1e-9 in the parameter.  --cascade K switches branch at each flip and "
                       "follows the period-doubling cascade for K flips.  Writes the branch and its events to "
                       "--out (JSON with provenance) and a figure (.png/.pdf beside it).",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    A.add_model_arg(p)
    p.add_argument("--params", metavar="FILE.toml", type=Path, help="parameters from a TOML file")
    p.add_argument("-p", "--set", metavar="NAME=VALUE", action="append", default=[], dest="sets",
                   help="set one parameter, e.g. -p R=0.3 (repeatable; overrides the file)")
    p.add_argument("--axis", metavar="NAME=RANGE", required=True,
                   help="the parameter and its range, e.g. gamma=0.01:0.019:20 (the branch starts at START)")
    p.add_argument("--period", type=int, default=1, help="steps in the gait's period; default 1")
    p.add_argument("--cascade", type=int, default=None, metavar="K",
                   help="follow the period-doubling cascade from the period-1 gait for K flips")
    p.add_argument("--controller", choices=("uvpdw", "passive"), default=None,
                   help="default uvpdw for a model with a hip to drive, else passive")
    p.add_argument("--phi", type=float, default=None, help="virtual slope of UVPDW [rad]; default 0.015")
    p.add_argument("--out", type=Path, required=True, help="output .json (the figure goes beside it)")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary")
    p.set_defaults(func=cmd_bifurcation)




"""`semifoot orbit-diagram` (registered into the main parser by cli.build_parser).

    semifoot orbit-diagram --model NAME [-p NAME=VALUE ...] --axis NAME=START:STOP:NUM --transient T --keep K
                           --out store.zarr [--plot fig.png] [--coordinate NAME] [--chunk N]
                           [--workers N | --scheduler ADDR] [-q]

Rerunning the same command on the same store computes only the chunks that
are missing; a store made with other settings is refused.  Bad input raises
InputError / ParameterError, which `semifoot` prints as one line with exit
code 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from semifoot_gen.cli.args import add_model_arg
from semifoot_gen.cli.atlas import build
from semifoot_gen.errors import InputError

EPILOG = """\
The axis is one field of the model's parameters (gamma, R, m_H, ...) or of the controller (uvpdw: phi):
NAME=START:STOP:NUM (inclusive) or NAME=V1,V2,..., walked in the order given.  At each value the walker
takes --transient steps (discarded) and --keep steps (kept: post-impact states, step periods, Lyapunov
exponents from the exact step Jacobians), starting where the previous value ended; each chunk starts
from the period-1 gait at its first value when it is stable, else ramps in from the nearest preceding
value where it is (the axis's first value, or a ramp that falls: the gait, kicked off it).
units: angles rad, rates rad/s, periods s, Lyapunov exponents 1/step.
The store is a Zarr directory (xarray.open_zarr reads it); interrupt at any time and rerun to resume.
"""


def cmd_orbit(args) -> int:
    from semifoot_gen import orbit_diagram, orbit_plot

    params, controller, axes = build(args)
    if len(axes) != 1:
        raise InputError(f"an orbit diagram has one --axis; got {len(axes)} ({', '.join(axes) or 'none'})")
    if args.workers is not None and args.scheduler is not None:
        raise InputError("--workers sizes the embedded cluster; with --scheduler the cluster has its own workers")
    if args.plot is not None and args.plot.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise InputError(f"--plot {args.plot}: use a .png, .pdf or .svg file name")
    (name, values), = axes.items()
    ds = orbit_diagram(params, controller, name, values, transient=args.transient, keep=args.keep, store=args.out,
                       chunk=args.chunk, workers=args.workers, scheduler=args.scheduler, progress=not args.quiet)
    if args.plot is not None:
        orbit_plot(ds, coordinate=args.coordinate, out=args.plot)
    if not args.quiet:
        status = np.asarray(ds.status.values)
        lam = np.asarray(ds.max_lyapunov.values, float)
        walked = status == "walked"
        chaotic = int(np.sum(walked & (lam > 0)))
        print(f"orbit-diagram: {status.size} values of {name}, {int(walked.sum())} walked ({chaotic} with a positive "
              f"largest Lyapunov exponent), {int((~walked).sum())} did not; store {args.out}"
              + (f"; figure {args.plot}" if args.plot is not None else ""))
    return 0


def register(sub) -> None:
    """Add `orbit-diagram` to the `semifoot` subparsers ``sub``."""
    p = sub.add_parser("orbit-diagram", help="orbit diagram (period doubling, chaos) and Lyapunov exponents along one "
                       "parameter axis into a resumable Zarr store (Dask), with its figure",
                       description="Walks the step map along one parameter axis (each value from the previous "
                       "value's last state), keeps the last --keep section points and step periods, and computes "
                       "the Lyapunov exponents from the exact step Jacobians; in chunks on a Dask cluster (default: "
                       "one worker process per core), into a Zarr store; rerun to resume.", epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_model_arg(p)
    p.add_argument("-p", "--set", metavar="NAME=VALUE", action="append", default=[], dest="sets",
                   help="set one fixed parameter, e.g. -p R=0.1 (repeatable)")
    p.add_argument("--axis", metavar="NAME=RANGE", action="append", default=[], required=True,
                   help="the parameter axis, e.g. gamma=0.014:0.0195:111")
    p.add_argument("--transient", type=int, default=200, help="steps discarded at each value (default 200)")
    p.add_argument("--keep", type=int, default=100, help="steps kept at each value (default 100)")
    p.add_argument("--out", type=Path, required=True, help="the Zarr store directory (created, or resumed)")
    p.add_argument("--plot", type=Path, help="also write the figure (.png, .pdf, .svg)")
    p.add_argument("--coordinate", default=None,
                   help="state component on the figure's vertical axis (default the first, theta1), or 'period'")
    p.add_argument("--controller", choices=("uvpdw", "passive"), default=None,
                   help="default uvpdw for a model with a hip to drive, else passive")
    p.add_argument("--phi", type=float, default=0.015, help="UVPDW virtual slope when phi is not the axis [rad]")
    p.add_argument("--chunk", type=int, help="values per chunk (default 50; each chunk starts afresh)")
    p.add_argument("--workers", type=int, help="worker processes of the embedded cluster (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDR", help="use the running Dask cluster at ADDR (tcp://host:8786)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(func=cmd_orbit)

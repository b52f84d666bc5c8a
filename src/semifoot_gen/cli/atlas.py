"""`semifoot atlas` and `semifoot atlas-plot` (registered into the main parser by cli.build_parser).

    semifoot atlas --axis R=0:0.9:10 --axis phi=0.005:0.03:6 --store atlas.zarr [--model NAME]
                   [-p NAME=VALUE ...] [--controller uvpdw|passive] [--phi RAD] [--chunk N]
                   [--workers N | --scheduler ADDR] [-q]
    semifoot atlas-plot --store atlas.zarr --x phi --y R [--sel NAME=VALUE ...] --out atlas.png

Rerunning the same `semifoot atlas` command on the same store computes only
the chunks that are missing; a store made with other settings is refused.
Bad input raises InputError / ParameterError, which `semifoot` prints as
one line with exit code 2.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from semifoot_gen import InputError
from semifoot_gen.cli.args import add_model_arg
from semifoot_gen.models.registry import model_named

EPILOG = """\
axes: any field of the model's parameters ({fields}) or of the controller (uvpdw: phi), 1 to 4 of them,
each NAME=START:STOP:NUM (inclusive)
or NAME=V1,V2,...; the first varies slowest, the last is followed by continuation.
units: lengths m, masses kg, angles rad, g m/s^2, I kg m^2; outputs: period s, speed m/s, loss J.
The store is a Zarr directory (xarray.open_zarr reads it); interrupt at any time and rerun to resume.
"""


def _models() -> dict:
    from semifoot_gen.models.registry import models

    return {m.name: m.params_class for m in models()}


def _epilog() -> str:
    from semifoot_gen.models.registry import models

    fields = "; ".join(f"{m.name}: {' '.join(f.name for f in dataclasses.fields(m.params_class))}" for m in models())
    return EPILOG.format(fields=fields)


def parse_axis(text: str):
    """'NAME=START:STOP:NUM' or 'NAME=V1,V2,...' -> (name, values or (start, stop, num))."""
    name, eq, rng = text.partition("=")
    name = name.strip()
    if not eq or not name:
        raise InputError(f"--axis {text!r}: expected NAME=START:STOP:NUM or NAME=V1,V2,...")
    try:
        if ":" in rng:
            parts = rng.split(":")
            if len(parts) != 3:
                raise ValueError
            return name, (float(parts[0]), float(parts[1]), int(parts[2]))
        return name, [float(t) for t in rng.split(",") if t.strip()]
    except ValueError:
        raise InputError(f"--axis {text!r}: expected NAME=START:STOP:NUM (NUM an integer) or NAME=V1,V2,...") from None


def _assignments(items, flag: str) -> dict:
    out = {}
    for item in items:
        name, eq, val = item.partition("=")
        if not eq or not name.strip():
            raise InputError(f"{flag} expects NAME=VALUE, got {item!r}")
        try:
            out[name.strip()] = float(val)
        except ValueError:
            raise InputError(f"{flag} {item!r}: {val!r} is not a number") from None
    return out


def build(args):
    """(params, controller, axes) from the parsed command line."""
    from semifoot_gen import UVPDW, Passive

    models = _models()
    if args.model not in models:
        raise InputError(f"unknown model {args.model!r} (available: {', '.join(sorted(models))})")
    cls = models[args.model]
    values = _assignments(args.sets, "-p")
    known = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise InputError(f"unknown parameter {', '.join(unknown)} for the {args.model} model (known: {', '.join(known)})")
    params = cls(**values)  # ParameterError lists every problem
    name = args.controller or model_named(args.model).default_controller
    controller = Passive() if name == "passive" else UVPDW(phi=args.phi)
    axes = {}
    for text in args.axis:
        name, vals = parse_axis(text)
        if name in axes:
            raise InputError(f"--axis {name} given twice")
        axes[name] = vals
    return params, controller, axes


def cmd_atlas(args) -> int:
    from semifoot_gen import atlas

    from semifoot_gen.cli import plots

    plots.check(args)
    params, controller, axes = build(args)
    if args.workers is not None and args.scheduler is not None:
        raise InputError("--workers sizes the embedded cluster; with --scheduler the cluster has its own workers")
    ds = atlas(params, controller, axes, args.store, chunk=args.chunk, workers=args.workers,
               scheduler=args.scheduler, progress=not args.quiet)
    if not args.quiet:
        shape = " x ".join(str(ds.sizes[n]) for n in axes)
        exists, stable = np.asarray(ds.exists.values), np.asarray(ds.stable.values)
        print(f"atlas: {exists.size} points ({shape}: {' x '.join(axes)}), {int(exists.sum())} gaits, "
              f"{int(stable.sum())} stable; store {args.store}")
    plots.atlas(args, ds, axes)
    return 0


def cmd_atlas_plot(args) -> int:
    from semifoot_gen import atlas_plot

    if not Path(args.store).exists():
        raise InputError(f"no atlas store at {args.store}")
    if args.out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise InputError(f"output {args.out}: use a .png, .pdf or .svg file name")
    atlas_plot(args.store, x=args.x, y=args.y, sel=_assignments(args.sel, "--sel"), out=args.out)
    if not args.quiet:
        print(f"atlas-plot: wrote {args.out}")
    return 0


def register(sub) -> None:
    """Add the atlas subcommands to the `semifoot` subparsers ``sub``."""
    fmt = argparse.RawDescriptionHelpFormatter
    p = sub.add_parser("atlas", help="gait atlas over 1-4 parameter axes into a resumable Zarr store (Dask)",
                       description="Gaits (state, period, speed, alpha, loss, multipliers, stability) or the reason "
                       "there is none, on a grid of 1-4 parameter axes, in chunks on a Dask cluster (default: one "
                       "worker process per core), written to a Zarr store; rerun to resume.", epilog=_epilog(),
                       formatter_class=fmt)
    p.add_argument("--axis", metavar="NAME=RANGE", action="append", default=[], required=True,
                   help="an axis, e.g. R=0:0.9:10 or phi=0.01,0.02 (repeatable, 1-4, slowest first)")
    p.add_argument("--store", type=Path, required=True, help="the Zarr store directory (created, or resumed)")
    add_model_arg(p)
    p.add_argument("-p", "--set", metavar="NAME=VALUE", action="append", default=[], dest="sets",
                   help="set one fixed parameter, e.g. -p m_H=12 (repeatable)")
    p.add_argument("--controller", choices=("uvpdw", "passive"), default=None,
                   help="default uvpdw for a model with a hip to drive, else passive")
    p.add_argument("--phi", type=float, default=0.015, help="UVPDW virtual slope when phi is not an axis [rad]")
    p.add_argument("--chunk", type=int, help="points per chunk (default 256, whole lines along the last axis)")
    p.add_argument("--workers", type=int, help="worker processes of the embedded cluster (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDR", help="use the running Dask cluster at ADDR (tcp://host:8786)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no summary")
    p.add_argument("--plot", metavar="PATH", type=Path, help="also draw the stability maps into PATH (.png, .pdf or .svg)")
    p.set_defaults(func=cmd_atlas)

    p = sub.add_parser("atlas-plot", help="maps of an atlas over two axes: existence, stability, speed, loss",
                       description="Existence and stability, max |multiplier|, speed and loss of an atlas store over "
                       "two of its axes; the other axes are sliced (--sel, default their first value).",
                       formatter_class=fmt)
    p.add_argument("--store", type=Path, required=True, help="an atlas store (from `semifoot atlas`)")
    p.add_argument("--x", required=True, help="axis on the horizontal")
    p.add_argument("--y", required=True, help="axis on the vertical")
    p.add_argument("--sel", metavar="NAME=VALUE", action="append", default=[],
                   help="slice another axis at its grid value nearest VALUE (repeatable)")
    p.add_argument("--out", type=Path, required=True, help="output image (.png, .pdf, .svg)")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary")
    p.set_defaults(func=cmd_atlas_plot)

"""`semifoot sweep --axis NAME=RANGE` (N over any two parameters) and `semifoot optimise-foot`."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from semifoot_gen.cli import args as A
from semifoot_gen.cli.args import CLIError

OBJ_NAMES = {"sigma1": "sigma1", "loss": "loss_per_metre", "speed": "speed", "slope-range": "slope_range",
             "gsn": "gsn", "mfpt": "mfpt", "basin": "basin"}


def _axes(texts, problems) -> dict:
    axes = {}
    for text in texts:
        name, sep, rng = text.partition("=")
        if not sep or not name.strip():
            problems.append(f"--axis {text!r}: expected NAME=RANGE, e.g. e=-0.1:0.1:21")
            continue
        try:
            axes[name.strip()] = A.parse_range(rng, f"axis {name.strip()}")
        except CLIError as exc:
            problems.append(str(exc))
    return axes


def cmd_shape_sweep(args) -> int:
    """The `sweep` subcommand with --axis: sigma1, sigma2 over two of {fields, alpha}."""
    from semifoot_gen.reporting import outputs
    from semifoot_gen.errors import InputError, ParameterError
    from semifoot_gen.analysis.shape import shape_sweep

    problems = A.output_file_problems(args.out, (".npz", ".csv"))
    if args.plot is not None:
        problems += A.output_file_problems(args.plot, (".png", ".pdf", ".svg"), "--plot")
    axes = _axes(args.axis, problems)
    if args.R is not None:
        problems.append("--R and --axis do not mix: give R as --axis R=RANGE")
    alpha = None
    if "alpha" not in axes and len(axes) < 2:
        try:
            axes["alpha"] = A.parse_range(args.alpha, "alpha")
        except CLIError as exc:
            problems.append(str(exc))
    if len(axes) != 2 and not problems:
        problems.append(f"give one or two --axis (the second defaults to --alpha); got {len(axes)}")
    params = None
    try:
        params = A.build_params(args.model, args.params, args.sets)
    except (CLIError, ParameterError) as exc:
        problems.append(str(exc))
    if not problems and "alpha" not in axes:
        alpha = float(args.alpha) if ":" not in args.alpha and "," not in args.alpha else None
        if alpha is None:
            problems.append("two parameter axes: --alpha must be one angle [rad]")
    A.fail_if(problems)
    try:
        data = shape_sweep(params, axes, alpha=alpha)
    except InputError as exc:
        raise CLIError(str(exc)) from None
    n1, n2 = list(axes)
    meta = outputs.provenance(params, kind="shape_sweep", grid={n1: axes[n1], n2: axes[n2]},
                              note=f"sigma1 >= sigma2 of N [kg m^2]; rows {n1}, columns {n2}")
    if args.out.suffix.lower() == ".csv":
        G1, G2 = np.meshgrid(axes[n1], axes[n2], indexing="ij")
        path = outputs.save_csv(args.out, {n1: G1, n2: G2, "sigma1": data["sigma1"], "sigma2": data["sigma2"]}, meta)
    else:
        path = outputs.save_npz(args.out, data, meta)
    if not args.quiet:
        s1 = data["sigma1"]
        print(f"sweep: {n1} x {n2} = {s1.shape[0]} x {s1.shape[1]}, sigma1 in [{s1.min():.6g}, {s1.max():.6g}] kg m^2; wrote {path}")
    from semifoot_gen.cli import plots

    plots.sweep(args, {**data, n1: axes[n1], n2: axes[n2]}, n1, n2)
    return A.EXIT_OK


def _bounds(texts, problems) -> dict:
    out = {}
    for text in texts:
        name, sep, rng = text.partition("=")
        lo, sep2, hi = rng.partition(":")
        try:
            if not sep or not sep2:
                raise ValueError
            out[name.strip()] = (float(lo), float(hi))
        except ValueError:
            problems.append(f"--vary {text!r}: expected NAME=LO:HI, e.g. e=-0.1:0.1")
    return out


def cmd_optimise_foot(args) -> int:
    from semifoot_gen.reporting import outputs
    from semifoot_gen.errors import InputError, ParameterError
    from semifoot_gen.models.registry import model_named
    from semifoot_gen.analysis.optimise import optimise_foot

    problems = A.output_dir_problems(args.out)
    bounds = _bounds(args.vary or ["e=-0.1:0.1"], problems)
    params = None
    try:
        params = A.build_params(args.model, args.params, args.sets)
    except (CLIError, ParameterError) as exc:
        problems.append(str(exc))
    A.fail_if(problems)
    from semifoot_gen._locks import output_folder

    with output_folder(args.out):  # one writer per folder, the completion record last
        try:
            opt = optimise_foot(OBJ_NAMES[args.objective], params, bounds, alpha=args.alpha, phi=args.phi,
                                maxiter=args.maxiter, popsize=args.popsize, seed=args.seed)
        except InputError as exc:
            raise CLIError(str(exc)) from None
        out = Path(args.out)
        report = {"objective": opt.objective, "optimum": opt.x, "value": opt.value, "paper_value": opt.paper_value,
                  "n_evaluations": opt.n_evaluations, "failures": [[s, r] for s, r in opt.failures],
                  "settings": opt.settings, "bounds": {k: list(v) for k, v in bounds.items()}}
        meta = outputs.provenance(params, kind="optimise_foot")
        path = outputs.save_json(out / "optimum.json", report, meta)
        figs = model_named(args.model).capability("foot_shape").plot([("paper (e = 0, rho0 = R)", opt.paper_params), (f"optimal ({opt.objective})", opt.params)],
                              out / "optimal_sole", title=f"{opt.objective}: {opt.value:.6g} vs paper {opt.paper_value:.6g}")
        if not args.quiet:
            shape = ", ".join(f"{k}={v:.6g}" for k, v in opt.x.items())
            print(f"optimise-foot {opt.objective}: optimum {shape}: {opt.value:.6g} (paper's foot {opt.paper_value:.6g}); "
                  f"{opt.n_evaluations} evaluations, {len(opt.failures)} failed gaits; wrote {path}, {figs[0]}")
        outputs.write_record(args.out)
    return A.EXIT_OK if math.isfinite(opt.value) else A.EXIT_FAILED


def register(sub) -> None:
    """Add `optimise-foot` to the `semifoot` subparsers ``sub``."""
    p = sub.add_parser("optimise-foot", help="search a foot family (a model with a foot shape) for the best foot (scipy differential evolution)",
                       description="Searches e [m], rho0 [m], rho1 [m/rad], rho2 [m/rad^2], psi_toe [rad] within bounds "
                       "for the smallest sigma1 of N at --alpha (sigma1), the least heel-strike loss per metre (loss) "
                       "or highest speed (speed) of the UVPDW gait at --phi, or the widest range of slopes with a "
                       "stable passive gait (slope-range), or the most robust UVPDW gait at --phi: the least gait "
                       "sensitivity norm (gsn), the longest mean first-passage time on rough slopes (mfpt), the "
                       "largest basin area (basin).  Writes optimum.json and optimal_sole.png/.pdf.",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    from semifoot_gen.models import registry

    A.add_model_arg(p, registry.with_capability("foot_shape"))
    p.add_argument("--objective", choices=tuple(OBJ_NAMES), default="sigma1", help="default sigma1")
    p.add_argument("--vary", metavar="NAME=LO:HI", action="append", default=[],
                   help="a shape field and its bounds (repeatable; default e=-0.1:0.1)")
    p.add_argument("--params", metavar="FILE.toml", type=Path, help="fixed parameters from a TOML file")
    p.add_argument("-p", "--set", metavar="NAME=VALUE", action="append", default=[], dest="sets",
                   help="set one fixed parameter of the model (its defaults otherwise: the convex feet start as point feet, give -p rho0=0.4)")
    p.add_argument("--alpha", type=float, default=0.2, help="half inter-leg angle for sigma1 [rad]; default 0.2")
    p.add_argument("--phi", type=float, default=0.01, help="UVPDW virtual slope [rad]; default 0.01")
    p.add_argument("--maxiter", type=int, default=6, help="differential evolution generations; default 6")
    p.add_argument("--popsize", type=int, default=5, help="population per varied field; default 5")
    p.add_argument("--seed", type=int, default=0, help="random seed; default 0")
    p.add_argument("--out", type=Path, required=True, help="output folder (created)")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary")
    p.set_defaults(func=cmd_optimise_foot)

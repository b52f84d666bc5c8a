"""`semifoot mfpt`, `semifoot gsn`, `semifoot basin`: robustness of a walker's gait on rough ground (JSON with provenance)."""

from __future__ import annotations

import argparse
from pathlib import Path

from semifoot_gen.cli import args as A
from semifoot_gen.cli.args import CLIError


def _common(p) -> None:
    A.add_model_arg(p)
    p.add_argument("--params", metavar="FILE.toml", type=Path, help="parameters from a TOML file")
    p.add_argument("-p", "--set", metavar="NAME=VALUE", action="append", default=[], dest="sets",
                   help="set one parameter, e.g. -p gamma=0.1 (repeatable)")
    p.add_argument("--controller", choices=("uvpdw", "passive"), default=None,
                   help="default: the model's (uvpdw where it has a hip to drive, else passive)")
    p.add_argument("--phi", type=float, default=None, help="UVPDW virtual slope [rad]; default 0.015")
    p.add_argument("-o", "--out", type=Path, help="write the result to this .json (with provenance)")


def _inputs(args):
    from semifoot_gen.cli.compute import default_controller
    from semifoot_gen.controllers import UVPDW, Passive
    from semifoot_gen.errors import InputError, ParameterError

    problems = A.output_file_problems(args.out, (".json",)) if args.out is not None else []
    params = ctrl = None
    try:
        params = A.build_params(args.model, args.params, args.sets)
    except (CLIError, ParameterError) as exc:
        problems.append(str(exc))
    name = args.controller or default_controller(args.model)
    try:
        ctrl = Passive() if name == "passive" else UVPDW(phi=0.015 if args.phi is None else args.phi)
        if params is not None:
            ctrl.check(params)
    except (InputError, ParameterError) as exc:
        problems.append(str(exc))
    A.fail_if(problems)
    return params, ctrl


def _terrain(args):
    from semifoot_gen.analysis.terrain import Terrain
    from semifoot_gen.errors import InputError

    try:
        return Terrain(args.terrain, args.sigma, args.mean)
    except InputError as exc:
        raise CLIError(str(exc)) from None


def _engine(p, what: str) -> None:
    p.add_argument("--store", type=Path, default=None,
                   help=f"compute the {what} on the atlas engine into this Zarr directory (Dask; chunked; rerun to "
                   "resume; a store of another problem is refused); default: in this process")
    p.add_argument("--chunk", type=int, default=None, help=f"{what} per chunk")
    p.add_argument("--workers", type=int, default=None,
                   help="with --store: worker processes of the embedded cluster (default one per core); "
                   "without: threads in this process (default 1)")
    p.add_argument("--scheduler", metavar="ADDR", default=None,
                   help="with --store: use the running Dask cluster at ADDR (tcp://host:8786)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar or cluster line on stderr")


def _how(args) -> dict:
    """The engine options of the command line (mfpt / basin keyword arguments)."""
    if args.scheduler is not None and args.store is None:
        raise CLIError("--scheduler runs on the atlas engine: give --store as well")
    if args.scheduler is not None and args.workers is not None:
        raise CLIError("--workers sizes the embedded cluster; with --scheduler the cluster has its own workers")
    if args.store is not None and args.store.suffix.lower() == ".json":
        raise CLIError(f"--store {args.store}: a Zarr directory (e.g. rows.zarr), not a .json file (that is -o)")
    return {"store": args.store, "chunk": args.chunk, "workers": args.workers, "scheduler": args.scheduler,
            "progress": args.store is not None and not args.quiet}


def _write(args, params, ctrl, kind, data) -> str:
    if args.out is None:
        return ""
    from semifoot_gen.reporting import outputs

    meta = outputs.provenance(params, kind=kind, controller=repr(ctrl), options=vars_of(args))
    return f"; wrote {outputs.save_json(args.out, data, meta)}"


def vars_of(args) -> dict:
    return {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items() if k != "func"}


def cmd_mfpt(args) -> int:
    from semifoot_gen.analysis.mfpt import mfpt, mfpt_monte_carlo
    from semifoot_gen.errors import CapabilityError, InputError, WalkingError

    params, ctrl = _inputs(args)
    terrain = _terrain(args)
    how = _how(args)
    try:
        r = mfpt(params, ctrl, terrain, args.mesh, nodes=args.nodes, **how)
        data = r.as_dict()
        mc_text = ""
        if args.monte_carlo:
            mc = mfpt_monte_carlo(params, ctrl, terrain, runs=args.monte_carlo, seed=args.seed)
            data["monte_carlo"] = {"mfpt": mc.mfpt, "se": mc.se, "runs": mc.runs, "censored": mc.censored,
                                   "method": mc.method}
            mc_text = f"; Monte Carlo {mc.mfpt:.6g} +- {mc.se:.3g} ({mc.runs} runs)"
    except (InputError, CapabilityError) as exc:
        raise CLIError(str(exc)) from None
    except WalkingError as exc:
        print(f"mfpt: {exc}")
        return A.EXIT_FAILED
    print(f"mfpt ({terrain.describe()}, {r.method}): {r.mfpt:.6g} steps from the fixed point, "
          f"{r.mfpt_metastable:.6g} from the quasi-stationary distribution (lambda2={r.lambda2:.8g}), "
          f"converged={r.converged}{mc_text}" + _failed(r.failed, "mesh states", "the MFPT is a lower bound")
          + (f"; rows in {r.store}" if r.store else "") + _write(args, params, ctrl, "mfpt", data))
    return A.EXIT_OK


def cmd_gsn(args) -> int:
    from semifoot_gen.analysis.gait import find_gait
    from semifoot_gen.analysis.gsn import gait_sensitivity_norm
    from semifoot_gen.errors import CapabilityError, InputError, WalkingError

    params, ctrl = _inputs(args)
    gait = find_gait(params, ctrl)
    if not gait.converged:
        print(f"gsn: no gait ({gait.reason or gait.status})")
        return A.EXIT_FAILED
    try:
        g = gait_sensitivity_norm(params, ctrl, gait, args.disturbance, tuple(args.indicator or ("step_time",)))
    except (InputError, CapabilityError) as exc:
        raise CLIError(str(exc)) from None
    except WalkingError as exc:
        print(f"gsn: {exc}")
        return A.EXIT_FAILED
    data = {"gsn": g.gsn, "disturbance": g.disturbance, "indicators": list(g.indicators),
            "response": g.response.tolist()}
    print(f"gsn ({args.disturbance}; {', '.join(g.indicators)}): {g.gsn:.8g}" + _write(args, params, ctrl, "gsn", data))
    return A.EXIT_OK


def cmd_basin(args) -> int:
    from semifoot_gen.analysis.basin import basin
    from semifoot_gen.analysis.gait import find_gait
    from semifoot_gen.errors import InputError

    params, ctrl = _inputs(args)
    how = _how(args)
    gait = find_gait(params, ctrl)
    if not gait.converged:
        print(f"basin: no gait ({gait.reason or gait.status})")
        return A.EXIT_FAILED
    plane = tuple(int(v) if v.strip().isdigit() else v.strip() for v in args.plane.split(","))
    try:
        b = basin(params, ctrl, gait, plane=plane, grid=(args.grid, args.grid), max_steps=args.max_steps, **how)
    except InputError as exc:
        raise CLIError(str(exc)) from None
    data = {"plane": list(b.plane), "axes": [a.tolist() for a in b.axes], "outcome": b.outcome.tolist(),
            "steps": b.steps.tolist(), "area": b.area, "disc_radius": b.disc_radius,
            "fixed_point": b.fixed_point.tolist(), "status": b.status.tolist(), "failed": b.failed, "store": b.store}
    fig = ""
    if args.out is not None:
        fig = f"; figure {b.plot(args.out.with_suffix('.png'))}"
    print(f"basin ({', '.join(b.plane)}): area {b.area:.6g}, inscribed disc {b.disc_radius:.4g} (scaled)"
          + _failed(b.failed, "cells", "counted outside the basin") + (f"; cells in {b.store}" if b.store else "")
          + _write(args, params, ctrl, "basin", data) + fig)
    return A.EXIT_OK


def _failed(n: int, what: str, consequence: str) -> str:
    return f"; {n} {what} failed ({consequence}; their status says why)" if n else ""


def register(sub) -> None:
    """Add `mfpt`, `gsn` and `basin` to the `semifoot` subparsers ``sub``."""
    fmt = argparse.RawDescriptionHelpFormatter
    p = sub.add_parser("mfpt", help="mean first-passage time (steps before a fall) on stochastic terrain",
                       description="Markov chain of the step map on stochastic ground (one normal disturbance per "
                       "step): the expected number of steps completed before the fall, from the gait's fixed point "
                       "and from the quasi-stationary distribution, with a mesh convergence study.", formatter_class=fmt)
    _common(p)
    p.add_argument("--terrain", choices=("slope", "height"), default="slope", help="default slope")
    p.add_argument("--sigma", type=float, required=True, help="disturbance std [rad for slope, m for height]")
    p.add_argument("--mean", type=float, default=None, help="disturbance mean (default: the slope gamma, or 0 m)")
    p.add_argument("--mesh", type=int, default=None, help="cells per axis of the finest mesh (a study at n/4, n/2, n)")
    p.add_argument("--nodes", type=int, default=None, help="quadrature nodes of the disturbance")
    p.add_argument("--monte-carlo", type=int, default=0, metavar="RUNS", help="also a Monte Carlo of RUNS walks")
    p.add_argument("--seed", type=int, default=0, help="Monte Carlo seed; default 0")
    _engine(p, "transition rows (mesh states)")
    p.set_defaults(func=cmd_mfpt)
    p = sub.add_parser("gsn", help="gait sensitivity norm (Hobbelen and Wisse 2007) of the period-1 gait",
                       description="H2 norm of the gait indicators' response to one unit ground disturbance, from the "
                       "exact variational step map.", formatter_class=fmt)
    _common(p)
    p.add_argument("--disturbance", choices=("slope", "height", "push"), default="height", help="default height")
    p.add_argument("--indicator", choices=("step_time", "step_length", "speed"), action="append",
                   help="repeatable; default step_time")
    p.set_defaults(func=cmd_gsn)
    p = sub.add_parser("basin", help="basin of attraction of the period-1 gait on a slice of the section",
                       description="Cell mapping on a 2-D slice of the Poincare section through the fixed point: "
                       "each cell walks until it falls, reaches the gait or runs out of steps.", formatter_class=fmt)
    _common(p)
    p.add_argument("--plane", default="0,1", help="two section coordinates (names or indices), default 0,1")
    p.add_argument("--grid", type=int, default=41, help="cells per axis; default 41")
    p.add_argument("--max-steps", type=int, default=200, help="steps per cell; default 200")
    _engine(p, "cells")
    p.set_defaults(func=cmd_basin)

"""The ``semifoot`` command line (console script, pyproject.toml: semifoot_gen.cli:main).

    semifoot [--debug] derive [--check]        re-derive generated/ (same as `make derive`)
    semifoot sweep  [-p NAME=VALUE ...] [--params FILE.toml] [--R A:B:N] [--alpha A:B:N] -o out.npz|out.csv
    semifoot gait   [--controller uvpdw|passive] [--phi RAD] [-p ...] -o gait.npz
    semifoot gait-map [--R A:B:N] [--phi A:B:N] -o map.npz
    semifoot figures --out DIR
    semifoot claims  --out DIR
    semifoot paper   --out DIR                  everything above into DIR (`make run`)

Every input is checked before any work, all problems at once, in one line on
stderr.  Exit codes (cli_args.EXIT_CODES): 0 success, 1 no gait / a claim
computation failed, 2 bad input, 3 a bug (traceback with --debug), 130
interrupted.  Files are written atomically with their provenance (outputs.py).
Parsing helpers live in cli_args.py, the parser in cli_parser.py.
"""

from __future__ import annotations

import inspect
import subprocess
import sys
import time
import traceback
from pathlib import Path

import numpy as np

from semifoot_gen.cli import args as A
from semifoot_gen.cli import parser as cli_parser
from semifoot_gen.cli.args import CLIError, build_params, parse_range, read_toml  # noqa: F401  (public names)
from semifoot_gen.errors import InputError, KernelManifestError, OutputError, ParameterError, WalkingError

PROG = A.PROG
SWEEP_BYTES_PER_POINT = 64  # sigma1, sigma2, the CSV's R/alpha columns, the NPZ writer's copies [bytes]
MAP_BYTES_PER_POINT = 4096  # a Gait per point while the map runs, then ~20 arrays [bytes]


def _gather(problems: list, fn, *args, **kw):
    """``fn(*args, **kw)``, or None with its CLIError/ParameterError/InputError message appended to ``problems``."""
    try:
        return fn(*args, **kw)
    except (CLIError, ParameterError, InputError) as exc:
        problems.append(str(exc))
        return None


def _keyword_defaults(func) -> dict:
    """The keyword defaults of ``func`` (its tolerances and limits), as recorded in the files."""
    return {n: p.default for n, p in inspect.signature(func).parameters.items()
            if p.default is not inspect.Parameter.empty and isinstance(p.default, (int, float, str, bool, type(None)))}


def _R_max(params) -> float:
    """The largest foot radius the parameters' model allows [m] (the default sweep grid ends there)."""
    from semifoot_gen.models.registry import model_of

    model = model_of(params)
    if model.R_max is None:
        raise CLIError(f"the {model.name} model has no foot radius R to sweep; sweep its parameters with --axis NAME=RANGE")
    return float(model.R_max(params))


# ------------------------------------------------------------------ subcommands
def source_root() -> Path | None:
    """The source checkout holding derive/ (None for an installed wheel)."""
    import semifoot_gen

    root = Path(semifoot_gen.__file__).resolve().parent.parent.parent
    return root if (root / "derive" / "__main__.py").is_file() else None


def cmd_derive(args) -> int:
    root = source_root()
    if root is None:
        raise CLIError(
            "derive/ is not available: `semifoot derive` needs the source checkout "
            "(git clone, then `pip install -e .[derive]`); an installed wheel ships only the generated kernels"
        )
    A.fail_if(A.output_dir_problems(args.out) if args.out is not None else [])
    cmd = [sys.executable, "-m", "derive"]
    if args.check:
        cmd.append("--check")
    if args.out is not None:
        cmd += ["--out", str(Path(args.out).resolve())]
    return subprocess.call(cmd, cwd=root)


def sweep_data(params, R, alpha, progress=True) -> dict:
    """sigma1, sigma2 [kg m^2] of N on R [m] x alpha [rad] (rows R), in chunks of R (progress bar, Ctrl-C)."""
    from tqdm import tqdm

    from semifoot_gen.impact import sv_sweep

    R = np.asarray(R, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    s1 = np.empty((R.size, alpha.size))
    s2 = np.empty_like(s1)
    chunk = max(1, 200_000 // max(alpha.size, 1))
    starts = range(0, R.size, chunk)
    try:
        for i in tqdm(starts, desc="sv sweep", unit="chunk", disable=None if progress else True, leave=False):
            s1[i : i + chunk], s2[i : i + chunk] = sv_sweep(params, R[i : i + chunk], alpha)
    except FloatingPointError as exc:  # finite parameters whose N overflows (say I = 1e154): bad input, not a bug
        raise InputError(f"{exc} (the parameters overflow double precision)") from None
    return {"R": R, "alpha": alpha, "sigma1": s1, "sigma2": s2}


def _sweep_inputs(args):
    """(params, R, alpha) of `semifoot sweep`, every problem reported at once."""
    from semifoot_gen import _checks

    problems = A.output_file_problems(args.out, (".npz", ".csv"))
    R = _gather(problems, parse_range, args.R, "R") if args.R is not None else None
    alpha = _gather(problems, parse_range, args.alpha, "alpha")
    notes = []
    params = _gather(problems, build_params, args.model, args.params, args.sets, fixed=("R",),
                     swept={"R": R} if R is not None else None, notes=notes)
    if R is None and args.R is None and params is not None:
        R = np.linspace(0.0, _R_max(params), 101)
    if alpha is not None:
        _gather(problems, _checks.angles, alpha, "--alpha", 0.0, np.pi / 2)
    if R is not None and alpha is not None:
        problems += A.grid_memory_problems(R.size * alpha.size, SWEEP_BYTES_PER_POINT, "the --R x --alpha grid")
    A.fail_if(problems)
    for text in notes:
        A.note(text)
    return params, R, alpha


def cmd_sweep(args) -> int:
    from semifoot_gen.reporting import outputs

    if args.axis:
        from semifoot_gen.cli.shape import cmd_shape_sweep

        return cmd_shape_sweep(args)
    params, R, alpha = _sweep_inputs(args)
    data = sweep_data(params, R, alpha, progress=not args.quiet)
    meta = outputs.provenance(params, kind="sv_sweep", grid={"R": R, "alpha": alpha},
                              note="sigma1 >= sigma2: eigenvalues of N (eq. 20, 29) [kg m^2]; rows R [m], columns alpha [rad]")
    if args.out.suffix.lower() == ".csv":
        RR, AA = np.meshgrid(R, alpha, indexing="ij")
        path = outputs.save_csv(args.out, {"R": RR, "alpha": AA, "sigma1": data["sigma1"], "sigma2": data["sigma2"]}, meta)
    else:
        path = outputs.save_npz(args.out, data, meta)
    s1 = data["sigma1"]
    if not args.quiet:
        print(f"sweep: {R.size} x {alpha.size} grid, sigma1 in [{s1.min():.6g}, {s1.max():.6g}] kg m^2, "
              f"max |sigma2| {np.abs(data['sigma2']).max():.6g}; wrote {path}")
    return A.EXIT_OK


def _gait_inputs(args):
    """(params, controller) of `semifoot gait`, every problem reported at once."""
    from semifoot_gen.controllers import UVPDW, Passive

    problems = A.output_file_problems(args.out, (".npz",)) if args.out is not None else []
    params = _gather(problems, build_params, args.model, args.params, args.sets)
    if _controller_name(args) == "passive":
        ctrl = Passive()
        if args.phi is not None:
            problems.append(f"--phi {args.phi} has no meaning for --controller passive (passive walking is driven by "
                            "the slope: give -p gamma=RAD); drop --phi or use --controller uvpdw")
    else:
        ctrl = _gather(problems, UVPDW, phi=0.015 if args.phi is None else args.phi)
    if params is not None and ctrl is not None:
        _gather(problems, ctrl.check, params)
    A.fail_if(problems)
    return params, ctrl


def _controller_name(args) -> str:
    """--controller, or the model's default: UVPDW where it has a hip to drive, else passive."""
    from semifoot_gen.models.registry import model_named

    if args.controller is not None:
        return args.controller
    return "uvpdw" if "uvpdw" in model_named(args.model).controllers else "passive"


def gait_record(gait) -> dict:
    """The Gait fields as plain arrays/floats."""
    rec = {}
    for name in ("state", "period", "step_length", "speed", "alpha", "energy_loss", "multipliers", "residual", "converged"):
        rec[name] = np.asarray(getattr(gait, name))
    rec["status"] = np.array(str(getattr(gait, "status", "")))
    return rec


def cmd_gait(args) -> int:
    from semifoot_gen.reporting import outputs
    from semifoot_gen.analysis.gait import find_gait

    params, ctrl = _gait_inputs(args)
    gait = find_gait(params, ctrl)
    rec = gait_record(gait)
    if args.out is not None:
        meta = outputs.provenance(params, kind="gait", controller=repr(ctrl), options={"find_gait": _keyword_defaults(find_gait)})
        outputs.save_npz(args.out, {k: (v.real if np.iscomplexobj(v) else v) for k, v in rec.items()}
                         | {"multipliers_imag": np.imag(rec["multipliers"])}, meta)
    mult = np.abs(np.asarray(gait.multipliers)) if gait.converged else np.array([np.nan])
    max_mult = float(np.max(mult)) if np.all(np.isfinite(mult)) and mult.size else float("nan")
    print(
        f"gait ({repr(ctrl)}, {_foot(params)}): converged={bool(gait.converged)} status={gait.status} "
        f"period={float(gait.period):.6g} s step={float(gait.step_length):.6g} m speed={float(gait.speed):.6g} m/s "
        f"alpha={float(gait.alpha):.6g} rad |dE_hs|={float(gait.energy_loss):.6g} J "
        f"max|multiplier|={max_mult:.6g} residual={float(gait.residual):.3g}"
        + (f"; wrote {args.out}" if args.out is not None else "")
    )
    return A.EXIT_OK if gait.converged else A.EXIT_FAILED


def _foot(params) -> str:
    from semifoot_gen.models.registry import model_of

    m = model_of(params)
    return "no foot size" if m.foot_field is None else f"{m.foot_field}={m.foot_size(params)} m"


def gait_map_data(params, R, phi, progress=True, controller=None) -> dict:
    """Gaits on R [m] x phi [rad] (rows R, gaitmap.gait_map; phi the slopes gamma for Passive) as the arrays of GaitMap.

    ``seconds`` (wall time) is written as NaN so that the file is deterministic
    and still loads with ``GaitMap.load``.
    """
    from semifoot_gen.analysis.gaitmap import gait_map

    arrays = gait_map(params, R, phi, controller, progress=progress).as_arrays()
    arrays["seconds"] = np.nan
    return {k: np.asarray(v) for k, v in arrays.items()}


def _gait_map_inputs(args):
    from semifoot_gen.controllers import UVPDW, Passive

    problems = A.output_file_problems(args.out, (".npz",))
    R = _gather(problems, parse_range, args.R, "R") if args.R is not None else None
    phi = _gather(problems, parse_range, args.phi, "phi")
    notes = []
    params = _gather(problems, build_params, args.model, args.params, args.sets, fixed=("R",),
                     swept={"R": R} if R is not None else None, notes=notes)
    if R is None and args.R is None and params is not None:
        R = np.linspace(0.0, 0.9 * _R_max(params), 10)
    passive = _controller_name(args) == "passive"
    if phi is not None:
        for ph in dict.fromkeys((float(phi.min()), float(phi.max()))):
            if passive and params is not None:  # the slopes of a passive map
                _gather(problems, lambda v: params.replace(gamma=v), ph)
            elif not passive:
                _gather(problems, lambda v: UVPDW(phi=v), ph)
    if params is not None and not passive:
        _gather(problems, UVPDW(phi=0.015).check, params)  # UVPDW maps need level ground
    if R is not None and phi is not None:
        problems += A.grid_memory_problems(R.size * phi.size, MAP_BYTES_PER_POINT, "the --R x --phi map")
    A.fail_if([f"--phi: {p}" if p.startswith("invalid UVPDW") else p for p in problems])
    for text in notes:
        A.note(text)
    return params, R, phi, (Passive() if passive else None)


def cmd_gait_map(args) -> int:
    from semifoot_gen.reporting import outputs
    from semifoot_gen.analysis import gaitmap
    from semifoot_gen.analysis.gait import find_gait

    params, R, phi, ctrl = _gait_map_inputs(args)
    data = gait_map_data(params, R, phi, progress=not args.quiet, controller=ctrl)
    options = {"find_gait": {**_keyword_defaults(find_gait), **getattr(gaitmap, "MAP_FIND_DEFAULTS", {})},
               "gait_map": _keyword_defaults(gaitmap.gait_map)}
    outputs.save_npz(args.out, data, outputs.provenance(params, kind="gait_map", grid={"R": R, "phi": phi}, options=options,
                                                        controller="UVPDW" if ctrl is None else repr(ctrl),
                                                        note="rows R [m], columns phi [rad] (gamma when passive); seconds: NaN"))
    if not args.quiet:
        print(f"gait-map: {R.size} x {phi.size} (R x phi): {int(data['exists'].sum())} gaits, "
              f"{int(data['stable'].sum())} stable; wrote {args.out}")
    return A.EXIT_OK


def cmd_warm(args) -> int:
    from semifoot_gen import warm

    if args.processes is not None and args.processes < 1:
        raise CLIError(f"--processes must be >= 1; got {args.processes}")
    t0 = time.perf_counter()
    times = warm.warm(args.model, args.processes)
    parts = ", ".join(f"{k} {v:.1f} s" for k, v in sorted(times.items()))
    print(f"warm: compiled {parts}; {time.perf_counter() - t0:.1f} s in all")
    return A.EXIT_OK


def cmd_figures(args) -> int:
    from semifoot_gen.reporting import figures

    A.fail_if(A.output_dir_problems(args.out))
    for p in figures.all_figures(args.out, quick=args.quick, progress=not args.quiet):
        print(p)
    return A.EXIT_OK


def _workers(args):
    """-j/--workers, checked (None: one per core)."""
    if args.workers is not None and args.workers < 1:
        raise CLIError(f"--workers {args.workers} must be >= 1")
    return args.workers


def cmd_claims(args) -> int:
    from semifoot_gen.reporting import claims

    A.fail_if(A.output_dir_problems(args.out))
    report = claims.run_all(quick=args.quick, progress=not args.quiet, workers=_workers(args))
    paths = claims.write_report(report, args.out)
    print(claims.summary_line(report) + "; wrote " + ", ".join(str(p) for p in paths))
    return A.EXIT_OK if all(c["verdict"] != "error" for c in report["claims"]) else A.EXIT_FAILED


def cmd_paper(args) -> int:
    from semifoot_gen.reporting import paper

    A.fail_if(A.output_dir_problems(args.out))
    t0 = time.perf_counter()
    index = paper.reproduce(args.out, quick=args.quick, progress=not args.quiet, workers=_workers(args))
    print(f"paper: wrote {index} in {time.perf_counter() - t0:.1f} s")
    return A.EXIT_OK


# ------------------------------------------------------------------ errors and main
def _one_line(exc: BaseException) -> str:
    """The message of a user error on one line (files: "cannot write X" / "cannot read X" / "X: reason")."""
    if isinstance(exc, OutputError):
        text = exc.strerror or str(exc)
    elif isinstance(exc, OSError) and exc.filename is not None:
        text = f"{exc.filename}: {exc.strerror or exc}"
    else:
        text = str(exc)
    return A.one_line(text) or type(exc).__name__


USER_ERRORS = (CLIError, ParameterError, InputError, KernelManifestError, OSError)


def _options(args) -> dict:
    """The command's options, as recorded in every file it writes."""
    skip = {"func", "command", "sets", "params", "out", "debug"}
    return {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items() if k not in skip}


def _report(prefix: str, exc: BaseException, debug: bool, argv: list) -> int:
    """Print one line for ``exc`` (the traceback too under --debug); return the exit code."""
    if debug:
        traceback.print_exception(exc, file=sys.stderr)
    if isinstance(exc, KeyboardInterrupt):
        print(f"{prefix}: interrupted (no partial output written)", file=sys.stderr)
        if not debug:
            # an object cut off mid-construction (e.g. numpy's ZipFile) would print "Exception ignored"
            # with a traceback from its finaliser at exit; the temporary file is already removed
            sys.unraisablehook = lambda unraisable: None
        return A.EXIT_INTERRUPTED
    if isinstance(exc, USER_ERRORS):
        print(f"{prefix}: error: {_one_line(exc)}", file=sys.stderr)
        return A.EXIT_INPUT
    if isinstance(exc, MemoryError):
        print(f"{prefix}: error: out of memory ({_one_line(exc)}); use a smaller grid", file=sys.stderr)
        return A.EXIT_INPUT
    if isinstance(exc, WalkingError):
        print(f"{prefix}: failed: {_one_line(exc)}", file=sys.stderr)
        return A.EXIT_FAILED
    text = _one_line(exc)
    text = text if len(text) <= 300 else text[:300] + " ..."
    print(f"{prefix}: internal error, this is a bug in semifoot_gen: {type(exc).__name__}: {text} -- please report it "
          f"with the output of `{PROG} --debug {' '.join(a for a in argv if a != '--debug') or 'COMMAND ...'}`", file=sys.stderr)
    return A.EXIT_BUG


def build_parser():
    """The ``semifoot`` argparse parser (cli_parser.py), wired to the cmd_* functions here."""
    return cli_parser.build_parser({"derive": cmd_derive, "warm": cmd_warm, "sweep": cmd_sweep, "gait": cmd_gait, "gait_map": cmd_gait_map,
                                    "figures": cmd_figures, "claims": cmd_claims, "paper": cmd_paper})


def main(argv=None) -> int:
    """Entry point; returns the exit code (0 ok, 1 no gait / a claim failed, 2 bad input, 3 a bug, 130 interrupted).

    argparse's own errors and --help raise SystemExit (2 and 0).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    debug, prefix = "--debug" in argv, PROG
    try:
        args = build_parser().parse_args(argv)
        debug, prefix = args.debug, f"{PROG} {args.command}"
        from semifoot_gen.reporting import outputs

        with outputs.recording([PROG, *argv], _options(args)):
            return int(args.func(args) or 0)
    except SystemExit:
        raise
    except BaseException as exc:  # noqa: BLE001  (classified and reported in one line)
        return _report(prefix, exc, debug, argv)


if __name__ == "__main__":
    sys.exit(main())

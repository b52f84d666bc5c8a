"""`semifoot sweep`, `gait`, `gait-map`: the compute commands and the data they write."""

from __future__ import annotations

import numpy as np

from semifoot_gen.cli import args as A
from semifoot_gen.cli import plots
from semifoot_gen.cli.args import build_params, parse_range
from semifoot_gen.errors import InputError
from semifoot_gen.cli.common import MAP_BYTES_PER_POINT, SWEEP_BYTES_PER_POINT
from semifoot_gen.cli.common import R_max as _R_max
from semifoot_gen.cli.common import gather as _gather
from semifoot_gen.cli.common import keyword_defaults as _keyword_defaults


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
    plots.check(args)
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
    plots.sweep(args, data, "R", "alpha")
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


def default_controller(model_name: str) -> str:
    """The model's default controller: UVPDW where it has a hip to drive, else passive (an unknown model: UVPDW,
    so that --model's own error names the problem)."""
    from semifoot_gen.models.registry import model_named

    try:
        return model_named(model_name).default_controller
    except ValueError:
        return "uvpdw"


def _controller_name(args) -> str:
    """--controller, or the model's default."""
    return args.controller if args.controller is not None else default_controller(args.model)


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

    plots.check(args)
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
    plots.gait(args, params, ctrl, gait)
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

    plots.check(args)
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
    plots.gait_map(args, data, ctrl is not None)
    return A.EXIT_OK

"""The ``semifoot`` command line (console script, pyproject.toml: semifoot_gen.cli:main).

    semifoot derive [--check]                  re-derive generated/ (same as `make derive`)
    semifoot sweep  [-p NAME=VALUE ...] [--params FILE.toml] [--R A:B:N] [--alpha A:B:N] -o out.npz|out.csv
    semifoot gait   [--controller uvpdw|passive] [--phi RAD] [-p ...] -o gait.npz
    semifoot gait-map [--R A:B:N] [--phi A:B:N] -o map.npz
    semifoot figures --out DIR
    semifoot claims  --out DIR
    semifoot paper   --out DIR                  everything above into DIR (`make run`)

Bad input (an unknown parameter, R > l, an unreadable or unparsable TOML
file, a malformed range) gives a one-line error on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from semifoot_gen.errors import InputError, KernelManifestError, ParameterError, WalkingError

PROG = "semifoot"

UNITS = """\
units: lengths m, masses kg, angles rad (from the vertical), g m/s^2, leg inertia
I kg m^2, time s, speed m/s, energy J, singular values of N kg m^2.

compass parameters (Table I defaults): m_H=10 kg (hip mass), m=5 kg (each leg's
mass), l=1 m (leg length), a=0.5 m (leg mass from the leg's lower end; b=l-a),
R=0 m (foot radius, 0 <= R <= l), g=9.81 m/s^2, gamma=0 rad (slope, downhill
towards +X), I=0 kg m^2.  Give them as -p NAME=VALUE (repeatable) or in a TOML
file (--params FILE): top-level keys or a [params] table, e.g.
    [params]
    m_H = 10.0
    R = 0.3
Flags override the file.  Ranges are START:STOP:NUM (inclusive, NUM points) or
a comma list: --R 0:1:101, --alpha 0,0.1,0.2.
"""


class CLIError(Exception):
    """A bad command line or input file: printed as one line, exit code 2."""


# ------------------------------------------------------------------ parameters
def _param_classes() -> dict:
    from semifoot_gen.params import CompassParams

    classes = {"compass": CompassParams}
    try:
        from semifoot_gen import KneedParams  # issue 4
    except ImportError:
        pass
    else:
        classes["kneed"] = KneedParams
    return classes


def _parse_value(text: str, name: str):
    try:
        return float(text)
    except ValueError:
        raise CLIError(f"parameter {name}={text!r} is not a number") from None


def read_toml(path) -> dict:
    """The parsed TOML file (OSError / TOMLDecodeError propagate to main)."""
    with open(path, "rb") as f:
        try:
            return tomllib.load(f)
        except UnicodeDecodeError:
            raise CLIError(f"{path} is not a UTF-8 text (TOML) file") from None


def build_params(model: str, toml_path=None, sets=(), fixed=()):
    """Parameter dataclass of ``model`` from a TOML file and NAME=VALUE overrides.

    ``fixed`` names parameters the subcommand sets itself (e.g. R in a sweep);
    giving them is not an error but they are ignored with a note.
    """
    classes = _param_classes()
    if model not in classes:
        avail = ", ".join(sorted(classes))
        raise CLIError(f"unknown model {model!r} (available in this install: {avail})")
    cls = classes[model]
    known = [f.name for f in dataclasses.fields(cls)]
    values: dict = {}
    if toml_path is not None:
        doc = read_toml(toml_path)
        table = doc.get("params", doc) if isinstance(doc.get("params"), dict) else doc
        for k, v in table.items():
            if isinstance(v, dict):
                raise CLIError(f"{toml_path}: unexpected table [{k}]; parameters go at top level or in [params]")
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise CLIError(f"{toml_path}: parameter {k} = {v!r} is not a number")
            values[k] = float(v)
    for item in sets:
        name, eq, val = item.partition("=")
        if not eq:
            raise CLIError(f"-p expects NAME=VALUE, got {item!r}")
        values[name.strip()] = _parse_value(val.strip(), name.strip())
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise CLIError(f"unknown parameter {', '.join(unknown)} for the {model} model (known: {', '.join(known)})")
    for name in fixed:
        if name in values:
            print(f"{PROG}: note: parameter {name}={values.pop(name)} ignored ({name} is swept; give --{name} RANGE)", file=sys.stderr)
    return cls(**values)  # ParameterError lists every problem


def parse_range(text: str, name: str) -> np.ndarray:
    """START:STOP:NUM (inclusive) or a comma list, as a float array."""
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            lo, hi, num = float(parts[0]), float(parts[1]), int(parts[2])
            if num < 1:
                raise ValueError
            arr = np.linspace(lo, hi, num)
        else:
            arr = np.array([float(t) for t in text.split(",") if t.strip()])
            if arr.size == 0:
                raise ValueError
    except ValueError:
        raise CLIError(f"--{name} {text!r}: expected START:STOP:NUM (NUM >= 1) or a comma list of numbers") from None
    if not np.all(np.isfinite(arr)):
        raise CLIError(f"--{name} {text!r}: values must be finite")
    return arr


def _add_param_args(ap, with_model=True):
    if with_model:
        ap.add_argument("--model", default="compass", help="compass (Fig. 1) or kneed (Fig. 2, issue 4); default compass")
    ap.add_argument("--params", metavar="FILE.toml", type=Path, help="parameters from a TOML file (see units below)")
    ap.add_argument(
        "-p", "--set", metavar="NAME=VALUE", action="append", default=[], dest="sets",
        help="set one parameter, e.g. -p m_H=10 -p R=0.3 (repeatable; overrides the file)",
    )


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
    cmd = [sys.executable, "-m", "derive"]
    if args.check:
        cmd.append("--check")
    if args.out is not None:
        cmd += ["--out", str(Path(args.out).resolve())]
    return subprocess.call(cmd, cwd=root)


def sweep_data(params, R, alpha, progress=True) -> dict:
    """sigma1, sigma2 of N on R x alpha (rows R), computed in chunks of R for the progress bar."""
    from tqdm import tqdm

    from semifoot_gen.impact import sv_sweep

    R = np.asarray(R, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    s1 = np.empty((R.size, alpha.size))
    s2 = np.empty_like(s1)
    chunk = max(1, 200_000 // max(alpha.size, 1))
    starts = range(0, R.size, chunk)
    for i in tqdm(starts, desc="sv sweep", unit="chunk", disable=None if progress else True, leave=False):
        s1[i : i + chunk], s2[i : i + chunk] = sv_sweep(params, R[i : i + chunk], alpha)
    return {"R": R, "alpha": alpha, "sigma1": s1, "sigma2": s2}


def provenance(params, **extra) -> dict:
    from semifoot_gen.outputs import params_record, toolchain

    return {"params": params_record(params), "toolchain": toolchain(), **extra}


def _write_table(out: Path, arrays: dict, long_columns: dict, meta: dict) -> Path:
    from semifoot_gen import outputs

    suffix = out.suffix.lower()
    if suffix == ".npz":
        return outputs.save_npz(out, arrays, meta)
    if suffix == ".csv":
        return outputs.save_csv(out, long_columns, meta)
    raise CLIError(f"output {out}: use a .npz or .csv file name")


def cmd_sweep(args) -> int:
    params = build_params(args.model, args.params, args.sets, fixed=("R",))
    R = parse_range(args.R, "R") if args.R else np.linspace(0.0, params.l, 101)
    alpha = parse_range(args.alpha, "alpha")
    if args.out.suffix.lower() not in (".npz", ".csv"):
        raise CLIError(f"output {args.out}: use a .npz or .csv file name")
    data = sweep_data(params, R, alpha, progress=not args.quiet)
    meta = provenance(params, kind="sv_sweep", grid={"R": R, "alpha": alpha},
                      note="sigma1 >= sigma2: eigenvalues of N (eq. 20, 29) [kg m^2]; rows R [m], columns alpha [rad]")
    RR, AA = np.meshgrid(data["R"], data["alpha"], indexing="ij")
    path = _write_table(args.out, data, {"R": RR, "alpha": AA, "sigma1": data["sigma1"], "sigma2": data["sigma2"]}, meta)
    s1 = data["sigma1"]
    if not args.quiet:
        print(
            f"sweep: {R.size} x {alpha.size} grid, sigma1 in [{s1.min():.6g}, {s1.max():.6g}] kg m^2, "
            f"max |sigma2| {np.abs(data['sigma2']).max():.6g}; wrote {path}"
        )
    return 0


def _controller(args):
    from semifoot_gen.controllers import UVPDW, Passive

    if args.controller == "passive":
        return Passive()
    return UVPDW(phi=args.phi)


def gait_record(gait) -> dict:
    """The Gait fields as plain arrays/floats (issue 3's Gait)."""
    rec = {}
    for name in ("state", "period", "step_length", "speed", "alpha", "energy_loss", "multipliers", "residual", "converged"):
        rec[name] = np.asarray(getattr(gait, name))
    rec["status"] = np.array(str(getattr(gait, "status", "")))
    return rec


def cmd_gait(args) -> int:
    from semifoot_gen.gait import find_gait

    params = build_params(args.model, args.params, args.sets)
    ctrl = _controller(args)
    gait = find_gait(params, ctrl)
    rec = gait_record(gait)
    meta = provenance(params, kind="gait", controller=repr(ctrl))
    if args.out is not None:
        if args.out.suffix.lower() != ".npz":
            raise CLIError(f"output {args.out}: gaits are written as .npz")
        from semifoot_gen import outputs

        outputs.save_npz(args.out, {k: (v.real if np.iscomplexobj(v) else v) for k, v in rec.items()}
                         | {"multipliers_imag": np.imag(rec["multipliers"])}, meta)
    mult = np.abs(np.asarray(gait.multipliers)) if gait.converged else np.array([np.nan])
    print(
        f"gait ({repr(ctrl)}, R={params.R} m): converged={bool(gait.converged)} status={gait.status} "
        f"period={float(gait.period):.6g} s step={float(gait.step_length):.6g} m speed={float(gait.speed):.6g} m/s "
        f"alpha={float(gait.alpha):.6g} rad |dE_hs|={float(gait.energy_loss):.6g} J "
        f"max|multiplier|={np.nanmax(mult):.6g} residual={float(gait.residual):.3g}"
        + (f"; wrote {args.out}" if args.out is not None else "")
    )
    return 0 if gait.converged else 1


def gait_map_data(params, R, phi, progress=True) -> dict:
    """UVPDW gaits on R x phi (rows R, in parallel over the cores: gaitmap.gait_map) as plain arrays."""
    from semifoot_gen.gaitmap import gait_map

    arrays = gait_map(params, R, phi, progress=progress).as_arrays()
    arrays.pop("seconds", None)  # wall time: not part of the (deterministic) data
    return {k: np.asarray(v) for k, v in arrays.items()}


def cmd_gait_map(args) -> int:
    params = build_params(args.model, args.params, args.sets, fixed=("R",))
    R = parse_range(args.R, "R")
    phi = parse_range(args.phi, "phi")
    if args.out.suffix.lower() != ".npz":
        raise CLIError(f"output {args.out}: gait maps are written as .npz")
    params.replace(R=float(R.max()))  # R > l: ParameterError before any work
    from semifoot_gen.controllers import UVPDW

    for ph in phi:
        UVPDW(phi=float(ph))  # phi outside (0, pi/4): ParameterError before any work
    data = gait_map_data(params, R, phi, progress=not args.quiet)
    from semifoot_gen import outputs

    outputs.save_npz(args.out, data, provenance(params, kind="gait_map", grid={"R": R, "phi": phi},
                                                note="rows R [m], columns phi [rad]"))
    if not args.quiet:
        print(f"gait-map: {R.size} x {phi.size} (R x phi): {int(data['exists'].sum())} gaits, "
              f"{int(data['stable'].sum())} stable; wrote {args.out}")
    return 0


def cmd_figures(args) -> int:
    from semifoot_gen import figures

    written = figures.all_figures(args.out, quick=args.quick, progress=not args.quiet)
    for p in written:
        print(p)
    return 0


def cmd_claims(args) -> int:
    from semifoot_gen import claims

    report = claims.run_all(quick=args.quick, progress=not args.quiet)
    paths = claims.write_report(report, args.out)
    print(claims.summary_line(report) + "; wrote " + ", ".join(str(p) for p in paths))
    return 0 if all(c["verdict"] != "error" for c in report["claims"]) else 1


def cmd_paper(args) -> int:
    from semifoot_gen import paper

    t0 = time.perf_counter()
    index = paper.reproduce(args.out, quick=args.quick, progress=not args.quiet)
    print(f"paper: wrote {index} in {time.perf_counter() - t0:.1f} s")
    return 0


# ------------------------------------------------------------------ parser
def build_parser() -> argparse.ArgumentParser:
    fmt = argparse.RawDescriptionHelpFormatter
    ap = argparse.ArgumentParser(
        prog=PROG,
        description="Reproduce and audit Asano & Luo, 'The Effect of Semicircular Feet on Energy "
        "Dissipation by Heel-strike in Dynamic Biped Locomotion'.",
        epilog=UNITS, formatter_class=fmt,
    )
    import semifoot_gen

    ap.add_argument("--version", action="version", version=f"semifoot_gen {semifoot_gen.__version__}")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("derive", help="re-derive the numba kernels into generated/ (source checkout only)",
                       description="Runs `python -m derive` in the source checkout (SymPy needed: pip install -e .[derive]).",
                       formatter_class=fmt)
    p.add_argument("--check", action="store_true", help="only compare a fresh derivation with generated/ (exit 1 on a difference)")
    p.add_argument("--out", type=Path, help="write into this folder instead of generated/")
    p.set_defaults(func=cmd_derive)

    p = sub.add_parser("sweep", help="singular values sigma1 >= sigma2 of N (eq. 20) over R x alpha (Fig. 6)",
                       description="sigma1, sigma2 [kg m^2] of the heel-strike matrix N(alpha) of eq. (20) on a grid of foot "
                       "radius R [m] x half inter-leg angle alpha [rad]; Delta E_hs = -1/2 dtheta^T N dtheta.",
                       epilog=UNITS, formatter_class=fmt)
    _add_param_args(p)
    p.add_argument("--R", metavar="RANGE", help="foot radii [m], within [0, l]; default 0:l:101")
    p.add_argument("--alpha", metavar="RANGE", default="0:0.6:61", help="half inter-leg angles [rad], within [0, pi/2); default 0:0.6:61")
    p.add_argument("-o", "--out", type=Path, required=True, help="output file, .npz (arrays) or .csv (long table)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("gait", help="period-1 gait (fixed point of the step map) and its stability",
                       description="Finds the period-1 gait of the walker: UVPDW (eq. 4) on level ground with virtual slope "
                       "phi [rad], or passive walking on the slope gamma [rad] of the parameters.  Exit 1 if not converged.",
                       epilog=UNITS, formatter_class=fmt)
    _add_param_args(p)
    p.add_argument("--controller", choices=("uvpdw", "passive"), default="uvpdw", help="default uvpdw")
    p.add_argument("--phi", type=float, default=0.015, help="virtual slope of UVPDW [rad], default 0.015")
    p.add_argument("-o", "--out", type=Path, help="write the gait to this .npz")
    p.set_defaults(func=cmd_gait)

    p = sub.add_parser("gait-map", help="UVPDW gaits over R x phi: existence, stability, speed, dissipation",
                       description="Map of UVPDW gaits over foot radius R [m] x virtual slope phi [rad]: gait exists, "
                       "max |Floquet multiplier|, speed [m/s], |Delta E_hs| per step [J].", epilog=UNITS, formatter_class=fmt)
    _add_param_args(p)
    p.add_argument("--R", metavar="RANGE", default="0:0.9:10", help="foot radii [m]; default 0:0.9:10")
    p.add_argument("--phi", metavar="RANGE", default="0.005:0.03:6", help="virtual slopes [rad]; default 0.005:0.03:6")
    p.add_argument("-o", "--out", type=Path, required=True, help="output .npz")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_gait_map)

    for name, func, text in (
        ("figures", cmd_figures, "Fig. 6 (a), (b), the compass UVPDW gait figures, Figs. 3 and 4 (PNG and PDF)"),
        ("claims", cmd_claims, "the claims report (claims.md, claims.json): each checkable statement with a computed verdict"),
        ("paper", cmd_paper, "everything: figures, data (.npz), claims report and an index README.md (`make run`)"),
    ):
        p = sub.add_parser(name, help=text, description=text + ".", epilog=UNITS, formatter_class=fmt)
        p.add_argument("--out", type=Path, required=True, help="output folder (created)")
        p.add_argument("--quick", action="store_true", help="coarse grids (seconds; for tests and a first look)")
        p.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
        p.set_defaults(func=func)
    from semifoot_gen import cli_atlas  # issue 10: `semifoot atlas`, `semifoot atlas-plot`

    cli_atlas.register(sub)
    return ap


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    if isinstance(exc, OSError) and exc.filename is not None:
        text = f"cannot read {exc.filename}: {exc.strerror or text}"
    elif isinstance(exc, tomllib.TOMLDecodeError):
        text = f"invalid TOML: {text}"
    return text or type(exc).__name__


def _user_errors() -> tuple:
    return (CLIError, ParameterError, InputError, KernelManifestError, WalkingError, OSError, tomllib.TOMLDecodeError)


def main(argv=None) -> int:
    """Entry point; returns the exit code (0 ok, 1 a check or gait failed, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except _user_errors() as exc:
        print(f"{PROG} {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG} {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

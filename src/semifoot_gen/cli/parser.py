"""The argparse parser of ``semifoot`` (subcommands and their options; see cli/main.py and cli/args.py)."""

from __future__ import annotations

import argparse
from pathlib import Path

from semifoot_gen.cli import plots
from semifoot_gen.cli.args import EXIT_CODES, PROG, UNITS, Parser, add_model_arg


def _add_param_args(ap, models=None):
    add_model_arg(ap, models)
    ap.add_argument("--params", metavar="FILE.toml", type=Path, help="parameters from a TOML file (see units below)")
    ap.add_argument(
        "-p", "--set", metavar="NAME=VALUE", action="append", default=[], dest="sets",
        help="set one parameter, e.g. -p m_H=10 -p R=0.3 (repeatable; overrides the file)",
    )


def _add_compute(sub, fmt, cmds):
    p = sub.add_parser("sweep", help="singular values sigma1 >= sigma2 of N (eq. 20) over R x alpha (Fig. 6)",
                       description="sigma1, sigma2 [kg m^2] of the heel-strike matrix N(alpha) of eq. (20) on a grid of foot "
                       "radius R [m] x half inter-leg angle alpha [rad]; Delta E_hs = -1/2 dtheta^T N dtheta.",
                       epilog=UNITS, formatter_class=fmt)
    from semifoot_gen.models import registry

    _add_param_args(p, registry.with_capability("sv_sweep"))
    p.add_argument("--R", metavar="RANGE", help="foot sizes [m] (the model's foot field: R, or rho0), within the model's range; default 0 to its largest, 101 values")
    p.add_argument("--axis", metavar="NAME=RANGE", action="append", default=[],
                   help="sweep any parameter instead of R, e.g. --axis e=-0.1:0.1:21 (a foot-shape field); one or two (then --alpha is one angle)")
    p.add_argument("--alpha", metavar="RANGE", default="0:0.6:61", help="half inter-leg angles [rad], within [0, pi/2); default 0:0.6:61")
    p.add_argument("-o", "--out", type=Path, required=True, help="output file, .npz (arrays) or .csv (long table)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no summary")
    plots.add(p, "contours of sigma1 and sigma2")
    p.set_defaults(func=cmds["sweep"])

    p = sub.add_parser("gait", help="period-1 gait (fixed point of the step map) and its stability",
                       description="Finds the period-1 gait of the walker: UVPDW (eq. 4) on level ground with virtual slope "
                       "phi [rad], or passive walking on the slope gamma [rad] of the parameters.  Exit 1 if not converged.",
                       epilog=UNITS, formatter_class=fmt)
    _add_param_args(p)
    p.add_argument("--controller", choices=("uvpdw", "passive"), default=None,
                   help="default uvpdw for a model with a hip to drive, else passive")
    p.add_argument("--phi", type=float, default=None,
                   help="virtual slope of UVPDW [rad], in (0, pi/4); default 0.015 (not allowed with --controller passive)")
    p.add_argument("-o", "--out", type=Path, help="write the gait to this .npz")
    plots.add(p, "a stick diagram and the phase portrait of three steps")
    p.set_defaults(func=cmds["gait"])

    p = sub.add_parser("gait-map", help="UVPDW gaits over R x phi: existence, stability, speed, dissipation",
                       description="Map of UVPDW gaits (level ground, gamma = 0) over foot radius R [m] x virtual slope "
                       "phi [rad]: gait exists, max |Floquet multiplier|, speed [m/s], |Delta E_hs| per step [J].",
                       epilog=UNITS, formatter_class=fmt)
    _add_param_args(p)
    p.add_argument("--R", metavar="RANGE", help="foot sizes [m] (the model's foot field); default 10 values from 0 to "
                   "0.9 x the model's largest (0:0.9:10 for a leg of 1 m)")
    p.add_argument("--controller", choices=("uvpdw", "passive"), default=None,
                   help="default uvpdw for a model with a hip to drive, else passive (then --phi gives the slopes gamma)")
    p.add_argument("--phi", metavar="RANGE", default="0.005:0.03:6",
                   help="virtual slopes [rad], in (0, pi/4), or the slopes gamma [rad] with --controller passive; "
                   "default 0.005:0.03:6")
    p.add_argument("-o", "--out", type=Path, required=True, help="output .npz")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    plots.add(p, "the stability map")
    p.set_defaults(func=cmds["gait_map"])


def build_parser(cmds: dict) -> argparse.ArgumentParser:
    """The parser; each subcommand sets ``func`` to ``cmds[name]`` (names: derive, warm, sweep, gait, gait_map, figures, claims, paper)."""
    fmt = argparse.RawDescriptionHelpFormatter
    ap = Parser(
        prog=PROG,
        description="Reproduce and audit Asano & Luo, 'The Effect of Semicircular Feet on Energy "
        "Dissipation by Heel-strike in Dynamic Biped Locomotion'.",
        epilog=UNITS, formatter_class=fmt,
    )
    import semifoot_gen

    ap.add_argument("--version", action="version", version=f"semifoot_gen {semifoot_gen.__version__}")
    ap.add_argument("--debug", action="store_true", help="print the traceback of any error (give it before COMMAND)")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("derive", help="re-derive the numba kernels into generated/ (source checkout only)",
                       description="Runs `python -m derive` in the source checkout (SymPy needed: pip install -e .[derive]).",
                       epilog=EXIT_CODES, formatter_class=fmt)
    p.add_argument("--check", action="store_true", help="only compare a fresh derivation with generated/ (exit 1 on a difference)")
    p.add_argument("--out", type=Path, help="write into this folder instead of generated/")
    p.set_defaults(func=cmds["derive"])
    p = sub.add_parser("warm", help="compile the engine and the models into numba's cache ahead of first use, on every core",
                       description="Fills numba's on-disk cache (after an install, a numba upgrade or `make derive`) so "
                       "that the first gait of a session does not wait for compilation.", epilog=EXIT_CODES,
                       formatter_class=fmt)
    p.add_argument("--model", action="append", metavar="NAME", help="only this model (repeatable; default: every registered one)")
    p.add_argument("-j", "--processes", type=int, metavar="N", help="worker processes (default: one per core)")
    p.set_defaults(func=cmds["warm"])
    _add_compute(sub, fmt, cmds)
    for name, text in (
        ("figures", "Fig. 6 (a), (b), the compass UVPDW gait figures, Figs. 3 and 4 (PNG and PDF)"),
        ("claims", "the claims report (claims.md, claims.json): each checkable statement with a computed verdict"),
        ("paper", "everything: figures, data (.npz), claims report and an index README.md (`make run`)"),
    ):
        p = sub.add_parser(name, help=text, description=text + ".", epilog=UNITS, formatter_class=fmt)
        p.add_argument("--out", type=Path, required=True, help="output folder (created)")
        p.add_argument("--quick", action="store_true", help="coarse grids (seconds; for tests and a first look)")
        p.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
        if name != "figures":
            p.add_argument("-j", "--workers", type=int, default=None,
                           help="worker processes for the independent claims and figures (default: one per core)")
        p.set_defaults(func=cmds[name])
    from semifoot_gen.cli import animate, atlas, bifurcation, orbit, robust, shape  # commands with their own parsers

    for command in (atlas, shape, bifurcation, orbit, robust, animate):
        command.register(sub)
    return ap

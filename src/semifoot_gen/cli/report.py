"""`semifoot figures`, `claims`, `paper`: the paper reproduced (reporting/).

Each locks its output folder for one writer (_locks.py) and, when done, writes the folder's completion
record ``SHA256SUMS`` (reporting/checksums.py) last.
"""

from __future__ import annotations

import time

from semifoot_gen._locks import output_folder
from semifoot_gen.cli import args as A
from semifoot_gen.cli.args import CLIError
from semifoot_gen.reporting import outputs


def cmd_figures(args) -> int:
    from semifoot_gen.reporting import figures

    A.fail_if(A.output_dir_problems(args.out))
    with output_folder(args.out):
        for p in figures.all_figures(args.out, quick=args.quick, progress=not args.quiet):
            print(p)
        outputs.write_record(args.out)
    return A.EXIT_OK


def _workers(args):
    """-j/--workers, checked (None: one per core)."""
    if args.workers is not None and args.workers < 1:
        raise CLIError(f"--workers {args.workers} must be >= 1")
    return args.workers


def cmd_claims(args) -> int:
    from semifoot_gen.reporting import claims

    A.fail_if(A.output_dir_problems(args.out))
    with output_folder(args.out):
        report = claims.run_all(quick=args.quick, progress=not args.quiet, workers=_workers(args))
        paths = claims.write_report(report, args.out)
        outputs.write_record(args.out)
    print(claims.summary_line(report) + "; wrote " + ", ".join(str(p) for p in paths))
    return A.EXIT_OK if all(c["verdict"] != "error" for c in report["claims"]) else A.EXIT_FAILED


def cmd_paper(args) -> int:
    from semifoot_gen.reporting import paper

    A.fail_if(A.output_dir_problems(args.out))
    t0 = time.perf_counter()
    with output_folder(args.out):
        index = paper.reproduce(args.out, quick=args.quick, progress=not args.quiet, workers=_workers(args))
        outputs.write_record(args.out)
    print(f"paper: wrote {index} in {time.perf_counter() - t0:.1f} s")
    return A.EXIT_OK


# ------------------------------------------------------------------ errors and main

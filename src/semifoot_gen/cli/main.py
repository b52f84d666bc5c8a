"""The ``semifoot`` command line (console script semifoot_gen.cli.entry:main, which answers SIGTERM while this imports).

    semifoot [--debug] derive [--check]        re-derive generated/ (same as `make derive`)
    semifoot sweep  [-p NAME=VALUE ...] [--params FILE.toml] [--R A:B:N] [--alpha A:B:N] -o out.npz|out.csv
    semifoot gait   [--controller uvpdw|passive] [--phi RAD] [-p ...] -o gait.npz
    semifoot gait-map [--R A:B:N] [--phi A:B:N] -o map.npz
    semifoot figures --out DIR
    semifoot claims  --out DIR
    semifoot paper   --out DIR                  everything above into DIR (`make run`)

Every input is checked before any work, all problems at once, in one line on
stderr.  Exit codes (cli/args.py: EXIT_CODES): 0 success, 1 no gait / a claim
computation failed, 2 bad input, 3 a bug (traceback with --debug), 130
interrupted (Ctrl-C), 143 terminated (SIGTERM; _signals.py); a file that cannot be written (full disk,
read-only folder) is exit 1.  Files are written atomically with their provenance (outputs.py).
Parsing helpers live in cli/args.py, the parser in cli/parser.py, the commands in cli/compute.py and cli/report.py.
"""

from __future__ import annotations

import subprocess
import sys
import time
import traceback
from pathlib import Path

from semifoot_gen import _signals
from semifoot_gen.cli import args as A
from semifoot_gen.cli import compute, report
from semifoot_gen.cli import parser as cli_parser
from semifoot_gen.cli.args import CLIError
from semifoot_gen.errors import InputError, KernelManifestError, OutputError, ParameterError, WalkingError, WorkerError

PROG = A.PROG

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


def cmd_warm(args) -> int:
    from semifoot_gen import warm

    if args.processes is not None and args.processes < 1:
        raise CLIError(f"--processes must be >= 1; got {args.processes}")
    t0 = time.perf_counter()
    times = warm.warm(args.model, args.processes)
    parts = ", ".join(f"{k} {v:.1f} s" for k, v in sorted(times.items()))
    print(f"warm: compiled {parts}; {time.perf_counter() - t0:.1f} s in all")
    return A.EXIT_OK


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
        how = "terminated (SIGTERM)" if isinstance(exc, _signals.Terminated) else "interrupted"
        print(f"{prefix}: {how}; finished files and chunks are kept, no partial output written", file=sys.stderr)
        if not debug:
            # an object cut off mid-construction (e.g. numpy's ZipFile) would print "Exception ignored"
            # with a traceback from its finaliser at exit; the temporary file is already removed
            sys.unraisablehook = lambda unraisable: None
        return _signals.EXIT_TERMINATED if isinstance(exc, _signals.Terminated) else A.EXIT_INTERRUPTED
    if isinstance(exc, WorkerError):
        print(f"{prefix}: failed: {_one_line(exc)}", file=sys.stderr)
        return A.EXIT_FAILED
    if isinstance(exc, OutputError):  # a full disk or a read-only folder: the run failed, the input was fine
        print(f"{prefix}: error: {_one_line(exc)}", file=sys.stderr)
        return A.EXIT_FAILED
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
    """The ``semifoot`` argparse parser (cli/parser.py), wired to the cmd_* functions here."""
    return cli_parser.build_parser({"derive": cmd_derive, "warm": cmd_warm, "sweep": compute.cmd_sweep, "gait": compute.cmd_gait,
                                    "gait_map": compute.cmd_gait_map,
                                    "figures": report.cmd_figures, "claims": report.cmd_claims, "paper": report.cmd_paper})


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

        if getattr(args, "controller", "") is None:  # the model's own default, recorded as run
            args.controller = compute.default_controller(args.model)
        with _signals.terminate_as_interrupt(), outputs.recording([PROG, *argv], _options(args)):
            return int(args.func(args) or 0)
    except SystemExit:
        raise
    except BaseException as exc:  # noqa: BLE001  (classified and reported in one line)
        code = _report(prefix, exc, debug, argv)
        if isinstance(exc, _signals.Terminated):
            _signals.exit_now(code)
        return code


if __name__ == "__main__":
    sys.exit(main())

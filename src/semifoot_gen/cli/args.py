"""Command-line inputs of ``semifoot``: parameters (flags and TOML), ranges, output paths.

Every check collects all its problems and raises one :class:`CLIError`
(printed as one line, exit code 2) before any work starts.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import tomllib
from pathlib import Path

import numpy as np

from semifoot_gen import _checks
from semifoot_gen.errors import InputError, ParameterError
from semifoot_gen.models.registry import model_named

PROG = "semifoot"
EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_BUG, EXIT_INTERRUPTED = 0, 1, 2, 3, 130

EXIT_CODES = """\
exit codes: 0 success; 1 no gait found / a claim computation failed / a file could
not be written (full disk, read-only folder: the path and errno are named); 2 bad input
(one line on stderr naming the argument, the value and the allowed range);
3 a bug in semifoot_gen (one line; run again with `semifoot --debug COMMAND ...`
for the traceback and please report it); 130 interrupted (Ctrl-C; no partial
output file is left, an existing file keeps its old complete contents);
143 terminated (SIGTERM, handled like Ctrl-C; a rerun of an atlas resumes).
"""

UNITS = """\
units: lengths m, masses kg, angles rad (from the vertical), g m/s^2, leg inertia
I kg m^2, time s, speed m/s, energy J, singular values of N kg m^2.

compass parameters (Table I defaults): m_H=10 kg (hip mass), m=5 kg (each leg's
mass), l=1 m (leg length), a=0.5 m (leg mass from the leg's lower end; b=l-a),
R=0 m (foot radius, 0 <= R <= l), g=9.81 m/s^2, gamma=0 rad (slope, downhill
towards +X), I=0 kg m^2.  Give them as -p NAME=VALUE (repeatable) or in a TOML
file (--params FILE): top-level keys and/or a [params] table (both are used; a
name given in both places is an error), numbers only, e.g.
    [params]
    m_H = 10.0
    R = 0.3
Flags override the file.  Ranges are START:STOP:NUM (inclusive, NUM points) or
a comma list: --R 0:1:101, --alpha 0,0.1,0.2.

""" + EXIT_CODES


class CLIError(Exception):
    """A bad command line or input file: printed as one line, exit code 2."""


def fail_if(problems) -> None:
    """Raise one CLIError listing every problem (no-op for an empty list)."""
    if problems:
        raise CLIError("; ".join(problems))


def one_line(text: str) -> str:
    """``text`` on one printable line: whitespace runs collapsed, control characters escaped (\\x0d, ...)."""
    text = " ".join(str(text).split())
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text)


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (argparse's own prints the usage too)."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {one_line(message)} (see `{self.prog} --help`)\n")


# ------------------------------------------------------------------ parameters
def param_classes() -> dict:
    """Model name -> parameter dataclass, from the model registry."""
    from semifoot_gen.models.registry import models

    return {m.name: m.params_class for m in models()}


def read_toml(path) -> dict:
    """The parsed TOML file; unreadable or malformed files raise CLIError naming the file."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as exc:
        raise CLIError(f"--params: cannot read {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise CLIError(f"--params: {path} is not a UTF-8 text (TOML) file") from None
    except tomllib.TOMLDecodeError as exc:
        raise CLIError(f"--params: invalid TOML in {path}: {' '.join(str(exc).split())}") from None


def toml_values(doc: dict, where: str) -> tuple[dict, list[str]]:
    """Parameter values of a TOML document: top-level keys merged with the [params] table."""
    problems, values, origin = [], {}, {}
    table = doc.get("params", {})
    if not isinstance(table, dict):
        problems.append(f"{where}: 'params' must be a table [params], got {table!r}")
        table = {}
    items = [(k, v, "top level") for k, v in doc.items() if k != "params"] + [(k, v, "[params]") for k, v in table.items()]
    for key, v, place in items:
        if isinstance(v, dict):
            problems.append(f"{where}: unexpected table [{key}] ({place}); parameters are numbers at top level or in [params]")
        elif isinstance(v, bool) or not isinstance(v, (int, float)):
            problems.append(f"{where}: parameter {key} = {v!r} ({place}) is not a number")
        elif key in origin:
            problems.append(f"{where}: parameter {key} is given both at top level and in [params]; give it once")
        else:
            values[key], origin[key] = float(v), place
    return values, problems


def flag_values(sets) -> tuple[dict, list[str]]:
    """``-p NAME=VALUE`` items as {name: float}, with the problems."""
    values, problems = {}, []
    for item in sets:
        name, eq, text = item.partition("=")
        name = name.strip()
        if not eq or not name:
            problems.append(f"-p expects NAME=VALUE, got {item!r}")
            continue
        try:
            values[name] = float(text.strip())
        except ValueError:
            problems.append(f"-p {name}={text.strip()!r} is not a number")
    return values, problems


def _class_problems(cls, values: dict) -> list[str]:
    try:
        cls(**values)
    except ParameterError as exc:
        return exc.problems
    return []


def build_params(model: str, toml_path=None, sets=(), fixed=(), swept=None, notes=None):
    """Parameter dataclass of ``model`` from a TOML file and NAME=VALUE overrides (flags win).

    ``fixed`` names parameters the subcommand sweeps itself (e.g. R in a
    sweep): a value given for them is dropped with a note (appended to
    ``notes`` for the caller to print once all inputs are checked; printed
    on stderr if ``notes`` is None).
    ``swept`` = {name: values}: the extreme values are checked against the
    other parameters (e.g. R <= l).  Every problem (file, flags, unknown
    names, physical ranges, swept values) is reported at once.
    """
    classes = param_classes()
    if model not in classes:
        raise CLIError(f"--model {model!r} is not a model (available: {', '.join(sorted(classes))})")
    cls = classes[model]
    known = [f.name for f in dataclasses.fields(cls)]
    values, problems = {}, []
    if toml_path is not None:
        values, problems = toml_values(read_toml(toml_path), str(toml_path))
    flags, flag_problems = flag_values(sets)
    values.update(flags)
    foot = model_named(model).foot_field
    aliases = {"R": foot} if foot not in (None, "R") else {}  # --R / -p R= name the model's foot size (convex: rho0)
    values = {aliases.get(k, k): v for k, v in values.items()}
    fixed = tuple(aliases.get(k, k) for k in fixed)
    swept = {aliases.get(k, k): v for k, v in (swept or {}).items()}
    problems += flag_problems
    unknown = sorted(set(values) - set(known))
    if unknown:
        problems.append(f"unknown parameter {', '.join(unknown)} for the {model} model (known: {', '.join(known)})")
    dropped = [name for name in fixed if name in values]
    good = {k: v for k, v in values.items() if k in known and k not in fixed}
    own = _class_problems(cls, good)
    problems += [f"invalid {cls.__name__}: {p}" for p in own]
    for name, arr in (swept or {}).items():
        for v in dict.fromkeys((float(np.min(arr)), float(np.max(arr)))):
            problems += [f"--{name}: {p}" for p in _class_problems(cls, {**good, name: v}) if p not in own]
    fail_if(list(dict.fromkeys(problems)))
    for name in dropped:
        text = f"parameter {name}={values[name]} ignored ({name} is swept; give --{name} RANGE)"
        note(text) if notes is None else notes.append(text)
    return cls(**good)


# ------------------------------------------------------------------ ranges
def parse_range(text: str, name: str, bytes_per_point: float = 8.0) -> np.ndarray:
    """START:STOP:NUM (inclusive, NUM >= 1 points) or a comma list, as a finite float array.

    NUM is checked against the available memory before anything is allocated.
    """
    form = f"--{name} {text!r}: expected START:STOP:NUM (NUM an integer >= 1) or a comma list of numbers"
    text = text.strip()
    try:
        if ":" in text:
            lo, hi, num = text.split(":")
            lo, hi, num = float(lo), float(hi), int(num)
            if num < 1:
                raise ValueError
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise CLIError(f"--{name} {text!r}: START and STOP must be finite")
            try:
                _checks.check_grid_memory(num, bytes_per_point, f"--{name} {text!r}")
            except InputError as exc:
                raise CLIError(str(exc)) from None
            with np.errstate(all="ignore"):  # 1e308:-1e308:3 overflows: reported below as not finite
                arr = np.linspace(lo, hi, num)
        else:
            arr = np.array([float(t) for t in text.split(",")])
    except ValueError:
        raise CLIError(form) from None
    if arr.size == 0:
        raise CLIError(form)
    if not np.all(np.isfinite(arr)):
        raise CLIError(f"--{name} {text!r}: values must be finite")
    return arr


def grid_memory_problems(n_points: int, bytes_per_point: float, what: str) -> list[str]:
    try:
        _checks.check_grid_memory(n_points, bytes_per_point, what)
    except InputError as exc:
        return [str(exc)]
    return []


# ------------------------------------------------------------------ outputs
def _writable_problems(target: Path, option: str, shown: Path) -> list[str]:
    """``target`` (a folder, maybe not yet there) can be created and written: its nearest existing ancestor is a writable folder.

    Checked by writing (and removing) a small probe file there, so a read-only file system or a full disk is
    found before any work: OutputError naming the folder and the errno (exit 1).
    """
    folder = target.resolve()
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        return [f"{option} {shown}: cannot write: {folder} is not a folder"]
    from semifoot_gen.reporting.outputs import probe_writable

    probe_writable(folder)
    return []


def output_file_problems(path: Path, suffixes, option="-o") -> list[str]:
    """Problems that would make writing the file ``path`` fail, found before any work (suffix, folder, permissions)."""
    out = []
    if path.suffix.lower() not in suffixes:
        out.append(f"{option} {path}: use a file name ending in {' or '.join(suffixes)}")
    if path.is_dir():
        return out + [f"{option} {path} is a folder; give a file name"]
    return out + _writable_problems(path.parent, option, path)


def output_dir_problems(path: Path, option="--out") -> list[str]:
    """Problems that would make writing into the folder ``path`` fail."""
    if path.exists() and not path.is_dir():
        return [f"{option} {path} is a file; give a folder"]
    return _writable_problems(path, option, path)


def note(text: str) -> None:
    print(f"{PROG}: note: {text}", file=sys.stderr)


def add_model_arg(ap, models=None):
    """--model with the registered models (or the given subset) as its choices and help."""
    from semifoot_gen.models import registry

    names = registry.names() if models is None else tuple(models)
    default = registry.default_name() if registry.default_name() in names else names[0]
    about = "; ".join(f"{m.name}: {m.description}" for m in registry.models() if m.name in names)
    ap.add_argument("--model", choices=names, default=default, help=f"the walker ({about}); default {default}")

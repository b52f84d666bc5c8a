"""Plain-data outputs (NPZ, CSV, JSON, text) written atomically, each with its provenance.

Every file is written to a temporary file in the target's folder
(``.NAME.XXXX.tmp.EXT``), flushed to disk and ``os.replace``d onto the
target: a reader sees the old complete file or the new complete one, never a
part; an interrupted or killed writer leaves the old file (and at worst a
hidden ``.tmp`` file); of two concurrent writers the last rename wins and the
file is complete.  Figures and other writers use :func:`atomic_path` (a path
to hand to ``savefig``) or :func:`atomic_write` (an open file).

Every data file carries a ``provenance`` record (:func:`provenance`): the
parameters (swept fields as null, listed under ``swept``), the grid of swept
axes, the options, the model, the toolchain (package, kernel manifest,
Python, numpy, numba, scipy, SymPy versions) and the command line.  Files are
byte-deterministic for a given command line: NPZ members get a fixed
timestamp, JSON keys are sorted, floats are written with ``repr`` precision.
Loaders: :func:`load_provenance` (any of .npz, .csv, .json), :func:`load_csv_meta`,
:func:`load_json`.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import errno
import io
import json
import math
import os
import platform
import re
import sys
import tempfile
import zipfile
from importlib import metadata
from pathlib import Path

import numpy as np

from semifoot_gen.errors import InputError, OutputError
from semifoot_gen.reporting import checksums

ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)
_UMASK = None
_RUN = contextvars.ContextVar("semifoot_run", default=None)  # (command, options) of the command running now


# ------------------------------------------------------------------ atomic files
def _file_mode() -> int:
    """0o666 minus the process umask: the mode ``open()`` would give a new file."""
    global _UMASK
    if _UMASK is None:
        _UMASK = os.umask(0o022)
        os.umask(_UMASK)
    return 0o666 & ~_UMASK


def write_error(path: Path, exc: OSError) -> OutputError:
    code = f" ({errno.errorcode.get(exc.errno, 'errno')} {exc.errno})" if exc.errno else ""
    err = OutputError(exc.errno, f"cannot write {path}: {exc.strerror or exc}{code}", str(path))
    err.__cause__ = exc
    return err


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


PROBE_BYTES = 64 * 1024  # written and removed before long work: a disk without this much room fails at once


def probe_writable(folder) -> None:
    """Write, fsync and remove a PROBE_BYTES temporary file in ``folder``; OutputError (path, errno) if that fails."""
    folder, tmp = Path(folder), None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".semifoot-probe.", dir=folder)
        with os.fdopen(fd, "wb") as f:
            f.write(b"\0" * PROBE_BYTES)
            f.flush()
            os.fsync(f.fileno())
    except OSError as exc:
        raise write_error(folder, exc) from None
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


_TEMPORARY = re.compile(r"^\..+\.[a-z0-9_]{8}\.tmp(\.[^.]*)?$")  # atomic_path's names (tempfile.mkstemp's 8 characters)


def remove_temporaries(folder) -> list:
    """Remove atomic_path's temporary files under ``folder`` (a worker process killed mid-write cannot); the paths.

    Only for a folder this process holds the lock of (_locks.output_folder): every such file is then a write of
    this run or of one that died, never another writer's.
    """
    gone = []
    for f in Path(folder).rglob(".*.tmp*"):
        if f.is_file() and _TEMPORARY.match(f.name):
            f.unlink(missing_ok=True)
            gone.append(f)
    return gone


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; when the block ends normally, rename it onto ``path``.

    The temporary name keeps the extension (``.fig6a.png.k2x9.tmp.png``), so
    ``fig.savefig(tmp)`` or ``np.savez(tmp, ...)`` infer the right format.  On
    any exception (KeyboardInterrupt included) the temporary file is removed
    and ``path`` is left as it was.  OSErrors become :class:`OutputError`
    ("cannot write PATH: reason").
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent)
        os.close(fd)
    except OSError as exc:
        raise write_error(path, exc) from exc
    tmp = Path(tmp)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, _file_mode())
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise write_error(path, exc) from exc
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


@contextlib.contextmanager
def atomic_write(path, mode: str = "w", encoding: str | None = "utf-8"):
    """``open(path, mode)`` that replaces ``path`` only once the block completes (see :func:`atomic_path`)."""
    if mode not in ("w", "wb"):
        raise InputError(f"atomic_write mode={mode!r}: use 'w' (text) or 'wb' (binary)")
    with atomic_path(path) as tmp:
        if mode == "wb":
            with open(tmp, "wb") as f:
                yield f
        else:
            with open(tmp, "w", encoding=encoding, newline="") as f:
                yield f


# ------------------------------------------------------------------ provenance
def _version(dist: str):
    """Installed version of a distribution, without importing it (None if absent)."""
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def toolchain() -> dict:
    """Versions of everything that shapes the numbers (SymPy: None if not installed)."""
    import numba

    import semifoot_gen
    from semifoot_gen._kernels import MANIFEST

    return {
        "semifoot_gen": semifoot_gen.__version__,
        "kernel_api": MANIFEST.get("kernel_api"),
        "kernels_sympy": MANIFEST.get("sympy"),
        "kernels_derive_sha256": MANIFEST.get("derive_sha256"),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "scipy": _version("scipy"),
        "sympy": _version("sympy"),
    }


def params_record(params, swept=()) -> dict:
    """``{"model": class name, field: value, ...}``; fields named in ``swept`` are None (see the grid)."""
    rec = {"model": type(params).__name__}
    rec.update({f.name: (None if f.name in swept else getattr(params, f.name)) for f in dataclasses.fields(params)})
    return rec


def provenance(params=None, *, kind: str, grid=None, options=None, argv=None, **extra) -> dict:
    """The record every output file carries.

    ``grid``: {axis: values} of the swept axes; axes that are parameter fields
    are recorded as None in ``params`` and listed in ``swept``.  ``options``:
    the settings of the run (tolerances, --quick, ...), added to those of
    :func:`recording`.  ``argv``: the command line (default: that of
    :func:`recording`, else ``sys.argv``).
    """
    grid = dict(grid or {})
    run_command, run_options = _RUN.get() or (list(sys.argv), {})
    rec = {"kind": kind, "grid": grid, "options": {**run_options, **(options or {})},
           "command": list(run_command if argv is None else argv), "toolchain": toolchain()}
    if params is not None:
        names = {f.name for f in dataclasses.fields(params)}
        swept = [k for k in grid if k in names]
        rec.update(params=params_record(params, swept), swept=swept, model=type(params).__name__)
    rec.update(extra)
    return rec


def current_recording():
    """(command, options) of the enclosing :func:`recording`, or None (worker processes re-enter it)."""
    return _RUN.get()


@contextlib.contextmanager
def recording(command, options=None):
    """Within the block, files written here record ``command`` (a list) and ``options`` unless given their own.

    The CLI wraps each subcommand in it, so every file a command writes,
    through any module, names the command line and its options (--quick, ...).
    """
    token = _RUN.set((list(command), dict(options or {})))
    try:
        yield
    finally:
        _RUN.reset(token)


def complete(meta: dict) -> dict:
    """``meta`` with the toolchain, the command line and the options filled in where the caller left them out."""
    out = dict(meta)
    command, options = _RUN.get() or (list(sys.argv), None)
    out.setdefault("toolchain", toolchain())
    out.setdefault("command", command)
    if options is not None:
        out.setdefault("options", options)
    if isinstance(out.get("params"), dict):
        out.setdefault("model", out["params"].get("model"))
    return out


def jsonable(x):
    """Convert numpy scalars/arrays and tuples into JSON types (NaN/inf as strings)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return [jsonable(v) for v in x.tolist()]
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating, float)):
        f = float(x)
        return f if math.isfinite(f) else str(f)
    if isinstance(x, (np.complexfloating, complex)):
        return {"re": jsonable(x.real), "im": jsonable(x.imag)}
    if isinstance(x, Path):
        return str(x)
    return x


def dumps(obj) -> str:
    return json.dumps(jsonable(obj), indent=2, sort_keys=True, ensure_ascii=False) + "\n"


# ------------------------------------------------------------------ writers
def save_npz(path, arrays: dict, meta: dict) -> Path:
    """Write ``arrays`` plus ``meta`` (as a JSON string array ``provenance``), deterministically and atomically.

    Read back with ``np.load(path)``; :func:`load_provenance` gives the record.
    """
    path = Path(path)
    blobs = {name: _npy(arr) for name, arr in arrays.items()}
    meta = {**complete(meta), "checksums": {"algorithm": checksums.ALGORITHM,
                                           "members": {k: checksums.sha256(b) for k, b in blobs.items()}}}
    blobs["provenance"] = _npy(np.array(dumps(meta)))
    with atomic_write(path, "wb") as f, zipfile.ZipFile(f, "w", zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(blobs):
            info = zipfile.ZipInfo(name + ".npy", date_time=ZIP_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            with zf.open(info, "w") as member:  # in pieces: Ctrl-C / SIGTERM is handled between them
                for i in range(0, len(blobs[name]), 1 << 20):
                    member.write(blobs[name][i : i + (1 << 20)])
    return path


def _npy(arr) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.asanyarray(arr), allow_pickle=False)
    return buf.getvalue()


def save_csv(path, columns: dict, meta: dict) -> Path:
    """Columns of equal length; ``# key: json`` header lines carry ``meta``; written atomically, row by row."""
    path = Path(path)
    names = list(columns)
    cols = [np.asarray(columns[n]).reshape(-1) for n in names]
    if len({c.size for c in cols}) > 1:
        raise InputError(f"save_csv: columns {names} have different lengths {[c.size for c in cols]}")
    body = [",".join(names) + "\n"] + [",".join(repr(float(v)) for v in row) + "\n" for row in zip(*cols)]
    meta = {**complete(meta), "checksum": f"{checksums.ALGORITHM}:{checksums.sha256(''.join(body).encode())}"}
    with atomic_write(path) as f:
        for k, v in sorted(meta.items()):
            f.write(f"# {k}: {json.dumps(jsonable(v), sort_keys=True)}\n")
        f.writelines(body)
    return path


def save_json(path, data, meta: dict) -> Path:
    """``{"data": data, "provenance": meta}`` as sorted, indented JSON, atomically."""
    doc = jsonable({"data": data, "provenance": complete(meta)})
    doc["provenance"]["checksum"] = checksums.json_digest(doc)
    return save_text(path, dumps(doc))


def save_text(path, text: str) -> Path:
    """A text file (Markdown, ...) written atomically; the caller puts any provenance in the text."""
    path = Path(path)
    with atomic_write(path) as f:
        f.write(text)
    return path


def write_record(folder, files=None) -> Path:
    """The folder's completion record ``SHA256SUMS`` (checksums.py), written last, atomically."""
    return save_text(Path(folder) / checksums.RECORD, checksums.record_text(folder, files))


# ------------------------------------------------------------------ loaders
def load_provenance(path) -> dict:
    """The provenance record of a file written here (.npz, .csv or .json)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return load_csv_meta(path)
    if suffix == ".json":
        return load_json(path)[1]
    meta = checksums.verify_npz(path)
    if meta is None:
        raise InputError(f"{path} has no provenance member (not written by semifoot_gen.reporting.outputs)")
    return meta


def load_npz(path) -> tuple:
    """``(arrays, provenance)`` of an .npz written by :func:`save_npz`, every member verified against its checksum.

    IntegrityError (an InputError) naming the file and member if any does not verify.
    """
    meta = checksums.verify_npz(path)
    with np.load(path, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files if k != "provenance"}
    return arrays, meta


def load_csv_meta(path) -> dict:
    """The ``# key: json`` header of a CSV written by :func:`save_csv`, the lines below checked against its checksum."""
    meta, body = {}, []
    with open(path, encoding="utf-8") as f:
        for line in f:
            if body or not line.startswith("# "):
                body.append(line)
                continue
            key, _, val = line[2:].rstrip("\n").partition(": ")
            try:
                meta[key] = json.loads(val)
            except ValueError:
                raise checksums.IntegrityError(f"{path} does not verify: header line {key!r} is not JSON") from None
    want = meta.get("checksum")
    if want is not None and want != f"{checksums.ALGORITHM}:{checksums.sha256(''.join(body).encode())}":
        raise checksums.IntegrityError(f"{path} does not verify: its rows do not match the checksum in its header; it "
                                       "was damaged (truncated or edited) after it was written: rerun the command")
    return meta


def load_json(path) -> tuple:
    """``(data, provenance)`` of a file written by :func:`save_json`."""
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except ValueError as exc:
        raise checksums.IntegrityError(f"{path} does not verify: not valid JSON ({exc}); truncated or edited?") from None
    if not (isinstance(doc, dict) and isinstance(doc.get("provenance"), dict)):
        raise InputError(f"{path} has no provenance record (not written by semifoot_gen.reporting.outputs.save_json)")
    checksums.verify_json(path, doc)
    return doc.get("data"), doc["provenance"]

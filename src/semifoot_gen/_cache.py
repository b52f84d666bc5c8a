"""Keep numba's on-disk cache of the runtime consistent with the code it was compiled from.

numba keys a cached function on its own file only: a runtime function that
calls a kernel (or a helper in another module) keeps its old machine code
after ``make derive`` or an edit elsewhere.  So the runtime's cache files are
dropped whenever any runtime source or generated kernel changes: a stamp of
their hashes sits beside the cache files.

The cache files live where numba's locators put them, first usable of:
``$NUMBA_CACHE_DIR/<folder>_<sha1 of the folder path>`` (if set), the
source folder's ``__pycache__``, the user-wide ``~/.cache/numba/<...>``.
:func:`cache_folder` finds the same folder numba will use.  Where none is
writable (a read-only install with a read-only home), numba would refuse
``cache=True`` at import ("no locator available"); :func:`refresh` then
points numba at a fresh temporary folder, removed at exit, and warns once:
everything works, but compiles in every new process.

A damaged cache file (a truncated or overwritten ``.nbi`` index or ``.nbc``
data file) makes numba itself fail with an unpickling traceback;
:func:`tolerate_damaged_files` makes it treat such a file as a cache miss:
the function is compiled again and the save replaces the file.  Files from
another numba version carry that version in the index and numba ignores them.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import pickle
import shutil
import tempfile
import warnings
from pathlib import Path

STAMP = "semifoot_sources.sha256"


class CacheWarning(RuntimeWarning):
    """numba's cache cannot be kept on disk; compiled code lasts only for this process."""


def sources_digest(*dirs: Path) -> str:
    """SHA-256 over the relative paths and bytes of every ``*.py`` under ``dirs`` (subpackages included)."""
    h = hashlib.sha256()
    for d in dirs:
        d = Path(d)
        for path in sorted(d.rglob("*.py"), key=lambda q: q.relative_to(d).as_posix()):
            h.update(path.relative_to(d).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def source_folders(*dirs: Path) -> list[Path]:
    """Every folder under ``dirs`` that holds ``*.py`` files: numba keeps one cache folder per source folder."""
    out = []
    for d in dirs:
        out += sorted({p.parent for p in Path(d).rglob("*.py") if "__pycache__" not in p.parts})
    return out


def _subpath(source_dir: Path) -> str:
    """numba's folder name for the sources in ``source_dir`` under NUMBA_CACHE_DIR and the user-wide cache."""
    try:
        from numba.core.caching import _CacheLocator

        return _CacheLocator.get_suitable_cache_subpath(str(Path(source_dir) / "module.py"))
    except (ImportError, AttributeError):  # same rule as numba >= 0.47
        folder = os.path.abspath(source_dir)
        return os.path.basename(folder) + "_" + hashlib.sha1(folder.encode()).hexdigest()


def _user_wide_root() -> Path | None:
    try:
        from numba.misc.appdirs import AppDirs
    except ImportError:
        return None
    return Path(AppDirs(appname="numba", appauthor=False).user_cache_dir)


def _usable(folder: Path) -> bool:
    """numba's own test (``_CacheLocator.ensure_cache_path``): the folder can be created and written."""
    try:
        os.makedirs(folder, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def candidate_folders(source_dir: Path) -> list[Path]:
    """The folders numba tries, in its order, for functions defined in ``source_dir``."""
    from numba.core import config

    source_dir = Path(source_dir).resolve()
    out = []
    if config.CACHE_DIR:
        out.append(Path(config.CACHE_DIR) / _subpath(source_dir))
    out.append(source_dir / "__pycache__")
    root = _user_wide_root()
    if root is not None:
        out.append(root / _subpath(source_dir))
    return out


def cache_folder(source_dir: Path) -> Path | None:
    """The folder numba will use for the cache files of functions in ``source_dir`` (None: none usable)."""
    for folder in candidate_folders(source_dir):
        if _usable(folder):
            return folder
    return None


def _drop_stale(folder: Path, digest: str) -> bool:
    """Delete the cache files in ``folder`` unless its stamp equals ``digest``; then stamp it. True if any dropped."""
    stamp = folder / STAMP
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    stale = list(folder.glob("*.nbi")) + list(folder.glob("*.nbc"))
    try:
        for f in stale:
            f.unlink(missing_ok=True)
        tmp = folder / f".{STAMP}.{os.getpid()}.tmp"
        tmp.write_text(digest)
        os.replace(tmp, stamp)
    except OSError:
        return False
    return bool(stale)


def _temporary_cache() -> str:
    """Point numba (and child processes) at a new temporary cache folder, removed at exit; warn once."""
    from numba.core import config

    tmp = tempfile.mkdtemp(prefix="semifoot-numba-cache-")
    config.CACHE_DIR = tmp
    os.environ["NUMBA_CACHE_DIR"] = tmp  # worker processes compile into the same folder
    atexit.register(shutil.rmtree, tmp, True)
    from semifoot_gen import _signals

    _signals.at_exit_now(lambda: shutil.rmtree(tmp, True))
    warnings.warn(
        "no writable folder for numba's cache (the package folder, NUMBA_CACHE_DIR and the user cache are read-only "
        f"or unset): compiled code is kept in {tmp} for this process only, so every run compiles again; "
        "set NUMBA_CACHE_DIR to a writable folder to keep it",
        CacheWarning, stacklevel=3,
    )
    return tmp


def refresh(runtime_dir: Path, generated_dir: Path) -> bool:
    """Make the cache folders numba will use for every source folder fresh; True if stale files were dropped.

    Call before any ``cache=True`` function is defined.  Falls back to a
    temporary cache folder (one :class:`CacheWarning`) where no folder is writable.
    """
    tolerate_damaged_files()
    digest = sources_digest(runtime_dir, generated_dir)
    sources = source_folders(runtime_dir, generated_dir)
    folders = [cache_folder(d) for d in sources]
    if None in folders:
        _temporary_cache()
        folders = [cache_folder(d) for d in sources]
    dropped = False
    for folder in dict.fromkeys(f for f in folders if f is not None):
        dropped |= _drop_stale(folder, digest)
    return dropped


# what unpickling a truncated or overwritten cache file raises
_DAMAGE = (pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError, ImportError, IndexError, KeyError)


def tolerate_damaged_files() -> None:
    """Make numba read a damaged cache file as a miss (recompile, then overwrite) instead of raising."""
    try:
        from numba.core.caching import IndexDataCacheFile
    except ImportError:
        return
    if getattr(IndexDataCacheFile, "_semifoot_tolerant", False):
        return
    load_index, load_data = IndexDataCacheFile._load_index, IndexDataCacheFile._load_data

    def _load_index(self):
        try:
            return load_index(self)
        except _DAMAGE:
            return {}  # as if empty: the next save writes a fresh index

    def _load_data(self, name):
        try:
            return load_data(self, name)
        except _DAMAGE as exc:  # IndexDataCacheFile.load reads an OSError as "not cached"
            raise OSError(f"damaged numba cache file {name}") from exc

    IndexDataCacheFile._load_index, IndexDataCacheFile._load_data = _load_index, _load_data
    IndexDataCacheFile._semifoot_tolerant = True

"""Keep numba's on-disk cache of the runtime consistent with the code it was compiled from.

numba keys a cached function on its own file only: a runtime function that
calls a kernel (or a helper in another module) keeps its old machine code
after ``make derive`` or an edit elsewhere.  So the runtime's cache files are
dropped whenever any runtime source or generated kernel changes: a stamp of
their hashes sits beside the cache files.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

STAMP = "semifoot_sources.sha256"


def sources_digest(*dirs: Path) -> str:
    h = hashlib.sha256()
    for d in dirs:
        for path in sorted(d.rglob("*.py"), key=lambda q: q.relative_to(d).as_posix()):
            h.update(path.relative_to(d).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def refresh(runtime_dir: Path, generated_dir: Path) -> bool:
    """Delete stale cache files of the runtime package; True if any were dropped.

    Does nothing where the package folder is not writable (an installed wheel:
    its sources cannot change without a reinstall, which numba notices).
    """
    cache = runtime_dir / "__pycache__"
    digest = sources_digest(runtime_dir, generated_dir)
    stamp = cache / STAMP
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    try:
        cache.mkdir(exist_ok=True)
        stale = list(runtime_dir.rglob("__pycache__/*.nbi")) + list(runtime_dir.rglob("__pycache__/*.nbc"))
        for f in stale:
            f.unlink(missing_ok=True)
        stamp.write_text(digest)
    except OSError:
        return False
    return bool(stale)

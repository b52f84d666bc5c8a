"""Load the generated kernels after checking them against their manifest.

The manifest (written by ``make derive``) records a SHA-256 of each generated
file, the kernel API version and a hash of the derive sources.  A kernel file
edited by hand, an API mismatch, or (in a source checkout, where derive/ sits
beside generated/) derive sources changed since the last derivation make the
import fail with the command that fixes it.
"""

from __future__ import annotations

import hashlib
import json
from importlib import import_module
from pathlib import Path

from semifoot_gen import _cache
from semifoot_gen import generated as _generated_pkg
from semifoot_gen.errors import KernelManifestError

KERNEL_API = 3  # equal to derive/__main__.py: KERNEL_API
FIX = "run `make derive` (then reinstall if the package is not an editable install)"


def derive_sources_hash(derive_dir: Path) -> str:
    """Same hash as derive/__main__.py: derive_sources_hash."""
    h = hashlib.sha256()
    for path in sorted(derive_dir.rglob("*.py"), key=lambda q: q.relative_to(derive_dir).as_posix()):
        h.update(path.relative_to(derive_dir).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def check_manifest(gen_dir: Path) -> dict:
    """Raise KernelManifestError unless gen_dir holds the kernels its manifest describes."""
    mpath = gen_dir / "manifest.json"
    try:
        manifest = json.loads(mpath.read_text())
        files, api = manifest["files"], manifest["kernel_api"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise KernelManifestError(f"cannot read the kernel manifest {mpath}: {exc}; {FIX}") from None
    if api != KERNEL_API:
        raise KernelManifestError(f"generated kernels have API {api}, the runtime needs {KERNEL_API}; {FIX}")
    for name, digest in files.items():
        path = gen_dir / name
        if not path.is_file():
            raise KernelManifestError(f"generated/{name} is listed in the manifest but missing; {FIX}")
        if hashlib.sha256(path.read_bytes()).hexdigest() != digest:
            raise KernelManifestError(
                f"generated/{name} differs from the file derive wrote (edited by hand?); {FIX}"
            )
    derive_dir = gen_dir.parent / "derive"
    if (derive_dir / "__main__.py").is_file():
        now = derive_sources_hash(derive_dir)
        if now != manifest.get("derive_sha256"):
            raise KernelManifestError(f"derive/ changed since generated/ was written; {FIX}")
    return manifest


GENERATED_DIR = Path(_generated_pkg.__file__).resolve().parent
MANIFEST = check_manifest(GENERATED_DIR)
_cache.refresh(Path(__file__).resolve().parent, GENERATED_DIR)



def load(name: str):
    """The generated kernel module generated/NAME.py (checked against the manifest at import of this module)."""
    if f"{name}.py" not in MANIFEST["files"]:
        raise KernelManifestError(f"generated/{name}.py is not in the kernel manifest (no derive/models/{name} script?); {FIX}")
    return import_module(f"{_generated_pkg.__name__}.{name}")


__all__ = ["MANIFEST", "GENERATED_DIR", "check_manifest", "load"]

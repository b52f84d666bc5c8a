"""Checksums of output files: what the writers record and what the loaders verify.

- ``.npz`` (outputs.save_npz): the provenance lists the SHA-256 of every
  other member's bytes (``checksums.members``); :func:`verify_npz` reads each
  member back and compares.
- ``.json`` (outputs.save_json): ``provenance.checksum`` is the SHA-256 of
  the document without that field, re-serialised canonically (sorted keys).
- ``.csv`` (outputs.save_csv): a ``# checksum:`` header line holds the SHA-256
  of every line after the header.
- a folder (``semifoot paper/figures/claims --out DIR``): the completion record
  ``DIR/SHA256SUMS`` lists every file with its SHA-256, in ``sha256sum``'s
  format (``sha256sum -c SHA256SUMS`` checks it too); written last.

A file that does not verify raises :class:`IntegrityError` naming it; no
loader returns numbers from it.
"""

from __future__ import annotations

import hashlib
import json
import zipfile
from pathlib import Path

from semifoot_gen.errors import InputError

ALGORITHM = "sha256"
RECORD = "SHA256SUMS"  # the completion record of an output folder
SKIP = (RECORD, ".semifoot.lock")  # not listed in the record


class IntegrityError(InputError):
    """A file or chunk does not match the checksum recorded when it was written (truncated, overwritten, edited)."""


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def file_sha256(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _damaged(path, why: str) -> IntegrityError:
    return IntegrityError(f"{path} does not verify: {why}; it was damaged (truncated, overwritten or edited) after "
                          "it was written: rerun the command that wrote it")


def verify_npz(path) -> dict | None:
    """The provenance of an .npz written by outputs.save_npz after checking every member against its checksum.

    None if the file has no provenance member (not written here).  IntegrityError naming the file and member.
    """
    try:
        with zipfile.ZipFile(path) as zf:
            names = zf.namelist()
            if "provenance.npy" not in names:
                return None
            meta = _provenance(zf.read("provenance.npy"))
            sums = (meta.get("checksums") or {}).get("members")
            if sums is None:
                return meta  # written before checksums existed
            for name in names:
                member = name[:-4] if name.endswith(".npy") else name
                if member == "provenance":
                    continue
                if member not in sums:
                    raise _damaged(path, f"member {member!r} is not in its checksum record")
                if sha256(zf.read(name)) != sums[member]:
                    raise _damaged(path, f"member {member!r} does not match its checksum")
            missing = sorted(set(sums) - {n[:-4] for n in names})
            if missing:
                raise _damaged(path, f"member(s) {', '.join(missing)} are missing")
            return meta
    except (zipfile.BadZipFile, EOFError, OSError, ValueError) as exc:
        if isinstance(exc, (IntegrityError, FileNotFoundError)):
            raise
        raise _damaged(path, f"not a complete .npz archive ({exc})") from None


def _provenance(npy: bytes) -> dict:
    import io

    import numpy as np

    return json.loads(str(np.lib.format.read_array(io.BytesIO(npy), allow_pickle=False)))


def json_digest(doc: dict) -> str:
    """SHA-256 of a save_json document without its ``provenance.checksum`` (canonical: sorted keys, indented)."""
    prov = {k: v for k, v in doc.get("provenance", {}).items() if k != "checksum"}
    text = json.dumps({**doc, "provenance": prov}, indent=2, sort_keys=True, ensure_ascii=False)
    return sha256(text.encode())


def verify_json(path, doc: dict) -> None:
    want = doc.get("provenance", {}).get("checksum") if isinstance(doc.get("provenance"), dict) else None
    if want is not None and json_digest(doc) != want:
        raise _damaged(path, "its contents do not match provenance.checksum")


def record_text(folder, files=None) -> str:
    """The completion record of ``folder``: every file under it (or just ``files``) with its SHA-256, one a line."""
    folder = Path(folder)
    paths = sorted(p for p in (files or folder.rglob("*")) if p.is_file() and p.name not in SKIP
                   and not p.name.startswith("."))
    return "".join(f"{file_sha256(p)}  {p.relative_to(folder).as_posix()}\n" for p in paths)


def verify_folder(folder) -> list[str]:
    """Problems of ``folder`` against its completion record: files that are missing or do not match."""
    folder = Path(folder)
    record = folder / RECORD
    if not record.is_file():
        return [f"{folder} has no completion record {RECORD} (the run that wrote it did not finish)"]
    problems = []
    for line in record.read_text(encoding="utf-8").splitlines():
        digest, _, name = line.partition("  ")
        f = folder / name
        if not f.is_file():
            problems.append(f"{f} is missing")
        elif file_sha256(f) != digest:
            problems.append(f"{f} does not verify (changed after it was written)")
    return problems

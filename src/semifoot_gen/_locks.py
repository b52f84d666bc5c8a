"""One writer per output: an advisory lock file naming the process that holds it.

``exclusive(lock_file, target)`` takes ``fcntl.flock`` on ``lock_file``
(created if absent) and writes the holder's PID and command line into it.
A second process refuses at once with an error naming the first (its PID
and command), or, with ``wait=True``, says so once and waits.  The kernel
drops the lock when the holder exits or is killed, so a stale lock file
never blocks a rerun; the file is left in place (removing it would race
with a process that has just opened it).
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from pathlib import Path

from semifoot_gen.errors import InputError, OutputError

LOCK_NAME = ".semifoot.lock"  # the lock file inside an output folder


class BusyError(InputError):
    """Another process is writing the same output; the message names it (PID and command line)."""


def holder(lock_file) -> str:
    """'PID 1234: semifoot paper --out DIR' from the lock file (or 'another process' if unreadable)."""
    try:
        text = Path(lock_file).read_text(encoding="utf-8", errors="replace").strip()
    except OSError:
        text = ""
    pid, _, command = text.partition(" ")
    return f"PID {pid}: {command}" if pid.isdigit() else "another process"


@contextlib.contextmanager
def exclusive(lock_file, target, wait: bool = False, poll: float = 0.5):
    """Hold the write lock of ``target`` (a store or folder) via ``lock_file`` for the block.

    BusyError naming the holder if another process has it (``wait=False``); with ``wait=True`` one line
    on stderr, then blocks until it is free.  OutputError if the lock file cannot be created.
    """
    import fcntl

    lock_file = Path(lock_file)
    try:
        fd = os.open(lock_file, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise OutputError(exc.errno, f"cannot write {lock_file}: {exc.strerror or exc}", str(lock_file)) from None
    try:
        said = False
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except OSError:
                who = holder(lock_file)
                if not wait:
                    raise BusyError(f"{target} is being written by another process ({who}); "
                                    "wait for it to finish or stop it") from None
                if not said:
                    print(f"semifoot: waiting for {who} to finish writing {target}", file=sys.stderr, flush=True)
                    said = True
                time.sleep(poll)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()} {' '.join(sys.argv)}\n".encode())
        yield
    finally:
        os.close(fd)


@contextlib.contextmanager
def output_folder(folder):
    """``folder`` created if needed and locked (its LOCK_NAME file) for one writer, for the block.

    On the way out (done, failed or stopped, the command's workers already stopped) the temporary files of
    writes cut short are removed: a worker process killed mid-write cannot remove its own.
    """
    from semifoot_gen.reporting.outputs import remove_temporaries

    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(exc.errno, f"cannot write {folder}: {exc.strerror or exc}", str(folder)) from None
    with exclusive(folder / LOCK_NAME, folder):
        try:
            yield folder
        finally:
            remove_temporaries(folder)

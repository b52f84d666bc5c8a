"""SIGTERM handled like Ctrl-C: the command stops, cleans up and exits with 143.

``semifoot`` runs every subcommand inside :func:`terminate_as_interrupt`
(cli/main.py), so a command added later gets the same behaviour without
code of its own.  Within the block the first SIGTERM raises
:class:`Terminated` (a KeyboardInterrupt) in the main thread, which unwinds
through the same cleanup as Ctrl-C: ``finally`` blocks remove temporary
files (reporting/outputs.py: atomic_path), stop worker processes
(reporting/tasks.py, atlases/engine.py) and leave every finished file or
chunk as it is.  Later SIGTERMs during the cleanup are ignored, so the
cleanup itself is never cut short; then the process leaves at once
(:func:`exit_now`, without the interpreter's slow teardown).  Long loops may poll :func:`stopping`
(e.g. not to restart a worker pool that died because the whole process
group was terminated).
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading

EXIT_TERMINATED = 128 + signal.SIGTERM  # 143, the shell's code for "killed by SIGTERM"

_stop = threading.Event()
_AT_EXIT = []  # cleanups exit_now runs (the interpreter's atexit handlers are skipped)


# multiprocessing's resource tracker (its own process, started from this environment) removes the semaphores of
# a pool cut short by SIGTERM and warns that it did: that is the cleanup working, not a second line for the user
_QUIET_TRACKER = "ignore:resource_tracker:UserWarning"


class Terminated(KeyboardInterrupt):
    """The process received SIGTERM; handled like Ctrl-C, but the command exits with 143."""


def stopping() -> bool:
    """True once SIGTERM (or Ctrl-C, see :func:`note_interrupt`) has asked the running command to stop."""
    return _stop.is_set()


def note_interrupt() -> None:
    """Record that the command is stopping (Ctrl-C caught elsewhere), so loops do not start new work."""
    _stop.set()


def _handler(signum, frame):
    if _stop.is_set():
        return  # already stopping: let the cleanup finish
    _stop.set()
    raise Terminated(f"terminated by signal {signal.Signals(signum).name}")


@contextlib.contextmanager
def terminate_as_interrupt():
    """Within the block, SIGTERM raises :class:`Terminated` in the main thread (a no-op off the main thread)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGTERM, _handler)
    _stop.clear()
    warnings_before = os.environ.get("PYTHONWARNINGS")
    os.environ["PYTHONWARNINGS"] = ",".join(filter(None, [warnings_before, _QUIET_TRACKER]))
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)
        _stop.clear()
        if warnings_before is None:
            os.environ.pop("PYTHONWARNINGS", None)
        else:
            os.environ["PYTHONWARNINGS"] = warnings_before


def at_exit_now(fn) -> None:
    """Register ``fn()`` to run in :func:`exit_now` (e.g. removing a temporary folder registered with atexit too)."""
    _AT_EXIT.append(fn)


def exit_now(code: int = EXIT_TERMINATED) -> None:
    """Flush, run the :func:`at_exit_now` cleanups and leave at once with ``code``.

    After SIGTERM the command has already cleaned up (files, workers); the interpreter's own teardown of
    Dask's and numba's threads would add about a second on a loaded machine, past the promised 2 s.
    """
    import logging

    logging.disable(logging.CRITICAL)  # half-started libraries (a Dask cluster) would log tracebacks while we leave
    for fn in [*_AT_EXIT, _multiprocessing_exit]:
        with contextlib.suppress(Exception):
            fn()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)


def _multiprocessing_exit(timeout: float = 0.5) -> None:
    """multiprocessing's own exit handler (finalizers release the pools' semaphores, else its resource tracker
    warns about leaks), bounded by ``timeout`` seconds."""
    import multiprocessing.util as mpu

    t = threading.Thread(target=mpu._exit_function, daemon=True)
    t.start()
    t.join(timeout)

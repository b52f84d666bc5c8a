"""Liveness of long runs: say what a run waits for when nothing has finished for a while.

A :class:`Watch` is told each time something finishes (:meth:`Watch.tick`);
:meth:`Watch.check` prints one line when nothing has for ``interval``
seconds (default :data:`INTERVAL`, overridden by the environment variable
``SEMIFOOT_LIVENESS_SECONDS``, e.g. in tests), then again after each further
interval.  ``waiting()`` returns what the run waits for (compilation, a slow
point, a dead worker ...).
"""

from __future__ import annotations

import os
import sys
import time

INTERVAL = 60.0  # seconds without progress before a run says what it waits for
ENV = "SEMIFOOT_LIVENESS_SECONDS"


def interval() -> float:
    """The liveness interval [s]: ``SEMIFOOT_LIVENESS_SECONDS`` if set to a positive number, else INTERVAL."""
    try:
        value = float(os.environ.get(ENV, ""))
    except ValueError:
        return INTERVAL
    return value if value > 0 else INTERVAL


class Watch:
    """Reports "<what>: nothing finished for N s; waiting for <waiting()>" on stderr; silent if not ``enabled``."""

    def __init__(self, what: str, enabled: bool = True, seconds: float | None = None, stream=None):
        self.what, self.enabled = what, enabled
        self.seconds = interval() if seconds is None else float(seconds)
        self.stream = stream
        self.last = self.since = time.monotonic()

    def tick(self) -> None:
        """Something finished."""
        self.last = self.since = time.monotonic()

    def check(self, waiting) -> bool:
        """Print one line if nothing finished for ``seconds``; ``waiting()`` -> str is called only then."""
        now = time.monotonic()
        if not self.enabled or now - self.last < self.seconds:
            return False
        self.last = now
        print(f"{self.what}: nothing finished for {now - self.since:.0f} s; waiting for {waiting()}",
              file=self.stream or sys.stderr, flush=True)
        return True

"""Report tasks for tests/test_faults.py (module level: spawned worker processes import them by name)."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path


def square_sum(n: int, pid_dir: str | None = None, hold: float = 0.0) -> int:
    """sum(k^2, k < n) = (n - 1) n (2n - 1) / 6; records this worker's PID in ``pid_dir`` and holds ``hold`` s."""
    if pid_dir is not None:
        tmp = Path(pid_dir, f"tmp-{n}")  # written whole, then renamed: a reader never sees an empty file
        tmp.write_text(str(os.getpid()))
        os.replace(tmp, Path(pid_dir, f"{n}.{os.getpid()}"))
    time.sleep(hold)
    return sum(k * k for k in range(n))


def suicide(n: int) -> int:
    """Kills its own worker process every time (a task no retry can finish)."""
    os.kill(os.getpid(), signal.SIGKILL)
    return n

"""The ``semifoot`` console script: SIGTERM is answered from the first instruction.

cli/main.py imports numpy, numba and the models (a second or more); a SIGTERM in that time would
otherwise kill the process silently (exit -15).  Until main() takes over (_signals.terminate_as_interrupt)
it prints one line and exits 143: nothing has been computed or written yet.
"""

import os
import signal
import sys


def _starting(signum, frame):
    sys.stderr.write("semifoot: terminated (SIGTERM) while starting; nothing was written\n")
    sys.stderr.flush()
    os._exit(128 + signal.SIGTERM)


def main() -> int:
    signal.signal(signal.SIGTERM, _starting)
    from semifoot_gen.cli.main import main as run

    return run()

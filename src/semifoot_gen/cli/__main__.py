"""``python -m semifoot_gen.cli``: the ``semifoot`` command."""

import sys

from semifoot_gen.cli.entry import main

if __name__ == "__main__":
    sys.exit(main())

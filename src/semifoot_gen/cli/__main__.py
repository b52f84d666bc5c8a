"""``python -m semifoot_gen.cli``: the ``semifoot`` command."""

import sys

from semifoot_gen.cli.main import main

sys.exit(main())

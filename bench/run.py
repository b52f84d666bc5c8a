"""`make bench`: run every bench/bench_*.py in turn (each prints its own table).

bench_drake.py (the peer benchmark against Drake) runs only when pydrake is
importable (the ``bench`` extra: pip install -e '.[bench]'); otherwise one line says it was skipped.
"""

import importlib.util
import subprocess
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
status = 0
for script in sorted(here.glob("bench_*.py")):
    if script.name == "bench_common.py":
        continue
    print(f"\n=== {script.name} ===", flush=True)
    if script.name == "bench_drake.py" and importlib.util.find_spec("pydrake") is None:
        print("skipped: pydrake is not importable (pip install -e '.[bench]' installs drake)", flush=True)
        continue
    status |= subprocess.run([sys.executable, str(script)], cwd=here.parent, env={**__import__("os").environ, "PYTHONPATH": f"{here}:{here.parent}"}).returncode
sys.exit(status)

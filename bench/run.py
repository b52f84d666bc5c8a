"""`make bench`: run every bench/bench_*.py in turn (each prints its own table)."""

import subprocess
import sys
from pathlib import Path

here = Path(__file__).resolve().parent
status = 0
for script in sorted(here.glob("bench_*.py")):
    if script.name == "bench_common.py":
        continue
    print(f"\n=== {script.name} ===", flush=True)
    status |= subprocess.run([sys.executable, str(script)], cwd=here.parent, env={**__import__("os").environ, "PYTHONPATH": f"{here}:{here.parent}"}).returncode
sys.exit(status)

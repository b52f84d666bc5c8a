"""Every ```python block of README.md and of every page under docs/ (docs/**/*.md) runs as written.

Each block runs alone in a fresh interpreter (``python -c``, so Dask's spawned
workers do not re-import it) in a temporary folder, so files a snippet writes
(map.npz, atlas.zarr, ...) land there.  A block preceded by the comment
``<!-- snippet: skip (reason) -->`` is skipped with that reason; anything else
must exit 0 within the timeout.  The blocks are found at collection time, so the
test follows whatever the README says today.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
# README.md first, then the site's pages (the user guides moved there from the README); the build output (_build) is not a page
PAGES = [README] + sorted(p for p in (ROOT / "docs").rglob("*.md") if "_build" not in p.parts)
TIMEOUT = 300  # s per snippet (a cold numba cache compiles for up to a minute)
FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)
SKIP = re.compile(r"<!--\s*snippet:\s*skip\s*(?:\((.*?)\))?\s*-->\s*$", re.S)


def snippets(text: str) -> list[tuple[int, str, str | None]]:
    """(line number, code, skip reason or None) of every ```python block of ``text``."""
    out = []
    for m in FENCE.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        before = text[: m.start()].rstrip()
        skip = SKIP.search(before[-300:])
        reason = (skip.group(1) or "marked skip") if skip else None
        out.append((line, m.group(1), reason))
    return out


BLOCKS = [(page.relative_to(ROOT).as_posix(), *b) for page in PAGES for b in snippets(page.read_text(encoding="utf-8"))]


def test_the_readme_and_the_guides_have_python_snippets():
    assert any(b[0] == "README.md" for b in BLOCKS), f"no ```python block found in {README}"
    for guide in ("quickstart", "heel-strike", "walking", "derivatives", "atlases", "convex-feet"):
        assert any(guide in b[0] for b in BLOCKS), f"no ```python block found in docs/**/{guide}.md"


def test_snippet_parser():
    text = "x\n```python\na = 1\n```\n<!-- snippet: skip (needs a cluster) -->\n```python\nb\n```\n```sh\nls\n```\n"
    assert snippets(text) == [(2, "a = 1\n", None), (6, "b\n", "needs a cluster")]


@pytest.mark.parametrize("page,line,code,skip", BLOCKS, ids=[f"{b[0]}:{b[1]}" for b in BLOCKS])
def test_readme_snippet_runs(page, line, code, skip, tmp_path):
    if skip is not None:
        pytest.skip(f"{page}:{line}: {skip}")
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONWARNINGS": "ignore"}
    try:
        res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
                             timeout=TIMEOUT, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{page}:{line}: the snippet did not finish in {TIMEOUT} s:\n{code}")
    assert res.returncode == 0, (f"{page}:{line}: the snippet fails (exit {res.returncode}):\n{code}\n"
                                 f"--- stderr (last 3000 characters) ---\n{res.stderr[-3000:]}")

"""The documentation site builds with warnings as errors; every public name is documented; its pages render.

The build here does not execute the notebooks (tests/test_notebooks.py runs them; `make docs` renders their
outputs): it checks every page, cross-reference, toctree and docstring.  Measured on the 2-core machine
(shared, loaded): this build 25-85 s from scratch; `make docs` with the five notebooks executed 157 s from
scratch, 18 s again with the notebooks' outputs cached.
"""

from __future__ import annotations

import inspect
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import semifoot_gen

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
pytest.importorskip("sphinx", reason="the docs tools are in the test extra: pip install -e '.[test]'")


def test_every_public_name_has_a_docstring():
    missing = []
    for name in semifoot_gen.__all__:
        obj = getattr(semifoot_gen, name)
        if inspect.isclass(obj) or inspect.isfunction(obj) or inspect.ismethod(obj):
            if not (obj.__doc__ or "").strip():
                missing.append(name)
    assert not missing, f"public names without a docstring: {missing}"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("html")
    env = {**os.environ, "SEMIFOOT_DOCS_EXECUTE": "off", "PYTHONWARNINGS": "ignore"}
    res = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-q", "-b", "html", str(DOCS),
                          str(out), "-d", str(tmp_path_factory.mktemp("doctrees"))], env=env, capture_output=True,
                         text=True, timeout=900, stdin=subprocess.DEVNULL)
    assert res.returncode == 0, f"sphinx-build -W failed:\n{res.stderr[-6000:]}"
    return out


def test_the_site_builds_and_has_every_page(site):
    for page in ("index", "install", "quickstart", "examples", "contributing", "paper-notes", "reference/api"):
        assert (site / f"{page}.html").exists(), page
    for md in sorted((DOCS / "guide").glob("*.md")):  # the glob toctree: every guide, also ones added later
        html = site / "guide" / f"{md.stem}.html"
        assert html.exists(), f"docs/guide/{md.name} is not in the site"
        assert f'href="guide/{md.stem}.html"' in (site / "index.html").read_text(), f"{md.name} not in the index"
    for nb in sorted((ROOT / "examples").glob("*.ipynb")):
        assert (site / "examples" / f"{nb.stem}.html").exists(), nb.name


def test_the_api_reference_covers_every_public_name(site):
    api = (site / "reference" / "api.html").read_text()
    for name in semifoot_gen.__all__:
        page = site / "reference" / "generated" / f"semifoot_gen.{name}.html"
        assert page.exists(), f"no API page for semifoot_gen.{name}"
        assert f"semifoot_gen.{name}" in api


def test_screenshots_show_the_pages(site, tmp_path):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("no chromium on PATH (Debian: apt-get install -y chromium); docs/README.md has the command")
    from PIL import Image

    for page in ("index", "quickstart", "reference/generated/semifoot_gen.find_gait"):
        png = tmp_path / (Path(page).name + ".png")
        subprocess.run([exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                        "--disable-background-networking", "--disable-component-update", "--disable-sync",
                        f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1280,1600", f"--screenshot={png}",
                        (site / f"{page}.html").as_uri()], capture_output=True, timeout=120, stdin=subprocess.DEVNULL)
        with Image.open(png) as im:
            a = np.asarray(im.convert("L"), dtype=float)
        assert a.shape == (1600, 1280), page
        assert (a < 128).mean() > 0.005, f"{page}: almost no dark pixels (no text rendered)"
        assert np.abs(np.diff(a, axis=1)).mean() > 1.0, f"{page}: no detail: a blank or error page"

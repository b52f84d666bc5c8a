"""Sphinx configuration of the semifoot_gen site (`make docs`; docs/README.md says how to build and check it)."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))  # _api.py beside this file

import semifoot_gen  # noqa: E402
from _api import write_api_pages  # noqa: E402

project = "semifoot_gen"
author = "semifoot_gen developers"
release = version = semifoot_gen.__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]
exclude_patterns = ["_build", "README.md", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints", "jupyter_execute"]
html_theme = "furo"
html_title = f"semifoot_gen {release}"
html_static_path = []

myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# The notebooks are stored without outputs; tests/test_notebooks.py runs them in the suite.  `make docs` executes
# them here to show their outputs ("cache": again only when a notebook changes); the suite's build sets
# SEMIFOOT_DOCS_EXECUTE=off and checks every page, reference and docstring without re-running them.
nb_execution_mode = os.environ.get("SEMIFOOT_DOCS_EXECUTE", "cache")
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_execution_cache_path = str(HERE / "_build" / ".jupyter_cache")

autosummary_generate = True
autodoc_default_options = {"members": False}
autodoc_typehints = "none"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
suppress_warnings = []

# examples/*.ipynb are the notebooks of the repository: copied in at each build (docs/examples/ is not committed)
_EX = HERE / "examples"
_EX.mkdir(exist_ok=True)
for nb in sorted((ROOT / "examples").glob("*.ipynb")):
    if not (_EX / nb.name).exists() or (_EX / nb.name).read_bytes() != nb.read_bytes():
        shutil.copyfile(nb, _EX / nb.name)
write_api_pages(HERE / "reference")


def _check_docstring(app, what, name, obj, options, lines):
    """A public name without a docstring is a build warning (an error under -W); docstrings render as written.

    The docstrings are plain text laid out for ``help()`` (aligned field tables, equations in ASCII), not
    reStructuredText: shown as a literal block they keep their layout and cannot break the build.
    """
    from sphinx.util import logging

    if name.startswith("semifoot_gen.") and not any(line.strip() for line in lines):
        if name.count(".") == 1 or what in ("class", "function"):
            logging.getLogger(__name__).warning(f"the public name {name} has no docstring")
        return
    text = [line.rstrip() for line in lines]
    lines[:] = ["::", ""] + ["    " + line if line else "" for line in text] + [""]


def setup(app):
    app.connect("autodoc-process-docstring", _check_docstring)

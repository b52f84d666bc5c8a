"""The notebooks of examples/: stored without outputs, and each runs top to bottom.

Each notebook is executed with nbclient in a fresh ``python3`` kernel of this
interpreter (ipykernel), in a temporary folder; an error in any cell fails the
test with the notebook, the cell and the traceback.  Open them with
``.venv/bin/jupyter lab examples/``.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
NOTEBOOKS = sorted(EXAMPLES.glob("*.ipynb"))
EXPECTED = {"01_heel_strike_dissipation", "02_walking_with_round_feet", "03_kneed_biped", "04_atlas_slice",
            "05_foot_shape"}
CELL_TIMEOUT = 300  # s: a cold numba cache compiles the walking kernels inside the first cell that walks


def test_the_examples_are_there():
    assert EXPECTED <= {p.stem for p in NOTEBOOKS}, f"missing notebooks in {EXAMPLES}: {EXPECTED - {p.stem for p in NOTEBOOKS}}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_is_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    dirty = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and (c.get("outputs") or c.get("execution_count") is not None)]
    assert not dirty, (f"{path.name}: cells {dirty} carry outputs or execution counts; strip them, e.g. "
                       f"`.venv/bin/jupyter nbconvert --clear-output --inplace examples/{path.name}`")
    assert not any(c.cell_type == "code" and c.get("attachments") for c in nb.cells)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path):
    nbclient = pytest.importorskip("nbclient")
    from nbclient.exceptions import CellExecutionError

    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    t0 = time.perf_counter()
    try:
        client.execute()
    except CellExecutionError as exc:
        pytest.fail(f"{path.name} fails: {exc}", pytrace=False)
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, f"{path.name}: {errors[0].get('ename')}: {errors[0].get('evalue')}"
    print(f"{path.name}: {time.perf_counter() - t0:.1f} s")

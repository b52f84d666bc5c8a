"""Gait atlases: against gait_map, SIGKILL and resume, one worker vs two, refusals, bad axes.

Every run here is tiny (12 points, chunks of one row of 4) so the file stays well under a
minute and a half on a loaded two-core machine; the runs that need a cluster start their own
embedded LocalCluster.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from semifoot_gen import CompassParams, InputError, ParameterError, UVPDW, atlas, gait_map, open_atlas

# gait_map's options, written out here (not imported) so both sides get exactly these

# gait_map's options, written out here (not imported) so both sides get exactly these
OPTS = dict(rtol=1e-10, atol=1e-12, tol=1e-9, settle_steps=10)
R = [0.0, 0.3, 0.6]
PHI = [0.005, 0.015, 0.03, 0.045]
AXES = {"R": R, "phi": PHI}
CHUNK = (1, 4)  # one row per chunk: 3 chunks
FIELDS = ("period", "step_length", "speed", "alpha", "energy_loss", "max_multiplier", "residual", "balance_residual")


def _run(store, **kw):
    return atlas(CompassParams(), UVPDW(phi=0.015), AXES, store, chunk=CHUNK, progress=False, **{**OPTS, **kw})


def assert_same_dataset(a, b):
    """Every coordinate and variable equal (NaN == NaN), the same attributes."""
    assert sorted(a.variables) == sorted(b.variables)
    for name in a.variables:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert a.attrs == b.attrs


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted atlas on one worker."""
    path = tmp_path_factory.mktemp("atlas") / "ref.zarr"
    return path, _run(path, workers=1).load()


def test_atlas_equals_gait_map_point_by_point(reference):
    _, ds = reference
    m = gait_map(CompassParams(), R, PHI, progress=False, workers=2, **OPTS)
    np.testing.assert_array_equal(ds.R.values, m.R)
    np.testing.assert_array_equal(ds.phi.values, m.phi)
    np.testing.assert_array_equal(ds.status.values, m.status)
    np.testing.assert_array_equal(ds.exists.values, m.exists)
    np.testing.assert_array_equal(ds.stable.values, m.stable)
    np.testing.assert_array_equal(ds.state.values, m.state)
    for k in FIELDS:
        np.testing.assert_array_equal(ds[k].values, getattr(m, k), err_msg=k)
    # the grid must exercise both outcomes, or the comparison proves little
    assert 0 < int(m.exists.sum()) < m.exists.size
    # the stored multipliers are the ones whose largest modulus gait_map reports
    mult = ds.multipliers_real.values + 1j * ds.multipliers_imag.values
    have = m.exists
    np.testing.assert_allclose(np.abs(mult[have]).max(axis=-1), m.max_multiplier[have], rtol=1e-15)
    assert np.all(np.isnan(mult[~have].real))


def test_store_records_units_parameters_and_versions(reference):
    _, ds = reference
    assert ds.R.attrs["units"] == "m" and ds.phi.attrs["units"] == "rad"
    assert ds.speed.attrs["units"] == "m/s" and ds.energy_loss.attrs["units"] == "J"
    assert ds.attrs["model"] == "CompassParams" and '"m_H": 10.0' in ds.attrs["params"]
    assert '"type": "UVPDW"' in ds.attrs["controller"] and '"tol": 1e-09' in ds.attrs["find_options"]
    for pkg in ('"semifoot_gen"', '"dask"', '"zarr"', '"xarray"', '"numba"'):
        assert pkg in ds.attrs["versions"]
    np.testing.assert_array_equal(ds.chunk_writes.values, np.ones((3, 1)))
    assert ds.sel(R=0.3, phi=0.015).speed.values == ds.speed.values[1, 1]  # xarray selection on the axes


def test_two_workers_equal_one(reference, tmp_path):
    _, one = reference
    two = _run(tmp_path / "two.zarr", workers=2)
    assert_same_dataset(one, two)


KILLED_RUN = """
import sys
from semifoot_gen import CompassParams, UVPDW, atlas
atlas(CompassParams(), UVPDW(phi=0.015), {axes!r}, sys.argv[1], chunk={chunk!r}, progress=False, workers=1, **{opts!r})
"""


def _chunks_done(path):
    from semifoot_gen.atlases import chunks_done

    try:
        return chunks_done(path)[0]
    except Exception:  # noqa: BLE001  (not created yet)
        return 0


def test_sigkill_then_resume_gives_the_uninterrupted_dataset(reference, tmp_path):
    _, ref = reference
    path = tmp_path / "killed.zarr"
    code = textwrap.dedent(KILLED_RUN.format(axes=AXES, chunk=CHUNK, opts=OPTS))
    proc = subprocess.Popen([sys.executable, "-c", code, str(path)], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while _chunks_done(path) < 1 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)  # the run and its cluster (scheduler, nanny, worker)
    proc.wait()
    done = _chunks_done(path)
    assert 1 <= done < 3, f"the kill came too late or too early: {done} of 3 chunks done"
    killed = open_atlas(path)  # the store is valid after the kill
    assert (killed.status.values != "").sum() >= 4
    resumed = _run(path, workers=1)
    assert_same_dataset(ref, resumed)  # chunk_writes == 1 everywhere: no chunk was completed twice


def test_store_with_other_settings_is_refused(reference):
    path, _ = reference
    before = open_atlas(path).load()
    with pytest.raises(InputError, match=r"params\.m_H: 10\.0 in the store, 12\.0 now"):
        atlas(CompassParams(m_H=12.0), UVPDW(phi=0.015), AXES, path, chunk=CHUNK, progress=False, **OPTS)
    with pytest.raises(InputError, match=r"axes\.phi"):
        atlas(CompassParams(), UVPDW(phi=0.015), {"R": R, "phi": PHI[:3] + [0.05]}, path, chunk=CHUNK, progress=False, **OPTS)
    with pytest.raises(InputError, match=r"find\.tol: 1e-09 in the store, 1e-10 now"):
        atlas(CompassParams(), UVPDW(phi=0.015), AXES, path, chunk=CHUNK, progress=False, **{**OPTS, "tol": 1e-10})
    with pytest.raises(InputError, match=r"chunk"):
        atlas(CompassParams(), UVPDW(phi=0.015), AXES, path, chunk=2, progress=False, **OPTS)
    assert_same_dataset(before, open_atlas(path))


@pytest.mark.parametrize("axes, error, words", [
    ({"Rr": [0.1, 0.2]}, InputError, "unknown axis 'Rr'"),
    ({"R": []}, InputError, "axis R: no values"),
    ({"R": [0.1, float("nan")]}, InputError, "axis R: value nan at index 1 is not finite"),
    ({"R": [0.1], "phi": [0.01], "m_H": [10.0], "a": [0.5], "m": [5.0]}, InputError, "1 to 4 axes; got 5"),
    ({}, InputError, "1 to 4 axes; got 0"),
    ({"R": (0.0, 0.5, 0)}, InputError, "num >= 1"),
    ({"R": [0.1, 0.1]}, InputError, "repeated values"),
    ({"R": "0:1:3"}, InputError, "give a list"),
    ({"R": [[0.1, 0.2]]}, InputError, "1-D"),
    ({"R": [0.2, 1.5]}, ParameterError, "axis R=1.5"),
    ({"phi": [0.01, 1.0]}, ParameterError, "axis phi=1.0"),
])
def test_bad_axes_are_refused_with_the_reason(tmp_path, axes, error, words):
    with pytest.raises(error) as info:
        atlas(CompassParams(), UVPDW(phi=0.015), axes, tmp_path / "x.zarr", progress=False)
    assert words in str(info.value)
    assert not (tmp_path / "x.zarr").exists()


def test_bad_options_are_refused(tmp_path):
    with pytest.raises(InputError, match="unknown find_gait option tolerance"):
        atlas(CompassParams(), UVPDW(phi=0.015), {"R": [0.3]}, tmp_path / "x.zarr", progress=False, tolerance=1e-9)
    with pytest.raises(InputError, match="do not pass guess"):
        atlas(CompassParams(), UVPDW(phi=0.015), {"R": [0.3]}, tmp_path / "x.zarr", progress=False, guess=[0, 0, 0, 0])
    with pytest.raises(InputError, match="chunk"):
        atlas(CompassParams(), UVPDW(phi=0.015), {"R": [0.3]}, tmp_path / "x.zarr", progress=False, chunk=(1, 2))


def test_an_invalid_point_is_recorded_not_fatal():
    """a < l fails only for one combination of the two axes: that point gets the reason, the others gaits."""
    from semifoot_gen.atlases.points import run_chunk
    from semifoot_gen.atlases.spec import make_spec

    spec = make_spec(CompassParams(R=0.3), UVPDW(phi=0.015), {"a": [0.5, 0.7], "l": [1.0, 0.6]}, None, {})
    out = run_chunk(spec, (0, 0), {"state": 4, "multiplier": 3})["arrays"]
    assert out["status"][1, 1].startswith("invalid:") and "a=0.7" in out["status"][1, 1]
    assert not out["exists"][1, 1] and np.isnan(out["speed"][1, 1])
    assert out["status"][0, 0] == "converged" and out["exists"][0, 0]  # Table I with R = 0.3, phi = 0.015


def test_cli_resume_summary_plot_and_errors(reference, tmp_path, capsys):
    from semifoot_gen.cli import main as cli

    path, ds = reference
    argv = ["atlas", "--axis", "R=0,0.3,0.6", "--axis", "phi=0.005,0.015,0.03,0.045", "--store", str(path)]
    # different chunking from the CLI (default chunk): refused with the reason, exit 2, one line
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "chunk" in err and "\n" not in err
    assert cli.main(argv + ["--chunk", "4"]) == 0  # the same atlas: nothing left to compute, no cluster started
    assert "12 points (3 x 4: R x phi), " in capsys.readouterr().out
    from test_cli_plots import assert_nontrivial_png

    assert cli.main(argv + ["--chunk", "4", "-q", "--plot", str(tmp_path / "a.png")]) == 0  # --plot: the stability maps
    assert_nontrivial_png(tmp_path / "a.png")
    png = tmp_path / "m.png"
    assert cli.main(["atlas-plot", "--store", str(path), "--x", "phi", "--y", "R", "--out", str(png)]) == 0
    assert png.stat().st_size > 10_000
    assert cli.main(["atlas-plot", "--store", str(path), "--x", "phi", "--y", "gamma", "--out", str(png)]) == 2
    assert "not an axis" in capsys.readouterr().err
    assert cli.main(["atlas", "--axis", "R=0:1:x", "--store", str(tmp_path / "y.zarr")]) == 2
    assert cli.main(["atlas", "--axis", "q=0:1:2", "--store", str(tmp_path / "y.zarr")]) == 2
    assert "unknown axis 'q'" in capsys.readouterr().err

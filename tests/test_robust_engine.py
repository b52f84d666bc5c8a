"""MFPT transition rows and basin cells on the atlas engine: the same numbers as in process, resume, refusal,
a failing cell recorded, the CLI's --store.

The reference of each engine run is the same call in process (store=None): the rows and cells are
independent, so the chunking on the workers must not change a single bit.  Everything is tiny (tens of
mesh states, a 5 x 5 basin) and one single-process LocalCluster serves the whole module.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from semifoot_gen import CompassParams, InputError, Passive, find_gait
from semifoot_gen.analysis.basin import FAILED, basin
from semifoot_gen.analysis.mfpt import mfpt
from semifoot_gen.analysis.terrain import height_terrain, slope_terrain

P = CompassParams(gamma=math.radians(3.0), R=0.3)
CHAIN = dict(mesh=(6,), nodes=3, box_walks=8, box_steps=3)  # up to 18 mesh states (6 per layer), chunks of 5
BASIN = dict(plane=("theta1", "dtheta1"), grid=(5, 5), max_steps=40)


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    import dask

    with dask.config.set({"distributed.worker.profile.enabled": False}):
        cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0")
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def _marker(store):
    import zarr

    return np.asarray(zarr.open_group(str(store), mode="r")["chunk_writes"][...])


def test_mfpt_on_the_engine_equals_in_process_resumes_one_chunk_and_refuses_another_problem(client, tmp_path):
    import zarr

    T = height_terrain(0.005)
    ref = mfpt(P, Passive(), T, **CHAIN)
    store = tmp_path / "rows.zarr"
    got = mfpt(P, Passive(), T, **CHAIN, store=store, client=client, chunk=5)
    assert got.method == "step_map" and got.store == str(store) and got.failed == 0
    assert got.mfpt == ref.mfpt and got.mfpt_metastable == ref.mfpt_metastable and got.convergence == ref.convergence
    assert np.array_equal(got.qsd, ref.qsd)
    n = -(-len(got.layers) // 5)
    assert n >= 3 and list(_marker(store)) == [1] * n
    # a chunk lost (its marker reset, its weights overwritten): only that chunk is recomputed, to the same numbers
    g = zarr.open_group(str(store), mode="r+")
    g["chunk_writes"][1] = 0
    g["weight"][5:10] = 0.5
    again = mfpt(P, Passive(), T, **CHAIN, store=store, client=client, chunk=5)
    assert list(_marker(store)) == [1] * n  # chunk 1 written again (0 -> 1); a rewritten chunk would count 2
    assert np.all(zarr.open_group(str(store), mode="r")["weight"][5:10] != 0.5)
    assert again.mfpt == ref.mfpt and np.array_equal(again.qsd, ref.qsd)
    with pytest.raises(InputError, match=r"problem\.sigma: 0\.005 in the store, 0\.006 now"):
        mfpt(P, Passive(), height_terrain(0.006), **CHAIN, store=store, client=client, chunk=5)
    with pytest.raises(InputError, match=r"chunk: \[5\] in the store, \[4\] now"):
        mfpt(P, Passive(), T, **CHAIN, store=store, client=client, chunk=4)


def test_in_process_threads_give_the_same_rows():
    ref = mfpt(P, Passive(), height_terrain(0.005), **CHAIN)
    two = mfpt(P, Passive(), height_terrain(0.005), **CHAIN, workers=2, chunk=4)
    assert two.mfpt == ref.mfpt and two.convergence == ref.convergence and np.array_equal(two.qsd, ref.qsd)


def test_a_failing_cell_is_recorded_and_the_sweep_goes_on(tmp_path, monkeypatch):
    """A cell whose walk raises: status names the error, outcome FAILED, every other cell as without the fault."""
    import semifoot_gen.analysis.basin_walk as BW
    from dask.distributed import Client, LocalCluster

    gait = find_gait(P, Passive())
    ref = basin(P, Passive(), gait, **BASIN)
    bad = ref.cell_state((0, 3))
    walk = BW._walk

    def faulty(eng, X, *args):
        if any(np.array_equal(x, bad) for x in X):
            raise FloatingPointError("injected fault")
        return walk(eng, X, *args)

    monkeypatch.setattr(BW, "_walk", faulty)
    # threads in this process: the workers see the injected fault
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster, \
            Client(cluster) as c:
        got = basin(P, Passive(), gait, **BASIN, store=tmp_path / "b.zarr", client=c, chunk=4)
    assert got.status[0, 3] == "error: FloatingPointError: injected fault" and got.outcome[0, 3] == FAILED
    assert got.failed == 1
    mask = np.ones(got.outcome.shape, bool)
    mask[0, 3] = False
    assert np.array_equal(got.outcome[mask], ref.outcome[mask]) and np.array_equal(got.steps[mask], ref.steps[mask])
    assert set(got.status[mask]) <= {"fell", "reached the gait", "step limit"}


def test_a_failing_mfpt_row_is_recorded_and_counted_as_a_fall():
    from semifoot_gen.analysis.chain_rows import rows

    class Problem:  # a chain with one image per state, x -> x / 2 with probability 0.9; it raises at x = 3
        q = 1

        def transitions(self, states, layers):
            if np.any(states[:, 0] == 3.0):
                raise ZeroDivisionError("cannot step from 3")
            return states[:, None, :] / 2, np.zeros((len(states), 1), np.int64), np.full((len(states), 1), 0.9), \
                np.ones(len(states))

    out = rows(Problem(), np.array([[1.0], [3.0], [4.0]]), np.zeros(3))
    assert list(out["status"]) == ["ok", "error: ZeroDivisionError: cannot step from 3", "ok"]
    assert out["weight"][:, 0].tolist() == [0.9, 0.0, 0.9] and out["landed"].tolist() == [1.0, 0.0, 1.0]
    assert out["target"][:, 0, 0].tolist() == [0.5, 0.0, 2.0]


def test_cli_store_for_basin_and_mfpt(client, tmp_path):
    import json

    from semifoot_gen.analysis.mfpt import mfpt as direct
    from semifoot_gen.cli.main import main as cli
    from semifoot_gen.models.rimless.params import RimlessParams

    addr = client.scheduler_info()["address"]
    out, store = tmp_path / "b.json", tmp_path / "b.zarr"
    assert cli(["basin", "--model", "compass", "--controller", "passive", "-p", "gamma=0.05", "--grid", "5",
                "--max-steps", "40", "--store", str(store), "--scheduler", addr, "-q", "-o", str(out)]) == 0
    rec = json.loads(out.read_text())["data"]
    p = CompassParams(gamma=0.05)
    ref = basin(p, Passive(), find_gait(p, Passive()), plane=(0, 1), grid=(5, 5), max_steps=40)
    assert rec["store"] == str(store) and rec["outcome"] == ref.outcome.tolist() and rec["failed"] == 0
    assert list(_marker(store)) == [1]
    assert cli(["basin", "--model", "compass", "--controller", "passive", "-p", "gamma=0.05", "--grid", "6",
                "--max-steps", "40", "--store", str(store), "--scheduler", addr, "-q"]) == 2  # another slice: refused
    with pytest.raises(InputError, match=r"problem\.grid: \[5, 5\] in the store, \[6, 6\] now"):
        basin(p, Passive(), find_gait(p, Passive()), plane=(0, 1), grid=(6, 6), max_steps=40, store=store)
    out, store = tmp_path / "m.json", tmp_path / "m.zarr"
    assert cli(["mfpt", "--model", "rimless", "-p", "gamma=0.12", "--sigma", "0.05", "--mesh", "40", "--chunk", "16",
                "--store", str(store), "--scheduler", addr, "-q", "-o", str(out)]) == 0
    rec = json.loads(out.read_text())["data"]
    assert rec["method"] == "exact" and rec["mfpt"] == direct(RimlessParams(gamma=0.12), Passive(),
                                                              slope_terrain(0.05), 40).mfpt
    assert list(_marker(store)) == [1] * 5  # 10 + 20 + 40 mesh states in chunks of 16
    assert cli(["mfpt", "--model", "rimless", "--sigma", "0.05", "--scheduler", addr]) == 2  # no --store

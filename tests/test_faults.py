"""Faults, not bad input: killed workers, full disks, torn files and caches, two writers, SIGTERM.

Every case compares against an undisturbed run of the same work (the reference fixtures).  The
grids are tiny: one atlas of 3 x 6 points in chunks of one row, sweeps of a few thousand points.
A tmpfs is mounted for the disk-full and read-only cases (root / CAP_SYS_ADMIN; skipped with the
reason where mounting is refused).  The SIGTERM cases wait until the process has installed its
handler (the SIGTERM bit of SigCgt in /proc/PID/status), then a random delay per seed.
"""

from __future__ import annotations

import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import threading
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fault_tasks
from semifoot_gen import CompassParams, GaitMap, InputError, UVPDW, acceleration, atlas, open_atlas, sv_sweep
from semifoot_gen.reporting import checksums, outputs

CLI = [sys.executable, "-m", "semifoot_gen.cli.main"]
R = [0.0, 0.3, 0.6]
PHI = [0.005, 0.01, 0.015, 0.02, 0.03, 0.045]
ATLAS_ARGS = ["atlas", "--axis", "R=" + ",".join(map(str, R)), "--axis", "phi=" + ",".join(map(str, PHI)),
              "--chunk", "6", "--workers", "2"]
TEMP_MARKS = (".tmp", ".partial", ".semifoot-probe.", ".tmp-")


def semifoot(*argv, env=None, **kw):
    return subprocess.Popen([*CLI, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, env={**os.environ, **(env or {})}, **kw)


def finish(proc, timeout=180):
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err


def temporaries(folder: Path) -> list:
    return [p.name for p in Path(folder).rglob("*") if any(m in p.name for m in TEMP_MARKS)]


def assert_same_atlas(a, b, recomputed=()):
    """Every variable equal (NaN == NaN); each chunk written once, except the ``recomputed`` ones (twice)."""
    assert sorted(a.variables) == sorted(b.variables)
    for name in a.variables:
        if name != "chunk_writes":
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    want = np.ones(b.chunk_writes.shape, int)
    for idx in recomputed:
        want[idx] = 2
    np.testing.assert_array_equal(b.chunk_writes.values, want)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The undisturbed atlas, through the command line (the same settings as every disturbed run here)."""
    path = tmp_path_factory.mktemp("ref") / "ref.zarr"
    rc, _, err = finish(semifoot(*ATLAS_ARGS, "-q", "--store", str(path)))
    assert rc == 0, err
    return path, open_atlas(path).load()


def handler_installed(pid: int) -> bool:
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    caught = int(next(line.split()[1] for line in text.splitlines() if line.startswith("SigCgt:")), 16)
    return bool(caught & (1 << (signal.SIGTERM - 1)))


def session_processes(sid: int, grace: float = 3.0) -> list:
    """PIDs still in session ``sid`` after up to ``grace`` s (multiprocessing's resource tracker exits on its own)."""
    deadline = time.monotonic() + grace
    while True:
        out = []
        for pid in map(int, filter(str.isdigit, os.listdir("/proc"))):
            try:
                state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
                if os.getsid(pid) == sid and state != "Z":
                    out.append(pid)
            except OSError:
                pass
        if not out or time.monotonic() > deadline:
            return out
        time.sleep(0.1)


def sigterm(proc, delay: float):
    """SIGTERM ``delay`` s after the handler is in place; (returncode, seconds to exit, stderr)."""
    deadline = time.monotonic() + 120
    while not handler_installed(proc.pid) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(delay)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, time.monotonic() - t0, err


# ------------------------------------------------------------------ the two bad inputs
def test_acceleration_names_u_H_and_its_shape():
    p = CompassParams()
    with pytest.raises(InputError, match=r"u_H .*shape \(3,\).*got shape \(2,\)"):
        acceleration(p, np.zeros((3, 2)) + [0.1, -0.1], np.zeros((3, 2)), u_H=[1, 2])
    with pytest.raises(InputError, match=r"u_H.*one state.*got shape \(2,\)"):
        acceleration(p, [0.1, -0.1], [0.0, 0.0], u_H=[1, 2])
    with pytest.raises(InputError, match="u_H is not finite"):
        acceleration(p, [0.1, -0.1], [0.0, 0.0], u_H=np.nan)
    # the accepted forms agree with one another: one torque per row equals the rows one by one
    th, dth = np.array([[0.1, -0.1], [0.2, -0.2], [0.05, 0.0]]), np.zeros((3, 2))
    rows = acceleration(p, th, dth, u_H=[1.0, 2.0, 3.0])
    np.testing.assert_array_equal(rows[1], acceleration(p, th[1], dth[1], u_H=2.0))


def test_sv_sweep_refuses_a_huge_grid_with_the_estimate_before_allocating():
    big = np.linspace(0, 1, 10**7)
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=r"sv_sweep: the R x alpha grid: 100,000,000,000,000 points need about .* GiB"):
        sv_sweep(CompassParams(), R=big, alpha=np.linspace(0, 0.6, 10**7))
    assert time.perf_counter() - t0 < 5  # refused from the sizes, not after filling 728 TiB
    from semifoot_gen import ConvexFootParams, shape_sweep, continuation
    from semifoot_gen.atlases.spec import make_spec

    with pytest.raises(InputError, match="shape_sweep: the e x alpha grid.*GiB"):
        shape_sweep(ConvexFootParams(rho0=0.4), {"e": big, "alpha": big})
    with pytest.raises(InputError, match="continuation: the R values.*GiB"):
        continuation(CompassParams(), UVPDW(phi=0.015), "R", np.broadcast_to(0.1, (10**13,)))
    with pytest.raises(InputError, match="the atlas grid.*GiB"):
        make_spec(CompassParams(), UVPDW(phi=0.015), {"R": big, "phi": big})


# ------------------------------------------------------------------ SIGTERM
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sigterm_stops_a_sweep_and_a_gait_map_keeping_the_old_file(tmp_path, seed):
    rng = np.random.default_rng(seed)
    for argv, out in ((["sweep", "-q", "--R", "0:1:4001", "--alpha", "0:0.6:2001"], "s.npz"),
                      (["gait-map", "-q", "--R", "0:0.6:7", "--phi", "0.005:0.045:9"], "m.npz")):
        target = tmp_path / out
        old = outputs.save_npz(target, {"old": np.arange(3.0)}, {"kind": "old"}).read_bytes()
        proc = semifoot(*argv, "-o", str(target))
        rc, secs, err = sigterm(proc, float(rng.uniform(0.0, 1.5)))
        if rc in (0, -signal.SIGTERM) and not err:  # done before the signal (or just after its last step)
            outputs.load_npz(target)  # then the new file is complete and verifies
            continue
        assert rc == 143 and "terminated (SIGTERM)" in err and err.strip().count("\n") == 0, err
        assert secs < 2.0, f"{argv[0]} took {secs:.2f} s to stop"
        assert target.read_bytes() == old and temporaries(tmp_path) == []
        assert session_processes(proc.pid) == []


@pytest.mark.parametrize("seed", [4])
def test_sigterm_stops_an_atlas_within_2_s_and_a_rerun_resumes(reference, tmp_path, seed):
    _, ref = reference
    store = tmp_path / "a.zarr"
    proc = semifoot(*ATLAS_ARGS, "-q", "--store", str(store))
    rc, secs, err = sigterm(proc, float(np.random.default_rng(seed).uniform(0.5, 8.0)))
    assert rc in (143, 0), err  # 0: the run finished before the signal (the resume below then has nothing to do)
    if rc == 143:
        assert "terminated (SIGTERM)" in err and err.strip().count("\n") == 0, err
        assert secs < 2.0, f"atlas took {secs:.2f} s to stop"
    assert session_processes(proc.pid) == []  # the cluster's workers are gone too
    assert temporaries(tmp_path) == []
    if store.exists():
        open_atlas(store)  # what is there verifies
    rc, _, err = finish(semifoot(*ATLAS_ARGS, "-q", "--store", str(store)))
    assert rc == 0, err
    assert_same_atlas(ref, open_atlas(store).load())


@pytest.mark.parametrize("seed", [5, 6])
def test_sigterm_stops_a_paper_run_its_workers_and_leaves_no_partial_file(tmp_path, seed):
    out = tmp_path / "paper"
    proc = semifoot("paper", "--quick", "--out", str(out))
    rc, secs, err = sigterm(proc, float(np.random.default_rng(seed).uniform(0.5, 4.0)))
    assert rc == 143 and "terminated (SIGTERM)" in err and err.strip().count("\n") == 0, err
    assert secs < 2.0, f"paper took {secs:.2f} s to stop"
    assert session_processes(proc.pid) == [] and temporaries(tmp_path) == []
    assert not (out / checksums.RECORD).exists()  # no completion record: the folder is not a finished run
    for f in out.rglob("*.npz"):
        outputs.load_npz(f)  # every file that is there is complete and verifies


def test_sigterm_stops_the_report_pool_and_its_workers(tmp_path):
    code = ("import sys; sys.path.insert(0, %r); import fault_tasks; from semifoot_gen import _signals; "
            "from semifoot_gen.reporting.tasks import run_tasks\n"
            "with _signals.terminate_as_interrupt():\n"
            "    run_tasks([(k, fault_tasks.square_sum, {'n': k, 'pid_dir': %r, 'hold': 60}) for k in (3, 4)], "
            "workers=2, progress=False)\n") % (str(Path(__file__).parent), str(tmp_path))
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while len(list(tmp_path.glob("*.*"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    workers = [int(p.read_text()) for p in tmp_path.glob("*.*")]
    rc, secs, err = sigterm(proc, 0.0)
    assert "Terminated" in err and secs < 2.0
    time.sleep(0.5)
    assert [pid for pid in workers if Path(f"/proc/{pid}").exists()] == []


# ------------------------------------------------------------------ worker deaths
def test_a_killed_report_worker_is_replaced_and_its_task_rerun(tmp_path, capsys):
    from semifoot_gen.reporting.tasks import run_tasks

    tasks = [(n, fault_tasks.square_sum, {"n": n, "pid_dir": str(tmp_path), "hold": 3.0}) for n in (10, 20, 30)]
    undisturbed = {n: (n - 1) * n * (2 * n - 1) // 6 for n in (10, 20, 30)}  # the closed form

    def kill_first_worker():
        deadline = time.monotonic() + 120
        while not list(tmp_path.glob("*.*")) and time.monotonic() < deadline:
            time.sleep(0.05)
        os.kill(int(sorted(tmp_path.glob("*.*"))[0].read_text()), signal.SIGKILL)

    killer = threading.Thread(target=kill_first_worker)
    killer.start()
    results = run_tasks(tasks, workers=2, progress=False)
    killer.join()
    assert results == undisturbed
    assert "a worker process died" in capsys.readouterr().err


def test_report_workers_that_always_die_end_in_one_worker_error():
    from semifoot_gen.errors import WorkerError
    from semifoot_gen.reporting.tasks import MAX_POOL_RESTARTS, run_tasks

    with pytest.raises(WorkerError, match=f"died {MAX_POOL_RESTARTS + 1} times.*unfinished tasks: a"):
        run_tasks([("a", fault_tasks.suicide, {"n": 1}), ("b", fault_tasks.square_sum, {"n": 3})], workers=2,
                  progress=False)


def worker_pids(pid: int) -> list:
    import psutil

    return [c.pid for c in psutil.Process(pid).children(recursive=True) if "spawn_main" in " ".join(c.cmdline())]


def chunks_done(store: Path) -> int:
    """Completed chunks of a store being written (0 before it exists)."""
    import zarr

    try:
        return int(np.count_nonzero(zarr.open_array(str(store / "chunk_writes"), mode="r", zarr_format=2)[...]))
    except Exception:  # noqa: BLE001  (not created yet, or its metadata half-written)
        return 0


def _kill_a_worker_once_chunks_run(proc, store, every=False):
    """SIGKILL one worker (``every``: all) right after the first chunk is in: the other chunks run or wait then."""
    deadline = time.monotonic() + 180
    while chunks_done(store) < 1 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    pids = worker_pids(proc.pid)
    assert pids and chunks_done(store) < 3, "no worker process left to kill, or the run was over"
    for pid in pids if every else pids[:1]:  # every worker: whichever runs a chunk now loses it
        os.kill(pid, signal.SIGKILL)


def test_a_killed_dask_worker_changes_nothing_and_a_second_writer_is_refused(reference, tmp_path):
    _, ref = reference
    store = tmp_path / "k.zarr"
    proc = semifoot(*ATLAS_ARGS, "--store", str(store), env={"SEMIFOOT_LIVENESS_SECONDS": "1"})
    _kill_a_worker_once_chunks_run(proc, store)
    second = semifoot(*ATLAS_ARGS, "-q", "--store", str(store))
    rc2, _, err2 = finish(second, timeout=60)
    rc, _, err = finish(proc)
    assert rc == 0, err
    assert rc2 == 2 and f"PID {proc.pid}" in err2 and err2.strip().count("\n") == 0, err2
    assert "nothing finished for" in err and "waiting for" in err  # liveness (compilation or chunks)
    assert_same_atlas(ref, open_atlas(store).load())  # each chunk written once, the numbers unchanged


def test_when_the_workers_keep_dying_one_line_then_a_rerun_resumes(reference, tmp_path):
    _, ref = reference
    store = tmp_path / "d.zarr"
    # no retries allowed: the first worker death ends the run (as when every retry dies)
    proc = semifoot(*ATLAS_ARGS, "-q", "--store", str(store), env={"DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0"})
    _kill_a_worker_once_chunks_run(proc, store, every=True)
    rc, _, err = finish(proc)
    assert rc == 1 and "worker processes running it died" in err and "rerun to resume" in err, err
    assert err.strip().count("\n") == 0, err
    rc, _, err = finish(semifoot(*ATLAS_ARGS, "-q", "--store", str(store)))
    assert rc == 0, err
    assert_same_atlas(ref, open_atlas(store).load())


# ------------------------------------------------------------------ damaged files
def test_a_truncated_or_overwritten_chunk_is_refused_and_recomputed(reference, tmp_path):
    ref_path, ref = reference
    store = tmp_path / "c.zarr"
    shutil.copytree(ref_path, store)
    victim = store / "period" / "1.0"
    victim.write_bytes(victim.read_bytes()[:10])  # truncated
    (store / "speed" / "2.0").write_bytes((store / "speed" / "1.0").read_bytes())  # overwritten with valid data
    with pytest.raises(InputError, match=r"chunk \(1, 0\) does not verify"):
        open_atlas(store)
    rc, _, err = finish(semifoot(*ATLAS_ARGS, "-q", "--store", str(store)))
    assert rc == 0, err
    assert "chunk (1, 0)" in err and "chunk (2, 0)" in err and "recomputing" in err
    assert_same_atlas(ref, open_atlas(store).load(), recomputed=[(1, 0), (2, 0)])


def test_damaged_output_files_are_refused_naming_them(tmp_path):
    m = GaitMap(R=np.array([0.1]), phi=np.array([0.01]), exists=np.ones((1, 1), bool),
                stable=np.ones((1, 1), bool), status=np.array([["converged"]]), state=np.zeros((1, 1, 4)),
                **{k: np.full((1, 1), 0.5) for k in ("period", "step_length", "speed", "alpha", "energy_loss",
                                                     "max_multiplier", "residual", "balance_residual")})
    good = tmp_path / "m.npz"
    m.save(good)
    assert GaitMap.load(good).period[0, 0] == 0.5
    cut = tmp_path / "cut.npz"
    cut.write_bytes(good.read_bytes()[:-200])
    with zipfile.ZipFile(good) as zf:
        members = {n: zf.read(n) for n in zf.namelist()}
    members["period.npy"] = members["speed.npy"].replace(b"\x00\x00\x00\x00\x00\x00\xe0?", b"\x00" * 8)
    edited = tmp_path / "edited.npz"
    with zipfile.ZipFile(edited, "w") as zf:
        for n, b in members.items():
            zf.writestr(n, b)
    for bad in (cut, edited):
        with pytest.raises(InputError, match=f"{bad.name}.*(does not verify|is not a zip file)"):
            GaitMap.load(bad)
        with pytest.raises(InputError, match="does not verify"):
            outputs.load_npz(bad)
    js = outputs.save_json(tmp_path / "claims.json", [{"id": "a", "verdict": "holds", "value": 1.5}], {"kind": "claims"})
    js.write_text(js.read_text().replace('"holds"', '"fails"'))  # edited by hand
    with pytest.raises(InputError, match="claims.json does not verify"):
        outputs.load_json(js)
    csv = outputs.save_csv(tmp_path / "s.csv", {"a": [1.0, 2.0]}, {"kind": "t"})
    csv.write_text(csv.read_text()[:-4])
    with pytest.raises(InputError, match="s.csv does not verify"):
        outputs.load_csv_meta(csv)
    folder = tmp_path / "paper"
    outputs.save_text(folder / "README.md", "index\n")
    outputs.save_npz(folder / "data" / "x.npz", {"x": np.arange(3)}, {"kind": "x"})
    outputs.write_record(folder)
    assert checksums.verify_folder(folder) == []
    (folder / "README.md").write_text("edited\n")
    assert checksums.verify_folder(folder) == [f"{folder / 'README.md'} does not verify (changed after it was written)"]


# ------------------------------------------------------------------ full disk, read-only folder
@pytest.fixture
def small_disk(tmp_path):
    disk = tmp_path / "disk"
    disk.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(disk)], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"mounting a tmpfs is not allowed here ({r.stderr.strip()}); needs root or CAP_SYS_ADMIN")
    yield disk
    subprocess.run(["umount", "-l", str(disk)], capture_output=True)


def fill(disk: Path, leave: int) -> Path:
    filler = disk / "filler"
    st = os.statvfs(disk)
    free = st.f_bavail * st.f_frsize
    with open(filler, "wb") as f:
        try:
            f.write(b"\1" * max(0, free - leave))
        except OSError:
            pass
    return filler


SWEEP = ["sweep", "-q", "--R", "0:1:101", "--alpha", "0:0.6:301"]  # about 0.5 MB of singular values


def test_a_full_disk_or_read_only_folder_fails_in_one_line_and_keeps_the_old_file(small_disk, tmp_path):
    undisturbed = tmp_path / "ref.npz"
    assert finish(semifoot(*SWEEP, "-o", str(undisturbed)))[0] == 0
    target = small_disk / "s.npz"
    old = outputs.save_npz(target, {"old": np.arange(3.0)}, {"kind": "old"}).read_bytes()
    filler = fill(small_disk, 200_000)  # room for the probe, not for the file
    rc, _, err = finish(semifoot(*SWEEP, "-o", str(target)))
    assert rc == 1 and f"cannot write {target}" in err and "ENOSPC 28" in err and err.count("\n") == 1, err
    assert target.read_bytes() == old and temporaries(small_disk) == []
    filler.unlink()
    fill(small_disk, 0)  # full: refused before any work, naming the folder
    rc, _, err = finish(semifoot(*SWEEP, "-o", str(target)))
    assert rc == 1 and f"cannot write {small_disk}: No space left on device (ENOSPC 28)" in err, err
    assert err.count("\n") == 1
    (small_disk / "filler").unlink()
    subprocess.run(["mount", "-o", "remount,ro", str(small_disk)], check=True)
    rc, _, err = finish(semifoot(*SWEEP, "-o", str(target)))
    assert rc == 1 and "EROFS" in err and str(small_disk) in err and err.count("\n") == 1, err
    subprocess.run(["mount", "-o", "remount,rw", str(small_disk)], check=True)
    assert target.read_bytes() == old and temporaries(small_disk) == []
    assert finish(semifoot(*SWEEP, "-o", str(target)))[0] == 0  # space freed: the rerun completes
    a, b = outputs.load_npz(target)[0], outputs.load_npz(undisturbed)[0]
    assert sorted(a) == sorted(b) and all(np.array_equal(a[k], b[k]) for k in a)


def test_an_atlas_on_a_full_disk_stops_in_one_line_and_resumes_when_there_is_room(reference, small_disk):
    _, ref = reference
    store = small_disk / "a.zarr"
    filler = fill(small_disk, 150_000)  # room for the probe, not for the store (its template or its chunks)
    rc, _, err = finish(semifoot(*ATLAS_ARGS, "-q", "--store", str(store)))
    assert rc == 1 and "cannot write" in err and "ENOSPC" in err and err.strip().count("\n") == 0, err
    assert temporaries(small_disk) == []
    filler.unlink()
    rc, _, err = finish(semifoot(*ATLAS_ARGS, "-q", "--store", str(store)))
    assert rc == 0, err
    assert_same_atlas(ref, open_atlas(store).load())


# ------------------------------------------------------------------ two writers on one folder
def test_a_second_paper_on_one_folder_is_refused_naming_the_first(tmp_path):
    out = tmp_path / "paper"
    hold = subprocess.Popen([sys.executable, "-c", "import sys, time; from semifoot_gen._locks import output_folder\n"
                             "with output_folder(sys.argv[1]):\n    print('held', flush=True); time.sleep(60)", str(out)],
                            stdout=subprocess.PIPE, text=True)
    try:
        assert hold.stdout.readline().strip() == "held"
        for command in ("paper", "figures", "claims"):
            rc, _, err = finish(semifoot(command, "--quick", "--out", str(out)), timeout=60)
            assert rc == 2 and f"PID {hold.pid}" in err and "being written by another process" in err, err
            assert err.count("\n") == 1
    finally:
        hold.kill()
        hold.wait()
    assert sorted(p.name for p in out.iterdir()) == [".semifoot.lock"]  # nothing interleaved


# ------------------------------------------------------------------ numba cache
CACHE_RUN = ("import numpy as np; from semifoot_gen import CompassParams, impact_singular_values; "
             "s = impact_singular_values(CompassParams(R=0.3), np.linspace(0.05, 0.5, 7)); print(repr(np.stack(s).tolist()))")


def test_a_damaged_numba_cache_is_recompiled_with_the_same_numbers():
    import semifoot_gen.models.compass as compass
    from semifoot_gen._cache import cache_folder

    r = subprocess.run([sys.executable, "-c", CACHE_RUN], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    folder = cache_folder(Path(compass.__file__).parent)
    index = sorted(folder.glob("impact._sv_many*.nbi"))
    data = sorted(folder.glob("impact._sv_many*.nbc"))
    other = sorted(folder.glob("impact._n_alpha*.nbi"))
    assert index and data and other, sorted(p.name for p in folder.iterdir())[:20]
    for f in index:
        f.write_bytes(f.read_bytes()[:7])  # truncated index
    for f in data:
        f.write_bytes(os.urandom(300))  # overwritten data
    for f in other:  # an index from another numba version
        with open(f, "rb") as fh:
            pickle.load(fh)
            rest = fh.read()
        f.write_bytes(pickle.dumps("0.0.1") + rest)
    again = subprocess.run([sys.executable, "-c", CACHE_RUN], capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and "Traceback" not in again.stderr, again.stderr
    assert json.loads(again.stdout) == json.loads(r.stdout)


# ------------------------------------------------------------------ liveness
def test_a_map_that_produces_nothing_says_what_it_waits_for(monkeypatch, capsys):
    from semifoot_gen import gait_map

    monkeypatch.setenv("SEMIFOOT_LIVENESS_SECONDS", "0.05")
    gait_map(CompassParams(), [0.3], np.linspace(0.005, 0.045, 12), progress=True, workers=1)
    err = capsys.readouterr().err
    assert "gait map: nothing finished for" in err and "waiting for the rows at R = 0.3" in err


def test_a_locked_output_folder_loses_the_temporaries_of_killed_writers(tmp_path):
    """A pool worker SIGKILLed inside atomic_path leaves its temporary file; the command holding the folder's lock
    removes it on the way out (here: interrupted), and nothing else (the finished file, other hidden files)."""
    from semifoot_gen._locks import output_folder

    keep = tmp_path / "data" / "gaits.npz"
    keep.parent.mkdir()
    keep.write_bytes(b"finished")
    other = tmp_path / ".notes.tmp-kept"
    other.write_text("not ours")
    alive = []  # the writer's frame never resumes, as in a killed process: its own cleanup does not run
    with pytest.raises(KeyboardInterrupt):
        with output_folder(tmp_path):
            alive.append(outputs.atomic_path(keep))
            tmp = alive[0].__enter__()
            tmp.write_bytes(b"half")
            raise KeyboardInterrupt
    assert not tmp.exists() and temporaries(tmp_path) == [other.name]
    assert keep.read_bytes() == b"finished" and other.read_text() == "not ours"


def test_a_cluster_close_that_times_out_does_not_hide_why_the_run_stopped(monkeypatch, tmp_path):
    """Under load the embedded cluster's close (2 s) can time out after the workers were killed: the run's own
    error (here: the workers kept dying) is what the user sees, not the TimeoutError of the cleanup."""
    from semifoot_gen.atlases import engine
    from semifoot_gen.atlases.spec import make_spec
    from semifoot_gen.errors import WorkerError

    def close_times_out(fast=False):
        raise TimeoutError

    def workers_died(*args):
        raise WorkerError("the worker processes running it died")

    monkeypatch.setattr(engine, "connect", lambda *args: (None, close_times_out))
    monkeypatch.setattr(engine, "_fill", workers_died)
    spec = make_spec(CompassParams(R=0.3), UVPDW(phi=0.015), {"phi": [0.01, 0.02]}, None, {})
    with pytest.raises(WorkerError, match="died"):
        engine.run(spec, tmp_path / "a.zarr", progress=False)

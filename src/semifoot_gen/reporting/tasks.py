"""Independent report tasks (claims, figures) on every core, with one progress bar.

A task is ``(key, function, kwargs)`` with a module-level function (it runs
in a spawned worker process: nothing inherited from a running numba).  Tasks
start in the order given, so list the longest first.  ``workers=1`` runs them
in this process, in order.  A task that raises is reported by its key with the
exception (``TaskError``); the others finish first.  Ctrl-C (and SIGTERM, see
_signals.py) cancels what has not started and stops the workers.  A worker
process that dies (killed, out of memory) breaks the pool: it is restarted and
the unfinished tasks are submitted again (results already in are kept), at most
MAX_POOL_RESTARTS times, then WorkerError.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from semifoot_gen import _signals
from semifoot_gen.errors import WorkerError

MAX_POOL_RESTARTS = 3  # a dead worker process restarts the pool at most this often per run


class TaskError(RuntimeError):
    """A report task failed; ``.key`` names it."""

    def __init__(self, key, exc):
        super().__init__(f"report task {key!r} failed: {type(exc).__name__}: {exc}")
        self.key = key


def default_workers() -> int:
    """One worker per core (os.cpu_count)."""
    return max(1, os.cpu_count() or 1)


def run_tasks(tasks, workers=None, progress=True, desc="tasks") -> dict:
    """{key: result} of every task; raises TaskError for the first (in task order) that raised."""
    from tqdm import tqdm

    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"workers={workers} must be >= 1")
    results, errors = {}, {}
    with tqdm(total=len(tasks), desc=desc, unit="task", disable=None if progress else True) as bar:
        if workers == 1 or len(tasks) <= 1:
            for key, fn, kw in tasks:
                try:
                    results[key] = fn(**kw)
                except Exception as exc:  # noqa: BLE001  (reported below, by key)
                    errors[key] = exc
                bar.update(1)
        else:
            _run_pool(tasks, min(workers, len(tasks)), bar, results, errors)
    for key, _, _ in tasks:
        if key in errors:
            raise TaskError(key, errors[key]) from errors[key]
    return results


def _call(fn, kw, run):
    """fn(**kw) in a worker, recording the parent's command line and options in the files it writes."""
    from semifoot_gen.reporting import outputs

    if run is None:
        return fn(**kw)
    with outputs.recording(*run):
        return fn(**kw)


def _run_pool(tasks, workers, bar, results, errors) -> None:
    """Run the tasks on a spawn pool; a pool broken by a dead worker is restarted with the unfinished tasks.

    At most MAX_POOL_RESTARTS restarts (a task that kills its worker every time ends the run with WorkerError);
    none once the command is stopping (SIGTERM / Ctrl-C).
    """
    from semifoot_gen.reporting import outputs

    run = outputs.current_recording()
    for restart in range(MAX_POOL_RESTARTS + 1):
        todo = [t for t in tasks if t[0] not in results and t[0] not in errors]
        if not todo:
            return
        dead = _one_pool(todo, workers, bar, results, errors, run)
        if dead is None:
            return
        left = [t[0] for t in tasks if t[0] not in results and t[0] not in errors]
        if _signals.stopping():
            raise KeyboardInterrupt
        if restart == MAX_POOL_RESTARTS:
            raise WorkerError(f"worker processes died {restart + 1} times ({dead}); unfinished tasks: "
                              f"{', '.join(map(str, left))}; rerun")
        print(f"tasks: a worker process died ({dead}); restarting the pool for the {len(left)} unfinished tasks "
              f"({', '.join(map(str, left))})", file=sys.stderr, flush=True)


def _one_pool(todo, workers, bar, results, errors, run):
    """One pool over ``todo``; None when every task finished, else what broke the pool (a worker died)."""
    pool = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=mp.get_context("spawn"))
    broken = None
    try:
        futs = {pool.submit(_call, fn, kw, run): key for key, fn, kw in todo}
        pending = set(futs)
        while pending:
            done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for f in done:
                key = futs[f]
                try:
                    results[key] = f.result()
                except BrokenProcessPool as exc:  # a worker died: the task is not at fault, run it again
                    broken = str(exc) or type(exc).__name__
                    continue
                except Exception as exc:  # noqa: BLE001
                    errors[key] = exc
                bar.update(1)
    except BaseException:
        _stop_pool(pool)
        raise
    if broken is not None:
        _stop_pool(pool)
        return broken
    pool.shutdown(wait=True)
    return None


def _stop_pool(pool) -> None:
    """Cancel what has not started and kill the worker processes (no waiting for running tasks).

    The processes are taken before ``shutdown``, which forgets them; a worker left running would keep the
    pool's manager thread, and so the interpreter's exit, waiting for its task.
    """
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        proc.kill()
    for proc in procs:
        proc.join(timeout=1.0)

"""Independent report tasks (claims, figures) on every core, with one progress bar.

A task is ``(key, function, kwargs)`` with a module-level function (it runs
in a spawned worker process: nothing inherited from a running numba).  Tasks
start in the order given, so list the longest first.  ``workers=1`` runs them
in this process, in order.  A task that raises is reported by its key with the
exception (``TaskError``); the others finish first.  Ctrl-C cancels what has
not started and stops the workers.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait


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
    from semifoot_gen.reporting import outputs

    run = outputs.current_recording()
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"))
    try:
        futs = {pool.submit(_call, fn, kw, run): key for key, fn, kw in tasks}
        pending = set(futs)
        while pending:
            done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            for f in done:
                key = futs[f]
                try:
                    results[key] = f.result()
                except Exception as exc:  # noqa: BLE001
                    errors[key] = exc
                bar.update(1)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in list(getattr(pool, "_processes", {}).values()):
            proc.terminate()
        raise
    pool.shutdown(wait=True)

"""Filling numba's on-disk cache before first use, one process per core: :func:`warm`, ``semifoot warm``.

A fresh install (or a new numba, or ``make derive``) leaves the cache empty
and the first gait of each model waits for its compilation (README,
benchmarks).  :func:`warm` compiles ahead, in parallel: the shared engine
(its compiled entry points, typed with stand-in functions of the model
signatures, so no model is needed) and each registered model (its compiled
functions and derivative functions, and the kernels its gait metrics call
from Python) are separate tasks, spread over worker processes, largest
first.  Every later process loads the machine code from the cache.
Workers start with ``spawn`` (a fresh interpreter each, nothing inherited
from a running numba).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from pathlib import Path

import numpy as np

ENGINE = "engine"


def _weight(model) -> int:
    """A model's compile cost, roughly: the size of its generated kernel module (convex's is the largest)."""
    try:
        return os.path.getsize(model.kernels.__file__)
    except (OSError, TypeError):
        return 0


def tasks(models=None) -> list[str]:
    """The warm-up tasks: the engine and the named (default: every registered) models, largest first.

    The engine goes second: it costs about what a mid-sized model does, and the largest model starts first.
    """
    from semifoot_gen.models import registry

    chosen = registry.models() if models is None else [registry.model_named(m) for m in models]
    names = [m.name for m in sorted(chosen, key=lambda m: (-_weight(m), m.name))]
    return names[:1] + [ENGINE] + names[1:]


def warm(models=None, processes=None, with_engine=True) -> dict:
    """Compile the engine and the models into numba's cache, in ``processes`` workers (default: every core).

    models: registry names (default: all registered).  Returns
    {task: seconds of its worker}.  Raises the first task's error (e.g. an
    unknown model) before any worker starts.
    """
    todo = [t for t in tasks(models) if with_engine or t != ENGINE]
    n = max(1, min(len(todo), processes or os.cpu_count() or 1))
    if n == 1:
        return dict(map(_timed, todo))
    with mp.get_context("spawn").Pool(n) as pool:
        return dict(pool.imap_unordered(_timed, todo))


def engine_cached() -> bool:
    """True when numba's cache holds the engine's Newton solver (a fresh install or `make derive` leaves it empty)."""
    from semifoot_gen.hybrid import newton as NW

    try:
        return os.path.exists(NW.newton._cache._cache_file._index_path)
    except AttributeError:  # another numba: assume warm rather than guess at its cache
        return True


_FIRST_USE_DONE = False
_BACKGROUND = []


def ensure_compiled(model) -> None:
    """On a cold cache, compile the engine and ``model`` in parallel worker processes before the first use.

    Called once per process by the analyses (analysis/engine.py: prepare).  With the engine already in
    numba's cache it returns at once.  Otherwise it says once what is compiling and that `semifoot warm` does
    it ahead, compiles the engine and this model side by side (one spawned worker each: the first gait then
    only loads machine code), and starts the other registered models in one background process, so that
    their first use finds them compiled too.  Concurrent first uses (the paper's workers) wait on one lock
    instead of compiling the same code twice.
    """
    global _FIRST_USE_DONE
    if _FIRST_USE_DONE:
        return
    _FIRST_USE_DONE = True
    if engine_cached():
        return
    import sys

    from semifoot_gen.models import registry

    with _cache_lock():
        if engine_cached():  # another process compiled it while this one waited
            return
        print(f"semifoot_gen: first use with an empty numba cache: compiling the engine and the {model.name} model "
              "in parallel (about half a minute on 2 cores, once); `semifoot warm` compiles every model ahead",
              file=sys.stderr, flush=True)
        procs = [_compile_process([t]) for t in (ENGINE, model.name)]
        for proc in procs:
            proc.wait()
    # the smallest first: the most models ready soonest for the next first use
    others = [m.name for m in sorted(registry.models(), key=_weight) if m.name != model.name]
    if others:
        _BACKGROUND.append(_compile_process(others))  # finishes on its own, also after this process exits


def _compile_process(names):
    """A `python -c` process compiling the tasks ``names`` into numba's cache, quietly.

    Not multiprocessing: a spawned worker re-imports the caller's main script, and a script without a
    ``__main__`` guard (a user's first try) would run again in it.
    """
    import subprocess
    import sys

    code = f"from semifoot_gen.warm import _timed\nfor t in {list(names)!r}:\n    _timed(t)\n"
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


class _cache_lock:
    """An exclusive file lock beside the engine's cache files (no lock where the folder is not writable)."""

    def __enter__(self):
        from semifoot_gen.hybrid import newton as NW

        self.fh = None
        try:
            import fcntl

            folder = Path(NW.newton._cache._cache_path)
            folder.mkdir(parents=True, exist_ok=True)
            self.fh = open(folder / "semifoot_warm.lock", "w")
            fcntl.flock(self.fh, fcntl.LOCK_EX)
        except (OSError, ImportError, AttributeError):
            self.fh = None
        return self

    def __exit__(self, *exc):
        if self.fh is not None:
            self.fh.close()  # closing releases the lock
        return False


def _timed(task: str) -> tuple[str, float]:
    t0 = time.perf_counter()
    if task == ENGINE:
        compile_engine()
    else:
        compile_model(task)
    return task, time.perf_counter() - t0


def compile_model(name: str) -> None:
    """A model's compiled functions, its derivative functions (state and parameter columns) and the kernels its metrics call."""
    from semifoot_gen.models import registry

    model = registry.model_named(name)
    model.funcs, model.output_func
    if model.variational:
        model.jac_funcs
    if model.wide_variational:
        model.wide_jac_funcs
    params = model.params_class()
    p = model.vector(params)
    model.landmark_values(np.zeros(model.n_dof), p)
    model.kernels.energy(np.zeros(model.n_dof), np.zeros(model.n_dof), p)


def compile_engine() -> None:
    """The engine's entry points (hybrid/newton.py, hybrid/loop.py), called as the analyses call them.

    The stand-ins fail at once (to_full and reset return -1), so every call
    returns straight after compiling; the argument types are those of the
    analyses' calls (analysis/engine.py, analysis/gait.py, analysis/simulate.py).
    """
    from semifoot_gen.hybrid import loop as LP
    from semifoot_gen.hybrid import newton as NW
    from semifoot_gen.hybrid import orbit_walk as OW
    from semifoot_gen.hybrid import variational as V

    rhs, guard, check, reset, to_full, to_section, output = stand_ins()
    x, y, p, c, opts = np.zeros(3), np.zeros(4), np.zeros(8), np.zeros(12), np.ones(5)
    flow = (rhs, guard, check, reset, to_full, to_section, *V.NULLS)
    NW.newton(*flow, x, p, c, opts, 4, 5, 1e-9, 2, 1e-6, int(NW.EXACT), 3, False)  # scheme and jac_only: run time
    NW.step_map_var(*flow, x, p, c, opts, 4, 5, 3)
    LP.walk(rhs, guard, check, reset, V.NULL_FLOW_JAC, V.NULL_JUMP_JAC, y, np.zeros((4, 0)), 0, p, c, 1, opts, 5,
            False)
    OW.walk_kept(*flow, x, p, c, opts, 4, 5, 3)
    OW.qr_log_growth(np.zeros((1, 3, 3)), 0)
    Y, MS = np.zeros((1, 4)), np.zeros((1, 2), dtype=np.int64)
    LP.outputs(output, Y, MS, p, c)
    LP.rates(rhs, Y, MS, p, c)


def stand_ins() -> tuple:
    """Compiled functions with the model signatures (hybrid/layout.py) that fail at once."""
    import numba as nb

    from semifoot_gen.hybrid import layout as L

    sigs = (L.RHS_SIG, L.GUARD_SIG, L.CHECK_SIG, L.RESET_SIG, L.SECTION_SIG, L.SECTION_SIG, L.OUTPUT_SIG)
    plain = (_rhs, _guard, _check, _reset, _section, _section, _output)
    return tuple(nb.cfunc(s, cache=True)(f) for s, f in zip(sigs, plain))


def _rhs(mode, t, y, p, c, dy):
    return -1


def _guard(mode, t, y, p, c):
    return 1.0


def _check(mode, t, y, p, c):
    return 1


def _reset(mode, t, y, p, c, y_new, aux):
    return -1


def _section(x, p, y):
    return -1


def _output(mode, t, y, p, c, out):
    return -1

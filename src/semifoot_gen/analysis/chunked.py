"""Independent rows computed in this process in chunks on threads (the step map's kernels release the GIL)."""

from __future__ import annotations

import concurrent.futures

import numpy as np

from semifoot_gen._checks import count


def in_process(fn, X, lay, workers, chunk: int) -> dict:
    """fn(X[chunk], lay[chunk]) -> dict of arrays, over chunks of ``chunk`` rows on ``workers`` threads, joined."""
    n = 1 if workers is None else count(workers, "workers")
    chunk = count(chunk, "chunk", "cells per chunk")
    if n == 1:
        return fn(X, lay)
    cuts = range(0, X.shape[0], chunk)
    with concurrent.futures.ThreadPoolExecutor(n) as pool:  # the step map's kernels release the GIL
        parts = list(pool.map(lambda i: fn(X[i:i + chunk], lay[i:i + chunk]), cuts))
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}

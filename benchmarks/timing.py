"""Shared helper of the benchmark scripts (run them as ``python benchmarks/bench_*.py``)."""

import time

import numpy as np


def best_and_median(fn, repeat):
    """Call ``fn()`` ``repeat`` times; return (best, median) wall time in ms."""
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return min(ts) * 1e3, float(np.median(ts)) * 1e3

"""Timing shared by the benchmarks: candidates measured side by side, interleaved."""

from __future__ import annotations

import time
from typing import Callable, Mapping

import numpy as np


def interleaved_medians_us(cands: Mapping[str, Callable[[], object]], *, rounds: int, batch: int) -> dict[str, float]:
    """Median time per call [µs] of each candidate.

    Each round times ``batch`` calls of every candidate in turn (after a warm-up of
    ``batch // 4`` calls each), so that load from other jobs on a shared machine hits
    all candidates alike; the result is the median over rounds of the batch means.
    """
    times: dict[str, list[float]] = {k: [] for k in cands}
    for fn in cands.values():  # warm-up
        for _ in range(batch // 4):
            fn()
    for _ in range(rounds):
        for name, fn in cands.items():
            t0 = time.perf_counter()
            for _ in range(batch):
                fn()
            times[name].append((time.perf_counter() - t0) / batch * 1e6)
    return {k: float(np.median(v)) for k, v in times.items()}

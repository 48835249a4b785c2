"""NumPy's and SciPy's bundled OpenBLAS held at one thread: :func:`single_blas_thread`.

The parametric re-solve's dense work (GMRES' Gram-Schmidt over at most 40 vectors of
~2900, the low-rank update's ~2900 x 32 products) is small: with OpenBLAS' threads the
worker threads spin after each call, and the process' CPU time grew 1.5-2.3x over the
single-threaded one (prototype17 step time +0.01 s neighbour, from its neighbour's
factorization: 99 against 43 ms CPU) for no wall-time gain. The libraries are the copies that
the NumPy and SciPy wheels bundle (``numpy.libs``, ``scipy.libs``); a build without them
(a system BLAS) is left as it is. CasADi's own OpenBLAS is :mod:`bipedlab.gait.blas`'s.
"""

from __future__ import annotations

import ctypes
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from typing import Iterator

_SETTERS = ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads", "openblas_set_num_threads")
_GETTERS = ("scipy_openblas_get_num_threads64_", "scipy_openblas_get_num_threads", "openblas_get_num_threads")


@lru_cache(maxsize=1)
def _libraries() -> tuple[tuple[object, object], ...]:
    import numpy
    import scipy

    out = []
    for pkg in (numpy, scipy):
        libs = Path(pkg.__file__).resolve().parent.parent / f"{pkg.__name__}.libs"
        for path in sorted(libs.glob("lib*openblas*.so*")):
            try:
                lib = ctypes.CDLL(str(path))
            except OSError:
                continue
            get = next((getattr(lib, n) for n in _GETTERS if hasattr(lib, n)), None)
            put = next((getattr(lib, n) for n in _SETTERS if hasattr(lib, n)), None)
            if get is not None and put is not None:
                get.restype, put.argtypes = ctypes.c_int, [ctypes.c_int]
                out.append((get, put))
    return tuple(out)


@contextmanager
def single_blas_thread() -> Iterator[None]:
    """NumPy's and SciPy's OpenBLAS at one thread inside the block, the caller's counts restored after.

    The thread counts are the process's: not thread-safe (two threads in blocks that overlap restore each other's
    counts in the wrong order; other threads' BLAS calls inside the block run single-threaded too)."""
    libs = _libraries()
    before = [get() for get, _ in libs]
    for _, put in libs:
        put(1)
    try:
        yield
    finally:
        for (_, put), n in zip(libs, before):
            put(n)

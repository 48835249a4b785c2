"""NumPy's and SciPy's bundled OpenBLAS held at one thread in the parametric re-solve (bipedlab.gait.whole_body.numpy_blas)."""

from __future__ import annotations

import pytest

from bipedlab.gait.whole_body import numpy_blas
from bipedlab.gait.whole_body.numpy_blas import single_blas_thread

libs = numpy_blas._libraries()
pytestmark = pytest.mark.skipif(not libs, reason="NumPy and SciPy bundle no OpenBLAS here")


def test_one_thread_inside_the_callers_count_after():
    get, put = libs[0]
    before = get()
    put(2)
    try:
        with single_blas_thread():
            assert [g() for g, _ in libs] == [1] * len(libs)
        assert get() == 2
        with pytest.raises(RuntimeError), single_blas_thread():  # restored on an error too
            raise RuntimeError
        assert get() == 2
    finally:
        put(before)


def test_numpy_and_scipy_libraries_are_both_found():
    """The step's dense products run in NumPy's copy, SciPy's LU of the update in SciPy's: both are held (every bundled
    OpenBLAS loads and exports a thread-count getter and setter under one of the names the module knows)."""
    import numpy
    import scipy
    from pathlib import Path

    bundled = [p for pkg in (numpy, scipy) for p in (Path(pkg.__file__).resolve().parent.parent / f"{pkg.__name__}.libs").glob("lib*openblas*.so*")]
    assert len(libs) == len(bundled)

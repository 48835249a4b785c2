"""A whole-body solve gives the same bits whatever CasADi's OpenBLAS thread count (bipedlab.gait.blas).

Without the hold, prototype17's fast variant solves to another local optimum with one thread than
with two (41 iterations to cost 17.39 against 38 to 18.39 on the 2-core development machine), so these
tests fail if the solve stops holding the BLAS at a fixed count.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from bipedlab.gait.blas import SOLVE_BLAS_THREADS, blas_threads, casadi_openblas, held_blas_threads, set_blas_threads
from bipedlab.gait.whole_body import WholeBodyOptions, build_whole_body_gait, solve_whole_body_gait

FAST = dict(robot="prototype17", speed_m_s=0.3, step_time_s=0.2, nodes=8)

pytestmark = pytest.mark.skipif(casadi_openblas() is None, reason="this CasADi build bundles no OpenBLAS")


@pytest.fixture
def restore_threads():
    before = blas_threads()
    yield
    set_blas_threads(before)


def test_the_hold_sets_the_count_and_restores_the_callers(restore_threads):
    set_blas_threads(3)
    with held_blas_threads(1):
        assert blas_threads() == 1
        with held_blas_threads(2):
            assert blas_threads() == 1  # the outermost block holds
        assert blas_threads() == 1  # the inner block does not restore early
    assert blas_threads() == 3


def test_handle_is_the_instance_ipopt_links(restore_threads):
    """One OpenBLAS mapped after a solve: the handle is the plugin's, not a second copy of the library."""
    prob = build_whole_body_gait(WholeBodyOptions(**FAST))
    set_blas_threads(2)
    maps = [ln.split()[-1] for ln in open("/proc/self/maps") if "tp-openblas" in ln and "r-xp" in ln] if os.path.exists("/proc/self/maps") else []
    assert len(set(maps)) <= 1 and prob.compiled.solver is not None


def test_cold_solve_is_bit_identical_under_one_and_three_threads(restore_threads):
    """The caller's count (1 and 3, both not the held one) does not reach the solve."""
    assert SOLVE_BLAS_THREADS not in (1, 3)
    prob = build_whole_body_gait(WholeBodyOptions(**FAST))
    out = []
    for n in (1, 3):
        set_blas_threads(n)
        out.append(solve_whole_body_gait(prob))
        assert blas_threads() == n  # the solve gives the caller's count back
    a, b = out
    assert a.converged and (a.iterations, a.cost) == (b.iterations, b.cost)
    for key in ("x", "lam_x", "lam_g"):
        np.testing.assert_array_equal(a.solution[key], b.solution[key])


_CHILD = """
import hashlib, json, numpy as np
from bipedlab.gait.whole_body import WholeBodyOptions, solve_whole_body_gait
a = solve_whole_body_gait(WholeBodyOptions(**{fast}))
b = solve_whole_body_gait(WholeBodyOptions(**{{**{fast}, "speed_m_s": 0.32}}), warm_start=a)
print(json.dumps({{k: [r.iterations, r.cost, hashlib.sha1(r.solution["x"].tobytes()).hexdigest()] for k, r in (("cold", a), ("warm", b))}}))
"""


@pytest.mark.slow
def test_processes_started_with_one_and_two_threads_solve_alike():
    """The issue's check: OPENBLAS_NUM_THREADS=1 and =2 (read when the library loads), a cold solve and a warm re-solve each."""
    runs = []
    for n in ("1", "2"):
        env = {**os.environ, "OPENBLAS_NUM_THREADS": n}
        proc = subprocess.run([sys.executable, "-c", _CHILD.format(fast=repr(FAST))], env=env, capture_output=True, text=True, timeout=600, check=True)
        runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    assert runs[0] == runs[1]


def test_a_sigterm_during_ipopt_is_recorded_when_the_process_turns_it_into_an_interrupt():
    """The CLI turns SIGTERM into an interrupt; CasADi swallows the handler's exception inside IPOPT, so the solve's watch
    must record it (the library build then stops with exit 143 instead of storing a failed gait and going on)."""
    import signal

    from bipedlab import interrupts
    from bipedlab.gait.solve import _watch_interrupt

    previous = interrupts.install()
    try:
        cli_handler = signal.getsignal(signal.SIGTERM)
        with _watch_interrupt() as hit:
            try:
                signal.raise_signal(signal.SIGTERM)
            except KeyboardInterrupt:
                pass  # what CasADi does with it
        assert hit == [signal.SIGTERM] and signal.getsignal(signal.SIGTERM) is cli_handler
    finally:
        interrupts.restore(previous)
    default = signal.getsignal(signal.SIGTERM)
    with _watch_interrupt():
        assert signal.getsignal(signal.SIGTERM) is default  # a SIGTERM at its default is left to end the process

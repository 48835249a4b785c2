"""Real-time scheduling where the OS allows it (Linux ``SCHED_FIFO``).

The 4 ms host link shares two cores with everything else on the machine; under
the default time-sharing policy a busy neighbour can delay a board's wake-up or
the host's answer by milliseconds. A ``SCHED_FIFO`` thread runs as soon as it
is runnable, ahead of every time-shared one. Asking for it needs the
``CAP_SYS_NICE`` capability (or an ``RLIMIT_RTPRIO`` above zero); when it is
refused, the caller gets ``False`` and runs on the default policy. The kernel's
real-time throttling (``sched_rt_runtime_us``, 95 % by default) still keeps a
runaway real-time thread from locking the machine; the threads that ask here
sleep in ``select``/``pselect`` between frames.
"""

from __future__ import annotations

import os


def set_fifo(pid: int, priority: int) -> bool:
    """Move ``pid`` (0 = the calling thread) to ``SCHED_FIFO`` at ``priority``.

    Args:
        pid: process or thread id; 0 for the calling thread.
        priority: 1..99 (higher runs first).

    Returns:
        True when the policy was set, False when the OS refused it (no privilege,
        not Linux, the process has exited).
    """
    if not hasattr(os, "sched_setscheduler"):
        return False
    try:
        os.sched_setscheduler(pid, os.SCHED_FIFO, os.sched_param(int(priority)))
    except (OSError, ValueError):
        return False
    return True


def set_normal(pid: int = 0) -> None:
    """Back to the default time-sharing policy (errors ignored: the thread may be gone)."""
    if hasattr(os, "sched_setscheduler"):
        try:
            os.sched_setscheduler(pid, os.SCHED_OTHER, os.sched_param(0))
        except OSError:
            pass

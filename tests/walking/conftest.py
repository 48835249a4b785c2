"""Shared fixtures of the walking tests."""

from __future__ import annotations

import pytest


@pytest.fixture
def interrupt_at(monkeypatch):
    """``interrupt_at(t_stop)``: a Ctrl-C (KeyboardInterrupt) in the walk loop at ``t_stop`` [s] simulated.

    Raised where both ticks (compiled and Python) come back to the loop: the 100 Hz log row
    of the tick at ``t_stop``, before it is written.
    """
    import bipedlab.sim.walk_loop as loop

    def arm(t_stop: float) -> None:
        log_row = loop._log_row

        def interrupted(log, t, *args):
            if t >= t_stop - 1e-9:
                raise KeyboardInterrupt
            return log_row(log, t, *args)

        monkeypatch.setattr(loop, "_log_row", interrupted)

    return arm

"""Real-time serving of free-running boards: one host thread per board (thesis A.3).

The boards run on their own 4 ms clocks and send a measurement each cycle; the
thread of each board answers it at once with the next reference ("data
exchange with each board in separate threads ... the communication times are
not cumulative"). Arrival and handling times are logged for the timing
statistics.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Callable, Mapping

from bipedlab.exceptions import ConfigError
from bipedlab.joints.board import BoardDriver


@dataclass
class RealtimeLog:
    """Per board: measurement arrival times [s], host handling times [s], counters."""

    arrivals: dict[int, list[float]] = field(default_factory=dict)
    handling: dict[int, list[float]] = field(default_factory=dict)
    timeouts: dict[int, int] = field(default_factory=dict)
    stale_reference_cycles: dict[int, int] = field(default_factory=dict)  # board ran without the latest reference


def serve_realtime(driver: BoardDriver, duration_s: float, reference_fn: Callable[[float], Mapping[str, float]]) -> RealtimeLog:
    """Answer every board's measurements for ``duration_s`` [s] with ``reference_fn(t)``.

    Raises:
        ConfigError: gains not set, or ``reference_fn(0)`` is not a valid reference
            (checked before any thread starts).
    """
    if not driver.configured:
        raise ConfigError("set_gains() before run_realtime()", field="gains")
    driver.encode_references(reference_fn(0.0))
    log = RealtimeLog()
    stop = threading.Event()
    t0 = time.perf_counter()
    threads = [threading.Thread(target=_serve, args=(driver, bid, reference_fn, stop, t0, log), daemon=True) for bid in driver.layout.board_ids]
    try:
        for th in threads:
            th.start()
        time.sleep(duration_s)
    finally:  # also on Ctrl-C: stop the threads before the caller closes the links under them
        stop.set()
        for th in threads:
            if th.is_alive():
                th.join(timeout=2.0)
    return log


def _serve(driver: BoardDriver, bid: int, reference_fn, stop: threading.Event, t0: float, log: RealtimeLog) -> None:
    link = driver.links[bid]
    arrivals, handling = log.arrivals.setdefault(bid, []), log.handling.setdefault(bid, [])
    log.timeouts[bid] = 0
    log.stale_reference_cycles[bid] = 0
    cycle = 0
    while not stop.is_set():
        m = link.receive(3 * driver.params.period_s, cycle=cycle)
        t_arr = time.perf_counter()
        if m is None:
            log.timeouts[bid] += 1
            continue
        arrivals.append(t_arr)
        if link.seq and m.ack != link.seq:
            log.stale_reference_cycles[bid] += 1
        angles = driver.encode_references(reference_fn(t_arr - t0))[bid]
        driver.send_reference(bid, angles, cycle=cycle)
        handling.append(time.perf_counter() - t_arr)
        cycle += 1

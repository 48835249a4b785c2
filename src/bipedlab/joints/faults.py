"""Link fault injection for tests and experiments: corrupt, drop, duplicate, delay."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from bipedlab.exceptions import ConfigError


class Fault(enum.Enum):
    CORRUPT = "corrupt"  # one byte of the frame flipped (CRC must catch it)
    DROP = "drop"  # the frame never arrives
    DUPLICATE = "duplicate"  # the frame arrives twice
    DELAY = "delay"  # the frame is held back and arrives after the next one (late)


@dataclass
class FaultInjector:
    """Faults to apply to frames by cycle number, on either direction of a link.

    Attributes:
        outgoing: host -> board reference frames, by cycle.
        incoming: board -> host measurement frames, by cycle.
    """

    outgoing: Mapping[int, Fault] = field(default_factory=dict)
    incoming: Mapping[int, Fault] = field(default_factory=dict)
    _held_out: list[bytes] = field(default_factory=list, repr=False)
    _held_in: list[bytes] = field(default_factory=list, repr=False)

    def apply_outgoing(self, cycle: int, frame: bytes) -> list[bytes]:
        """Frames (with delimiters) to write for this cycle's reference frame."""
        return _apply(self.outgoing.get(cycle), frame, self._held_out, delimited=True)

    def apply_incoming(self, cycle: int, frame: bytes) -> list[bytes]:
        """Frames (without delimiters) to decode in place of a received one."""
        return _apply(self.incoming.get(cycle), frame, self._held_in, delimited=False)


def _apply(fault: Fault | None, frame: bytes, held: list[bytes], *, delimited: bool) -> list[bytes]:
    released, held[:] = list(held), []
    if fault is None:
        return [frame] + released
    if fault is Fault.DROP:
        return released
    if fault is Fault.DUPLICATE:
        return [frame, frame] + released
    if fault is Fault.DELAY:
        held.append(frame)
        return released
    body = bytearray(frame)
    i = len(body) // 2
    body[i] = body[i] ^ 0x5A or 0x01  # never create a delimiter inside the frame
    if delimited and body[-1] != 0:
        body[-1] = 0
    return [bytes(body)] + released


def random_faults(n_cycles: int, rate: float, rng: np.random.Generator) -> FaultInjector:
    """Each frame of either direction hit with probability ``rate`` by a uniformly drawn fault.

    Raises:
        ConfigError: ``rate`` outside [0, 1].
    """
    if not 0.0 <= rate <= 1.0:
        raise ConfigError(f"fault rate {rate!r} outside [0, 1]", field="link_fault_rate")
    kinds = list(Fault)

    def plan() -> dict[int, Fault]:
        hit = np.flatnonzero(rng.random(n_cycles) < rate)
        return {int(k): kinds[int(i)] for k, i in zip(hit, rng.integers(0, len(kinds), size=len(hit)))}

    return FaultInjector(outgoing=plan(), incoming=plan())

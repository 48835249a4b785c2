"""Link fault injection for tests and experiments: corrupt, drop, duplicate, delay."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from bipedlab.exceptions import ConfigError


class Fault(enum.Enum):
    CORRUPT = "corrupt"  # bits of one data byte flipped, framing intact (the CRC must catch it)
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
    return [_corrupt(frame, delimited=delimited)] + released


def _corrupt(frame: bytes, *, delimited: bool) -> bytes:
    """Flip bits of the middle *data* byte: the COBS structure stays valid, so only the CRC can catch it.

    (Flipping a COBS code byte would mostly break the framing instead and leave the CRC untested.)
    """
    body = bytearray(frame)
    end = len(body) - 1 if delimited else len(body)
    codes, pos = set(), 0
    while pos < end:
        codes.add(pos)
        pos += max(body[pos], 1)
    data = [i for i in range(end) if i not in codes]
    if not data:  # nothing but code bytes: break the framing
        body[0] ^= 0x5A
        return bytes(body)
    i = data[len(data) // 2]
    body[i] ^= 0x5A if body[i] != 0x5A else 0xA5  # a data byte stays non-zero: no delimiter inside
    return bytes(body)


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

"""Protocol codec: round trips, CRC, COBS, stream reassembly, fuzzing (hypothesis)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bipedlab.joints.cobs import cobs_decode, cobs_encode, crc16
from bipedlab.joints.codec import (
    MAX_FRAME_BYTES,
    DecodeStatus,
    FrameReader,
    Gains,
    Measurement,
    Reference,
    Status,
    Tick,
    decode_frame,
    encode_frame,
)

u8 = st.integers(0, 255)
u16 = st.integers(0, 0xFFFF)
i16 = st.integers(-0x8000, 0x7FFF)
quad = lambda s: st.tuples(s, s, s, s)  # noqa: E731

messages = st.one_of(
    st.builds(Reference, board=u8, seq=u16, angle=quad(i16), flags=u8),
    st.builds(Gains, board=u8, seq=u16, kp_q8=quad(u16), kd_q4=quad(u16), current_limit_ma=u16, watchdog_cycles=u8),
    st.builds(Tick, board=u8, tick=u16, encoder=quad(u16), current_ma=quad(i16)),
    st.builds(
        Measurement, board=u8, seq=u16, ack=u16, status=st.integers(0, 0x1F).map(Status), angle=quad(i16),
        current_ma=quad(i16), duty_q15=quad(i16), rx_bad=u16, rx_stale=u16, watchdog_trips=u16,
    ),
)


def test_crc16_is_ccitt_false():
    assert crc16(b"123456789") == 0x29B1


@given(st.binary(max_size=700))
def test_cobs_round_trip_has_no_zero(data):
    enc = cobs_encode(data)
    assert 0 not in enc
    assert cobs_decode(enc) == data


def test_cobs_rejects_malformed():
    assert cobs_decode(b"\x00\x11") is None
    assert cobs_decode(b"\x05\x11\x22") is None


@given(messages)
def test_frame_round_trip(msg):
    frame = encode_frame(msg)
    assert frame.endswith(b"\x00") and 0 not in frame[:-1] and len(frame) <= MAX_FRAME_BYTES
    res = decode_frame(frame[:-1])
    assert res.status is DecodeStatus.OK and res.message == msg


@given(messages, st.data())
def test_every_corruption_of_one_byte_is_rejected(msg, data):
    frame = bytearray(encode_frame(msg)[:-1])
    i = data.draw(st.integers(0, len(frame) - 1))
    new = data.draw(u8.filter(lambda b: b != frame[i]))
    frame[i] = new
    res = decode_frame(bytes(frame))
    assert res.status is not DecodeStatus.OK or encode_frame(res.message)[:-1] == bytes(frame)


@st.composite
def mutated_frames(draw):
    """A valid frame (without delimiter) with 1-4 bytes overwritten: mostly near-misses of a good frame."""
    frame = bytearray(encode_frame(draw(messages))[:-1])
    for _ in range(draw(st.integers(1, 4))):
        frame[draw(st.integers(0, len(frame) - 1))] = draw(u8)
    return bytes(frame)


@settings(max_examples=500)
@given(st.one_of(st.binary(max_size=80), mutated_frames()))
def test_fuzz_decoder_never_raises_nor_accepts_a_bad_crc(junk):
    # Random junk alone almost never forms a frame, so half the inputs are mutated valid frames: a
    # decoder that skipped the CRC check would accept them and fail here.
    res = decode_frame(junk)
    if res.status is DecodeStatus.OK:  # only if it really is a well-formed frame (CRC included)
        assert encode_frame(res.message)[:-1] == junk


@given(st.lists(messages, min_size=1, max_size=8), st.lists(st.integers(1, 17), min_size=1, max_size=50), st.binary(max_size=30))
def test_reader_reassembles_any_chunking(msgs, cuts, junk):
    stream = junk.replace(b"\x00", b"") + b"\x00" + b"".join(encode_frame(m) for m in msgs)
    reader, frames, pos, k = FrameReader(), [], 0, 0
    while pos < len(stream):
        n = cuts[k % len(cuts)]
        frames += reader.feed(stream[pos : pos + n])
        pos, k = pos + n, k + 1
    decoded = [decode_frame(f) for f in frames]
    good = [d.message for d in decoded if d.status is DecodeStatus.OK]
    assert good[-len(msgs):] == msgs


def test_overlong_frame_is_dropped_and_counted():
    reader = FrameReader()
    assert reader.feed(b"\x55" * 200 + b"\x00") == []
    assert reader.overflows == 1
    m = Reference(board=1, seq=2, angle=(1, 2, 3, 4))
    assert decode_frame(reader.feed(encode_frame(m))[0]).message == m


def test_unknown_type_and_bad_length():
    payload = b"\x42\x00\x00"
    from bipedlab.joints.cobs import crc16 as c
    import struct

    frame = cobs_encode(payload + struct.pack("<H", c(payload)))
    assert decode_frame(frame).status is DecodeStatus.BAD_TYPE
    payload = b"\x01\x00\x00"
    frame = cobs_encode(payload + struct.pack("<H", c(payload)))
    assert decode_frame(frame).status is DecodeStatus.BAD_LENGTH


def test_encode_rejects_non_messages():
    with pytest.raises(TypeError, match="not a protocol message"):
        encode_frame("hello")  # type: ignore[arg-type]

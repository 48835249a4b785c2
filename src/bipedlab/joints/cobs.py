"""COBS framing and CRC-16, mirroring ``firmware/src/cobs.c`` and ``crc16.c``.

CRC-16/CCITT-FALSE is :func:`binascii.crc_hqx` with initial value 0xFFFF.
"""

from __future__ import annotations

import binascii

CRC16_INIT = 0xFFFF


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE of ``data`` (check value of b"123456789": 0x29B1)."""
    return binascii.crc_hqx(data, CRC16_INIT)


def cobs_encode(data: bytes) -> bytes:
    """COBS-encode ``data``: the result contains no zero byte (no delimiter added)."""
    out = bytearray(b"\x00")
    code_pos, code = 0, 1
    for byte in data:
        if byte == 0:
            out[code_pos] = code
            code_pos, code = len(out), 1
            out.append(0)
        else:
            out.append(byte)
            code += 1
            if code == 0xFF:
                out[code_pos] = code
                code_pos, code = len(out), 1
                out.append(0)
    out[code_pos] = code
    return bytes(out)


def cobs_decode(data: bytes) -> bytes | None:
    """Decode COBS bytes (no delimiter); None if malformed."""
    out = bytearray()
    i, n = 0, len(data)
    while i < n:
        code = data[i]
        if code == 0 or i + code > n:
            return None
        block = data[i + 1 : i + code]
        if 0 in block:
            return None
        out += block
        i += code
        if code != 0xFF and i < n:
            out.append(0)
    return bytes(out)

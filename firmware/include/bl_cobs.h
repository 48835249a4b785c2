/* Consistent Overhead Byte Stuffing: frames contain no 0x00, 0x00 ends a frame. */
#ifndef BL_COBS_H
#define BL_COBS_H

#include <stddef.h>
#include <stdint.h>

/* Worst-case encoded length of `n` bytes (without the 0x00 delimiter). */
#define BL_COBS_MAX_ENCODED(n) ((n) + ((n) / 254u) + 1u)

/* Encode `len` bytes of `src` into `dst` (capacity `cap`); returns the encoded
 * length (no delimiter), or 0 if `dst` is too small. */
size_t bl_cobs_encode(const uint8_t *src, size_t len, uint8_t *dst, size_t cap);

/* Decode `len` COBS bytes (no delimiter) into `dst` (capacity `cap`); returns
 * the decoded length, or -1 on malformed input or overflow. */
int bl_cobs_decode(const uint8_t *src, size_t len, uint8_t *dst, size_t cap);

#endif

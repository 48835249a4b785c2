#include "bl_cobs.h"

size_t bl_cobs_encode(const uint8_t *src, size_t len, uint8_t *dst, size_t cap)
{
    size_t read = 0, write = 1, code_pos = 0;
    uint8_t code = 1;
    if (cap < BL_COBS_MAX_ENCODED(len)) {
        return 0;
    }
    while (read < len) {
        if (src[read] == 0) {
            dst[code_pos] = code;
            code_pos = write++;
            code = 1;
        } else {
            dst[write++] = src[read];
            ++code;
            if (code == 0xFF) {
                dst[code_pos] = code;
                code_pos = write++;
                code = 1;
            }
        }
        ++read;
    }
    dst[code_pos] = code;
    return write;
}

int bl_cobs_decode(const uint8_t *src, size_t len, uint8_t *dst, size_t cap)
{
    size_t read = 0, write = 0;
    while (read < len) {
        uint8_t code = src[read];
        uint8_t i;
        if (code == 0 || read + code > len) {
            return -1;
        }
        ++read;
        for (i = 1; i < code; ++i) {
            if (write >= cap || src[read] == 0) {
                return -1;
            }
            dst[write++] = src[read++];
        }
        if (code != 0xFF && read < len) {
            if (write >= cap) {
                return -1;
            }
            dst[write++] = 0;
        }
    }
    return (int)write;
}

#include "bl_protocol.h"

#include "bl_cobs.h"
#include "bl_crc16.h"

static void put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

static uint16_t get_u16(const uint8_t *p)
{
    return (uint16_t)(p[0] | ((uint16_t)p[1] << 8));
}

static int16_t get_i16(const uint8_t *p)
{
    uint16_t u = get_u16(p);
    return (int16_t)(u >= 0x8000u ? (int32_t)u - 0x10000 : (int32_t)u);
}

static void put_i16(uint8_t *p, int16_t v)
{
    put_u16(p, (uint16_t)v);
}

static size_t pack(const bl_message_t *m, uint8_t *p)
{
    int i;
    p[0] = m->type;
    switch (m->type) {
    case BL_MSG_REFERENCE: {
        const bl_reference_t *r = &m->body.reference;
        p[1] = r->board;
        put_u16(p + 2, r->seq);
        p[4] = r->flags;
        for (i = 0; i < BL_CHANNELS; ++i) put_i16(p + 5 + 2 * i, r->angle[i]);
        return BL_REFERENCE_LEN;
    }
    case BL_MSG_GAINS: {
        const bl_gains_t *g = &m->body.gains;
        p[1] = g->board;
        put_u16(p + 2, g->seq);
        for (i = 0; i < BL_CHANNELS; ++i) {
            put_u16(p + 4 + 2 * i, g->kp_q8[i]);
            put_u16(p + 12 + 2 * i, g->kd_q4[i]);
        }
        put_u16(p + 20, g->current_limit_ma);
        p[22] = g->watchdog_cycles;
        return BL_GAINS_LEN;
    }
    case BL_MSG_TICK: {
        const bl_tick_t *t = &m->body.tick;
        p[1] = t->board;
        put_u16(p + 2, t->tick);
        for (i = 0; i < BL_CHANNELS; ++i) {
            put_u16(p + 4 + 2 * i, t->encoder[i]);
            put_i16(p + 12 + 2 * i, t->current_ma[i]);
        }
        return BL_TICK_LEN;
    }
    case BL_MSG_MEASUREMENT: {
        const bl_measurement_t *s = &m->body.measurement;
        p[1] = s->board;
        put_u16(p + 2, s->seq);
        put_u16(p + 4, s->ack);
        p[6] = s->status;
        for (i = 0; i < BL_CHANNELS; ++i) {
            put_i16(p + 7 + 2 * i, s->angle[i]);
            put_i16(p + 15 + 2 * i, s->current_ma[i]);
            put_i16(p + 23 + 2 * i, s->duty_q15[i]);
        }
        put_u16(p + 31, s->rx_bad);
        put_u16(p + 33, s->rx_stale);
        put_u16(p + 35, s->watchdog_trips);
        return BL_MEASUREMENT_LEN;
    }
    default:
        return 0;
    }
}

static int unpack(const uint8_t *p, size_t len, bl_message_t *m)
{
    int i;
    m->type = p[0];
    switch (p[0]) {
    case BL_MSG_REFERENCE: {
        bl_reference_t *r = &m->body.reference;
        if (len != BL_REFERENCE_LEN) return -3;
        r->board = p[1];
        r->seq = get_u16(p + 2);
        r->flags = p[4];
        for (i = 0; i < BL_CHANNELS; ++i) r->angle[i] = get_i16(p + 5 + 2 * i);
        return 0;
    }
    case BL_MSG_GAINS: {
        bl_gains_t *g = &m->body.gains;
        if (len != BL_GAINS_LEN) return -3;
        g->board = p[1];
        g->seq = get_u16(p + 2);
        for (i = 0; i < BL_CHANNELS; ++i) {
            g->kp_q8[i] = get_u16(p + 4 + 2 * i);
            g->kd_q4[i] = get_u16(p + 12 + 2 * i);
        }
        g->current_limit_ma = get_u16(p + 20);
        g->watchdog_cycles = p[22];
        return 0;
    }
    case BL_MSG_TICK: {
        bl_tick_t *t = &m->body.tick;
        if (len != BL_TICK_LEN) return -3;
        t->board = p[1];
        t->tick = get_u16(p + 2);
        for (i = 0; i < BL_CHANNELS; ++i) {
            t->encoder[i] = get_u16(p + 4 + 2 * i);
            t->current_ma[i] = get_i16(p + 12 + 2 * i);
        }
        return 0;
    }
    case BL_MSG_MEASUREMENT: {
        bl_measurement_t *s = &m->body.measurement;
        if (len != BL_MEASUREMENT_LEN) return -3;
        s->board = p[1];
        s->seq = get_u16(p + 2);
        s->ack = get_u16(p + 4);
        s->status = p[6];
        for (i = 0; i < BL_CHANNELS; ++i) {
            s->angle[i] = get_i16(p + 7 + 2 * i);
            s->current_ma[i] = get_i16(p + 15 + 2 * i);
            s->duty_q15[i] = get_i16(p + 23 + 2 * i);
        }
        s->rx_bad = get_u16(p + 31);
        s->rx_stale = get_u16(p + 33);
        s->watchdog_trips = get_u16(p + 35);
        return 0;
    }
    default:
        return -3;
    }
}

size_t bl_frame_encode(const bl_message_t *msg, uint8_t *out, size_t cap)
{
    uint8_t raw[BL_MAX_PAYLOAD + 2u];
    size_t n = pack(msg, raw), enc;
    uint16_t crc;
    if (n == 0) return 0;
    crc = bl_crc16(BL_CRC16_INIT, raw, n);
    put_u16(raw + n, crc);
    if (cap < 1u) return 0;
    enc = bl_cobs_encode(raw, n + 2u, out, cap - 1u);
    if (enc == 0) return 0;
    out[enc] = 0x00u;
    return enc + 1u;
}

int bl_frame_decode(const uint8_t *frame, size_t len, bl_message_t *msg)
{
    uint8_t raw[BL_MAX_PAYLOAD + 2u];
    int n = bl_cobs_decode(frame, len, raw, sizeof raw);
    if (n < 0) return -1;
    if (n < 3) return -3;
    if (bl_crc16(BL_CRC16_INIT, raw, (size_t)n - 2u) != get_u16(raw + n - 2)) return -2;
    return unpack(raw, (size_t)n - 2u, msg);
}

void bl_framer_init(bl_framer_t *f)
{
    f->len = 0;
    f->overflow = 0;
}

int bl_framer_push(bl_framer_t *f, uint8_t byte)
{
    if (byte == 0x00u) {
        if (f->overflow) {
            f->overflow = 0;
            f->len = 0;
            return -1;
        }
        return f->len > 0 ? 1 : 0;
    }
    if (f->overflow) return 0;
    if (f->len >= sizeof f->buf) {
        f->overflow = 1;
        return 0;
    }
    f->buf[f->len++] = byte;
    return 0;
}

void bl_framer_consume(bl_framer_t *f)
{
    f->len = 0;
}

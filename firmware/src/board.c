#include "bl_board.h"

#include <string.h>

void bl_board_init(bl_board_t *b, uint8_t id, uint32_t counts_per_rev)
{
    memset(b, 0, sizeof *b);
    b->id = id;
    b->scale_q32 = bl_angle_scale_q32(counts_per_rev);
    b->watchdog_cycles = BL_DEFAULT_WATCHDOG_CYCLES;
    b->boot = 1;
    b->brake = 1;
    bl_framer_init(&b->framer);
}

static int accept_seq(bl_board_t *b, uint16_t seq)
{
    if (b->have_rx_seq && bl_wrap16((int32_t)seq - (int32_t)b->last_rx_seq) <= 0) {
        ++b->rx_stale;
        return 0;
    }
    b->last_rx_seq = seq;
    b->have_rx_seq = 1;
    return 1;
}

int bl_board_handle(bl_board_t *b, const bl_message_t *m)
{
    int i;
    switch (m->type) {
    case BL_MSG_REFERENCE:
        if (m->body.reference.board != b->id) break;
        if (!accept_seq(b, m->body.reference.seq)) return BL_EV_STALE;
        for (i = 0; i < BL_CHANNELS; ++i) b->ref[i] = m->body.reference.angle[i];
        b->ref_flags = m->body.reference.flags;
        b->ref_fresh = 1;
        return BL_EV_REFERENCE;
    case BL_MSG_GAINS:
        if (m->body.gains.board != b->id) break;
        if (!accept_seq(b, m->body.gains.seq)) return BL_EV_STALE;
        for (i = 0; i < BL_CHANNELS; ++i) {
            b->kp_q8[i] = m->body.gains.kp_q8[i];
            b->kd_q4[i] = m->body.gains.kd_q4[i];
        }
        b->current_limit_ma = m->body.gains.current_limit_ma;
        b->watchdog_cycles = m->body.gains.watchdog_cycles ? m->body.gains.watchdog_cycles : 1u;
        b->gains_set = 1;
        b->boot = 0; /* configured: the BOOT status ends */
        return BL_EV_GAINS;
    case BL_MSG_TICK:
        if (m->body.tick.board != b->id) break;
        for (i = 0; i < BL_CHANNELS; ++i) {
            b->encoder_raw[i] = m->body.tick.encoder[i];
            b->current_ma[i] = m->body.tick.current_ma[i];
        }
        return BL_EV_TICK;
    default:
        break;
    }
    ++b->rx_bad;
    return BL_EV_BAD;
}

int bl_board_rx_byte(bl_board_t *b, uint8_t byte)
{
    bl_message_t m;
    int r = bl_framer_push(&b->framer, byte);
    if (r < 0) {
        ++b->rx_bad;
        return BL_EV_BAD;
    }
    if (r == 0) return BL_EV_NONE;
    r = bl_frame_decode(b->framer.buf, b->framer.len, &m);
    bl_framer_consume(&b->framer);
    if (r != 0) {
        ++b->rx_bad;
        return BL_EV_BAD;
    }
    return bl_board_handle(b, &m);
}

static void update_watchdog(bl_board_t *b)
{
    if (b->ref_fresh) {
        b->ref_fresh = 0;
        b->cycles_without_ref = 0;
        if (!b->have_ref || b->watchdog) {
            int i;
            for (i = 0; i < BL_CHANNELS; ++i) b->ch[i].have_prev = 0;
        }
        b->have_ref = 1;
        b->watchdog = 0;
        return;
    }
    if (b->cycles_without_ref < 0xFFFFu) ++b->cycles_without_ref;
    if (b->have_ref && !b->watchdog && b->cycles_without_ref >= b->watchdog_cycles) {
        b->watchdog = 1;
        ++b->watchdog_trips;
    }
}

void bl_board_control_step(bl_board_t *b)
{
    int i;
    uint8_t run;
    for (i = 0; i < BL_CHANNELS; ++i) {
        b->angle[i] = bl_channel_angle(&b->ch[i], b->encoder_raw[i], b->scale_q32);
    }
    update_watchdog(b);
    run = (uint8_t)(!b->boot && b->have_ref && !b->watchdog && (b->ref_flags & BL_REF_ENABLE));
    b->brake = (uint8_t)!run;
    b->ilimit = 0;
    for (i = 0; i < BL_CHANNELS; ++i) {
        bl_channel_t *ch = &b->ch[i];
        int16_t e = bl_wrap16((int32_t)b->ref[i] - (int32_t)b->angle[i]);
        int32_t de = ch->have_prev ? (int32_t)e - (int32_t)ch->prev_error : 0;
        int16_t u = 0;
        if (run) {
            u = bl_pd_duty(b->kp_q8[i], b->kd_q4[i], e, de);
            u = bl_current_limit(u, b->current_ma[i], b->current_limit_ma, &b->ilimit);
        }
        ch->prev_error = e;
        ch->have_prev = run;
        b->duty_q15[i] = u;
    }
}

size_t bl_board_measurement_frame(bl_board_t *b, uint8_t *out, size_t cap)
{
    bl_message_t m;
    bl_measurement_t *s = &m.body.measurement;
    int i;
    m.type = BL_MSG_MEASUREMENT;
    s->board = b->id;
    s->seq = b->tx_seq++;
    s->ack = b->last_rx_seq;
    s->status = (uint8_t)((b->watchdog ? BL_ST_WATCHDOG : 0u) | (b->boot ? BL_ST_BOOT : 0u) |
                          (b->ilimit ? BL_ST_ILIMIT : 0u) | (b->gains_set ? BL_ST_GAINS : 0u) |
                          (b->brake ? BL_ST_BRAKE : 0u));
    for (i = 0; i < BL_CHANNELS; ++i) {
        s->angle[i] = b->angle[i];
        s->current_ma[i] = b->current_ma[i];
        s->duty_q15[i] = b->duty_q15[i];
    }
    s->rx_bad = b->rx_bad;
    s->rx_stale = b->rx_stale;
    s->watchdog_trips = b->watchdog_trips;
    return bl_frame_encode(&m, out, cap);
}

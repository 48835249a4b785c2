/* One motion-control board: 4 PD channels, watchdog, host protocol. */
#ifndef BL_BOARD_H
#define BL_BOARD_H

#include <stddef.h>
#include <stdint.h>

#include "bl_pd.h"
#include "bl_protocol.h"

#define BL_DEFAULT_WATCHDOG_CYCLES 5u

enum bl_event {
    BL_EV_NONE = 0,
    BL_EV_REFERENCE = 1,
    BL_EV_GAINS = 2,
    BL_EV_TICK = 3,
    BL_EV_BAD = -1,   /* malformed, bad CRC, wrong length/type/board */
    BL_EV_STALE = -2  /* duplicate or out-of-order sequence number */
};

typedef struct {
    uint8_t id;
    int64_t scale_q32;
    bl_channel_t ch[BL_CHANNELS];
    /* configuration */
    uint16_t kp_q8[BL_CHANNELS];
    uint16_t kd_q4[BL_CHANNELS];
    uint16_t current_limit_ma;
    uint8_t watchdog_cycles;
    uint8_t gains_set;
    /* references */
    int16_t ref[BL_CHANNELS];
    uint8_t ref_flags;
    uint8_t ref_fresh;
    uint8_t have_ref;  /* a valid reference arrived since power-up */
    uint16_t last_rx_seq;
    uint8_t have_rx_seq;
    uint16_t cycles_without_ref;
    uint8_t boot;     /* not configured (no GAINS) since power-up */
    uint8_t watchdog;
    /* hardware inputs (latched by TICK in the emulator, by the ISR on a board) */
    uint16_t encoder_raw[BL_CHANNELS];
    int16_t current_ma[BL_CHANNELS];
    /* outputs */
    int16_t angle[BL_CHANNELS];
    int16_t duty_q15[BL_CHANNELS];
    uint8_t brake;
    uint8_t ilimit;
    /* link bookkeeping */
    uint16_t tx_seq;
    uint16_t rx_bad;
    uint16_t rx_stale;
    uint16_t watchdog_trips;
    bl_framer_t framer;
} bl_board_t;

void bl_board_init(bl_board_t *b, uint8_t id, uint32_t counts_per_rev);

/* Feed one received byte; returns an enum bl_event. */
int bl_board_rx_byte(bl_board_t *b, uint8_t byte);

/* Handle one decoded message (used by rx_byte; exposed for tests). */
int bl_board_handle(bl_board_t *b, const bl_message_t *m);

/* One control cycle: read encoders, watchdog, PD, current limit, PWM. */
void bl_board_control_step(bl_board_t *b);

/* Build the MEASUREMENT frame for the current state (advances tx seq). */
size_t bl_board_measurement_frame(bl_board_t *b, uint8_t *out, size_t cap);

#endif

/* Host <-> board protocol: message layouts (little endian) and framing.
 *
 * A frame on the wire is COBS(payload || crc16_le(payload)) followed by 0x00.
 * Host -> board: REFERENCE, GAINS, TICK (emulator only: the simulated
 * hardware inputs, encoder counters and current-sense readings).
 * Board -> host: MEASUREMENT.
 */
#ifndef BL_PROTOCOL_H
#define BL_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#define BL_CHANNELS 4

#define BL_MSG_REFERENCE 0x01u
#define BL_MSG_GAINS 0x02u
#define BL_MSG_TICK 0x03u
#define BL_MSG_MEASUREMENT 0x81u

#define BL_REFERENCE_LEN 13u   /* type, board, seq16, flags, 4 x i16 angle */
#define BL_GAINS_LEN 23u       /* type, board, seq16, 4 x u16 kp, 4 x u16 kd, u16 ilim_ma, u8 watchdog */
#define BL_TICK_LEN 20u        /* type, board, tick16, 4 x u16 encoder, 4 x i16 current_ma */
#define BL_MEASUREMENT_LEN 37u /* type, board, seq16, ack16, status, 4 x (angle, current, duty), 3 x u16 counters */
#define BL_MAX_PAYLOAD 37u
#define BL_MAX_FRAME (BL_MAX_PAYLOAD + 2u + BL_MAX_PAYLOAD / 254u + 2u)

/* REFERENCE flags */
#define BL_REF_ENABLE 0x01u

/* MEASUREMENT status bits */
#define BL_ST_WATCHDOG 0x01u  /* no valid reference for N cycles: braking */
#define BL_ST_BOOT 0x02u      /* reset: not configured (no GAINS) since power-up */
#define BL_ST_ILIMIT 0x04u    /* current limit active on some channel */
#define BL_ST_GAINS 0x08u     /* gains have been set */
#define BL_ST_BRAKE 0x10u     /* motors braked (watchdog, boot, disabled) */

typedef struct {
    uint8_t board;
    uint16_t seq;
    uint8_t flags;
    int16_t angle[BL_CHANNELS]; /* 16-bit joint angle, 65536 = 2 pi */
} bl_reference_t;

typedef struct {
    uint8_t board;
    uint16_t seq;
    uint16_t kp_q8[BL_CHANNELS];  /* duty(Q15) per angle count, Q8.8 */
    uint16_t kd_q4[BL_CHANNELS];  /* duty(Q15) per (angle count per cycle), Q12.4 */
    uint16_t current_limit_ma;
    uint8_t watchdog_cycles;
} bl_gains_t;

typedef struct {
    uint8_t board;
    uint16_t tick;
    uint16_t encoder[BL_CHANNELS];   /* raw 16-bit quadrature counters */
    int16_t current_ma[BL_CHANNELS]; /* current-sense readings [mA] */
} bl_tick_t;

typedef struct {
    uint8_t board;
    uint16_t seq;
    uint16_t ack;
    uint8_t status;
    int16_t angle[BL_CHANNELS];
    int16_t current_ma[BL_CHANNELS];
    int16_t duty_q15[BL_CHANNELS];
    uint16_t rx_bad;
    uint16_t rx_stale;
    uint16_t watchdog_trips;
} bl_measurement_t;

typedef union {
    bl_reference_t reference;
    bl_gains_t gains;
    bl_tick_t tick;
    bl_measurement_t measurement;
} bl_message_body_t;

typedef struct {
    uint8_t type;
    bl_message_body_t body;
} bl_message_t;

/* Serialize `msg` into a complete frame (COBS + CRC + 0x00) in `out`
 * (capacity >= BL_MAX_FRAME); returns the frame length or 0 on error. */
size_t bl_frame_encode(const bl_message_t *msg, uint8_t *out, size_t cap);

/* Parse one frame's bytes (without the 0x00 delimiter). Returns 0 and fills
 * `msg` on success; -1 malformed COBS, -2 bad CRC, -3 bad length / type. */
int bl_frame_decode(const uint8_t *frame, size_t len, bl_message_t *msg);

/* Byte-stream reassembly into frames. */
typedef struct {
    uint8_t buf[BL_MAX_FRAME];
    size_t len;
    uint8_t overflow;
} bl_framer_t;

void bl_framer_init(bl_framer_t *f);
/* Feed one byte. Returns 1 when a frame is complete (then its bytes are in
 * f->buf[0..f->len)), -1 when an over-long frame was dropped, else 0.
 * Call bl_framer_consume() after handling a complete frame. */
int bl_framer_push(bl_framer_t *f, uint8_t byte);
void bl_framer_consume(bl_framer_t *f);

#endif

/* Cost of one board cycle: receiving a reference frame, the control step (4 channels)
 * and building the measurement frame. Run under callgrind (toggle-collect one of
 * bl_board_rx_byte, bl_board_control_step, bl_board_measurement_frame) or timed. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "bl_board.h"

int main(int argc, char **argv)
{
    bl_board_t b;
    bl_message_t g;
    long cycles = argc > 1 ? atol(argv[1]) : 1000000L, k;
    int i;
    struct timespec t0, t1;
    volatile int32_t sink = 0;
    uint8_t frame[BL_MAX_FRAME], out[BL_MAX_FRAME];
    bl_message_t r;
    size_t fn, j;
    bl_board_init(&b, 0, 102000u);
    g.type = BL_MSG_GAINS;
    g.body.gains.board = 0;
    g.body.gains.seq = 1;
    for (i = 0; i < 4; ++i) {
        g.body.gains.kp_q8[i] = 20000;
        g.body.gains.kd_q4[i] = 3000;
    }
    g.body.gains.current_limit_ma = 3000;
    g.body.gains.watchdog_cycles = 255;
    (void)bl_board_handle(&b, &g);
    r.type = BL_MSG_REFERENCE;
    r.body.reference.board = 0;
    r.body.reference.flags = BL_REF_ENABLE;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (k = 0; k < cycles; ++k) {
        r.body.reference.seq = (uint16_t)(k + 2);
        for (i = 0; i < 4; ++i) {
            r.body.reference.angle[i] = (int16_t)(k * 3 * (i + 1));
            b.encoder_raw[i] = (uint16_t)(k * (i + 1));
            b.current_ma[i] = (int16_t)((k * 7) % 5000);
        }
        fn = bl_frame_encode(&r, frame, sizeof frame); /* the host's side, not firmware work */
        for (j = 0; j < fn; ++j) (void)bl_board_rx_byte(&b, frame[j]);
        bl_board_control_step(&b);
        sink += (int32_t)bl_board_measurement_frame(&b, out, sizeof out) + b.duty_q15[0];
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    printf("%ld cycles, %.1f ns per cycle (host frame encode + board rx, control step, measurement frame)\n", cycles,
           ((double)(t1.tv_sec - t0.tv_sec) * 1e9 + (double)(t1.tv_nsec - t0.tv_nsec)) / (double)cycles);
    return sink == 12345 ? 1 : 0;
}

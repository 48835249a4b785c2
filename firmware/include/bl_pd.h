/* Fixed-point joint channel: encoder unwrapping, 16-bit angle, PD, current limit.
 *
 * Angles: int16, 65536 counts = one joint revolution (2 pi rad), wrapping.
 * Duty:   int16 Q15, +-32767 = +-100 % PWM.
 * Gains:  kp Q8.8 [duty Q15 per angle count], kd Q12.4 [duty Q15 per
 *         (angle count per control cycle)].
 */
#ifndef BL_PD_H
#define BL_PD_H

#include <stdint.h>

#define BL_DUTY_MAX 32767

typedef struct {
    int32_t count;      /* unwrapped encoder count (relative to power-up zero) */
    uint16_t last_raw;  /* last raw 16-bit counter value */
    uint8_t have_raw;
    int16_t prev_error; /* angle counts */
    uint8_t have_prev;
} bl_channel_t;

/* Floor arithmetic shift right, portable for negative values. */
int32_t bl_asr32(int32_t x, unsigned n);
int64_t bl_asr64(int64_t x, unsigned n);

/* Wrap any int32 into the int16 range (modulo 65536). */
int16_t bl_wrap16(int32_t x);

/* Reciprocal scale for bl_channel_angle: round(2^48 / counts_per_rev). */
int64_t bl_angle_scale_q32(uint32_t counts_per_rev);

/* Unwrap the raw 16-bit counter and return the 16-bit joint angle.
 * The first reading is sign-extended (power-up within +-32767 counts of zero). */
int16_t bl_channel_angle(bl_channel_t *ch, uint16_t raw, int64_t scale_q32);

/* PD law (4.6) in fixed point; `de` is the error difference over one cycle. */
int16_t bl_pd_duty(uint16_t kp_q8, uint16_t kd_q4, int16_t error, int32_t de);

/* Scale `duty` down when |current| exceeds `limit_ma` in the driving direction.
 * Sets *active to 1 when limiting. limit_ma == 0 disables the limit. */
int16_t bl_current_limit(int16_t duty, int16_t current_ma, uint16_t limit_ma, uint8_t *active);

#endif

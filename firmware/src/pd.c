#include "bl_pd.h"

int32_t bl_asr32(int32_t x, unsigned n)
{
    return x < 0 ? ~(~x >> n) : (x >> n);
}

int64_t bl_asr64(int64_t x, unsigned n)
{
    return x < 0 ? ~(~x >> n) : (x >> n);
}

int16_t bl_wrap16(int32_t x)
{
    uint32_t u = ((uint32_t)x) & 0xFFFFu;
    return (int16_t)(u >= 0x8000u ? (int32_t)u - 0x10000 : (int32_t)u);
}

int64_t bl_angle_scale_q32(uint32_t counts_per_rev)
{
    int64_t one = (int64_t)1 << 48;
    if (counts_per_rev == 0u) return 0;
    return (one + (int64_t)(counts_per_rev / 2u)) / (int64_t)counts_per_rev;
}

int16_t bl_channel_angle(bl_channel_t *ch, uint16_t raw, int64_t scale_q32)
{
    if (!ch->have_raw) {
        ch->count = (int32_t)bl_wrap16((int32_t)raw);
        ch->have_raw = 1;
    } else {
        ch->count += (int32_t)bl_wrap16((int32_t)raw - (int32_t)ch->last_raw);
    }
    ch->last_raw = raw;
    return bl_wrap16((int32_t)bl_asr64((int64_t)ch->count * scale_q32 + ((int64_t)1 << 31), 32)); /* nearest */
}

int16_t bl_pd_duty(uint16_t kp_q8, uint16_t kd_q4, int16_t error, int32_t de)
{
    int32_t u;
    if (de > 32767) de = 32767;
    if (de < -32767) de = -32767;
    u = bl_asr32((int32_t)kp_q8 * (int32_t)error, 8) + bl_asr32((int32_t)kd_q4 * de, 4);
    if (u > BL_DUTY_MAX) u = BL_DUTY_MAX;
    if (u < -BL_DUTY_MAX) u = -BL_DUTY_MAX;
    return (int16_t)u;
}

int16_t bl_current_limit(int16_t duty, int16_t current_ma, uint16_t limit_ma, uint8_t *active)
{
    int32_t mag = current_ma < 0 ? -(int32_t)current_ma : (int32_t)current_ma;
    int32_t u = duty;
    if (limit_ma == 0u || mag <= (int32_t)limit_ma) return duty;
    if ((u > 0 && current_ma > 0) || (u < 0 && current_ma < 0)) {
        u = (u * (int32_t)limit_ma) / mag; /* truncation toward zero: |u| only shrinks */
        *active = 1;
    }
    return (int16_t)u;
}

/* Unit tests of the firmware core, run on the host by `make test`. */
#include <stdio.h>
#include <string.h>

#include "bl_board.h"
#include "bl_cobs.h"
#include "bl_crc16.h"
#include "bl_pd.h"
#include "bl_protocol.h"

static int g_failed_checks;

#define CHECK(cond)                                                            \
    do {                                                                       \
        if (!(cond)) {                                                         \
            printf("  %s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            ++g_failed_checks;                                                 \
            return;                                                            \
        }                                                                      \
    } while (0)

static uint32_t g_rng = 0x12345678u;
static uint32_t rnd(void) /* xorshift32: deterministic */
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 17;
    g_rng ^= g_rng << 5;
    return g_rng;
}

static void test_crc16_check_value(void)
{
    const uint8_t s[] = "123456789";
    CHECK(bl_crc16(BL_CRC16_INIT, s, 9) == 0x29B1u);
}

static void test_cobs_roundtrip(void)
{
    uint8_t src[600], enc[BL_COBS_MAX_ENCODED(600)], dec[600];
    int trial;
    for (trial = 0; trial < 2000; ++trial) {
        size_t len = rnd() % 600u, i, n;
        int m;
        for (i = 0; i < len; ++i) src[i] = (uint8_t)((rnd() % 4u) ? rnd() : 0u);
        n = bl_cobs_encode(src, len, enc, sizeof enc);
        CHECK(n > 0 && n <= BL_COBS_MAX_ENCODED(len));
        for (i = 0; i < n; ++i) CHECK(enc[i] != 0);
        m = bl_cobs_decode(enc, n, dec, sizeof dec);
        CHECK(m == (int)len);
        CHECK(memcmp(src, dec, len) == 0);
    }
}

static void test_cobs_rejects_malformed(void)
{
    const uint8_t zero_code[] = {0x00, 0x11};
    const uint8_t overrun[] = {0x05, 0x11, 0x22};
    uint8_t dec[16];
    CHECK(bl_cobs_decode(zero_code, 2, dec, sizeof dec) == -1);
    CHECK(bl_cobs_decode(overrun, 3, dec, sizeof dec) == -1);
    CHECK(bl_cobs_decode(overrun, 3, dec, 0) == -1);
}

static bl_message_t sample(uint8_t type)
{
    bl_message_t m;
    int i;
    memset(&m, 0, sizeof m);
    m.type = type;
    if (type == BL_MSG_REFERENCE) {
        m.body.reference.board = 3;
        m.body.reference.seq = 0xFF00u;
        m.body.reference.flags = BL_REF_ENABLE;
        for (i = 0; i < 4; ++i) m.body.reference.angle[i] = (int16_t)(i * 1000 - 1500);
    } else if (type == BL_MSG_GAINS) {
        m.body.gains.board = 1;
        m.body.gains.seq = 7;
        for (i = 0; i < 4; ++i) {
            m.body.gains.kp_q8[i] = (uint16_t)(100 * i);
            m.body.gains.kd_q4[i] = (uint16_t)(65535 - i);
        }
        m.body.gains.current_limit_ma = 3000;
        m.body.gains.watchdog_cycles = 5;
    } else if (type == BL_MSG_TICK) {
        m.body.tick.board = 2;
        m.body.tick.tick = 9;
        for (i = 0; i < 4; ++i) {
            m.body.tick.encoder[i] = (uint16_t)(65535 - 17 * i);
            m.body.tick.current_ma[i] = (int16_t)(-32768 + i);
        }
    } else {
        m.body.measurement.board = 0;
        m.body.measurement.seq = 1;
        m.body.measurement.ack = 2;
        m.body.measurement.status = BL_ST_BOOT | BL_ST_BRAKE;
        for (i = 0; i < 4; ++i) {
            m.body.measurement.angle[i] = (int16_t)(i - 2);
            m.body.measurement.current_ma[i] = (int16_t)(100 * i);
            m.body.measurement.duty_q15[i] = (int16_t)(-32767 + i);
        }
        m.body.measurement.rx_bad = 4;
        m.body.measurement.rx_stale = 5;
        m.body.measurement.watchdog_trips = 6;
    }
    return m;
}

static void test_frame_roundtrip_all_types(void)
{
    const uint8_t types[] = {BL_MSG_REFERENCE, BL_MSG_GAINS, BL_MSG_TICK, BL_MSG_MEASUREMENT};
    int k;
    for (k = 0; k < 4; ++k) {
        bl_message_t m = sample(types[k]), d;
        uint8_t f[BL_MAX_FRAME], f2[BL_MAX_FRAME];
        size_t n = bl_frame_encode(&m, f, sizeof f), n2;
        CHECK(n > 1 && f[n - 1] == 0);
        CHECK(bl_frame_decode(f, n - 1, &d) == 0);
        n2 = bl_frame_encode(&d, f2, sizeof f2);
        CHECK(n2 == n && memcmp(f, f2, n) == 0);
    }
}

static void test_every_single_bit_flip_is_rejected(void)
{
    bl_message_t m = sample(BL_MSG_MEASUREMENT), d;
    uint8_t f[BL_MAX_FRAME];
    size_t n = bl_frame_encode(&m, f, sizeof f), i;
    int bit;
    for (i = 0; i + 1 < n; ++i) {
        for (bit = 0; bit < 8; ++bit) {
            f[i] = (uint8_t)(f[i] ^ (1u << bit));
            CHECK(bl_frame_decode(f, n - 1, &d) != 0);
            f[i] = (uint8_t)(f[i] ^ (1u << bit));
        }
    }
}

/* Fuzz: random bytes and mutated valid frames into the decoder and a board.
 * Nothing crashes; anything accepted re-encodes to exactly the bytes received
 * (so its CRC was valid). */
static void test_fuzz_frame_parser(void)
{
    bl_board_t b;
    bl_message_t base = sample(BL_MSG_REFERENCE), d;
    uint8_t valid[BL_MAX_FRAME], buf[80], re[BL_MAX_FRAME];
    size_t vn = bl_frame_encode(&base, valid, sizeof valid);
    long trial, accepted_mutants = 0;
    bl_board_init(&b, 3, 102000u);
    for (trial = 0; trial < 300000; ++trial) {
        size_t len, i;
        if (trial % 2) {
            len = rnd() % sizeof buf;
            for (i = 0; i < len; ++i) buf[i] = (uint8_t)rnd();
        } else {
            int flips = 1 + (int)(rnd() % 4u);
            len = vn - 1;
            memcpy(buf, valid, len);
            while (flips--) buf[rnd() % len] = (uint8_t)rnd();
        }
        if (bl_frame_decode(buf, len, &d) == 0) {
            size_t rn = bl_frame_encode(&d, re, sizeof re);
            CHECK(rn == len + 1 && memcmp(re, buf, len) == 0);
            if (trial % 2 == 0 && memcmp(buf, valid, len) != 0) ++accepted_mutants;
        }
        for (i = 0; i < len; ++i) (void)bl_board_rx_byte(&b, buf[i]);
        (void)bl_board_rx_byte(&b, 0);
    }
    CHECK(accepted_mutants < 10); /* 2^-16 per corrupted frame at most */
}

static void test_pd_law_fixed_point(void)
{
    CHECK(bl_pd_duty(256, 0, 0, 0) == 0);
    CHECK(bl_pd_duty(256, 0, 100, 0) == 100);     /* kp 1.0: one duty LSB per count */
    CHECK(bl_pd_duty(256, 0, -100, 0) == -100);
    CHECK(bl_pd_duty(128, 0, -3, 0) == -2);       /* floor(-1.5) */
    CHECK(bl_pd_duty(0, 16, 0, -7) == -7);        /* kd 1.0 */
    CHECK(bl_pd_duty(65535, 0, 32767, 0) == BL_DUTY_MAX);
    CHECK(bl_pd_duty(65535, 65535, -32768, -70000) == -BL_DUTY_MAX);
    CHECK(bl_wrap16(32000 - (-32000)) == -1536); /* shortest way across +-pi */
}

static void test_current_limit(void)
{
    uint8_t act = 0;
    CHECK(bl_current_limit(10000, 2000, 3000, &act) == 10000 && act == 0);
    CHECK(bl_current_limit(10000, 6000, 3000, &act) == 5000 && act == 1);
    act = 0;
    CHECK(bl_current_limit(-10000, 6000, 3000, &act) == -10000 && act == 0); /* braking: allowed */
    CHECK(bl_current_limit(-10000, -4000, 3000, &act) == -7500 && act == 1);
    CHECK(bl_current_limit(10000, 32767, 0, &act) == 10000);
}

static void test_encoder_unwrap_and_angle(void)
{
    bl_channel_t ch;
    int64_t s = bl_angle_scale_q32(65536u);
    uint16_t raw = 65000u;
    int k;
    memset(&ch, 0, sizeof ch);
    CHECK(bl_channel_angle(&ch, raw, s) == -536);
    for (k = 0; k < 100; ++k) {
        raw = (uint16_t)(raw + 300u); /* crosses the 16-bit wrap */
        (void)bl_channel_angle(&ch, raw, s);
    }
    CHECK(ch.count == -536 + 30000);
    s = bl_angle_scale_q32(102000u);
    memset(&ch, 0, sizeof ch);
    CHECK(bl_channel_angle(&ch, 25500u, s) == 16384); /* quarter turn */
}

static void feed(bl_board_t *b, const bl_message_t *m)
{
    uint8_t f[BL_MAX_FRAME];
    size_t n = bl_frame_encode(m, f, sizeof f), i;
    for (i = 0; i < n; ++i) (void)bl_board_rx_byte(b, f[i]);
}

static void setup_running(bl_board_t *b, uint16_t *seq)
{
    bl_message_t g = sample(BL_MSG_GAINS), r = sample(BL_MSG_REFERENCE);
    int i;
    bl_board_init(b, 3, 65536u);
    g.body.gains.board = 3;
    g.body.gains.seq = (*seq)++;
    for (i = 0; i < 4; ++i) {
        g.body.gains.kp_q8[i] = 512;
        g.body.gains.kd_q4[i] = 0;
    }
    feed(b, &g);
    r.body.reference.seq = (*seq)++;
    for (i = 0; i < 4; ++i) r.body.reference.angle[i] = 100;
    feed(b, &r);
    bl_board_control_step(b);
}

static void test_boot_brakes_until_configured_and_referenced(void)
{
    bl_board_t b;
    uint16_t seq = 1;
    bl_message_t r = sample(BL_MSG_REFERENCE);
    bl_board_init(&b, 3, 65536u);
    bl_board_control_step(&b);
    CHECK(b.brake && b.boot && b.duty_q15[0] == 0);
    feed(&b, &r); /* a reference alone does not start an unconfigured board */
    bl_board_control_step(&b);
    CHECK(b.brake && b.boot && b.duty_q15[0] == 0);
    setup_running(&b, &seq);
    CHECK(!b.brake && !b.boot && b.duty_q15[0] == 200);
}

static void test_watchdog_brakes_and_recovers(void)
{
    bl_board_t b;
    bl_message_t r = sample(BL_MSG_REFERENCE);
    uint16_t seq = 1;
    int k;
    setup_running(&b, &seq);
    for (k = 0; k < (int)BL_DEFAULT_WATCHDOG_CYCLES - 1; ++k) bl_board_control_step(&b);
    CHECK(!b.watchdog && b.duty_q15[0] == 200); /* N-1 cycles without reference: still running */
    bl_board_control_step(&b);
    CHECK(b.watchdog && b.brake && b.duty_q15[0] == 0 && b.watchdog_trips == 1);
    r.body.reference.seq = seq++;
    feed(&b, &r);
    bl_board_control_step(&b);
    CHECK(!b.watchdog && !b.brake && b.watchdog_trips == 1);
}

static void test_stale_duplicate_and_foreign_frames_rejected(void)
{
    bl_board_t b;
    bl_message_t r = sample(BL_MSG_REFERENCE);
    uint16_t seq = 0xFFF0u;
    setup_running(&b, &seq);
    r.body.reference.seq = (uint16_t)(seq - 1u); /* duplicate of the last one */
    r.body.reference.angle[0] = 9999;
    feed(&b, &r);
    r.body.reference.seq = (uint16_t)(seq - 5u); /* late */
    feed(&b, &r);
    CHECK(b.rx_stale == 2 && b.ref[0] == 100);
    r.body.reference.seq = (uint16_t)(seq + 20u); /* newer, across the 16-bit wrap */
    feed(&b, &r);
    CHECK(b.ref[0] == 9999 && b.rx_stale == 2);
    r.body.reference.board = 2;
    r.body.reference.seq = (uint16_t)(seq + 21u);
    r.body.reference.angle[0] = 1;
    feed(&b, &r);
    CHECK(b.rx_bad == 1 && b.ref[0] == 9999);
}

static void test_overlong_frame_dropped(void)
{
    bl_board_t b;
    int i, ev = 0;
    bl_board_init(&b, 0, 65536u);
    for (i = 0; i < 500; ++i) CHECK(bl_board_rx_byte(&b, 0x55) == BL_EV_NONE);
    ev = bl_board_rx_byte(&b, 0);
    CHECK(ev == BL_EV_BAD && b.rx_bad == 1);
}

int main(void)
{
    struct {
        const char *name;
        void (*fn)(void);
    } tests[] = {
        {"crc16_check_value", test_crc16_check_value},
        {"cobs_roundtrip", test_cobs_roundtrip},
        {"cobs_rejects_malformed", test_cobs_rejects_malformed},
        {"frame_roundtrip_all_types", test_frame_roundtrip_all_types},
        {"every_single_bit_flip_is_rejected", test_every_single_bit_flip_is_rejected},
        {"fuzz_frame_parser", test_fuzz_frame_parser},
        {"pd_law_fixed_point", test_pd_law_fixed_point},
        {"current_limit", test_current_limit},
        {"encoder_unwrap_and_angle", test_encoder_unwrap_and_angle},
        {"boot_brakes_until_configured_and_referenced", test_boot_brakes_until_configured_and_referenced},
        {"watchdog_brakes_and_recovers", test_watchdog_brakes_and_recovers},
        {"stale_duplicate_and_foreign_frames_rejected", test_stale_duplicate_and_foreign_frames_rejected},
        {"overlong_frame_dropped", test_overlong_frame_dropped},
    };
    int n = (int)(sizeof tests / sizeof tests[0]), i, passed = 0, failed = 0;
    for (i = 0; i < n; ++i) {
        int before = g_failed_checks;
        tests[i].fn();
        if (g_failed_checks == before) {
            ++passed;
        } else {
            ++failed;
            printf("FAIL %s\n", tests[i].name);
        }
    }
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}

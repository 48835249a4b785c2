/* Board emulator: the firmware core compiled for the host, one process per board.
 *
 * Talks the board protocol on stdin/stdout (the slave side of a pseudo-terminal).
 *   bl_emulator --id N [--mode lockstep|realtime] [--cpr COUNTS] [--period-us US]
 * lockstep: a control cycle runs on every TICK frame (simulated time).
 * realtime: a control cycle runs every period on the monotonic clock; TICK
 *           frames only latch the hardware inputs.
 * After each cycle the MEASUREMENT frame is sent.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>
#include <unistd.h>

#include "bl_board.h"

static volatile sig_atomic_t g_stop = 0;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static int write_all(int fd, const uint8_t *buf, size_t len)
{
    while (len > 0) {
        ssize_t n = write(fd, buf, len);
        if (n < 0) {
            if (errno == EINTR) continue;
            return -1;
        }
        buf += n;
        len -= (size_t)n;
    }
    return 0;
}

static int send_measurement(bl_board_t *b)
{
    uint8_t frame[BL_MAX_FRAME];
    size_t n = bl_board_measurement_frame(b, frame, sizeof frame);
    return n ? write_all(STDOUT_FILENO, frame, n) : -1;
}

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* Read what is available; run cycles on TICK in lockstep. 0 ok, -1 link closed. */
static int service_input(bl_board_t *b, int lockstep)
{
    uint8_t buf[256];
    ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
    ssize_t i;
    if (n == 0) return -1;
    if (n < 0) return (errno == EINTR || errno == EAGAIN) ? 0 : -1;
    for (i = 0; i < n; ++i) {
        int ev = bl_board_rx_byte(b, buf[i]);
        if (lockstep && ev == BL_EV_TICK) {
            bl_board_control_step(b);
            if (send_measurement(b) != 0) return -1;
        }
    }
    return 0;
}

/* A whole decimal number in [lo, hi] or -1 (garbage, trailing characters, out of range). */
static long parse_long(const char *s, long lo, long hi)
{
    char *end;
    long v;
    errno = 0;
    v = strtol(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) return -1;
    return v;
}

int main(int argc, char **argv)
{
    bl_board_t board;
    int lockstep = 1, i;
    long id = 0, cpr = 102000, period_us = 4000;
    int64_t next;
    if (argc % 2 == 0) {
        fprintf(stderr, "bl_emulator: option %s needs a value\n", argv[argc - 1]);
        return 2;
    }
    for (i = 1; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--id") == 0) id = parse_long(argv[i + 1], 0, 255);
        else if (strcmp(argv[i], "--mode") == 0) {
            if (strcmp(argv[i + 1], "realtime") != 0 && strcmp(argv[i + 1], "lockstep") != 0) {
                fprintf(stderr, "bl_emulator: --mode must be lockstep or realtime, got %s\n", argv[i + 1]);
                return 2;
            }
            lockstep = strcmp(argv[i + 1], "realtime") != 0;
        } else if (strcmp(argv[i], "--cpr") == 0) cpr = parse_long(argv[i + 1], 1, 0x7FFFFFFFL);
        else if (strcmp(argv[i], "--period-us") == 0) period_us = parse_long(argv[i + 1], 1, 10000000L);
        else {
            fprintf(stderr, "bl_emulator: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (id < 0 || cpr < 0 || period_us < 0) {
        fprintf(stderr, "bl_emulator: bad --id (0..255), --cpr (> 0) or --period-us (1..10^7)\n");
        return 2;
    }
    signal(SIGTERM, on_signal);
    signal(SIGINT, on_signal);
    bl_board_init(&board, (uint8_t)id, (uint32_t)cpr);
    next = now_ns() + period_us * 1000;
    while (!g_stop) {
        fd_set rd;
        struct timespec to, *top = NULL;
        int r;
        FD_ZERO(&rd);
        FD_SET(STDIN_FILENO, &rd);
        if (!lockstep) {
            int64_t wait = next - now_ns();
            if (wait < 0) wait = 0;
            to.tv_sec = (time_t)(wait / 1000000000);
            to.tv_nsec = (long)(wait % 1000000000);
            top = &to;
        }
        r = pselect(STDIN_FILENO + 1, &rd, NULL, NULL, top, NULL);
        if (r < 0 && errno != EINTR) break;
        if (r > 0 && service_input(&board, lockstep) != 0) break;
        if (!lockstep && now_ns() >= next) {
            bl_board_control_step(&board);
            if (send_measurement(&board) != 0) break;
            next += period_us * 1000;
            if (now_ns() - next > period_us * 1000) next = now_ns() + period_us * 1000; /* overrun */
        }
    }
    return 0;
}

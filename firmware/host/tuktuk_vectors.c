/*
 * tuktuk_vectors.c - host build of the firmware's protocol code, for the byte-for-byte test
 * against the Python side (tests/firmware/test_firmware_protocol.py).
 *
 * Reads one command per line on stdin and prints one line of lowercase hex per command:
 *   crc HEX                                   -> CRC-16/MCRF4XX of the bytes, 4 hex digits
 *   cobs HEX                                  -> COBS encoding (no delimiter)
 *   sample SEQ T_US SX SY SZ DX DY DZ FLAGS   -> the sample frame as on the wire
 *   config SEQ T_US RATE RANGE DLPF DIV MAJ MIN PAT WHO_SEAT WHO_DIFF DROPPED
 *   text HEX                                  -> the text frame of those bytes
 *   sensor IDX ADDR WHO PART RANGE STATE DIV CFG ACFG ACFG2 INTEN PWR KHZ10 DUP SAT LOST
 * Bad lines print "error ..." and make the exit status 1.
 *
 * Build: gcc -std=c99 -Wall -Wextra -O2 -I../protocol tuktuk_vectors.c ../protocol/tuktuk_protocol.c
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tuktuk_protocol.h"

static void print_hex(const uint8_t *b, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        printf("%02x", b[i]);
    printf("\n");
}

static int parse_hex(const char *s, uint8_t *out, size_t cap, size_t *n)
{
    size_t len = strlen(s), i;
    if (len % 2 != 0 || len / 2 > cap)
        return -1;
    for (i = 0; i < len / 2; i++) {
        unsigned v;
        if (sscanf(s + 2 * i, "%2x", &v) != 1)
            return -1;
        out[i] = (uint8_t)v;
    }
    *n = len / 2;
    return 0;
}

int main(void)
{
    char line[1024];
    int status = 0;
    while (fgets(line, sizeof line, stdin)) {
        char kind[16], arg[600];
        uint8_t buf[300], out[TT_WIRE_MAX + 300];
        size_t n = 0, len;
        line[strcspn(line, "\r\n")] = 0;
        if (line[0] == 0)
            continue;
        arg[0] = 0;
        if (sscanf(line, "%15s %599s", kind, arg) < 1) {
            printf("error empty\n");
            status = 1;
        } else if (strcmp(kind, "crc") == 0 || strcmp(kind, "cobs") == 0 ||
                   strcmp(kind, "text") == 0) {
            if (parse_hex(arg, buf, 253, &n) != 0) {
                printf("error hex\n");
                status = 1;
                continue;
            }
            if (kind[0] == 'c' && kind[1] == 'r') {
                printf("%04x\n", tt_crc16_mcrf4xx(0xFFFFu, buf, n));
            } else if (kind[0] == 'c') {
                len = tt_cobs_encode(buf, n, out);
                print_hex(out, len);
            } else {
                len = tt_build_text(out, (const char *)buf, n);
                print_hex(out, len);
            }
        } else if (strcmp(kind, "sample") == 0) {
            long seq, sx, sy, sz, dx, dy, dz, flags;
            unsigned long t_us;
            int16_t seat[3], diff[3];
            if (sscanf(line, "%*s %ld %lu %ld %ld %ld %ld %ld %ld %ld", &seq, &t_us, &sx, &sy, &sz,
                       &dx, &dy, &dz, &flags) != 9) {
                printf("error sample\n");
                status = 1;
                continue;
            }
            seat[0] = (int16_t)sx; seat[1] = (int16_t)sy; seat[2] = (int16_t)sz;
            diff[0] = (int16_t)dx; diff[1] = (int16_t)dy; diff[2] = (int16_t)dz;
            len = tt_build_sample(out, (uint16_t)seq, (uint32_t)t_us, seat, diff, (uint8_t)flags);
            print_hex(out, len);
        } else if (strcmp(kind, "config") == 0) {
            unsigned long v[12];
            tt_config c;
            if (sscanf(line, "%*s %lu %lu %lu %lu %lu %lu %lu %lu %lu %lu %lu %lu", &v[0], &v[1],
                       &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10],
                       &v[11]) != 12) {
                printf("error config\n");
                status = 1;
                continue;
            }
            c.seq = (uint16_t)v[0]; c.t_us = (uint32_t)v[1]; c.rate_hz = (uint16_t)v[2];
            c.range_g = (uint8_t)v[3]; c.dlpf_cfg = (uint8_t)v[4]; c.smplrt_div = (uint8_t)v[5];
            c.fw_major = (uint8_t)v[6]; c.fw_minor = (uint8_t)v[7]; c.fw_patch = (uint8_t)v[8];
            c.whoami_seat = (uint8_t)v[9]; c.whoami_diff = (uint8_t)v[10];
            c.tx_dropped_total = (uint16_t)v[11];
            len = tt_build_config(out, &c);
            print_hex(out, len);
        } else if (strcmp(kind, "sensor") == 0) {
            unsigned long v[16];
            tt_sensor s;
            if (sscanf(line, "%*s %lu %lu %lu %lu %lu %lu %lu %lu %lu %lu %lu %lu %lu %lu %lu %lu",
                       &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9],
                       &v[10], &v[11], &v[12], &v[13], &v[14], &v[15]) != 16) {
                printf("error sensor\n");
                status = 1;
                continue;
            }
            s.index = (uint8_t)v[0]; s.addr = (uint8_t)v[1]; s.whoami = (uint8_t)v[2];
            s.part = (uint8_t)v[3]; s.range_g = (uint8_t)v[4]; s.state = (uint8_t)v[5];
            s.smplrt_div = (uint8_t)v[6]; s.config = (uint8_t)v[7];
            s.accel_config = (uint8_t)v[8]; s.accel_config2 = (uint8_t)v[9];
            s.int_enable = (uint8_t)v[10]; s.pwr_mgmt_1 = (uint8_t)v[11];
            s.i2c_khz_10 = (uint8_t)v[12]; s.duplicates = (uint16_t)v[13];
            s.saturated = (uint16_t)v[14]; s.lost = (uint16_t)v[15];
            len = tt_build_sensor(out, &s);
            print_hex(out, len);
        } else {
            printf("error unknown %s\n", kind);
            status = 1;
        }
    }
    return status;
}

/*
 * tuktuk_protocol.h - the tuktuk wire protocol in plain C (C99), shared by the UNO sketch
 * (avr-gcc) and the host test program (gcc).
 *
 * Every frame on the wire is COBS(payload + crc16_le(payload)) followed by one 0x00 byte
 * (team contract "Wire protocol"; ../shared/spec/acquisition.md "A wire format that fits").
 * The CRC is CRC-16/MCRF4XX: poly 0x1021 reflected (0x8408), init 0xFFFF, no final xor;
 * check("123456789") = 0x6F91. All multi-byte fields are little-endian.
 *
 *   sample frame, type 0x01, 20-byte payload -> 22 with CRC -> 24 bytes on the wire
 *   config frame, type 0x02, 20-byte payload -> 24 bytes on the wire
 *   text frame,   type 0x03, 1 + (1..64) bytes -> up to 69 bytes on the wire
 *
 * No allocation, no globals: the caller owns every buffer.
 */
#ifndef TUKTUK_PROTOCOL_H
#define TUKTUK_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TT_PROTOCOL_VERSION 1

#define TT_FRAME_SAMPLE 0x01
#define TT_FRAME_CONFIG 0x02
#define TT_FRAME_TEXT 0x03

/* Payload length of sample and config frames (type byte included, CRC excluded). */
#define TT_PAYLOAD_LEN 20
/* A sample or config frame on the wire: 22 bytes + 1 COBS overhead + 1 delimiter. */
#define TT_WIRE_LEN 24
/* Longest text in a text frame, and the longest frame of all on the wire. */
#define TT_TEXT_MAX 64
#define TT_WIRE_MAX (1 + TT_TEXT_MAX + 2 + 1 + 1)

/* Sample-frame flags (byte 19). */
#define TT_FLAG_SEAT_OK (1u << 0)
#define TT_FLAG_DIFF_OK (1u << 1)
#define TT_FLAG_SEAT_FIFO_OVERFLOW (1u << 2)
#define TT_FLAG_DIFF_FIFO_OVERFLOW (1u << 3)
#define TT_FLAG_TX_DROPPED (1u << 4) /* >= 1 frame dropped since the last frame sent */
#define TT_FLAG_I2C_TIMEOUT (1u << 5) /* a Wire timeout since the last frame sent */

/* The settings a config frame announces (team contract, config frame). */
typedef struct tt_config {
    uint16_t seq;        /* seq of the next sample */
    uint32_t t_us;       /* micros() when built */
    uint16_t rate_hz;
    uint8_t range_g;     /* 2, 4, 8 or 16 */
    uint8_t dlpf_cfg;
    uint8_t smplrt_div;
    uint8_t fw_major, fw_minor, fw_patch;
    uint8_t whoami_seat, whoami_diff;
    uint16_t tx_dropped_total; /* wraps */
} tt_config;

/* CRC-16/MCRF4XX over n bytes, continuing from crc (start with 0xFFFF). */
uint16_t tt_crc16_mcrf4xx(uint16_t crc, const uint8_t *data, size_t n);

/* COBS-encode n bytes (n <= 253) into out (n + 1 bytes written, no delimiter); returns n + 1. */
size_t tt_cobs_encode(const uint8_t *in, size_t n, uint8_t *out);

/* Append the CRC to payload[0..n) (payload must have room for n + 2 bytes), COBS-encode and
 * delimit into out (room for n + 4 bytes). Returns the number of bytes on the wire. */
size_t tt_frame_finish(uint8_t *payload, size_t n, uint8_t *out);

/* Sample frame: out must hold TT_WIRE_LEN bytes; returns TT_WIRE_LEN. seat/diff: x, y, z. */
size_t tt_build_sample(uint8_t *out, uint16_t seq, uint32_t t_us, const int16_t seat[3],
                       const int16_t diff[3], uint8_t flags);

/* Config frame: out must hold TT_WIRE_LEN bytes; returns TT_WIRE_LEN. */
size_t tt_build_config(uint8_t *out, const tt_config *cfg);

/* Text frame of len bytes (clipped to 1..TT_TEXT_MAX; an empty text becomes "?"):
 * out must hold TT_WIRE_MAX bytes; returns the wire length (len + 5). */
size_t tt_build_text(uint8_t *out, const char *text, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* TUKTUK_PROTOCOL_H */

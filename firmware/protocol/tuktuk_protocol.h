/*
 * tuktuk_protocol.h - the tuktuk wire protocol in plain C (C99), shared by the UNO sketch
 * (avr-gcc) and the host test program (gcc).
 *
 * Every frame on the wire is COBS(payload + crc16_le(payload)) followed by one 0x00 byte
 * (team contract "Wire protocol").
 * The CRC is CRC-16/MCRF4XX: poly 0x1021 reflected (0x8408), init 0xFFFF, no final xor;
 * check("123456789") = 0x6F91. All multi-byte fields are little-endian.
 *
 *   sample frame, type 0x01, 20-byte payload -> 22 with CRC -> 24 bytes on the wire
 *   config frame, type 0x02, 20-byte payload -> 24 bytes on the wire
 *   text frame,   type 0x03, 1 + (1..64) bytes -> up to 69 bytes on the wire
 *   sensor frame, type 0x04, 20-byte payload -> 24 bytes on the wire (one per sensor, sent
 *                 just before each config frame: what the part is and what its registers
 *                 read back after they were written)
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
#define TT_FRAME_SENSOR 0x04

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
/* A sensor's data registers had not been updated since the previous read (no DATA_RDY): its
 * values in this frame repeat the previous sample. */
#define TT_FLAG_DUPLICATE (1u << 6)
/* An axis of a sensor read its full-scale count (-32768 or 32767): the value is clipped. */
#define TT_FLAG_SATURATED (1u << 7)

/* Sensor-frame register maps (from WHO_AM_I). */
#define TT_PART_MPU6050 0 /* accelerometer filter in CONFIG (0x1A) */
#define TT_PART_MPU6500 1 /* WHO_AM_I 0x70 family: accelerometer filter in ACCEL_CONFIG2 (0x1D) */

/* Sensor-frame state bits. */
#define TT_SENSOR_OK (1u << 0)          /* configured and answering */
#define TT_SENSOR_READBACK_OK (1u << 1) /* every register read back as written */
#define TT_SENSOR_DATA_RDY (1u << 2)    /* duplicates detected by INT_STATUS.DATA_RDY */

/* The settings a config frame announces (team contract, config frame). */
typedef struct tt_config {
    uint16_t seq;        /* seq of the next sample */
    uint32_t t_us;       /* micros() when built */
    uint16_t rate_hz;
    uint8_t range_g;     /* 2, 4, 8 or 16: the seat's (the differential's is in its sensor frame) */
    uint8_t dlpf_cfg;
    uint8_t smplrt_div;  /* 0: the sensors sample at 1 kHz, duplicates flagged by DATA_RDY */
    uint8_t fw_major, fw_minor, fw_patch;
    uint8_t whoami_seat, whoami_diff;
    uint16_t tx_dropped_total; /* wraps */
} tt_config;

/* One sensor as a sensor frame reports it (registers as read back after the last init). */
typedef struct tt_sensor {
    uint8_t index;        /* 0 = seat, 1 = differential */
    uint8_t addr;         /* 7-bit I2C address */
    uint8_t whoami;
    uint8_t part;         /* TT_PART_* */
    uint8_t range_g;      /* 2, 4, 8 or 16: the scale of this sensor's counts */
    uint8_t state;        /* TT_SENSOR_* bits */
    uint8_t smplrt_div, config, accel_config, accel_config2, int_enable, pwr_mgmt_1;
    uint8_t i2c_khz_10;   /* bus clock / 10 kHz (10 = 100 kHz) */
    uint16_t duplicates;  /* samples read without a new DATA_RDY (wraps) */
    uint16_t saturated;   /* samples with an axis at full scale (wraps) */
    uint16_t lost;        /* times the sensor was declared lost (wraps) */
} tt_sensor;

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

/* Sensor frame: out must hold TT_WIRE_LEN bytes; returns TT_WIRE_LEN. Layout:
 * [0] 0x04 [1] index [2] addr [3] whoami [4] part [5] range_g [6] state [7] smplrt_div
 * [8] config [9] accel_config [10] accel_config2 [11] int_enable [12] pwr_mgmt_1
 * [13] i2c_khz_10 [14] duplicates u16 [16] saturated u16 [18] lost u16 */
size_t tt_build_sensor(uint8_t *out, const tt_sensor *s);

/* Text frame of len bytes (clipped to 1..TT_TEXT_MAX; an empty text becomes "?"):
 * out must hold TT_WIRE_MAX bytes; returns the wire length (len + 5). */
size_t tt_build_text(uint8_t *out, const char *text, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* TUKTUK_PROTOCOL_H */

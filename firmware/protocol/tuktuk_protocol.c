/*
 * tuktuk_protocol.c - CRC-16/MCRF4XX, COBS and the frame builders (see tuktuk_protocol.h).
 *
 * On the AVR the CRC step is avr-libc's _crc_ccitt_update (util/crc16.h), which *is*
 * CRC-16/MCRF4XX when started at 0xFFFF; on the host the same
 * reflected-polynomial step is written out in C. The host test checks both give 0x6F91.
 */
#include "tuktuk_protocol.h"

#if defined(__AVR__)
#include <util/crc16.h>
#endif

static uint16_t tt_crc_step(uint16_t crc, uint8_t byte)
{
#if defined(__AVR__)
    return _crc_ccitt_update(crc, byte);
#else
    /* Same algorithm as avr-libc's C reference for _crc_ccitt_update (poly 0x8408). */
    byte ^= (uint8_t)(crc & 0xFFu);
    byte ^= (uint8_t)(byte << 4);
    return (uint16_t)((((uint16_t)byte << 8) | (uint8_t)(crc >> 8)) ^ (uint8_t)(byte >> 4) ^
                      ((uint16_t)byte << 3));
#endif
}

uint16_t tt_crc16_mcrf4xx(uint16_t crc, const uint8_t *data, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        crc = tt_crc_step(crc, data[i]);
    return crc;
}

size_t tt_cobs_encode(const uint8_t *in, size_t n, uint8_t *out)
{
    /* Frames here are < 254 bytes, so a code byte never reaches 0xFF (no block splitting). */
    size_t code_at = 0, o = 1, i;
    uint8_t code = 1;
    for (i = 0; i < n; i++) {
        if (in[i] == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            out[o++] = in[i];
            code++;
        }
    }
    out[code_at] = code;
    return o;
}

size_t tt_frame_finish(uint8_t *payload, size_t n, uint8_t *out)
{
    uint16_t crc = tt_crc16_mcrf4xx(0xFFFFu, payload, n);
    size_t len;
    payload[n] = (uint8_t)(crc & 0xFFu);
    payload[n + 1] = (uint8_t)(crc >> 8);
    len = tt_cobs_encode(payload, n + 2, out);
    out[len] = 0x00;
    return len + 1;
}

static void tt_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

static void tt_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
}

size_t tt_build_sample(uint8_t *out, uint16_t seq, uint32_t t_us, const int16_t seat[3],
                       const int16_t diff[3], uint8_t flags)
{
    uint8_t p[TT_PAYLOAD_LEN + 2];
    uint8_t k;
    p[0] = TT_FRAME_SAMPLE;
    tt_put_u16(p + 1, seq);
    tt_put_u32(p + 3, t_us);
    for (k = 0; k < 3; k++) {
        tt_put_u16(p + 7 + 2 * k, (uint16_t)seat[k]);
        tt_put_u16(p + 13 + 2 * k, (uint16_t)diff[k]);
    }
    p[19] = flags;
    return tt_frame_finish(p, TT_PAYLOAD_LEN, out);
}

size_t tt_build_config(uint8_t *out, const tt_config *cfg)
{
    uint8_t p[TT_PAYLOAD_LEN + 2];
    p[0] = TT_FRAME_CONFIG;
    tt_put_u16(p + 1, cfg->seq);
    tt_put_u32(p + 3, cfg->t_us);
    tt_put_u16(p + 7, cfg->rate_hz);
    p[9] = cfg->range_g;
    p[10] = cfg->dlpf_cfg;
    p[11] = cfg->smplrt_div;
    p[12] = cfg->fw_major;
    p[13] = cfg->fw_minor;
    p[14] = cfg->fw_patch;
    p[15] = TT_PROTOCOL_VERSION;
    p[16] = cfg->whoami_seat;
    p[17] = cfg->whoami_diff;
    tt_put_u16(p + 18, cfg->tx_dropped_total);
    return tt_frame_finish(p, TT_PAYLOAD_LEN, out);
}

size_t tt_build_sensor(uint8_t *out, const tt_sensor *s)
{
    uint8_t p[TT_PAYLOAD_LEN + 2];
    p[0] = TT_FRAME_SENSOR;
    p[1] = s->index;
    p[2] = s->addr;
    p[3] = s->whoami;
    p[4] = s->part;
    p[5] = s->range_g;
    p[6] = s->state;
    p[7] = s->smplrt_div;
    p[8] = s->config;
    p[9] = s->accel_config;
    p[10] = s->accel_config2;
    p[11] = s->int_enable;
    p[12] = s->pwr_mgmt_1;
    p[13] = s->i2c_khz_10;
    tt_put_u16(p + 14, s->duplicates);
    tt_put_u16(p + 16, s->saturated);
    tt_put_u16(p + 18, s->lost);
    return tt_frame_finish(p, TT_PAYLOAD_LEN, out);
}

size_t tt_build_text(uint8_t *out, const char *text, size_t len)
{
    uint8_t p[1 + TT_TEXT_MAX + 2];
    size_t i;
    if (len > TT_TEXT_MAX)
        len = TT_TEXT_MAX;
    p[0] = TT_FRAME_TEXT;
    if (len == 0) {
        p[1] = '?';
        len = 1;
    } else {
        for (i = 0; i < len; i++)
            p[1 + i] = (uint8_t)text[i];
    }
    return tt_frame_finish(p, 1 + len, out);
}

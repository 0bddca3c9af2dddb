/*
 * tuktuk.ino - Arduino UNO firmware of the tuktuk field-test workbench.
 *
 * Two MPU-6050 on I2C (0x68 = seat, AD0 low; 0x69 = differential, AD0 to 3.3 V), an HC-05 on
 * the hardware UART at 115200 baud. The sensors sample at 1 kHz on their own clocks; a fixed
 * sample clock (TT_RATE_HZ, default 250 Hz) reads both with one burst each (INT_STATUS +
 * ACCEL_XOUT_H..ACCEL_ZOUT_L, 7 bytes) and sends one binary sample frame per sample, flagged
 * when a sensor repeated its previous sample (no DATA_RDY) or clipped. Every 2 s (and at
 * start) two sensor frames (part, range, registers read back), a config frame and the
 * identification text go out, so a host that connects late still learns the settings.
 * Wire protocol: firmware/protocol/tuktuk_protocol.h. Settings: tuktuk_config.h. Sensors and
 * bus: tuktuk_mpu.{h,cpp}.
 *
 * Never blocks the sample clock: a frame is written only when Serial.availableForWrite() has
 * room for all of it, otherwise it is dropped and flagged (TT_FLAG_TX_DROPPED on the next frame
 * sent, and tx_dropped_total in the config frame). A watchdog (250 ms) resets the UNO if the
 * loop ever hangs (Optiboot starts the sketch again after a watchdog reset).
 *
 * Build: bash firmware/build.sh (Debian gcc-avr + arduino-core-avr, no arduino-cli), or the
 * Arduino IDE with the bundle that build.sh writes to firmware/build/ide/tuktuk/.
 */
#include <Wire.h>
#include <avr/wdt.h>

#include "tuktuk_config.h"
#include "tuktuk_mpu.h"
#include "tuktuk_protocol.h"

#define TT_PERIOD_US (1000000UL / TT_RATE_HZ)
#define TT_STARVE_US 250000UL /* an extra frame waits at most this long for a free slot */
#define TT_IDLE_GUARD_US 300 /* no config/text frame built closer than this to a sample */
#define TT_TX_CAPACITY (SERIAL_TX_BUFFER_SIZE - 1) /* HardwareSerial's ring keeps one free */
#define TT_CONFIG_PERIOD_US 2000000UL /* sensor + config frames and the ident every 2 s */
#define TT_RETRY_PERIOD_US 1000000UL /* retry a sensor that does not answer once a second */

#define TT_STR_(x) #x
#define TT_STR(x) TT_STR_(x)

/* Profiling marks for the simavr harness (GPIOR0 writes, one cycle, off by default). */
#ifdef TT_PROFILE
#define TT_MARK(n) (GPIOR0 = (n))
#else
#define TT_MARK(n) ((void)0)
#endif

static uint16_t seq;                /* seq of the next sample (counts every attempt) */
static uint16_t tx_dropped_total;   /* frames dropped for lack of TX room (wraps) */
static bool tx_dropped_pending;     /* a frame dropped since the last frame sent */
static uint32_t next_sample_us;
static uint32_t next_config_us;
static uint32_t last_timeout_msg_us;
/* The periodic group still to send: 1 seat sensor frame, 2 diff sensor frame, 3 config
 * frame, 4 identification text, 0 nothing. */
static uint8_t group_stage;

static uint8_t wire_buf[TT_WIRE_MAX];

static const char NAME_SEAT[] PROGMEM = "seat";
static const char NAME_DIFF[] PROGMEM = "diff";
static const char IDENT[] PROGMEM = "tuktuk fw " TT_FW_TEXT " " TT_STR(TT_RATE_HZ)
    " Hz seat " TT_STR(TT_RANGE_SEAT_G) " g diff " TT_STR(TT_RANGE_DIFF_G) " g dlpf "
    TT_STR(TT_DLPF_CFG);

/* ---- frames ------------------------------------------------------------------------------- */

/* Write a whole frame if the TX buffer has room for it now; never wait. */
static bool send_now(const uint8_t *frame, size_t len)
{
    if ((size_t)Serial.availableForWrite() < len)
        return false;
    Serial.write(frame, len);
    return true;
}

static size_t build_config(void)
{
    tt_config c;
    c.seq = seq;
    c.t_us = micros();
    c.rate_hz = TT_RATE_HZ;
    c.range_g = TT_RANGE_SEAT_G; /* the differential's range is in its sensor frame */
    c.dlpf_cfg = TT_DLPF_CFG;
    c.smplrt_div = TT_SMPLRT_DIV;
    c.fw_major = TT_FW_MAJOR;
    c.fw_minor = TT_FW_MINOR;
    c.fw_patch = TT_FW_PATCH;
    c.whoami_seat = sensors[SEAT].whoami;
    c.whoami_diff = sensors[DIFF].whoami;
    c.tx_dropped_total = tx_dropped_total;
    return tt_build_config(wire_buf, &c);
}

static size_t build_sensor(uint8_t i)
{
    const Sensor &s = sensors[i];
    tt_sensor f;
    f.index = i;
    f.addr = s.addr;
    f.whoami = s.whoami;
    f.part = s.part;
    f.range_g = s.range_g;
    f.state = (uint8_t)((s.ok ? TT_SENSOR_OK : 0) | (s.readback_ok ? TT_SENSOR_READBACK_OK : 0) |
                        ((s.rb[REG_INT_ENABLE] & 1) ? TT_SENSOR_DATA_RDY : 0));
    f.smplrt_div = s.rb[REG_SMPLRT_DIV];
    f.config = s.rb[REG_CONFIG];
    f.accel_config = s.rb[REG_ACCEL_CONFIG];
    f.accel_config2 = s.rb[REG_ACCEL_CONFIG2];
    f.int_enable = s.rb[REG_INT_ENABLE];
    f.pwr_mgmt_1 = s.rb[REG_PWR_MGMT_1];
    f.i2c_khz_10 = (uint8_t)(TT_I2C_HZ / 10000L);
    f.duplicates = s.duplicates;
    f.saturated = s.saturated;
    f.lost = s.lost;
    return tt_build_sensor(wire_buf, &f);
}

static char *put_P(char *p, const char *progmem_text)
{
    char c;
    while ((c = (char)pgm_read_byte(progmem_text++)) != 0)
        *p++ = c;
    return p;
}

static char *put_hex8(char *p, uint8_t v)
{
    static const char digits[] = "0123456789ABCDEF";
    *p++ = '0';
    *p++ = 'x';
    *p++ = digits[v >> 4];
    *p++ = digits[v & 15];
    return p;
}

static uint8_t msg_buf[TT_WIRE_MAX]; /* the next text frame, built once, sent when room */
static uint8_t msg_len;
static uint8_t msg_sensor, msg_bit;

/* The text of one pending message bit of sensor s (the first that is set, in this order). */
static char *put_sensor_message(char *p, Sensor &s)
{
    if (s.msg & MSG_CLONE) {
        msg_bit = MSG_CLONE;
        p = put_P(p, PSTR(" WHO_AM_I "));
        p = put_hex8(p, s.whoami);
        return put_P(p, s.part == TT_PART_MPU6500 ? PSTR(": 6500 map, filter 0x1D")
                                                  : PSTR(": clone? continuing"));
    }
    if (s.msg & MSG_READBACK) {
        msg_bit = MSG_READBACK;
        p = put_P(p, PSTR(" reg "));
        p = put_hex8(p, s.bad_reg);
        p = put_P(p, PSTR(" reads "));
        p = put_hex8(p, s.bad_value);
        return put_P(p, PSTR(": not as written"));
    }
    if (s.msg & MSG_STALE) {
        msg_bit = MSG_STALE;
        return put_P(p, PSTR(" stopped sampling (reset?): re-init"));
    }
    if (s.msg & MSG_LOST) {
        msg_bit = MSG_LOST;
        return put_P(p, PSTR(" not answering: retry 1/s"));
    }
    if (s.msg & MSG_BACK) {
        msg_bit = MSG_BACK;
        return put_P(p, PSTR(" back: reconfigured"));
    }
    msg_bit = MSG_CONFIGURED;
    return put_P(p, PSTR(" configured"));
}

/* Build the next pending message into msg_buf (msg_len = 0 when nothing is pending). Texts stay
 * under 53 bytes so that a frame (text + 5) fits the TX ring once a sample frame drained. */
static void build_message(void)
{
    char text[TT_TEXT_MAX];
    char *p = text;
    msg_len = 0;
    for (uint8_t i = 0; i < 2; i++) {
        Sensor &s = sensors[i];
        if (!s.msg)
            continue;
        p = put_P(p, i == SEAT ? NAME_SEAT : NAME_DIFF);
        *p++ = ' ';
        p = put_hex8(p, s.addr);
        p = put_sensor_message(p, s);
        msg_sensor = i;
        msg_len = (uint8_t)tt_build_text(msg_buf, text, (size_t)(p - text));
        return;
    }
    if (timeout_msg_pending) {
        msg_sensor = 0xFF;
        p = put_P(p, PSTR("i2c timeout (bus stuck?): bus cleared"));
        msg_len = (uint8_t)tt_build_text(msg_buf, text, (size_t)(p - text));
    }
}

static size_t build_ident(void)
{
    char text[TT_TEXT_MAX];
    char *p = put_P(text, IDENT);
    return tt_build_text(wire_buf, text, (size_t)(p - text));
}

/* May a frame of len bytes go now? Only if the TX ring holds it now AND, after what the line
 * drains before the next sample frame must be written, still has room for it: extra frames
 * must never cost a sample frame. A sample frame that finds no room waits (sample_waiting)
 * up to the next sample, so it must fit within half a period after its own sample: room for
 * a 52-byte text even at 100 kHz, where the bursts take ~2 ms of the 4 ms. The drain is
 * estimated at 11 bit times per byte (95.5 us at 115200), slower than the real 10 (85 us at
 * the UNO's 117647 baud): a margin that also covers simavr's UART, which times 11 bits per
 * 8N1 byte. */
static uint8_t sample_buf[TT_WIRE_LEN]; /* a sample frame waiting for room in the TX ring */
static bool sample_waiting;
static uint8_t sample_waiting_flags;

static bool room_for(uint8_t len, uint32_t now)
{
    if (sample_waiting)
        return false; /* the line is behind already */
    int room = Serial.availableForWrite();
    if (room < len)
        return false;
    int32_t until_sample = (int32_t)(next_sample_us - now) + (int32_t)(TT_PERIOD_US / 2);
    int32_t drained = until_sample > 0 ? until_sample / (int32_t)(11000000L / TT_BAUD + 1) : 0;
    int32_t queued_then = (int32_t)(TT_TX_CAPACITY - room) + len - drained;
    return queued_then + TT_WIRE_LEN <= TT_TX_CAPACITY;
}

/* room_for(), unless an extra frame has waited TT_STARVE_US already: on a saturated line
 * (sample clock near 480 Hz) config and text frames would never find room beside the samples;
 * after the wait they go as soon as they fit now, and the sample frame that then finds no
 * room is dropped and counted like any other. */
static bool extra_waiting;
static uint32_t extra_wait_since;

static bool may_send(uint8_t len, uint32_t now)
{
    if (room_for(len, now)) {
        extra_waiting = false;
        return true;
    }
    if (!extra_waiting) {
        extra_waiting = true;
        extra_wait_since = now;
        return false;
    }
    /* Still waiting afterwards: the rest of the periodic group follows as soon as it fits,
     * not after another TT_STARVE_US each. */
    if ((uint32_t)(now - extra_wait_since) >= TT_STARVE_US && Serial.availableForWrite() >= len)
        return true;
    return false;
}

/* The next frame of the periodic group (sensor frames, config, ident), if one is due and
 * may go; true when the group still owns the line. */
static bool send_group(uint32_t now)
{
    if (group_stage == 0 && (int32_t)(now - next_config_us) >= 0) {
        group_stage = 1;
        next_config_us += TT_CONFIG_PERIOD_US;
    }
    if (group_stage == 0)
        return false;
    /* The ident text is the longest frame of the group: 5 + its length. */
    uint8_t len = group_stage == 4 ? (uint8_t)(5 + strlen_P(IDENT)) : TT_WIRE_LEN;
    if (!may_send(len, now))
        return true;
    if (group_stage <= 2)
        Serial.write(wire_buf, build_sensor((uint8_t)(group_stage - 1)));
    else if (group_stage == 3)
        Serial.write(wire_buf, build_config());
    else
        Serial.write(wire_buf, build_ident());
    group_stage = group_stage == 4 ? 0 : (uint8_t)(group_stage + 1);
    return true;
}

/* Between samples: the periodic group when due, else the next text frame, each only when
 * may_send() says so (checked before building, never waiting). */
static void send_pending(uint32_t now)
{
    if (sample_waiting && send_now(sample_buf, TT_WIRE_LEN)) {
        sample_waiting = false;
        return;
    }
    /* Building a frame takes ~0.1 ms: not when the next sample is due sooner (clock jitter). */
    if ((int32_t)(next_sample_us - now) < TT_IDLE_GUARD_US)
        return;
    if (send_group(now))
        return;
    if (msg_len == 0) {
        if (timeout_msg_pending && (uint32_t)(now - last_timeout_msg_us) < TT_CONFIG_PERIOD_US)
            timeout_msg_pending = false; /* at most one timeout message per 2 s */
        build_message();
        if (msg_len == 0)
            return;
    }
    if (!may_send(msg_len, now))
        return;
    Serial.write(msg_buf, msg_len);
    msg_len = 0;
    if (msg_sensor == 0xFF) {
        timeout_msg_pending = false;
        last_timeout_msg_us = now;
    } else {
        sensors[msg_sensor].msg &= (uint8_t)~msg_bit;
    }
}

/* ---- the sample ---------------------------------------------------------------------------- */

static void take_sample(void)
{
    int16_t seat[3] = {0, 0, 0}, diff[3] = {0, 0, 0};
    int16_t *xyz[2] = {seat, diff};
    static const uint8_t OK[2] = {TT_FLAG_SEAT_OK, TT_FLAG_DIFF_OK};
    static const uint8_t OFLOW[2] = {TT_FLAG_SEAT_FIFO_OVERFLOW, TT_FLAG_DIFF_FIFO_OVERFLOW};
    uint8_t flags = 0;
    uint8_t timeouts_before = wire_timeouts;
    if (sample_waiting) {
        /* The previous frame never found room: dropped, and its flags carried on. */
        sample_waiting = false;
        tx_dropped_pending = true;
        tx_dropped_total++;
        if (sample_waiting_flags & TT_FLAG_I2C_TIMEOUT)
            i2c_timeout_pending = true;
    }
    TT_MARK(1);
    /* The frame's time: micros() just before the seat burst. At 100 kHz the seat's registers
     * are latched ~0.3 ms later and the differential's ~1.25 ms later (bus time: 2 + 1 bytes
     * before each read phase, 10 per burst); simavr, whose TWI ignores the bus clock, shows
     * 0.06 and 0.29 ms. Each sensor's data are then up to 1 ms older (its own 1 kHz clock). */
    uint32_t t_us = micros();
    for (uint8_t i = 0; i < 2; i++) {
        Sensor &s = sensors[i];
        if (s.ok) {
            if (wire_timeouts != timeouts_before) {
                sensor_skip(s); /* the bus just timed out: not a second timeout this period */
            } else {
                uint8_t r = sensor_read(s, xyz[i]);
                if (r & READ_OK)
                    flags |= OK[i];
                if (r & READ_FIFO_OVERFLOW)
                    flags |= OFLOW[i];
                if (r & READ_DUPLICATE)
                    flags |= TT_FLAG_DUPLICATE;
                if (r & READ_SATURATED)
                    flags |= TT_FLAG_SATURATED;
            }
        }
        TT_MARK(2 + i);
    }
    if (tx_dropped_pending)
        flags |= TT_FLAG_TX_DROPPED;
    if (i2c_timeout_pending)
        flags |= TT_FLAG_I2C_TIMEOUT;
    size_t len = tt_build_sample(sample_buf, seq, t_us, seat, diff, flags);
    TT_MARK(4);
    /* The pending flags go with this frame; they come back if it is dropped. */
    tx_dropped_pending = false;
    i2c_timeout_pending = false;
    if (!send_now(sample_buf, len)) {
        sample_waiting = true;
        sample_waiting_flags = flags;
    }
    TT_MARK(5);
    seq++;
}

static void sensor_became_ok(Sensor &s)
{
    s.ok = true;
    s.fails = s.stale = 0;
    s.msg = (uint8_t)((s.msg & ~(MSG_LOST | MSG_STALE)) | (s.was_ok ? MSG_BACK : MSG_CONFIGURED));
    s.was_ok = true;
    if (group_stage == 0)
        group_stage = 1; /* WHO_AM_I and the registers read back may have changed: announce */
}

static void sensor_init_failed(Sensor &s, uint32_t now)
{
    s.init_step = 0;
    s.next_retry_us = now + TT_RETRY_PERIOD_US;
    if (!s.was_ok && !(s.msg & MSG_LOST)) {
        s.msg |= MSG_LOST; /* never answered since boot: say so once */
        s.was_ok = true;   /* later success reads as "back" */
    }
}

/* Re-initialise a sensor that is not ok: one init step per sample period (a register written
 * and read back, ~0.7 ms at 100 kHz), right after the sample so it has most of the period;
 * the first retry comes at once, later ones once a second. */
static void service_sensors(uint32_t now)
{
    for (uint8_t i = 0; i < 2; i++) {
        Sensor &s = sensors[i];
        if (s.ok || (int32_t)(now - s.next_retry_us) < 0)
            continue;
        uint8_t r = sensor_init_step(s);
        if (r == INIT_DONE) {
            s.init_step = 0;
            sensor_became_ok(s);
        } else if (r == INIT_FAILED) {
            sensor_init_failed(s, now);
        }
        return; /* at most one step per period */
    }
}

#ifdef TT_PROFILE
/* One-off cost of each protocol stage alone, bracketed by marks 10..13 for the harness. */
static void profile_stages(void)
{
    static int16_t v[3] = {-1524, 312, 16020};
    uint8_t payload[TT_PAYLOAD_LEN + 2];
    volatile uint16_t crc;
    for (uint8_t i = 0; i < TT_PAYLOAD_LEN; i++)
        payload[i] = (uint8_t)(i * 37 + 1);
    TT_MARK(10);
    crc = tt_crc16_mcrf4xx(0xFFFF, payload, TT_PAYLOAD_LEN);
    TT_MARK(11);
    payload[20] = (uint8_t)crc;
    payload[21] = (uint8_t)(crc >> 8);
    tt_cobs_encode(payload, TT_PAYLOAD_LEN + 2, wire_buf);
    TT_MARK(12);
    tt_build_sample(wire_buf, 1, 2, v, v, 3);
    TT_MARK(13);
}
#endif

void setup()
{
    /* Without a bootloader a watchdog reset leaves the watchdog running at 16 ms: off first. */
    MCUSR = 0;
    wdt_disable();
    Serial.begin(TT_BAUD);
    wire_start();
#ifdef TT_PROFILE
    profile_stages();
#endif
    /* A delimiter first: whatever partial frame the host holds from before a reset ends here,
     * so the first frame after boot is read in sync. */
    Serial.write((uint8_t)0);
    delay(50); /* MPU-6050 start-up time after power-on (PS 6.3: 30 ms typ.) */
    Serial.write(wire_buf, build_ident()); /* before the sample clock starts: may wait */
    uint32_t now = micros();
    for (uint8_t i = 0; i < 2; i++) {
        Sensor &s = sensors[i];
        if (sensor_init_all(s))
            sensor_became_ok(s);
        else
            sensor_init_failed(s, now);
    }
    for (uint8_t i = 0; i < 2; i++)
        Serial.write(wire_buf, build_sensor(i));
    Serial.write(wire_buf, build_config());
    group_stage = 0;
    now = micros();
    next_sample_us = now + TT_PERIOD_US;
    next_config_us = now + TT_CONFIG_PERIOD_US;
    last_timeout_msg_us = now - TT_CONFIG_PERIOD_US;
    wdt_enable(WDTO_250MS);
}

void loop()
{
    wdt_reset();
    uint32_t now = micros();
    if ((int32_t)(now - next_sample_us) < 0) {
        send_pending(now); /* idle time: the periodic group and text frames */
        return;
    }
    /* Deadline scheduling: the clock does not drift with the loop's own run time. After a
     * stall longer than one period (should not happen), restart the clock instead of bursting. */
    next_sample_us += TT_PERIOD_US;
    if ((int32_t)(now - next_sample_us) >= 0)
        next_sample_us = now + TT_PERIOD_US;
    take_sample();
    service_sensors(micros());
}

/*
 * tuktuk.ino - Arduino UNO firmware of the tuktuk field-test workbench.
 *
 * Two MPU-6050 on I2C (0x68 = seat, AD0 low; 0x69 = differential, AD0 high), an HC-05 on the
 * hardware UART at 115200 baud. A fixed sample clock (TT_RATE_HZ, default 250 Hz) reads both
 * sensors with one burst each (INT_STATUS + ACCEL_XOUT_H..ACCEL_ZOUT_L, 7 bytes) and sends one
 * binary sample frame per sample; a config frame at start and every 2 s lets the host scale the
 * counts; text frames carry messages. Wire protocol: firmware/protocol/tuktuk_protocol.h and the
 * team contract. Registers: InvenSense RM-MPU-6000A-00 rev 4.2; facts in
 * ../shared/spec/acquisition.md.
 *
 * Never blocks the sample clock: a frame is written only when Serial.availableForWrite() has
 * room for all of it, otherwise it is dropped and flagged (TT_FLAG_TX_DROPPED on the next frame
 * sent, and tx_dropped_total in the config frame). Wire.setWireTimeout() bounds every I2C
 * transaction, so a stuck bus is flagged (TT_FLAG_I2C_TIMEOUT) instead of hanging the UNO.
 *
 * Build: bash firmware/build.sh (Debian gcc-avr + arduino-core-avr, no arduino-cli), or the
 * Arduino IDE with the bundle that build.sh writes to firmware/build/ide/tuktuk/.
 */
#include <Wire.h>

#include "tuktuk_protocol.h"

/* ---- settings (override with -D on the compiler command line) ------------------------- */
#ifndef TT_RATE_HZ
#define TT_RATE_HZ 250 /* sample clock (Hz); the line carries at most 480 frames/s */
#endif
#ifndef TT_RANGE_G
#define TT_RANGE_G 4 /* accelerometer full scale: 2, 4, 8 or 16 g */
#endif
#ifndef TT_DLPF_CFG
#define TT_DLPF_CFG 2 /* CONFIG.DLPF_CFG: 2 = 94 Hz accel bandwidth, 3.0 ms delay */
#endif
#ifndef TT_I2C_HZ
#define TT_I2C_HZ 400000L /* MPU-6050 fast mode */
#endif
#ifndef TT_WIRE_TIMEOUT_US
#define TT_WIRE_TIMEOUT_US 1000 /* a 7-byte burst takes ~0.25 ms at 400 kHz */
#endif
#ifndef TT_BAUD
#define TT_BAUD 115200L /* HC-05 set with AT+UART=115200,0,0 (WIRING.md) */
#endif

#define TT_FW_MAJOR 1
#define TT_FW_MINOR 0
#define TT_FW_PATCH 0

#define TT_PERIOD_US (1000000UL / TT_RATE_HZ)
#define TT_STARVE_US 250000UL /* an extra frame waits at most this long for a free slot */
#define TT_IDLE_GUARD_US 300 /* no config/text frame built closer than this to a sample */
#define TT_TX_CAPACITY (SERIAL_TX_BUFFER_SIZE - 1) /* HardwareSerial's ring keeps one free */
#define TT_CONFIG_PERIOD_US 2000000UL /* config frame every 2 s (team contract) */
#define TT_REINIT_PERIOD_US 1000000UL /* retry a lost sensor once a second */

/* Sample rate = 1 kHz / (1 + SMPLRT_DIV) with the DLPF on (RM 4.2): the largest divider whose
 * rate is still >= the sample clock, so every read sees a fresh sample. */
#define TT_SMPLRT_DIV ((1000 / TT_RATE_HZ) >= 1 ? (1000 / TT_RATE_HZ) - 1 : 0)
#define TT_AFS_SEL (TT_RANGE_G == 2 ? 0 : TT_RANGE_G == 4 ? 1 : TT_RANGE_G == 8 ? 2 : 3)

#if TT_RANGE_G != 2 && TT_RANGE_G != 4 && TT_RANGE_G != 8 && TT_RANGE_G != 16
#error "TT_RANGE_G must be 2, 4, 8 or 16"
#endif
#if TT_RATE_HZ < 1 || TT_RATE_HZ > 1000
#error "TT_RATE_HZ must be 1..1000 (the accelerometer samples at 1 kHz at most)"
#endif

/* ---- MPU-6050 registers (RM-MPU-6000A-00) ---------------------------------------------- */
#define MPU_SMPLRT_DIV 0x19
#define MPU_CONFIG 0x1A
#define MPU_ACCEL_CONFIG 0x1C
#define MPU_INT_STATUS 0x3A /* bit 4 FIFO_OFLOW_INT, bit 0 DATA_RDY_INT */
#define MPU_ACCEL_XOUT_H 0x3B
#define MPU_PWR_MGMT_1 0x6B /* resets to 0x40 (sleep); 0x01 = awake, PLL on X gyro */
#define MPU_WHO_AM_I 0x75
#define MPU_WHOAMI_VALUE 0x68

/* Profiling marks for the simavr harness (GPIOR0 writes, one cycle, off by default). */
#ifdef TT_PROFILE
#define TT_MARK(n) (GPIOR0 = (n))
#else
#define TT_MARK(n) ((void)0)
#endif

enum { SEAT = 0, DIFF = 1 };

/* Pending text messages per sensor (bits). */
enum { MSG_LOST = 1, MSG_BACK = 2, MSG_CLONE = 4, MSG_CONFIGURED = 8 };

struct Sensor {
    uint8_t addr;
    uint8_t whoami; /* last WHO_AM_I read (0 until read) */
    bool ok;        /* configured and answering */
    bool was_ok;    /* has been ok before: a recovery is announced as "back" */
    uint8_t msg;    /* pending message bits */
};

static Sensor sensors[2] = {{0x68, 0, false, false, 0}, {0x69, 0, false, false, 0}};

static uint16_t seq;                /* seq of the next sample (counts every attempt) */
static uint16_t tx_dropped_total;   /* frames dropped for lack of TX room (wraps) */
static bool tx_dropped_pending;     /* a frame dropped since the last frame sent */
static bool i2c_timeout_pending;    /* a Wire timeout since the last frame sent */
static bool timeout_msg_pending;
static uint32_t next_sample_us;
static uint32_t next_config_us;
static uint32_t next_reinit_us;
static uint32_t last_timeout_msg_us;
static bool config_pending;

static uint8_t wire_buf[TT_WIRE_MAX];

static const char NAME_SEAT[] PROGMEM = "seat";
static const char NAME_DIFF[] PROGMEM = "diff";

/* ---- I2C helpers -------------------------------------------------------------------------- */

static bool bus_clear_needed; /* a Wire timeout happened: free the bus before the next retry */

static void wire_start(void)
{
    Wire.begin();
    Wire.setClock(TT_I2C_HZ);
    /* Wire's timeout is off by default: without it a stuck bus hangs the UNO for good
     * (acquisition.md). On a timeout the library resets the TWI (second argument). */
    Wire.setWireTimeout(TT_WIRE_TIMEOUT_US, true);
}

/* Note a Wire timeout (the library already reset the TWI because of setWireTimeout(.., true)). */
static bool wire_timed_out(void)
{
    if (Wire.getWireTimeoutFlag()) {
        Wire.clearWireTimeoutFlag();
        i2c_timeout_pending = true;
        timeout_msg_pending = true;
        bus_clear_needed = true;
        return true;
    }
    return false;
}

/* Free a slave that holds SDA low (reset or brown-out in the middle of a byte): with the TWI
 * off, clock SCL up to 9 times until SDA is released, then a STOP, then the TWI again
 * (NXP UM10204 rev 7, 3.1.16 "Bus clear"). About 0.15 ms. */
static void i2c_bus_clear(void)
{
    TWCR = 0; /* TWI off: SDA and SCL are plain pins */
    pinMode(SDA, INPUT_PULLUP);
    pinMode(SCL, INPUT_PULLUP);
    for (uint8_t i = 0; i < 9 && digitalRead(SDA) == LOW; i++) {
        digitalWrite(SCL, LOW); /* pull-up off first, so SCL is never driven high */
        pinMode(SCL, OUTPUT);
        delayMicroseconds(5);
        pinMode(SCL, INPUT_PULLUP);
        delayMicroseconds(5);
    }
    digitalWrite(SDA, LOW); /* STOP: SDA rises while SCL is high */
    pinMode(SDA, OUTPUT);
    delayMicroseconds(5);
    pinMode(SDA, INPUT_PULLUP);
    delayMicroseconds(5);
    wire_start();
}

static bool mpu_write(uint8_t addr, uint8_t reg, uint8_t value)
{
    Wire.beginTransmission(addr);
    Wire.write(reg);
    Wire.write(value);
    uint8_t err = Wire.endTransmission(true);
    wire_timed_out();
    return err == 0;
}

/* Read n bytes from reg on: write the register pointer, repeated start, read, stop. */
static bool mpu_read(uint8_t addr, uint8_t reg, uint8_t *out, uint8_t n)
{
    Wire.beginTransmission(addr);
    Wire.write(reg);
    uint8_t err = Wire.endTransmission(false);
    if (err != 0) {
        /* A NACK in the write phase already sent STOP; a timeout reset the TWI. */
        wire_timed_out();
        return false;
    }
    uint8_t got = Wire.requestFrom(addr, n, (uint8_t) true);
    if (wire_timed_out() || got != n) {
        while (Wire.available())
            Wire.read();
        return false;
    }
    for (uint8_t i = 0; i < n; i++)
        out[i] = (uint8_t)Wire.read();
    return true;
}

/* WHO_AM_I, wake, rate divider, DLPF, range. Stops at the first failure so that a stuck bus
 * costs one Wire timeout, not five, inside a sample period. */
static bool sensor_init(Sensor &s)
{
    uint8_t who;
    if (!mpu_read(s.addr, MPU_WHO_AM_I, &who, 1))
        return false;
    if (who != MPU_WHOAMI_VALUE && who != s.whoami)
        s.msg |= MSG_CLONE; /* clones read 0x98, 0x70, ...: warn (once per value), don't refuse */
    s.whoami = who;
    if (!mpu_write(s.addr, MPU_PWR_MGMT_1, 0x01))
        return false;
    if (!mpu_write(s.addr, MPU_SMPLRT_DIV, TT_SMPLRT_DIV))
        return false;
    if (!mpu_write(s.addr, MPU_CONFIG, TT_DLPF_CFG))
        return false;
    if (!mpu_write(s.addr, MPU_ACCEL_CONFIG, TT_AFS_SEL << 3))
        return false;
    return true;
}

/* One burst: INT_STATUS then the six accelerometer bytes (big-endian int16, RM 4.17): one
 * sampling instant. INT_STATUS.FIFO_OFLOW_INT (bit 4) is passed on as read; this firmware
 * reads the data registers directly and leaves the FIFO off, so on a genuine MPU-6050 the bit
 * stays 0 and a set bit points at a misconfigured or odd part. */
static bool sensor_read(Sensor &s, int16_t xyz[3], bool *fifo_overflow)
{
    uint8_t b[7];
    if (!mpu_read(s.addr, MPU_INT_STATUS, b, 7))
        return false;
    *fifo_overflow = (b[0] & 0x10) != 0;
    for (uint8_t k = 0; k < 3; k++)
        xyz[k] = (int16_t)(((uint16_t)b[1 + 2 * k] << 8) | b[2 + 2 * k]);
    return true;
}

static void sensor_lost(Sensor &s)
{
    if (s.ok) {
        s.ok = false;
        s.msg = (uint8_t)((s.msg & ~(MSG_BACK | MSG_CONFIGURED)) | MSG_LOST);
    }
}

static void sensor_try_init(Sensor &s)
{
    if (sensor_init(s)) {
        s.ok = true;
        s.msg = (uint8_t)((s.msg & ~MSG_LOST) | (s.was_ok ? MSG_BACK : MSG_CONFIGURED));
        s.was_ok = true;
        config_pending = true; /* WHO_AM_I may have changed: announce it */
    } else if (!s.was_ok && !(s.msg & MSG_LOST)) {
        s.msg |= MSG_LOST; /* never answered since boot: say so once */
        s.was_ok = true;   /* later success reads as "back" */
    }
}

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
    c.range_g = TT_RANGE_G;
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

/* Build the next pending message into msg_buf (msg_len = 0 when nothing is pending). Texts stay
 * under 50 bytes so that a frame (text + 5) fits the TX ring beside a sample frame. */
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
        if (s.msg & MSG_CLONE) {
            msg_bit = MSG_CLONE;
            p = put_P(p, PSTR(" WHO_AM_I "));
            p = put_hex8(p, s.whoami);
            p = put_P(p, PSTR(": clone? continuing"));
        } else if (s.msg & MSG_LOST) {
            msg_bit = MSG_LOST;
            p = put_P(p, PSTR(" not answering: retry 1/s"));
        } else if (s.msg & MSG_BACK) {
            msg_bit = MSG_BACK;
            p = put_P(p, PSTR(" back: reconfigured"));
        } else {
            msg_bit = MSG_CONFIGURED;
            p = put_P(p, PSTR(" configured"));
        }
        msg_sensor = i;
        msg_len = (uint8_t)tt_build_text(msg_buf, text, (size_t)(p - text));
        return;
    }
    if (timeout_msg_pending) {
        msg_sensor = 0xFF;
        p = put_P(p, PSTR("i2c timeout (bus stuck?): Wire reset"));
        msg_len = (uint8_t)tt_build_text(msg_buf, text, (size_t)(p - text));
    }
}

/* May a frame of len bytes go now? Only if the TX ring holds it now AND, after what the line
 * drains before the next sample, still has room for that sample's frame: extra frames must
 * never cost a sample frame. The drain is estimated at 11 bit times per byte (95.5 us at
 * 115200), slower than the real 10 (85 us at the UNO's 117647 baud): a margin that also
 * covers simavr's UART, which times 11 bits per 8N1 byte. */
static bool room_for(uint8_t len, uint32_t now)
{
    int room = Serial.availableForWrite();
    if (room < len)
        return false;
    int32_t until_sample = (int32_t)(next_sample_us - now);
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
    if ((uint32_t)(now - extra_wait_since) >= TT_STARVE_US && Serial.availableForWrite() >= len) {
        extra_waiting = false;
        return true;
    }
    return false;
}

/* Between samples: a config frame when due, else the next text frame, each only when
 * may_send() says so (checked before building, never waiting). */
static void send_pending(uint32_t now)
{
    /* Building a frame takes ~0.1 ms: not when the next sample is due sooner (clock jitter). */
    if ((int32_t)(next_sample_us - now) < TT_IDLE_GUARD_US)
        return;
    if (!config_pending && (int32_t)(now - next_config_us) >= 0) {
        config_pending = true;
        next_config_us += TT_CONFIG_PERIOD_US;
    }
    if (config_pending) {
        if (!may_send(TT_WIRE_LEN, now))
            return;
        Serial.write(wire_buf, build_config());
        config_pending = false;
        return;
    }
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
    uint8_t flags = 0;
    TT_MARK(1);
    /* The frame's time: micros() just before the seat burst; the seat's registers are latched
     * ~0.06 ms later and the differential's ~0.28 ms later (simavr profile, 400 kHz). */
    uint32_t t_us = micros();
    for (uint8_t i = 0; i < 2; i++) {
        Sensor &s = sensors[i];
        if (s.ok) {
            bool oflow = false;
            if (sensor_read(s, xyz[i], &oflow)) {
                flags |= (uint8_t)((i == SEAT ? TT_FLAG_SEAT_OK : TT_FLAG_DIFF_OK) |
                                   (oflow ? (i == SEAT ? TT_FLAG_SEAT_FIFO_OVERFLOW
                                                       : TT_FLAG_DIFF_FIFO_OVERFLOW)
                                          : 0));
            } else {
                xyz[i][0] = xyz[i][1] = xyz[i][2] = 0;
                sensor_lost(s);
            }
        }
        TT_MARK(2 + i);
    }
    if (tx_dropped_pending)
        flags |= TT_FLAG_TX_DROPPED;
    if (i2c_timeout_pending)
        flags |= TT_FLAG_I2C_TIMEOUT;
    size_t len = tt_build_sample(wire_buf, seq, t_us, seat, diff, flags);
    TT_MARK(4);
    if (send_now(wire_buf, len)) {
        tx_dropped_pending = false;
        i2c_timeout_pending = false;
    } else {
        tx_dropped_pending = true;
        tx_dropped_total++;
    }
    TT_MARK(5);
    seq++;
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
    Serial.begin(TT_BAUD);
    wire_start();
#ifdef TT_PROFILE
    profile_stages();
#endif
    /* A delimiter first: whatever partial frame the host holds from before a reset ends here,
     * so the first frame after boot is read in sync. */
    Serial.write((uint8_t)0);
    delay(50); /* MPU-6050 start-up time after power-on (PS 6.3: 30 ms typ.) */
    {
        char text[48];
        char *p = put_P(text, PSTR("tuktuk fw 1.0.0 rate "));
        utoa(TT_RATE_HZ, p, 10);
        p += strlen(p);
        p = put_P(p, PSTR(" Hz range "));
        utoa(TT_RANGE_G, p, 10);
        p += strlen(p);
        p = put_P(p, PSTR(" g dlpf "));
        *p++ = (char)('0' + TT_DLPF_CFG);
        size_t len = tt_build_text(wire_buf, text, (size_t)(p - text));
        Serial.write(wire_buf, len); /* before the sample clock starts: may wait */
    }
    for (uint8_t i = 0; i < 2; i++)
        sensor_try_init(sensors[i]);
    Serial.write(wire_buf, build_config());
    config_pending = false;
    uint32_t now = micros();
    next_sample_us = now + TT_PERIOD_US;
    next_config_us = now + TT_CONFIG_PERIOD_US;
    next_reinit_us = now + TT_REINIT_PERIOD_US;
    last_timeout_msg_us = now - TT_CONFIG_PERIOD_US;
}

void loop()
{
    uint32_t now = micros();
    if ((int32_t)(now - next_sample_us) < 0) {
        send_pending(now); /* idle time: config and text frames */
        return;
    }
    /* Deadline scheduling: the clock does not drift with the loop's own run time. After a
     * stall longer than one period (should not happen), restart the clock instead of bursting. */
    next_sample_us += TT_PERIOD_US;
    if ((int32_t)(now - next_sample_us) >= 0)
        next_sample_us = now + TT_PERIOD_US;
    take_sample();

    /* Retry lost sensors at most once a second, right after a sample so the retry has most of
     * the period; each retry stops at its first failure (one Wire timeout at worst). */
    if ((int32_t)(now - next_reinit_us) >= 0) {
        next_reinit_us = now + TT_REINIT_PERIOD_US;
        if (bus_clear_needed) {
            bus_clear_needed = false;
            i2c_bus_clear();
        }
        for (uint8_t i = 0; i < 2; i++)
            if (!sensors[i].ok)
                sensor_try_init(sensors[i]);
    }
}

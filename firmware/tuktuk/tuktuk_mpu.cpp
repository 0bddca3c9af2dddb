/*
 * tuktuk_mpu.cpp - the accelerometers on the I2C bus (see tuktuk_mpu.h).
 *
 * Wire.setWireTimeout() bounds every I2C transaction, so a stuck bus is flagged
 * (TT_FLAG_I2C_TIMEOUT) and cleared right away instead of hanging the UNO.
 */
#include <Arduino.h>
#include <Wire.h>

#include "tuktuk_mpu.h"
#include "tuktuk_protocol.h"

#define MPU_SMPLRT_DIV 0x19
#define MPU_CONFIG 0x1A
#define MPU_ACCEL_CONFIG 0x1C
#define MPU_ACCEL_CONFIG2 0x1D /* MPU-6500 map only: A_DLPF_CFG bits 2:0, ACCEL_FCHOICE_B bit 3 */
#define MPU_INT_ENABLE 0x38    /* bit 0 DATA_RDY_EN */
#define MPU_INT_STATUS 0x3A    /* bit 4 FIFO_OFLOW_INT, bit 0 DATA_RDY_INT (cleared on read) */
#define MPU_ACCEL_XOUT_H 0x3B
#define MPU_PWR_MGMT_1 0x6B    /* resets to 0x40 (sleep); 0x01 = awake, PLL on X gyro */
#define MPU_WHO_AM_I 0x75
#define MPU_WHOAMI_VALUE 0x68

Sensor sensors[2] = {
    {0x68, TT_RANGE_SEAT_G, 0, TT_PART_MPU6050, false, false, false, 0, 0, 0, 0, 0, 0, {0}, 0,
     0, 0, 0},
    {0x69, TT_RANGE_DIFF_G, 0, TT_PART_MPU6050, false, false, false, 0, 0, 0, 0, 0, 0, {0}, 0,
     0, 0, 0},
};
bool i2c_timeout_pending;
bool timeout_msg_pending;
uint8_t wire_timeouts;

static const uint8_t REG_ADDR[REG_COUNT] = {MPU_PWR_MGMT_1, MPU_SMPLRT_DIV, MPU_CONFIG,
                                            MPU_ACCEL_CONFIG, MPU_ACCEL_CONFIG2, MPU_INT_ENABLE};

uint8_t sensor_reg_addr(uint8_t index) { return REG_ADDR[index]; }

void wire_start(void)
{
    Wire.begin();
    Wire.setClock(TT_I2C_HZ);
    /* Wire's timeout is off by default: without it a stuck bus hangs the UNO for good. On a
     * timeout the library resets the TWI (second argument). */
    Wire.setWireTimeout(TT_WIRE_TIMEOUT_US, true);
}

void i2c_bus_clear(void)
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

/* A Wire timeout: flag it and clear the bus now (a slave holding SDA would fail every
 * following transfer until someone clocks it free). */
static bool wire_timed_out(void)
{
    if (!Wire.getWireTimeoutFlag())
        return false;
    Wire.clearWireTimeoutFlag();
    wire_timeouts++;
    i2c_timeout_pending = true;
    timeout_msg_pending = true;
    i2c_bus_clear();
    return true;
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

/* The value each REG_* gets on this part. The MPU-6500 family ignores CONFIG's DLPF for the
 * accelerometer (RM-MPU-6500 4.6/4.7): its filter is A_DLPF_CFG in ACCEL_CONFIG2, and left
 * at its reset value the bandwidth is 218 Hz, aliasing at 250 Hz sampling. */
static uint8_t reg_value(const Sensor &s, uint8_t index)
{
    switch (index) {
    case REG_PWR_MGMT_1: return 0x01;
    case REG_SMPLRT_DIV: return TT_SMPLRT_DIV;
    case REG_CONFIG: return TT_DLPF_CFG;
    case REG_ACCEL_CONFIG: return (uint8_t)(TT_AFS_SEL(s.range_g) << 3);
    case REG_ACCEL_CONFIG2: return TT_DLPF_CFG; /* ACCEL_FCHOICE_B = 0: the filter is on */
    default: return 0x01;                       /* INT_ENABLE.DATA_RDY_EN */
    }
}

uint8_t sensor_init_step(Sensor &s)
{
    uint8_t step = s.init_step;
    if (step == 0) {
        uint8_t who;
        if (!mpu_read(s.addr, MPU_WHO_AM_I, &who, 1))
            return INIT_FAILED;
        if (who != MPU_WHOAMI_VALUE && who != s.whoami)
            s.msg |= MSG_CLONE; /* clones read 0x98, 0x70, ...: warn (once per value), use */
        s.whoami = who;
        s.part = (who & 0xF0) == 0x70 ? TT_PART_MPU6500 : TT_PART_MPU6050;
        s.readback_ok = true;
        s.init_step = 1;
        return INIT_BUSY;
    }
    uint8_t index = (uint8_t)(step - 1);
    if (index == REG_ACCEL_CONFIG2 && s.part != TT_PART_MPU6500) {
        s.rb[index] = 0; /* not a register of the MPU-6050 map: left alone */
    } else {
        uint8_t want = reg_value(s, index), got;
        if (!mpu_write(s.addr, REG_ADDR[index], want) || !mpu_read(s.addr, REG_ADDR[index], &got, 1))
            return INIT_FAILED;
        s.rb[index] = got;
        if (got != want && s.readback_ok) {
            s.readback_ok = false;
            s.bad_reg = REG_ADDR[index];
            s.bad_value = got;
            s.msg |= MSG_READBACK;
        }
    }
    s.init_step = (uint8_t)(step + 1);
    return s.init_step > REG_COUNT ? INIT_DONE : INIT_BUSY;
}

bool sensor_init_all(Sensor &s)
{
    s.init_step = 0;
    for (;;) {
        uint8_t r = sensor_init_step(s);
        if (r != INIT_BUSY) {
            s.init_step = 0;
            return r == INIT_DONE;
        }
    }
}

static void sensor_lost(Sensor &s, uint8_t why)
{
    if (s.ok) {
        s.ok = false;
        s.lost++;
        s.msg = (uint8_t)((s.msg & ~(MSG_BACK | MSG_CONFIGURED)) | why);
        s.next_retry_us = micros(); /* first retry right away: a reset sensor answers */
        s.init_step = 0;
    }
}

/* One burst: INT_STATUS then the six accelerometer bytes (big-endian int16, RM 4.17): one
 * sampling instant. INT_STATUS.FIFO_OFLOW_INT (bit 4) is passed on as read (the FIFO is off,
 * so a set bit points at an odd part); DATA_RDY_INT (bit 0) clear means no new sample since
 * the last read: the values repeat it. */
void sensor_skip(Sensor &s)
{
    if (++s.fails >= TT_FAIL_LIMIT)
        sensor_lost(s, MSG_LOST);
}

uint8_t sensor_read(Sensor &s, int16_t xyz[3])
{
    uint8_t b[7];
    xyz[0] = xyz[1] = xyz[2] = 0;
    if (!mpu_read(s.addr, MPU_INT_STATUS, b, 7)) {
        sensor_skip(s);
        return 0;
    }
    s.fails = 0;
    uint8_t r = READ_OK;
    if (b[0] & 0x10)
        r |= READ_FIFO_OVERFLOW;
    if (!(b[0] & 0x01)) {
        s.duplicates++;
        if (++s.stale >= TT_STALE_LIMIT) {
            sensor_lost(s, MSG_STALE); /* asleep after a reset: its registers are stale */
            return 0;
        }
        r |= READ_DUPLICATE;
    } else {
        s.stale = 0;
    }
    for (uint8_t k = 0; k < 3; k++) {
        xyz[k] = (int16_t)(((uint16_t)b[1 + 2 * k] << 8) | b[2 + 2 * k]);
        if (xyz[k] == 32767 || xyz[k] == -32768)
            r |= READ_SATURATED;
    }
    if (r & READ_SATURATED)
        s.saturated++;
    return r;
}

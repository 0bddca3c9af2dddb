/*
 * tuktuk_mpu.h - the two accelerometers on the I2C bus: configuration with read-back, the
 * per-sample burst with duplicate, saturation and loss detection, and bus recovery.
 *
 * Registers: RM-MPU-6000A-00 rev 4.2 (MPU-6050) and, for WHO_AM_I 0x70..0x7F parts (MPU-6500
 * family: 6500, 9250, 6515, ... sold as "MPU-6050" clones), RM-MPU-6500A-01, which keeps the
 * accelerometer filter in ACCEL_CONFIG2 (0x1D) instead of CONFIG.
 */
#ifndef TUKTUK_MPU_H
#define TUKTUK_MPU_H

#include <stdint.h>

#include "tuktuk_config.h"

enum { SEAT = 0, DIFF = 1 };

/* Pending text messages per sensor (bits). */
enum {
    MSG_LOST = 1,
    MSG_BACK = 2,
    MSG_CLONE = 4,
    MSG_CONFIGURED = 8,
    MSG_READBACK = 16, /* a register read back other than written */
    MSG_STALE = 32     /* acknowledges but stopped sampling (reset/brown-out) */
};

/* The registers written at init, in order; read back after each write. */
enum { REG_PWR_MGMT_1, REG_SMPLRT_DIV, REG_CONFIG, REG_ACCEL_CONFIG, REG_ACCEL_CONFIG2,
       REG_INT_ENABLE, REG_COUNT };

struct Sensor {
    uint8_t addr;
    uint8_t range_g;
    uint8_t whoami;      /* last WHO_AM_I read (0 until read) */
    uint8_t part;        /* TT_PART_* from WHO_AM_I */
    bool ok;             /* configured and answering */
    bool was_ok;         /* has been ok before: a recovery is announced as "back" */
    bool readback_ok;    /* every register read back as written at the last init */
    uint8_t msg;         /* pending message bits */
    uint8_t init_step;   /* next init step while (re)initialising; 0 = start */
    uint8_t fails;       /* failed transfers in a row */
    uint8_t stale;       /* reads in a row without DATA_RDY */
    uint8_t bad_reg;     /* the first register that read back wrong (MSG_READBACK) */
    uint8_t bad_value;   /* ... and what it read */
    uint8_t rb[REG_COUNT];
    uint32_t next_retry_us;
    uint16_t duplicates, saturated, lost;
};

/* What one burst gave (bits). */
enum { READ_OK = 1, READ_FIFO_OVERFLOW = 2, READ_DUPLICATE = 4, READ_SATURATED = 8 };

/* Init result of one step. */
enum { INIT_BUSY, INIT_DONE, INIT_FAILED };

extern Sensor sensors[2];
extern bool i2c_timeout_pending; /* a Wire timeout since the last frame sent */
extern bool timeout_msg_pending;
extern uint8_t wire_timeouts;    /* Wire timeouts so far (wraps) */

void wire_start(void);
/* Free a slave that holds SDA low, then restart the TWI (UM10204 3.1.16), ~0.15 ms. */
void i2c_bus_clear(void);
/* One init step of s (WHO_AM_I, then one register written and read back per step), so that
 * a re-init spreads over sample periods instead of stealing one. */
uint8_t sensor_init_step(Sensor &s);
/* All init steps at once (boot, before the sample clock runs). */
bool sensor_init_all(Sensor &s);
/* The burst of one sample: INT_STATUS + accel x, y, z; READ_* bits. */
uint8_t sensor_read(Sensor &s, int16_t xyz[3]);
/* A read not attempted (the bus timed out earlier in this sample): counts as a failure. */
void sensor_skip(Sensor &s);
/* Register address of a REG_* index (for messages). */
uint8_t sensor_reg_addr(uint8_t index);

#endif /* TUKTUK_MPU_H */

/*
 * tuktuk_config.h - the firmware's compile-time settings (override with -D on the compiler
 * command line, e.g. TT_DEFINES="-DTT_RANGE_DIFF_G=16" bash firmware/build.sh).
 *
 * Registers: InvenSense RM-MPU-6000A-00 rev 4.2 (MPU-6050) and RM-MPU-6500A-01 (MPU-6500
 * family clones, WHO_AM_I 0x70..0x7F).
 */
#ifndef TUKTUK_CONFIG_H
#define TUKTUK_CONFIG_H

#ifndef TT_RATE_HZ
#define TT_RATE_HZ 250 /* sample clock (Hz); the line carries at most 480 frames/s */
#endif
/* Full scale per sensor: the seat sees at most ~2 g, the differential over potholes more. */
#ifndef TT_RANGE_G
#define TT_RANGE_G 4
#endif
#ifndef TT_RANGE_SEAT_G
#define TT_RANGE_SEAT_G TT_RANGE_G
#endif
#ifndef TT_RANGE_DIFF_G
#define TT_RANGE_DIFF_G TT_RANGE_G
#endif
#ifndef TT_DLPF_CFG
#define TT_DLPF_CFG 2 /* DLPF_CFG / A_DLPF_CFG: 2 = 94 Hz (6050) / 99 Hz (6500) accel bandwidth */
#endif
/* The sensors sample at 1 kHz on their own oscillators (SMPLRT_DIV = 0 with the DLPF on,
 * RM 4.2) and the UNO reads at TT_RATE_HZ: a read sees data at most 1 ms old, so the
 * seat-differential skew stays within +-1 ms instead of beating over +-4 ms (two +-1 %
 * clocks at 250 Hz). DATA_RDY then flags every repeated sample. */
#ifndef TT_SMPLRT_DIV
#define TT_SMPLRT_DIV 0
#endif
/* One bus for both sensors: the differential's cable loads it whole. 100 kHz keeps the rise
 * time (1000 ns max, UM10204 table 10) with 200-400 pF of cable and 2.35 kOhm pull-ups; at
 * 400 kHz (300 ns max) that cable fails. */
#ifndef TT_I2C_HZ
#define TT_I2C_HZ 100000L
#endif
/* Wire timeout: twice the longest wait (the 8-byte read phase of a burst, 8 x 9 bits), plus
 * 200 us for the interrupt latency: 1.64 ms at 100 kHz, 0.56 ms at 400 kHz. */
#ifndef TT_WIRE_TIMEOUT_US
#define TT_WIRE_TIMEOUT_US (2L * 72L * 1000000L / TT_I2C_HZ + 200L)
#endif
#ifndef TT_BAUD
#define TT_BAUD 115200L /* HC-05 set with AT+UART=115200,0,0 (WIRING.md) */
#endif
/* A sensor is declared lost after this many failed transfers in a row (one glitch on a noisy
 * cable costs one flagged sample, not a second of them). */
#ifndef TT_FAIL_LIMIT
#define TT_FAIL_LIMIT 3
#endif
/* ... or after this many reads in a row without DATA_RDY: it is not sampling (a brown-out put
 * it back to sleep, PWR_MGMT_1 = 0x40), though it still acknowledges. 5 reads = 20 ms. */
#ifndef TT_STALE_LIMIT
#define TT_STALE_LIMIT 5
#endif

#define TT_FW_MAJOR 1
#define TT_FW_MINOR 1
#define TT_FW_PATCH 0
#define TT_FW_TEXT "1.1.0"

#define TT_AFS_SEL(g) ((g) == 2 ? 0 : (g) == 4 ? 1 : (g) == 8 ? 2 : 3)

#if TT_RANGE_SEAT_G != 2 && TT_RANGE_SEAT_G != 4 && TT_RANGE_SEAT_G != 8 && TT_RANGE_SEAT_G != 16
#error "TT_RANGE_G must be 2, 4, 8 or 16"
#endif
#if TT_RANGE_DIFF_G != 2 && TT_RANGE_DIFF_G != 4 && TT_RANGE_DIFF_G != 8 && TT_RANGE_DIFF_G != 16
#error "TT_RANGE_G must be 2, 4, 8 or 16"
#endif
#if TT_RATE_HZ < 1 || TT_RATE_HZ > 1000
#error "TT_RATE_HZ must be 1..1000 (the accelerometer samples at 1 kHz at most)"
#endif
/* Two bursts of ~95 bit times each must leave room in the sample period. */
#if (2L * 95L * TT_RATE_HZ) > (6L * TT_I2C_HZ / 10L)
#error "TT_I2C_HZ too slow for TT_RATE_HZ: two bursts need < 60 % of the sample period"
#endif

#endif /* TUKTUK_CONFIG_H */
